// tree.localOffsets: the animated offsets (a bone's animated translation, such as a hips' bob
// under a skeleton's root). An anchor moved by its offset moves as one moved by its root: the same
// motion, felt through inertia the same way, spread over the substeps the same way; with no
// inertia nothing reacts and the pose follows exactly; bad values are taken as the defined offset;
// snapshots carry them; unchanged offsets change nothing (the golden hashes hold: ctest). The
// rig writes them every frame: tests/three/rig.test.ts checks that its frame allocates nothing.
import { describe, expect, it } from 'vitest';
import type { Tree, World, WorldOptions } from '@pendula/core';
import { pendula } from './helpers.js';

/** A kinematic root with a 3-joint rope below it, anchored `at` below the root joint. */
function rope(inertia: number, at: readonly number[] = [0, 0, 0]) {
  return {
    joints: [
      { parent: -1, offset: [0, 0, 0], tail: [0, -0.1, 0], kinematic: true },
      ...[1, 2, 3].map((j) => ({ parent: j - 1, offset: j === 1 ? [...at] : [0, -0.2, 0], tail: [0, -0.2, 0], settlingTime: 0.5, dampingRatio: 0.3, inertia })),
    ],
  };
}

/** The motion: a bob of 6 cm sideways and 2 cm up and down, at 1.3 Hz. */
const bob = (t: number): [number, number, number] => [0.06 * Math.sin(2 * Math.PI * 1.3 * t), 0.02 * Math.sin(2 * Math.PI * 2.6 * t), 0];

async function pair(inertia: number, options: WorldOptions = {}): Promise<{ world: World; byOffset: Tree; byRoot: Tree }> {
  const world = (await pendula()).createWorld(options);
  return { world, byOffset: world.addTree(rope(inertia)), byRoot: world.addTree(rope(inertia)) };
}

/** Steps both trees through the bob: one by joint 1's offset, the other by its root's position. */
function play(p: { world: World; byOffset: Tree; byRoot: Tree }, frames: number, dt: number, each?: (f: number) => void): void {
  for (let f = 1; f <= frames; f++) {
    const [x, y, z] = bob(f * dt);
    p.byOffset.localOffsets.set([x, y, z], 3);
    p.byRoot.setRootTransform([x, y, z], [0, 0, 0, 1]);
    p.world.step(dt);
    each?.(f);
  }
}

describe('tree.localOffsets', () => {
  it('starts as the defined offsets, 3 per joint', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree(rope(0.5, [0.01, -0.02, 0.03]));
    expect(Array.from(tree.localOffsets)).toEqual(Array.from(new Float32Array([0, 0, 0, 0.01, -0.02, 0.03, 0, -0.2, 0, 0, -0.2, 0])));
  });

  it('with no inertia, the pose follows the offset exactly and nothing reacts', async () => {
    const p = await pair(0);
    let most = 0;
    play(p, 90, 1 / 60, (f) => {
      const [x, y, z] = bob(f / 60);
      for (let j = 1; j < 4; j++) {
        const at = p.byOffset.jointPositions;
        most = Math.max(most, Math.abs(at[3 * j]! - x), Math.abs(at[3 * j + 1]! - (y - 0.2 * (j - 1))), Math.abs(at[3 * j + 2]! - z));
      }
      expect(Array.from(p.byOffset.errors).every((e) => e === 0)).toBe(true);
      expect(Array.from(p.byOffset.outputRotations)).toEqual(Array.from(p.byOffset.localRotations));
    });
    expect(most).toBeLessThan(1e-6);
  });

  for (const [what, options, dt] of [
    ['60 Hz, one substep a frame', {}, 1 / 60],
    ['30 Hz with substeps of 1/240 s (the motion spread over them)', { maxStep: 1 / 240 }, 1 / 30],
  ] as const) {
    it(`with inertia, an offset's motion is felt as the root's (${what})`, async () => {
      const p = await pair(0.8, options);
      let diff = 0, swing = 0;
      play(p, Math.round(2 / dt), dt, () => {
        const a = p.byOffset.errors, b = p.byRoot.errors;
        for (let i = 0; i < a.length; i++) { diff = Math.max(diff, Math.abs(a[i]! - b[i]!)); swing = Math.max(swing, Math.abs(a[i]!)); }
      });
      console.log(`${what}: the rope swings up to ${swing.toFixed(4)} rad under the bob; by its offset vs by its root, largest error difference ${diff.toExponential(2)} rad`);
      expect(swing).toBeGreaterThan(0.05);  // the bob is felt
      expect(diff).toBeLessThan(1e-5);      // and felt the same way
    });
  }

  it('takes a value that is not finite or beyond 1e6 m as the defined offset', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree(rope(0.5, [0, -0.05, 0]));
    const ref = world.addTree(rope(0.5, [0, -0.05, 0]));
    for (const bad of [Number.NaN, Number.POSITIVE_INFINITY, -2e6]) {
      tree.localOffsets[4] = bad;
      tree.localOffsets[7] = bad;
      world.step(1 / 60);
      expect(tree.localOffsets[4]).toBe(Math.fround(-0.05));
      expect(tree.localOffsets[7]).toBe(Math.fround(-0.2));
      expect(Array.from(tree.jointPositions)).toEqual(Array.from(ref.jointPositions));
      expect(Array.from(tree.tailPositions)).toEqual(Array.from(ref.tailPositions));
    }
  });

  it('a snapshot carries them: a restored world goes on as the original, bit for bit', async () => {
    const p = await pair(0.8);
    play(p, 20, 1 / 60);
    const snap = p.world.snapshot();
    const trace = (): number[] => {
      const out: number[] = [];
      for (let f = 21; f <= 60; f++) {
        const [x, y, z] = bob(f / 60);
        p.byOffset.localOffsets.set([x, y, z], 3);
        p.world.step(1 / 60);
        out.push(...p.byOffset.tailPositions, ...p.byOffset.errors);
      }
      return out;
    };
    const first = trace();
    p.byOffset.localOffsets.set([9, 9, 9], 3);  // (changed after the snapshot: restore puts it back)
    p.world.restore(snap);
    expect(Array.from(p.byOffset.localOffsets.subarray(3, 6))).toEqual(Array.from(new Float32Array(bob(20 / 60))));
    expect(trace()).toEqual(first);
  });

  it('a sleeping tree follows a moved offset (and with inertia wakes and swings)', async () => {
    for (const inertia of [0, 0.8]) {
      const world = (await pendula()).createWorld({ sleep: true });
      const tree = world.addTree(rope(inertia));
      for (let f = 0; f < 10; f++) world.step(1 / 60);
      expect(tree.isSettled()).toBe(true);
      tree.localOffsets.set([0.05, 0, 0], 3);
      world.step(1 / 60);
      expect(tree.jointPositions[3]).toBeCloseTo(0.05, 6);  // joint 1's anchor, at its offset
      const swing = Math.max(...Array.from(tree.errors, Math.abs));
      if (inertia === 0) {
        expect(swing).toBe(0);
        expect(tree.jointPositions[6]).toBeCloseTo(0.05, 6);  // the rope below follows whole
        expect(tree.jointPositions[9]).toBeCloseTo(0.05, 6);
      } else {
        expect(swing).toBeGreaterThan(0.01);
        expect(tree.jointPositions[6]).toBeLessThan(0.02);  // its mass point held back
      }
    }
  });
});
