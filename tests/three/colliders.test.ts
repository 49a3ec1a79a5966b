// Colliders in the adapter (issue 13, point 2, first part): colliders riding on a rig's bones (in
// the bone's units, moving with its output), world colliders following an object, the helper's
// wires, and exact playback kept while nothing touches.
import { describe, expect, it } from 'vitest';
import { AnimationMixer, Mesh, Object3D, SphereGeometry, Vector3 } from 'three';
import { PendulaError, type Tree, type World } from '@pendula/core';
import { createBodyColliders, createRope, ObjectCollider, PendulumRig, PendulumRigHelper } from '@pendula/three';
import { pendula, thrown } from '../core/helpers.js';
import { skinnedColumn, swayClip } from './fixtures.js';

/** The deepest penetration of a tree's mass points and bars (radius r) into a sphere (c, R). */
function penetration(tree: Tree, c: Vector3, R: number, r: number): number {
  let worst = -Infinity;
  const a = tree.jointPositions, b = tree.tailPositions;
  const p = new Vector3(), q = new Vector3();
  for (let i = 0; i < tree.jointCount; i++) {
    p.fromArray(a, 3 * i);
    q.fromArray(b, 3 * i);
    let best = Infinity;
    for (let k = 0; k <= 50; k++) best = Math.min(best, p.clone().lerp(q, k / 50).distanceTo(c));
    worst = Math.max(worst, R + r - best);
  }
  return worst;
}

async function world(): Promise<World> {
  return (await pendula()).createWorld();
}

describe('rig.addCollider', () => {
  it('rides on the bone, in its units: a column swung into a rope pushes it aside', async () => {
    for (const scale of [1, 100]) {
      const w = await world();
      const { mesh, bones } = skinnedColumn(4, 0.5);
      mesh.scale.setScalar(scale);
      mesh.updateMatrixWorld(true);
      const rig = new PendulumRig(w, mesh);
      const ball = rig.addCollider(bones[3]!, { radius: 0.15, position: [0, 0.2, 0] });  // at the top, in bone units
      expect(ball.tree).toBe(rig.trees[0]);
      const rope = createRope({ world: w, segments: 10, length: 1.2 * scale, anchor: [0.3 * scale, 2.2 * scale, 0] });
      for (let j = 0; j < 10; j++) rope.tree.setJointParams(j, { collisionRadius: 0.01 * scale });
      const centre = new Vector3();
      let worst = -Infinity, contacts = 0, pushed = 0;
      for (let f = 0; f < 90; f++) {
        if (f === 5) rig.hitBone(bones[3]!, [0.6 * scale, 0, 0]);  // the top swings toward the rope
        rig.update(1 / 60);
        contacts = Math.max(contacts, w.stats().contacts);
        bones[3]!.updateWorldMatrix(true, false);
        centre.set(0, 0.2, 0).applyMatrix4(bones[3]!.matrixWorld);  // where the rider is now
        worst = Math.max(worst, penetration(rope.tree, centre, 0.15 * scale, 0.01 * scale) / scale);
        for (let j = 0; j < 10; j++) pushed = Math.max(pushed, rope.tree.tailPositions[3 * j]! / scale - 0.3);
      }
      expect(contacts, `scale ${scale}`).toBeGreaterThan(0);
      expect(worst, `scale ${scale}`).toBeLessThan(1e-3);  // per unit of scale (the rig steps first: its rider is where it is now)
      expect(pushed, `scale ${scale}`).toBeGreaterThan(0.02);
      w.dispose();
    }
  });

  it('keeps exact playback while nothing touches, and names bad input', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(w, mesh);
    rig.addCollider(bones[2]!, { shape: 'capsule', radius: 0.1, halfLength: 0.2 });
    createRope({ world: w, segments: 6, length: 0.6, anchor: [5, 1, 0] });  // far away
    const mixer = new AnimationMixer(mesh);
    mixer.clipAction(swayClip(bones)).play();
    const expected = new Object3D();
    for (let f = 0; f < 60; f++) {
      mixer.update(1 / 60);
      const animated = bones.map((b) => b.quaternion.toArray());
      rig.update(1 / 60);
      bones.forEach((b, i) => expect(b.quaternion.toArray()).toEqual(animated[i]));
    }
    expect(expected).toBeDefined();
    const other = skinnedColumn(2, 0.5);
    expect(thrown(() => rig.addCollider(other.bones[1]!)).message).toBe("addCollider: bone 'bone1' is not part of this rig");
    expect(thrown(() => rig.addCollider(bones[1]!, { radius: '1' } as never)).message).toBe("addCollider: radius must be a number, got '1'");
    expect(thrown(() => rig.addCollider(bones[1]!, { shape: 'box' } as never)).field).toBe('shape');
    expect(thrown(() => rig.addCollider(bones[1]!, { size: 1 } as never)).field).toBe('options.size');
    expect(rig.colliders).toHaveLength(1);
    w.dispose();
  });
});

describe('createBodyColliders', () => {
  it('fits capsules to the skin; the body keeps its animation exactly, and other trees stay out', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(4, 0.5, 0.1);
    const rig = new PendulumRig(w, mesh);
    const made = createBodyColliders(rig);
    // The column's bones 0-2 have a child: a capsule along it; the top bone is a leaf: a sphere.
    expect(made.map((c) => c.shape)).toEqual(['capsule', 'capsule', 'capsule', 'sphere']);
    for (const c of made.slice(0, 3)) {
      expect(c.radius).toBeCloseTo(0.1, 2);  // the column's radius
      expect(c.halfLength).toBeCloseTo(0.25, 6);
    }
    for (const b of bones) {
      const { tree, joint } = rig.treeJointOf(b)!;
      expect(tree.getJointParams(joint).collisionMask & 2).toBe(0);  // the body does not push itself
    }
    // A rope swinging into the column stays out of it; the column plays its clip bit for bit.
    const rope = createRope({ world: w, segments: 10, length: 1, anchor: [0.12, 1.6, 0], inertia: 0 });
    for (let j = 0; j < 10; j++) rope.tree.setJointParams(j, { collisionRadius: 0.01 });
    const mixer = new AnimationMixer(mesh);
    mixer.clipAction(swayClip(bones, 2, 0.05)).play();
    let inside = -Infinity;
    const axis = new Vector3(), a = new Vector3(), b = new Vector3();
    for (let f = 0; f < 120; f++) {
      mixer.update(1 / 60);
      const animated = bones.map((x) => x.quaternion.toArray());
      if (f === 10) rope.tree.perturb(9, [-0.6, 0, 0]);
      rig.update(1 / 60);
      bones.forEach((x, i) => expect(x.quaternion.toArray()).toEqual(animated[i]));
      // The rope's mass points against the column's axis (bones 0-2 and their children).
      for (let i = 0; i < 3; i++) {
        bones[i]!.getWorldPosition(a);
        bones[i + 1]!.getWorldPosition(b);
        for (let j = 0; j < 10; j++) {
          const p = new Vector3().fromArray(rope.tree.tailPositions, 3 * j);
          const d = b.clone().sub(a), t = Math.min(1, Math.max(0, p.clone().sub(a).dot(d) / d.lengthSq()));
          axis.copy(a).addScaledVector(d, t);
          inside = Math.max(inside, 0.1 + 0.01 - p.distanceTo(axis));
        }
      }
    }
    expect(inside).toBeLessThan(1e-3);
    expect(thrown(() => createBodyColliders(rig, { quantile: 0 })).code).toBe('OUT_OF_RANGE');
    w.dispose();
  });
});

describe('ObjectCollider', () => {
  it('follows an object through a rope at 4 m/s without tunnelling, and pushes it', async () => {
    for (const hz of [30, 60]) {
      const w = await world();
      const rope = createRope({ world: w, segments: 10, length: 1, anchor: [0, 1, 0], inertia: 1 });
      for (let j = 0; j < 10; j++) rope.tree.setJointParams(j, { collisionRadius: 0.005 });
      const ball = new Mesh(new SphereGeometry(0.08));
      ball.position.set(-1, 0.5, 0);
      const collider = new ObjectCollider(w, ball, { radius: 0.08 });
      expect(collider.shape).toBe('sphere');
      let worst = -Infinity, pushed = 0;
      for (let f = 0; f < hz; f++) {
        ball.position.x = -1 + (4 * (f + 1)) / hz;
        collider.update();
        w.step(1 / hz);
        worst = Math.max(worst, penetration(rope.tree, ball.position, 0.08, 0.005));
        pushed = Math.max(pushed, ...Array.from({ length: 10 }, (_, j) => rope.tree.tailPositions[3 * j]!));
      }
      expect(worst, `${hz} Hz`).toBeLessThan(1e-3);
      expect(pushed, `${hz} Hz`).toBeGreaterThan(0.05);
      collider.dispose();
      expect(collider.collider.disposed).toBe(true);
      w.dispose();
    }
  });

  it('refuses what is not an object or a uniform scale', async () => {
    const w = await world();
    expect(thrown(() => new ObjectCollider(w, null as never)).message).toBe('ObjectCollider: object must be a three.js Object3D, got null');
    const squashed = new Object3D();
    squashed.scale.set(1, 2, 1);
    expect(thrown(() => new ObjectCollider(w, squashed))).toBeInstanceOf(PendulaError);
    expect(thrown(() => new ObjectCollider(w, new Object3D(), { radius: -1 })).code).toBe('OUT_OF_RANGE');
    w.dispose();
  });
});

describe('PendulumRigHelper', () => {
  it('draws each rig collider as wire circles of its radius about where its bone is', async () => {
    const w = await world();
    const { mesh, bones } = skinnedColumn(4, 0.5);
    mesh.scale.setScalar(2);
    mesh.updateMatrixWorld(true);
    const rig = new PendulumRig(w, mesh);
    rig.addCollider(bones[1]!, { radius: 0.1, position: [0, 0.25, 0] });
    const helper = new PendulumRigHelper(rig);
    rig.update(1 / 60);
    helper.update();
    const lines = helper.getObjectByName('colliders') as unknown as { geometry: { getAttribute(n: string): { array: Float32Array }; drawRange: { count: number } } };
    expect(lines.geometry.drawRange.count).toBe(2 * 3 * 24);  // a sphere: 3 circles of 24 segments
    const v = lines.geometry.getAttribute('position').array;
    const centre = new Vector3(0, 0.25, 0).applyMatrix4(bones[1]!.matrixWorld);
    for (let i = 0; i < 2 * 3 * 24; i++) {
      expect(new Vector3(v[3 * i], v[3 * i + 1], v[3 * i + 2]).distanceTo(centre)).toBeCloseTo(0.2, 5);  // radius x scale 2
    }
    helper.dispose();
    w.dispose();
  });
});
