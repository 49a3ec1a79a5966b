// The rig controls a game needs (issue 15, points 1-6): teleport and reset, rig-level queries and
// per-bone parameters, pushes on pinned bones, symmetric bars where children tie, a scale-free
// strength, and a helper that follows by itself.
import { describe, expect, it } from 'vitest';
import { Bone, Group, LineSegments, Quaternion, Raycaster, Scene, Vector3, type BufferAttribute } from 'three';
import type { Tree, World } from '@pendula/core';
import { createRope, PendulumCloth, PendulumRig, PendulumRigHelper } from '@pendula/three';
import { pendula } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

async function newWorld(): Promise<World> {
  return (await pendula()).createWorld();
}

/** The largest angle (rad) between a tree's outputs and its inputs: how far it deviates now. */
function deviation(trees: readonly Tree[]): number {
  let most = 0;
  for (const tree of trees) {
    const out = tree.outputRotations, local = tree.localRotations;
    for (let j = 0; j < tree.jointCount; j++) {
      const k = 4 * j;
      const dot = Math.abs(out[k]! * local[k]! + out[k + 1]! * local[k + 1]! + out[k + 2]! * local[k + 2]! + out[k + 3]! * local[k + 3]!);
      most = Math.max(most, 2 * Math.acos(Math.min(1, dot)));
    }
  }
  return most;
}

/** The deviation of one bone's pendulum (rad). */
function boneDeviation(rig: PendulumRig, bone: Bone): number {
  const { tree, joint } = rig.treeJointOf(bone)!;
  const out = tree.outputRotations, local = tree.localRotations, k = 4 * joint;
  const dot = Math.abs(out[k]! * local[k]! + out[k + 1]! * local[k + 1]! + out[k + 2]! * local[k + 2]! + out[k + 3]! * local[k + 3]!);
  return 2 * Math.acos(Math.min(1, dot));
}

/** The swing error of one bone's pendulum (rad): zero for a pinned bone. */
function boneError(rig: PendulumRig, bone: Bone): number {
  const { tree, joint } = rig.treeJointOf(bone)!;
  return Math.hypot(tree.errors[2 * joint]!, tree.errors[2 * joint + 1]!);
}

/** The helper's bars: its children are targets, bars, mass points, the hit arrow and colliders. */
function helperBars(helper: PendulumRigHelper): Float32Array {
  const bars = helper.children[1] as LineSegments;
  expect(bars).toBeInstanceOf(LineSegments);
  return (bars.geometry.getAttribute('position') as BufferAttribute).array as Float32Array;
}

/**
 * A quadruped-like skeleton of bare bones (units: m), as the unseen glTF of issue 15: a spine
 * forward (+z), a neck and a head with two ears placed symmetrically (the head's children tie
 * for its bar), four legs, and a tail of six 6 cm bones back (-z) whose tip's virtual leaf bar
 * (half its bone: 3 cm) is under 3% of the 1.5 m skeleton: pinned.
 */
function quadruped(scale = 1): { root: Bone; bone: (name: string) => Bone } {
  const bones = new Map<string, Bone>();
  const add = (name: string, parent: Bone | null, x: number, y: number, z: number): Bone => {
    const b = new Bone();
    b.name = name;
    b.position.set(x, y, z);
    if (parent) parent.add(b);
    bones.set(name, b);
    return b;
  };
  const hips = add('hips', null, 0, 0.6 * scale, 0);
  const spine = add('spine', hips, 0, 0, 0.3);
  const chest = add('chest', spine, 0, 0, 0.3);
  const neck = add('neck', chest, 0, 0.1, 0.15);
  const head = add('head', neck, 0, 0.15, 0.1);
  add('earL', head, 0.06, 0.1, 0);
  add('earR', head, -0.06, 0.1, 0);
  for (const [side, x] of [['L', 0.1], ['R', -0.1]] as const) {
    let front = add(`frontUpper${side}`, chest, x, -0.1, 0);
    front = add(`frontLower${side}`, front, 0, -0.25, 0);
    add(`frontFoot${side}`, front, 0, -0.25, 0);
    let back = add(`backUpper${side}`, hips, x, -0.1, 0);
    back = add(`backLower${side}`, back, 0, -0.25, 0);
    add(`backFoot${side}`, back, 0, -0.25, 0);
  }
  let tail = add('tail0', hips, 0, 0, -0.1);
  for (let i = 1; i < 6; i++) tail = add(`tail${i}`, tail, 0, 0, -0.06);
  hips.scale.setScalar(scale);
  hips.updateMatrixWorld(true);
  return { root: hips, bone: (name) => bones.get(name)! };
}

describe('teleport and reset', () => {
  it('teleport(): a character moved 50 m with inertia 1 does not swing; without it, it swings', async () => {
    const swing = async (teleport: boolean): Promise<number> => {
      const world = await newWorld();
      const { mesh } = skinnedColumn(5, 0.3);
      const group = new Group();
      group.add(mesh);
      group.updateMatrixWorld(true);
      const rig = new PendulumRig(world, mesh, { defaults: { inertia: 1, settlingTime: 0.5, dampingRatio: 0.3 } });
      for (let k = 0; k < 10; k++) rig.update(1 / 60);
      expect(deviation(rig.trees)).toBe(0);  // standing still: the animation exactly
      group.position.set(50, 0, 20);
      group.quaternion.setFromAxisAngle(new Vector3(0, 1, 0), 1);
      group.updateMatrixWorld(true);
      if (teleport) rig.teleport();
      let most = 0;
      for (let k = 0; k < 60; k++) { rig.update(1 / 60); most = Math.max(most, deviation(rig.trees)); }
      world.dispose();
      return most;
    };
    const without = await swing(false), withTeleport = await swing(true);
    console.log(`teleport: 50 m and 1 rad with inertia 1: largest swing ${without.toFixed(3)} rad without teleport(), ${withTeleport.toExponential(1)} with`);
    expect(without).toBeGreaterThan(0.5);
    expect(withTeleport).toBeLessThan(1e-6);
  });

  it('reset(): ends a reaction at once, the next frame plays the animation bit for bit, and the rig sleeps', async () => {
    const world = await newWorld();
    const { mesh, bones } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(world, mesh, { defaults: { inertia: 1 } });
    rig.update(1 / 60);
    const rest = bones.map((b) => b.quaternion.clone());
    expect(rig.hitBone(bones[2]!, new Vector3(0.3, 0, 0))).toBe(1);
    for (let k = 0; k < 5; k++) rig.update(1 / 60);
    expect(rig.isSettled()).toBe(false);
    expect(deviation(rig.trees)).toBeGreaterThan(0.05);
    const animated = new Quaternion().setFromAxisAngle(new Vector3(0, 0, 1), 0.2);
    bones[1]!.quaternion.copy(animated);  // a new clip's pose, and the body moved away: no reaction to either
    mesh.position.x += 3;
    mesh.updateMatrixWorld(true);
    rig.reset();
    expect(rig.isSettled()).toBe(true);
    expect(rig.settleTime()).toBe(0);
    expect(bones[1]!.quaternion.equals(animated)).toBe(true);
    for (let k = 0; k < 30; k++) {
      rig.update(1 / 60);
      expect(deviation(rig.trees)).toBe(0);
      expect(bones[1]!.quaternion.equals(animated)).toBe(true);
      for (const i of [0, 2, 3]) expect(bones[i]!.quaternion.equals(rest[i]!)).toBe(true);
    }
    expect(rig.sleeping).toBe(true);
    world.dispose();
  });
});

describe('rig-level queries and per-bone parameters', () => {
  it('settleTime, isSettled and sleeping follow a hit; treeJointOf maps a bone to what the tree APIs take', async () => {
    const world = await newWorld();
    const { root, bone } = quadruped();
    const rig = new PendulumRig(world, root);
    rig.update(1 / 60);
    expect(rig.isSettled()).toBe(true);
    expect(rig.settleTime()).toBe(0);
    const head = bone('head');
    const { tree, joint } = rig.treeJointOf(head)!;
    expect(tree).toBe(rig.trees[0]);
    expect(joint).toBe(rig.jointOf(head));  // one tree: rig-wide and tree joints agree here
    expect(rig.treeJointOf(new Bone())).toBeNull();
    rig.hitBone(head, [0.05, 0, 0]);
    rig.update(1 / 60);
    expect(rig.sleeping).toBe(false);
    expect(rig.isSettled()).toBe(false);
    const forecast = rig.settleTime();
    expect(forecast).toBeGreaterThan(0.2);
    expect(forecast).toBe(tree.settleTime());
    expect(boneError(rig, head)).toBeGreaterThan(0.1);
    let t = 1 / 60;
    while (!rig.isSettled() && t < 10) { rig.update(1 / 60); t += 1 / 60; }
    // The forecast made after the first frame, against the settling seen (the frames' resolution).
    expect(Math.abs(t - 1 / 60 - forecast)).toBeLessThan(2 / 60 + 0.02 * forecast);
    for (let k = 0; k < 120 && !rig.sleeping; k++) rig.update(1 / 60);
    expect(rig.sleeping).toBe(true);
    world.dispose();
  });

  it('getBoneParams and setBoneParams change one bone at run time; a bad value changes nothing and names the field', async () => {
    const world = await newWorld();
    const { root, bone } = quadruped();
    const rig = new PendulumRig(world, root, { defaults: { settlingTime: 0.4 } });
    const head = bone('head');
    const { tree, joint } = rig.treeJointOf(head)!;
    expect(rig.getBoneParams(head)).toEqual(tree.getJointParams(joint));
    expect(rig.getBoneParams(head).settlingTime).toBe(0.4);
    rig.setBoneParams(head, { settlingTime: 1.2, dampingRatio: 0.9 });
    expect(rig.getBoneParams(head)).toMatchObject({ settlingTime: 1.2, dampingRatio: 0.9 });
    expect(rig.getBoneParams(bone('neck')).settlingTime).toBe(0.4);
    expect(() => rig.setBoneParams(head, { settlingTime: -1 })).toThrow(/settlingTime/);
    expect(() => rig.setBoneParams(head, { settlingTime: 0.3, dampingRatio: Number.NaN })).toThrow(/^dampingRatio \(joint \d+\) must be a finite number, got NaN$/);
    expect(rig.getBoneParams(head).settlingTime).toBe(1.2);
    expect(() => rig.setBoneParams(new Bone(), {})).toThrow(/^setBoneParams: bone '' is not part of this rig$/);
    expect(() => rig.getBoneParams(null as never)).toThrow(/^getBoneParams: bone must be a bone of this rig, got null$/);
    // Pinning a bone at run time sends pushes on it to its parent from then on.
    rig.setBoneParams(head, { kinematic: true });
    expect(rig.hitBone(head, [0.05, 0, 0])).toBe(1);
    rig.update(1 / 60);
    expect(boneError(rig, head)).toBe(0);
    expect(boneError(rig, bone('neck'))).toBeGreaterThan(0.1);
    world.dispose();
  });
});

describe('pushes on pinned bones', () => {
  it('hitBone on the pinned tip of a tail moves the tail: the tip goes the way it was pushed', async () => {
    const world = await newWorld();
    const { root, bone } = quadruped();
    const rig = new PendulumRig(world, root);
    rig.update(1 / 60);
    const tip = bone('tail5');
    expect(rig.getBoneParams(tip).kinematic).toBe(true);  // its 3 cm leaf bar: pinned
    expect(rig.getBoneParams(bone('tail4')).kinematic).toBe(false);
    const { tree, joint } = rig.treeJointOf(tip)!;
    const before = new Vector3().fromArray(tree.tailPositions, 3 * joint);
    expect(rig.hitBone(tip, [0.04, 0, 0])).toBe(1);
    world.step(1e-4);  // the push lands on the next step
    const moved = new Vector3().fromArray(tree.tailPositions, 3 * joint).sub(before);
    console.log(`pinned tail tip pushed 40 mm: its mass point moved ${(1000 * moved.x).toFixed(1)} mm along, ${(1000 * Math.hypot(moved.y, moved.z)).toFixed(1)} mm across; tail4 turned ${boneDeviation(rig, bone('tail4')).toFixed(3)} rad`);
    expect(moved.x).toBeGreaterThan(0.04 * 0.9);
    expect(moved.x).toBeLessThan(0.04 * 1.1);
    expect(Math.hypot(moved.y, moved.z)).toBeLessThan(0.01);
    expect(boneDeviation(rig, bone('tail4'))).toBeGreaterThan(0.1);
    // The root is pinned with nothing above it: nothing can take the push.
    expect(rig.hitBone(bone('hips'), [0.05, 0, 0])).toBe(0);
    world.dispose();
  });

  it('a raycast hit near a pinned tip pushes its free parent, counts it once, and keeps the push', async () => {
    const world = await newWorld();
    const { mesh, bones } = skinnedColumn(4, 0.5);
    // The tip's leaf bar (0.25) is under pinShorterThan (0.2 of the 2 m column): pinned.
    const rig = new PendulumRig(world, mesh, { pinShorterThan: 0.2 });
    rig.update(1 / 60);
    expect(rig.getBoneParams(bones[3]!).kinematic).toBe(true);
    const hit = rig.raycast(new Raycaster(new Vector3(0, 1.9, 5), new Vector3(0, 0, -1)))[0]!;
    const tree = rig.trees[0]!;
    const before = new Vector3().fromArray(tree.tailPositions, 3 * 2);
    expect(rig.hit(hit, new Vector3(1, 0, 0), 0.1)).toBe(1);
    world.step(1e-4);
    // The whole push reached the point hit (0.9 m up bone 2, which turns to move it by 0.1):
    // bone 2's mass point, 0.5 m up, moves by 0.1 * 0.5 / 0.9. Before, the tip's share was lost.
    const moved = new Vector3().fromArray(tree.tailPositions, 3 * 2).sub(before);
    expect(moved.x / (0.1 * 0.5 / Math.hypot(0.9, hit.point.z))).toBeGreaterThan(0.95);
    expect(moved.x / (0.1 * 0.5 / Math.hypot(0.9, hit.point.z))).toBeLessThan(1.05);
    world.dispose();
  });
});

describe('bars and strength', () => {
  it('a bone whose children tie gets a bar to their centroid: the same push either way gives the same swing', async () => {
    const world = await newWorld();
    const { root, bone } = quadruped();
    const rig = new PendulumRig(world, root, { defaults: { settlingTime: 0.5, dampingRatio: 0.3 } });
    const helper = new PendulumRigHelper(rig);
    const scene = new Scene();
    scene.add(root, helper);
    rig.update(1 / 60);
    scene.updateMatrixWorld();
    // The head's bar, as the helper draws it: from the head up between the ears, not at the left ear.
    const at = 6 * rig.jointOf(bone('head'));
    const b = helperBars(helper);
    const bar = new Vector3(b[at + 3]! - b[at]!, b[at + 4]! - b[at + 1]!, b[at + 5]! - b[at + 2]!);
    expect(Math.abs(bar.x)).toBeLessThan(1e-6);
    expect(bar.y).toBeCloseTo(0.1, 6);
    const peak = async (sign: number): Promise<number> => {
      const w = await newWorld();
      const q = quadruped();
      const r = new PendulumRig(w, q.root, { defaults: { settlingTime: 0.5, dampingRatio: 0.3 } });
      r.update(1 / 60);
      r.hitBone(q.bone('head'), [sign * 0.03, 0, 0.03]);
      let most = 0;
      for (let k = 0; k < 60; k++) { r.update(1 / 60); most = Math.max(most, boneDeviation(r, q.bone('head'))); }
      w.dispose();
      return most;
    };
    const left = await peak(1), right = await peak(-1);
    console.log(`tied bar: the head's bar (${bar.x.toFixed(6)}, ${bar.y.toFixed(6)}, ${bar.z.toFixed(6)}); the same push either way peaks at ${left.toFixed(4)} and ${right.toFixed(4)} rad`);
    expect(left).toBeGreaterThan(0.1);
    expect(Math.abs(left - right) / left).toBeLessThan(1e-3);
    helper.dispose();
    world.dispose();
  });

  it('rig.size measures the model: 0.1 * rig.size moves a model scaled by 100 exactly as the unscaled one', async () => {
    const swing = async (scale: number): Promise<[number, number]> => {
      const w = await newWorld();
      const q = quadruped(scale);
      const r = new PendulumRig(w, q.root);
      r.update(1 / 60);
      r.hitBone(q.bone('chest'), [0.1 * r.size, 0, 0]);
      let most = 0;
      for (let k = 0; k < 60; k++) { r.update(1 / 60); most = Math.max(most, deviation(r.trees)); }
      const size = r.size;
      w.dispose();
      return [size, most];
    };
    const [size1, angle1] = await swing(1);
    const [size100, angle100] = await swing(100);
    console.log(`rig.size ${size1.toFixed(4)} and ${size100.toFixed(2)}; a push of 0.1 * size swings ${angle1.toFixed(5)} and ${angle100.toFixed(5)} rad`);
    expect(size100 / size1).toBeCloseTo(100, 9);
    expect(size1).toBeGreaterThan(1);
    expect(size1).toBeLessThan(2);
    expect(angle1).toBeGreaterThan(0.05);
    expect(Math.abs(angle100 - angle1)).toBeLessThan(1e-4 * angle1);
  });
});

describe('the helper', () => {
  it('follows the rig by itself: the render (scene.updateMatrixWorld) redraws it, no update() call needed', async () => {
    const world = await newWorld();
    const { root, bone } = quadruped();
    const rig = new PendulumRig(world, root);
    const helper = new PendulumRigHelper(rig);
    const scene = new Scene();
    scene.add(root, helper);
    rig.hitBone(bone('head'), [0.05, 0, 0]);
    for (let k = 0; k < 10; k++) rig.update(1 / 60);
    scene.updateMatrixWorld();  // what renderer.render(scene, camera) does
    const b = helperBars(helper);
    const { tree, joint } = rig.treeJointOf(bone('head'))!;
    const at = 6 * rig.jointOf(bone('head'));
    for (let c = 0; c < 3; c++) expect(b[at + 3 + c]).toBe(tree.tailPositions[3 * joint + c]);
    // The head's world position (the bar's anchor) is where the rig put the bone.
    const p = bone('head').getWorldPosition(new Vector3());
    expect(Math.abs(b[at]! - p.x) + Math.abs(b[at + 1]! - p.y) + Math.abs(b[at + 2]! - p.z)).toBeLessThan(1e-5);
    helper.visible = false;  // hidden: not redrawn
    rig.update(1 / 60);
    scene.updateMatrixWorld();
    expect(b[at + 3]).not.toBe(tree.tailPositions[3 * joint]);
    world.dispose();
  });
});

describe('vectors in the adapter', () => {
  it('rope anchors, cloth positions and pokes, collider offsets and hitBone take a Vector3 or an array alike', async () => {
    const run = async (v: (x: number, y: number, z: number) => Vector3 | number[]): Promise<number[]> => {
      const world = await newWorld();
      const rope = createRope({ world, anchor: v(0, 2, 0), segments: 4 });
      const cloth = new PendulumCloth(world, { columns: 4, rows: 4, position: v(1, 2, 0) });
      const { mesh, bones } = skinnedColumn(3, 0.5);
      const rig = new PendulumRig(world, mesh);
      rig.addCollider(bones[1]!, { radius: 0.1, position: v(0, 0.2, 0) });
      for (let k = 0; k < 5; k++) {
        rope.setAnchor(v(0.02 * k, 2, 0));
        if (k === 1) { cloth.poke(v(1, 1.5, 0), v(0.1, 0, 0), 0.5); rig.hitBone(bones[2]!, v(0.05, 0, 0)); }
        rig.update(1 / 60);
        cloth.update(0);
      }
      rope.teleport(v(3, 2, 0));
      rig.update(1 / 60);
      const out = [...Array.from(rope.tree.tailPositions), ...Array.from(cloth.cloth.vertices), ...Array.from(rig.trees[0]!.outputRotations), ...rig.colliders[0]!.position];
      world.dispose();
      return out;
    };
    const arrays = await run((x, y, z) => [x, y, z]);
    const vectors = await run((x, y, z) => new Vector3(x, y, z));
    expect(vectors).toEqual(arrays);
    expect(arrays.some((x) => x !== 0)).toBe(true);
  });
});
