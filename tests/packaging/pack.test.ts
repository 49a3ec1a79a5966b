// Packaging: what `npm pack` ships works in a fresh project, as a user installs it.
//
// Packs @pendula/core and @pendula/three (what `npm run build` left in dist/: `npm test` builds
// first), checks the file lists of `npm pack --dry-run --json` and of the tarballs and the
// package metadata, installs both tarballs with `three` and `@types/three` in one empty ESM
// project, and uses them there as users do:
// - plain Node scripts: the main entry (the .wasm found next to the package), the inline entry
//   (the embedded module, with the .wasm file moved away), a PendulumRig on a small Skeleton,
//   the two READMEs' runnable examples, examples/node-gltf.mjs on a .glb of the repository;
// - CommonJS `require()` of both packages (and Node's error where require(esm) is off);
// - the shipped types under a strict tsconfig (`lib: ["ES2022", "DOM"]`, `skipLibCheck: false`,
//   no @types/node), under `moduleResolution: "node"`, and with `using` where the lib has it;
//   the READMEs' TypeScript blocks compiled the same way; no `@internal` member in them;
// - bundles: esbuild (the default entry fails with a LOAD_FAILED that says what to do; /inline and
//   the documented file-loader recipe run), webpack 5 (the default entry as is, and /inline) and a
//   real `vite build` (an /inline-only build emits no .wasm; a default-entry build does), each run
//   in Node.
// Temp dirs are removed afterwards.
//
// `three` and `@types/three` come from the npm cache or the registry. When the install fails for
// want of a network (ENOTFOUND, EAI_AGAIN, ECONNREFUSED, ENETUNREACH) the tests that need it are
// skipped with a message, except under CI (CI set, not 'false'/'0'), where they fail.
import { spawn, spawnSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import ts from 'typescript';
import { afterAll, beforeAll, describe, expect, it, type TestContext } from 'vitest';

const TIMEOUT = 120_000;
const root = fileURLToPath(new URL('../..', import.meta.url));
const packages = { core: join(root, 'packages/core'), three: join(root, 'packages/three'), vrm: join(root, 'packages/vrm') } as const;
type Name = keyof typeof packages;
const versionOf = (name: string): string => (JSON.parse(readFileSync(join(root, 'node_modules', name, 'package.json'), 'utf8')) as { version: string }).version;
const threeVersion = versionOf('three');
const typesThreeVersion = versionOf('@types/three');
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
  return { core: byName('@pendula/core'), three: byName('@pendula/three'), vrm: byName('@pendula/vrm') };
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

/** Runs a script in the installed project (`args` after it); its whole stdout. */
function nodeText(file: string, source: string, args: string[] = []): string {
  writeFileSync(join(app, file), source);
  return ok(run(process.execPath, [file, ...args], app), `node ${file}`);
}

/** As run(), without blocking: the type checks run side by side (the machine has 2 cores). */
function runAsync(cmd: string, args: string[], cwd: string): Promise<Run> {
  return new Promise((resolve) => {
    const child = spawn(cmd, args, { cwd, env: childEnv() });
    let stdout = '', stderr = '';
    child.stdout.setEncoding('utf8').on('data', (d: string) => { stdout += d; });
    child.stderr.setEncoding('utf8').on('data', (d: string) => { stderr += d; });
    const timer = setTimeout(() => child.kill(), TIMEOUT - 10_000);
    child.on('error', (e) => { clearTimeout(timer); resolve({ status: null, stdout, stderr, text: `${String(e)}\n${stdout}\n${stderr}` }); });
    child.on('close', (code) => { clearTimeout(timer); resolve({ status: code, stdout, stderr, text: `\n${stdout}\n${stderr}` }); });
  });
}

/** The code blocks of a markdown text fenced as ```lang, in order. */
function codeBlocks(markdown: string, lang: string): string[] {
  return [...markdown.matchAll(/^```(\w*)\n([\s\S]*?)^```$/gm)].filter((m) => m[1] === lang).map((m) => m[2]!);
}

/** GitHub's anchor of a heading. */
function slug(heading: string): string {
  return heading.trim().toLowerCase().replace(/[^\p{L}\p{N} _-]/gu, '').replace(/ /g, '-');
}

/** The .d.ts files an entry's types reach: the entry and its relative imports, transitively. */
function reachedDeclarations(dist: string, entry: string): Map<string, string> {
  const seen = new Map<string, string>();
  const todo = [entry];
  while (todo.length) {
    const file = todo.pop()!;
    if (seen.has(file)) continue;
    const text = readFileSync(join(dist, file), 'utf8');
    seen.set(file, text);
    for (const m of text.matchAll(/(?:from\s+|import\(\s*)'(\.\.?\/[^']+)\.js'/g)) {
      todo.push(join(dirname(file), `${m[1]!}.d.ts`).replaceAll('\\', '/'));
    }
  }
  return seen;
}

/** True when the first declaration matching `line` (a regex over one line) has a doc comment. */
function documented(dts: string, line: RegExp): boolean {
  const lines = dts.split('\n');
  const i = lines.findIndex((l) => line.test(l));
  if (i < 0) throw new Error(`no declaration matches ${line}`);
  if (!/\*\/\s*$/.test(lines[i - 1] ?? '')) return false;
  for (let k = i - 1; k >= 0; k--) if (lines[k]!.includes('/*')) return lines[k]!.includes('/**');
  return false;
}

/** The names (values and types) a declaration file exports, as TypeScript sees them. */
function exportedNames(files: string[]): string[][] {
  const program = ts.createProgram(files, {
    strict: true, noEmit: true, types: [], lib: ['lib.es2022.d.ts', 'lib.dom.d.ts'],
    module: ts.ModuleKind.NodeNext, moduleResolution: ts.ModuleResolutionKind.NodeNext,
  });
  const checker = program.getTypeChecker();
  return files.map((f) => {
    const symbol = checker.getSymbolAtLocation(program.getSourceFile(f)!);
    if (!symbol) throw new Error(`${f}: not a module`);
    return checker.getExportsOfModule(symbol).map((e) => e.name).sort();
  });
}

/** A bundle's test program: loads the core the way `load` says, steps the scenario, prints JSON. */
const bundleApp = (imports: string, load: string): string => `
${imports}
let pendula;
try {
  pendula = await ${load};
} catch (e) {
  console.log(JSON.stringify({ code: e.code, message: e.message }));
  process.exit(3);
}
const world = pendula.createWorld();
const tree = world.addTree({
  joints: [{ parent: -1, offset: [0, 0, 0], tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 }],
  rootPosition: [0, 1, 0],
});
tree.perturb(0, [0.1, 0, 0]);
for (let i = 0; i < 30; i++) world.step(1 / 60);
console.log(JSON.stringify({ error: Array.from(tree.errors), rotation: Array.from(tree.outputRotations) }));
`;

/** Runs a built bundle with Node; the JSON it prints last, and its exit status. */
function runBundle(file: string): { status: number | null; out: Record<string, unknown> } {
  const r = run(process.execPath, [file], dirname(file));
  const last = r.stdout.trim().split('\n').pop() ?? '';
  let out: Record<string, unknown>;
  try { out = JSON.parse(last) as Record<string, unknown>; } catch { throw new Error(`${file} printed no JSON (exit ${r.status}):\n${r.text}`); }
  return { status: r.status, out };
}

/** The files under dir, relative, sorted. */
function filesUnder(dir: string): string[] {
  return readdirSync(dir, { recursive: true, withFileTypes: true }).filter((e) => e.isFile())
    .map((e) => relative(dir, join(e.parentPath, e.name)).replaceAll('\\', '/')).sort();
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
    const ws = ['-w', 'packages/core', '-w', 'packages/three', '-w', 'packages/vrm', '--ignore-scripts'];
    dryRun = parsePack(ok(run('npm', ['pack', ...ws, '--dry-run', '--json'], root), 'npm pack --dry-run'), 'npm pack --dry-run');
    packed = parsePack(ok(run('npm', ['pack', ...ws, '--json', '--pack-destination', tmp], root), 'npm pack'), 'npm pack');
    for (const name of ['core', 'three', 'vrm'] as const) {
      const listing = ok(run('tar', ['-tzf', join(tmp, packed[name].filename)], tmp), `tar -tzf ${packed[name].filename}`);
      tarList[name] = listing.split('\n').filter((l) => l && !l.endsWith('/')).map((l) => l.replace(/^package\//, ''));
    }
    console.log(
      `packaging: ${packed.core.filename} ${packed.core.size} B (unpacked ${packed.core.unpackedSize} B), ` +
        `${packed.three.filename} ${packed.three.size} B (unpacked ${packed.three.unpackedSize} B), ` +
        `${packed.vrm.filename} ${packed.vrm.size} B (unpacked ${packed.vrm.unpackedSize} B)`,
    );

    app = join(tmp, 'app');
    mkdirSync(app);
    writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'pendula-pack-test', private: true, type: 'module' }, null, 2));
    const r = run('npm', [
      'install', join(tmp, packed.core.filename), join(tmp, packed.three.filename), join(tmp, packed.vrm.filename), `three@${threeVersion}`, `@types/three@${typesThreeVersion}`,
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
    for (const name of ['core', 'three', 'vrm'] as const) {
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
    for (const f of ['wasm/pendula.wasm', 'dist/index.js', 'dist/inline.js', 'dist/inline.d.ts', 'dist/generated/wasm-inline.js', 'dist/pool.js', 'dist/pool.d.ts', 'dist/pool-worker.js']) expect(core).toContain(f);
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

  it("runs a WorldPool through '@pendula/core/pool' (its worker file next to it), bit for bit as a World", (ctx) => {
    needInstall(ctx);
    const r = node('pool.mjs', `
import { loadPendula } from '@pendula/core';
import { createWorldPool } from '@pendula/core/pool';
const pendula = await loadPendula();
const pool = await createWorldPool(pendula, { workers: 2 });
const world = pendula.createWorld();
const def = { joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.3 }, { parent: 0, offset: [0, -0.5, 0], tail: [0, -0.5, 0] }] };
const a = [pool.addTree(def), pool.addTree(def)], b = [world.addTree(def), world.addTree(def)];
a[1].perturb(1, [0.1, 0, 0]); b[1].perturb(1, [0.1, 0, 0]);
for (let f = 0; f < 30; f++) { await pool.step(1 / 60); world.step(1 / 60); }
const same = a.every((t, k) => t.tailPositions.every((v, i) => Object.is(v, b[k].tailPositions[i])));
console.log(JSON.stringify({ same, workers: a.map((t) => t.worker), moved: Math.abs(a[1].tailPositions[3]) }));
pool.dispose();
`);
    expect(r.same).toBe(true);
    expect(r.workers).toEqual([0, 1]);
    expect(r.moved as number).toBeGreaterThan(0.001);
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

  it('package.json: npm metadata, `types` then `default` conditions (import and require), prepack, /inline for legacy resolution, a changelog entry', () => {
    for (const name of ['core', 'three', 'vrm'] as const) {
      const pkg = JSON.parse(readFileSync(join(packages[name], 'package.json'), 'utf8')) as Record<string, unknown> & {
        exports: Record<string, string | Record<string, string>>; scripts: Record<string, string>; keywords: string[];
      };
      expect(pkg.repository, name).toEqual({ type: 'git', url: 'git+https://github.com/pendula/pendula.git', directory: `packages/${name}` });
      expect(pkg.homepage, name).toBe(`https://github.com/pendula/pendula/tree/main/packages/${name}#readme`);
      expect(pkg.bugs, name).toBe('https://github.com/pendula/pendula/issues');
      expect(pkg.keywords, name).toEqual(expect.arrayContaining(['animation', 'skeleton', 'physics', 'webassembly']));
      expect(pkg.license, name).toBe('MIT');
      expect(pkg.scripts.prepack, name).toBe('npm run build');
      for (const [sub, target] of Object.entries(pkg.exports)) {
        // TypeScript takes the first condition that matches: `types` first. `default` matches both
        // import and require (an `import`-only condition made require() fail with
        // ERR_PACKAGE_PATH_NOT_EXPORTED).
        if (typeof target !== 'string') expect(Object.keys(target), `${name} exports['${sub}']`).toEqual(['types', 'default']);
      }
    }
    const core = JSON.parse(readFileSync(join(packages.core, 'package.json'), 'utf8')) as { typesVersions: unknown; version: string };
    expect(core.typesVersions).toEqual({ '*': { inline: ['./dist/inline.d.ts'], pool: ['./dist/pool.d.ts'] } });
    // The packages are versioned together, and the changelog has an entry for the version.
    const three = JSON.parse(readFileSync(join(packages.three, 'package.json'), 'utf8')) as { version: string; dependencies: Record<string, string> };
    expect(three.version).toBe(core.version);
    expect(three.dependencies['@pendula/core']).toBe(core.version);
    const vrm = JSON.parse(readFileSync(join(packages.vrm, 'package.json'), 'utf8')) as { version: string; dependencies: Record<string, string> };
    expect(vrm.version).toBe(core.version);
    expect(vrm.dependencies).toEqual({ '@pendula/core': core.version, '@pendula/three': core.version });
    expect(readFileSync(join(root, 'CHANGELOG.md'), 'utf8')).toMatch(new RegExp(`^## ${core.version.replaceAll('.', '\\.')} `, 'm'));
  });

  it('the npm READMEs are whole pages: install, a minimal example, absolute links only', () => {
    const installs = { core: '\nnpm install @pendula/core\n', three: '\nnpm install @pendula/core @pendula/three three\n', vrm: '\nnpm install @pendula/core @pendula/three @pendula/vrm three\n' };
    for (const name of ['core', 'three', 'vrm'] as const) {
      const text = readFileSync(join(packages[name], 'README.md'), 'utf8');
      expect(text, name).toContain(installs[name]);
      expect(text, name).toMatch(/^## Minimal example$/m);
      expect(text, name).toContain('https://github.com/pendula/pendula#api-reference');
      expect(text, name).not.toMatch(/See the repository README/);
      // npm shows the README away from the repository: a relative link breaks there.
      const links = [...text.matchAll(/\]\(([^)\s]+)\)/g)].map((m) => m[1]!);
      expect(links.length, name).toBeGreaterThan(3);
      const anchors = new Set([...text.matchAll(/^#+ (.+)$/gm)].map((m) => slug(m[1]!)));
      for (const link of links) {
        if (link.startsWith('#')) expect(anchors, `${name}: ${link}`).toContain(link.slice(1));
        else expect(link, name).toMatch(/^https:\/\/(github\.com\/pendula\/pendula|www\.npmjs\.com\/package\/@pendula\/)/);
      }
    }
    // The section the LOAD_FAILED message points to (https://github.com/pendula/pendula/tree/main/packages/core#bundlers).
    expect(readFileSync(join(packages.core, 'README.md'), 'utf8')).toMatch(/^## Bundlers$/m);
  });

  it("runs the READMEs' examples as npm shows them: the core's, the adapter's headless one on a .glb, the VRM one on Godette", (ctx) => {
    needInstall(ctx);
    const readme = (name: Name): string => readFileSync(join(app, `node_modules/@pendula/${name}/README.md`), 'utf8');
    // The core's minimal example: a 10 cm push on a 50 cm bar (about 0.2 rad), back in the 5%
    // band after its settling time of 0.5 s.
    const lines = nodeText('readme-core.mjs', codeBlocks(readme('core'), 'js')[0]!).trim().split('\n');
    expect(lines.map((l) => /^t = ([\d.]+) s: /.exec(l)?.[1]), lines.join('\n')).toEqual(['0.02', '0.25', '0.50', '0.75']);
    const swing = lines.map((l) => Number(/swing ([\d.]+) rad$/.exec(l)?.[1]));
    const pushed = Math.asin(0.1 / 0.5);
    expect(swing[0]).toBeGreaterThan(0.9 * pushed);
    expect(swing[0]).toBeLessThanOrEqual(pushed);
    expect(swing[2]).toBeLessThanOrEqual(0.05 * pushed); // (printed to 4 decimals)
    expect(swing[3]).toBeLessThanOrEqual(0.05 * pushed);

    // The adapter's headless example reads character.glb from the working directory.
    copyFileSync(join(root, 'assets/ninja/ninja.glb'), join(app, 'character.glb'));
    const out = nodeText('readme-three.mjs', codeBlocks(readme('three'), 'js')[0]!).trim();
    const m = /^(\d+) bones pushed; settles in ([\d.]+) s\nsettled after 2 s: (true|false)$/.exec(out);
    expect(m, out).not.toBeNull();
    expect(Number(m![1])).toBeGreaterThan(0);
    expect(Number(m![2])).toBeGreaterThan(0); // a reaction under way after the hit ...
    expect(m![3]).toBe('true'); // ... and over two seconds later (the default settling time: 0.5 s)

    // The VRM package's headless example reads avatar.vrm: Godette's 16 spring joints and 4
    // colliders from the raw glTF (no three-vrm installed), a 3 cm push that moves the bone.
    copyFileSync(join(root, 'assets/vrm/Godette_vrm_v4.vrm'), join(app, 'avatar.vrm'));
    const vrm = nodeText('readme-vrm.mjs', codeBlocks(readme('vrm'), 'js')[0]!).trim();
    const v = /^(\d+) spring joints, (\d+) colliders; the pushed bone moved ([\d.]+) mm$/.exec(vrm);
    expect(v, vrm).not.toBeNull();
    expect([Number(v![1]), Number(v![2])]).toEqual([16, 4]);
    expect(Number(v![3])).toBeGreaterThan(0.5);
    expect(existsSync(join(app, 'node_modules/@pixiv/three-vrm')), 'three-vrm is optional: not installed here').toBe(false);
  });

  it('the shipped types compile strictly (lib ES2022 + DOM, skipLibCheck: false, no @types/node), under moduleResolution "node", and with `using`', async (ctx) => {
    needInstall(ctx);
    // Nothing in the project could supply what the libs lack.
    expect(existsSync(join(app, 'node_modules/@types/node'))).toBe(false);
    const dir = join(app, 'types');
    mkdirSync(dir, { recursive: true });
    const strict = {
      strict: true, exactOptionalPropertyTypes: true, noUncheckedIndexedAccess: true, noImplicitOverride: true,
      lib: ['ES2022', 'DOM'], target: 'ES2022', skipLibCheck: false, types: [], noEmit: true,
    };
    // The API of both packages; each @ts-expect-error must meet an error, so `any` types or a
    // leaked @internal member fail the check too.
    writeFileSync(join(dir, 'api.ts'), `
import { loadPendula, PendulaError, type JointDef, type Tree, type World } from '@pendula/core';
import { loadPendula as loadInline } from '@pendula/core/inline';
import { PendulumRig, PendulumRigHelper, type RigHit } from '@pendula/three';
import { Bone, Skeleton, Vector3 } from 'three';

const pendula = await loadPendula({ debug: false });
const world: World = pendula.createWorld({ integrator: 'exact' });
const joints: JointDef[] = [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5 }];
const tree: Tree = world.addTree({ joints });
tree.perturb(0, [0.1, 0, 0], { duration: 0.1 });
world.step(1 / 60);
const error: number = tree.errors[0] ?? 0;
// @ts-expect-error a time step is a number
world.step('1');
// @ts-expect-error no such option
pendula.createWorld({ integrater: 'exact' });
// @ts-expect-error @internal: not in the shipped types
world.heap;
// @ts-expect-error @internal
world.removeTree(tree);
// @ts-expect-error @internal
tree.alive();
const rig = new PendulumRig(world, new Skeleton([new Bone()]), { defaults: { dampingRatio: 0.4 } });
rig.hitBone(rig.bones[0]!, new Vector3(0.1, 0, 0));
const hit: RigHit | null = rig.lastHit;
const helper = new PendulumRigHelper(rig);
const other: World = (await loadInline()).createWorld();  // the same World type through either entry
if (error > 1) throw new PendulaError('INVALID_ARGUMENT', 'a swing of more than 1 rad');
void hit; void helper;
other.dispose();
tree.dispose();
world.dispose();
`);
    // Every TypeScript block of both READMEs, as npm shows them, in the same strict program.
    const readmeFiles: string[] = [];
    for (const name of ['core', 'three'] as const) {
      codeBlocks(readFileSync(join(app, `node_modules/@pendula/${name}/README.md`), 'utf8'), 'ts').forEach((code, i) => {
        const file = `readme-${name}-${i}.ts`;
        writeFileSync(join(dir, file), `${code}\nexport {};\n`);
        readmeFiles.push(file);
      });
    }
    expect(readmeFiles.length, 'the three README has a TypeScript example').toBeGreaterThan(0);
    // Legacy resolution (moduleResolution "node": no `exports`): /inline through typesVersions.
    writeFileSync(join(dir, 'node10.ts'), `
import { loadPendula, type World } from '@pendula/core/inline';
const world: World = (await loadPendula()).createWorld();
// @ts-expect-error a time step is a number
world.step('1');
export {};
`);
    // Where the lib has explicit resource management, World and Tree are Disposable.
    writeFileSync(join(dir, 'using.ts'), `
import { loadPendula } from '@pendula/core';
const pendula = await loadPendula();
{
  using world = pendula.createWorld();
  using tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0] }] });
  world.step(1 / 60);
  tree.perturb(0, [0.1, 0, 0]);
}
export {};
`);
    const configs = {
      'tsconfig.strict.json': { compilerOptions: { ...strict, module: 'NodeNext', moduleResolution: 'NodeNext' }, files: ['api.ts', ...readmeFiles] },
      'tsconfig.node10.json': { compilerOptions: { ...strict, module: 'ES2022', moduleResolution: 'node' }, files: ['node10.ts'] },
      'tsconfig.using.json': { compilerOptions: { ...strict, lib: ['ESNext', 'DOM'], module: 'NodeNext', moduleResolution: 'NodeNext' }, files: ['using.ts'] },
    };
    for (const [file, config] of Object.entries(configs)) writeFileSync(join(dir, file), JSON.stringify(config, null, 2));
    // (package.json of the app: type module, so NodeNext takes the files as ES modules.)
    const tsc = join(root, 'node_modules/typescript/bin/tsc');
    const results = await Promise.all(Object.keys(configs).map((file) => runAsync(process.execPath, [tsc, '-p', file, '--pretty', 'false'], dir)));
    Object.keys(configs).forEach((file, i) => expect(results[i]!.status, `tsc -p ${file}:\n${results[i]!.text}`).toBe(0));
  });

  it('the shipped declarations: no @internal member or link out of the package, the doc comments the issue found missing, one set of names for both core entries', () => {
    const files: string[] = [];
    for (const [name, entries] of [['core', ['index.d.ts', 'inline.d.ts', 'pool.d.ts']], ['three', ['index.d.ts']]] as const) {
      const dist = join(packages[name], 'dist');
      for (const entry of entries) {
        for (const [file, text] of reachedDeclarations(dist, entry)) {
          expect(dryRun[name].files.map((f) => f.path), `${name}: ${file} is shipped`).toContain(`dist/${file}`);
          files.push(`${name}/${file}`);
          expect(text, `${name}/dist/${file}`).not.toContain('@internal');
          expect(text, `${name}/dist/${file}`).not.toMatch(/DESIGN\.md/);
          expect(text, `${name}/dist/${file}: a relative link`).not.toMatch(/\]\((?!https:|#)/);
        }
      }
    }
    expect(files).toEqual(expect.arrayContaining(['core/world.d.ts', 'core/load.d.ts', 'core/cloth.d.ts', 'three/rig.d.ts', 'three/cloth.d.ts']));
    const rig = readFileSync(join(packages.three, 'dist/rig.d.ts'), 'utf8');
    expect(documented(rig, /^ {4}constructor\(world: World, target:/), 'the PendulumRig constructor').toBe(true);
    expect(documented(rig, /^export interface RigHit \{/), 'RigHit').toBe(true);
    const hitBody = /^export interface RigHit \{\n([\s\S]*?)^\}/m.exec(rig)![1]!;
    for (const member of ['point', 'direction', 'strength']) expect(documented(hitBody, new RegExp(`^ {4}(readonly )?${member}:`)), `RigHit.${member}`).toBe(true);
    const cloth = readFileSync(join(packages.core, 'dist/cloth.d.ts'), 'utf8');
    for (const count of ['vertexColumns', 'vertexRows']) expect(documented(cloth, new RegExp(`^ {4}readonly ${count}: number;`)), `Cloth.${count}`).toBe(true);

    // The inline entry lists index.ts's exports itself (not `export *`: see inline.ts): the same
    // names, values and types, as TypeScript sees them.
    const [main, inline] = exportedNames([join(packages.core, 'dist/index.d.ts'), join(packages.core, 'dist/inline.d.ts')]);
    expect(main).toContain('loadPendula');
    expect(main).toContain('Vec3');
    expect(inline).toEqual(main);
  });

  it('require() from CommonJS: both packages and both core entries; where require(esm) is off, Node names the fix and import() works', (ctx) => {
    needInstall(ctx);
    const canRequireEsm = (process.features as { require_module?: boolean }).require_module === true; // Node 20.19+, 22.12+
    writeFileSync(join(app, 'require.cjs'), `
const core = require('@pendula/core');
const inline = require('@pendula/core/inline');
const { PendulumRig } = require('@pendula/three');
const THREE = require('three');  // three's own CommonJS build: another copy than the ES one @pendula/three imports
(async () => {
  const world = (await core.loadPendula()).createWorld();
  const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0] }] });
  tree.perturb(0, [0.1, 0, 0]);
  world.step(1 / 60);
  const bone = (y, parent) => { const b = new THREE.Bone(); b.position.set(0, y, 0); parent?.add(b); return b; };
  const hips = bone(1), spine = bone(0.3, hips), neck = bone(0.3, spine);
  bone(0.2, neck);
  hips.updateMatrixWorld(true);
  const rig = new PendulumRig(world, hips);
  rig.hitBone(neck, new THREE.Vector3(0.1, 0, 0));
  rig.update(1 / 60);
  const other = (await inline.loadPendula()).createWorld();
  console.log(JSON.stringify({
    core: Object.keys(core).sort(), inline: Object.keys(inline).sort(),
    error: Array.from(tree.errors), spine: spine.quaternion.toArray(), inlineWorld: other.treeCount,
  }));
})().catch((e) => { console.error(e); process.exitCode = 1; });
`);
    const r = run(process.execPath, ['require.cjs'], app);
    if (canRequireEsm) {
      expect(r.status, r.text).toBe(0);
      const out = JSON.parse(r.stdout.trim().split('\n').pop()!) as { core: string[]; inline: string[]; error: number[]; spine: number[]; inlineWorld: number };
      expect(out.core).toEqual(expect.arrayContaining(['loadPendula', 'PendulaError', 'World', 'Tree', 'DEFAULT_JOINT_PARAMS']));
      expect(out.inline).toEqual(out.core);
      expect(out.error[0]).toBeGreaterThan(0.15);
      expect(Math.abs(out.spine[2]!)).toBeGreaterThan(1e-4); // the rig built from require()d three moved
      expect(out.inlineWorld).toBe(0);
    }
    // Node without require(esm) (before 20.19, or with the flag below): its own ERR_REQUIRE_ESM,
    // which names the fix, dynamic import(), and that fix works from CommonJS.
    const off = canRequireEsm ? ['--no-experimental-require-module'] : [];
    const refused = run(process.execPath, [...off, 'require.cjs'], app);
    expect(refused.status).not.toBe(0);
    expect(refused.stderr).toContain('ERR_REQUIRE_ESM');
    expect(refused.stderr).toMatch(/require\(\) of ES Module \S*@pendula[/\\]core\S* from \S*require\.cjs not supported/);
    expect(refused.stderr).toContain('dynamic import()');
    writeFileSync(join(app, 'import.cjs'), `
(async () => {
  const { loadPendula } = await import('@pendula/core');
  const { PendulumRig } = await import('@pendula/three');
  const world = (await loadPendula()).createWorld();
  console.log(JSON.stringify({ trees: world.treeCount, rig: typeof PendulumRig }));
})().catch((e) => { console.error(e); process.exitCode = 1; });
`);
    const imported = run(process.execPath, [...off, 'import.cjs'], app);
    expect(imported.status, imported.text).toBe(0);
    expect(JSON.parse(imported.stdout.trim())).toEqual({ trees: 0, rig: 'function' });
  });

  it("esbuild: the default entry's LOAD_FAILED says what to do; /inline, the file loader and a copied .wasm run", async (ctx) => {
    needInstall(ctx);
    const esbuild = await import('esbuild');
    const dir = join(app, 'esbuild');
    mkdirSync(join(dir, 'src'), { recursive: true });
    const apps = {
      default: bundleApp("import { loadPendula } from '@pendula/core';", 'loadPendula()'),
      inline: bundleApp("import { loadPendula } from '@pendula/core/inline';", 'loadPendula()'),
      // The README's recipe: esbuild copies the file (hashed) and gives its path.
      file: bundleApp("import wasmUrl from '@pendula/core/wasm/pendula.wasm';\nimport { loadPendula } from '@pendula/core';", 'loadPendula({ wasm: new URL(wasmUrl, import.meta.url) })'),
      // Any bundler: the file copied next to the bundle by hand.
      copied: bundleApp("import { loadPendula } from '@pendula/core';", "loadPendula({ wasm: new URL('./pendula.wasm', import.meta.url) })"),
    };
    const out: Record<string, string> = {};
    for (const [name, source] of Object.entries(apps)) {
      writeFileSync(join(dir, 'src', `${name}.js`), source);
      out[name] = join(dir, 'out', name);
      await esbuild.build({
        absWorkingDir: app, entryPoints: [join(dir, 'src', `${name}.js`)], outdir: out[name], bundle: true,
        platform: 'node', format: 'esm', outExtension: { '.js': '.mjs' }, loader: { '.wasm': 'file' }, logLevel: 'silent',
      });
    }
    copyFileSync(join(app, 'node_modules/@pendula/core/wasm/pendula.wasm'), join(out.copied!, 'pendula.wasm'));
    const committed = readFileSync(join(packages.core, 'wasm/pendula.wasm'));

    // The default entry looks for wasm/pendula.wasm beside the bundle, which esbuild did not copy.
    expect(filesUnder(out.default!)).toEqual(['default.mjs']);
    const failed = runBundle(join(out.default!, 'default.mjs'));
    expect(failed.status).toBe(3);
    expect(failed.out.code).toBe('LOAD_FAILED');
    const message = failed.out.message as string;
    expect(message).toContain(`from file://${join(out.default!, '..', 'wasm/pendula.wasm').replaceAll('\\', '/')}`);
    expect(message).toContain('ENOENT');
    expect(message).toContain("import { loadPendula } from '@pendula/core/inline'");
    expect(message).toContain('copy node_modules/@pendula/core/wasm/pendula.wasm to your output');
    expect(message).toContain("loadPendula({ wasm: new URL('./pendula.wasm', import.meta.url) })");
    expect(message).toContain('https://github.com/pendula/pendula/tree/main/packages/core#bundlers');

    expect(main, 'the main entry ran first').toBeDefined();
    for (const name of ['inline', 'file', 'copied'] as const) {
      const r = runBundle(join(out[name]!, `${name}.mjs`));
      expect(r.status, name).toBe(0);
      expect(r.out.error, name).toEqual(main!.error);
      expect(r.out.rotation, name).toEqual(main!.rotation);
    }
    expect(filesUnder(out.inline!)).toEqual(['inline.mjs']);
    const emitted = filesUnder(out.file!).filter((f) => f.endsWith('.wasm'));
    expect(emitted).toHaveLength(1);
    expect(readFileSync(join(out.file!, emitted[0]!)).equals(committed)).toBe(true);
  });

  it('webpack 5: the default entry as is (webpack emits the .wasm), /inline with no .wasm', async (ctx) => {
    needInstall(ctx);
    const webpack = createRequire(join(root, 'package.json'))('webpack') as typeof import('webpack');
    const dir = join(app, 'webpack');
    mkdirSync(join(dir, 'src'), { recursive: true });
    const committed = readFileSync(join(packages.core, 'wasm/pendula.wasm'));
    expect(main, 'the main entry ran first').toBeDefined();
    for (const entry of ['@pendula/core', '@pendula/core/inline']) {
      const name = entry.endsWith('inline') ? 'inline' : 'default';
      writeFileSync(join(dir, 'src', `${name}.js`), bundleApp(`import { loadPendula } from '${entry}';`, 'loadPendula()'));
      const outDir = join(dir, 'out', name);
      const stats = await new Promise<import('webpack').Stats>((resolve, reject) => {
        webpack({
          mode: 'production', context: app, entry: join(dir, 'src', `${name}.js`), target: 'node',
          output: { path: outDir, filename: `${name}.mjs`, module: true, chunkFormat: 'module' },
          optimization: { minimize: false },
          infrastructureLogging: { level: 'error' },
        }, (err: Error | null, s?: import('webpack').Stats) => (err || !s ? reject(err ?? new Error('webpack: no stats')) : resolve(s)));
      });
      // No warning either: a dynamic import() webpack cannot resolve would be one ("Critical dependency").
      expect(stats.hasErrors() || stats.hasWarnings(), `${name}: ${stats.toString('errors-warnings')}`).toBe(false);
      const wasm = filesUnder(outDir).filter((f) => f.endsWith('.wasm'));
      if (name === 'default') {
        expect(wasm).toHaveLength(1);
        expect(readFileSync(join(outDir, wasm[0]!)).equals(committed)).toBe(true);
      } else {
        expect(wasm).toEqual([]);
      }
      const r = runBundle(join(outDir, `${name}.mjs`));
      expect(r.status, name).toBe(0);
      expect(r.out.error, name).toEqual(main!.error);
    }
  });

  it('vite build: a build using only @pendula/core/inline emits no .wasm (and runs); a default-entry build emits it', async (ctx) => {
    needInstall(ctx);
    const dir = join(app, 'vite');
    const vite = join(root, 'node_modules/vite/bin/vite.js');
    expect(main, 'the main entry ran first').toBeDefined();
    const builds: Record<string, { out: string; run: Promise<Run> }> = {};
    for (const entry of ['@pendula/core/inline', '@pendula/core']) {
      const name = entry.endsWith('inline') ? 'inline' : 'default';
      const project = join(dir, name);
      mkdirSync(project, { recursive: true });
      writeFileSync(join(project, 'main.js'), bundleApp(`import { loadPendula } from '${entry}';`, 'loadPendula()'));
      // A JavaScript entry (no index.html, so nothing needs a DOM) and relative asset URLs: the
      // build runs in Node as it would on a page.
      writeFileSync(join(project, 'vite.config.js'), `export default {
  base: './',
  build: { target: 'es2022', rollupOptions: { input: ${JSON.stringify(join(project, 'main.js'))}, output: { entryFileNames: 'main.js' } } },
};\n`);
      const out = join(dir, 'out', name);
      builds[name] = { out, run: runAsync(process.execPath, [vite, 'build', project, '--outDir', out, '--emptyOutDir', '--logLevel', 'warn'], app) };
    }
    const committed = readFileSync(join(packages.core, 'wasm/pendula.wasm'));
    for (const [name, { out, run: build }] of Object.entries(builds)) {
      const b = await build;
      expect(b.status, `vite build (${name}):\n${b.text}`).toBe(0);
      const files = filesUnder(out);
      const wasm = files.filter((f) => f.endsWith('.wasm'));
      if (name === 'inline') {
        expect(wasm, files.join(', ')).toEqual([]);
        expect(readFileSync(join(out, 'main.js'), 'utf8')).toContain(committed.subarray(0, 30).toString('base64'));
      } else {
        expect(wasm, files.join(', ')).toHaveLength(1);
        expect(readFileSync(join(out, wasm[0]!)).equals(committed)).toBe(true);
      }
      const r = runBundle(join(out, 'main.js'));
      expect(r.status, name).toBe(0);
      expect(r.out.error, name).toEqual(main!.error);
    }
  });

  it('examples/node-gltf.mjs: a .glb through GLTFLoader.parse in Node, rigged, hit and back on its animation', (ctx) => {
    needInstall(ctx);
    copyFileSync(join(root, 'examples/node-gltf.mjs'), join(app, 'node-gltf.mjs'));
    for (const glb of ['assets/bcn/BCN_Epileptic.glb', 'assets/ninja/ninja.glb']) {
      const lines = ok(run(process.execPath, ['node-gltf.mjs', join(root, glb)], app), `node node-gltf.mjs ${glb}`).trim().split('\n');
      const out = JSON.parse(lines[lines.length - 1]!) as { bones: number; pushed: number; peakDegrees: number; afterDegrees: number };
      expect(out.bones, glb).toBeGreaterThan(10);
      expect(out.pushed, glb).toBeGreaterThan(0);
      expect(out.peakDegrees, glb).toBeGreaterThan(5); // the hit deviated the body ...
      expect(out.afterDegrees, glb).toBeLessThan(0.05 * out.peakDegrees); // ... and it came back onto the clip
    }
  });
});
