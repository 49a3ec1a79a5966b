// End-to-end: the built demo in a real Chromium (Debian's /usr/bin/chromium, headless). Each
// scene loads with no console error; a click on the ninja's arm deviates its pendulums, which then
// settle back; a poke of the cloth does the same. Screenshots go to tests/e2e/screenshots/.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, statSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { chromium, type Browser, type Page } from 'playwright-core';

const CHROMIUM = '/usr/bin/chromium';
const root = fileURLToPath(new URL('../../', import.meta.url));
const dist = join(root, 'demo/dist');
const shots = join(root, 'tests/e2e/screenshots');
const haveChromium = existsSync(CHROMIUM);
if (!haveChromium && process.env.CI === 'true') throw new Error(`e2e: ${CHROMIUM} is missing; .ci/run installs Debian's chromium`);
if (!haveChromium) console.warn(`e2e: skipped, no Chromium at ${CHROMIUM} (apt-get install chromium)`);

interface Status {
  scene: string; ready: boolean; frames: number; errors: string[]; joints: number; activeJoints: number;
  stepMicros: number; settlingTime: number; maxDeviation: number; hits: number; lastHitAt: number | null;
  targets: Record<string, [number, number] | null>; deviation?: Record<string, number>; notice: string | null;
  contacts?: number; penetrations?: number;
}

const TYPES: Record<string, string> = {
  '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary', '.mjs': 'text/javascript', '.bvh': 'text/plain', '.json': 'application/json', '.jpg': 'image/jpeg', '.png': 'image/png',
};

// Besides the built demo: /repo/packages/core/ and /repo/tests/golden/ (the determinism test runs
// the golden scenarios on the built core in the page), and an empty page.
const REPO = ['packages/core/', 'tests/golden/'];

function serve(dir: string): Promise<{ server: Server; url: string }> {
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
      'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp',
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
  let server: Server;
  let base = '';
  const steps: Record<string, number> = {};

  beforeAll(async () => {
    execFileSync('npm', ['run', 'build:demo'], { cwd: root, stdio: 'pipe' });  // what `npm run build` ships
    ({ server, url: base } = await serve(dist));
    mkdirSync(shots, { recursive: true });
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
    });
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    server?.close();
    if (Object.keys(steps).length) console.log(`e2e step time per frame (capture + step + apply, moving median): ${JSON.stringify(steps)}`);
  });

  async function open(scene: string): Promise<{ page: Page; logs: string[] }> {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const logs: string[] = [];
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(`${base}?scene=${scene}`);
    await page.waitForFunction(() => (window as unknown as { __pendula?: Status }).__pendula?.ready === true, null, { timeout: 60_000 });
    return { page, logs };
  }

  const status = (page: Page): Promise<Status> => page.evaluate(() => (window as unknown as { __pendula: Status }).__pendula);

  /** Waits (polling simulated time) until test(status) holds; returns the status or throws. */
  async function until(page: Page, what: string, test: (s: Status) => boolean, seconds: number): Promise<Status> {
    const end = Date.now() + seconds * 1000;
    for (;;) {
      const s = await status(page);
      if (test(s)) return s;
      if (Date.now() > end) throw new Error(`e2e: timed out waiting for ${what}: ${JSON.stringify({ ...s, targets: undefined })}`);
      await page.waitForTimeout(100);
    }
  }

  for (const scene of ['characters', 'mocap', 'octopus', 'cloth', 'pendulums', 'ropes']) {
    it(`${scene}: loads and runs with no console error`, async () => {
      const { page, logs } = await open(scene);
      const s = await until(page, 'frames', (x) => x.frames > 30, 30);
      expect(s.scene).toBe(scene);
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      if (s.joints > 0) steps[scene] = Math.round(s.stepMicros);
      await page.screenshot({ path: join(shots, `${scene}.png`) });
      await page.close();
    }, 90_000);
  }

  it('an unknown ?scene= (also a name every object has: toString, __proto__) shows the menu, a notice and the default scene', async () => {
    // Issue 16: ?scene=toString threw an uncaught TypeError and left a blank page.
    for (const name of ['toString', '__proto__', 'constructor', 'hasOwnProperty', 'nope']) {
      const { page, logs } = await open(name);
      const s = await status(page);
      expect(s.scene).toBe('characters');
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      expect(s.notice).toBe(`There is no scene '${name}' (the scenes: characters, mocap, octopus, cloth, pendulums, ropes): showing characters.`);
      expect(await page.locator('#scenes a').count()).toBe(6);
      expect(await page.locator('p.notice').textContent()).toBe(s.notice);
      await page.close();
    }
  }, 180_000);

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
  }, 60_000);

  it("characters: a click on the ninja's arm deviates it, then it settles back", async () => {
    const { page, logs } = await open('characters');
    await until(page, 'the ninja on screen', (s) => !!s.targets['ninja.arm'], 20);
    const before = await status(page);
    const [x, y] = before.targets['ninja.arm']!;
    await page.mouse.click(x, y);
    const hit = await until(page, 'the hit to register', (s) => s.hits > before.hits, 10);
    const moved = await until(page, 'the ninja to deviate', (s) => (s.deviation?.ninja ?? 0) > 0.02, 10);
    await page.screenshot({ path: join(shots, 'characters-hit.png') });
    // Back within tolerance: 5% of the deviation seen, within a few settling times (chains
    // re-excite each other, so longer than one).
    const peak = moved.deviation!.ninja!;
    const back = await until(page, 'the ninja to settle', (s) => (s.deviation?.ninja ?? 1) <= 0.05 * peak, 6 * hit.settlingTime + 5);
    const seconds = (await page.evaluate(() => performance.now()) - hit.lastHitAt!) / 1000;
    console.log(`e2e ninja arm hit: peak ${peak.toFixed(3)} rad, back within 5% ${seconds.toFixed(2)} s after the click (settling time ${hit.settlingTime} s; wall clock at the page's frame rate)`);
    expect(back.errors).toEqual([]);
    expect(logs).toEqual([]);
    await page.screenshot({ path: join(shots, 'characters-settled.png') });
    await page.close();
  }, 120_000);

  it('ropes: thrown balls push the strands aside with "balls collide" on, and pass through them off', async () => {
    // Issue 13, point 5: the toggle changes the penetration count (strand segments inside the ball).
    const seen: Record<string, { contacts: number; penetrations: number; throws: number }> = {};
    for (const collide of ['1', '0']) {
      const { page, logs } = await open(`ropes&collide=${collide}`);
      const first = (await status(page)).hits;
      let contacts = 0, penetrations = 0;
      const end = Date.now() + 25_000;
      let s = await status(page);
      while (Date.now() < end && s.hits < first + 4) {  // four throws
        contacts = Math.max(contacts, s.contacts ?? 0);
        penetrations = Math.max(penetrations, s.penetrations ?? 0);
        await page.waitForTimeout(20);
        s = await status(page);
      }
      seen[collide] = { contacts, penetrations, throws: s.hits - first };
      expect(s.errors).toEqual([]);
      expect(logs).toEqual([]);
      await page.close();
    }
    console.log(`e2e ropes and thrown balls: ${JSON.stringify(seen)}`);
    expect(seen['1']!.throws).toBeGreaterThanOrEqual(3);
    expect(seen['1']!.contacts).toBeGreaterThan(0);
    expect(seen['1']!.penetrations).toBe(0);
    expect(seen['0']!.contacts).toBe(0);
    expect(seen['0']!.penetrations).toBeGreaterThan(0);
  }, 120_000);

  it('mocap: with "body colliders" on the ponytail stays out of the body; off, it swings through it', async () => {
    // Issue 13, point 5: the toggle changes the penetration count (ponytail mass points inside the
    // body's fitted capsules, measured by the page), over the same 150 frames of the clip.
    const seen: Record<string, { contacts: number; penetrations: number }> = {};
    for (const colliders of ['1', '0']) {
      const { page, logs } = await open(`mocap&colliders=${colliders}`);
      const start = (await status(page)).frames;
      let contacts = 0, penetrations = 0, s = await status(page);
      const end = Date.now() + 60_000;  // a guard only: it waits on the page's frames
      while (s.frames < start + 150 && Date.now() < end) {
        contacts = Math.max(contacts, s.contacts ?? 0);
        penetrations = Math.max(penetrations, s.penetrations ?? 0);
        await page.waitForTimeout(20);
        s = await status(page);
      }
      seen[colliders] = { contacts, penetrations };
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
  }, 180_000);

  it("characters: a click on the BCN man's chest, head and thigh moves him (each a mesh of its own)", async () => {
    // Issue 18, point 1: the demo clones him with SkeletonUtils.clone, which gives the Head and
    // Legs meshes Skeleton objects of their own; the rig raycast only the torso's.
    const { page, logs } = await open('characters');
    const moved: Record<string, number> = {};
    for (const name of ['bcn.chest', 'bcn.head', 'bcn.thigh']) {
      await until(page, `${name} on screen and the BCN man at rest`, (s) => !!s.targets[name] && (s.deviation?.bcn ?? 1) < 0.01, 30);
      // He moves fast (his clip) and a headless page draws a few frames a second: a point read
      // from one frame may be off him by the next, so a click that misses is tried again (5 times).
      const before = await status(page);
      let hit = false;
      for (let attempt = 0; attempt < 5 && !hit; attempt++) {
        const [x, y] = (await status(page)).targets[name]!;
        await page.mouse.click(x, y);
        hit = await until(page, `the click on ${name} to register`, (t) => t.hits > before.hits, 2).then(() => true, () => false);
      }
      expect(hit, name).toBe(true);
      const s = await until(page, `the BCN man to deviate after ${name}`, (t) => (t.deviation?.bcn ?? 0) > 0.02, 10);
      moved[name] = s.deviation!.bcn!;
    }
    console.log(`e2e BCN clicks, deviation after each: ${JSON.stringify(moved)}`);
    expect(logs).toEqual([]);
    await page.close();
  }, 180_000);

  it('cloth: a poke deviates the sheet, then every chain sleeps again', async () => {
    const { page, logs } = await open('cloth');
    const before = await status(page);
    const [x, y] = before.targets['cloth.center']!;
    await page.mouse.click(x, y);
    await until(page, 'the poke to register', (s) => s.hits > before.hits, 10);
    await until(page, 'the sheet to move', (s) => s.maxDeviation > 0.01 && s.activeJoints > 0, 10);
    await page.screenshot({ path: join(shots, 'cloth-poked.png') });
    const poked = (await status(page)).lastHitAt!;
    const back = await until(page, 'the sheet to sleep', (s) => s.activeJoints === 0, 40);
    console.log(`e2e cloth poke: every chain asleep ${((await page.evaluate(() => performance.now()) - poked) / 1000).toFixed(2)} s after the click`);
    expect(back.errors).toEqual([]);
    expect(logs).toEqual([]);
    await page.close();
  }, 120_000);
});
