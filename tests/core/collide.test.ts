// Colliders through the TypeScript API (issue 13, point 1): contacts in WASM as natively, the
// options checked by name, and colliders that go with their world and with the tree they ride on.
import { describe, expect, it } from 'vitest';
import { PendulaError, type Tree } from '@pendula/core';
import { pendula, thrown } from './helpers.js';

const rope = (n: number, r: number) => ({
  joints: Array.from({ length: n }, (_, i) => ({
    parent: i - 1, offset: [0, i ? -0.1 : 0, 0], tail: [0, -0.1, 0], collisionRadius: r,
  })),
});

/** The deepest penetration of the tree's mass points and bars into a sphere (c, R), m. */
function penetration(tree: Tree, c: number[], R: number, r: number): number {
  let worst = -Infinity;
  const a = tree.jointPositions, b = tree.tailPositions;
  for (let i = 0; i < tree.jointCount; i++) {
    let best = Infinity;
    for (let k = 0; k <= 100; k++) {
      const x = [0, 1, 2].map((j) => a[3 * i + j]! + (b[3 * i + j]! - a[3 * i + j]!) * (k / 100));
      best = Math.min(best, Math.hypot(x[0]! - c[0]!, x[1]! - c[1]!, x[2]! - c[2]!));
    }
    worst = Math.max(worst, R + r - best);
  }
  return worst;
}

describe('colliders', () => {
  it('keep a rope out of a sphere that comes through it, and count the contacts', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree(rope(10, 0.01));
    const ball = world.addCollider({ shape: 'sphere', radius: 0.15, position: [1, -0.55, 0] });
    let worst = -Infinity, contacts = 0;
    for (let f = 0; f < 120; f++) {
      const x = Math.max(0.06, 1 - f * 0.05);  // rolls in from the side and stays against the rope
      ball.setTransform([x, -0.55, 0], [0, 0, 0, 1]);
      world.step(1 / 60);
      worst = Math.max(worst, penetration(tree, [x, -0.55, 0], 0.15, 0.01));
      contacts = Math.max(contacts, world.stats().contacts);
    }
    expect(worst).toBeLessThan(1e-3);
    expect(contacts).toBeGreaterThan(0);
    expect(tree.tailPositions[3 * 9]!).toBeLessThan(-0.02);  // pushed aside
    world.dispose();
  });

  it('teleport moves a collider with no sweep; setTransform sweeps it', async () => {
    const moved: number[] = [];
    for (const how of ['teleport', 'setTransform'] as const) {
      const world = (await pendula()).createWorld();
      const tree = world.addTree(rope(8, 0.01));
      const ball = world.addCollider({ radius: 0.1, position: [-1, -0.5, 0] });
      world.step(1 / 60);
      ball[how]([1, -0.5, 0], [0, 0, 0, 1]);  // across the rope in one frame
      world.step(1 / 60);
      moved.push(Math.max(...Array.from({ length: 8 }, (_, j) => Math.abs(tree.tailPositions[3 * j]!))));
      world.dispose();
    }
    expect(moved[0]).toBe(0);
    expect(moved[1]).toBeGreaterThan(0.05);
  });

  it('are refused by name, and nothing is added', async () => {
    const p = await pendula();
    const world = p.createWorld(), other = p.createWorld();
    const tree = world.addTree(rope(3, 0)), foreign = other.addTree(rope(3, 0));
    const cases: [unknown, string, string, RegExp][] = [
      [{ shape: 'cube' }, 'INVALID_ARGUMENT', 'shape', /^shape must be 'sphere', 'capsule', 'plane', 'insideSphere' or 'insideCapsule', got 'cube'$/],
      [{ radius: -1 }, 'OUT_OF_RANGE', 'radius', /^radius must be in \[0, 1000\] m, got -1$/],
      [{ radius: '1' }, 'INVALID_ARGUMENT', 'radius', /^radius must be a number of m, got '1'$/],
      [{ shape: 'insideSphere', radius: 0 }, 'OUT_OF_RANGE', 'radius', /^radius must be in \[0.000001, 1000\] m, got 0$/],
      [{ group: 32 }, 'OUT_OF_RANGE', 'group', /^group must be in \[0, 31\], got 32$/],
      [{ position: [0, null, 0] }, 'INVALID_ARGUMENT', 'position[1]', /^position\[1\] must be a number/],
      [{ tree: foreign, joint: 0 }, 'INVALID_ARGUMENT', 'tree', /^tree must be a tree of this world/],
      [{ tree, joint: 3 }, 'UNKNOWN_JOINT', 'joint', /^joint 3 does not exist: this tree has 3 joints/],
      [{ joint: 1 }, 'INVALID_ARGUMENT', 'joint', /^joint must be given only with a tree/],
      [{ radious: 1 }, 'INVALID_ARGUMENT', 'collider.radious', /unknown field 'radious'/],
      [null, 'INVALID_ARGUMENT', 'collider', /^collider must be an object of collider options, got null$/],
      [{ scope: 'tree' }, 'INVALID_ARGUMENT', 'scope', /^scope must be 'tree' only for a collider riding on a tree \(give tree and joint\), got 'tree'$/],
      [{ tree, joint: 0, scope: 'avatar' }, 'INVALID_ARGUMENT', 'scope', /^scope must be 'world' or 'tree', got 'avatar'$/],
    ];
    for (const [options, code, field, message] of cases) {
      const e = thrown(() => world.addCollider(options as never));
      expect(e).toBeInstanceOf(PendulaError);
      expect([e.code, e.field]).toEqual([code, field]);
      expect(e.message).toMatch(message);
    }
    expect(world.snapshot().byteLength).toBeGreaterThan(0);  // (no collider was added)
    const e = thrown(() => tree.setJointParams(1, { collisionMask: 2 ** 32 }));
    expect([e.code, e.message]).toEqual(['OUT_OF_RANGE', 'collisionMask must be in [-2147483648, 4294967295], got 4294967296']);
    tree.setJointParams(1, { collisionMask: 0xffffffff, collisionRadius: 0.02 });
    expect(tree.getJointParams(1)).toMatchObject({ collisionMask: -1, collisionRadius: 0.02 });
    world.dispose();
    other.dispose();
  });

  it('go with their world and with the tree they ride on, and snapshots hold them', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const body = world.addTree(rope(4, 0)), hair = world.addTree(rope(4, 0.005));
    const riding = world.addCollider({ shape: 'capsule', radius: 0.05, halfLength: 0.1, tree: body, joint: 1 });
    const free = world.addCollider({ shape: 'plane', position: [0, -2, 0] });
    expect(riding.tree).toBe(body);
    expect(free.shape).toBe('plane');
    // Snapshots hold them: another world with fewer is refused, naming both counts.
    const snap = world.snapshot();
    const bare = p.createWorld();
    bare.addTree(rope(4, 0));
    bare.addTree(rope(4, 0.005));
    const s = thrown(() => bare.restore(snap));
    expect([s.code, s.message]).toEqual(['INVALID_ARGUMENT', 'the snapshot holds 2 colliders, but this world has 0: restore needs the same colliders, in the same order']);
    bare.dispose();
    world.restore(snap);
    body.dispose();
    expect(riding.disposed).toBe(true);
    expect(thrown(() => riding.setTransform([0, 0, 0], [0, 0, 0, 1])).code).toBe('DISPOSED');
    riding.dispose();  // harmless
    world.step(1 / 60);
    expect(hair.jointCount).toBe(4);
    world.dispose();
    expect(free.disposed).toBe(true);
  });

  it("of scope 'tree' meet only the tree they ride on: another tree moves as if they were not there", async () => {
    const p = await pendula();
    // Two ropes side by side, each with a sphere riding on its root that reaches into the other.
    const run = (scope: 'world' | 'tree', withB: boolean, aSphere: boolean): number[] => {
      const world = p.createWorld();
      const joints = rope(6, 0.01).joints.map((j) => ({ ...j, inertia: 1 }));
      const a = world.addTree({ joints });
      const b = withB ? world.addTree({ joints }) : null;
      b?.setRootTransform([0.05, 0, 0], [0, 0, 0, 1]);  // (before its first step: no motion felt)
      if (aSphere) world.addCollider({ tree: a, joint: 0, position: [0.05, -0.3, 0], radius: 0.06, scope });
      if (b) world.addCollider({ tree: b, joint: 0, position: [-0.05, -0.3, 0], radius: 0.06, scope });
      const out: number[] = [];
      for (let f = 0; f < 120; f++) {
        a.setRootTransform([-0.05 + 0.1 * Math.sin(0.05 * f), 0, 0], [0, 0, 0, 1]);
        world.step(1 / 60);
        out.push(...a.tailPositions);
      }
      world.dispose();
      return out;
    };
    const both = run('tree', true, true);
    expect(both).toEqual(run('tree', false, true));             // b's sphere changes nothing for a
    expect(run('world', true, true)).not.toEqual(both);         // with scope 'world' it pushes a
    expect(run('tree', false, false)).not.toEqual(both);        // and a meets its own
    const world = p.createWorld();
    const tree = world.addTree(rope(3, 0.01));
    expect(world.addCollider({ tree, joint: 0, scope: 'tree' }).scope).toBe('tree');
    expect(world.addCollider({ radius: 0.2 }).scope).toBe('world');
    world.dispose();
  });
});
