#!/usr/bin/env node
// Soak test: a mixed world stepped for a long time with seeded random hits, checked every 1,000
// steps. Plain Node ESM over the built packages (run `npm run build` first):
//
//   node scripts/soak.mjs [--steps N] [--seconds S] [--seed K] [--dt H]
//
// --seconds S stops the run after S seconds of wall clock (default: no limit); a run that stops
// before its --steps (1,000,000 by default) fails, saying how many steps it ran.
//
// The world: three ropes (createRope, two under a swinging anchor, one still), a cloth
// (world.addCloth) and two character-like trees of 54 joints (a branching skeleton rigged
// directly with world.addTree) whose animation, a rotating sway, is written every frame; one of
// them walks in a circle. Hits land at random times on random joints of random bodies.
// Every 1,000 steps it checks:
//   - no NaN or infinity in any output (rotations, positions, errors, rates, cloth vertices and
//     normals);
//   - settled poses equal the animation: a sleeping tree's outputRotations equal its
//     localRotations bit for bit;
//   - the WASM heap is flat after the warm-up: pendula.heapBytes() and the memory's size do not
//     change.
// Prints a summary; exits with 1 on any failure (after the first 20 are reported) or a short run.
import { skeleton54 } from '../tests/scenes/skeleton.mjs';
import { loadPendula } from '../packages/core/dist/index.js';
import { createRope } from '../packages/three/dist/index.js';

function parseArgs(argv) {
  const opts = { steps: 1_000_000, seconds: Infinity, seed: 1, dt: 1 / 60 };
  for (let i = 0; i < argv.length; i++) {
    const key = argv[i].replace(/^--/, '');
    if (!(key in opts) || i + 1 >= argv.length) {
      console.error(`usage: node scripts/soak.mjs [--steps N] [--seconds S] [--seed K] [--dt H] (got ${argv[i]})`);
      process.exit(2);
    }
    const v = Number(argv[++i]);
    if (!Number.isFinite(v) || v <= 0) {
      console.error(`soak: --${key} must be a positive number, got ${argv[i]}`);
      process.exit(2);
    }
    opts[key] = v;
  }
  opts.steps = Math.floor(opts.steps);
  return opts;
}

// mulberry32: a small seeded generator, so that a failing run can be replayed with --seed.
function random(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const skeleton = () => skeleton54({ parentForearms: true });

const opts = parseArgs(process.argv.slice(2));
const rand = random(opts.seed);
const pendula = await loadPendula();
{  // the id tables grow once, to more slots than the world below needs: measure the heap after
  const w = pendula.createWorld();
  for (let k = 0; k < 64; k++) w.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
  w.addCloth({ columns: 2, rows: 1 });
  w.dispose();
}
const heapAtStart = pendula.heapBytes();
const world = pendula.createWorld();

const ropes = [
  createRope({ world, segments: 12, length: 1.2, anchor: [-3, 2.5, 0] }),
  createRope({ world, segments: 16, length: 1.6, anchor: [-2.5, 2.5, 0.5], settlingTime: 1.4 }),
  createRope({ world, segments: 8, length: 0.8, anchor: [-3.5, 2.5, -0.5], inertia: 0 }),  // still: sleeps
];
const cloth = world.addCloth({ position: [0, 2, -1] });
const characters = [
  world.addTree({ joints: skeleton(), rootPosition: [2, 1, 0] }),
  world.addTree({ joints: skeleton(), rootPosition: [3.5, 1, 0] }),
];
const trees = [...ropes.map((r) => r.tree), ...cloth.trees, ...characters];
const jointsTotal = trees.reduce((s, t) => s + t.jointCount, 0);

// The characters' rotating sway: every joint turns by a small angle about a horizontal axis that
// turns about +Y; written every frame, like an animation mixer would.
const axisSpeed = 0.9, swayRate = 2.1;
function animate(tree, t, phase) {
  const q = tree.localRotations;
  const n = tree.jointCount;
  const turn = axisSpeed * t + phase;
  const ax = Math.cos(turn), az = Math.sin(turn);
  for (let j = 0; j < n; j++) {
    const half = 0.5 * 0.12 * Math.sin(swayRate * t + 0.37 * j + phase);
    const s = Math.sin(half);
    q[4 * j] = ax * s; q[4 * j + 1] = 0; q[4 * j + 2] = az * s; q[4 * j + 3] = Math.cos(half);
  }
}

// Hits: each body waits an exponential time (mean 4 s of simulated time) for its next one, so
// that bodies also spend time settled (and asleep).
const bodies = [
  ...ropes.map((r) => ({ tree: r.tree, strength: 0.25 })),
  ...characters.map((tree) => ({ tree, strength: 0.2 })),
  { cloth, strength: 0.15 },
];
for (const b of bodies) b.next = -4 * Math.log(1 - rand());
const push = [0, 0, 0];
const pushOptions = { duration: 0 };
const point = [0, 0, 0];
let hits = 0;
function hit(b) {
  const len = b.strength * (0.3 + rand());
  const th = 2 * Math.PI * rand(), z = 2 * rand() - 1, r = Math.sqrt(1 - z * z);
  push[0] = len * r * Math.cos(th); push[1] = len * z * 0.5; push[2] = len * r * Math.sin(th);
  pushOptions.duration = rand() < 0.5 ? 0 : 0.2 * rand();
  if (b.cloth) {
    const tree = b.cloth.trees[Math.floor(rand() * b.cloth.trees.length)];
    const tails = tree.tailPositions;
    const node = Math.floor(rand() * 20);
    point[0] = tails[3 * node]; point[1] = tails[3 * node + 1]; point[2] = tails[3 * node + 2];
    b.cloth.poke(point, push, 0.4, pushOptions.duration);
  } else {
    b.tree.perturb(Math.floor(rand() * b.tree.jointCount), push, pushOptions);
  }
  hits++;
}

const failures = [];
function fail(step, message) {
  if (failures.length < 20) console.error(`soak: step ${step}: ${message}`);
  failures.push(message);
}

const VIEWS = ['outputRotations', 'tailPositions', 'jointPositions', 'targetPositions', 'errors', 'rates'];
let checks = 0, sleepingChecks = 0, maxAwake = 0;
const sleptCharacters = [0, 0];
let heapAfterWarmup = -1, memoryAfterWarmup = -1;
function check(step) {
  checks++;
  for (let k = 0; k < trees.length; k++) {
    const tree = trees[k];
    for (const v of VIEWS) {
      const a = tree[v];
      for (let i = 0; i < a.length; i++) {
        if (!Number.isFinite(a[i])) { fail(step, `tree ${k}: ${v}[${i}] is ${a[i]}`); break; }
      }
    }
    if (tree.sleeping) {
      sleepingChecks++;
      const c = characters.indexOf(tree);
      if (c >= 0) sleptCharacters[c]++;
      const out = new Uint32Array(tree.outputRotations.buffer, tree.outputRotations.byteOffset, 4 * tree.jointCount);
      const local = new Uint32Array(tree.localRotations.buffer, tree.localRotations.byteOffset, 4 * tree.jointCount);
      for (let i = 0; i < out.length; i++) {
        if (out[i] !== local[i]) { fail(step, `tree ${k} sleeps but its output differs from its animation at float ${i}`); break; }
      }
    }
  }
  for (const a of [cloth.vertices, cloth.normals]) {
    for (let i = 0; i < a.length; i++) if (!Number.isFinite(a[i])) { fail(step, `cloth: vertex data ${i} is ${a[i]}`); break; }
  }
  const heap = pendula.heapBytes(), memory = pendula.memory.buffer.byteLength;
  if (heapAfterWarmup < 0) {
    heapAfterWarmup = heap;
    memoryAfterWarmup = memory;
  } else {
    if (heap !== heapAfterWarmup) fail(step, `the WASM heap moved: ${heapAfterWarmup} -> ${heap} bytes`);
    if (memory !== memoryAfterWarmup) fail(step, `the WASM memory grew: ${memoryAfterWarmup} -> ${memory} bytes`);
  }
}

const stats = { integratedJoints: 0, awakeTrees: 0, sleepingTrees: 0, substeps: 0 };
const anchor = [0, 0, 0];
const walk = [0, 0, 0];
const walkRotation = [0, 0, 0, 1];
const dt = opts.dt;
const started = performance.now();
let step = 0, stoppedByTime = false;
while (step < opts.steps) {
  const t = step * dt;
  // Inputs of this frame: the ropes' anchors, the characters' sway and walk, then the hits.
  anchor[0] = -3 + 0.4 * Math.sin(0.7 * t); anchor[1] = 2.5; anchor[2] = 0;
  ropes[0].setAnchor(anchor);
  anchor[0] = -2.5; anchor[1] = 2.5 + 0.1 * Math.sin(1.3 * t); anchor[2] = 0.5 + 0.3 * Math.cos(0.5 * t);
  ropes[1].setAnchor(anchor);
  animate(characters[0], t, 0);
  animate(characters[1], t, 1.7);
  const heading = 0.2 * t;
  walk[0] = 3.5 + 1.5 * Math.cos(heading); walk[1] = 1; walk[2] = 1.5 * Math.sin(heading);
  walkRotation[1] = Math.sin(-heading / 2); walkRotation[3] = Math.cos(-heading / 2);
  characters[1].setRootTransform(walk, walkRotation);
  for (const b of bodies) {
    if (t >= b.next) {
      hit(b);
      b.next = t - 4 * Math.log(1 - rand());
    }
  }
  world.step(dt);
  cloth.update();
  step++;
  if (step % 1000 === 0) {
    check(step);
    world.stats(stats);
    if (stats.awakeTrees > maxAwake) maxAwake = stats.awakeTrees;
    if (failures.length >= 20) break;
    if ((performance.now() - started) / 1000 > opts.seconds) { stoppedByTime = true; break; }
  }
}
const seconds = (performance.now() - started) / 1000;
if (step % 1000 !== 0) check(step);

const heapAtEnd = pendula.heapBytes();
console.log([
  `soak: ${step.toLocaleString('en')} steps of ${(dt * 1000).toFixed(2)} ms (${(step * dt).toFixed(0)} s simulated) in ${seconds.toFixed(1)} s: ` +
    `${Math.round(step / seconds).toLocaleString('en')} steps/s` + (stoppedByTime ? ` (stopped by --seconds ${opts.seconds})` : ''),
  `  world: ${trees.length} trees, ${jointsTotal.toLocaleString('en')} joints (3 ropes, a cloth of ${cloth.trees.length} chains, 2 skeletons of 54); ` +
    `${hits.toLocaleString('en')} hits, at most ${maxAwake} trees awake at a check; seed ${opts.seed}`,
  `  checks: ${checks.toLocaleString('en')} (every 1,000 steps), ${sleepingChecks.toLocaleString('en')} of a sleeping tree's pose against its animation ` +
    `(the skeletons: ${sleptCharacters.join(' and ')})`,
  `  heap: ${heapAtStart.toLocaleString('en')} bytes before the world, ${heapAfterWarmup.toLocaleString('en')} after the warm-up, ` +
    `${heapAtEnd.toLocaleString('en')} at the end; memory ${pendula.memory.buffer.byteLength.toLocaleString('en')} bytes`,
  failures.length ? `  FAILED: ${failures.length} failure${failures.length === 1 ? '' : 's'}`
    : step < opts.steps ? `  FAILED: ran ${step.toLocaleString('en')} of the ${opts.steps.toLocaleString('en')} steps asked` +
      (stoppedByTime ? ` (stopped by --seconds ${opts.seconds})` : '')
    : `  ok: ${step.toLocaleString('en')} of ${opts.steps.toLocaleString('en')} steps`,
].join('\n'));
world.dispose();
if (pendula.heapBytes() !== heapAtStart) {
  console.error(`soak: the heap did not return to its start after world.dispose(): ${heapAtStart} -> ${pendula.heapBytes()}`);
  process.exit(1);
}
process.exit(failures.length || step < opts.steps ? 1 : 0);
