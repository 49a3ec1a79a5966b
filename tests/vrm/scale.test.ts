// A teleport or a change of the avatar's scale moves everything, colliders included, with no
// reaction (issue 14): Godette at rest, settled; then her scene is scaled 1 -> 2, moved and turned,
// and springs.teleport() (which calls springs.rescale()) puts the trees there.
import { beforeAll, describe, expect, test } from 'vitest';
import { Vector3 } from 'three';
import type { VRM } from '@pixiv/three-vrm';
import { loadPendula, PendulaError } from '@pendula/core';
import type { Pendula } from '@pendula/core';
import { PendulaVRM } from '@pendula/vrm';
import { GODETTE, chains, fileBytes, loadGLTF, pose } from './avatar.js';
import type { Chain } from './avatar.js';

const DT = 1 / 60;
let pendula: Pendula;
const bytes = fileBytes(GODETTE);
beforeAll(async () => { pendula = await loadPendula(); });

async function godette(): Promise<{ vrm: VRM; springs: PendulaVRM; cs: Chain[]; frame: () => void }> {
  const vrm = (await loadGLTF(bytes, true)).userData.vrm as VRM;
  const cs = chains(vrm);
  const springs = new PendulaVRM(pendula.createWorld({ coupling: 'joint' }), vrm);
  const frame = (): void => { pose(vrm, 0); vrm.update(DT); springs.update(DT); };
  return { vrm, springs, cs, frame };
}
/** Each chain's tip (the last joint's tail) in the avatar's scene frame and units. */
const tips = (vrm: VRM, cs: Chain[]): Vector3[] => cs.map((c) => vrm.scene.worldToLocal(c.tail.clone().applyMatrix4(c.last.matrixWorld)));
/** The core's mass point of the chain's last joint, world space. */
function coreTip(springs: PendulaVRM, c: Chain): Vector3 {
  const { tree, joint } = springs.rig.treeJointOf(c.last)!;
  const a = tree.tailPositions;
  return new Vector3(a[3 * joint], a[3 * joint + 1], a[3 * joint + 2]);
}
/** The smallest clearance (world m) of a spring joint's mass point outside a collider it meets (spheres). */
function clearance(springs: PendulaVRM): number {
  let least = Infinity;
  for (const j of springs.joints) {
    const { tree, joint } = springs.rig.treeJointOf(j.bone)!;
    const p = tree.getJointParams(joint);
    const a = tree.tailPositions, m = new Vector3(a[3 * joint], a[3 * joint + 1], a[3 * joint + 2]);
    for (const c of springs.colliders) {
      if (c.shape !== 'sphere' || !((p.collisionMask >>> c.group) & 1)) continue;
      const scale = new Vector3().setFromMatrixScale(c.bone.matrixWorld).x;
      const centre = new Vector3(...(c.position as [number, number, number])).applyMatrix4(c.bone.matrixWorld);
      least = Math.min(least, m.distanceTo(centre) - c.radius * scale - p.collisionRadius);
    }
  }
  return least;
}

describe('Godette scaled 1 -> 2, moved and turned at runtime, then springs.teleport()', () => {
  test('the tips stay at the scaled rest, the core follows, colliders scale with her', async () => {
    const { vrm, springs, cs, frame } = await godette();
    for (let k = 0; k < 300; k++) frame();  // settled on her colliders
    const rest = tips(vrm, cs);
    const touching = clearance(springs);
    const radius = springs.joints.map((j) => springs.rig.treeJointOf(j.bone)!);
    const hit0 = radius.map(({ tree, joint }) => tree.getJointParams(joint).collisionRadius);
    vrm.scene.scale.setScalar(2);
    vrm.scene.position.set(1, 0, 0.5);
    vrm.scene.rotation.y = 0.7;
    vrm.scene.updateMatrixWorld(true);
    springs.teleport();
    let most = 0, coreOff = 0;
    for (let k = 0; k < 120; k++) {
      frame();
      tips(vrm, cs).forEach((p, i) => { most = Math.max(most, p.distanceTo(rest[i]!)); });
      for (const c of cs) coreOff = Math.max(coreOff, coreTip(springs, c).distanceTo(c.tail.clone().applyMatrix4(c.last.matrixWorld)));
    }
    const after = clearance(springs);
    console.log(`scaled 1 -> 2: largest tip deviation from the scaled rest over 2 s ${(most * 1000).toFixed(4)} mm (avatar units); ` +
      `core tips vs the bones' ${(coreOff * 1000).toFixed(4)} mm; smallest collider clearance ${(touching * 1000).toFixed(3)} mm before, ${(after * 1000).toFixed(3)} mm after (world)`);
    expect(most).toBeLessThan(1e-5);     // no swing: every tip at its rest, in the avatar's units
    expect(coreOff).toBeLessThan(1e-4);  // the core's avatar is the rendered one (before: ~1.1 m off)
    // Colliders' radii and offsets and the joints' hitRadius scale with her: a joint resting on one
    // stays outside it, at twice the clearance.
    expect(after).toBeGreaterThan(-1e-4);
    expect(after).toBeCloseTo(2 * touching, 4);
    radius.forEach((_, i) => {
      const { tree, joint } = springs.rig.treeJointOf(springs.joints[i]!.bone)!;
      expect(tree.getJointParams(joint).collisionRadius).toBeCloseTo(2 * hit0[i]!, 6);
    });
  });

  test('a swing under way goes on through a rescale: the same motion, scaled', async () => {
    // Two Godettes, the same motion for 1 s; one is scaled at 0.5 s: from then its tips (in avatar
    // units) follow the other's.
    const a = await godette(), b = await godette();
    let most = 0;
    for (let k = 1; k <= 90; k++) {
      for (const g of [a, b]) { pose(g.vrm, k * DT); g.vrm.update(DT); g.springs.update(DT); }
      if (k === 30) { b.vrm.scene.scale.setScalar(2); b.vrm.scene.updateMatrixWorld(true); expect(b.springs.rescale()).toBe(2); }
      if (k > 30) { const ta = tips(a.vrm, a.cs), tb = tips(b.vrm, b.cs); ta.forEach((p, i) => { most = Math.max(most, p.distanceTo(tb[i]!)); }); }
    }
    console.log(`rescaled mid-motion: largest tip difference from the unscaled twin ${(most * 1000).toFixed(3)} mm (avatar units)`);
    // Close, not identical: the rescaled trees are posed from their errors (as a teleport poses
    // them), which puts back on its bar a mass point that inertia held off it at that instant.
    expect(most).toBeLessThan(0.03);
  });

  test('bad scales: a PendulaError naming the field, and nothing changes', async () => {
    const { vrm, springs, frame } = await godette();
    for (let k = 0; k < 30; k++) frame();
    const trees = springs.rig.trees.slice();
    for (const s of [[1, 2, 1], [0, 0, 0], [Number.NaN, 1, 1]] as const) {
      vrm.scene.scale.set(...s);
      vrm.scene.updateMatrixWorld(true);
      let error: unknown = null;
      try { springs.teleport(); } catch (e) { error = e; }
      expect(error, String(s)).toBeInstanceOf(PendulaError);
      expect((error as PendulaError).code).toBe('INVALID_ARGUMENT');
      expect((error as PendulaError).field).toBe('scale');
      expect(springs.rig.trees).toEqual(trees);
    }
    expect(() => springs.rig.rescale(42 as never)).toThrow(expect.objectContaining({ field: 'params' }));
    vrm.scene.scale.setScalar(1);
    vrm.scene.updateMatrixWorld(true);
    expect(springs.rescale()).toBe(1);  // back at the build scale: nothing to do
    expect(springs.rig.trees).toEqual(trees);
    frame();
  });
});
