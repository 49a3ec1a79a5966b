// PendulaVRM's body: 'none' (the springs alone, as three-vrm simulates them) against 'pinned'
// (the whole humanoid in the trees, pinned): the same spring motion, a rig of the springs only,
// and hits that move only the springs. PendulumRig's `only`, which it rests on.
import { describe, expect, test, beforeAll } from 'vitest';
import { Raycaster, Vector3 } from 'three';
import type { Object3D, SkinnedMesh } from 'three';
import type { VRM } from '@pixiv/three-vrm';
import { loadPendula, PendulaError } from '@pendula/core';
import type { Pendula } from '@pendula/core';
import { PendulumRig } from '@pendula/three';
import { PendulaVRM } from '@pendula/vrm';
import { GODETTE, fileBytes, loadGLTF, pose } from './avatar.js';
import { compare, run } from './run.js';
import { parseJSON, strandJSON } from './synthetic.js';

let pendula: Pendula;
const bytes = fileBytes(GODETTE);
beforeAll(async () => { pendula = await loadPendula(); });

describe("PendulaVRM body: 'none'", () => {
  test('holds the spring bones and what they hang from or carries colliders, pinned; the mapping is the same', async () => {
    const a = (await loadGLTF(bytes, true)).userData.vrm as VRM;
    const b = (await loadGLTF(bytes, true)).userData.vrm as VRM;
    const none = new PendulaVRM(pendula.createWorld(), a, { body: 'none' });
    const react = new PendulaVRM(pendula.createWorld(), b);
    const count = (s: PendulaVRM) => s.rig.trees.reduce((n, t) => n + t.jointCount, 0);
    console.log(`Godette: ${count(none)} joints with body 'none' (${none.rig.trees.length} tree), ${count(react)} with 'react'`);
    expect(count(react)).toBe(68);
    expect(none.rig.bones.map((x) => x.name).slice(0, 3)).toEqual(['chest_Armature', 'neck_Armature', 'head_Armature']);
    expect(count(none)).toBe(19);
    for (const name of ['chest_Armature', 'neck_Armature', 'head_Armature']) {
      const bone = none.rig.bones.find((x) => x.name === name)!;
      expect(none.rig.getBoneParams(bone).kinematic, name).toBe(true);
    }
    expect(none.joints.map((j) => [j.bone.name, j.params])).toEqual(react.joints.map((j) => [j.bone.name, j.params]));
    expect(none.colliders.map((c) => [c.bone.name, c.radius, c.group])).toEqual(react.colliders.map((c) => [c.bone.name, c.radius, c.group]));
  });

  test("the springs move as under 'pinned' (the humanoid pinned in the trees), at 60 and 30 Hz", async () => {
    for (const rate of [60, 30]) {
      const pinned = await run('pendula', rate, 3, { body: 'pinned' });
      const none = await run('pendula', rate, 3, { body: 'none' });
      const d = compare(pinned, none);
      const worst = d.reduce((m, c) => (c.max > m.max ? c : m));
      console.log(`${rate} Hz, 3 s of the idle: 'none' vs 'pinned', largest tip difference ${worst.max.toExponential(2)} deg (${worst.name}), largest RMS ${Math.max(...d.map((c) => c.rms)).toExponential(2)} deg`);
      expect(d.length).toBe(8);
      expect(worst.max).toBeLessThan(0.005);
    }
  });

  test('a hit on the hair moves it; a hit on the body pushes nothing (the body is not simulated)', async () => {
    const vrm = (await loadGLTF(bytes, true)).userData.vrm as VRM;
    const world = pendula.createWorld({ sleep: false });
    const springs = new PendulaVRM(world, vrm, { body: 'none' });
    for (let k = 0; k < 30; k++) { vrm.update(1 / 60); springs.update(1 / 60); }
    const hair = springs.joints.find((j) => j.bone.name === 'FrontHair_L')!;
    const { tree, joint } = springs.rig.treeJointOf(hair.bone)!;
    const tip = () => new Vector3().fromArray(tree.tailPositions, 3 * joint);
    const rest = tip();
    const mid = rest.clone().add(new Vector3().fromArray(tree.jointPositions, 3 * joint)).multiplyScalar(0.5);
    // The strand from behind her (along +z), and her hips from the front (no spring there).
    const hairHits = springs.raycast(new Raycaster(mid.clone().add(new Vector3(0, 0, -1)), new Vector3(0, 0, 1)));
    const hips = vrm.humanoid.getRawBoneNode('hips')!.getWorldPosition(new Vector3());
    const bodyHits = springs.raycast(new Raycaster(hips.clone().add(new Vector3(0, 0, 1)), new Vector3(0, 0, -1)));
    expect(hairHits.length).toBeGreaterThan(0);
    expect(bodyHits.length).toBeGreaterThan(0);
    expect(springs.rig.skinningAt(hairHits[0]!).bones.map((b) => b.name)).toContain('FrontHair_L');
    expect(springs.rig.skinningAt(bodyHits[0]!).bones).toEqual([]);  // skinned to bones outside the rig only
    expect(springs.hit(bodyHits[0]!, new Vector3(0, 0, -1), 0.05)).toBe(0);
    vrm.update(1 / 60); springs.update(1 / 60);
    vrm.update(1 / 60); springs.update(1 / 60);
    expect(springs.hit(hairHits[0]!, new Vector3(0, 0, 1), 0.05)).toBeGreaterThan(0);
    let most = 0;
    for (let k = 0; k < 30; k++) {
      vrm.update(1 / 60); springs.update(1 / 60);
      most = Math.max(most, tip().distanceTo(rest));
    }
    console.log(`body 'none': a 5 cm hit on FrontHair_L moved its tip up to ${(most * 1000).toFixed(1)} mm`);
    expect(most).toBeGreaterThan(0.005);
  });
});

describe("body 'none' on a VRM 1.0 file read without three-vrm", () => {
  test('makes one tree of the strand, its collider node and what joins them, and the strand swings as with the humanoid', async () => {
    const tips: number[][] = [];
    for (const body of ['pinned', 'none'] as const) {
      const gltf = await parseJSON(strandJSON({ n: 3 }), false);
      const root = gltf.scene.getObjectByName('root')!;
      const springs = new PendulaVRM(pendula.createWorld({ coupling: 'joint' }), gltf as never, { body });
      if (body === 'none') {
        expect(springs.rig.trees.length).toBe(1);
        expect(springs.colliders.every((c) => c.collider.scope === 'tree')).toBe(true);
      }
      const end = gltf.scene.getObjectByName('strand_end')!, at = new Vector3();
      const out: number[] = [];
      for (let k = 1; k <= 120; k++) {
        root.position.set(0.3 * Math.sin(2 * Math.PI * 1.1 * k / 60), 1.5, 0);
        root.updateMatrixWorld(true);
        springs.update(1 / 60);
        out.push(...end.getWorldPosition(at).toArray());
      }
      tips.push(out);
    }
    const most = Math.max(...tips[0]!.map((x, i) => Math.abs(x - tips[1]![i]!)));
    console.log(`VRM 1.0 strand, 'none' vs 'pinned': largest tip difference ${(most * 1000).toExponential(2)} mm`);
    expect(most).toBeLessThan(1e-5);
  });
});

describe('avatars in one world', () => {
  for (const body of ['react', 'none'] as const) {
    test(`meet only their own colliders (body '${body}'): two Godettes standing in each other move as each alone`, async () => {
      const alone = pendula.createWorld(), shared = pendula.createWorld();
      const a = (await loadGLTF(bytes, true)).userData.vrm as VRM, b = (await loadGLTF(bytes, true)).userData.vrm as VRM;
      const c = (await loadGLTF(bytes, true)).userData.vrm as VRM;
      const solo = new PendulaVRM(alone, a, { body });
      const one = new PendulaVRM(shared, b, { body }), two = new PendulaVRM(shared, c, { body });
      expect(one.colliders.every((x) => x.collider.scope === 'tree')).toBe(true);
      c.scene.position.set(0.03, 0, 0.02);  // her head spheres overlap the other's hair
      c.scene.updateMatrixWorld(true);
      two.teleport();
      for (let k = 1; k <= 90; k++) {
        for (const v of [a, b, c]) { pose(v, k / 60); v.update(1 / 60); }
        solo.rig.capture(); alone.step(1 / 60); solo.rig.apply();
        one.rig.capture(); two.rig.capture(); shared.step(1 / 60); one.rig.apply(); two.rig.apply();
        expect(Array.from(one.rig.trees[0]!.tailPositions)).toEqual(Array.from(solo.rig.trees[0]!.tailPositions));
      }
    });
  }
});

describe('PendulumRig only', () => {
  test('makes pendulums of the given bones (and the nodes between them) and keeps the mesh for raycasts', async () => {
    const vrm = (await loadGLTF(bytes, true)).userData.vrm as VRM;
    const meshes: SkinnedMesh[] = [];
    vrm.scene.traverse((o: Object3D) => { if ((o as SkinnedMesh).isSkinnedMesh) meshes.push(o as SkinnedMesh); });
    const mesh = meshes.sort((a, b) => b.skeleton.bones.length - a.skeleton.bones.length)[0]!;
    const head = vrm.humanoid.getRawBoneNode('head')!;
    const chest = vrm.humanoid.getRawBoneNode('chest') ?? vrm.humanoid.getRawBoneNode('spine')!;
    const world = pendula.createWorld();
    const rig = new PendulumRig(world, mesh, { only: [head, chest] });
    expect(rig.bones[0]).toBe(chest);
    expect(rig.bones).toContain(head);
    expect(rig.bones.every((b) => b === chest || chest.getObjectById(b.id) !== undefined)).toBe(true);  // all below the chest
    expect(rig.meshes.length).toBeGreaterThan(0);
    const trees = world.treeCount;
    for (const bad of [[], [null], 'head', [{}]]) {
      let error: unknown;
      try { new PendulumRig(world, mesh, { only: bad as never }); } catch (e) { error = e; }
      expect(error).toBeInstanceOf(PendulaError);
      expect((error as PendulaError).field).toBe('only');
      expect((error as Error).message).toMatch(/only must be a non-empty array of Object3D/);
      expect(world.treeCount).toBe(trees);  // nothing was added
    }
  });
});
