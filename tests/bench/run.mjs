// npm run bench: Pendula's core natively (C++ -O3) and in WASM (Node), and the peer
// (@pixiv/three-vrm-springbone) on the same scenes (SCENES.md), side by side, one process per
// engine and scene; then the adapter on a real character; then a scaling run. Prints a table,
// writes tests/bench/results.json and draws tests/bench/scaling.svg.
// A benchmark, not a test: nothing here asserts a time.
//
//   npm run bench                        (builds the packages first)
//   node tests/bench/run.mjs [--seconds S] [--repeat N] [--only name,name] [--no-scaling] [--baseline]
//   npm run bench -- --side-by-side [--only name,name] [--seconds S]   (WASM and the peer in one process, taking turns)
//   BENCH_SECONDS=3 npm run bench        (longer rows: steadier medians on a noisy machine)
//
// --baseline also copies the results to tests/bench/baseline-<machine>.json.
import { spawnSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { fileURLToPath } from 'node:url';
import { scalingChart } from './chart.mjs';
import { sceneByName } from './engine.mjs';
import { writeScene } from './scene-file.mjs';
import { SCALING_SIZES } from './scenes.mjs';

const root = fileURLToPath(new URL('../..', import.meta.url));
const here = fileURLToPath(new URL('.', import.meta.url));
const argv = process.argv.slice(2);
const flag = (name) => argv.includes(name);
const option = (name) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : undefined; };
const SECONDS = Number(option('--seconds') ?? process.env.BENCH_SECONDS ?? 1);
const only = option('--only')?.split(',');
// --repeat N: every cell N times, engines taking turns, keeping each engine's fastest median: on a
// shared machine noise only ever adds time, so the least disturbed run is the best estimate.
const REPEAT = Math.max(1, Number(option('--repeat') ?? 1));
const fastest = (runs) => runs.filter(Boolean).reduce((best, r) => (!best || r.median_us < best.median_us ? r : best), null);

// --side-by-side: Pendula's WASM core and the peer in one process, taking turns batch by batch
// (tests/bench/side-by-side.mjs), instead of a process per engine and scene.
if (flag('--side-by-side')) {
  const r = spawnSync(process.execPath, [`${here}side-by-side.mjs`, ...(only ?? []), '--seconds', String(Math.max(SECONDS, 0.1))], { cwd: root, stdio: 'inherit' });
  process.exit(r.status ?? 1);
}

const MAIN = ['octopus-145', 'octopus-reacting-145', 'character-92', 'bcn-54', 'cloth-1520', 'crowd-1000x100', 'scale-reacting-1000', 'scale-reacting-10000'];
const SCALING = flag('--no-scaling') ? [] : SCALING_SIZES.map((n) => `scale-${n}`);

/** Runs a command, returns its last stdout line as JSON (or null with the reason printed). */
function run(cmd, args, what) {
  const r = spawnSync(cmd, args, { cwd: root, encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.status !== 0) {
    console.error(`  ${what}: failed (${r.error?.message ?? `exit ${r.status}`})\n${(r.stderr ?? '').trim().split('\n').slice(-5).join('\n')}`);
    return null;
  }
  const line = r.stdout.trim().split('\n').pop();
  return line === 'null' ? null : JSON.parse(line);
}

// 1. The native benchmark, built as the tests are (cmake, -O3, the same float flags).
const nativeBin = `${root}build/bench/pendula_bench`;
let native = true;
for (const step of [
  ['cmake', ['-S', 'wasm', '-B', 'build/bench', '-DPENDULA_TESTS=OFF', '-DCMAKE_BUILD_TYPE=Release']],
  ['cmake', ['--build', 'build/bench', '--target', 'pendula_bench', '-j2']],
]) {
  const r = spawnSync(step[0], step[1], { cwd: root, encoding: 'utf8' });
  if (r.status !== 0) {
    console.error(`native benchmark not built (${r.error?.message ?? r.stderr.trim().split('\n').pop()}): the native column stays empty`);
    native = false;
    break;
  }
}
mkdirSync(`${root}build/bench/scenes`, { recursive: true });

/** Frames to check and warm up by size: the peer costs ~1 us per joint-step. */
function budget(joints, scene) {
  if (joints >= 30000) return { checkFrames: 10, warmup: 5 };
  if (joints >= 3000) return { checkFrames: Math.min(2 * scene.frames, 60), warmup: 50 };
  return { checkFrames: 2 * scene.frames, warmup: 300 };
}

const rows = [];
async function bench(name, { peer = true } = {}) {
  const scene = await sceneByName(name);
  const joints = scene.trees.reduce((n, t) => n + t.joints.length, 0) || 1520;
  const { checkFrames, warmup } = budget(joints, scene);
  const common = ['--seconds', String(SECONDS), '--warmup', String(warmup), '--check-frames', String(checkFrames)];
  const file = `${root}build/bench/scenes/${name}.txt`;
  writeFileSync(file, writeScene(scene));
  const row = { name, note: scene.note ?? '' };
  const runs = { native: [], wasm: [], peer: [] };
  for (let k = 0; k < REPEAT; k++) {
    if (native) runs.native.push(run(nativeBin, [file, ...common], `${name} native`));
    runs.wasm.push(run(process.execPath, [`${here}engine.mjs`, 'wasm', name, ...common], `${name} wasm`));
    if (peer && !scene.cloths?.length) runs.peer.push(run(process.execPath, [`${here}engine.mjs`, 'peer', name, ...common], `${name} peer`));
  }
  row.native = fastest(runs.native);
  row.wasm = fastest(runs.wasm);
  row.peer = runs.peer.filter(Boolean).reduce((best, r) => (!best || r.spring_direct_us < best.spring_direct_us ? r : best), null);
  row.joints = row.wasm?.joints ?? row.native?.joints ?? joints;
  row.same = row.native && row.wasm ? row.native.hash === row.wasm.hash : null;
  rows.push(row);
  print(row);
}

const f = (x, d = 1) => (x === undefined || x === null || Number.isNaN(x) ? '-' : x.toFixed(d));
const ratio = (a, b) => (a && b ? `${(a / b).toFixed(2)}x` : '-');
const header = `${'scene'.padEnd(17)} ${'joints'.padStart(7)} ${'react'.padStart(6)} | ${'WASM us'.padStart(9)} ${'p95'.padStart(8)} ${'ns/j'.padStart(6)} | ${'native us'.padStart(9)} ${'WASM/nat'.padStart(8)} ${'same'.padStart(4)} | ${'peer us'.padStart(9)} ${'ns/j'.padStart(6)} ${'peer/WASM'.padStart(9)} | ${'graph us'.padStart(8)}`;
function print(r) {
  const w = r.wasm?.median_us, n = r.native?.median_us, p = r.peer?.spring_direct_us;
  const react = r.wasm?.reacting === undefined ? '-' : `${f(100 * r.wasm.reacting)}%`;
  console.log(`${r.name.padEnd(17)} ${String(r.joints).padStart(7)} ${react.padStart(6)} | ${f(w, 2).padStart(9)} ${f(r.wasm?.p95_us, 1).padStart(8)} ${f(w && (w * 1000) / r.joints).padStart(6)} | ${f(n, 2).padStart(9)} ${ratio(w, n).padStart(8)} ${(r.same === null ? '-' : r.same ? 'yes' : 'NO').padStart(4)} | ${f(p, 1).padStart(9)} ${f(p && (p * 1000) / (r.peer?.springs ?? r.joints)).padStart(6)} ${ratio(p, w).padStart(9)} | ${f(r.peer?.scenegraph_us, 1).padStart(8)}`);
}

console.log(`\nPer frame, median of batches over >= ${SECONDS} s per cell${REPEAT > 1 ? `, the fastest of ${REPEAT} runs` : ''}. WASM/native: the core in Node over native C++ -O3;`);
console.log(`react: the share of joint-steps that integrate (a joint at rest on its animation or asleep does not; WASM's check frames);`);
console.log(`same: the two produced bit-identical outputs; peer: three-vrm-springbone's manager.update alone (ns per spring);`);
console.log(`graph: the peer's animation copy + three.js updateMatrixWorld for the same bones, the floor of any three.js solution.\n`);
console.log(header);
for (const name of MAIN) if (!only || only.includes(name)) await bench(name);

// 2. The adapter on a real character: capture + step + apply (with the bones' world matrices).
let adapter = null;
if (!only || only.includes('bcn-54-rig')) {
  const runs = Array.from({ length: REPEAT }, () => run(process.execPath, [`${here}adapter.mjs`, '--seconds', String(SECONDS)], 'adapter'));
  adapter = runs.filter(Boolean).reduce((best, r) => (!best || r.frame_us < best.frame_us ? r : best), null);
  if (adapter) {
    console.log(`\nBCN_Epileptic through PendulumRig (${adapter.joints} joints): full frame ${f(adapter.frame_us, 2)} us (capture ${f(adapter.capture_us, 2)}, step ${f(adapter.step_us, 2)}, apply + bone matrices ${f(adapter.apply_us, 2)}), p95 ${f(adapter.frame_p95_us, 2)} us;`);
    console.log(`  three.js updateMatrixWorld alone ${f(adapter.scenegraph_us, 2)} us (frame / graph ${ratio(adapter.frame_us, adapter.scenegraph_us)}); the peer's ${adapter.springs} springs ${f(adapter.peer_us, 2)} us (peer springs + graph over our frame + graph: ${ratio(adapter.peer_us + adapter.peer_scenegraph_us, adapter.frame_us + adapter.scenegraph_us)})`);
    console.log(`  with updateMatrices: false (the render's updateMatrixWorld does the matrices): frame ${f(adapter.lean_frame_us, 2)} us, + graph ${f(adapter.lean_scenegraph_us, 2)} us = ${ratio(adapter.lean_frame_us + adapter.lean_scenegraph_us, adapter.lean_scenegraph_us)} the graph alone; peer springs + graph over ours: ${ratio(adapter.peer_us + adapter.peer_scenegraph_us, adapter.lean_frame_us + adapter.lean_scenegraph_us)}`);
  }
}

// 3. Scaling: mini-characters of 10 joints, all awake, a hit every frame.
if (SCALING.length) {
  console.log(`\nScaling: ${SCALING_SIZES[0]} to ${SCALING_SIZES.at(-1)} joints (trees of 10, all awake, one hit per frame)\n`);
  console.log(header);
  for (const name of SCALING) if (!only || only.includes(name)) await bench(name);
}

/** A section that is a script of its own printing lines, then its JSON result (null if it failed). */
function section(title, script, args = []) {
  console.log(`\n${title} (tests/bench/${[script, ...args].join(' ')}):`);
  const r = spawnSync(process.execPath, [`${here}${script}`, ...args, '--seconds', String(2 * SECONDS)], { cwd: root, encoding: 'utf8', maxBuffer: 1 << 26 });
  const lines = (r.stdout ?? '').trim().split('\n');
  if (r.status !== 0) {
    console.error(`  ${script}: failed (exit ${r.status})\n${(r.stderr ?? '').trim().split('\n').slice(-5).join('\n')}`);
    return null;
  }
  const result = JSON.parse(lines.pop());
  for (const l of lines) console.log(l);
  return result;
}

// 4. VRM: Godette, Pendula's PendulaVRM against three-vrm's spring bones.
const vrm = !only || only.includes('vrm') ? section('VRM', 'vrm.mjs') : null;

// 5. The pool: a reacting crowd on this thread against worker_threads.
const pool = !only || only.includes('pool') ? section('WorldPool', 'pool.mjs') : null;
const poolCrowd = !only || only.includes('pool') ? section('WorldPool, the crowd', 'pool.mjs', ['--scene', 'crowd-1000x100']) : null;

// 6. results.json, the chart.
const cpu = os.cpus();
const machine = `${cpu[0]?.model?.trim() ?? 'unknown CPU'}, ${cpu.length} cores, ${Math.round(os.totalmem() / 2 ** 30)} GiB, ${os.platform()} ${os.arch()}, Node ${process.version}`;
const scenes = {};
for (const r of rows) {
  scenes[r.name] = {
    joints: r.joints,
    reacting: r.wasm?.reacting ?? null,
    wasm_us: r.wasm?.median_us ?? null,
    wasm_p95_us: r.wasm?.p95_us ?? null,
    native_us: r.native?.median_us ?? null,
    native_p95_us: r.native?.p95_us ?? null,
    peer_us: r.peer?.spring_direct_us ?? null,
    peer_frame_us: r.peer?.median_us ?? null,
    scenegraph_us: r.peer?.scenegraph_us ?? null,
    same_result: r.same,
    hash: r.wasm?.hash ?? r.native?.hash ?? null,
  };
}
if (adapter) {
  scenes['bcn-54-rig'] = {
    joints: adapter.joints, wasm_us: adapter.frame_us, wasm_p95_us: adapter.frame_p95_us, native_us: null,
    peer_us: adapter.peer_us, scenegraph_us: adapter.scenegraph_us,
    capture_us: adapter.capture_us, step_us: adapter.step_us, apply_us: adapter.apply_us, peer_scenegraph_us: adapter.peer_scenegraph_us,
    lean_frame_us: adapter.lean_frame_us, lean_scenegraph_us: adapter.lean_scenegraph_us,
  };
}
if (vrm) scenes['vrm-godette'] = { single: vrm.single, crowd: vrm.crowd, rates: vrm.rates };
if (pool) scenes[`pool-${pool.trees}x${pool.joints}`] = { joints: pool.trees * pool.joints, frame_ms: pool.ms };
if (poolCrowd) scenes['pool-crowd-1000x100'] = { frame_ms: poolCrowd.ms };
const results = { machine, date: new Date().toISOString(), command: `node tests/bench/run.mjs ${argv.join(' ')}`.trim(), seconds_per_cell: SECONDS, repeat: REPEAT, scenes };
writeFileSync(`${here}results.json`, `${JSON.stringify(results, null, 2)}\n`);
console.log(`\nwrote tests/bench/results.json (${machine})`);
if (flag('--baseline')) {
  const slug = `${(cpu[0]?.model ?? 'cpu').toLowerCase().replace(/\(r\)|\(tm\)|processor|cpu|@.*$/g, '').trim().replace(/[^a-z0-9]+/g, '-').replace(/^-|-$/g, '')}-${cpu.length}core`;
  writeFileSync(`${here}baseline-${slug}.json`, `${JSON.stringify(results, null, 2)}\n`);
  console.log(`wrote tests/bench/baseline-${slug}.json`);
}
const scaled = rows.filter((r) => r.name.startsWith('scale-'));
if (scaled.length >= 2) {
  const pts = (pick) => scaled.map((r) => [r.joints, pick(r)]).filter(([, y]) => y);
  writeFileSync(`${here}scaling.svg`, scalingChart([
    { label: 'Pendula, WASM in Node (core step)', color: '#1f77b4', points: pts((r) => r.wasm?.median_us) },
    { label: 'Pendula, native C++ -O3 (core step)', color: '#2ca02c', points: pts((r) => r.native?.median_us) },
    { label: 'three-vrm-springbone (manager.update)', color: '#d62728', points: pts((r) => r.peer?.spring_direct_us) },
    { label: 'three.js: animation copy + updateMatrixWorld (same bones)', color: '#999999', points: pts((r) => r.peer?.scenegraph_us) },
  ], { title: 'Time per step against joints (trees of 10, all awake)', machine }));
  console.log('wrote tests/bench/scaling.svg');
}
