// Writes Godette (the shared VRM avatar) as a benchmark scene file (SCENES.md), so that the native
// bench and callgrind can replay a real avatar's trees: PendulaVRM's trees and colliders, and F
// frames of the procedural idle of tests/vrm/avatar.ts as the rig captures them (local rotations
// and root transforms; the scene format has no animated offsets, so with body 'react' the hips'
// bob under her armature's root is left out; with 'none' the tree's root, her chest, has it).
//
//   npm run build && node tests/bench/godette-scene.mjs [--body react|none] [--frames F] [--out file]
//   build/native/pendula_bench build/bench/scenes/godette-react.txt      (or under valgrind --tool=callgrind)
import { mkdirSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { loadHelpers } from './vrm.mjs';
import { writeScene } from './scene-file.mjs';

const root = fileURLToPath(new URL('../..', import.meta.url));
const argv = process.argv.slice(2);
const option = (name, fallback) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : fallback; };
const body = option('--body', 'react');
const F = Number(option('--frames', '240'));
const out = option('--out', `${root}build/bench/scenes/godette-${body}.txt`);

const H = await loadHelpers();
const { loadPendula } = await import('@pendula/core');
const { PendulaVRM } = await import('@pendula/vrm');
const pendula = await loadPendula();
const vrm = (await H.loadGLTF(H.fileBytes(H.GODETTE), true)).userData.vrm;
const world = pendula.createWorld({ coupling: 'joint' });
// What PendulaVRM gives the world: its trees' defs and its colliders' options.
const defs = [], trees = [], colliders = [];
const addTree = world.addTree.bind(world), addCollider = world.addCollider.bind(world);
world.addTree = (def) => { const t = addTree(def); trees.push(t); defs.push(def); return t; };
world.addCollider = (o) => {
  const { tree, joint, scope: _scope, ...options } = o;  // (the format has no scope: one avatar, the same contacts)
  colliders.push({ tree: trees.indexOf(tree), joint, options });
  return addCollider(o);
};
const springs = new PendulaVRM(world, vrm, { body });
const DT = 1 / 60;
const clips = trees.map((t) => ({ joints: t.jointCount, rotations: new Float32Array(F * t.jointCount * 4), root: new Float64Array(F * 7) }));
const roots = trees.map(() => new Float64Array(7));
trees.forEach((t, i) => {
  const set = t.setRootTransform.bind(t);
  t.setRootTransform = (p, q) => { roots[i].set([p[0], p[1], p[2], q[0], q[1], q[2], q[3]]); set(p, q); };
});
for (let f = 0; f < F; f++) {
  H.pose(vrm, (f + 1) * DT);
  vrm.update(DT);
  springs.rig.capture();
  trees.forEach((t, i) => { clips[i].rotations.set(t.localRotations, f * t.jointCount * 4); clips[i].root.set(roots[i], f * 7); });
  world.step(DT);
  springs.rig.apply();
}
const scene = {
  name: `godette-${body}`, dt: DT, frames: F, world: { coupling: 'joint' }, clips,
  trees: defs.map((d, i) => ({ joints: d.joints, rootPosition: [0, 0, 0], clip: i, phase: 0 })),
  events: [], cloths: [], colliders,
};
mkdirSync(fileURLToPath(new URL('.', `file://${out}`)), { recursive: true });
writeFileSync(out, writeScene(scene));
console.log(`${out}: ${trees.length} tree(s) of ${trees.map((t) => t.jointCount).join(', ')} joints, ${colliders.length} colliders, ${F} frames`);
