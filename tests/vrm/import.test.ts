// @pendula/vrm: reading both VRM versions (Godette, 0.x; a VRM 1.0 strand made in synthetic.ts),
// malformed and partial extensions (a warning and a documented fallback, or with `strict` a
// PendulaError naming the JSON path: never a crash), and the import into a world from three-vrm's
// VRM and from the raw glTF JSON, which must agree.
import { beforeAll, describe, expect, test } from 'vitest';
import { Raycaster, Vector3 } from 'three';
import type { VRM } from '@pixiv/three-vrm';
import { loadPendula, PendulaError } from '@pendula/core';
import type { Pendula } from '@pendula/core';
import { PendulaVRM, readVRMSpringBones } from '@pendula/vrm';
import { GODETTE, fileBytes, loadGLTF } from './avatar.js';
import { parseJSON, strandJSON } from './synthetic.js';

let pendula: Pendula;
const bytes = fileBytes(GODETTE);
const godetteJSON = (): Record<string, any> => {
  const b = new DataView(bytes);
  const len = b.getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(new Uint8Array(bytes, 20, len)));
};
beforeAll(async () => { pendula = await loadPendula(); });

describe('readVRMSpringBones', () => {
  test('VRM 0.x (Godette): 8 chains of 2 joints, virtual 7 cm tails, z-flipped collider offsets', () => {
    const d = readVRMSpringBones(godetteJSON());
    expect(d.version).toBe('0.x');
    expect(d.warnings).toEqual([]);
    expect(d.springs.length).toBe(8);
    expect(d.springs.map((s) => s.joints.length)).toEqual([2, 2, 2, 2, 2, 2, 2, 2]);
    const hair = d.springs[0]!;
    expect(hair.joints[0]!.stiffness).toBe(2.5);  // "stiffiness" in 0.x
    expect(hair.joints[0]!.dragForce).toBe(0.4);
    expect(hair.joints[0]!.hitRadius).toBe(0.02);
    expect(hair.joints[0]!.tail).toBe(hair.joints[1]!.node);
    expect(hair.joints[1]!.tail).toBeNull();
    expect(Math.hypot(...hair.joints[1]!.virtualTail!)).toBeCloseTo(0.07, 12);
    expect(hair.colliderGroups).toEqual([1]);
    expect(d.colliders.length).toBe(4);
    expect(d.colliders[0]!.offset[2]).toBeCloseTo(0.039999956, 8);  // -(-0.04): Unity's z flipped
    expect(d.colliders.every((c) => c.shape === 'sphere')).toBe(true);
  });

  test('VRM 1.0: the last joint is the tail; extended colliders; unknown extended specVersion falls back', () => {
    const json = strandJSON({ n: 3 });
    let d = readVRMSpringBones(json);
    expect(d.version).toBe('1.0');
    expect(d.warnings).toEqual([]);
    expect(d.springs[0]!.joints.map((j) => [j.node, j.tail])).toEqual([[1, 2], [2, 3], [3, 4]]);
    expect(d.colliders.map((c) => c.shape)).toEqual(['sphere', 'capsule', 'plane']);
    expect(d.colliders[2]!.normal).toEqual([0, 1, 0]);
    expect(d.colliderGroups.map((g) => g.colliders)).toEqual([[0, 1], [2]]);
    // Without the extension (or an unknown version of it): VRMC_springBone's own shape.
    expect(readVRMSpringBones(json, { extendedColliders: false }).colliders[2]!.shape).toBe('sphere');
    json.extensions.VRMC_springBone.colliders[2].extensions.VRMC_springBone_extended_collider.specVersion = '2.0';
    d = readVRMSpringBones(json);
    expect(d.colliders[2]!.shape).toBe('sphere');
    expect(d.colliders[2]!.radius).toBe(0.5);
    expect(d.warnings.length).toBe(1);
    expect(d.warnings[0]).toMatch(/colliders\[2\]\.extensions\.VRMC_springBone_extended_collider\.specVersion .*"2\.0"/);
    // inside shapes
    json.extensions.VRMC_springBone.colliders[2].extensions.VRMC_springBone_extended_collider = {
      specVersion: '1.0', shape: { capsule: { offset: [0, 0, 0], tail: [0, 1, 0], radius: 0.3, inside: true } },
    };
    expect(readVRMSpringBones(json).colliders[2]!.shape).toBe('insideCapsule');
  });

  test('malformed parts: skipped with a warning naming the path and value, or thrown with strict', () => {
    // [what, spoil, first warning, warnings (a skipped collider also leaves its group's reference)]
    const cases: [string, (j: Record<string, any>) => void, RegExp, number?][] = [
      ['missing shape', (j) => { delete j.extensions.VRMC_springBone.colliders[0].shape; }, /colliders\[0\]\.shape must hold a sphere or a capsule/, 2],
      ['collider index out of range', (j) => { j.extensions.VRMC_springBone.colliderGroups[0].colliders.push(9); }, /colliderGroups\[0\]\.colliders\[2\] must be the index of a valid collider: skipped, got 9/],
      ['collider group out of range', (j) => { j.extensions.VRMC_springBone.springs[0].colliderGroups.push(-1); }, /springs\[0\]\.colliderGroups\[2\] must be the index of a collider group: skipped, got -1/],
      ['node out of range', (j) => { j.extensions.VRMC_springBone.colliders[1].node = 99; }, /colliders\[1\]\.node must be a node index in \[0, 5\].*got 99/, 2],
      ['joints not a chain', (j) => { j.extensions.VRMC_springBone.springs[0].joints[2].node = 5; }, /joints\[2\]\.node must be a descendant of the joint before it \(node 2\).*got 5/, 2],
      ['drag out of range', (j) => { j.extensions.VRMC_springBone.springs[0].joints[0].dragForce = 3; }, /joints\[0\]\.dragForce must be a finite number in \[0, 1\]/],
      ['zero gravityDir', (j) => { j.extensions.VRMC_springBone.springs[0].joints[0].gravityDir = [0, 0, 0]; }, /gravityDir must be a non-zero vector/],
    ];
    for (const [what, spoil, message, count] of cases) {
      const json = strandJSON();
      spoil(json);
      const d = readVRMSpringBones(json);
      expect(d.warnings.length, what).toBe(count ?? 1);
      expect(d.warnings[0], what).toMatch(message);
      let thrown: unknown;
      try { readVRMSpringBones(json, { strict: true }); } catch (e) { thrown = e; }
      expect(thrown, what).toBeInstanceOf(PendulaError);
      expect((thrown as PendulaError).code).toBe('INVALID_ARGUMENT');
      expect((thrown as PendulaError).field, what).toMatch(/^extensions\.VRMC_springBone\./);
    }
    // Not a chain: the spring is cut, joint 2 (whose next is not below it) is not simulated.
    const json = strandJSON();
    json.extensions.VRMC_springBone.springs[0].joints[2].node = 5;
    expect(readVRMSpringBones(json).springs[0]!.joints.map((j) => [j.node, j.tail])).toEqual([[1, 2]]);
    // The clamped drag.
    const drag = strandJSON();
    drag.extensions.VRMC_springBone.springs[0].joints[0].dragForce = 3;
    expect(readVRMSpringBones(drag).springs[0]!.joints[0]!.dragForce).toBe(1);
  });

  test('an unknown specVersion skips VRMC_springBone (then 0.x is read if there); not JSON is a PendulaError', () => {
    const json = strandJSON();
    json.extensions.VRMC_springBone.specVersion = '0.9';
    const d = readVRMSpringBones(json);
    expect(d.version).toBe('none');
    expect(d.springs).toEqual([]);
    expect(d.warnings[0]).toMatch(/specVersion must be one of 1\.0, 1\.0-beta.*got "0\.9"/);
    const both = { ...godetteJSON() };
    both.extensions = { ...both.extensions, VRMC_springBone: { specVersion: '9' } };
    expect(readVRMSpringBones(both).version).toBe('0.x');
    expect(() => readVRMSpringBones(null)).toThrow(PendulaError);
    expect(() => readVRMSpringBones('{}')).toThrow(/the glTF JSON must be an object/);
    expect(readVRMSpringBones({ nodes: [] })).toMatchObject({ version: 'none', springs: [], warnings: [] });
  });
});

describe('PendulaVRM', () => {
  test('Godette from three-vrm and from the raw glTF JSON: the same 16 joints, parameters and colliders', async () => {
    const a = await loadGLTF(bytes, true);
    const vrm = a.userData.vrm as VRM;
    const manager = vrm.springBoneManager!;
    const fromVRM = new PendulaVRM(pendula.createWorld(), vrm);
    expect(fromVRM.source).toBe('three-vrm');
    expect(vrm.springBoneManager).toBeNull();      // replaced: vrm.update no longer runs it
    expect(fromVRM.replaced).toBe(manager);
    const b = await loadGLTF(bytes, false);          // plain GLTFLoader: no three-vrm
    const fromJSON = new PendulaVRM(pendula.createWorld(), b);
    expect(fromJSON.source).toBe('0.x');
    expect(fromJSON.warnings).toEqual([]);
    expect(fromVRM.joints.length).toBe(16);
    expect(fromJSON.joints.length).toBe(16);
    const byName = (p: PendulaVRM) => new Map(p.joints.map((j) => [j.bone.name, j]));
    const ja = byName(fromVRM), jb = byName(fromJSON);
    for (const [name, j] of ja) {
      const k = jb.get(name)!;
      expect(k, name).toBeDefined();
      expect(k.length).toBeCloseTo(j.length, 6);
      expect(k.params.settlingTime).toBeCloseTo(j.params.settlingTime, 6);
      expect(k.params.dampingRatio).toBeCloseTo(j.params.dampingRatio, 6);
    }
    const hair = ja.get('FrontHair_L')!;
    console.log(`FrontHair_L: stiffness 2.5, drag 0.4, bar ${hair.length.toFixed(4)} m -> settling ${hair.params.settlingTime.toFixed(4)} s, damping ${hair.params.dampingRatio.toFixed(4)}`);
    expect(fromVRM.colliders.length).toBe(4);
    expect(fromJSON.colliders.length).toBe(4);
    expect(fromJSON.colliders.map((c) => c.radius).sort()).toEqual(fromVRM.colliders.map((c) => c.radius).sort());
    for (const springs of [fromVRM, fromJSON]) {
      const bone = springs.joints.find((j) => j.bone.name === 'FrontHair_L')!.bone;
      const p = springs.rig.getBoneParams(bone);
      expect(p).toMatchObject({ kinematic: false, inertia: 1, targetSpace: 'parent', collisionRadius: 0.02 });
      // Its bone group meets collider group 1: the two spheres on the head, and only them.
      const met = springs.colliders.filter((c) => ((p.collisionMask >>> 0) & (1 << c.group)) !== 0);
      expect(met.map((c) => [c.bone.name, c.radius]).sort()).toEqual([['head_Armature', 0.15000000596046448], ['head_Armature', 1]]);
    }
  });

  test('a hit on the hair moves it, and it settles back', async () => {
    const g = await loadGLTF(bytes, true);
    const vrm = g.userData.vrm as VRM;
    const springs = new PendulaVRM(pendula.createWorld({ sleep: false }), vrm);
    const ribbon = springs.joints.find((j) => j.bone.name === 'Ribbon')!;
    for (let k = 0; k < 30; k++) { vrm.update(1 / 60); springs.update(1 / 60); }
    const { tree, joint } = springs.rig.treeJointOf(ribbon.bone)!;
    const at = () => new Vector3().fromArray(tree.tailPositions, 3 * joint);
    const rest = at();
    const start = rest.clone().add(new Vector3(0, 0, -1));
    const hits = springs.raycast(new Raycaster(start, new Vector3(0, 0, 1)));
    expect(hits.length).toBeGreaterThan(0);
    expect(springs.rig.hitBone(ribbon.bone, [0, 0, 0.03])).toBe(1);
    let most = 0;
    for (let k = 0; k < 120; k++) {
      vrm.update(1 / 60); springs.update(1 / 60);
      most = Math.max(most, at().distanceTo(rest));
    }
    console.log(`ribbon pushed 3 cm: its tip moved up to ${(most * 1000).toFixed(1)} mm, ${(at().distanceTo(rest) * 1000).toFixed(2)} mm away after 2 s`);
    expect(most).toBeGreaterThan(0.01);
    expect(at().distanceTo(rest)).toBeLessThan(0.002);
  });

  test('malformed files import what is valid, with warnings; strict throws a PendulaError; never a crash', async () => {
    const json = strandJSON({ n: 3 });
    json.extensions.VRMC_springBone.colliders[0].node = 42;
    json.extensions.VRMC_springBone.springs[0].joints[3].node = 5;  // the tail is not below joint 2
    const g = await parseJSON(json, false);
    const world = pendula.createWorld();
    const s = new PendulaVRM(world, g);
    expect(s.joints.map((j) => j.bone.name)).toEqual(['strand0', 'strand1']);
    expect(s.colliders.length).toBe(2);             // the capsule and the plane
    expect(s.warnings).toEqual([
      'extensions.VRMC_springBone.colliders[0].node must be a node index in [0, 5]: skipped, got 42',
      'extensions.VRMC_springBone.colliderGroups[0].colliders[0] must be the index of a valid collider: skipped, got 0',
      'extensions.VRMC_springBone.springs[0].joints[3].node must be a descendant of the joint before it (node 3): the spring is cut there, node 3 is not simulated, got 5',
    ]);
    expect(() => new PendulaVRM(world, g, { strict: true })).toThrow(PendulaError);
    expect(() => new PendulaVRM(world, {} as never)).toThrow(/avatar must be a three-vrm VRM or a GLTFLoader result/);
    expect(() => new PendulaVRM(world, g, { body: 'soft' as never })).toThrow(/body must be 'react', 'pinned' or 'none', got soft/);
    for (let k = 0; k < 10; k++) s.update(1 / 60);
    expect(Number.isFinite(s.rig.trees[0]!.tailPositions[0]!)).toBe(true);
  });
});
