// Packaging: what `npm pack` ships works in a fresh project, as a user installs it.
//
// Packs @pendula/core and @pendula/three (what `npm run build` left in dist/: `npm test` builds
// first), checks the file lists of `npm pack --dry-run --json` and of the tarballs, installs both
// tarballs with `three` in an empty ESM project, and runs plain Node scripts there: the main entry (the .wasm found next to the package), the
// inline entry (the embedded module, with the .wasm file moved away) and a PendulumRig on a small
// Skeleton. Temp dirs are removed afterwards.
//
// `three` comes from the npm cache or the registry. When the install fails for want of a network
// (ENOTFOUND, EAI_AGAIN, ECONNREFUSED, ENETUNREACH) the tests that need it are skipped with a
// message, except under CI (CI set, not 'false'/'0'), where they fail.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it, type TestContext } from 'vitest';

const TIMEOUT = 120_000;
const root = fileURLToPath(new URL('../..', import.meta.url));
const packages = { core: join(root, 'packages/core'), three: join(root, 'packages/three') } as const;
type Name = keyof typeof packages;
const threeVersion = (JSON.parse(readFileSync(join(root, 'node_modules/three/package.json'), 'utf8')) as { version: string }).version;
const onCI = !!process.env.CI && process.env.CI !== 'false' && process.env.CI !== '0';
// One quick retry instead of npm's default two (after 10 s, then 60 s): with no network npm
// gives up in seconds rather than running into the timeout.
const retries = ['--fetch-retries=1', '--fetch-retry-mintimeout=2000', '--fetch-retry-maxtimeout=10000'];
const NETWORK = /\b(ENOTFOUND|EAI_AGAIN|ECONNREFUSED|ENETUNREACH)\b/;

/** The environment minus what the `npm test` around us injects about *this* project. */
function childEnv(): NodeJS.ProcessEnv {
  const env: NodeJS.ProcessEnv = {};
  for (const [k, v] of Object.entries(process.env)) {
    if (/^npm_(package_|lifecycle_|command$|config_local_prefix$)/.test(k) || k === 'INIT_CWD') continue;
    env[k] = v;
  }
  return env;
}

interface Run { status: number | null; stdout: string; stderr: string; text: string }
function run(cmd: string, args: string[], cwd: string): Run {
  const r = spawnSync(cmd, args, {
    cwd, env: childEnv(), encoding: 'utf8', timeout: TIMEOUT - 10_000, maxBuffer: 64 << 20,
    shell: process.platform === 'win32' && cmd === 'npm',
  });
  const stdout = r.stdout ?? '', stderr = r.stderr ?? '';
  return { status: r.error ? null : r.status, stdout, stderr, text: `${String(r.error ?? '')}\n${stdout}\n${stderr}` };
}
function ok(r: Run, what: string): string {
  if (r.status !== 0) throw new Error(`${what} failed (exit ${r.status}):\n${r.text}`);
  return r.stdout;
}

interface PackEntry { name: string; filename: string; size: number; unpackedSize: number; files: { path: string }[] }
function parsePack(stdout: string, what: string): Record<Name, PackEntry> {
  let list: PackEntry[];
  try { list = JSON.parse(stdout) as PackEntry[]; } catch { throw new Error(`${what}: stdout is not JSON:\n${stdout}`); }
  const byName = (n: string): PackEntry => {
    const e = list.find((p) => p.name === n);
    if (!e) throw new Error(`${what}: no entry for ${n}`);
    return e;
  };
  return { core: byName('@pendula/core'), three: byName('@pendula/three') };
}

function sourcesOf(dir: string): string[] {
  const out: string[] = [];
  for (const e of readdirSync(dir, { withFileTypes: true, recursive: true })) {
    if (!e.isFile() || !e.name.endsWith('.ts') || e.name.endsWith('.d.ts')) continue;
    out.push(relative(dir, join(e.parentPath, e.name)).replaceAll('\\', '/'));
  }
  return out;
}

/** The bytes a generated wasm-inline.js embeds. */
function embeddedIn(file: string): Buffer {
  const base64 = /export const wasmBase64 = '([A-Za-z0-9+/=]+)';/.exec(readFileSync(file, 'utf8'))?.[1];
  if (!base64) throw new Error(`${file}: no wasmBase64 export`);
  return Buffer.from(base64, 'base64');
}

let tmp = '';
let app = '';
let dryRun: Record<Name, PackEntry>;
let packed: Record<Name, PackEntry>;
const tarList: Partial<Record<Name, string[]>> = {};
let install: { ok: true } | { ok: false; skip?: string; error: Error } = { ok: false, error: new Error('install not attempted') };

/** Skips (no network, not CI) or fails (any other install failure) a test that needs the install. */
function needInstall(ctx: TestContext): void {
  if (install.ok) return;
  if (install.skip) ctx.skip(install.skip);
  throw install.error;
}

/** Runs a script in the installed project and parses the JSON it prints last. */
function node(file: string, source: string): Record<string, unknown> {
  writeFileSync(join(app, file), source);
  const out = ok(run(process.execPath, [file], app), `node ${file}`).trim().split('\n');
  return JSON.parse(out[out.length - 1]!) as Record<string, unknown>;
}

// Script (a) and (b): one pendula run through the given entry, its numbers as printed and as bits.
const scenario = (entry: string): string => `
import { loadPendula } from '${entry}';
const hex = (a) => Buffer.from(a.buffer, a.byteOffset, a.byteLength).toString('hex');
const pendula = await loadPendula();
const world = pendula.createWorld();
const tree = world.addTree({
  joints: [{ parent: -1, offset: [0, 0, 0], tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 }],
  rootPosition: [0, 1, 0],
});
tree.perturb(0, [0.1, 0, 0]);
const trace = [];
let first, peak = 0;
for (let i = 0; i < 30; i++) {
  world.step(1 / 60);
  trace.push(hex(tree.errors) + hex(tree.outputRotations));
  first ??= Array.from(tree.errors);
  peak = Math.max(peak, Math.hypot(tree.errors[0], tree.errors[1]));
}
console.log(JSON.stringify({
  entry: '${entry}',
  first,
  peak,
  error: Array.from(tree.errors),
  rotation: Array.from(tree.outputRotations),
  tail: Array.from(tree.tailPositions),
  trace,
}));
world.dispose();
`;

describe('packaging (npm pack, install in an empty project, run in Node)', { timeout: TIMEOUT }, () => {
  beforeAll(() => {
    tmp = mkdtempSync(join(tmpdir(), 'pendula-pack-'));
    // --ignore-scripts: pack what `npm run build` left, without core's `prepack` rebuilding in
    // the working tree while other suites run.
    const ws = ['-w', 'packages/core', '-w', 'packages/three', '--ignore-scripts'];
    dryRun = parsePack(ok(run('npm', ['pack', ...ws, '--dry-run', '--json'], root), 'npm pack --dry-run'), 'npm pack --dry-run');
    packed = parsePack(ok(run('npm', ['pack', ...ws, '--json', '--pack-destination', tmp], root), 'npm pack'), 'npm pack');
    for (const name of ['core', 'three'] as const) {
      const listing = ok(run('tar', ['-tzf', join(tmp, packed[name].filename)], tmp), `tar -tzf ${packed[name].filename}`);
      tarList[name] = listing.split('\n').filter((l) => l && !l.endsWith('/')).map((l) => l.replace(/^package\//, ''));
    }
    console.log(
      `packaging: ${packed.core.filename} ${packed.core.size} B (unpacked ${packed.core.unpackedSize} B), ` +
        `${packed.three.filename} ${packed.three.size} B (unpacked ${packed.three.unpackedSize} B)`,
    );

    app = join(tmp, 'app');
    mkdirSync(app);
    writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'pendula-pack-test', private: true, type: 'module' }, null, 2));
    const r = run('npm', [
      'install', join(tmp, packed.core.filename), join(tmp, packed.three.filename), `three@${threeVersion}`,
      '--no-audit', '--no-fund', '--prefer-offline', ...retries,
    ], app);
    if (r.status === 0) {
      install = { ok: true };
    } else {
      // npm does not always name the cause: an unreachable registry while it resolves three (the
      // peer dependency) comes out as ERESOLVE "Found: three@undefined". Ask the registry for
      // three's version the same way to tell a network failure from a real one.
      const probe = run('npm', ['view', `three@${threeVersion}`, 'version', '--prefer-offline', ...retries], app);
      const network = probe.status === 0 ? undefined : NETWORK.exec(probe.text)?.[1] ?? NETWORK.exec(r.text)?.[1];
      let message = `npm install of the tarballs and three@${threeVersion} failed (exit ${r.status}):\n${r.text}`;
      if (network) message += `\n\nnpm view three@${threeVersion} (the registry probe) failed with ${network}:\n${probe.text}`;
      if (network && !onCI) {
        const skip = `npm install failed for want of a network (${network}) and three@${threeVersion} is not in the npm cache: ` +
          'skipping the install-and-run checks (they fail instead when CI is set)';
        console.warn(`packaging: ${skip}`);
        install = { ok: false, skip, error: new Error(message) };
      } else {
        install = { ok: false, error: new Error(network ? `${message}\n(a network error, not skipped because CI is set)` : message) };
      }
    }
  }, TIMEOUT);

  afterAll(() => {
    if (tmp) rmSync(tmp, { recursive: true, force: true });
  });

  it('ships dist/ and the .wasm, and no sources, tests or build info', () => {
    for (const name of ['core', 'three'] as const) {
      const files = dryRun[name].files.map((f) => f.path).sort();
      // The tarball holds exactly what the dry run lists.
      expect(tarList[name]!.slice().sort(), `${name}: tarball vs dry run`).toEqual(files);
      expect(packed[name].files.map((f) => f.path).sort()).toEqual(files);
      expect(files, name).toContain('package.json');
      expect(files.filter((f) => /^(src|tests?|scripts)\/|(^|\/)__tests__\/|\.test\.|\.tsbuildinfo$|(^|\/)tsconfig/.test(f)), name).toEqual([]);
      expect(files.filter((f) => !/^(dist\/|wasm\/pendula\.wasm$|package\.json$|README\.md$|LICENSE)/.test(f)), `${name}: unexpected files`).toEqual([]);

      // Every source module is built and shipped, and nothing else is (a stale output would be:
      // delete packages/*/dist and rebuild).
      const sources = sourcesOf(join(packages[name], 'src')).filter((s) => !s.startsWith('generated/'));
      for (const s of sources) {
        expect(files, `${name}: ${s} built`).toContain(`dist/${s.replace(/\.ts$/, '.js')}`);
        expect(files, `${name}: ${s} declared`).toContain(`dist/${s.replace(/\.ts$/, '.d.ts')}`);
      }
      const generated = name === 'core' ? ['dist/generated/wasm-inline.js'] : [];
      const built = files.filter((f) => f.endsWith('.js'));
      expect(built.filter((f) => !generated.includes(f) && !sources.includes(f.slice(5).replace(/\.js$/, '.ts'))), `${name}: stale outputs`).toEqual([]);

      // Every file the package.json points at is in the tarball.
      const pkg = JSON.parse(readFileSync(join(packages[name], 'package.json'), 'utf8')) as {
        main: string; types: string; exports: Record<string, string | Record<string, string>>;
      };
      const targets = [pkg.main, pkg.types, ...Object.values(pkg.exports).flatMap((t) => (typeof t === 'string' ? [t] : Object.values(t)))];
      for (const t of targets) expect(files, `${name}: package.json target ${t}`).toContain(t.replace(/^\.\//, ''));
    }
    const core = dryRun.core.files.map((f) => f.path);
    for (const f of ['wasm/pendula.wasm', 'dist/index.js', 'dist/inline.js', 'dist/inline.d.ts', 'dist/generated/wasm-inline.js']) expect(core).toContain(f);
    expect(dryRun.three.files.map((f) => f.path).filter((f) => f.endsWith('.wasm'))).toEqual([]);
  });

  it('embeds the committed .wasm in the inline entry (the build is not stale)', () => {
    const committed = readFileSync(join(packages.core, 'wasm/pendula.wasm'));
    expect(embeddedIn(join(packages.core, 'dist/generated/wasm-inline.js')).equals(committed), 'run `npm run build`').toBe(true);
  });

  it('installs both tarballs in an empty project, @pendula/core once, from the tarball', (ctx) => {
    needInstall(ctx);
    const lock = JSON.parse(readFileSync(join(app, 'package-lock.json'), 'utf8')) as { packages: Record<string, { resolved?: string; version?: string }> };
    expect(lock.packages['node_modules/@pendula/core']?.resolved).toMatch(/^file:.*pendula-core-0\.1\.0\.tgz$/);
    expect(lock.packages['node_modules/@pendula/three']?.resolved).toMatch(/^file:.*pendula-three-0\.1\.0\.tgz$/);
    expect(lock.packages['node_modules/three']?.version).toBe(threeVersion);
    expect(Object.keys(lock.packages).filter((k) => k.endsWith('/@pendula/core'))).toEqual(['node_modules/@pendula/core']);
    // The installed module and the inline entry's embedded bytes are the committed file.
    const committed = readFileSync(join(packages.core, 'wasm/pendula.wasm'));
    expect(readFileSync(join(app, 'node_modules/@pendula/core/wasm/pendula.wasm')).equals(committed)).toBe(true);
    expect(embeddedIn(join(app, 'node_modules/@pendula/core/dist/generated/wasm-inline.js')).equals(committed)).toBe(true);
  });

  let main: Record<string, unknown> | undefined;
  it("runs through '@pendula/core' (the .wasm next to the package)", (ctx) => {
    needInstall(ctx);
    main = node('main.mjs', scenario('@pendula/core'));
    // A 10 cm push on a 50 cm bar: about 0.2 rad, nearly settled after Ts = 0.5 s (the core's own
    // suites test the band itself).
    const [a0, b0] = main.first as number[];
    expect(Math.hypot(a0!, b0!)).toBeGreaterThan(0.15);
    expect(Math.hypot(a0!, b0!)).toBeLessThan(0.25);
    const [a, b] = main.error as number[];
    expect(Math.hypot(a!, b!)).toBeGreaterThan(0); // not asleep yet: the numbers compared below are live
    expect(Math.hypot(a!, b!)).toBeLessThan(0.1 * (main.peak as number));
    expect((main.trace as string[]).length).toBe(30);
  });

  it("runs through '@pendula/core/inline' with no .wasm file, bit for bit the same", (ctx) => {
    needInstall(ctx);
    // Move the shipped file away: the inline entry must not need it.
    const wasm = join(app, 'node_modules/@pendula/core/wasm/pendula.wasm');
    expect(existsSync(wasm), 'the tarball ships wasm/pendula.wasm').toBe(true);
    renameSync(wasm, `${wasm}.away`);
    let inline: Record<string, unknown>;
    try {
      inline = node('inline.mjs', scenario('@pendula/core/inline'));
      // ... while the main entry cannot do without it (so the move did take effect).
      const r = run(process.execPath, ['main.mjs'], app);
      expect(r.status).not.toBe(0);
      expect(r.text).toContain('LOAD_FAILED');
    } finally {
      renameSync(`${wasm}.away`, wasm);
    }
    expect(main, 'the main entry ran first').toBeDefined();
    expect(inline.trace).toEqual(main!.trace); // every step's errors and rotations, as bits
    expect({ ...inline, entry: '' }).toEqual({ ...main, entry: '' });
    expect(existsSync(wasm)).toBe(true);
  });

  it("rigs a three.js Skeleton through '@pendula/three'", (ctx) => {
    needInstall(ctx);
    const out = node('rig.mjs', `
import * as THREE from 'three';
import { loadPendula } from '@pendula/core';
import { PendulumRig, VERSION } from '@pendula/three';
const bone = (name, y, parent) => { const b = new THREE.Bone(); b.name = name; b.position.set(0, y, 0); parent?.add(b); return b; };
const hips = bone('hips', 1);
const spine = bone('spine', 0.3, hips);
const neck = bone('neck', 0.3, spine);
const head = bone('head', 0.2, neck);
hips.updateMatrixWorld(true);
const skeleton = new THREE.Skeleton([hips, spine, neck, head]);
const world = (await loadPendula()).createWorld();
const rig = new PendulumRig(world, skeleton, { defaults: { settlingTime: 0.5, dampingRatio: 0.4 } });
const before = spine.quaternion.toArray();
rig.hitBone(neck, new THREE.Vector3(0.1, 0, 0));
rig.update(1 / 60);
console.log(JSON.stringify({
  version: VERSION, three: THREE.REVISION, bones: rig.bones.map((b) => b.name),
  before, spine: spine.quaternion.toArray(), hips: hips.quaternion.toArray(),
  head: head.getWorldPosition(new THREE.Vector3()).toArray(),
}));
`);
    expect(out.version).toBe('0.1.0');
    expect(out.three).toBe(threeVersion.split('.')[1]);
    expect(out.bones).toEqual(expect.arrayContaining(['hips', 'spine', 'neck']));
    expect(out.before).toEqual([0, 0, 0, 1]);
    expect(out.hips).toEqual([0, 0, 0, 1]); // the root is kinematic: it plays as authored
    const [x, y, z, w] = out.spine as number[];
    expect(Math.hypot(x!, y!, z!, w!)).toBeCloseTo(1, 6);
    expect(Math.abs(z!)).toBeGreaterThan(1e-4); // pushed along +X: the spine swings about Z
    const head = out.head as number[];
    expect(head.every(Number.isFinite)).toBe(true);
    expect(head[0]).toBeGreaterThan(0);
  });
});
