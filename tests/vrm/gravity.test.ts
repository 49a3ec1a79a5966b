// The core's per-joint gravity (JointParams.gravity, ABI 11) from TypeScript: defaults, round
// trip, the rest it settles to, and bad values (a PendulaError naming the field; nothing changes).
import { expect, test } from 'vitest';
import { loadPendula, PendulaError } from '@pendula/core';

test('gravity: default, round trip, equilibrium and refusals', async () => {
  const pendula = await loadPendula();
  const world = pendula.createWorld();
  const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.7 }] });
  expect(Array.from(tree.getJointParams(0).gravity as ArrayLike<number>)).toEqual([0, 0, 0]);
  tree.setJointParams(0, { gravity: { x: 2, y: -9.81, z: 0 } });
  expect(Array.from(tree.getJointParams(0).gravity as ArrayLike<number>)).toEqual([2, -9.81, 0]);
  for (let k = 0; k < 600; k++) world.step(1 / 60);
  const w0 = pendula.gains(0.5, 0.7).w0;
  expect(Math.hypot(tree.errors[0]!, tree.errors[1]!)).toBeCloseTo(2 / (w0 * w0 * 0.5), 5);
  expect(tree.sleeping).toBe(false);
  const before = Array.from(tree.errors);
  for (const [bad, code, field] of [[[0, 2e3, 0], 'OUT_OF_RANGE', 'gravity[1]'], [[0, Number.NaN, 0], 'INVALID_ARGUMENT', 'gravity[1]'], [[1, 2], 'INVALID_ARGUMENT', 'gravity']] as const) {
    let e: unknown;
    try { tree.setJointParams(0, { gravity: bad as unknown as number[] }); } catch (x) { e = x; }
    expect(e).toBeInstanceOf(PendulaError);
    expect((e as PendulaError).code).toBe(code);
    expect((e as PendulaError).field?.startsWith(field)).toBe(true);
    expect((e as PendulaError).message).toMatch(/gravity/);
  }
  expect(Array.from(tree.getJointParams(0).gravity as ArrayLike<number>)).toEqual([2, -9.81, 0]);
  expect(Array.from(tree.errors)).toEqual(before);
  world.dispose();
});
