// End-to-end: examples/worker in a real Chromium (Debian's /usr/bin/chromium, headless). Vite
// builds the example as a user would (the page, its module worker, the .wasm the worker loads)
// into a temp dir; the page starts the worker, which loads @pendula/core, steps a rope and posts
// back its pose every frame. The pose the page received must be bit for bit what the same frames
// give in Node. Needs the packages built (`npm run build`; `npm test` builds first).
import { readdirSync, readFileSync, rmSync } from 'node:fs';
import type { Server } from 'node:http';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Browser } from 'playwright-core';
import { loadPendula } from '@pendula/core';
import { addRope, FIRST_HIT } from '../../examples/worker/rope.js';
import { buildExample, haveChromium, launchChromium, serve } from './example.js';

if (!haveChromium) console.warn('e2e: skipped, no Chromium at /usr/bin/chromium (apt-get install chromium)');

interface WorkerState { ready: boolean; frame: number; tails: Float32Array | null; errors: Float32Array | null; sleeping: boolean; error: string | null }

describe.skipIf(!haveChromium)('examples/worker in Chromium', () => {
  let browser: Browser;
  let server: Server;
  let base = '';
  let out = '';
  const requests: string[] = [];

  beforeAll(async () => {
    out = buildExample('worker');
    ({ server, url: base } = await serve(out, requests));
    browser = await launchChromium();
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    server?.close();
    if (out) rmSync(out, { recursive: true, force: true });
  });

  it('the build holds a separate worker chunk with the core, the .wasm, and a page chunk without the core', () => {
    const assets = readdirSync(join(out, 'assets'));
    const workers = assets.filter((f) => /^worker-.*\.js$/.test(f));
    expect(workers, assets.join(', ')).toHaveLength(1);
    expect(assets.filter((f) => f.endsWith('.wasm')), assets.join(', ')).toHaveLength(1);
    // The page only draws: the loader and the API (which name pdl_World_Step) are in the worker's chunk alone.
    const pages = assets.filter((f) => f.endsWith('.js') && !workers.includes(f));
    expect(pages.length, assets.join(', ')).toBeGreaterThan(0);
    expect(readFileSync(join(out, 'assets', workers[0]!), 'utf8')).toContain('pdl_World_Step');
    for (const page of pages) expect(readFileSync(join(out, 'assets', page), 'utf8'), page).not.toContain('pdl_World_Step');
  });

  it('a module worker loads the core, steps the rope and posts back the pose Node computes, bit for bit', async () => {
    const page = await browser.newPage();
    const logs: string[] = [];
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(base);
    // Ninety frames of the rope swinging after its first hit (1.5 s of simulated time).
    await page.waitForFunction(() => {
      const s = (window as unknown as { pendulaWorker?: WorkerState }).pendulaWorker;
      return !!s && (s.error !== null || s.frame >= 90);
    }, null, { timeout: 60_000 });
    // One evaluate: frame, tails and errors come from the same message.
    const s = await page.evaluate(() => {
      const w = (window as unknown as { pendulaWorker: WorkerState }).pendulaWorker;
      return { ...w, tails: Array.from(w.tails ?? []), errors: Array.from(w.errors ?? []) };
    });
    await page.close();
    expect(s.error).toBeNull();
    expect(logs).toEqual([]);
    expect(s.ready).toBe(true);
    // The module was fetched once (by the worker: the page's chunk has no loader, see above).
    expect(requests.filter((p) => p.endsWith('.wasm'))).toHaveLength(1);

    // The same frames in Node: the rope's pose after s.frame steps of 1/60 s.
    const world = (await loadPendula()).createWorld();
    const rope = addRope(world);
    rope.perturb(FIRST_HIT.joint, FIRST_HIT.push, { duration: FIRST_HIT.duration });
    for (let i = 0; i < s.frame; i++) world.step(1 / 60);
    const swing = Math.max(...Array.from({ length: rope.jointCount }, (_, j) => Math.hypot(rope.errors[2 * j]!, rope.errors[2 * j + 1]!)));
    expect(swing, 'the rope still swings: the comparison is of live numbers').toBeGreaterThan(0.01);
    expect(s.tails).toEqual(Array.from(rope.tailPositions));
    expect(s.errors).toEqual(Array.from(rope.errors));
    world.dispose();
  }, 90_000);

  it('a click on the page hits the rope again once it sleeps: the worker reacts', async () => {
    const page = await browser.newPage();
    const logs: string[] = [];
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(base);
    const swing = (): Promise<{ frame: number; sleeping: boolean; swing: number; error: string | null }> => page.evaluate(() => {
      const w = (window as unknown as { pendulaWorker: WorkerState }).pendulaWorker;
      const e = w.errors ?? new Float32Array(0);
      let most = 0;
      for (let j = 0; j + 1 < e.length; j += 2) most = Math.max(most, Math.hypot(e[j]!, e[j + 1]!));
      return { frame: w.frame, sleeping: w.sleeping, swing: most, error: w.error };
    });
    // The first hit settles (settling time 1.2 s) and the rope goes to sleep: still, exactly.
    await page.waitForFunction(() => {
      const w = (window as unknown as { pendulaWorker?: WorkerState }).pendulaWorker;
      return !!w && (w.error !== null || (w.frame > 0 && w.sleeping));
    }, null, { timeout: 60_000 });
    const before = await swing();
    expect(before.error).toBeNull();
    expect(before.swing).toBe(0);
    await page.click('canvas');
    await page.waitForFunction(() => {
      const w = (window as unknown as { pendulaWorker: WorkerState }).pendulaWorker;
      const e = w.errors ?? new Float32Array(0);
      for (let j = 0; j + 1 < e.length; j += 2) if (Math.hypot(e[j]!, e[j + 1]!) > 0.01) return true;
      return false;
    }, null, { timeout: 30_000 });
    const after = await swing();
    expect(after.frame).toBeGreaterThan(before.frame);
    expect(after.sleeping).toBe(false);
    expect(logs).toEqual([]);
    await page.close();
  }, 120_000);
});
