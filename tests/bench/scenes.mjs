// Benchmark scenes in the shared, engine-independent format of the bench spec (tests/bench/SCENES.md):
// plain data that the WASM runner (tests/bench/wasm.mjs), the native reader (wasm/bench, through
// the text file of tests/bench/scene-file.mjs) and other engines replay with the same frame loop.
//
//   import { SCENE_NAMES, buildScene } from './scenes.mjs';
//   const scene = buildScene('character-92');
//
// Everything is deterministic: seeded LCGs (no Math.random), no clocks. Negative zeros are
// scrubbed to +0 everywhere (the text file writes '-0', but a reader that loses the sign would
// then still replay the same scene). Clips are shared: one clip per scene, each tree plays it at its own phase.
//
// The octopus is harvested from @pendula/three itself (packages/three/dist): this module creates
// a world of @pendula/core (packages/core/dist), wraps its `addTree` to capture the TreeDef that
// PendulumRig passes it, and calls createOctopus({ world, seed: 1 }). That needs the WASM core
// and three.js, so it runs once, when this module is imported (top-level await), and buildScene
// stays synchronous.
import { loadPendula } from '../../packages/core/dist/index.js';
import { createOctopus } from '../../packages/three/dist/index.js';
import { skeleton54 } from '../scenes/skeleton.mjs';

/** Joint counts of the scaling series: scale-<N> has N joints (N/10 mini-characters of 10). */
export const SCALING_SIZES = [10, 30, 100, 300, 1000, 3000, 10000, 30000, 100000, 200000];

/** Joint counts of the reacting scaling scenes: scale-reacting-<N>, every joint reacting. */
export const REACTING_SIZES = [1000, 10000];

export const SCENE_NAMES = [
  'octopus-145', 'octopus-reacting-145', 'character-92', 'colliders-292', 'crowd-1000x100', 'cloth-1520',
  ...SCALING_SIZES.map((n) => `scale-${n}`), ...REACTING_SIZES.map((n) => `scale-reacting-${n}`),
];

const DT = 1 / 60;
const TAU = 2 * Math.PI;

/** A deterministic pseudo-random sequence in [0, 1) (the LCG of tests/bench/run.mjs). */
function random(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296);
}

// ---------------------------------------------------------------------------------------------
// The octopus of the paper (section 4.1), exactly as createOctopus builds it.

const OCTOPUS = await (async () => {
  const pendula = await loadPendula();
  const world = pendula.createWorld({ sleep: false });
  const defs = [];
  const addTree = world.addTree.bind(world);
  world.addTree = (def) => { defs.push(def); return addTree(def); };
  const octopus = createOctopus({ world, seed: 1 });
  if (defs.length !== 1) throw new Error(`createOctopus made ${defs.length} trees, expected 1`);
  const def = defs[0];
  const extra = Object.keys(def).filter((k) => k !== 'joints');
  if (extra.length) throw new Error(`the octopus TreeDef has fields the scene format does not carry: ${extra}`);
  const joints = def.joints.map((j) => {
    const out = {};
    for (const [k, v] of Object.entries(j)) out[k] = Array.isArray(v) || ArrayBuffer.isView(v) ? Array.from(v) : v;
    return out;
  });
  // The root bone of each tentacle (Octopus.pull perturbs it), from the rig itself.
  const roots = octopus.tentacles.map((t) => octopus.rig.jointOf(t[0]));
  octopus.dispose();
  world.dispose();
  return { joints, roots };
})();

/** World position (double) of joint j's mass point in the rest pose: identity rotations, root at the origin. */
function restTail(joints, j) {
  const p = [joints[j].tail[0], joints[j].tail[1], joints[j].tail[2]];
  for (let k = j; k >= 0; k = joints[k].parent) {
    const o = joints[k].offset ?? [0, 0, 0];
    p[0] += o[0]; p[1] += o[1]; p[2] += o[2];
  }
  return p;
}

function octopusScene() {
  const F = 600;  // 10 s
  const { joints, roots } = OCTOPUS;
  // Like Octopus.update with pullEvery [0.3, 0.8] (as the current bench) and the default
  // pullStrength 0.15 and pullDuration 0: a random tentacle's root mass point is pulled by 0.15 m
  // toward the body's centre (joint 0, at the origin). Octopus.pull aims from the live tail
  // position; here the direction is taken once, from the rest pose, so that the event is data.
  const strength = 0.15, duration = 0;
  const rnd = random(1);
  const events = [];
  for (let t = 0.3 + 0.5 * rnd(); ; t += 0.3 + 0.5 * rnd()) {
    const frame = Math.round(t / DT);
    if (frame >= F) break;
    const joint = roots[Math.floor(rnd() * roots.length)];
    const tail = restTail(joints, joint);
    const d = Math.hypot(tail[0], tail[1], tail[2]), k = strength / d;
    events.push({ frame, tree: 0, joint, delta: [-tail[0] * k, -tail[1] * k, -tail[2] * k], duration });
  }
  return {
    name: 'octopus-145',
    note: 'the paper\'s octopus (createOctopus, seed 1: body + 8 tentacles of 18), lifeless, a 0.15 m pull of a random tentacle root toward the centre every 0.3-0.8 s',
    dt: DT,
    frames: F,
    world: { sleep: false },
    clips: [],
    trees: [{ joints, rootPosition: [0, 0, 0], clip: -1, phase: 0 }],
    events,
    cloths: [],
  };
}

/**
 * octopus-145 as it reacts when it moves: every joint with inertia 1, the body swimming (bobbing
 * 0.1 m, swaying, turning 0.3 rad) and the tentacles curling, a 2 s loop, and the same pulls over
 * it. Its pose changes every frame, so no step reuses the last one (octopus-145 does).
 */
function octopusReactingScene() {
  const F = 120;
  const base = octopusScene();
  const joints = base.trees[0].joints.map((j) => (j.kinematic ? j : { ...j, inertia: 1 }));
  const motion = joints.map((_, i) => (i === 0
    ? (t) => [0, 0.2 * Math.sin(t), 0]
    : (t) => [0.03 * Math.sin(t + 0.35 * i), 0, 0.03 * Math.cos(t + 0.25 * i)]));
  return {
    ...base,
    name: 'octopus-reacting-145',
    note: 'octopus-145 swimming: inertia 1 on every joint, the body bobbing 0.1 m, swaying and turning, the tentacles curling (a 2 s loop), the same pulls',
    frames: F,
    clips: [walkClip(motion, F, { distance: 0, bob: 0.05, sway: 0.03, yaw: 0.2 })],
    trees: [{ ...base.trees[0], joints, clip: 0 }],
    events: base.events.filter((e) => e.frame < F),
  };
}

// ---------------------------------------------------------------------------------------------
// Characters: the 54-joint test skeleton plus hair, a tail and coat tails (92 joints), and the
// crowd's variant with a longer ponytail (100). Each joint has a motion: a rotation vector
// (axis times angle, rad) made of sinusoids of the cycle phase theta = 2 pi c / F.

/** Adds a chain of `count` joints under `parent`; returns the index of its last joint. */
function chain(j, motion, parent, offset, segment, count, params, move) {
  let p = parent;
  for (let i = 0; i < count; i++) {
    const q = {};
    for (const [k, v] of Object.entries(params)) q[k] = typeof v === 'function' ? v(i) : v;
    j.push({ parent: p, offset: i === 0 ? offset : segment, tail: segment, ...q });
    motion.push((theta) => move(theta, i));
    p = j.length - 1;
  }
  return p;
}

/** Joints and per-joint motions of the character, 92 joints, or 100 with `longHair`. */
function character({ longHair = false } = {}) {
  const j = skeleton54();
  const motion = [];
  const zero = () => [0, 0, 0];
  const s = Math.sin, c = Math.cos;
  // The 54: 0 hips (kinematic), 1-3 spine, 4 neck, 5 head, 6 jaw, 7-8 eyes, 9 head top, 10-12 and
  // 13-15 legs (thigh, shin, foot), 16-34 and 35-53 arms (clavicle, upper arm, forearm, hand,
  // five fingers of three).
  motion.push((t) => [0, 0.08 * s(t), 0.04 * s(t)]);                               // hips: twist and roll
  for (let k = 0; k < 3; k++) motion.push((t) => [0.03 * s(2 * t + k), -0.05 * s(t), 0]);  // spine: bob, counter-twist
  motion.push((t) => [0.03 * s(2 * t + 1), 0, 0]);                                 // neck
  motion.push((t) => [0.04 * s(2 * t + 1.5), 0.06 * s(t), 0]);                     // head: nod, look around
  motion.push((t) => [0.05 + 0.05 * s(3 * t), 0, 0]);                              // jaw
  motion.push((t) => [0, 0.1 * s(3 * t), 0], (t) => [0, 0.1 * s(3 * t), 0]);       // eyes
  motion.push(zero);                                                               // head top
  for (const side of [-1, 1]) {
    const ph = side < 0 ? 0 : Math.PI;
    motion.push((t) => [0.5 * s(t + ph), 0, 0]);                                   // thigh swing
    motion.push((t) => [0.35 * (1 - c(t + ph)), 0, 0]);                            // knee bend
    motion.push((t) => [0.2 * s(t + ph + 0.5), 0, 0]);                             // foot
  }
  for (const side of [-1, 1]) {
    const ph = side < 0 ? Math.PI : 0;  // arms swing against their leg
    motion.push((t) => [0, 0, 0.05 * s(2 * t)]);                                   // clavicle
    motion.push((t) => [0, 0.35 * s(t + ph), -1.2 * side]);                        // upper arm: down, swinging
    motion.push((t) => [0, side * 0.15 * (1 + s(t + ph)), 0]);                     // forearm bend
    motion.push((t) => [0.1 * s(t + ph), 0, 0]);                                   // hand
    for (let f = 0; f < 5; f++) for (let k = 0; k < 3; k++) motion.push((t) => [0, 0, -side * (0.2 + 0.1 * s(t + f + k))]);  // finger curl
  }
  // 38 more: a ponytail (8), two side locks (2 x 4), a tail (10), two coat tails (2 x 6).
  const ponytailSegment = [0, -0.06, -0.025];
  const ponytail = chain(j, motion, 5, [0, 0.15, -0.1], ponytailSegment, 8,
    { settlingTime: (i) => 0.9 * 0.94 ** i, dampingRatio: 0.3, mass: 0.05 },
    (t, i) => [0.05 * s(t + 0.4 * i), 0.03 * s(2 * t + 0.3 * i), 0]);
  for (const side of [-1, 1]) {
    chain(j, motion, 5, [0.09 * side, 0.1, 0.02], [0.005 * side, -0.05, 0], 4,
      { settlingTime: 0.5, dampingRatio: 0.35, mass: 0.02 },
      (t, i) => [0, 0, 0.04 * side * s(2 * t + i)]);
  }
  chain(j, motion, 0, [0, -0.05, -0.1], [0, -0.02, -0.08], 10,
    { settlingTime: (i) => 0.8 * 0.95 ** i, dampingRatio: 0.3, maxAngle: 1.5 },
    (t, i) => [0.03 * s(2 * t + 0.3 * i), 0.15 * s(t + 0.5 * i), 0]);
  for (const side of [-1, 1]) {
    chain(j, motion, 0, [0.12 * side, -0.02, -0.08], [0, -0.1, -0.01], 6,
      { settlingTime: 0.7, dampingRatio: 0.4, weight: 0.5, targetSpace: 'parent' },
      (t, i) => [0.1 * s(t + (side < 0 ? 0 : Math.PI) + 0.2 * i), 0, 0]);
  }
  if (longHair) {  // 8 more ponytail joints, appended (parents first still holds)
    chain(j, motion, ponytail, ponytailSegment, ponytailSegment, 8,
      { settlingTime: (i) => 0.9 * 0.94 ** (8 + i), dampingRatio: 0.3, mass: 0.05 },
      (t, i) => [0.05 * s(t + 0.4 * (8 + i)), 0.03 * s(2 * t + 0.3 * (8 + i)), 0]);
  }
  if (j.length !== motion.length) throw new Error(`character: ${j.length} joints but ${motion.length} motions`);
  return { joints: j, motion };
}

/** A 10-joint branching mini-character for the scaling series. */
function miniCharacter() {
  const s = Math.sin;
  const joints = [
    { parent: -1, offset: [0, 0, 0], tail: [0, 0.25, 0], settlingTime: 0.4, dampingRatio: 0.7, kinematic: true },  // 0 hips
    { parent: 0, offset: [0, 0.25, 0], tail: [0, 0.25, 0], settlingTime: 0.5, dampingRatio: 0.5 },                  // 1 spine
    { parent: 1, offset: [0, 0.25, 0], tail: [0, 0.15, 0], settlingTime: 0.6, dampingRatio: 0.35 },                 // 2 head
    { parent: 1, offset: [-0.12, 0.2, 0], tail: [-0.22, 0, 0], settlingTime: 0.7, dampingRatio: 0.3 },              // 3 left arm
    { parent: 3, offset: [-0.22, 0, 0], tail: [-0.2, 0, 0], settlingTime: 0.6, dampingRatio: 0.3 },                 // 4 left forearm
    { parent: 1, offset: [0.12, 0.2, 0], tail: [0.22, 0, 0], settlingTime: 0.7, dampingRatio: 0.3 },                // 5 right arm
    { parent: 5, offset: [0.22, 0, 0], tail: [0.2, 0, 0], settlingTime: 0.6, dampingRatio: 0.3 },                   // 6 right forearm
    { parent: 0, offset: [-0.1, 0, 0], tail: [0, -0.8, 0], settlingTime: 0.7, dampingRatio: 0.45 },                 // 7 left leg
    { parent: 0, offset: [0.1, 0, 0], tail: [0, -0.8, 0], settlingTime: 0.7, dampingRatio: 0.45 },                  // 8 right leg
    { parent: 2, offset: [0, 0.1, -0.08], tail: [0, -0.2, -0.05], settlingTime: 0.9, dampingRatio: 0.25, mass: 0.1 },  // 9 ponytail
  ];
  const motion = [
    (t) => [0, 0.08 * s(t), 0.04 * s(t)],
    (t) => [0.03 * s(2 * t), -0.05 * s(t), 0],
    (t) => [0.04 * s(2 * t + 1), 0.1 * s(t), 0],
    (t) => [0, 0.35 * s(t + Math.PI), 1.2],
    (t) => [0, -0.15 * (1 + s(t + Math.PI)), 0],
    (t) => [0, 0.35 * s(t), -1.2],
    (t) => [0, 0.15 * (1 + s(t)), 0],
    (t) => [0.5 * s(t), 0, 0],
    (t) => [0.5 * s(t + Math.PI), 0, 0],
    (t) => [0.05 * s(t), 0, 0],
  ];
  return { joints, motion };
}

/** Unit quaternion [x, y, z, w] of rotation vector r (axis times angle). */
function quatOfRotationVector(r, out, at) {
  const angle = Math.hypot(r[0], r[1], r[2]);
  const k = angle > 1e-12 ? Math.sin(angle / 2) / angle : 0.5;
  let x = r[0] * k, y = r[1] * k, z = r[2] * k, w = Math.cos(angle / 2);
  const n = Math.hypot(x, y, z, w);
  x /= n; y /= n; z /= n; w /= n;
  out[at] = x; out[at + 1] = y; out[at + 2] = z; out[at + 3] = w;
}

/**
 * A looping walk-like clip: local rotations from the motions (float32, normalised in double
 * first), and a root path that walks forward `distance` m and back (z = distance (1 - cos) / 2),
 * bobs twice per cycle, sways sideways and yaws a little.
 */
function walkClip(motion, F, { distance = 1.2, bob = 0.03, sway = 0.02, yaw = 0.06 } = {}) {
  const n = motion.length;
  const rotations = new Float32Array(F * n * 4);
  const root = new Float64Array(F * 7);
  const q = [0, 0, 0, 0];
  for (let c = 0; c < F; c++) {
    const theta = (TAU * c) / F;
    for (let j = 0; j < n; j++) {
      quatOfRotationVector(motion[j](theta), q, 0);
      rotations.set(q, (c * n + j) * 4);
    }
    const a = yaw * Math.sin(theta);
    root.set([sway * Math.sin(theta), bob * (1 - Math.cos(2 * theta)) / 2, (distance * (1 - Math.cos(theta))) / 2,
      0, Math.sin(a / 2), 0, Math.cos(a / 2)], c * 7);
  }
  return { joints: n, rotations, root };
}

function characterScene() {
  const F = 120;  // 2 s: one walk cycle
  const { joints, motion } = character();
  return {
    name: 'character-92',
    note: 'a 92-joint humanoid (the 54-joint test skeleton + ponytail, side locks, tail, coat tails) walking forward and back, hit on the left forearm and on the head once per cycle each',
    dt: DT,
    frames: F,
    world: { sleep: false },
    clips: [walkClip(motion, F)],
    trees: [{ joints, rootPosition: [0, 0.95, 0], clip: 0, phase: 0 }],
    events: [
      { frame: 20, tree: 0, joint: 18, delta: [0, 0, -0.1], duration: 0.05 },       // left forearm
      { frame: 80, tree: 0, joint: 5, delta: [0.06, 0, -0.04], duration: 0.05 },     // head
    ],
    cloths: [],
  };
}

/**
 * character-92 with 200 hair joints (10 strands of 20 from the back of the head, inertia 1) and 16
 * body capsules riding on its hips, spine, neck, head, legs, clavicles and arms. The hair and the
 * character's own secondary chains (ponytail, locks, tail, coat tails) collide with them (groups
 * below); the skeleton does not (mask 0), so the body plays its walk exactly.
 */
function collidersScene() {
  const F = 120;
  const { joints, motion } = character();
  const s = Math.sin;
  const body = 54;  // the skeleton's joints come first
  for (let k = 0; k < 10; k++) {
    const a = ((k - 4.5) / 4.5) * 1.2;  // strands across the back of the head
    chain(joints, motion, 5, [0.125 * Math.sin(a), 0.1, -0.125 * Math.cos(a)], [0.004 * Math.sin(a), -0.03, -0.006], 20,
      { settlingTime: (i) => 0.8 * 0.97 ** i, dampingRatio: 0.3, inertia: 1, mass: 0.01 },
      (t, i) => [0.02 * s(t + 0.3 * i + k), 0, 0]);
  }
  // Groups: 1 the limbs and upper body, 2 the head (the hair's roots are on it), 3 the hips and the
  // lower spine (the tail and coat tails hang from inside them: nothing collides with group 3).
  // The character's own chains collide with group 1, the hair with groups 1 and 2.
  const hair = 92;
  joints.forEach((j, i) => {
    if (i < body) j.collisionMask = 0;
    else { j.collisionMask = i < hair ? 1 << 1 : (1 << 1) | (1 << 2); j.collisionRadius = 0.008; }
  });
  // [joint, radius]: capsules along the joint's bar (the head: a sphere about its middle).
  const capsules = [[0, 0.12], [1, 0.12], [2, 0.12], [3, 0.12], [4, 0.06], [5, 0.11], [10, 0.08], [11, 0.06], [13, 0.08],
    [14, 0.06], [16, 0.05], [17, 0.05], [18, 0.04], [35, 0.05], [36, 0.05], [37, 0.04]];
  const colliders = capsules.map(([joint, radius]) => {
    const t = joints[joint].tail, len = Math.hypot(t[0], t[1], t[2]);
    const d = [t[0] / len, t[1] / len, t[2] / len];
    // The rotation taking +Y onto d: (Y x d, 1 + Y.d) normalised; half a turn about X for d = -Y.
    const q = 1 + d[1] > 1e-9 ? [d[2], 0, -d[0], 1 + d[1]] : [1, 0, 0, 0];
    const qn = Math.hypot(...q);
    const rotation = q.map((x) => x / qn);
    const middle = [t[0] / 2, t[1] / 2, t[2] / 2];
    const group = joint === 5 ? 2 : joint <= 1 ? 3 : 1;
    const options = joint === 5 ? { shape: 'sphere', radius, position: middle, group }
      : { shape: 'capsule', radius, halfLength: len / 2, position: middle, rotation, group };
    return { tree: 0, joint, options };
  });
  return {
    name: 'colliders-292',
    note: 'character-92 with 200 hair joints (10 strands of 20, inertia 1) and 16 body capsules riding on its skeleton, walking, hit on the forearm and the head',
    dt: DT,
    frames: F,
    world: { sleep: false },
    clips: [walkClip(motion, F)],
    trees: [{ joints, rootPosition: [0, 0.95, 0], clip: 0, phase: 0 }],
    events: [
      { frame: 20, tree: 0, joint: 18, delta: [0, 0, -0.1], duration: 0.05 },
      { frame: 80, tree: 0, joint: 5, delta: [0.06, 0, -0.04], duration: 0.05 },
    ],
    cloths: [],
    colliders,
  };
}

/** A random displacement: uniform direction (rejection-free: normalised cube point), length in [lo, hi]. */
function randomDelta(rnd, lo, hi) {
  let x, y, z, d;
  do { x = 2 * rnd() - 1; y = 2 * rnd() - 1; z = 2 * rnd() - 1; d = Math.hypot(x, y, z); } while (d < 0.1 || d > 1);
  const k = (lo + (hi - lo) * rnd()) / d;
  return [x * k, y * k, z * k];
}

function crowdScene() {
  const F = 120, COUNT = 1000, COLUMNS = 40, SPACING = 2, HITS = 3;
  const { joints, motion } = character({ longHair: true });
  const rnd = random(3);
  const trees = [];
  for (let i = 0; i < COUNT; i++) {
    const x = (i % COLUMNS) - (COLUMNS - 1) / 2, z = Math.floor(i / COLUMNS) - (COUNT / COLUMNS - 1) / 2;
    trees.push({ joints, rootPosition: [x * SPACING, 0.95, z * SPACING], clip: 0, phase: Math.floor(rnd() * F) });
  }
  const events = [];
  for (let c = 0; c < F; c++) {
    for (let h = 0; h < HITS; h++) {
      const tree = Math.floor(rnd() * COUNT), joint = 1 + Math.floor(rnd() * (joints.length - 1));
      events.push({ frame: c, tree, joint, delta: randomDelta(rnd, 0.04, 0.12), duration: 0.05 });
    }
  }
  return {
    name: 'crowd-1000x100',
    note: `1,000 walking characters of 100 joints (the 92 + a longer ponytail) on a 40 x 25 grid, one shared clip at random phases, ${HITS} random hits per frame, sleep on`,
    dt: DT,
    frames: F,
    world: {},
    clips: [walkClip(motion, F)],
    trees,
    events,
    cloths: [],
  };
}

function clothScene() {
  return {
    name: 'cloth-1520',
    note: 'the paper\'s cloth (World.addCloth defaults: 16 chains, 1,520 pendulums), poked once per second, step + vertex blend',
    dt: DT,
    frames: 60,
    world: {},
    clips: [],
    trees: [],
    events: [],
    cloths: [{ options: {}, pokes: [{ frame: 0, point: [0, -0.75, 0], delta: [0, 0, 0.1], radius: 0.4 }] }],
  };
}

function scaleScene(N) {
  if (!SCALING_SIZES.includes(N)) throw new Error(`no scaling scene of ${N} joints (sizes: ${SCALING_SIZES.join(', ')})`);
  const F = 120;
  const { joints, motion } = miniCharacter();
  const count = N / joints.length, columns = Math.ceil(Math.sqrt(count)), SPACING = 1.5;
  const rnd = random(4);
  const trees = [];
  for (let i = 0; i < count; i++) {
    const x = (i % columns) - (columns - 1) / 2, z = Math.floor(i / columns) - (Math.ceil(count / columns) - 1) / 2;
    trees.push({ joints, rootPosition: [x * SPACING, 0.8, z * SPACING], clip: 0, phase: Math.floor(rnd() * F) });
  }
  const events = [];
  for (let c = 0; c < F; c++) {
    const tree = Math.floor(rnd() * count), joint = 1 + Math.floor(rnd() * (joints.length - 1));
    events.push({ frame: c, tree, joint, delta: randomDelta(rnd, 0.04, 0.1), duration: 0.05 });
  }
  return {
    name: `scale-${N}`,
    note: `${count} mini-character${count === 1 ? '' : 's'} of 10 joints (${N} joints), all awake, one shared walk clip at random phases, one random hit per frame`,
    dt: DT,
    frames: F,
    world: { sleep: false },
    clips: [walkClip(motion, F, { distance: 0.8 })],
    trees,
    events,
    cloths: [],
  };
}

/**
 * scale-<N> with every joint reacting: the mini-characters' free joints with inertia 1 under a
 * walk that bobs 0.06 m and sways, so that the root's motion drags every joint every frame (in
 * scale-N most joints rest on the animation: the cost of an animated joint at rest).
 */
function scaleReactingScene(N) {
  if (!REACTING_SIZES.includes(N)) throw new Error(`no reacting scaling scene of ${N} joints (sizes: ${REACTING_SIZES.join(', ')})`);
  const base = scaleScene(N);
  const joints = base.trees[0].joints.map((j) => (j.kinematic ? j : { ...j, inertia: 1 }));
  const { motion } = miniCharacter();
  return {
    ...base,
    name: `scale-reacting-${N}`,
    note: `scale-${N} with every joint reacting: inertia 1 on the free joints, a walk bobbing 0.06 m and swaying 0.04 m, one random hit per frame`,
    clips: [walkClip(motion, base.frames, { distance: 0.8, bob: 0.06, sway: 0.04 })],
    trees: base.trees.map((t) => ({ ...t, joints })),
  };
}

/** Replaces every -0 of the scene by +0 (in place): a reader that loses the sign still replays the same scene. */
function scrubNegativeZeros(value) {
  if (ArrayBuffer.isView(value)) {
    for (let i = 0; i < value.length; i++) if (Object.is(value[i], -0)) value[i] = 0;
  } else if (Array.isArray(value)) {
    for (let i = 0; i < value.length; i++) {
      if (Object.is(value[i], -0)) value[i] = 0;
      else if (value[i] !== null && typeof value[i] === 'object') scrubNegativeZeros(value[i]);
    }
  } else if (value !== null && typeof value === 'object') {
    for (const k of Object.keys(value)) {
      if (Object.is(value[k], -0)) value[k] = 0;
      else if (value[k] !== null && typeof value[k] === 'object') scrubNegativeZeros(value[k]);
    }
  }
  return value;
}

/**
 * The scene `name` (one of SCENE_NAMES), as a fresh object. Trees of a scene share one joints
 * array and one clip: treat the scene as read-only.
 */
export function buildScene(name) {
  let scene;
  if (name === 'octopus-145') scene = octopusScene();
  else if (name === 'octopus-reacting-145') scene = octopusReactingScene();
  else if (name === 'character-92') scene = characterScene();
  else if (name === 'colliders-292') scene = collidersScene();
  else if (name === 'crowd-1000x100') scene = crowdScene();
  else if (name === 'cloth-1520') scene = clothScene();
  else if (/^scale-\d+$/.test(name)) scene = scaleScene(Number(name.slice(6)));
  else if (/^scale-reacting-\d+$/.test(name)) scene = scaleReactingScene(Number(name.slice(15)));
  else throw new Error(`unknown scene '${name}' (known: ${SCENE_NAMES.join(', ')})`);
  // Shared joint arrays are scrubbed once per tree; cheap enough, and idempotent.
  const seen = new Set();
  for (const t of scene.trees) if (!seen.has(t.joints)) { seen.add(t.joints); scrubNegativeZeros(t.joints); }
  const { trees, ...rest } = scene;
  scrubNegativeZeros(rest);
  for (const t of trees) scrubNegativeZeros(t.rootPosition);
  return scene;
}
