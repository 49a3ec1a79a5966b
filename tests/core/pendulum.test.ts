// A single pendulum through the TypeScript API: exact playback, the geometry of a push, views.
import { describe, expect, it } from 'vitest';
import { DEFAULT_JOINT_PARAMS, DEFAULT_WORLD_OPTIONS } from '@pendula/core';
import { pendula } from './helpers.js';

describe('a pendulum with no perturbation', () => {
  it('outputs the animated rotation bit for bit while the target rotates every frame', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], dampingRatio: 0.3 }] });
    const q = new Float32Array(4);
    const position = [0, 0, 0], rotation = [0, 0, 0, 1];
    for (let f = 0; f < 1000; f++) {
      const a = 0.013 * f;
      q.set([0.3 * Math.sin(a), 0.5 * Math.sin(a), 0.1 * Math.cos(a), Math.cos(a)]);
      const n = Math.hypot(q[0]!, q[1]!, q[2]!, q[3]!);
      for (let i = 0; i < 4; i++) q[i] = q[i]! / n;
      tree.localRotations.set(q);
      position[0] = 0.01 * f;
      rotation[1] = Math.sin(0.002 * f);
      rotation[3] = Math.cos(0.002 * f);
      tree.setRootTransform(position, rotation);
      world.step(1 / 60);
      const out = tree.outputRotations;
      for (let i = 0; i < 4; i++) {
        if (!Object.is(out[i], q[i])) throw new Error(`frame ${f}: output ${Array.from(out)} != input ${Array.from(q)}`);
      }
      expect(tree.errors[0]).toBe(0);
    }
    world.dispose();
  });
});

describe('a push', () => {
  it('turns the bar about its anchor onto the pushed point (son pursuit on one joint)', async () => {
    const world = (await pendula()).createWorld();
    const h = Math.SQRT1_2;
    // 90 degrees about +Z: the bar [0, -2, 0] points to +X.
    const tree = world.addTree({
      joints: [{ parent: -1, offset: [1, 0, 0], tail: [0, -2, 0] }],
      rootPosition: [3, 4, 5], rootRotation: [0, 0, h, h],
    });
    expect(Array.from(tree.jointPositions)).toEqual([3, 5, 5].map((x) => expect.closeTo(x, 5)));
    expect(Array.from(tree.tailPositions)).toEqual([5, 5, 5].map((x) => expect.closeTo(x, 5)));
    tree.perturb(0, [0, 1, 0]);
    world.step(1e-6);
    const [ax, ay] = [tree.jointPositions[0]!, tree.jointPositions[1]!];
    const [bx, by] = [tree.tailPositions[0]!, tree.tailPositions[1]!];
    expect(Math.hypot(bx - ax, by - ay)).toBeCloseTo(2, 5);  // the bar keeps its length
    expect(Math.atan2(by - ay, bx - ax)).toBeCloseTo(Math.atan2(1, 2), 5);
    expect(Math.hypot(tree.errors[0]!, tree.errors[1]!)).toBeCloseTo(Math.atan2(1, 2), 5);
    // and springs back: after 3 settling times the error is inside the band.
    for (let k = 0; k < 90; k++) world.step(1 / 60);
    expect(Math.hypot(tree.errors[0]!, tree.errors[1]!)).toBeLessThan(0.05 * Math.atan2(1, 2));
    world.dispose();
  });

  it('is clamped to maxAngle', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -1, 0], maxAngle: 0.3, dampingRatio: 0.2 }] });
    tree.perturb(0, [5, 0, 0]);
    let worst = 0;
    for (let k = 0; k < 120; k++) {
      world.step(1 / 60);
      worst = Math.max(worst, Math.hypot(tree.errors[0]!, tree.errors[1]!));
    }
    expect(worst).toBeLessThanOrEqual(0.3 + 1e-6);
    expect(worst).toBeGreaterThan(0.25);
    world.dispose();
  });
});

describe('parameters', () => {
  it('have the documented defaults', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
    expect(tree.getJointParams(0)).toEqual(DEFAULT_JOINT_PARAMS);
    expect(world.options).toEqual(DEFAULT_WORLD_OPTIONS);
    expect(DEFAULT_WORLD_OPTIONS).toEqual({
      integrator: 'exact', settling: 'exact', tolerance: 0.05, maxStep: 1 / 30, maxSubsteps: 64, iterations: 1, aggregate: 'sum', sleep: true, coupling: 'tree', fineSteps: true, maxDelta: 0.1,
    });
    const joint = (await pendula()).createWorld({ coupling: 'joint' });
    expect(joint.options.coupling).toBe('joint');  // read back from the core's def
    joint.dispose();
    world.dispose();
  });

  it('change at run time keeping the error and its rate', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
    tree.perturb(0, [0.3, 0, 0]);
    for (let k = 0; k < 5; k++) world.step(1 / 60);
    const e = tree.errors[0]!, v = tree.rates[0]!;
    tree.setJointParams(0, { settlingTime: 2, targetSpace: 'parent', kinematic: false });
    expect(tree.errors[0]).toBe(e);
    expect(tree.rates[0]).toBe(v);
    expect(tree.getJointParams(0)).toMatchObject({ settlingTime: 2, dampingRatio: 0.5, targetSpace: 'parent' });
    world.step(1e-4);
    expect(tree.errors[0]).toBeCloseTo(e + v * 1e-4, 5);
    world.dispose();
  });
});
