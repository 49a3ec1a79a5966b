// Self-check of the benchmark scenes (not a vitest test): node tests/bench/check-scenes.mjs [--quick]
// For every scene: builds it, checks its joint count and its data (lengths, sorted events, unit
// quaternions, no -0), round-trips it through the text file (writeScene/readScene, exact to the
// bit), runs a few frames in WASM from the object and from the parsed text (same hash), and, on
// a few scenes (each in a child process), checks that the frame loop allocates nothing. Exits 1
// on any failure.
// --quick skips the scenes over 30,000 joints.
import { spawnSync } from 'node:child_process';
import { Session } from 'node:inspector/promises';
import { fileURLToPath } from 'node:url';
import { DEFAULT_JOINT_PARAMS, DEFAULT_WORLD_OPTIONS, loadPendula } from '../../packages/core/dist/index.js';
import { CLOTH_DEFAULTS, COLLIDER_DEFAULTS, JOINT_DEFAULTS, readScene, WORLD_DEFAULTS, writeScene } from './scene-file.mjs';
import { buildScene, REACTING_SIZES, SCALING_SIZES, SCENE_NAMES } from './scenes.mjs';
import { createReplay } from './wasm.mjs';

const quick = process.argv.includes('--quick');
const EXPECTED_JOINTS = {
  'octopus-145': 145, 'octopus-reacting-145': 145, 'character-92': 92, 'colliders-292': 292, 'crowd-1000x100': 100000, 'cloth-1520': 1520,
  ...Object.fromEntries(SCALING_SIZES.map((n) => [`scale-${n}`, n])),
  ...Object.fromEntries(REACTING_SIZES.map((n) => [`scale-reacting-${n}`, n])),
};
const FRAMES = 10;  // per WASM run

let failures = 0;
function check(ok, message) {
  if (!ok) { failures++; console.log(`  FAIL ${message}`); }
  return ok;
}

/** Deep equality with Object.is on numbers (so -0 != 0, NaN == NaN); typed arrays by type and content. */
function same(a, b, path, out) {
  if (typeof a === 'number' || typeof b === 'number') {
    if (!Object.is(a, b)) out.push(`${path}: ${a} != ${b}`);
    return;
  }
  if (ArrayBuffer.isView(a) || ArrayBuffer.isView(b)) {
    if (a?.constructor !== b?.constructor || a.length !== b.length) { out.push(`${path}: ${a?.constructor?.name}(${a?.length}) != ${b?.constructor?.name}(${b?.length})`); return; }
    for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) { out.push(`${path}[${i}]: ${a[i]} != ${b[i]}`); return; }
    return;
  }
  if (Array.isArray(a) || Array.isArray(b)) {
    if (!Array.isArray(a) || !Array.isArray(b) || a.length !== b.length) { out.push(`${path}: length ${a?.length} != ${b?.length}`); return; }
    for (let i = 0; i < a.length && out.length < 5; i++) same(a[i], b[i], `${path}[${i}]`, out);
    return;
  }
  if (a !== null && typeof a === 'object' && b !== null && typeof b === 'object') {
    for (const k of new Set([...Object.keys(a), ...Object.keys(b)])) same(a[k], b[k], `${path}.${k}`, out);
    return;
  }
  if (a !== b) out.push(`${path}: ${a} != ${b}`);
}

/** The scene with every default filled in and `note` dropped: what an engine sees. */
function normalised(scene) {
  const fill = (o, d) => ({ ...d, ...o });
  return {
    name: scene.name, dt: scene.dt, frames: scene.frames,
    world: fill(scene.world, WORLD_DEFAULTS),
    clips: scene.clips,
    trees: scene.trees.map((t) => ({
      rootPosition: t.rootPosition, clip: t.clip, phase: t.phase,
      joints: t.joints.map((j) => ({ ...JOINT_DEFAULTS, offset: [0, 0, 0], ...j })),
    })),
    events: scene.events,
    cloths: scene.cloths.map((c) => ({ options: fill(c.options, CLOTH_DEFAULTS), pokes: c.pokes })),
    colliders: (scene.colliders ?? []).map((c) => ({ tree: c.tree, joint: c.joint, options: fill(c.options, COLLIDER_DEFAULTS) })),
  };
}

function validate(scene) {
  const F = scene.frames;
  check(/^[a-z0-9-]+$/.test(scene.name), `bad name ${scene.name}`);
  check(Number.isInteger(F) && F > 0, `frames ${F}`);
  scene.clips.forEach((clip, k) => {
    check(clip.rotations instanceof Float32Array && clip.rotations.length === F * clip.joints * 4, `clip ${k}: rotations`);
    check(clip.root instanceof Float64Array && clip.root.length === F * 7, `clip ${k}: root`);
    let worst = 0;
    for (let i = 0; i < clip.rotations.length; i += 4) {
      const r = clip.rotations;
      worst = Math.max(worst, Math.abs(Math.hypot(r[i], r[i + 1], r[i + 2], r[i + 3]) - 1));
    }
    for (let c = 0; c < F; c++) {
      const r = clip.root, i = 7 * c + 3;
      worst = Math.max(worst, Math.abs(Math.hypot(r[i], r[i + 1], r[i + 2], r[i + 3]) - 1));
    }
    check(worst < 1e-6, `clip ${k}: a quaternion of norm 1 +- ${worst}`);
  });
  scene.trees.forEach((t, i) => {
    if (t.clip !== -1) check(scene.clips[t.clip]?.joints === t.joints.length, `tree ${i}: clip ${t.clip} does not fit its ${t.joints.length} joints`);
    check(Number.isInteger(t.phase) && t.phase >= 0 && t.phase < F, `tree ${i}: phase ${t.phase}`);
    if (i === 0 || t.joints !== scene.trees[i - 1].joints) {
      t.joints.forEach((j, k) => check(Number.isInteger(j.parent) && j.parent >= -1 && j.parent < k, `tree ${i} joint ${k}: parent ${j.parent}`));
    }
  });
  let prev = 0;
  for (const e of scene.events) {
    check(e.frame >= prev && e.frame < F, `event at frame ${e.frame}: unsorted or outside the cycle`);
    prev = e.frame;
    check(scene.trees[e.tree] && e.joint >= 0 && e.joint < scene.trees[e.tree].joints.length, `event on tree ${e.tree} joint ${e.joint}`);
  }
  for (const c of scene.cloths) for (const p of c.pokes) check(p.frame >= 0 && p.frame < F, `poke at frame ${p.frame}`);
  // No -0 anywhere (scenes.mjs scrubs them: a reader that loses the sign replays the same scene).
  const negative = [];
  const walk = (v, path) => {
    if (negative.length > 3) return;
    if (typeof v === 'number') { if (Object.is(v, -0)) negative.push(path); return; }
    if (ArrayBuffer.isView(v)) { for (let i = 0; i < v.length; i++) if (Object.is(v[i], -0)) { negative.push(`${path}[${i}]`); return; } return; }
    if (v && typeof v === 'object') for (const [k, x] of Object.entries(v)) walk(x, `${path}.${k}`);
  };
  const seen = new Set();
  walk({ ...scene, trees: [] }, 'scene');
  scene.trees.forEach((t, i) => { walk(t.rootPosition, `trees[${i}].rootPosition`); if (!seen.has(t.joints)) { seen.add(t.joints); walk(t.joints, `trees[${i}].joints`); } });
  check(negative.length === 0, `-0 at ${negative.join(', ')}`);
}

/**
 * Sampled bytes allocated by `frame` over n calls after a warm-up (V8's sampling heap profiler, as
 * tests/allocations.ts), up to 3 measurements (code that V8 optimises late boxes doubles for a
 * while; a real allocation per frame shows in every one). Cloth.poke of @pendula/core allocates
 * on its own (Math.hypot, in packages/core): its subtree is counted apart, as `core`.
 */
async function allocations(frame, n, warmup) {
  const session = new Session();
  session.connect();
  await session.post('HeapProfiler.enable');
  let f = 0;
  const run = (count) => { for (let i = 0; i < count; i++) frame(f++); };
  run(warmup);
  let best;
  for (let m = 0; m < 3 && !(best?.bytes < n); m++) {
    await session.post('HeapProfiler.startSampling', { samplingInterval: 32, includeObjectsCollectedByMajorGC: true, includeObjectsCollectedByMinorGC: true });
    run(n);
    const { profile } = await session.post('HeapProfiler.stopSampling');
    const found = { bytes: 0, core: 0, stacks: [] };
    const walk = (node, inside, poke, path) => {
      const here = `${node.callFrame.functionName || '(anonymous)'} ${node.callFrame.url.replace(/^.*\//, '')}:${node.callFrame.lineNumber + 1}`;
      const below = inside || node.callFrame.functionName === 'run';
      const inPoke = poke || (node.callFrame.functionName === 'poke' && node.callFrame.url.endsWith('/cloth.js'));
      if (below && node.selfSize > 0) {
        if (inPoke) found.core += node.selfSize;
        else { found.bytes += node.selfSize; found.stacks.push(`${node.selfSize} B ${[...path, here].slice(-4).join(' > ')}`); }
      }
      for (const c of node.children) walk(c, below, inPoke, [...path, here]);
    };
    walk(profile.head, false, false, []);
    if (!best || found.bytes < best.bytes) best = found;
  }
  session.disconnect();
  best.stacks = best.stacks.slice(0, 3);
  return best;
}

const ALLOCATION_SCENES = ['octopus-145', 'character-92', 'cloth-1520', 'scale-1000'];

// Child mode: node check-scenes.mjs --allocations <scene> prints { bytes, core, stacks }.
if (process.argv[2] === '--allocations') {
  const replay = createReplay(await loadPendula(), buildScene(process.argv[3]));
  console.log(JSON.stringify(await allocations(replay.frame, 5000, 5000)));
  replay.dispose();
  process.exit(0);
}

// The defaults that scene-file.mjs spells out are the package's.
{
  const out = [];
  same({ ...WORLD_DEFAULTS }, { ...DEFAULT_WORLD_OPTIONS }, 'WORLD_DEFAULTS', out);
  same({ ...JOINT_DEFAULTS }, { ...DEFAULT_JOINT_PARAMS }, 'JOINT_DEFAULTS', out);
  check(out.length === 0, `defaults differ from @pendula/core: ${out.join('; ')}`);
}

const pendula = await loadPendula();

// CLOTH_DEFAULTS are addCloth's: the same sheet with the defaults spelled out hashes the same.
{
  const cloth = buildScene('cloth-1520');
  const spelled = { ...cloth, cloths: [{ ...cloth.cloths[0], options: { ...CLOTH_DEFAULTS } }] };
  const hashes = [cloth, spelled].map((s) => {
    const r = createReplay(pendula, s);
    for (let f = 0; f < 70; f++) r.frame(f);
    const h = r.hash();
    r.dispose();
    return h;
  });
  check(hashes[0] === hashes[1], `CLOTH_DEFAULTS are not addCloth's defaults (hash ${hashes[0]} vs ${hashes[1]})`);
}

for (const name of SCENE_NAMES) {
  const expected = EXPECTED_JOINTS[name];
  if (quick && expected > 30000) { console.log(`${name}: skipped (--quick)`); continue; }
  const failed = failures;
  const t0 = performance.now();
  const scene = buildScene(name);
  check(scene.name === name, `built scene is named ${scene.name}`);
  validate(scene);

  // Round trip through the text, exact.
  const text = writeScene(scene);
  const back = readScene(text);
  check(writeScene(back) === text, 'writeScene(readScene(text)) !== text');
  const diffs = [];
  same(normalised(back), normalised(scene), 'scene', diffs);
  check(diffs.length === 0, `round trip differs: ${diffs.join('; ')}`);

  // A few frames in WASM, from the object and from the text: the same hash.
  const hashes = [];
  let joints = 0, stats;
  for (const s of [scene, back]) {
    const r = createReplay(pendula, s);
    for (let f = 0; f < FRAMES; f++) r.frame(f);
    hashes.push(r.hash());
    joints = r.joints;
    stats = r.world.stats();
    r.dispose();
  }
  check(joints === expected, `${joints} joints, expected ${expected}`);
  check(hashes[0] === hashes[1], `hash from the object ${hashes[0]} != from the text ${hashes[1]}`);
  check(stats.substeps >= 1, 'the last step ran no substep');

  let alloc = '';
  if (ALLOCATION_SCENES.includes(name)) {
    // In a process of its own: what V8 makes of the core's code depends on what ran before (a
    // process that replayed other scenes may end up boxing numbers in @pendula/core's
    // setRootTransform), and a benchmark run of one scene is a process of its own too.
    const child = spawnSync(process.execPath, [fileURLToPath(import.meta.url), '--allocations', name], { encoding: 'utf8' });
    const found = child.status === 0 ? JSON.parse(child.stdout.trim().split('\n').pop()) : null;
    if (check(found !== null, `allocation check failed to run: ${child.stderr}`)) {
      // Under 1 byte per frame (as the repository's allocation tests): one object per frame is over 16.
      check(found.bytes < 5000, `the frame loop allocated ${found.bytes} B over 5,000 frames: ${found.stacks.join(' | ')}`);
      alloc = `, ${found.bytes} B allocated over 5,000 frames${found.core ? ` (+ ${found.core} B in @pendula/core's Cloth.poke)` : ''}`;
    }
  }
  const mb = (text.length / 1e6).toFixed(2);
  console.log(`${failures === failed ? 'ok  ' : 'FAIL'} ${name}: ${joints} joints, ${scene.trees.length} trees, ${scene.clips.length} clips, ${scene.events.length} events/cycle, F = ${scene.frames}, text ${mb} MB, hash after ${FRAMES} frames ${hashes[0]}${alloc} (${(performance.now() - t0).toFixed(0)} ms)`);
}

console.log(failures ? `\n${failures} failure(s)` : '\nall scenes ok');
process.exit(failures ? 1 : 0);
