// End-to-end: examples/pool in a real Chromium (Debian's /usr/bin/chromium, headless). Vite builds
// the example as a user would (the page, the pool's module worker, the .wasm) into a temp dir; the
// page starts a WorldPool of two workers and steps eight ropes. Served cross-origin isolated
// (COOP and COEP headers) the pool shares its buffers with its workers; served without, it copies.
// Either way, the ropes after 90 frames must be bit for bit what the same frames give in Node in
// one World. Needs the packages built (`npm run build`; `npm test` builds first).
import { readdirSync, rmSync } from 'node:fs';
import type { Server } from 'node:http';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { loadPendula } from '@pendula/core';
import { FRAMES, ROPES, firstHit, ropeDef, roots } from '../../examples/pool/scene.js';
import { buildExample, haveChromium, launchChromium, serve } from './example.js';

interface PoolState { ready: boolean; shared: boolean | null; frame: number; tails: number[][] | null; error: string | null }

describe.skipIf(!haveChromium)('examples/pool in Chromium', () => {
  let browser: Browser;
  let out = '';
  const servers: Server[] = [];
  let expected: number[][] = [];

  beforeAll(async () => {
    out = buildExample('pool');
    browser = await launchChromium();
    // The same frames in Node, in one World on this thread.
    const world = (await loadPendula()).createWorld();
    const ropes = Array.from({ length: ROPES }, (_, k) => world.addTree(ropeDef(k)));
    ropes.forEach((r, k) => { const h = firstHit(k); r.perturb(h.joint, h.push, { duration: h.duration }); });
    const transforms = new Float64Array(7 * ROPES);
    for (let f = 0; f < FRAMES; f++) {
      world.setRootTransforms(ropes, roots(f, transforms));
      world.step(1 / 60);
    }
    expected = ropes.map((r) => Array.from(r.tailPositions));
    world.dispose();
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    for (const s of servers) s.close();
    if (out) rmSync(out, { recursive: true, force: true });
  });

  it('the build holds the pool\'s worker as a chunk of its own, and the .wasm', () => {
    const assets = readdirSync(join(out, 'assets'));
    expect(assets.filter((f) => /^pool-worker-.*\.js$/.test(f)), assets.join(', ')).toHaveLength(1);
    expect(assets.filter((f) => f.endsWith('.wasm')), assets.join(', ')).toHaveLength(1);
  });

  it.each([true, false])('cross-origin isolated %s: the ropes step in two workers bit for bit as in one World in Node', async (isolated) => {
    const { server, url } = await serve(out, [], isolated);
    servers.push(server);
    const page = await browser.newPage();
    const logs: string[] = [];
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(url);
    await page.waitForFunction(() => {
      const s = (window as unknown as { pendulaPool?: PoolState }).pendulaPool;
      return !!s && (s.error !== null || s.tails !== null);
    }, null, { timeout: 60_000 });
    const s = await page.evaluate(() => (window as unknown as { pendulaPool: PoolState }).pendulaPool);
    const isolatedPage = await page.evaluate(() => crossOriginIsolated);
    await page.close();
    expect(s.error).toBeNull();
    expect(logs).toEqual([]);
    expect(isolatedPage).toBe(isolated);
    expect(s.shared, 'shared buffers exactly where the page is cross-origin isolated').toBe(isolated);
    const swing = Math.max(...expected.map((t, k) => Math.abs(t[21]! - (k - 3.5))));
    expect(swing, 'the ropes swing: the comparison is of live numbers').toBeGreaterThan(0.01);
    expect(s.tails).toEqual(expected);
  }, 90_000);
});
