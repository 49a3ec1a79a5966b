// npm run bench: per-frame cost of Pendula scenes in Node over the built packages (dist/).
// Prints a table (median and p95 microseconds per frame, nanoseconds per joint-step) and writes
// tests/bench/results.json. A benchmark, not a test: nothing here asserts a time.
import { readFileSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { performance } from 'node:perf_hooks';
import { AnimationMixer } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { loadPendula } from '../../packages/core/dist/index.js';
import { createOctopus, PendulumRig } from '../../packages/three/dist/index.js';

const MIN_SECONDS = Number(process.env.BENCH_SECONDS ?? 1);

/** Median and p95 of the per-frame time of `frame`, in microseconds, over >= MIN_SECONDS. */
function measure(frame, batch = 50) {
  for (let i = 0; i < 300; i++) frame();  // warm-up
  const samples = [];
  const start = performance.now();
  while (performance.now() - start < MIN_SECONDS * 1000 || samples.length < 20) {
    const t0 = performance.now();
    for (let i = 0; i < batch; i++) frame();
    samples.push(((performance.now() - t0) * 1000) / batch);
  }
  samples.sort((a, b) => a - b);
  return { median: samples[Math.floor(samples.length / 2)], p95: samples[Math.floor(samples.length * 0.95)] };
}

/** A deterministic pseudo-random sequence (LCG), so that runs are comparable. */
function random(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296);
}

const pendula = await loadPendula();
const rows = [];
function row(name, joints, frame, note = '') {
  const { median, p95 } = measure(frame);
  rows.push({ name, joints, median, p95, nsPerJoint: (median * 1000) / joints, note });
  console.log(`${name.padEnd(28)} ${String(joints).padStart(7)} joints  ${median.toFixed(2).padStart(9)} us  p95 ${p95.toFixed(2).padStart(9)} us  ${((median * 1000) / joints).toFixed(1).padStart(7)} ns/joint  ${note}`);
}

// 1. The octopus of the paper (body + 8 tentacles of 18: 145 joints), seeded random pulls of a
// tentacle's root toward the centre (the scenes module of @pendula/three, as tests and demo use).
{
  const world = pendula.createWorld({ sleep: false });
  const octopus = createOctopus({ world, seed: 1, pullEvery: [0.3, 0.8] });
  let f = 0;
  row('core: octopus-145 step', octopus.rig.trees[0].jointCount, () => {
    if (f++ % 20 === 0) octopus.pull(Math.floor(f / 20) % 8);
    world.step(1 / 60);
  }, 'the core step, a pull every 20 frames');
  row('three: octopus-145 update', octopus.rig.trees[0].jointCount, () => octopus.update(1 / 60), 'pulls + capture + step + apply');
  world.dispose();
}

// 2. 1,000 ropes of 10 joints (10,000 joints), all awake.
{
  const world = pendula.createWorld({ sleep: false });
  const rope = Array.from({ length: 10 }, (_, i) => ({ parent: i - 1, offset: [0, i ? -0.1 : 0, 0], tail: [0, -0.1, 0], dampingRatio: 0.3 }));
  const trees = Array.from({ length: 1000 }, (_, k) => world.addTree({ joints: rope, rootPosition: [k % 40, 0, Math.floor(k / 40)] }));
  const rnd = random(2);
  let f = 0;
  row('core: ropes-1000x10', 10000, () => {
    if (f++ % 5 === 0) trees[Math.floor(rnd() * 1000)].perturb(9, [0.05, 0, 0]);
    world.step(1 / 60);
  }, 'step, sleep off');
  world.dispose();
}

// 3. The paper's cloth: 1,520 pendulums, a poke every second (so chains are always in motion),
// the core step and the vertex blend; and the same sheet at rest (sleeping chains cost nothing).
{
  const world = pendula.createWorld();
  const cloth = world.addCloth();
  let f = 0;
  row('core: cloth-1520, poked', cloth.pendulumCount, () => {
    if (f++ % 60 === 0) cloth.poke([0, -0.75, 0], [0, 0, 0.1], 0.4);
    world.step(1 / 60);
    cloth.update();
  }, `step + blend; ~6 chains active`);
  world.dispose();
  const still = pendula.createWorld();
  const rest = still.addCloth();
  row('core: cloth-1520, at rest', rest.pendulumCount, () => { still.step(1 / 60); rest.update(); }, 'all chains asleep');
  still.dispose();
}

// 4. BCN_Epileptic (54 joints) through PendulumRig, playing its clip, hit now and then.
{
  const bytes = readFileSync(new URL('../../assets/bcn/BCN_Epileptic.glb', import.meta.url));
  const gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), '', resolve, reject));
  let mesh;
  gltf.scene.traverse((o) => { if (!mesh && o.isSkinnedMesh) mesh = o; });
  gltf.scene.updateMatrixWorld(true);
  const mixer = new AnimationMixer(gltf.scene);
  mixer.clipAction(gltf.animations[0]).play();
  const world = pendula.createWorld({ sleep: false });
  const rig = new PendulumRig(world, mesh, { defaults: { settlingTime: 0.6, dampingRatio: 0.35 } });
  const forearm = mesh.skeleton.getBoneByName('B_ForeArm_Left');
  let f = 0;
  const hit = () => { if (f++ % 60 === 0) rig.hitBone(forearm, [0, 0, -0.1]); };
  row('three: BCN mixer.update', 54, () => mixer.update(1 / 60), 'the animation alone (floor)');
  row('three: BCN updateMatrixWorld', 54, () => gltf.scene.updateMatrixWorld(true), 'scene graph alone (floor)');
  row('three: BCN rig.update', 54, () => { hit(); rig.update(1 / 60); }, 'capture + step + apply + bone matrices');
  row('three: BCN world.step', 54, () => { hit(); world.step(1 / 60); }, 'the core step alone');
  world.dispose();
}

const results = {
  machine: `${os.cpus()[0]?.model ?? 'unknown'} x${os.cpus().length}, Node ${process.version}`,
  date: new Date().toISOString(),
  scenes: Object.fromEntries(rows.map((r) => [r.name, { joints: r.joints, wasm_us: r.median, wasm_p95_us: r.p95, ns_per_joint: r.nsPerJoint }])),
};
writeFileSync(new URL('./results.json', import.meta.url), `${JSON.stringify(results, null, 2)}\n`);
console.log(`\nwrote tests/bench/results.json (${results.machine})`);
