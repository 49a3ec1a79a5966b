// PendulumRig on procedural skinned columns: structure, exact playback, hits from raycasts on the
// animated surface, return to the animation, scale, no allocation per frame.
import { describe, expect, it } from 'vitest';
import { AnimationMixer, Group, Quaternion, Raycaster, Skeleton, Vector3 } from 'three';
import { PendulaError, type World } from '@pendula/core';
import { PendulumRig, PendulumRigHelper } from '@pendula/three';
import { allocationsDuring } from '../allocations.js';
import { pendula } from '../core/helpers.js';
import { skinnedColumn, swayClip } from './fixtures.js';

async function world(options = {}): Promise<World> {
  return (await pendula()).createWorld(options);
}

const errorOf = (rig: PendulumRig, j: number): number => Math.hypot(rig.trees[0]!.errors[2 * j]!, rig.trees[0]!.errors[2 * j + 1]!);

describe('PendulumRig structure', () => {
  it('makes one joint per bone, bars toward the primary child, a half-length virtual tail at leaves, a kinematic root', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(w, mesh, { defaults: { dampingRatio: 0.4 }, bones: { bone2: { settlingTime: 0.9 } } });
    expect(rig.bones).toEqual(bones);
    expect(rig.trees).toHaveLength(1);
    const tree = rig.trees[0]!;
    expect(tree.jointCount).toBe(4);
    expect(tree.getJointParams(0).kinematic).toBe(true);
    expect(tree.getJointParams(1)).toMatchObject({ kinematic: false, dampingRatio: 0.4, settlingTime: 0.5 });
    expect(tree.getJointParams(2).settlingTime).toBe(0.9);
    // joint positions at 0, 0.5, 1, 1.5 m; the leaf's virtual tail is half its parent's bar.
    expect(Array.from(tree.jointPositions)).toEqual([0, 0, 0, 0, 0.5, 0, 0, 1, 0, 0, 1.5, 0]);
    expect(Array.from(tree.tailPositions.subarray(9))).toEqual([0, 1.75, 0]);
    w.dispose();
  });

  it('takes per-bone parameters from a function of bone and depth', async () => {
    const w = await world();
    const { mesh } = skinnedColumn(5, 0.2);
    const rig = new PendulumRig(w, mesh, { bones: (_b, depth) => ({ settlingTime: 0.2 + 0.1 * depth }) });
    expect([1, 2, 3, 4].map((j) => rig.trees[0]!.getJointParams(j).settlingTime)).toEqual([0.3, 0.4, 0.5, 0.6].map((x) => expect.closeTo(x, 12)));
    w.dispose();
  });

  it('pins no rig whole by default: a rope of 50 one-centimetre bones swings, and pinShorterThan given pins it as asked', async () => {
    const w = await world({ sleep: false });
    const kinematic = (rig: PendulumRig): number => rig.bones.filter((_b, j) => rig.trees[0]!.getJointParams(j).kinematic).length;
    // Its size is 0.49 m, so 3% of it (14.7 mm) is longer than every bar (10 mm, the leaf's 5 mm).
    const rope = new PendulumRig(w, skinnedColumn(50, 0.01, 0.003).mesh);
    expect(rope.size).toBeCloseTo(0.49, 12);
    expect(rope.pinnedBelow).toBeCloseTo(0.0025, 12);  // a quarter of its longest bar
    expect(kinematic(rope)).toBe(1);                    // the root alone
    expect(rope.hitBone(rope.bones[25]!, [0.005, 0, 0])).toBe(1);
    rope.update(1 / 60);
    rope.update(1 / 60);
    const swing = Math.max(...rope.bones.map((_b, j) => Math.hypot(rope.trees[0]!.errors[2 * j]!, rope.trees[0]!.errors[2 * j + 1]!)));
    console.log(`rope of 50 x 1 cm: size ${rope.size.toFixed(3)} m, pinned below ${(1000 * rope.pinnedBelow).toFixed(2)} mm, ${kinematic(rope)} kinematic, largest swing after a 5 mm push ${swing.toFixed(3)} rad`);
    expect(swing).toBeGreaterThan(0.1);
    // Asked for, 3% of its size pins every bar but none longer.
    const pinned = new PendulumRig(w, skinnedColumn(50, 0.01, 0.003).mesh, { pinShorterThan: 0.03 });
    expect(pinned.pinnedBelow).toBeCloseTo(0.0147, 12);
    expect(kinematic(pinned)).toBe(50);
    expect(pinned.hitBone(pinned.bones[25]!, [0.005, 0, 0])).toBe(0);  // nothing can take a push
    // Where the skeleton has long bars, the default is 3% of its size as before (four 0.5 m bones,
    // 1.5 m from the first joint to the last: 0.045 m, under a quarter of 0.5 m).
    const column = new PendulumRig(w, skinnedColumn(4, 0.5).mesh);
    expect(column.pinnedBelow).toBeCloseTo(0.03 * 1.5, 12);
    expect(kinematic(column)).toBe(1);
    w.dispose();
  });

  it('rejects a non-uniform scale and a target without bones, with a PendulaError', async () => {
    const w = await world();
    const { mesh } = skinnedColumn(3, 0.5);
    const g = new Group();
    g.scale.set(1, 2, 1);
    g.add(mesh);
    expect(() => new PendulumRig(w, mesh)).toThrow(/uniform scale/);
    expect(() => new PendulumRig(w, new Group() as never)).toThrow(PendulaError);
    expect(w.treeCount).toBe(0);
    w.dispose();
  });
});

describe('playback and hits', () => {
  it('with no hit, 1,000 frames leave every bone exactly as the animation puts it', async () => {
    const w = await world();
    const a = skinnedColumn(6, 0.3), b = skinnedColumn(6, 0.3);
    const clip = swayClip(a.bones);
    const mixA = new AnimationMixer(a.mesh), mixB = new AnimationMixer(b.mesh);
    mixA.clipAction(clip).play();
    mixB.clipAction(clip).play();
    const rig = new PendulumRig(w, a.mesh, { defaults: { dampingRatio: 0.3 } });
    for (let f = 0; f < 1000; f++) {
      mixA.update(1 / 60);
      mixB.update(1 / 60);
      rig.update(1 / 60);
      for (let i = 0; i < 6; i++) {
        const qa = a.bones[i]!.quaternion, qb = b.bones[i]!.quaternion;
        if (!(Object.is(qa.x, qb.x) && Object.is(qa.y, qb.y) && Object.is(qa.z, qb.z) && Object.is(qa.w, qb.w))) {
          throw new Error(`frame ${f} bone ${i}: ${qa.toArray()} != ${qb.toArray()}`);
        }
      }
    }
    w.dispose();
  });

  it('a raycast hit finds the bones skinning the point on the animated surface and pushes them', async () => {
    const w = await world({ sleep: false });
    const { mesh, bones } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(w, mesh, { defaults: { settlingTime: 0.5, dampingRatio: 0.5 } });
    // Bend the column: its root turns 90 degrees about Z, so the body lies along -X.
    bones[0]!.quaternion.setFromAxisAngle(new Vector3(0, 0, 1), Math.PI / 2);
    rig.update(1 / 60);
    const ray = new Raycaster(new Vector3(-1.15, 0, 5), new Vector3(0, 0, -1));
    const hits = rig.raycast(ray);
    expect(hits.length).toBeGreaterThan(0);                 // the bent body is hit ...
    const upright = rig.raycast(new Raycaster(new Vector3(0, 1.15, 5), new Vector3(0, 0, -1)));
    expect(upright).toHaveLength(0);                         // ... not where the bind pose was
    // At 1.15 m along the body, between the centres of bone1 (0.75 m) and bone2 (1.25 m).
    const { bones: under, weights } = rig.skinningAt(hits[0]!);
    expect(under.map((b) => b.name)).toEqual(['bone1', 'bone2']);
    expect(weights[0]).toBeCloseTo(0.2, 4);
    expect(weights[1]).toBeCloseTo(0.8, 4);
    const n = rig.hit(hits[0]!, new Vector3(0, 0, -1), 0.2);
    expect(n).toBe(2);
    rig.update(1 / 60);
    expect(errorOf(rig, 2)).toBeGreaterThan(0.05);          // pushed
    expect(errorOf(rig, 1)).toBeGreaterThan(1e-4);          // its father is pulled (son pursuit)
    expect(errorOf(rig, 3)).toBeGreaterThan(1e-3);          // its son follows (father pursuit)
    expect(errorOf(rig, 0)).toBe(0);                        // the kinematic root does not move
    w.dispose();
  });

  it('raycasts and hits every mesh skinned to its bones, whatever its Skeleton object and bone order', async () => {
    // Issue 18, point 1: SkeletonUtils.clone gives each mesh of a model its own Skeleton over the
    // same bones; the rig gathered its meshes by skeleton identity, so the BCN man's head and legs
    // could not be hit. Here a second mesh lists the same bones in reverse order.
    const w = await world({ sleep: false });
    const { mesh, bones } = skinnedColumn(4, 0.5);
    const group = new Group();
    group.add(mesh);
    const other = mesh.clone() as typeof mesh;  // (a SkinnedMesh clone shares the skeleton: rebind it)
    other.geometry = mesh.geometry.clone();
    const index = other.geometry.getAttribute('skinIndex');
    for (let v = 0; v < index.count; v++) for (let k = 0; k < 4; k++) index.setComponent(v, k, 3 - index.getComponent(v, k));
    other.position.x = 1;  // beside the first, bound to the same bones
    group.add(other);
    group.updateMatrixWorld(true);
    other.bind(new Skeleton([...bones].reverse()), mesh.bindMatrix);
    const rig = new PendulumRig(w, mesh);
    expect(rig.meshes).toContain(other);
    const hits = rig.raycast(new Raycaster(new Vector3(1, 1.5, 5), new Vector3(0, 0, -1)));  // the second mesh, at bone 3's height
    expect(hits[0]?.object).toBe(other);
    const { bones: hitBones } = rig.skinningAt(hits[0]!);
    expect(hitBones.map((b) => b.name).sort()).toEqual(['bone2', 'bone3']);  // the bones skinning y = 1.5, by the mesh's own order
    expect(rig.hit(hits[0]!, new Vector3(0, 0, -1), 0.1)).toBe(2);
    w.dispose();
  });

  it('updateMatrices: false leaves the matrices to the render, moves the bones the same, and still raycasts the current pose', async () => {
    const w = await world({ sleep: false });
    const a = skinnedColumn(4, 0.5), b = skinnedColumn(4, 0.5);
    const defaults = { settlingTime: 0.5, dampingRatio: 0.5 };
    const ra = new PendulumRig(w, a.mesh, { defaults }), rb = new PendulumRig(w, b.mesh, { defaults, updateMatrices: false });
    for (const { bones } of [a, b]) bones[0]!.quaternion.setFromAxisAngle(new Vector3(0, 0, 1), Math.PI / 2);
    ra.hitBone(a.bones[2]!, [0, 0, 0.2]);
    rb.hitBone(b.bones[2]!, [0, 0, 0.2]);
    w.step(1 / 60);
    ra.apply();
    rb.apply();
    for (let i = 0; i < 4; i++) expect(b.bones[i]!.quaternion.toArray()).toEqual(a.bones[i]!.quaternion.toArray());
    const tip = (bones: typeof a.bones) => new Vector3().setFromMatrixPosition(bones[3]!.matrixWorld);
    expect(tip(a.bones).distanceTo(tip(b.bones))).toBeGreaterThan(1);  // b's matrices: still the bind pose
    // The raycast brings them up to date: the bent body is hit where it is now.
    const hits = rb.raycast(new Raycaster(new Vector3(-1.15, 0, 5), new Vector3(0, 0, -1)));
    expect(hits.length).toBeGreaterThan(0);
    expect(tip(a.bones).distanceTo(tip(b.bones))).toBeLessThan(1e-12);
    expect(() => new PendulumRig(w, skinnedColumn().mesh, { updateMatrices: 1 as unknown as boolean }))
      .toThrow(/updateMatrices must be a boolean, got 1/);
    w.dispose();
  });

  it('blends bones by skin weight between segments', async () => {
    const w = await world();
    const { mesh } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(w, mesh);
    rig.update(1 / 60);
    // At 0.95 m: 40% of the way from bone1's centre (0.75 m) to bone2's (1.25 m).
    const hit = rig.raycast(new Raycaster(new Vector3(0, 0.95, 5), new Vector3(0, 0, -1)))[0]!;
    const { bones, weights } = rig.skinningAt(hit);
    expect(bones.map((b) => b.name)).toEqual(['bone1', 'bone2']);
    expect(weights[0]).toBeCloseTo(0.6, 2);
    expect(weights[1]).toBeCloseTo(0.4, 2);
    w.dispose();
  });

  it('returns to the animation after a hit, and un-animated bones return exactly to their pose', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(5, 0.3);
    const rest = bones.map((b) => b.quaternion.clone());
    const rig = new PendulumRig(w, mesh, { defaults: { settlingTime: 0.4, dampingRatio: 0.6 } });
    rig.hitBone(bones[3]!, new Vector3(0.2, 0, 0.1));
    let peak = 0, settledAt = -1;
    for (let f = 0; f < 600; f++) {
      rig.update(1 / 60);
      const worst = Math.max(...bones.map((b, i) => b.quaternion.angleTo(rest[i]!)));
      peak = Math.max(peak, worst);
      if (worst > 0.05 * peak) settledAt = -1;
      else if (settledAt < 0) settledAt = (f + 1) / 60;
    }
    expect(peak).toBeGreaterThan(0.1);
    expect(settledAt).toBeGreaterThan(0);
    expect(settledAt).toBeLessThan(3 * 0.4 + 0.5);           // chains re-excite each other: longer than Ts
    expect(rig.trees[0]!.sleeping).toBe(true);
    for (let i = 0; i < 5; i++) expect(bones[i]!.quaternion.equals(rest[i]!)).toBe(true);
    w.dispose();
  });

  it('reacts the same at any model scale: a model scaled by 0.01 or 100, hit 0.01 or 100 times as hard', async () => {
    const reaction = async (s: number): Promise<number[]> => {
      const w = await world({ sleep: false });
      const { mesh, bones } = skinnedColumn(4, 0.5);
      const g = new Group();
      g.scale.setScalar(s);
      g.rotation.set(0.3, 0.2, 0.1);
      g.position.set(5 * s, 0, -2 * s);
      g.add(mesh);
      g.updateMatrixWorld(true);
      const rig = new PendulumRig(w, mesh);
      rig.hitBone(bones[2]!, new Vector3(0.15 * s, 0, 0.05 * s));
      const out: number[] = [];
      for (let f = 0; f < 60; f++) {
        rig.update(1 / 60);
        for (let j = 0; j < 4; j++) out.push(errorOf(rig, j));
      }
      w.dispose();
      return out;
    };
    const one = await reaction(1), small = await reaction(0.01), big = await reaction(100);
    expect(Math.max(...one)).toBeGreaterThan(0.1);
    for (let k = 0; k < one.length; k++) {
      expect(Math.abs(small[k]! - one[k]!)).toBeLessThan(1e-4);
      expect(Math.abs(big[k]! - one[k]!)).toBeLessThan(1e-4);
    }
  });

  it('rejects bad hits with a clear error', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(3, 0.5);
    const rig = new PendulumRig(w, mesh);
    const other = skinnedColumn(3, 0.5);
    rig.update(1 / 60);
    const hit = new PendulumRig(w, other.mesh).raycast(new Raycaster(new Vector3(0, 0.7, 5), new Vector3(0, 0, -1)))[0]!;
    expect(() => rig.hit(hit, new Vector3(1, 0, 0), 0.1)).toThrow(/not with a mesh skinned by this rig/);
    const own = rig.raycast(new Raycaster(new Vector3(0, 0.7, 5), new Vector3(0, 0, -1)))[0]!;
    expect(() => rig.hit(own, new Vector3(0, 0, 0), 0.1)).toThrow(/direction must be a finite non-zero vector/);
    expect(() => rig.hit(own, new Vector3(1, 0, 0), Number.NaN)).toThrow(/strength must be a finite number/);
    // All or nothing (issue 16): refused before any bone is pushed.
    expect(() => rig.hit(own, new Vector3(1, 0, 0), 2e6)).toThrow(/^strength must be at most 1000000 m, got 2000000$/);
    expect(() => rig.hit(own, new Vector3(1, 0, 0), 0.1, { duration: 61 })).toThrow(/^duration must be in \[0, 60\] s, got 61$/);
    expect(() => rig.hit(own, new Vector3(1, 0, 0), 0.1, { duration: Number.NaN })).toThrow(/^duration must be in \[0, 60\] s, got NaN$/);
    expect(() => rig.hitBone(other.bones[1]!, [1, 0, 0])).toThrow(/is not part of this rig/);
    // Issue 16: TypeErrors before.
    expect(() => rig.hitBone(null as never, [1, 0, 0])).toThrow(/^bone must be a bone of this rig, got null$/);
    expect(() => rig.hitBone(bones[1]!, null as never)).toThrow(/^displacement must be an array of 3 numbers or an \{ x, y, z \} object \(a Vector3\), got null$/);
    expect(() => new PendulumRig(w, null as never)).toThrow(/^PendulumRig: target must be a SkinnedMesh, a Skeleton or a root Bone, got null$/);
    expect(rig.trees[0]!.settleTime()).toBe(0);  // nothing was pushed
    void bones;
    w.dispose();
  });
});

// The allocation tests run the built packages (dist/, made by `npm test` before vitest), the code
// users run: vitest's module transform of the sources adds allocations of its own.
describe('per-frame cost', () => {
  it('allocates nothing per frame: 10,000 frames of animation, capture, step, apply and helper', async () => {
    const core = await import('../../packages/core/dist/index.js');
    const three = await import('../../packages/three/dist/index.js');
    const w = (await core.loadPendula()).createWorld({ sleep: false });
    const { mesh, bones } = skinnedColumn(8, 0.2);
    // The animation, precomputed: three's AnimationMixer allocates on its own (about 14 bytes an
    // update), and everything below the measuring loop counts.
    const mixer = new AnimationMixer(mesh);
    mixer.clipAction(swayClip(bones)).play();
    const frames = 120, keys = new Float64Array(frames * 4 * bones.length);
    for (let f = 0; f < frames; f++) {
      mixer.update(1 / 60);
      bones.forEach((b, i) => b.quaternion.toArray(keys, 4 * (f * bones.length + i)));
    }
    const rig = new three.PendulumRig(w as never, mesh);  // dist types name src types: cast
    const helper = new three.PendulumRigHelper(rig);
    w.setWind({ direction: [1, 0, 0.4], strength: 4, gustiness: 0.8, gustFrequency: 1 });  // keeps it all moving
    let f = 0;
    const frame = (): void => {
      const at = 4 * (f++ % frames) * bones.length;
      for (let i = 0; i < bones.length; i++) bones[i]!.quaternion.fromArray(keys, at + 4 * i);
      rig.update(1 / 60);
      helper.update();
    };
    // Up to 3 measurements: code V8 optimises late boxes doubles for a while; a real allocation
    // per frame shows in every one. Under 1 byte per frame: one object per frame is over 16.
    let found = await allocationsDuring(frame, 10000);
    for (let i = 1; i < 3 && found.bytes >= 10000; i++) found = await allocationsDuring(frame, 10000);
    expect(Math.hypot(rig.trees[0]!.errors[10]!, rig.trees[0]!.errors[11]!)).toBeGreaterThan(0);  // reacting
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(10000);
    helper.dispose();
    w.dispose();
  });

  it('the measurement sees an allocation when there is one', async () => {
    const core = await import('../../packages/core/dist/index.js');
    const w = (await core.loadPendula()).createWorld();
    const tree = w.addTree({ joints: [{ parent: -1, tail: [0, 1, 0] }] });
    let sink: unknown = null;  // escapes: V8 may not elide the allocation
    const found = await allocationsDuring(() => { sink = tree.getJointParams(0); }, 2000);  // a fresh object per call
    expect(sink).not.toBeNull();
    expect(found.bytes).toBeGreaterThan(2000 * 32);
    w.dispose();
  });
});
