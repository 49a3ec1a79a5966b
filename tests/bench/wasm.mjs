// Replays a benchmark scene (tests/bench/SCENES.md) over @pendula/core in Node: the spec's frame loop,
// result hash and timing.
//
//   import { runWasm } from './wasm.mjs';
//   const r = await runWasm(buildScene('character-92'), { seconds: 1 });
//   // { engine: 'wasm', name, joints, frames_timed, median_us, p95_us, reacting, hash }
//
// CLI: node tests/bench/wasm.mjs <scene-name | scene-file.txt> [--seconds S] [--check-frames N] [--warmup N] [--batch-roots]
//   prints the JSON result line. Scene files are the text of tests/bench/scene-file.mjs.
//   --batch-roots (option batchRoots): the animated trees' root transforms go in one
//   world.setRootTransforms call a frame instead of one tree.setRootTransform per tree (the same
//   hash). --world key=value (repeatable) sets a world option over the scene's: --world
//   fineSteps=false, --world coupling=joint.
//
// World construction (the same in every engine): createWorld(scene.world); then every tree in
// order, addTree({ joints, rootPosition }) (root rotation identity, local rotations identity);
// then every cloth in order, addCloth(options). The frame loop sets the animated trees' inputs
// every frame, so the creation pose matters only for trees without a clip.
//
// The hot loop allocates nothing: clip frames are subarray views made once, vectors (plain arrays
// of doubles) and option objects are preallocated, and the trees' local-rotation views are kept and fetched again
// through their getters when the WASM memory grew (which detaches the old ones: length 0).
import { existsSync, readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { pathToFileURL } from 'node:url';
import { loadPendula } from '../../packages/core/dist/index.js';
import { medianP95 } from './stats.mjs';

/**
 * A plain array of doubles (V8's PACKED_DOUBLE_ELEMENTS, even for integer values) holding v: the
 * kind of array the core's vector inputs see from every other caller (three's rigs, literals), so
 * that its element loads stay polymorphic over few array kinds and never box a number.
 */
function doubles(v) {
  const out = Array.from(v, () => 0.5);  // doubles first: the array is of double kind from the start
  for (let i = 0; i < v.length; i++) out[i] = v[i];
  return out;
}

/** Joints of a scene: its trees' and its cloths' pendulums (these need the world: pass counts). */
function treeJoints(scene) {
  let n = 0;
  for (const t of scene.trees) n += t.joints.length;
  return n;
}

/**
 * The frame function of the spec's loop over the replay's preallocated state `s`. Each replay gets
 * its own copy of this code (freshFrameFactory): V8 shares type feedback and optimised code among
 * the closures of one function literal, so that the scenes run before would otherwise shape the
 * code of this one (another scene's array kinds deoptimise it, and it may come back boxing
 * numbers). A fresh copy makes an in-process run of a scene as a run in a process of its own.
 */
function frameFactory(s) {
  const {
    F, dt, world, A, animTrees, animPhase, animInput, animFrames, animRoot, animBase, animRootRotation, position,
    eventFirst, eventTree, eventJoint, eventDelta, eventOptions, K, cloths, pokeFirst, pokePoint, pokeDelta, pokeRadius, roots,
  } = s;
  return frame;

  function frame(f) {
    const c = f % F;
    // 1. Animation: local rotations and root transform of every tree with a clip.
    for (let a = 0; a < A; a++) {
      const tree = animTrees[a];
      let k = c + animPhase[a];
      if (k >= F) k -= F;
      let input = animInput[a];
      if (input.length === 0) input = animInput[a] = tree.localRotations;
      input.set(animFrames[a][k]);
      const root = animRoot[a], r = 7 * k, b = 3 * a;
      if (roots) {  // batchRoots: into one array, set below in one call
        const q = animRootRotation[a][k], o = 7 * a;
        roots[o] = animBase[b] + root[r];
        roots[o + 1] = animBase[b + 1] + root[r + 1];
        roots[o + 2] = animBase[b + 2] + root[r + 2];
        roots[o + 3] = q[0]; roots[o + 4] = q[1]; roots[o + 5] = q[2]; roots[o + 6] = q[3];
        continue;
      }
      position[0] = animBase[b] + root[r];
      position[1] = animBase[b + 1] + root[r + 1];
      position[2] = animBase[b + 2] + root[r + 2];
      tree.setRootTransform(position, animRootRotation[a][k]);
    }
    if (roots) world.setRootTransforms(animTrees, roots);
    // 2. Events of this cycle frame, in array order.
    for (let e = eventFirst[c], end = eventFirst[c + 1]; e < end; e++) {
      eventTree[e].perturb(eventJoint[e], eventDelta[e], eventOptions[e]);
    }
    // 3. Pokes.
    for (let k = 0; k < K; k++) {
      const first = pokeFirst[k];
      for (let p = first[c], end = first[c + 1]; p < end; p++) cloths[k].poke(pokePoint[k][p], pokeDelta[k][p], pokeRadius[k][p]);
    }
    // 4. Step; 5. the cloths' vertex blend.
    world.step(dt);
    for (let k = 0; k < K; k++) cloths[k].update();
  }
}

let copies = 0;
/** A new copy of frameFactory (new code, new feedback; the unique sourceURL defeats the eval cache). */
function freshFrameFactory() {
  return (0, eval)(`'use strict';\n(${frameFactory.toString()})\n//# sourceURL=bench-frame-${++copies}.js`);
}

/**
 * Builds the scene's world and returns the frame function of the spec's loop.
 * frame(f) runs frame f (cycle frame f % F); hash() is the spec's FNV-1a of the outputs.
 */
export function createReplay(pendula, scene, { batchRoots = false } = {}) {
  const F = scene.frames, dt = scene.dt;
  if (!(Number.isInteger(F) && F > 0)) throw new Error(`scene ${scene.name}: frames must be a positive integer, got ${F}`);
  const world = pendula.createWorld(scene.world ?? {});
  const trees = scene.trees.map((t) => world.addTree({ joints: t.joints, rootPosition: t.rootPosition }));
  const cloths = scene.cloths.map((c) => world.addCloth(c.options ?? {}));
  // Colliders after the cloths (as wasm/bench/bench.cc): riding on a tree's joint, or in the world.
  for (const c of scene.colliders ?? []) {
    world.addCollider({ ...c.options, ...(c.tree >= 0 ? { tree: trees[c.tree], joint: c.joint } : {}) });
  }

  // Clip frames: per clip, per cycle frame k, a view of its n quaternions and of its root rotation.
  const clipRotations = scene.clips.map((clip) => {
    const per = clip.joints * 4;
    if (clip.rotations.length !== F * per) throw new Error(`scene ${scene.name}: a clip of ${clip.joints} joints needs ${F * per} rotation numbers`);
    const rotations = clip.rotations instanceof Float32Array ? clip.rotations : Float32Array.from(clip.rotations);
    return Array.from({ length: F }, (_, k) => rotations.subarray(k * per, (k + 1) * per));
  });
  const clipRoots = scene.clips.map((clip) => (clip.root instanceof Float64Array ? clip.root : Float64Array.from(clip.root)));
  const clipRootRotations = clipRoots.map((root) => Array.from({ length: F }, (_, k) => doubles(root.subarray(k * 7 + 3, k * 7 + 7))));

  // The animated trees, in tree order.
  const animated = [];
  scene.trees.forEach((t, i) => {
    if (t.clip === -1) return;
    const clip = scene.clips[t.clip];
    if (!clip) throw new Error(`scene ${scene.name}: tree ${i} plays clip ${t.clip}, which does not exist`);
    if (clip.joints !== t.joints.length) throw new Error(`scene ${scene.name}: tree ${i} has ${t.joints.length} joints but clip ${t.clip} has ${clip.joints}`);
    if (!(Number.isInteger(t.phase) && t.phase >= 0)) throw new Error(`scene ${scene.name}: tree ${i} has phase ${t.phase}`);
    animated.push(i);
  });
  const A = animated.length;
  const animTrees = animated.map((i) => trees[i]);
  const animPhase = Int32Array.from(animated, (i) => scene.trees[i].phase % F);
  const animFrames = animated.map((i) => clipRotations[scene.trees[i].clip]);
  const animRoot = animated.map((i) => clipRoots[scene.trees[i].clip]);
  const animRootRotation = animated.map((i) => clipRootRotations[scene.trees[i].clip]);
  const animBase = new Float64Array(3 * A);
  animated.forEach((i, a) => { const p = scene.trees[i].rootPosition; animBase[3 * a] = p[0]; animBase[3 * a + 1] = p[1]; animBase[3 * a + 2] = p[2]; });
  const position = doubles([0, 0, 0]);
  // The trees' local-rotation views, fetched again (through the getter) only when detached: a
  // growth of the WASM memory detaches the old buffer, and a detached view has length 0.
  const animInput = animTrees.map((t) => t.localRotations);

  // Events and pokes by cycle frame: [first[c], first[c + 1]) in array order.
  const byFrame = (list, what) => {
    const first = new Int32Array(F + 1);
    let prev = 0;
    for (const e of list) {
      if (!(Number.isInteger(e.frame) && e.frame >= 0 && e.frame < F)) throw new Error(`scene ${scene.name}: ${what} at frame ${e.frame}, outside [0, ${F})`);
      if (e.frame < prev) throw new Error(`scene ${scene.name}: ${what}s are not sorted by frame`);
      prev = e.frame;
      first[e.frame + 1]++;
    }
    for (let c = 0; c < F; c++) first[c + 1] += first[c];
    return first;
  };
  const events = scene.events;
  const eventFirst = byFrame(events, 'event');
  const eventTree = events.map((e, k) => {
    const t = trees[e.tree];
    if (!t) throw new Error(`scene ${scene.name}: event ${k} hits tree ${e.tree}, which does not exist`);
    return t;
  });
  const eventJoint = Int32Array.from(events, (e) => e.joint);
  const eventDelta = events.map((e) => doubles(e.delta));
  // { duration } objects whose field holds a boxed number from the start ('tagged', not 'double',
  // as V8 says): reading it and passing it on to the core then boxes nothing per call.
  const eventOptions = events.map((e) => { const o = { duration: null }; o.duration = e.duration; return o; });
  const pokeFirst = scene.cloths.map((c) => byFrame(c.pokes, 'poke'));
  const pokePoint = scene.cloths.map((c) => c.pokes.map((p) => doubles(p.point)));
  const pokeDelta = scene.cloths.map((c) => c.pokes.map((p) => doubles(p.delta)));
  const pokeRadius = scene.cloths.map((c) => Float64Array.from(c.pokes, (p) => p.radius));
  const K = cloths.length;

  const frame = freshFrameFactory()({
    F, dt, world, A, animTrees, animPhase, animInput, animFrames, animRoot, animBase, animRootRotation, position,
    eventFirst, eventTree, eventJoint, eventDelta, eventOptions, K, cloths, pokeFirst, pokePoint, pokeDelta, pokeRadius,
    roots: batchRoots ? new Float64Array(7 * A) : null,
  });

  /** FNV-1a (32 bits) over the little-endian float32 bytes of the outputs, 8 hex digits. */
  function hash() {
    let h = 2166136261;
    const feed = (view) => {
      const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
      for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i], 16777619);
    };
    for (const t of trees) { feed(t.outputRotations); feed(t.tailPositions); feed(t.jointPositions); }
    for (const c of cloths) feed(c.vertices);
    return (h >>> 0).toString(16).padStart(8, '0');
  }

  const joints = treeJoints(scene) + cloths.reduce((s, c) => s + c.pendulumCount, 0);
  return { world, trees, cloths, joints, frame, hash, dispose: () => world.dispose() };
}

/**
 * Runs a replay's frames 0 .. n - 1 (the check frames) and returns the share of the work that
 * reacts: joint-steps integrated over joints x substeps (a joint at rest on its animation, or
 * asleep, integrates nothing; each finer step counts).
 */
export function replayCheckFrames(replay, n) {
  const stats = { integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0, requestedSubsteps: 0, contacts: 0 };
  let integrated = 0, slots = 0;
  for (let f = 0; f < n; f++) {
    replay.frame(f);
    replay.world.stats(stats);
    integrated += stats.integratedJoints;
    slots += stats.substeps * replay.joints;
  }
  return slots > 0 ? integrated / slots : 0;
}

let shared = null;

/**
 * Replays `scene` in a fresh world: `checkFrames` frames (default 2 F) and the hash, then on the
 * same world `warmup` frames (default 300) and timed batches of B frames (B = max(1, round(2 ms /
 * the warm-up's mean frame time))) for at least `seconds` (default env BENCH_SECONDS, else 1) and
 * at least 20 batches. median_us and p95_us are the batches' per-frame times, sorted, at indices
 * floor(n / 2) and floor(0.95 n), in microseconds. reacting: the joint-steps integrated over
 * joints x substeps during the check frames (the share of the scene's joints that react).
 */
export async function runWasm(scene, { seconds, checkFrames, warmup = 300, pendula, batchRoots = false } = {}) {
  pendula ??= shared ??= await loadPendula();
  seconds ??= Number(process.env.BENCH_SECONDS ?? 1);
  checkFrames ??= 2 * scene.frames;
  const replay = createReplay(pendula, scene, { batchRoots });
  try {
    const { frame } = replay;
    let f = checkFrames;
    const reacting = replayCheckFrames(replay, checkFrames);
    const hash = replay.hash();

    const w0 = performance.now();
    for (let end = f + Math.max(1, warmup); f < end; f++) frame(f);
    const estimateMs = (performance.now() - w0) / Math.max(1, warmup);
    const B = Math.max(1, Math.round(2 / Math.max(estimateMs, 1e-6)));

    const samples = [];
    const start = performance.now();
    while (performance.now() - start < seconds * 1000 || samples.length < 20) {
      const t0 = performance.now();
      for (let end = f + B; f < end; f++) frame(f);
      samples.push(((performance.now() - t0) * 1000) / B);
    }
    const { median, p95 } = medianP95(samples);
    return {
      engine: 'wasm',
      name: scene.name,
      joints: replay.joints,
      frames_timed: samples.length * B,
      median_us: median,
      p95_us: p95,
      reacting,
      hash,
    };
  } finally {
    replay.dispose();
  }
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const args = process.argv.slice(2);
  const opts = {};
  const world = {};  // --world key=value: world options over the scene's (a variant of it)
  let target;
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    const value = () => {
      const v = Number(args[++i]);
      if (!Number.isFinite(v)) throw new Error(`${a} needs a number`);
      return v;
    };
    if (a === '--seconds') opts.seconds = value();
    else if (a === '--check-frames') opts.checkFrames = value();
    else if (a === '--warmup') opts.warmup = value();
    else if (a === '--batch-roots') opts.batchRoots = true;
    else if (a === '--world' && /^\w+=\S+$/.test(args[i + 1] ?? '')) {
      const [key, text] = args[++i].split('=');
      world[key] = text === 'true' ? true : text === 'false' ? false : Number.isFinite(Number(text)) ? Number(text) : text;
    } else if (target === undefined && !a.startsWith('--')) target = a;
    else throw new Error(`unknown argument '${a}'`);
  }
  if (target === undefined) {
    console.error('usage: node tests/bench/wasm.mjs <scene-name | scene-file> [--seconds S] [--check-frames N] [--warmup N] [--batch-roots] [--world key=value ...]');
    process.exit(2);
  }
  let scene;
  if (existsSync(target)) scene = (await import('./scene-file.mjs')).readScene(readFileSync(target, 'utf8'));
  else scene = (await import('./scenes.mjs')).buildScene(target);
  scene.world = { ...scene.world, ...world };
  console.log(JSON.stringify(await runWasm(scene, opts)));
}
