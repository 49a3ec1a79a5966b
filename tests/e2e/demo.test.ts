// End-to-end: the built demo in a real Chromium (Debian's /usr/bin/chromium, headless). Each
// scene loads with no console error; a click on every named body part of both characters moves
// it, and they settle back; a poke of the cloth does the same. Screenshots go to
// tests/e2e/screenshots/.
//
// Nothing here depends on how fast the machine is: the pages run in the demo's `?fixedStep` mode
// (every animation frame advances STEP simulated seconds, whatever the wall clock did), and every
// wait is for something to happen within so many simulated seconds or frames. A slow or loaded
// machine only makes the suite take longer; the wall-clock limits (GUARD, the tests' timeouts)
// are last guards against a page that stopped drawing, far above what a loaded 2-core machine
// needs.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { createServer, type Server } from 'node:http';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { chromium, type Browser, type Page } from 'playwright-core';

const CHROMIUM = '/usr/bin/chromium';
const root = fileURLToPath(new URL('../../', import.meta.url));
let dist = ''; // the built demo (beforeAll)
const shots = join(root, 'tests/e2e/screenshots');
const haveChromium = existsSync(CHROMIUM);
if (!haveChromium && process.env.CI === 'true') throw new Error(`e2e: ${CHROMIUM} is missing; .ci/run installs Debian's chromium`);
if (!haveChromium) console.warn(`e2e: skipped, no Chromium at ${CHROMIUM} (apt-get install chromium)`);

interface Status {
  scene: string; ready: boolean; frames: number; simTime: number; fixedStep: number | null; errors: string[];
  joints: number; activeJoints: number; stepMicros: number; stepFrames: number; clockMicros: number; settlingTime: number;
  maxDeviation: number; hits: number; lastHitAt: number | null; lastHitSimTime: number | null; helpers: boolean;
  targets: Record<string, [number, number] | null>; deviation?: Record<string, number>; notice: string | null;
  parts?: Record<string, { turn: number; pinned: boolean }>; contacts?: number; penetrations?: number; ballZ?: number; stretch?: number;
}

/** Simulated seconds per animation frame (`?fixedStep=`): 20 frames per simulated second. */
const STEP = 0.05;
/** Wall-clock ms any one wait may take before the page counts as stalled: a last guard only. */
const GUARD = 240_000;
/** A test's wall-clock timeout: a last guard only (a loaded 2-core machine needs a fraction of it). */
const LONG = 900_000;

const TYPES: Record<string, string> = {
  '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary', '.mjs': 'text/javascript', '.bvh': 'text/plain', '.json': 'application/json', '.jpg': 'image/jpeg', '.png': 'image/png',
};

// Besides the built demo: /repo/packages/core/ and /repo/tests/golden/ (the determinism test runs
// the golden scenarios on the built core in the page), and an empty page.
const REPO = ['packages/core/', 'tests/golden/'];

/** Serves the built demo; `isolated: false` leaves out COOP/COEP (a page with a coarse clock). */
function serve(dir: string, isolated = true): Promise<{ server: Server; url: string }> {
  const server = createServer((req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname)).replace(/^(\.\.[/\\])+/, '');
    if (path === '/blank.html') {
      res.writeHead(200, { 'content-type': 'text/html', 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' });
      res.end('<!doctype html><title>blank</title>');
      return;
    }
    const inRepo = path.startsWith('/repo/') && REPO.some((r) => path.slice(6).startsWith(r));
    let file = inRepo ? join(root, path.slice(6)) : join(dir, path);
    if (!inRepo && (!file.startsWith(dir) || !existsSync(file) || statSync(file).isDirectory())) file = join(dir, 'index.html');
    if (inRepo && !existsSync(file)) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, {
      'content-type': TYPES[extname(file)] ?? 'application/octet-stream',
      // Cross-origin isolated, as the demo's vite config serves it: performance.now() then has
      // 5 us resolution and the step time is a real median.
      ...(isolated ? { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' } : {}),
    });
    res.end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => {
    const a = server.address();
    resolve({ server, url: `http://127.0.0.1:${typeof a === 'object' && a ? a.port : 0}/` });
  }));
}

describe.skipIf(!haveChromium)('the demo in Chromium', () => {
  let browser: Browser;
  let server: Server, plainServer: Server;
  let base = '', plain = '';
  const steps: Record<string, number> = {};

  beforeAll(async () => {
    // What `npm run build:demo` ships, into a directory of its own (tests/e2e/vrm.test.ts builds
    // one too, at the same time); the packages are built by `npm test` first.
    if (!existsSync(join(root, 'packages/three/dist/index.js'))) throw new Error('e2e: packages/three/dist is missing: run `npm run build`');
    dist = mkdtempSync(join(tmpdir(), 'pendula-demo-'));
    const vite = spawnSync(process.execPath, [join(root, 'node_modules/vite/bin/vite.js'), 'build', join(root, 'demo'), '--outDir', dist, '--emptyOutDir', '--logLevel', 'warn'], { cwd: root, encoding: 'utf8' });
    if (vite.status !== 0) throw new Error(`e2e: vite build demo failed (exit ${vite.status}):\n${vite.stdout}\n${vite.stderr}`);
    ({ server, url: base } = await serve(dist));
    ({ server: plainServer, url: plain } = await serve(dist, false));
    mkdirSync(shots, { recursive: true });
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
    });
  }, 600_000);

  afterAll(async () => {
    await browser?.close();
    server?.close();
    plainServer?.close();
    if (dist) rmSync(dist, { recursive: true, force: true });
    if (Object.keys(steps).length) console.log(`e2e step time per frame (capture + step + apply, moving median): ${JSON.stringify(steps)}`);
  });

  /** Opens a scene in the fixed-step mode (`fixed: false`: the wall clock) and waits for it to be ready. */
  async function open(scene: string, options: { from?: string; fixed?: boolean; width?: number; height?: number } = {}): Promise<{ page: Page; logs: string[] }> {
    const page = await browser.newPage({ viewport: { width: options.width ?? 1280, height: options.height ?? 800 } });
    const logs: string[] = [];
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(`${options.from ?? base}?scene=${scene}${options.fixed === false ? '' : `&fixedStep=${STEP}`}`);
    await page.waitForFunction(() => (window as unknown as { __pendula?: Status }).__pendula?.ready === true, null, { timeout: GUARD, polling: 100 });
    return { page, logs };
  }

  const status = (page: Page): Promise<Status> => page.evaluate(() => (window as unknown as { __pendula: Status }).__pendula);

  /**
   * Waits until test(status) holds, for at most `seconds` of simulated time from now (throws
   * then); GUARD ms of wall clock is the last guard against a page that stopped drawing.
   */
  async function until(page: Page, what: string, test: (s: Status) => boolean, seconds: number): Promise<Status> {
    const from = (await status(page)).simTime;
    const stall = Date.now() + GUARD;
    for (;;) {
      const s = await status(page);
      if (test(s)) return s;
      const brief = JSON.stringify({ ...s, targets: undefined, parts: undefined });
      if (s.simTime - from > seconds) throw new Error(`e2e: no ${what} within ${seconds} simulated s: ${brief}`);
      if (Date.now() > stall) throw new Error(`e2e: the page stalled waiting for ${what} (${GUARD / 1000} s of wall clock for ${(s.simTime - from).toFixed(2)} simulated s): ${brief}`);
      await page.waitForTimeout(50);
    }
  }

  /** Waits for n more frames (n · STEP simulated seconds). */
  async function frames(page: Page, n: number): Promise<Status> {
    const from = (await status(page)).frames;
    return until(page, `${n} frames`, (s) => s.frames >= from + n, (n + 1) * STEP);
  }

  /**
   * From the next frame on, the page keeps the largest value of each probe (a JS expression over
   * `s`, the status), read every frame after the demo's update: nothing transient is missed,
   * whatever the frame rate. {@link peaks} reads them.
   */
  async function track(page: Page, probes: Record<string, string>): Promise<void> {
    const read = Object.entries(probes).map(([k, e]) => `${JSON.stringify(k)}: () => (${e})`).join(', ');
    await page.evaluate(`(() => {
      const s = window.__pendula, read = { ${read} };
      const t = window.__track = { peaks: {}, frames: 0 };
      for (const k in read) t.peaks[k] = -Infinity;
      // Registered after the demo's own callback (it re-registers first in every frame): reads this frame's status.
      const frame = () => { if (window.__track !== t) return; t.frames++; for (const k in read) t.peaks[k] = Math.max(t.peaks[k], read[k]()); requestAnimationFrame(frame); };
      requestAnimationFrame(frame);
    })()`);
  }
  const peaks = (page: Page): Promise<Record<string, number>> => page.evaluate(() => (window as unknown as { __track: { peaks: Record<string, number> } }).__track.peaks);

  /** Clicks the named target, read from the page just before; tries again (up to 4 times) if no hit registers within 0.5 simulated s. */
  async function clickTarget(page: Page, name: string): Promise<Status> {
    for (let attempt = 0; attempt < 4; attempt++) {
      const before = await status(page);
      const [x, y] = before.targets[name]!;
      await page.mouse.click(x, y);
      const hit = await until(page, `the click on ${name} to register`, (t) => t.hits > before.hits, 0.5).catch(() => null);
      if (hit) return hit;
    }
    throw new Error(`e2e: 4 clicks on ${name} hit nothing`);
  }

  /**
   * Decodes a screenshot in the page and runs `count` over its pixels: `(r, g, b, x, y) => number`
   * summed over the pixels of `box` ([x0, y0, x1, y1], CSS px = image px at device scale 1).
   */
  async function sumPixels(page: Page, png: Buffer, box: [number, number, number, number], count: string): Promise<number> {
    return page.evaluate(`(async () => {
      const bytes = Uint8Array.from(atob(${JSON.stringify(png.toString('base64'))}), (c) => c.charCodeAt(0));
      const image = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      const canvas = new OffscreenCanvas(image.width, image.height), g = canvas.getContext('2d');
      g.drawImage(image, 0, 0);
      const [x0, y0, x1, y1] = ${JSON.stringify(box)}, d = g.getImageData(0, 0, image.width, image.height).data;
      const f = ${count};
      let sum = 0;
      for (let y = Math.max(0, y0); y < Math.min(image.height, y1); y++)
        for (let x = Math.max(0, x0); x < Math.min(image.width, x1); x++) { const i = 4 * (y * image.width + x); sum += f(d[i], d[i + 1], d[i + 2], x, y); }
      return sum;
    })()`);
  }
  // A pixel of the helpers' green bars (0x33dd66, antialiased); nothing else in the scene is that green.
  const GREEN = '(r, g, b) => (g > 140 && g > r + 60 && g > b + 40 ? 1 : 0)';
  const LUMA = '(r, g, b) => 0.2126 * r + 0.7152 * g + 0.0722 * b';
  const VIEW: [number, number, number, number] = [0, 140, 880, 800]; // the 3D view left of the panel and the plot, below the text

  /** The tooltips of the panel's rows: name and title. */
  const panelRows = (page: Page): Promise<{ name: string; title: string }[]> => page.locator('#gui .lil-controller').evaluateAll(
    (rows) => rows.map((r) => ({ name: r.querySelector('.lil-name')?.textContent ?? '', title: r.getAttribute('title') ?? '' })),
  );

  for (const scene of ['characters', 'mocap', 'octopus', 'cloth', 'pendulums', 'ropes']) {
    it(`${scene}: loads and runs with no console error; every control of its panel has a tooltip with its units`, async () => {
      const { page, logs } = await open(scene);
      const s = await frames(page, 30);
      expect(s.scene).toBe(scene);
      expect(s.fixedStep).toBe(STEP);
      expect(s.simTime).toBeCloseTo(s.frames * STEP, 6);  // every frame advanced exactly one fixed step
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      if (s.joints > 0) steps[scene] = Math.round(s.stepMicros);
      // Issue 18, point 6: a one-line tooltip on every row, giving the units of a value that has one.
      const rows = await panelRows(page);
      expect(rows.length).toBeGreaterThanOrEqual(6);
      for (const { name, title } of rows) {
        expect(title.length, `the tooltip of '${name}'`).toBeGreaterThan(25);
        expect(title, `the tooltip of '${name}'`).not.toContain('\n');
        if (/\(s\)/.test(name)) expect(title, name).toMatch(/^s:/);
        if (/\(m\)/.test(name)) expect(title, name).toMatch(/^m/);
      }
      expect(new Set(rows.map((r) => r.title)).size).toBe(rows.length);
      // Issue 18, point 7: the helpers start hidden and the page says which key shows them.
      const hasHelpers = rows.some((r) => r.name === 'show pendulums');
      expect(hasHelpers).toBe(scene !== 'pendulums');
      if (hasHelpers) {
        expect(s.helpers).toBe(false);
        expect(await page.locator('#hint').textContent()).toContain('Press H to show or hide the pendulums');
      }
      await page.screenshot({ path: join(shots, `${scene}.png`) });
      await page.close();
    }, LONG);
  }

  it('an unknown ?scene= (also a name every object has: toString, __proto__) shows the menu, a notice and the default scene', async () => {
    // Issue 16: ?scene=toString threw an uncaught TypeError and left a blank page.
    for (const name of ['toString', '__proto__', 'constructor', 'hasOwnProperty', 'nope']) {
      const { page, logs } = await open(name);
      const s = await status(page);
      expect(s.scene).toBe('characters');
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      expect(s.notice).toBe(`There is no scene '${name}' (the scenes: characters, mocap, octopus, cloth, pendulums, ropes, vrm): showing characters.`);
      expect(await page.locator('#scenes a').count()).toBe(7);
      expect(await page.locator('p.notice').textContent()).toBe(s.notice);
      await page.close();
    }
  }, LONG);

  it('?fixedStep: the same frames give the same motion at any frame rate; a bad value falls back to the wall clock with a notice', async () => {
    // Issue 18, point 10. The ropes scene (wind, a sliding bar, thrown balls) twice, the second
    // time slowed down by a busy wait in every frame of 1.5 times the first run's frame time
    // (a slower machine): frame for frame, the largest swing error is the same number.
    const LAST = 70;
    const run = async (busy: number): Promise<{ trace: Record<number, number>; ms: number }> => {
      const { page, logs } = await open('ropes');
      await page.evaluate((wait) => {
        const w = window as unknown as { __pendula: Status; __trace: Record<number, number> };
        w.__trace = {};
        const frame = (): void => {
          w.__trace[w.__pendula.frames] = w.__pendula.maxDeviation;
          for (const end = performance.now() + wait; performance.now() < end;);  // a slow machine
          requestAnimationFrame(frame);
        };
        requestAnimationFrame(frame);
      }, busy);
      const wall = Date.now(), first = (await status(page)).frames;
      const s = await until(page, `frame ${LAST}`, (x) => x.frames >= LAST, LAST * STEP);
      const ms = (Date.now() - wall) / (s.frames - first);
      const trace = await page.evaluate(() => (window as unknown as { __trace: Record<number, number> }).__trace);
      expect(logs).toEqual([]);
      await page.close();
      return { trace, ms };
    };
    const a = await run(0);
    const b = await run(Math.max(100, 1.5 * a.ms));
    const common = Object.keys(a.trace).filter((f) => f in b.trace && +f <= LAST);
    console.log(`e2e fixedStep: ropes at ${a.ms.toFixed(0)} ms per frame and, slowed, ${b.ms.toFixed(0)} ms: ${common.length} frames compared`);
    expect(b.ms).toBeGreaterThan(1.3 * a.ms);
    expect(common.length).toBeGreaterThan(40);
    expect(Math.max(...common.map((f) => a.trace[+f]!))).toBeGreaterThan(0.01);  // they do move
    for (const f of common) expect(b.trace[+f], `frame ${f}`).toBe(a.trace[+f]);

    const page = await browser.newPage();
    await page.goto(`${base}?scene=pendulums&fixedStep=5`);
    await page.waitForFunction(() => (window as unknown as { __pendula?: Status }).__pendula?.ready === true, null, { timeout: GUARD, polling: 100 });
    const s = await status(page);
    expect(s.fixedStep).toBeNull();
    expect(s.notice).toBe('?fixedStep=5 is not a step in (0, 0.1] s: using the wall clock.');
    await page.close();
  }, LONG);

  it('the golden scenarios hash in Chromium to the native constants (bit-identical WASM)', async () => {
    const golden = JSON.parse(readFileSync(join(root, 'tests/golden/scenarios.json'), 'utf8')) as Record<string, string | number>;
    const page = await browser.newPage();
    await page.goto(`${base}blank.html`);
    // A string, so that vitest's transform leaves its dynamic imports to the page.
    const hashes = await page.evaluate(`(async () => {
      const { loadPendula } = await import('/repo/packages/core/dist/index.js');
      const { runOctopus, runSinglePendulums, runTrees } = await import('/repo/tests/golden/scenarios.mjs');
      const p = await loadPendula();  // fetches ../wasm/pendula.wasm next to the built module
      return [runSinglePendulums(p, ${golden.frames}), runTrees(p, ${golden.frames}), runOctopus(p, ${golden['octopus-steps']})];
    })()`);
    expect(hashes).toEqual([golden['single-pendulums-v2'], golden['trees-v1'], golden['octopus-v1']]);
    await page.close();
  }, LONG);

  it("characters: a click on the ninja's arm deviates it, then it settles back", async () => {
    const { page, logs } = await open('characters');
    await until(page, 'the ninja on screen', (s) => !!s.targets['ninja.arm'], 5);
    await track(page, { ninja: 's.deviation?.ninja ?? 0' });
    const hit = await clickTarget(page, 'ninja.arm');
    await until(page, 'the ninja to deviate', (s) => (s.deviation?.ninja ?? 0) > 0.02, 1);
    await page.screenshot({ path: join(shots, 'characters-hit.png') });
    await until(page, 'the peak', (s) => s.simTime > hit.lastHitSimTime! + hit.settlingTime, 2 * hit.settlingTime);
    const peak = (await peaks(page)).ninja!;
    // Back within tolerance: 5% of the peak, within a few settling times (chains re-excite each
    // other, so longer than one).
    const back = await until(page, 'the ninja to settle', (s) => (s.deviation?.ninja ?? 1) <= 0.05 * peak, 6 * hit.settlingTime + 5);
    const seconds = back.simTime - hit.lastHitSimTime!;
    console.log(`e2e ninja arm hit: peak ${peak.toFixed(3)} rad, back within 5% ${seconds.toFixed(2)} simulated s after the click (settling time ${hit.settlingTime} s)`);
    expect(peak).toBeGreaterThan(0.05);
    expect(back.errors).toEqual([]);
    expect(logs).toEqual([]);
    await page.screenshot({ path: join(shots, 'characters-settled.png') });
    await page.close();
  }, LONG);

  it('characters: a click on every named body part of both characters turns that part away from its animation', async () => {
    // Issue 18, points 1 and 2: the BCN man's head and legs are meshes of their own (the rig
    // raycast only the torso); the ninja's head is skinned to a bone too short to swing (pinned),
    // so the push must reach the neck above it. `parts[name].turn`: the angle between the part's
    // world rotation and the animation's, 0 when nothing deviates it.
    const { page, logs } = await open('characters');
    const names = Object.keys((await status(page)).targets);
    expect(names.sort()).toEqual(['bcn.chest', 'bcn.head', 'bcn.thigh', 'ninja.arm', 'ninja.chest', 'ninja.head', 'ninja.shin', 'ninja.thigh']);
    expect((await status(page)).parts!['ninja.head']!.pinned).toBe(true);
    // The two characters in turn: one settles while the other is hit.
    const order = ['ninja.head', 'bcn.head', 'ninja.arm', 'bcn.chest', 'ninja.chest', 'bcn.thigh', 'ninja.thigh', 'ninja.shin'];
    const turned: Record<string, number> = {};
    for (const name of order) {
      // Up to 3 clicks: on a loaded machine the page runs frames between reading a part's place on
      // screen and the click landing, and the animated body can move another part under it.
      for (let attempt = 1; attempt <= 3; attempt++) {
        // Both at rest: a character still swinging from its last hit can cover the other's part on screen.
        await until(page, `${name} on screen and both at rest`, (s) => !!s.targets[name] && s.deviation!.ninja! < 0.01 && s.deviation!.bcn! < 0.01 && s.parts![name]!.turn < 1e-3, 20);
        await track(page, { turn: `s.parts[${JSON.stringify(name)}].turn` });
        const hit = await clickTarget(page, name);
        if (name === 'ninja.head' && attempt === 1) await frames(page, 3).then(() => page.screenshot({ path: join(shots, 'characters-ninja-head.png') }));
        await until(page, `1 s after the click on ${name}`, (s) => s.simTime >= hit.lastHitSimTime! + 1, 1.5);
        turned[name] = (await peaks(page)).turn!;
        if (turned[name]! > 0.03) break;
        console.log(`e2e: click ${attempt} on ${name} turned it ${turned[name]!.toFixed(4)} rad: it landed elsewhere; again`);
      }
    }
    console.log(`e2e body parts, largest turn within 1 s of a click on each (rad): ${JSON.stringify(turned, (_, v: unknown) => (typeof v === 'number' ? +v.toFixed(3) : v))}`);
    for (const name of order) expect(turned[name], name).toBeGreaterThan(0.03);
    expect(logs).toEqual([]);
    await page.close();
  }, LONG);

  it('characters: a drag across a body swipes it along the drag, on screen', async () => {
    // Issue 18, point 3: a push along the view ray moves a body in depth, which barely shows. A
    // drag that starts on the BCN man's chest swipes him along the drag (hitDirection 'swipe'):
    // his head must move that way on screen, left then right.
    // His calm clip moves his head too (breathing): its vertical motion over the same second,
    // measured just before each swipe, is what the swipe's own "across" is compared with.
    const { page, logs } = await open('characters');
    const moved: Record<string, { along: number; across: number; idle: number }> = {};
    for (const [name, dx] of [['left', -120], ['right', 120]] as const) {
      const calm = await until(page, 'the BCN man on screen and at rest', (s) => !!s.targets['bcn.chest'] && !!s.targets['bcn.head'] && s.deviation!.bcn! < 0.01, 20);
      const hy0 = calm.targets['bcn.head']![1];
      await track(page, { idle: `Math.abs((s.targets['bcn.head'] ?? [0, ${hy0}])[1] - ${hy0})` });
      await until(page, 'a second of his clip', (s) => s.simTime >= calm.simTime + 1, 1.5);
      const idle = (await peaks(page)).idle!;
      const rest = await until(page, 'the BCN man on screen and at rest', (s) => !!s.targets['bcn.chest'] && !!s.targets['bcn.head'] && s.deviation!.bcn! < 0.01, 20);
      const [x, y] = rest.targets['bcn.chest']!, [hx, hy] = rest.targets['bcn.head']!;
      await track(page, {
        along: `Math.sign(${dx}) * ((s.targets['bcn.head'] ?? [${hx}])[0] - ${hx})`,
        across: `Math.abs((s.targets['bcn.head'] ?? [0, ${hy}])[1] - ${hy})`,
      });
      await page.mouse.move(x, y);
      await page.mouse.down();
      await page.mouse.move(x + dx / 2, y, { steps: 3 });
      await page.mouse.move(x + dx, y, { steps: 3 });
      await page.mouse.up();
      const hit = await until(page, `the ${name} swipe to register`, (s) => s.hits > rest.hits, 0.5);
      await until(page, `1 s after the ${name} swipe`, (s) => s.simTime >= hit.lastHitSimTime! + 1, 1.5);
      const p = await peaks(page);
      moved[name] = { along: +p.along!.toFixed(1), across: +p.across!.toFixed(1), idle: +idle.toFixed(1) };
    }
    console.log(`e2e swipes on the BCN chest, the head's largest move on screen within 1 s (px, along the drag and across it; across in the second before, on his clip alone): ${JSON.stringify(moved)}`);
    for (const name of ['left', 'right']) {
      expect(moved[name]!.along, name).toBeGreaterThan(8);  // (measured 13.6-14.7 px: the head moves 6 cm for a 0.25 m swipe of the chest)
      expect(moved[name]!.along, name).toBeGreaterThan(moved[name]!.across - moved[name]!.idle);
    }
    expect(logs).toEqual([]);
    await page.close();
  }, LONG);

  it('characters: the pendulums start hidden and H toggles them; the BCN man starts calm; the ninja stands out', async () => {
    // Issue 18, point 7.
    const { page, logs } = await open('characters');
    await frames(page, 5);
    const toggle = page.locator('#gui .lil-controller', { hasText: 'show pendulums' }).locator('input');
    const green = async (): Promise<number> => sumPixels(page, await page.screenshot(), VIEW, GREEN);
    expect((await status(page)).helpers).toBe(false);
    expect(await toggle.isChecked()).toBe(false);
    const hidden = await green();
    await page.keyboard.press('h');
    await frames(page, 2);
    expect((await status(page)).helpers).toBe(true);
    expect(await toggle.isChecked()).toBe(true);
    const shown = await green();
    await page.screenshot({ path: join(shots, 'characters-helpers.png') });
    await page.keyboard.press('h');
    await frames(page, 2);
    expect((await status(page)).helpers).toBe(false);
    const again = await green();
    console.log(`e2e helpers: ${hidden} green pixels at first, ${shown} after H, ${again} after H again`);
    expect(hidden).toBeLessThan(20);
    expect(shown).toBeGreaterThan(300);
    expect(again).toBeLessThan(20);

    // Calm: the BCN man's head moves a few pixels over 3 simulated s of his first clip; on the
    // file's clip (chosen in the panel) it is thrown about.
    const sway = async (): Promise<number> => {
      // (NaN, which fails the test, if the head were ever off screen)
      const at = "(s.targets['bcn.head'] ?? [NaN, NaN])";
      await track(page, { x: `${at}[0]`, y: `${at}[1]`, nx: `-${at}[0]`, ny: `-${at}[1]` });
      const t0 = (await status(page)).simTime;
      await until(page, '3 s of his clip', (s) => s.simTime >= t0 + 3, 3.5);
      const p = await peaks(page);
      return Math.hypot(p.x! + p.nx!, p.y! + p.ny!);  // the diagonal of the box the head moved in, px
    };
    const calm = await sway();
    await page.locator('#gui .lil-controller', { hasText: 'BCN clip' }).locator('select').selectOption({ label: "the file's clip (wild)" });
    const wild = await sway();
    console.log(`e2e BCN head over 3 s: ${calm.toFixed(1)} px on his first clip, ${wild.toFixed(1)} px on the file's`);
    expect(calm).toBeLessThan(15);
    expect(wild).toBeGreaterThan(60);

    // The ninja lit: the mean luma (0-255) of 9 x 9 px around his chest, arm, thigh and head
    // points. Under the stage's lights alone (before his key light) his navy texture read 17 at the
    // chest and 32 at the arm, a dark blot on the dark ground (60-70 beside him).
    const s = await status(page), png = await page.screenshot({ path: join(shots, 'characters-lit.png') });
    const lit: Record<string, number> = {};
    for (const name of ['ninja.chest', 'ninja.arm', 'ninja.thigh', 'ninja.head']) {
      const [x, y] = s.targets[name]!.map(Math.round) as [number, number];
      lit[name] = Math.round((await sumPixels(page, png, [x - 4, y - 4, x + 5, y + 5], LUMA)) / 81);
    }
    const mean = Object.values(lit).reduce((a, b) => a + b, 0) / 4;
    console.log(`e2e ninja lighting, mean luma around each point: ${JSON.stringify(lit)}, mean ${mean.toFixed(0)}`);
    // Lit, the mean read 38.5-43 over runs (his pose at the screenshot varies with the machine's
    // load); 35 is above the brightest point unlit (the arm, 32).
    expect(mean).toBeGreaterThan(35);
    expect(logs).toEqual([]);
    await page.close();
  }, LONG);

  it('the step time: a real figure with a fine clock (median) and with a coarse one (mean, and the page says the clock is coarse)', async () => {
    // Issue 18, point 8: "step 0 us" where the clock is coarse. Served without COOP/COEP the page
    // is not cross-origin isolated and Chromium's performance.now() ticks in 100 us.
    const seen: Record<string, { clock: number; step: number; frames: number; text: string }> = {};
    for (const [kind, from] of [['fine', base], ['coarse', plain]] as const) {
      const { page, logs } = await open('characters', { from });
      const s = await frames(page, 90);
      const text = (await page.locator('#stats').textContent())!;
      seen[kind] = { clock: s.clockMicros, step: s.stepMicros, frames: s.stepFrames, text };
      expect(logs).toEqual([]);
      await page.close();
    }
    console.log(`e2e step time: ${JSON.stringify(seen)}`);
    const { fine, coarse } = seen as Record<'fine' | 'coarse', (typeof seen)[string]>;
    expect(fine.clock).toBeLessThanOrEqual(10);
    expect(fine.text).toMatch(/step [1-9]\d* µs \(capture \+ step \+ apply, median of 60 frames\)/);
    expect(coarse.clock).toBeGreaterThanOrEqual(50);
    expect(coarse.frames).toBeGreaterThanOrEqual(60);
    expect(coarse.step).toBeGreaterThan(0);
    expect(coarse.text).toMatch(/step ≈[1-9]\d* µs \(capture \+ step \+ apply, mean of \d+ frames.*the clock ticks in 100 µs: coarse/);
    // The mean of the coarse clock's ticks estimates the same time as the fine median, roughly
    // (a mean takes in the slow frames a median leaves out).
    expect(coarse.step / fine.step).toBeGreaterThan(0.3);
    expect(coarse.step / fine.step).toBeLessThan(10);
  }, LONG);

  it('ropes: thrown balls push the strands aside with "balls collide" on, and pass through them off', async () => {
    // Issue 13, point 5: the toggle changes the penetration count (strand segments inside the ball).
    const seen: Record<string, { contacts: number; penetrations: number; throws: number }> = {};
    for (const collide of ['1', '0']) {
      const { page, logs } = await open(`ropes&collide=${collide}`);
      const first = (await status(page)).hits;
      await track(page, { contacts: 's.contacts ?? 0', penetrations: 's.penetrations ?? 0' });
      const s = await until(page, 'four throws', (x) => x.hits >= first + 4, 15);  // one every ~2.5 simulated s
      const p = await peaks(page);
      seen[collide] = { contacts: p.contacts!, penetrations: p.penetrations!, throws: s.hits - first };
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      await page.close();
    }
    console.log(`e2e ropes and thrown balls: ${JSON.stringify(seen)}`);
    expect(seen['1']!.contacts).toBeGreaterThan(0);
    expect(seen['1']!.penetrations).toBe(0);
    expect(seen['0']!.contacts).toBe(0);
    expect(seen['0']!.penetrations).toBeGreaterThan(0);
  }, LONG);

  it('mocap: with "body colliders" on the ponytail stays out of the body, hit or not; off, it swings through it', async () => {
    // Issue 13, point 5: the toggle changes the penetration count (ponytail mass points inside the
    // body's fitted capsules, measured by the page), over the same 150 frames of the clip, in
    // which the jumping body is hit in the chest twice.
    const seen: Record<string, { contacts: number; penetrations: number; hits: number }> = {};
    for (const colliders of ['1', '0']) {
      const { page, logs } = await open(`mocap&colliders=${colliders}`);
      const first = (await status(page)).frames, hits = (await status(page)).hits;
      await track(page, { contacts: 's.contacts ?? 0', penetrations: 's.penetrations ?? 0' });
      await frames(page, 30);
      await clickTarget(page, 'body.chest');
      await frames(page, 40);
      await clickTarget(page, 'body.chest');
      const s = await until(page, '150 frames', (x) => x.frames >= first + 150, 151 * STEP);
      const p = await peaks(page);
      seen[colliders] = { contacts: p.contacts!, penetrations: p.penetrations!, hits: s.hits - hits };
      expect(seen[colliders]!.hits).toBeGreaterThanOrEqual(2);
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      await page.screenshot({ path: join(shots, `mocap-colliders-${colliders}.png`) });
      await page.close();
    }
    console.log(`e2e mocap ponytail: ${JSON.stringify(seen)}`);
    expect(seen['1']!.contacts).toBeGreaterThan(0);
    expect(seen['1']!.penetrations).toBe(0);
    expect(seen['0']!.contacts).toBe(0);
    expect(seen['0']!.penetrations).toBeGreaterThan(0);
  }, LONG);

  it('cloth: a poke deviates the sheet, then every chain sleeps again', async () => {
    // Issue 18, point 4: the strongest poke the panel gives (1 m, the narrowest radius, 0.1 m)
    // keeps the sheet looking like cloth: its largest edge stretch stays within 15%.
    const { page, logs } = await open('cloth');
    const set = async (name: string, value: string): Promise<void> => {
      const input = page.locator('#gui .lil-controller', { hasText: name }).locator('input').first();
      await input.fill(value);
      await input.press('Enter');
    };
    await set('hit strength', '1');
    await set('poke radius', '0.1');
    const rest = await frames(page, 2);
    await track(page, { stretch: 's.stretch ?? 1', swing: 's.maxDeviation' });
    const hit = await clickTarget(page, 'cloth.center');
    await until(page, 'the sheet to move', (s) => s.maxDeviation > 0.01 && s.activeJoints > 0, 1);
    await page.screenshot({ path: join(shots, 'cloth-poked.png') });
    await until(page, '2 s after the poke', (s) => s.simTime >= hit.lastHitSimTime! + 2, 2.5);
    const { stretch, swing } = await peaks(page) as { stretch: number; swing: number };
    const back = await until(page, 'the sheet to sleep', (s) => s.activeJoints === 0, 40);
    console.log(`e2e cloth poke at 1 m, radius 0.1 m: largest swing ${swing.toFixed(2)} rad, largest edge stretch ${(100 * stretch).toFixed(1)}% (at rest ${(100 * rest.stretch!).toFixed(1)}%); every chain asleep ${(back.simTime - hit.lastHitSimTime!).toFixed(2)} simulated s after the click`);
    expect(swing).toBeGreaterThan(0.5);  // the strength took: a strong poke (measured 0.96 rad)
    expect(stretch).toBeGreaterThan(rest.stretch!);
    expect(stretch).toBeLessThan(0.15);
    expect(back.errors).toEqual([]);
    expect(logs).toEqual([]);
    await page.close();
  }, LONG);
});
