// world.setRootTransforms (issue 17, point 5: batched input): the root transforms of many trees in
// one call into the core. The same steps as tree.setRootTransform tree by tree, bit for bit; bad
// input named and refused whole; nothing allocated per frame.
import { describe, expect, it } from 'vitest';
import { PendulaError, type Tree, type World } from '@pendula/core';
import { allocationsDuring } from '../allocations.js';
import { pendula, thrown } from './helpers.js';

const rope = {
  joints: [0, 1, 2].map((j) => ({ parent: j - 1, offset: [0, j ? -0.2 : 0, 0], tail: [0, -0.2, 0], settlingTime: 0.5, dampingRatio: 0.3, inertia: 0.7 })),
};

function state(trees: readonly Tree[]): number[] {
  return trees.flatMap((t) => [t.outputRotations, t.tailPositions, t.jointPositions, t.errors, t.rates].flatMap((v) => Array.from(v)));
}

/** Frame f's root transform of tree k: walking and turning, a different phase per tree. */
function rootOf(f: number, k: number, out: Float64Array, at: number): void {
  const angle = 0.4 * Math.sin(0.2 * f + k);
  out[at] = 0.3 * Math.sin(0.3 * f + k);
  out[at + 1] = 0.1 * k;
  out[at + 2] = 0;
  out[at + 3] = 0;
  out[at + 4] = Math.sin(angle / 2);
  out[at + 5] = 0;
  out[at + 6] = Math.cos(angle / 2);
}

async function crowd(n: number): Promise<[World, Tree[]]> {
  const world = (await pendula()).createWorld();
  return [world, Array.from({ length: n }, () => world.addTree(rope))];
}

describe('world.setRootTransforms', () => {
  it('steps as tree.setRootTransform tree by tree, bit for bit, for 60 frames of moving roots', async () => {
    const [each, a] = await crowd(5), [batch, b] = await crowd(5);
    const transforms = new Float64Array(7 * 5), one = new Float64Array(7);
    for (let f = 0; f < 60; f++) {
      for (let k = 0; k < 5; k++) {
        rootOf(f, k, one, 0);
        a[k]!.setRootTransform(one.subarray(0, 3), one.subarray(3));
        rootOf(f, k, transforms, 7 * k);
      }
      batch.setRootTransforms(b, f % 2 ? transforms : Array.from(transforms));  // a Float64Array or an array
      each.step(1 / 60);
      batch.step(1 / 60);
      expect(state(b)).toEqual(state(a));
    }
    const swing = Math.max(...Array.from(b[4]!.errors, Math.abs));
    console.log(`5 ropes under moving roots, set in one call: bit for bit as one call per tree over 60 frames; largest swing ${swing.toFixed(3)} rad`);
    expect(swing).toBeGreaterThan(0.01);  // the roots' motion made them swing: the test sees the transforms
    each.dispose();
    batch.dispose();
  });

  it('refuses bad input whole, naming the entry, and leaves every root as it was', async () => {
    const [world, trees] = await crowd(3), [twin, twinTrees] = await crowd(3);
    const [other, strangers] = await crowd(1);
    const good = new Float64Array(7 * 3);
    for (let k = 0; k < 3; k++) rootOf(5, k, good, 7 * k);
    world.setRootTransforms(trees, good);
    twin.setRootTransforms(twinTrees, good);
    world.step(1 / 60);
    twin.step(1 / 60);

    const moved = (edit: (x: Float64Array) => void): Float64Array => {
      const x = good.map((v, i) => (i % 7 === 0 ? v + 1 : v));  // every root moved 1 m: none may be
      edit(x);
      return x;
    };
    let e = thrown(() => world.setRootTransforms(trees, moved((x) => x.set([0, 0, 0, 2], 7 + 3))));
    expect(e).toBeInstanceOf(PendulaError);
    expect([e.code, e.field, e.message]).toEqual(['OUT_OF_RANGE', 'transforms[1].rootRotation', 'transforms[1].rootRotation must be a unit quaternion [x, y, z, w] (length in [0.99, 1.01]), got length 2']);
    e = thrown(() => world.setRootTransforms(trees, moved((x) => { x[7 * 2 + 1] = Number.NaN; })));
    expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'transforms[2].rootPosition[1]']);
    e = thrown(() => world.setRootTransforms(trees, good.subarray(0, 20)));
    expect([e.code, e.field, e.message]).toEqual(['INVALID_ARGUMENT', 'transforms', 'transforms must hold 7 numbers per tree (position x, y, z, then rotation x, y, z, w): 21 for 3 trees, got 20']);
    e = thrown(() => world.setRootTransforms([trees[0]!, strangers[0]!, trees[2]!], moved(() => {})));
    expect([e.code, e.field, e.message]).toEqual(['INVALID_ARGUMENT', 'trees[1]', 'trees[1] is a tree of another world']);
    e = thrown(() => world.setRootTransforms([trees[0]!, {} as Tree], moved(() => {}).subarray(0, 14)));
    expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'trees[1]']);
    e = thrown(() => world.setRootTransforms(trees[0] as never, good));
    expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'trees']);
    e = thrown(() => world.setRootTransforms(trees, null as never));
    expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'transforms']);

    // Nothing was set: the next step is the twin's, which saw no bad call.
    world.step(1 / 60);
    twin.step(1 / 60);
    expect(state(trees)).toEqual(state(twinTrees));

    const gone = world.addTree(rope);
    gone.dispose();
    e = thrown(() => world.setRootTransforms([trees[0]!, gone], good.subarray(0, 14)));
    expect([e.code, e.field]).toEqual(['DISPOSED', 'trees[1]']);
    world.setRootTransforms([], []);  // no trees: nothing to do
    world.dispose();
    expect(thrown(() => world.setRootTransforms(trees, good)).code).toBe('DISPOSED');
    twin.dispose();
    other.dispose();
  });

  it('allocates nothing per frame once it has had as many trees', async () => {
    const [world, trees] = await crowd(50);
    const transforms = new Float64Array(7 * 50);
    let f = 0;
    const frame = (): void => {
      for (let k = 0; k < 50; k++) rootOf(f, k, transforms, 7 * k);
      f++;
      world.setRootTransforms(trees, transforms);
      world.step(1 / 60);
    };
    frame();
    let found = await allocationsDuring(frame, 2000);
    for (let i = 1; i < 3 && found.bytes >= 2000; i++) found = await allocationsDuring(frame, 2000);
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(2000);
    world.dispose();
  });
});
