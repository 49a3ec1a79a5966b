// The peer engine of the benchmark: @pixiv/three-vrm-springbone (VRMSpringBoneManager) replaying a
// benchmark scene (tests/bench/SCENES.md) on a three.js Bone hierarchy, as a three.js user of the peer
// would. A benchmark, not a test: nothing here asserts a time.
//
//   import { runPeer } from './peer.mjs';
//   const r = await runPeer(buildScene('octopus-145'), { seconds: 1 });
//
//   node tests/bench/peer.mjs --self-test [--seconds S]   # built-in scenes + a check that springs move
//   node tests/bench/peer.mjs <scene-name> [--seconds S]  # a scene of ./scenes.mjs (buildScene)
//
// The three.js scene, per tree of the benchmark scene:
//   THREE.Scene
//     └ Group (one per tree; position = rootPosition + root path offset, quaternion = root path rotation)
//         └ Bone per joint (position = JointDef.offset, in the parent bone's frame; a root joint
//           under the Group). The tail of a joint is the child bone whose offset equals JointDef.tail
//           (the primary child); a leaf (or a joint whose tail matches no child) gets an extra tail
//           Bone at `tail`, so that every spring joint has a child (VRM 1.0 style, no 0.07 m guess).
//   One VRMSpringBoneJoint(bone, tailBone, settings) per non-kinematic joint; kinematic joints are
//   plain animated bones (no spring). No colliders, no center (world space), gravityPower 0.
//
// Settings mapping (the point is equal work per joint, not equal motion; but the motion should be
// sane and stable). The peer's update per step is a Verlet step of the tail in world space:
//   next = tail + (tail - prevTail)(1 - dragForce) + restAxis · stiffness · dt, renormalised to the
// bar length L. For a small swing x (perpendicular tail offset, anchor fixed), the renormalisation
// scales everything by L / (L + stiffness·dt), so with a = stiffness·dt / L and d = dragForce:
//   x' = (1 - a)(x + (1 - d)(x - xprev))      poles: z1 + z2 = (1 - a)(2 - d), z1 z2 = (1 - a)(1 - d).
// We choose a and d so that these are the poles of Pendula's damped oscillator sampled at dt
// (z = exp(s·dt), s² + 2ζω0 s + ω0² = 0): 1 - a = S - P, 1 - d = P / (S - P). ω0 from (Ts, ζ) with the
// world's tolerance tol (default 0.05), an envelope approximation of Pendula's settling:
//   σ = -ln(tol) / Ts;  ω0 = σ / ζ for ζ <= 1;  ω0 = σ / (ζ - sqrt(ζ² - 1)) for ζ > 1 (slow pole)
//   ω0 clamped to 1/dt (one peer step per frame cannot ring faster); 1 - a clamped to [1e-3, 1] and d
//   to [0, 1] (a very stiff, weakly damped joint is then more damped in the peer than in Pendula)
//   stiffness = a·L / dt,  dragForce = d,  gravityPower = 0,  hitRadius = 0,  no colliders.
// E.g. Ts 0.5 s, ζ 0.3, L 0.1 m, dt 1/60: ω0 = 20 rad/s, stiffness 0.60, dragForce 0.090 (a single
// pendulum then rings at ~19 rad/s with ~37 % overshoot, as the continuous oscillator does).
// Not mapped (no peer equivalent): inertia (the peer always behaves like inertia = 1: the tail keeps
// its world position when the anchor moves), mass, weight, maxAngle, wind, targetSpace, the world's
// integrator / settling / maxStep / iterations / aggregate / sleep (the peer never sleeps, one update
// per frame). The peer's spring rest direction is the bind pose (setInitState), not the animation:
// the animated local rotation we copy into a spring bone is overwritten by the spring (work we do
// anyway, as Pendula reads every local rotation). Perturbation events do not exist in the peer: they
// are ignored. Cloth scenes are skipped (runPeer returns null).
//
// The frame loop (spec step 1, then what a three.js user does each frame):
//   copy the clip's local rotations into bone.quaternion (three's quaternion onChange also refreshes
//   bone.rotation: that is the real cost of a three.js skeleton), set the Group's position/quaternion
//   from the root path, scene.updateMatrixWorld() (the render's call), manager.update(dt). The
//   manager refreshes the world matrices of the spring joints' ancestors itself, so the order of the
//   last two is not required; this order mirrors "render, then next frame's update".
// Timed (spec "Timing"): check frames (2F, untimed, for the same frame phase as the other engines),
// warm-up (300 frames), batches of B = max(1, round(2 ms / estimated frame time)) frames, >= seconds s
// and >= 20 batches; median and p95 of the per-frame batch times, microseconds (performance.now()).
//   scenegraph_us: the same hierarchy, same animation copy + updateMatrixWorld, no springs (the floor)
//   median_us:     the full frame (floor + manager.update)
//   spring_us:     median_us - scenegraph_us
//   spring_direct_us: manager.update alone, timed inside each frame (a separate pass)
// Our per-frame code allocates nothing; the peer's manager.update itself allocates (~185 B per spring
// per frame at 10,000 springs, measured with process.memoryUsage: scavenges are part of its cost).
// A scene without a clip (e.g. octopus-145, driven only by events in Pendula) is at rest in the peer,
// which costs it the same: the peer has no sleep and no cheaper path for a joint at rest.
import { performance } from 'node:perf_hooks';
import { pathToFileURL } from 'node:url';
import * as THREE from 'three';
import { VRMSpringBoneJoint, VRMSpringBoneManager } from '@pixiv/three-vrm-springbone';
import { medianP95 } from './stats.mjs';

const DEFAULT_SECONDS = Number(process.env.BENCH_SECONDS ?? 1);
const DEFAULT_WARMUP = 300;
const BATCH_TARGET_MS = 2;
const MIN_BATCHES = 20;

/** Peer settings of one joint (see the mapping above). L: bar length, m; dt: s per frame. */
export function mapSettings(def, L, dt, tolerance = 0.05) {
  const Ts = def.settlingTime ?? 0.5;
  const zeta = def.dampingRatio ?? 0.5;
  const sigma = -Math.log(tolerance) / Ts;
  // Faster than a frame cannot be represented by one peer step per frame: ω0·dt <= 1.
  const w0 = Math.min(1 / dt, zeta <= 1 ? sigma / zeta : sigma / (zeta - Math.sqrt(zeta * zeta - 1)));
  // Poles z1, z2 of the continuous oscillator sampled at dt: S = z1 + z2, P = z1 z2.
  let S, P;
  if (zeta < 1) {
    const r = Math.exp(-zeta * w0 * dt);
    S = 2 * r * Math.cos(w0 * Math.sqrt(1 - zeta * zeta) * dt);
    P = r * r;
  } else {
    const q = Math.sqrt(zeta * zeta - 1);
    const z1 = Math.exp(-w0 * (zeta - q) * dt), z2 = Math.exp(-w0 * (zeta + q) * dt);
    S = z1 + z2;
    P = z1 * z2;
  }
  // Linearised peer step: x' = (1 - a)(x + (1 - d)(x - xprev)), a = stiffness·dt/L, d = dragForce.
  const oneMinusA = Math.min(1, Math.max(1e-3, S - P));
  const a = 1 - oneMinusA;
  const d = Math.min(1, Math.max(0, 1 - P / oneMinusA));
  return { stiffness: (a * L) / dt, dragForce: d, gravityPower: 0, hitRadius: 0 };
}

const TAIL_EPS = 1e-9;
function sameVec(a, b) {
  return Math.abs(a[0] - b[0]) <= TAIL_EPS && Math.abs(a[1] - b[1]) <= TAIL_EPS && Math.abs(a[2] - b[2]) <= TAIL_EPS;
}

/**
 * The three.js side of a scene: hierarchy, per-tree drive data, and (after addSprings) the manager.
 * Exported for the self-test and for anyone who wants to look at the motion.
 */
export function buildPeerRig(scene) {
  const root = new THREE.Scene();
  const drives = [];      // trees with a clip, in tree order
  const trees = [];
  let jointCount = 0;
  for (let t = 0; t < scene.trees.length; t++) {
    const tree = scene.trees[t];
    const defs = tree.joints;
    const n = defs.length;
    jointCount += n;
    const rp = tree.rootPosition ?? [0, 0, 0];
    const group = new THREE.Group();
    group.position.set(rp[0], rp[1], rp[2]);
    root.add(group);
    const bones = new Array(n);
    const children = Array.from({ length: n }, () => []);
    for (let j = 0; j < n; j++) {
      const d = defs[j];
      const b = new THREE.Bone();
      const o = d.offset ?? [0, 0, 0];
      b.position.set(o[0], o[1], o[2]);
      bones[j] = b;
      if (d.parent < 0) group.add(b);
      else {
        if (!(d.parent < j)) throw new Error(`tree ${t} joint ${j}: parent ${d.parent} not given before`);
        bones[d.parent].add(b);
        children[d.parent].push(j);
      }
    }
    // Tail object of every joint: the primary child (offset == tail), else an extra tail bone.
    const tails = new Array(n);
    let extraTails = 0;
    for (let j = 0; j < n; j++) {
      const tail = defs[j].tail;
      const c = children[j].find((k) => sameVec(defs[k].offset ?? [0, 0, 0], tail));
      if (c !== undefined) tails[j] = bones[c];
      else {
        const tb = new THREE.Bone();
        tb.position.set(tail[0], tail[1], tail[2]);
        bones[j].add(tb);
        tails[j] = tb;
        extraTails++;
      }
    }
    const entry = { group, bones, tails, defs, rp, extraTails };
    trees.push(entry);
    if (tree.clip >= 0) {
      const clip = scene.clips[tree.clip];
      if (clip.joints !== n) throw new Error(`tree ${t}: clip ${tree.clip} has ${clip.joints} joints, the tree ${n}`);
      drives.push({ group, bones, n, rotations: clip.rotations, root: clip.root, phase: tree.phase ?? 0, rx: rp[0], ry: rp[1], rz: rp[2] });
    }
  }
  const F = scene.frames;
  const dt = scene.dt ?? 1 / 60;

  /** Spec step 1 for cycle frame c: local rotations and root transforms. Allocates nothing. */
  function applyFrame(c) {
    for (let t = 0; t < drives.length; t++) {
      const d = drives[t];
      const k = (c + d.phase) % F;
      const rot = d.rotations;
      const bones = d.bones;
      const n = d.n;
      let o = k * n * 4;
      for (let j = 0; j < n; j++, o += 4) bones[j].quaternion.set(rot[o], rot[o + 1], rot[o + 2], rot[o + 3]);
      const r = d.root;
      const b = k * 7;
      d.group.position.set(d.rx + r[b], d.ry + r[b + 1], d.rz + r[b + 2]);
      d.group.quaternion.set(r[b + 3], r[b + 4], r[b + 5], r[b + 6]);
    }
  }

  const rig = {
    scene: root, trees, drives, F, dt, jointCount, springCount: 0, manager: null, springJoints: [],
    applyFrame,
    /** The floor frame: animation copy + updateMatrixWorld. */
    floorFrame(f) {
      applyFrame(f % F);
      root.updateMatrixWorld();
    },
    /** The full frame of a three.js user of the peer. */
    frame(f) {
      applyFrame(f % F);
      root.updateMatrixWorld();
      rig.manager.update(dt);
    },
    /**
     * Creates the spring joints: pose at cycle frame 0 with spring bones at their bind (identity)
     * local rotation, then setInitState (rest direction = bind pose, tails at rest).
     */
    addSprings() {
      const tolerance = scene.world?.tolerance ?? 0.05;
      const manager = new VRMSpringBoneManager();
      applyFrame(0);
      for (const tr of trees) {
        for (let j = 0; j < tr.defs.length; j++) {
          const d = tr.defs[j];
          if (d.kinematic) continue;
          tr.bones[j].quaternion.identity();
          const L = tr.tails[j].position.length();
          const sj = new VRMSpringBoneJoint(tr.bones[j], tr.tails[j], mapSettings(d, L, dt, tolerance));
          manager.addJoint(sj);
          rig.springJoints.push(sj);
        }
      }
      root.updateMatrixWorld(true);
      manager.setInitState();
      rig.manager = manager;
      rig.springCount = rig.springJoints.length;
      return manager;
    },
  };
  return rig;
}

/** Spec timing of frame(f) for consecutive f from f0: warm-up, batches; returns stats and the next f. */
function timeFrames(frame, f0, { seconds, warmup }, inner = null) {
  let f = f0;
  const probe = Math.min(100, Math.max(1, Math.floor(warmup / 3)));
  for (let i = 0; i < warmup - probe; i++) frame(f++);
  const tp = performance.now();
  for (let i = 0; i < probe; i++) frame(f++);
  const est = (performance.now() - tp) / probe;  // ms per frame
  const B = Math.max(1, Math.round(BATCH_TARGET_MS / Math.max(est, 1e-6)));
  const samples = [];
  const innerSamples = inner ? [] : null;
  const start = performance.now();
  while (performance.now() - start < seconds * 1000 || samples.length < MIN_BATCHES) {
    if (inner) inner.acc = 0;
    const t0 = performance.now();
    for (let i = 0; i < B; i++) frame(f++);
    const t1 = performance.now();
    samples.push(((t1 - t0) * 1000) / B);
    if (inner) innerSamples.push((inner.acc * 1000) / B);
  }
  return { ...medianP95(samples), inner: inner ? medianP95(innerSamples) : null, batches: samples.length, B, frames: samples.length * B, next: f };
}

/**
 * Runs the scene on the peer and times it (see the file comment). Returns null for a cloth scene
 * and for a scene with colliders.
 * { engine: 'peer', name, joints, springs, frames_timed, median_us, p95_us, spring_us, scenegraph_us,
 *   scenegraph_p95_us, spring_direct_us, spring_direct_p95_us, batch, extra_tails, ignored_events }
 */
export async function runPeer(scene, { seconds = DEFAULT_SECONDS, warmup = DEFAULT_WARMUP } = {}) {
  // (A cloth, or colliders: the peer's spring bones have colliders of their own, not mapped here.)
  if ((scene.cloths?.length ?? 0) > 0 || (scene.colliders?.length ?? 0) > 0 || scene.trees.length === 0) return null;
  const opts = { seconds, warmup };
  const rig = buildPeerRig(scene);
  const checkFrames = scene.checkFrames ?? 2 * scene.frames;

  // 1. The floor: the animation copy + updateMatrixWorld, all bones matrixAutoUpdate (no springs yet).
  let f = 0;
  for (; f < checkFrames; f++) rig.floorFrame(f);
  const floor = timeFrames(rig.floorFrame, f, opts);

  // 2. The full frame with the springs, from a fresh start (frame 0).
  rig.addSprings();
  f = 0;
  for (; f < checkFrames; f++) rig.frame(f);
  const full = timeFrames(rig.frame, f, opts);

  // 3. manager.update alone, timed inside each frame of the same loop (continues the same state).
  const inner = { acc: 0 };
  const { applyFrame, manager, dt, F } = rig;
  const s3 = rig.scene;
  const split = (g) => {
    applyFrame(g % F);
    s3.updateMatrixWorld();
    const t0 = performance.now();
    manager.update(dt);
    inner.acc += performance.now() - t0;
  };
  const direct = timeFrames(split, full.next, opts, inner);

  return {
    engine: 'peer',
    name: scene.name,
    joints: rig.jointCount,
    springs: rig.springCount,
    frames_timed: full.frames,
    median_us: full.median,
    p95_us: full.p95,
    spring_us: full.median - floor.median,
    scenegraph_us: floor.median,
    scenegraph_p95_us: floor.p95,
    spring_direct_us: direct.inner.median,
    spring_direct_p95_us: direct.inner.p95,
    batch: full.B,
    extra_tails: rig.trees.reduce((s, t) => s + t.extraTails, 0),
    ignored_events: scene.events?.length ?? 0,
  };
}

// ---------------------------------------------------------------------------------------------
// Self-test: scenes built in place, and a check that the springs really move.

/** A chain of `n` joints hanging down (-y), 0.1 m bars, dampingRatio 0.3, like run.mjs's ropes. */
function chainJoints(n) {
  return Array.from({ length: n }, (_, i) => ({ parent: i - 1, offset: [0, i ? -0.1 : 0, 0], tail: [0, -0.1, 0], dampingRatio: 0.3 }));
}

/** A cycle of F frames: joint local rotations about z by amp·s(c), root x offset by ampRoot·s(c). */
function makeClip(n, F, { amp = 0.05, rootAmp = 0.02, wave = (c) => (c % 2 ? -1 : 1) } = {}) {
  const rotations = new Float32Array(F * n * 4);
  const root = new Float64Array(F * 7);
  for (let c = 0; c < F; c++) {
    const s = wave(c);
    const h = (amp * s) / 2;
    for (let j = 0; j < n; j++) rotations.set([0, 0, Math.sin(h), Math.cos(h)], (c * n + j) * 4);
    root.set([rootAmp * s, 0, 0, 0, 0, 0, 1], c * 7);
  }
  return { joints: n, rotations, root };
}

export function selfTestScene(name, trees, n, F = 2) {
  const joints = chainJoints(n);
  return {
    name, note: `${trees} chains of ${n} joints, ${F}-frame clip`, dt: 1 / 60, frames: F, world: {},
    clips: [makeClip(n, F)],
    trees: Array.from({ length: trees }, (_, k) => ({ joints, rootPosition: [k % 40, 0, Math.floor(k / 40)], clip: 0, phase: k % F })),
    events: [], cloths: [],
  };
}

/** Checks that the spring chain lags behind a moving root and comes back to rest. Throws if not. */
function checkMotion() {
  const F = 360, n = 10;
  const joints = chainJoints(n).map((j, i) => ({ ...j, dampingRatio: 0.7, ...(i === 0 ? { kinematic: true } : {}) }));
  const clip = {
    joints: n, rotations: new Float32Array(F * n * 4).map((_, i) => (i % 4 === 3 ? 1 : 0)),
    root: new Float64Array(F * 7),
  };
  // Root sways in x, 0.1 m · sin(2πc/60) (1 Hz) for the first second of the 6 s cycle, then holds still.
  for (let c = 0; c < F; c++) clip.root.set([c < 60 ? 0.1 * Math.sin((2 * Math.PI * c) / 60) : 0, 0, 0, 0, 0, 0, 1], c * 7);
  const scene = {
    name: 'self-motion', dt: 1 / 60, frames: F, world: {}, clips: [clip],
    trees: [{ joints, rootPosition: [0, 0, 0], clip: 0, phase: 0 }, { joints, rootPosition: [5, 0, 0], clip: -1, phase: 0 }],
    events: [], cloths: [],
  };
  const rig = buildPeerRig(scene);
  rig.addSprings();
  const tip = new THREE.Vector3();
  const rigid = new THREE.Vector3();
  let maxDev = 0, maxAngle = 0, lagDot = 0, lagN = 0, prevRootX = 0, restDevEnd = 0, staticMax = 0;
  for (let f = 0; f < 2 * F; f++) {
    rig.frame(f);
    rig.scene.updateMatrixWorld();  // as the render would, so every matrixWorld is current
    const c = f % F;
    const rootX = clip.root[c * 7];
    rig.trees[0].tails[n - 1].getWorldPosition(tip);
    rigid.set(rootX, -0.1 * (n - 1) - 0.1, 0);  // the straight chain under the root
    const dev = tip.distanceTo(rigid);
    maxDev = Math.max(maxDev, dev);
    const vel = rootX - prevRootX;
    if (c >= 1 && c <= 12) {  // the first 0.2 s of the sway, from rest
       lagDot += Math.sign((tip.x - rootX) * vel); lagN++; }
    prevRootX = rootX;
    if (c === F - 1) restDevEnd = dev;
    for (const sj of rig.springJoints) maxAngle = Math.max(maxAngle, 2 * Math.acos(Math.min(1, Math.abs(sj.bone.quaternion.w))));
    rig.trees[1].tails[n - 1].getWorldPosition(tip);
    staticMax = Math.max(staticMax, tip.distanceTo(rigid.set(5, -1, 0)));
  }
  const lagFraction = lagN ? (lagN - lagDot) / (2 * lagN) : 0;  // share of the sway's first frames where the tip trails
  const res = { maxTipDeviation_m: maxDev, tipTrailsRootFraction: lagFraction, deviationAfter5sAtRest_m: restDevEnd, staticTreeMaxDeviation_m: staticMax, maxSpringBoneLocalAngle_rad: maxAngle, springs: rig.springCount };
  console.log('motion check:', JSON.stringify(res, (k, v) => (typeof v === 'number' ? Number(v.toPrecision(4)) : v)));
  if (!(maxDev > 0.05)) throw new Error('springs do not move: the tip follows the root rigidly');
  if (!(lagFraction > 0.99)) throw new Error('the tip does not trail the root');
  if (!(restDevEnd < 0.01 * maxDev)) throw new Error('the chain does not come back to rest');
  if (!(staticMax < 1e-6)) throw new Error('a tree at rest drifts');
  return res;
}

function printRow(r) {
  const ns = (us, k) => ((us * 1000) / k).toFixed(1);
  console.log(
    `${r.name.padEnd(24)} ${String(r.joints).padStart(6)} joints ${String(r.springs).padStart(6)} springs | ` +
    `frame ${r.median_us.toFixed(2).padStart(9)} us (p95 ${r.p95_us.toFixed(2)}) ${ns(r.median_us, r.joints).padStart(6)} ns/joint | ` +
    `floor ${r.scenegraph_us.toFixed(2).padStart(8)} us ${ns(r.scenegraph_us, r.joints).padStart(6)} ns/joint | ` +
    `spring ${r.spring_us.toFixed(2).padStart(8)} us ${ns(r.spring_us, r.springs).padStart(6)} ns/spring ` +
    `(direct ${r.spring_direct_us.toFixed(2)} us, ${ns(r.spring_direct_us, r.springs)} ns/spring) | B=${r.batch} frames=${r.frames_timed}`,
  );
}

async function main(argv) {
  const si = argv.indexOf('--seconds');
  const seconds = si >= 0 ? Number(argv[si + 1]) : DEFAULT_SECONDS;
  const args = argv.filter((a, i) => a !== '--seconds' && argv[i - 1] !== '--seconds');
  if (args.length === 0 || args[0] === '--self-test') {
    checkMotion();
    for (const sc of [selfTestScene('self-chains-10x10', 10, 10), selfTestScene('self-ropes-1000x10', 1000, 10)]) {
      const r = await runPeer(sc, { seconds });
      printRow(r);
      console.log(JSON.stringify(r));
    }
    return;
  }
  const { buildScene } = await import('./scenes.mjs');
  for (const name of args) {
    const r = await runPeer(await buildScene(name), { seconds });
    if (r === null) { console.log(`${name}: skipped (cloth scene)`); continue; }
    printRow(r);
    console.log(JSON.stringify(r));
  }
}

if (import.meta.url === pathToFileURL(process.argv[1] ?? '').href) {
  await main(process.argv.slice(2));
}
