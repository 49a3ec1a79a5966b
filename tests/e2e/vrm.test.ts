// End-to-end: the demo's vrm scene (Godette twice: three-vrm's spring bones on the left, Pendula's
// on the right) in a real Chromium (Debian's /usr/bin/chromium, headless, software WebGL). One
// page, in order: it loads with no console error and a tooltip on every control; both avatars'
// hair moves with the idle, and the "spring bones" control shows either one alone; a click on
// the Pendula avatar's hair deviates it and it settles back. Screenshots go to
// tests/e2e/screenshots/vrm*.png.
//
// As in demo.test.ts (whose small helpers are repeated here, shortened): the page runs in the
// demo's `?fixedStep` mode and every wait is for simulated time or frames, so a slow machine
// only takes longer. Vite builds the demo into a temp dir (not demo/dist, which demo.test.ts
// builds at the same time when the suites run together); it needs the packages built (`npm run
// build`; `npm test` builds first). A small viewport and few frames keep it near a minute of wall
// clock on a loaded 2-core machine.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import { tmpdir } from 'node:os';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { chromium, type Browser, type Page } from 'playwright-core';

const CHROMIUM = '/usr/bin/chromium';
const root = fileURLToPath(new URL('../../', import.meta.url));
const shots = join(root, 'tests/e2e/screenshots');
const haveChromium = existsSync(CHROMIUM);
if (!haveChromium && process.env.CI === 'true') throw new Error(`e2e: ${CHROMIUM} is missing; .ci/run installs Debian's chromium`);
if (!haveChromium) console.warn(`e2e vrm: skipped, no Chromium at ${CHROMIUM} (apt-get install chromium)`);

type Engine = 'pendula' | 'three-vrm';
interface Status {
  scene: string; ready: boolean; frames: number; simTime: number; fixedStep: number | null; errors: string[];
  joints: number; activeJoints: number; maxDeviation: number; hits: number; lastHitSimTime: number | null; helpers: boolean;
  targets: Record<string, [number, number] | null>;
  vrm?: { shown: 'both' | Engine; motion: 'idle' | 'still'; body: 'react' | 'none'; joints: number; swing: Record<Engine, number>; springJoints: number; colliders: number };
}

const STEP = 0.05; // simulated s per frame (?fixedStep)
const GUARD = 240_000; // wall-clock ms any one wait may take: a last guard against a stalled page
const LONG = 600_000; // a test's wall-clock timeout: a last guard only
const TYPES: Record<string, string> = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm' };

function serve(dir: string): Promise<{ server: Server; url: string }> {
  const server = createServer((req, res) => {
    const path = normalize(decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname)).replace(/^(\.\.[/\\])+/, '');
    let file = join(dir, path);
    if (!file.startsWith(dir) || !existsSync(file) || statSync(file).isDirectory()) file = join(dir, 'index.html');
    res.writeHead(200, {
      'content-type': TYPES[extname(file)] ?? 'application/octet-stream',
      'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp',
    });
    res.end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => {
    const a = server.address();
    resolve({ server, url: `http://127.0.0.1:${typeof a === 'object' && a ? a.port : 0}/` });
  }));
}

describe.skipIf(!haveChromium)('the vrm scene in Chromium', () => {
  let browser: Browser, server: Server, out = '', page: Page;
  const logs: string[] = [];

  beforeAll(async () => {
    if (!existsSync(join(root, 'packages/vrm/dist/index.js'))) throw new Error('e2e vrm: packages/vrm/dist is missing: run `npm run build`');
    out = mkdtempSync(join(tmpdir(), 'pendula-demo-'));
    const vite = spawnSync(process.execPath, [join(root, 'node_modules/vite/bin/vite.js'), 'build', join(root, 'demo'), '--outDir', out, '--emptyOutDir', '--logLevel', 'warn'], {
      cwd: root, encoding: 'utf8',
    });
    if (vite.status !== 0) throw new Error(`vite build demo failed (exit ${vite.status}):\n${vite.stdout}\n${vite.stderr}`);
    let url: string;
    ({ server, url } = await serve(out));
    mkdirSync(shots, { recursive: true });
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
    });
    page = await browser.newPage({ viewport: { width: 960, height: 600 } });
    page.on('console', (m) => { if (m.type() === 'error') logs.push(m.text()); });
    page.on('pageerror', (e) => logs.push(`pageerror: ${e.message}`));
    await page.goto(`${url}?scene=vrm&fixedStep=${STEP}`);
    await page.waitForFunction(() => (window as unknown as { __pendula?: Status }).__pendula?.ready === true, null, { timeout: GUARD, polling: 100 });
  }, 300_000);

  afterAll(async () => {
    await browser?.close();
    server?.close();
    if (out) rmSync(out, { recursive: true, force: true });
  });

  const status = (): Promise<Status> => page.evaluate(() => (window as unknown as { __pendula: Status }).__pendula);

  /** Waits until test(status) holds, for at most `seconds` of simulated time from now (throws then). */
  async function until(what: string, test: (s: Status) => boolean, seconds: number): Promise<Status> {
    const from = (await status()).simTime, stall = Date.now() + GUARD;
    for (;;) {
      const s = await status();
      if (test(s)) return s;
      const brief = JSON.stringify({ ...s, targets: undefined });
      if (s.simTime - from > seconds) throw new Error(`e2e vrm: no ${what} within ${seconds} simulated s: ${brief}`);
      if (Date.now() > stall) throw new Error(`e2e vrm: the page stalled waiting for ${what}: ${brief}`);
      await page.waitForTimeout(50);
    }
  }
  const seconds = async (what: string, s: number): Promise<Status> => {
    const from = (await status()).simTime;
    return until(what, (x) => x.simTime >= from + s - 1e-9, s + STEP);
  };

  /**
   * From the next frame on, the page keeps the largest and smallest value of each probe (a JS
   * expression over `s`, the status), read every frame after the demo's update.
   */
  async function track(probes: Record<string, string>): Promise<void> {
    const read = Object.entries(probes).map(([k, e]) => `${JSON.stringify(k)}: () => (${e})`).join(', ');
    await page.evaluate(`(() => {
      const s = window.__pendula, read = { ${read} };
      const t = window.__track = { max: {}, min: {} };
      for (const k in read) { t.max[k] = -Infinity; t.min[k] = Infinity; }
      const frame = () => { if (window.__track !== t) return; for (const k in read) { const v = read[k](); t.max[k] = Math.max(t.max[k], v); t.min[k] = Math.min(t.min[k], v); } requestAnimationFrame(frame); };
      requestAnimationFrame(frame);
    })()`);
  }
  const tracked = (): Promise<{ max: Record<string, number>; min: Record<string, number> }> =>
    page.evaluate(() => (window as unknown as { __track: { max: Record<string, number>; min: Record<string, number> } }).__track);
  const choose = (control: string, label: string): Promise<string[]> =>
    page.locator('#gui .lil-controller', { hasText: control }).locator('select').selectOption({ label });

  it('loads with no console error; every control has a tooltip (with its units); Godette is credited', async () => {
    const s = await seconds('10 frames', 10 * STEP);
    expect(s.scene).toBe('vrm');
    expect(s.simTime).toBeCloseTo(s.frames * STEP, 6);
    expect(s.errors).toEqual([]);
    expect(logs).toEqual([]);
    expect(s.vrm).toMatchObject({ shown: 'both', motion: 'idle', body: 'react', joints: 68, springJoints: 16, colliders: 4 });
    expect(Object.keys(s.targets).sort()).toEqual(['vrm.body', 'vrm.bun', 'vrm.hair', 'vrm.ribbon', 'vrm.shorts']);
    for (const [name, at] of Object.entries(s.targets)) expect(at, name).not.toBeNull();
    const rows = await page.locator('#gui .lil-controller').evaluateAll(
      (els) => els.map((r) => ({ name: r.querySelector('.lil-name')?.textContent ?? '', title: r.getAttribute('title') ?? '' })),
    );
    expect(rows.map((r) => r.name)).toEqual(expect.arrayContaining(['spring bones', 'motion', 'body', 'show pendulums', 'hit strength (m)']));
    for (const { name, title } of rows) {
      expect(title.length, `the tooltip of '${name}'`).toBeGreaterThan(25);
      expect(title, name).not.toContain('\n');
      if (/\(s\)/.test(name)) expect(title, name).toMatch(/^s:/);
      if (/\(m\)/.test(name)) expect(title, name).toMatch(/^m/);
    }
    expect(new Set(rows.map((r) => r.title)).size).toBe(rows.length);
    const hint = (await page.locator('#hint').textContent())!;
    expect(hint).toContain('Godette by SirRichard94');
    expect(hint).toContain('CC BY 3.0');
    expect(hint).toContain('Press H to show or hide the pendulums');
    expect(s.helpers).toBe(false);
    await page.screenshot({ path: join(shots, 'vrm.png') });
  }, LONG);

  it('both engines: the idle swings both avatars\' hair; "spring bones" shows either one alone', async () => {
    // swing: the largest angle over an avatar's 8 spring chains between each tip's direction and
    // its rest direction, in the chain's parent's frame (the head's, the chest's), degrees.
    await track({ pendula: 's.vrm.swing.pendula', three: "s.vrm.swing['three-vrm']" });
    await seconds('1.5 s of the idle', 1.5);
    const { max, min } = await tracked();
    const range = { pendula: max.pendula! - min.pendula!, 'three-vrm': max.three! - min.three! };
    console.log(`e2e vrm idle over 1.5 simulated s, swing range (deg): ${JSON.stringify(range, (_, v: unknown) => (typeof v === 'number' ? +v.toFixed(2) : v))}`);
    expect(range.pendula).toBeGreaterThan(2);
    expect(range['three-vrm']).toBeGreaterThan(2);

    const side = (await status()).targets['vrm.body']!;
    await choose('spring bones', 'three-vrm only');
    await track({ three: "s.vrm.swing['three-vrm']" });
    const alone = await seconds('0.5 s', 0.5);
    const three = await tracked();
    expect(alone.vrm!.shown).toBe('three-vrm');
    expect(alone.targets['vrm.body']).toBeNull(); // the Pendula avatar is hidden
    expect(three.max.three! - three.min.three!).toBeGreaterThan(0.2); // still moving
    await choose('spring bones', 'Pendula only');
    const centred = await seconds('0.25 s', 0.25);
    expect(centred.vrm!.shown).toBe('pendula');
    const moved = side[0] - centred.targets['vrm.body']![0];
    console.log(`e2e vrm "Pendula only": her chest moved ${moved.toFixed(0)} px left, to the middle; three-vrm alone swung ${(three.max.three! - three.min.three!).toFixed(2)} deg in 0.5 s`);
    expect(moved).toBeGreaterThan(40);
    await page.screenshot({ path: join(shots, 'vrm-pendula-only.png') });
    await choose('spring bones', 'side by side');
    const back = await seconds('0.1 s', 0.1);
    // Back at her side: nearer where she stood than the middle. (Her idle sways the chest: under
    // load, with the frames 2.4 s of clip apart, it read 11 px from where it was.)
    const returned = Math.abs(back.targets['vrm.body']![0] - side[0]);
    console.log(`e2e vrm "side by side" again: her chest ${returned.toFixed(0)} px from where it stood`);
    expect(returned).toBeLessThan(moved / 2);
    expect(back.errors).toEqual([]);
  }, LONG);

  it('a click on the hair deviates it, and it settles back within 2 simulated s', async () => {
    // Still: the idle fades out (0.6 s); the hair rests against the file's head colliders, so the
    // swing error at rest is not 0: "back" is within 5% of the click's rise over that baseline.
    await choose('motion', 'still');
    await seconds('the idle to fade out and the hair to rest', 1.2);
    const rest = await status();
    const base = rest.maxDeviation;
    expect(rest.vrm!.motion).toBe('still');
    const hitsBefore = rest.hits;
    await page.evaluate(`(() => {
      const s = window.__pendula, t = window.__settle = { base: ${base}, peak: ${base}, swing: s.vrm.swing.pendula, swingPeak: 0, lastOut: null };
      const frame = () => {
        t.peak = Math.max(t.peak, s.maxDeviation);
        t.swingPeak = Math.max(t.swingPeak, s.vrm.swing.pendula - t.swing);
        if (Math.abs(s.maxDeviation - t.base) > 0.05 * (t.peak - t.base) && s.hits > ${hitsBefore}) t.lastOut = s.simTime;
        requestAnimationFrame(frame);
      };
      requestAnimationFrame(frame);
    })()`);
    const [x, y] = rest.targets['vrm.hair']!;
    await page.mouse.click(x, y);
    const hit = await until('the click on the hair to register', (s) => s.hits > hitsBefore, 0.5);
    await seconds('3 frames', 3 * STEP);
    await page.screenshot({ path: join(shots, 'vrm-hit.png') });
    await until('2.5 s after the click', (s) => s.simTime >= hit.lastHitSimTime! + 2.5, 3);
    const t = await page.evaluate(() => (window as unknown as { __settle: { base: number; peak: number; swingPeak: number; lastOut: number | null } }).__settle);
    const back = t.lastOut === null ? 0 : t.lastOut + STEP - hit.lastHitSimTime!;
    console.log(`e2e vrm hair click: swing error ${t.base.toFixed(3)} rad at rest, peak ${t.peak.toFixed(3)} rad; the hair chains' swing rose ${t.swingPeak.toFixed(2)} deg; back within 5% of the rise ${back.toFixed(2)} simulated s after the click`);
    expect(t.peak - t.base).toBeGreaterThan(0.1);
    expect(t.swingPeak).toBeGreaterThan(1);
    expect(back).toBeGreaterThan(0);
    expect(back).toBeLessThan(2);
    const end = await status();
    expect(Math.abs(end.maxDeviation - base)).toBeLessThan(0.05 * (t.peak - t.base));
    expect(end.errors).toEqual([]);
    expect(logs).toEqual([]);
  }, LONG);

  it("body 'none' rebuilds her with the springs alone (19 joints), and the idle still swings her hair", async () => {
    await choose('motion', 'idle');
    await choose('body', 'none');
    const rebuilt = await until('the rebuild', (s) => s.vrm?.body === 'none', 1);
    expect(rebuilt.vrm).toMatchObject({ body: 'none', joints: 19, springJoints: 16, colliders: 4 });
    await seconds('the idle to come back', 0.8);
    await track({ pendula: 's.vrm.swing.pendula' });
    await seconds('1.5 s of the idle', 1.5);
    const { max, min } = await tracked();
    console.log(`e2e vrm body 'none': ${rebuilt.vrm!.joints} joints; over 1.5 simulated s of the idle her hair's swing ranged ${(max.pendula! - min.pendula!).toFixed(2)} deg`);
    expect(max.pendula! - min.pendula!).toBeGreaterThan(2);
    expect((await status()).errors).toEqual([]);
    expect(logs).toEqual([]);
  }, LONG);
});
