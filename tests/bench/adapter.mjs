// The adapter row of the benchmark: BCN_Epileptic (54 bones) playing its clip in three.js, through
// @pendula/three's PendulumRig and through the peer (@pixiv/three-vrm-springbone) on the same
// skeleton, with three.js's own updateMatrixWorld as the floor that every three.js solution pays.
// Each frame runs as an app's would (mixer.update, the reaction, then the render's
// scene.updateMatrixWorld) and every part is timed on its own inside the frame; medians over
// batches, as SCENES.md says. A benchmark, not a test: nothing here asserts a time.
//
//   node tests/bench/adapter.mjs [--seconds S]          prints the JSON result line
//   import { runAdapter, buildBcnScene } from './adapter.mjs'
//
// buildBcnScene() also records the rig as a plain scene (bcn-54: its joint defs and one loop of
// the clip's local rotations, as the rig captures them), so that the native core, the WASM core
// and the peer replay the same input (run.mjs does).
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { pathToFileURL } from 'node:url';
import { AnimationMixer, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { VRMSpringBoneJoint, VRMSpringBoneManager } from '@pixiv/three-vrm-springbone';
import { loadPendula } from '../../packages/core/dist/index.js';
import { PendulumRig } from '../../packages/three/dist/index.js';
import { mapSettings } from './peer.mjs';
import { medianP95 } from './stats.mjs';

const DT = 1 / 60;
const DEFAULTS = { settlingTime: 0.6, dampingRatio: 0.35 };
const ASSET = new URL('../../assets/bcn/BCN_Epileptic.glb', import.meta.url);

/** A fresh copy of the character: its scene, skinned mesh and a mixer playing its first clip. */
async function loadCharacter() {
  const bytes = readFileSync(ASSET);
  const gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), '', resolve, reject));
  let mesh;
  gltf.scene.traverse((o) => { if (!mesh && o.isSkinnedMesh) mesh = o; });
  gltf.scene.updateMatrixWorld(true);
  const mixer = new AnimationMixer(gltf.scene);
  mixer.clipAction(gltf.animations[0]).play();
  return { scene: gltf.scene, mesh, mixer, duration: gltf.animations[0].duration };
}

/**
 * Times `frame(f)` (which adds its parts' times, in ms, into `acc`): warm-up, then batches of B
 * frames for at least `seconds` and 20 batches; per part, the median and p95 of the batches'
 * per-frame means, in microseconds.
 */
function timeParts(frame, parts, { seconds, warmup }) {
  const acc = Object.fromEntries(parts.map((p) => [p, 0]));
  let f = 0;
  for (; f < warmup; f++) frame(f, acc);
  const B = 20;
  const samples = Object.fromEntries(parts.map((p) => [p, []]));
  const start = performance.now();
  while (performance.now() - start < seconds * 1000 || samples[parts[0]].length < 20) {
    for (const p of parts) acc[p] = 0;
    for (let end = f + B; f < end; f++) frame(f, acc);
    for (const p of parts) samples[p].push((acc[p] * 1000) / B);
  }
  const out = {};
  for (const p of parts) out[p] = medianP95(samples[p]);
  return { ...out, frames: samples[parts[0]].length * B };
}

/** Pendula and the peer on BCN_Epileptic; see the file comment. */
export async function runAdapter({ seconds = Number(process.env.BENCH_SECONDS ?? 1), warmup = 300 } = {}) {
  const pendula = await loadPendula();

  // Pendula: capture + step + apply (with the bones' world matrices), then the render's
  // updateMatrixWorld; a hit on the left forearm every second.
  const a = await loadCharacter();
  const world = pendula.createWorld();
  const rig = new PendulumRig(world, a.mesh, { defaults: DEFAULTS });
  const forearm = a.mesh.skeleton.getBoneByName('B_ForeArm_Left');
  const hit = new Vector3(0, 0, -0.1);
  const ours = timeParts((f, acc) => {
    a.mixer.update(DT);
    if (f % 60 === 0) rig.hitBone(forearm, hit);
    const t0 = performance.now();
    rig.capture();
    const t1 = performance.now();
    world.step(DT);
    const t2 = performance.now();
    rig.apply();
    const t3 = performance.now();
    a.scene.updateMatrixWorld();
    const t4 = performance.now();
    acc.capture += t1 - t0; acc.step += t2 - t1; acc.apply += t3 - t2; acc.frame += t3 - t0; acc.scenegraph += t4 - t3;
  }, ['frame', 'capture', 'step', 'apply', 'scenegraph'], { seconds, warmup });
  const joints = rig.trees.reduce((n, t) => n + t.jointCount, 0);
  world.dispose();

  // The same with `updateMatrices: false`: the bone matrices are left to the render's
  // updateMatrixWorld (which recomputes them anyway).
  const c = await loadCharacter();
  const world2 = pendula.createWorld();
  const rig2 = new PendulumRig(world2, c.mesh, { defaults: DEFAULTS, updateMatrices: false });
  const forearm2 = c.mesh.skeleton.getBoneByName('B_ForeArm_Left');
  const lean = timeParts((f, acc) => {
    c.mixer.update(DT);
    if (f % 60 === 0) rig2.hitBone(forearm2, hit);
    const t0 = performance.now();
    rig2.update(DT);
    const t1 = performance.now();
    c.scene.updateMatrixWorld();
    const t2 = performance.now();
    acc.frame += t1 - t0; acc.scenegraph += t2 - t1;
  }, ['frame', 'scenegraph'], { seconds, warmup });
  world2.dispose();

  // The peer: a spring per bone of the skeleton but the root (its child the primary one, the
  // child with the largest subtree; a leaf gets the peer's own virtual tail), as a VRM user would.
  const b = await loadCharacter();
  const manager = new VRMSpringBoneManager();
  const bones = b.mesh.skeleton.bones;
  const size = (o) => 1 + o.children.reduce((n, c) => n + (c.isBone ? size(c) : 0), 0);
  const wp = new Vector3(), wc = new Vector3();
  let springs = 0;
  for (const bone of bones) {
    if (!bone.parent?.isBone) continue;  // the root is animated, not a spring
    const kids = bone.children.filter((c) => c.isBone);
    const child = kids.length ? kids.reduce((best, c) => (size(c) > size(best) ? c : best), kids[0]) : null;
    const L = child ? bone.getWorldPosition(wp).distanceTo(child.getWorldPosition(wc)) : 0.07;
    manager.addJoint(new VRMSpringBoneJoint(bone, child, mapSettings(DEFAULTS, Math.max(L, 1e-3), DT)));
    springs++;
  }
  manager.setInitState();
  const peer = timeParts((f, acc) => {
    b.mixer.update(DT);
    const t0 = performance.now();
    manager.update(DT);
    const t1 = performance.now();
    b.scene.updateMatrixWorld();
    const t2 = performance.now();
    acc.spring += t1 - t0; acc.scenegraph += t2 - t1;
  }, ['spring', 'scenegraph'], { seconds, warmup });

  return {
    engine: 'adapter', name: 'bcn-54-rig', joints, springs,
    frame_us: ours.frame.median, frame_p95_us: ours.frame.p95,
    capture_us: ours.capture.median, step_us: ours.step.median, apply_us: ours.apply.median,
    scenegraph_us: ours.scenegraph.median, scenegraph_p95_us: ours.scenegraph.p95,
    lean_frame_us: lean.frame.median, lean_frame_p95_us: lean.frame.p95, lean_scenegraph_us: lean.scenegraph.median,
    peer_us: peer.spring.median, peer_p95_us: peer.spring.p95, peer_scenegraph_us: peer.scenegraph.median,
    frames_timed: ours.frames,
  };
}

/**
 * The rig as a plain scene (SCENES.md): the trees PendulumRig makes for BCN (their joint defs,
 * captured from addTree) and one second of the clip as the rig captures it (local rotations and
 * the root transform), with a forearm hit every second. The core then does exactly the rig's work.
 */
export async function buildBcnScene() {
  const pendula = await loadPendula();
  const a = await loadCharacter();
  const world = pendula.createWorld();
  const defs = [], roots = [];
  const addTree = world.addTree.bind(world);
  world.addTree = (def) => {
    const tree = addTree(def), k = defs.length, root = new Float64Array(7);
    defs.push(def);
    roots.push(root);
    const set = tree.setRootTransform.bind(tree);
    tree.setRootTransform = (p, q) => { root.set([p[0], p[1], p[2], q[0], q[1], q[2], q[3]]); set(p, q); };
    return tree;
  };
  const rig = new PendulumRig(world, a.mesh, { defaults: DEFAULTS });
  const F = 60;
  const n = rig.trees.map((t) => t.jointCount);
  const clips = n.map((k) => ({ joints: k, rotations: new Float32Array(F * k * 4), root: new Float64Array(F * 7) }));
  for (let c = 0; c < F; c++) {
    a.mixer.update(DT);
    rig.capture();
    rig.trees.forEach((t, k) => {
      clips[k].rotations.set(t.localRotations, c * n[k] * 4);
      clips[k].root.set(roots[k], c * 7);
    });
  }
  // The hit: the forearm's joint, as (tree, joint in the tree).
  let joint = rig.jointOf(a.mesh.skeleton.getBoneByName('B_ForeArm_Left')), tree = 0;
  while (joint >= n[tree]) joint -= n[tree++];
  world.dispose();
  return {
    name: 'bcn-54', note: 'BCN_Epileptic as PendulumRig builds it, one second of its clip, a forearm hit every second',
    dt: DT, frames: F, world: {},
    clips,
    trees: defs.map((d, k) => ({ joints: d.joints, rootPosition: [0, 0, 0], clip: k, phase: 0 })),
    events: [{ frame: 0, tree, joint, delta: [0, 0, -0.1], duration: 0 }],
    cloths: [],
  };
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const i = process.argv.indexOf('--seconds');
  console.log(JSON.stringify(await runAdapter(i > 0 ? { seconds: Number(process.argv[i + 1]) } : {})));
}
