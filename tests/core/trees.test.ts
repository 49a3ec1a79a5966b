// Trees of pendulums (paper 3.3-3.4, DESIGN "One step"): father and son pursuit, aggregation,
// inertia, teleport, run-time changes, invariances, limits, sleep, iterations, pushes, settling.
// Every expected number is computed here from the geometry or measured from trajectories.
import { describe, expect, it } from 'vitest';
import { PendulaError, type JointDef, type JointParams, type Tree, type World, type WorldOptions } from '@pendula/core';
import { pendula } from './helpers.js';

type V = [number, number, number];
const at = (a: ArrayLike<number>, j: number): V => [a[3 * j]!, a[3 * j + 1]!, a[3 * j + 2]!];
const add = (a: V, b: V): V => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a: V, b: V): V => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const mul = (a: V, k: number): V => [a[0] * k, a[1] * k, a[2] * k];
const dot = (a: V, b: V): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V, b: V): V => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a: V): number => Math.hypot(a[0], a[1], a[2]);
const unit = (a: V): V => mul(a, 1 / norm(a));
const angle = (u: V, v: V): number => Math.atan2(norm(cross(u, v)), dot(u, v));
/** |e| of joint j. */
const mag = (tree: Tree, j: number): number => Math.hypot(tree.errors[2 * j]!, tree.errors[2 * j + 1]!);
const mags = (tree: Tree): number[] => Array.from({ length: tree.jointCount }, (_, j) => mag(tree, j));
const closeV = (got: V, want: V, tol: number): void => {
  expect(norm(sub(got, want)), `${got} vs ${want}`).toBeLessThan(tol);
};

/** A chain: joint i hangs from joint i-1's mass point (offset = the parent's tail). */
function chain(tails: readonly V[], params: JointParams = {}): JointDef[] {
  return tails.map((tail, i) => ({ parent: i - 1, offset: i > 0 ? tails[i - 1]! : [0, 0, 0], tail, ...params }));
}
const straight = (n: number, len = 0.3): V[] => Array.from({ length: n }, (): V => [0, -len, 0]);
const BENT: V[] = [[0.05, -0.3, 0.02], [0, -0.25, 0.04], [-0.06, -0.3, 0], [0.02, -0.2, -0.03], [0, -0.15, 0.01]];

/** Steps `steps` times at dt; returns |e| per step and joint. */
function record(world: World, tree: Tree, steps: number, dt: number): number[][] {
  const out: number[][] = [];
  for (let k = 0; k < steps; k++) {
    world.step(dt);
    out.push(mags(tree));
  }
  return out;
}
/** Per joint: the last sample time (k + 1)·dt at which |e| > band, 0 if never. */
function lastExits(hist: number[][], dt: number, band: number): number[] {
  const n = hist[0]!.length;
  const last = new Array<number>(n).fill(0);
  hist.forEach((row, k) => row.forEach((e, j) => { if (e > band) last[j] = (k + 1) * dt; }));
  return last;
}
const peakOf = (hist: number[][]): number => Math.max(...hist.flat());
const sameBits = (a: ArrayLike<number>, b: ArrayLike<number>): boolean =>
  a.length === b.length && Array.from(a).every((x, i) => Object.is(x, b[i]));

async function make(options: WorldOptions, def: Parameters<World['addTree']>[0]): Promise<[World, Tree]> {
  const world = (await pendula()).createWorld(options);
  return [world, world.addTree(def)];
}

describe('paper figure 4: each strategy alone, two pendulums A (root) and B', () => {
  const A1: V = [0, -1, 0], B1: V = [0, -2, 0];
  const two = (a: JointParams = {}): JointDef[] => [
    { parent: -1, tail: [0, -1, 0], ...a },
    { parent: 0, offset: [0, -1, 0], tail: [0, -1, 0] },
  ];

  it('(a) father pursuit: A pushed, B held at B1 gains the angle between A1->B1 and A2->B1', async () => {
    const [world, tree] = await make({ sleep: false }, { joints: two() });
    closeV(at(tree.tailPositions, 1), B1, 1e-7);
    tree.perturb(0, [0.3, 0, 0]);
    world.step(1e-6);
    const A2 = at(tree.tailPositions, 0);
    expect(at(tree.jointPositions, 1)).toEqual(A2);
    const th = Math.atan(0.3);
    closeV(A2, [Math.sin(th), -Math.cos(th), 0], 1e-5);        // on A's unit circle
    expect(mag(tree, 0)).toBeCloseTo(th, 5);
    expect(mag(tree, 1)).toBeCloseTo(angle(sub(B1, A1), sub(B1, A2)), 5);
    closeV(at(tree.tailPositions, 1), add(A2, unit(sub(B1, A2))), 1e-5);  // B2 on line A2 B1
    world.dispose();
  });

  it('(b) son pursuit, kinematic A: B turns about A1 onto B1 + d, A does not move', async () => {
    const [world, tree] = await make({ sleep: false }, { joints: two({ kinematic: true }) });
    const anchor = Array.from(tree.jointPositions.subarray(3, 6));
    const d: V = [0.3, 0, 0.1];
    tree.perturb(1, d);
    world.step(1e-6);
    expect(tree.errors[0]).toBe(0);
    expect(tree.errors[1]).toBe(0);
    expect(Array.from(tree.jointPositions.subarray(3, 6))).toEqual(anchor);
    expect(mag(tree, 1)).toBeCloseTo(angle(sub(B1, A1), sub(add(B1, d), A1)), 5);
    world.dispose();
  });

  it('(c) son pursuit, free A: A is dragged toward B3 and B points from its new anchor at B3', async () => {
    const [world, tree] = await make({ sleep: false }, { joints: two() });
    const d: V = [0.5, 0, 0];
    const B3 = add(B1, d);
    const r3 = sub(B3, A1);
    const drag = mul(unit(r3), norm(r3) - 1);  // A3 - A1, with |A3 B3| = 1
    tree.perturb(1, d);
    world.step(1e-6);
    const newAnchor = at(tree.jointPositions, 1);
    closeV(unit(sub(at(tree.tailPositions, 0), at(tree.jointPositions, 0))), unit(add(A1, drag)), 1e-5);
    closeV(unit(sub(at(tree.tailPositions, 1), newAnchor)), unit(sub(B3, newAnchor)), 1e-5);
    world.dispose();
  });
});

describe('no perturbation: a branching skeleton plays its animation bit for bit', () => {
  // 20 joints; joints 0, 2, 5 and 9 have 2-3 children attached at different points of their frame.
  const PARENTS = [-1, 0, 0, 0, 1, 2, 2, 2, 3, 4, 5, 6, 7, 8, 9, 9, 10, 11, 12, 16];
  const skeleton = (targetSpace: 'world' | 'parent'): JointDef[] => PARENTS.map((parent, i) => ({
    parent,
    offset: parent < 0 ? [0, 0, 0] : [0.1 * Math.sin(i), 0.2 + 0.01 * i, 0.1 * Math.cos(3 * i)],
    tail: [0.05 * Math.cos(i), 0.15 + 0.02 * (i % 5), -0.04 * Math.sin(2 * i)],
    dampingRatio: 0.2 + 0.05 * (i % 7),
    targetSpace,
  }));

  it.each([
    ['world', true], ['world', false], ['parent', true], ['parent', false],
  ] as const)('targetSpace %s, sleep %s: output = input, errors 0, for 1000 frames', async (space, sleep) => {
    const [world, tree] = await make({ sleep }, { joints: skeleton(space), rootPosition: [1, 2, 3] });
    const n = tree.jointCount;
    const q = new Float32Array(4 * n);
    for (let f = 0; f < 1000; f++) {
      for (let j = 0; j < n; j++) {
        const a = 0.003 * f * (j + 1);
        const x = 0.4 * Math.sin(a), y = 0.3 * Math.cos(1.3 * a), z = 0.2 * Math.sin(0.7 * a + j), w = Math.cos(a);
        const l = Math.hypot(x, y, z, w);
        q.set([x / l, y / l, z / l, w / l], 4 * j);
      }
      tree.localRotations.set(q);
      const s = Math.sin(0.001 * f), c = Math.cos(0.001 * f);
      tree.setRootTransform([1 + 0.02 * f, 2, 3 - 0.01 * f], [0.6 * s, 0.8 * s, 0, c]);
      world.step(1 / 60);
      if (!sameBits(tree.outputRotations, q)) throw new Error(`frame ${f}: output differs from the input`);
      if (!tree.errors.every((e) => e === 0)) throw new Error(`frame ${f}: errors ${Array.from(tree.errors)}`);
    }
    world.dispose();
  });
});

describe('after a push every joint returns, within the propagation it received later', () => {
  const TS = 0.5;
  it.each([30, 60, 144])('5-joint chain at %s Hz, zeta 0.3/0.7/1/1.5, leaf, middle or root pushed', async (hz) => {
    for (const zeta of [0.3, 0.7, 1, 1.5]) {
      for (const pushed of [4, 2, 0]) {
        const [world, tree] = await make({ sleep: false }, { joints: chain(straight(5), { settlingTime: TS, dampingRatio: zeta }) });
        tree.perturb(pushed, [0.1, 0, 0.05]);
        const hist = record(world, tree, Math.round(6 * hz), 1 / hz);
        const band = 0.05 * peakOf(hist);
        const last = lastExits(hist, 1 / hz, band);
        const what = `zeta ${zeta}, pushed ${pushed}, last exits ${last.map((t) => t.toFixed(3))}`;
        for (let i = 0; i < 5; i++) {
          const bound = Math.max(TS, i > 0 ? last[i - 1]! + TS : 0) + 1 / hz;
          expect(last[i], `joint ${i}: ${what}`).toBeLessThanOrEqual(bound + 1e-9);
        }
        expect(last[pushed], what).toBeGreaterThan(0);  // the pushed joint did leave the band
        world.dispose();
      }
    }
  });
});

describe('aggregation of several children (son pursuit)', () => {
  // A root pointing up, two children attached at its mass point, leaning left and right.
  const fork = (c1: JointParams = {}, c2: JointParams = {}): JointDef[] => [
    { parent: -1, tail: [0, 1, 0] },
    { parent: 0, offset: [0, 1, 0], tail: [0.5, 0.5, 0], ...c1 },
    { parent: 0, offset: [0, 1, 0], tail: [-0.5, 0.5, 0], ...c2 },
  ];
  /** The root's |e| and mass point after pushing child 1 by p1 and child 2 by p2 in one step. */
  async function rootAfter(options: WorldOptions, p1: V | null, p2: V | null, c1: JointParams = {}, c2: JointParams = {},
    treeAggregate?: WorldOptions['aggregate']): Promise<{ e: number; ea: number; eb: number; tail: V }> {
    const [world, tree] = await make({ sleep: false, ...options }, { joints: fork(c1, c2), aggregate: treeAggregate });
    if (p1) tree.perturb(1, p1);
    if (p2) tree.perturb(2, p2);
    world.step(1e-6);
    const out = { e: mag(tree, 0), ea: tree.errors[0]!, eb: tree.errors[1]!, tail: at(tree.tailPositions, 0) };
    world.dispose();
    return out;
  }
  const out: V = [0, 0, 0.2], back: V = [0, 0, -0.2];

  it("'sum' adds the two drags at the root's mass point, 'average' halves them", async () => {
    // Each child turns about the shared anchor Y onto tail + push and drags it by
    // unit(r3)(|r3| - |r|); the root's bar then points at Y + the combined drag.
    const drag = (tail: V): V => { const r3 = add(tail, out); return mul(unit(r3), norm(r3) - norm(tail)); };
    const both = add(drag([0.5, 0.5, 0]), drag([-0.5, 0.5, 0]));
    const Y: V = [0, 1, 0];
    const sum = await rootAfter({ aggregate: 'sum' }, out, out);
    const avg = await rootAfter({ aggregate: 'average' }, out, out);
    expect(sum.e).toBeCloseTo(angle(Y, add(Y, both)), 5);
    expect(avg.e).toBeCloseTo(angle(Y, add(Y, mul(both, 0.5))), 5);
    expect(avg.e).toBeGreaterThan(1e-3);
    expect(avg.e / sum.e).toBeGreaterThanOrEqual(0.45);
    expect(avg.e / sum.e).toBeLessThanOrEqual(0.55);
    // 'average' is over the children that pulled: with one pull it is the sum, bit for bit.
    const one = await rootAfter({ aggregate: 'sum' }, out, null);
    const oneAvg = await rootAfter({ aggregate: 'average' }, out, null);
    expect(one.e).toBeCloseTo(angle(Y, add(Y, drag([0.5, 0.5, 0]))), 5);
    expect(oneAvg.ea).toBe(one.ea);
    expect(oneAvg.eb).toBe(one.eb);
  });

  it.each(['mass', 'weight'] as const)("'%s': opposite pulls cancel when equal, the heavier child wins 3:1", async (mode) => {
    const equal = await rootAfter({ aggregate: mode }, out, back);
    expect(equal.e).toBeLessThan(1e-6);
    const heavy: JointParams = mode === 'mass' ? { mass: 3 } : { weight: 3 };
    const light: JointParams = mode === 'mass' ? { mass: 1 } : { weight: 1 };
    const weighted = await rootAfter({ aggregate: mode }, out, back, light, heavy);
    const alone = await rootAfter({ aggregate: 'sum' }, null, back);  // the heavy child's pull in full
    // (1·s1 + 3·s2) / 4 with s1 = -s2: half the heavy child's own pull, toward its side (-x, -z).
    expect(weighted.e / alone.e).toBeCloseTo(0.5, 4);
    expect(weighted.tail[0]).toBeLessThan(-1e-3);
    expect(weighted.tail[2]).toBeLessThan(-1e-3);
    const sum = await rootAfter({ aggregate: 'sum' }, out, back, light, heavy);
    expect(sum.e).toBeLessThan(1e-6);  // 'sum' ignores masses and weights
  });

  it("the tree's aggregate overrides the world's", async () => {
    const world = await rootAfter({ aggregate: 'average' }, out, out);
    const tree = await rootAfter({ aggregate: 'sum' }, out, out, {}, {}, 'average');
    expect([tree.ea, tree.eb]).toEqual([world.ea, world.eb]);
    const sum = await rootAfter({ aggregate: 'average' }, out, out, {}, {}, 'sum');
    expect(sum.e).toBeGreaterThan(1.8 * world.e);
  });
});

describe('inertia: a chain carried by its root at 1 m/s for 1 s, then held still for 2 s', () => {
  const HZ = 60;
  /** |e| per step; how far the leaf's mass point trails the root anchor in x at t = 0.5 s; exact playback. */
  async function carry(inertia: number): Promise<{ hist: number[][]; lagAtHalf: number; exact: boolean }> {
    const [world, tree] = await make({ sleep: false }, { joints: chain(straight(4), { inertia }) });
    const input = Float32Array.from(tree.localRotations);
    let lagAtHalf = NaN, exact = true;
    const hist: number[][] = [];
    for (let k = 1; k <= 3 * HZ; k++) {
      tree.setRootTransform([Math.min(k / HZ, 1), 0, 0], [0, 0, 0, 1]);
      world.step(1 / HZ);
      hist.push(mags(tree));
      exact &&= sameBits(tree.outputRotations, input) && tree.errors.every((e) => e === 0);
      if (k === HZ / 2) lagAtHalf = tree.jointPositions[0]! - tree.tailPositions[3 * 3]!;
    }
    world.dispose();
    return { hist, lagAtHalf, exact };
  }

  it('inertia 1: the leaf trails the root while moving, and every joint settles within 2 s of the stop', async () => {
    const { hist, lagAtHalf } = await carry(1);
    expect(lagAtHalf).toBeGreaterThan(0.01);
    for (let j = 0; j < 4; j++) {
      const own = hist.map((row) => row[j]!);
      const peak = Math.max(...own);
      expect(peak).toBeGreaterThan(0.01);
      const last = lastExits(own.map((e) => [e]), 1 / HZ, 0.05 * peak)[0]!;
      expect(last, `joint ${j}`).toBeLessThanOrEqual(3);
    }
  });

  it('inertia 0: the same motion leaves the animation bit for bit; 0.5 lags less than 1', async () => {
    const none = await carry(0);
    expect(none.exact).toBe(true);
    expect(peakOf(none.hist)).toBe(0);
    const half = await carry(0.5), full = await carry(1);
    expect(peakOf(half.hist)).toBeGreaterThan(0.01);
    expect(peakOf(half.hist)).toBeLessThan(peakOf(full.hist));
    expect(half.lagAtHalf).toBeLessThan(full.lagAtHalf);
  });
});

describe('teleport', () => {
  const turn: [number, number, number, number] = [0, Math.SQRT1_2, 0, Math.SQRT1_2];  // 90 degrees about +Y
  /** A resting inertia-1 chain moved 100 m and turned 90 degrees; |e| over the next 10 steps. */
  async function moved(sleep: boolean, how: 'teleport' | 'setRootTransform'): Promise<{ hist: number[][]; root: V }> {
    const [world, tree] = await make({ sleep }, { joints: chain(BENT, { inertia: 1 }) });
    for (let k = 0; k < 10; k++) world.step(1 / 60);
    expect(mags(tree)).toEqual([0, 0, 0, 0, 0]);
    tree[how]([100, 0, 0], turn);
    const hist = record(world, tree, 10, 1 / 60);
    const root = at(tree.jointPositions, 0);
    world.dispose();
    return { hist, root };
  }

  it.each([false, true])('moves a resting inertia-1 chain 100 m and 90 degrees with no reaction (sleep %s)', async (sleep) => {
    const { hist, root } = await moved(sleep, 'teleport');
    closeV(root, [100, 0, 0], 1e-4);
    expect(peakOf(hist), 'largest |e| after the teleport').toBe(0);
  });

  it.each([false, true])('while a plain setRootTransform to the same place makes it react (sleep %s)', async (sleep) => {
    expect(peakOf((await moved(sleep, 'setRootTransform')).hist)).toBeGreaterThan(0.01);
  });
});

describe('run-time parameter changes mid-oscillation', () => {
  it('a new settling time keeps error and rate and moves the chain no faster than before', async () => {
    const [world, tree] = await make({ sleep: false }, { joints: chain(straight(5), { dampingRatio: 0.3 }) });
    tree.perturb(4, [0.15, 0, 0.05]);
    for (let k = 0; k < 6; k++) world.step(1 / 60);
    const moved = (): number => {
      const before = Array.from(tree.tailPositions);
      world.step(1 / 600);
      return Math.max(...[0, 1, 2, 3, 4].map((j) => norm(sub(at(tree.tailPositions, j), at(before, j)))));
    };
    const usual = moved();
    expect(usual).toBeGreaterThan(1e-4);
    const errors = Array.from(tree.errors), rates = Array.from(tree.rates);
    tree.setJointParams(2, { settlingTime: 2 });
    expect(tree.getJointParams(2).settlingTime).toBe(2);
    Array.from(tree.errors).forEach((e, i) => expect(e).toBe(errors[i]));
    Array.from(tree.rates).forEach((v, i) => expect(v).toBe(rates[i]));
    expect(moved()).toBeLessThan(3 * usual);
  });

  /** Tail positions before and 1 µs after switching `joints` to 'parent' in a deviated chain. */
  async function switchSpace(joints: number[], riders: number[] = []): Promise<{ before: number[]; after: number[]; changed: boolean }> {
    const defs = chain(BENT, { dampingRatio: 0.3 }).map((j, i) => ({ ...j, targetSpace: riders.includes(i) ? 'parent' as const : 'world' as const }));
    const [world, tree] = await make({ sleep: false }, { joints: defs });
    tree.perturb(4, [0.1, 0, 0.1]);
    tree.perturb(1, [0.1, 0, -0.1]);
    for (let k = 0; k < 8; k++) world.step(1 / 60);
    for (const j of joints) {
      expect(mag(tree, j), `joint ${j} deviates`).toBeGreaterThan(0.05);
      expect(mag(tree, j - 1), `so does its parent: the two target frames differ`).toBeGreaterThan(1e-3);
    }
    const before = Array.from(tree.tailPositions), errors = Array.from(tree.errors);
    for (const j of joints) tree.setJointParams(j, { targetSpace: 'parent' });
    const changed = !sameBits(tree.errors, errors);  // re-expressed in the new frame
    world.step(1e-6);
    const after = Array.from(tree.tailPositions);
    world.dispose();
    return { before, after, changed };
  }

  it("'world' -> 'parent' on a deviated joint re-expresses its bar: no jolt", async () => {
    const { before, after, changed } = await switchSpace([2]);
    expect(changed).toBe(true);
    for (let j = 0; j < 5; j++) closeV(at(after, j), at(before, j), 1e-5);
  });

  it("nor for a child that rides on it ('parent' space) when its parent switches", async () => {
    const { before, after, changed } = await switchSpace([1], [2]);
    expect(changed).toBe(true);
    for (let j = 0; j < 5; j++) closeV(at(after, j), at(before, j), 1e-5);
  });
});

describe('invariances', () => {
  async function pushed(scale: number, rootPosition: V = [0, 0, 0], steps = 100): Promise<{ e: number[][]; tails: number[][] }> {
    const [world, tree] = await make({ sleep: false }, {
      joints: chain(BENT.map((t) => mul(t, scale)), { dampingRatio: 0.4 }), rootPosition,
    });
    tree.perturb(4, mul([0.1, 0.02, 0.05], scale));
    tree.perturb(2, mul([-0.05, 0, 0.03], scale));
    const e: number[][] = [], tails: number[][] = [];
    for (let k = 0; k < steps; k++) {
      world.step(1 / 60);
      e.push(Array.from(tree.errors));
      tails.push(Array.from(tree.tailPositions));
    }
    world.dispose();
    return { e, tails };
  }

  it('a chain scaled by 4 and pushed 4x reacts bit for bit; scaled by 3, to float precision', async () => {
    const one = await pushed(1), four = await pushed(4), three = await pushed(3);
    expect(four.e).toEqual(one.e);
    for (let k = 0; k < 100; k++) {
      one.e[k]!.forEach((x, i) => expect(Math.abs(three.e[k]![i]! - x)).toBeLessThan(1e-5));
      one.tails[k]!.forEach((x, i) => expect(Math.abs(three.tails[k]![i]! - 3 * x)).toBeLessThan(3e-5));
    }
  });

  it('a chain 1.4 km from the origin reacts bit for bit like one at the origin', async () => {
    const origin = await pushed(1, [0, 0, 0], 200), far = await pushed(1, [1000, 0, -1000], 200);
    expect(far.e).toEqual(origin.e);
    for (let k = 0; k < 200; k++) {
      origin.tails[k]!.forEach((x, i) => expect(Math.abs(far.tails[k]![i]! - x - [1000, 0, -1000][i % 3]!)).toBeLessThan(1e-3));
    }
  });
});

describe('limits in a chain', () => {
  it('keeps every |e| within its own maxAngle under a hard push', async () => {
    const limits = [0.2, 0.5, 0.3, 0.8, 0.4];
    const joints = chain(straight(5), { dampingRatio: 0.2 }).map((j, i) => ({ ...j, maxAngle: limits[i]! }));
    const [world, tree] = await make({ sleep: false }, { joints });
    tree.perturb(4, [3, 0, 1]);
    tree.perturb(1, [-2, 0, 0]);
    const hist = record(world, tree, 120, 1 / 60);
    const worst = limits.map((_, j) => Math.max(...hist.map((row) => row[j]!)));
    worst.forEach((w, j) => expect(w, `joint ${j}`).toBeLessThanOrEqual(limits[j]! + 1e-6));
    expect(worst.filter((w, j) => w > 0.9 * limits[j]!).length).toBeGreaterThanOrEqual(2);  // the limits were reached
  });

  it('a kinematic middle joint absorbs the pull: nothing above it moves', async () => {
    const joints = chain(straight(5), { dampingRatio: 0.3 }).map((j, i) => ({ ...j, kinematic: i === 2 }));
    const [world, tree] = await make({ sleep: false }, { joints });
    tree.perturb(4, [0.2, 0, 0.1]);
    const hist = record(world, tree, 60, 1 / 60);
    for (const row of hist) expect(row.slice(0, 3)).toEqual([0, 0, 0]);
    expect(Math.max(...hist.map((row) => row[3]!))).toBeGreaterThan(0.01);
    expect(Math.max(...hist.map((row) => row[4]!))).toBeGreaterThan(0.01);
  });
});

describe('sleeping trees', () => {
  it('sleep after a push, cost nothing, play the animation, and wake on a push', async () => {
    const [world, tree] = await make({}, { joints: chain(straight(4)) });
    const q = new Float32Array([0, 0, Math.sin(0.1), Math.cos(0.1)]);
    for (let j = 0; j < 4; j++) tree.localRotations.set(q, 4 * j);
    tree.perturb(3, [0.1, 0, 0]);
    let k = 0;
    while (!tree.sleeping && k < 600) { world.step(1 / 60); k++; }
    expect(tree.sleeping).toBe(true);
    expect(k).toBeGreaterThan(10);
    world.step(1 / 60);
    expect(world.stats()).toMatchObject({ integratedJoints: 0, sleepingTrees: 1, awakeTrees: 0 });
    expect(sameBits(tree.outputRotations, tree.localRotations)).toBe(true);
    expect(tree.isSettled()).toBe(true);
    expect(tree.settleTime()).toBe(0);
    tree.perturb(1, [0.05, 0, 0]);
    world.step(1 / 60);
    expect(world.stats().integratedJoints).toBeGreaterThan(0);
    expect(tree.sleeping).toBe(false);
  });

  it('with inertia, a sleeping tree wakes when its root moves', async () => {
    const [world, tree] = await make({}, { joints: chain(straight(4), { inertia: 1 }) });
    tree.perturb(3, [0.1, 0, 0]);
    for (let k = 0; k < 600 && !tree.sleeping; k++) world.step(1 / 60);
    expect(tree.sleeping).toBe(true);
    tree.setRootTransform([0.05, 0, 0], [0, 0, 0, 1]);
    world.step(1 / 60);
    expect(world.stats().integratedJoints).toBeGreaterThan(0);
    expect(Math.max(...mags(tree))).toBeGreaterThan(1e-3);
  });
});

describe('iterations', () => {
  it('more son-pursuit passes bring the pushed leaf closer to where the push aims', async () => {
    const miss: number[] = [];
    for (const iterations of [1, 2, 4]) {
      const [world, tree] = await make({ sleep: false }, { joints: chain(straight(5)), iterations });
      const d: V = [0.3, 0.1, 0.15];
      const aim = add(at(tree.tailPositions, 4), d);
      tree.perturb(4, d);
      world.step(1e-6);
      miss.push(norm(sub(at(tree.tailPositions, 4), aim)));
      world.dispose();
    }
    expect(miss[1]!, `misses ${miss}`).toBeLessThan(miss[0]!);
    expect(miss[2]!, `misses ${miss}`).toBeLessThan(miss[1]!);
  });
});

describe('a push with a duration', () => {
  it('is spread over time: smaller first step and smaller peak, but a reaction', async () => {
    const run = async (duration?: number): Promise<number[]> => {
      const [world, tree] = await make({ sleep: false }, { joints: [{ parent: -1, tail: [0, -0.5, 0] }] });
      tree.perturb(0, [0.2, 0, 0], duration === undefined ? undefined : { duration });
      const hist = record(world, tree, 60, 1 / 60).map((row) => row[0]!);
      world.dispose();
      return hist;
    };
    const jump = await run(), spread = await run(0.2);
    expect(spread[0]!).toBeLessThan(0.3 * jump[0]!);
    expect(Math.max(...spread)).toBeLessThan(Math.max(...jump));
    expect(Math.max(...spread)).toBeGreaterThan(0.05);
  });
});

describe('settleTime and isSettled', () => {
  it.each([0.3, 1, 1.5])('count down from Ts after a push, zeta %s', async (zeta) => {
    const [world, tree] = await make({}, { joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: zeta }] });
    tree.perturb(0, [0.1, 0, 0]);
    expect(Math.abs(tree.settleTime() - 0.5)).toBeLessThan(0.01);  // a pending push counts: from the next step on
    expect(tree.isSettled()).toBe(false);
    const h = 1 / 600;
    world.step(h);
    expect(Math.abs(tree.settleTime() - (0.5 - h))).toBeLessThan(0.01);
    const peak = mag(tree, 0);
    let prev = tree.settleTime(), settledAt = -1;
    for (let k = 1; k < 900; k++) {
      world.step(h);
      const s = tree.settleTime();
      if (settledAt < 0) {
        expect(s, `step ${k}`).toBeLessThan(prev);
        if (s === 0) settledAt = k;
      } else {
        expect(s, `step ${k}`).toBe(0);
        expect(tree.isSettled()).toBe(true);
        expect(mag(tree, 0)).toBeLessThanOrEqual(0.05 * peak);
      }
      expect(tree.isSettled()).toBe(s === 0);
      prev = s;
    }
    expect(Math.abs((settledAt + 1) * h - 0.5), `settled at ${(settledAt + 1) * h} s`).toBeLessThan(0.01);
    world.dispose();
  });
});

describe('bad input specific to trees', () => {
  const thrown = (fn: () => unknown): PendulaError => {
    try { fn(); } catch (e) { expect(e).toBeInstanceOf(PendulaError); return e as PendulaError; }
    throw new Error('expected a PendulaError, nothing was thrown');
  };
  const state = (tree: Tree): number[] =>
    [tree.outputRotations, tree.tailPositions, tree.jointPositions, tree.errors, tree.rates].flatMap((v) => Array.from(v));

  it('rejects a bad aggregate or iterations count in createWorld and addTree, adding nothing', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const cases: [object, string, RegExp][] = [
      [{ aggregate: 'median' }, 'INVALID_ARGUMENT', /^aggregate must be 'sum', 'average', 'mass' or 'weight', got 'median'$/],
      [{ iterations: 0 }, 'OUT_OF_RANGE', /^iterations must be in \[1, 16\], got 0$/],
      [{ iterations: 17 }, 'OUT_OF_RANGE', /^iterations must be in \[1, 16\], got 17$/],
      [{ iterations: 1.5 }, 'INVALID_ARGUMENT', /^iterations must be an integer in \[1, 16\], got 1\.5$/],
      // Checked before it is written as an int32, which wrapped it to 1 (issue 16, point 5's class).
      [{ iterations: 2 ** 32 + 1 }, 'OUT_OF_RANGE', /^iterations must be in \[1, 16\], got 4294967297$/],
    ];
    for (const [bad, code, message] of cases) {
      const w = thrown(() => p.createWorld(bad as WorldOptions));
      expect([w.code, w.message]).toEqual([code, expect.stringMatching(message)]);
      const t = thrown(() => world.addTree({ joints: chain(straight(2)), ...bad }));
      expect([t.code, t.message]).toEqual([code, expect.stringMatching(message)]);
      expect(world.treeCount).toBe(0);
    }
    world.dispose();
  });

  it('bounds the substeps of one step by maxSubsteps, reports it in the stats, and validates it', async () => {
    // Issue 16, point 14: a 100,000-joint chain with maxStep 1e-4 took 28 s for one step(0.01).
    const p = await pendula();
    const joints = chain(straight(10));
    const bounded = p.createWorld({ maxStep: 1e-4, sleep: false });
    const same = p.createWorld({ maxStep: 0.01 / 64, maxSubsteps: 10000, sleep: false });
    expect(bounded.options.maxSubsteps).toBe(64);
    expect(same.options.maxSubsteps).toBe(10000);
    const a = bounded.addTree({ joints }), b = same.addTree({ joints });
    a.perturb(9, [0.05, 0, 0]);
    b.perturb(9, [0.05, 0, 0]);
    for (let k = 0; k < 10; k++) {
      bounded.step(0.01);
      same.step(0.01);
      // Bounded: 64 substeps of 0.01/64 s, bit for bit the world whose maxStep is that substep.
      expect(Array.from(a.tailPositions)).toEqual(Array.from(b.tailPositions));
    }
    expect(bounded.stats()).toMatchObject({ substeps: 64, requestedSubsteps: 100, integratedJoints: 640 });
    expect(same.stats()).toMatchObject({ substeps: 64, requestedSubsteps: 64 });
    const cases: [unknown, string, string][] = [
      [0, 'OUT_OF_RANGE', 'maxSubsteps must be in [1, 10000], got 0'],
      [10001, 'OUT_OF_RANGE', 'maxSubsteps must be in [1, 10000], got 10001'],
      [2 ** 32 + 64, 'OUT_OF_RANGE', 'maxSubsteps must be in [1, 10000], got 4294967360'],
      [2.5, 'INVALID_ARGUMENT', 'maxSubsteps must be an integer in [1, 10000], got 2.5'],
      ['64', 'INVALID_ARGUMENT', "maxSubsteps must be an integer in [1, 10000], got '64'"],
    ];
    for (const [value, code, message] of cases) {
      const e = thrown(() => p.createWorld({ maxSubsteps: value as number }));
      expect([e.code, e.message, e.field]).toEqual([code, message, 'maxSubsteps']);
    }
    bounded.dispose();
    same.dispose();
  });

  it('fineSteps: a rope under its hard-pushed top does not pop at 30 Hz, and false takes every substep whole', async () => {
    // Issue 12, point 4 (the C suite's Composition.ShortBarsDoNotPop, through the WASM core): a
    // 10-joint rope at zeta 0.1 pushed 0.3 m at its top. The largest frame turn of any joint's
    // output rotation, over 1.25x the 2,400 Hz motion's turn over that frame plus 0.05 rad.
    const p = await pendula();
    const run = (hz: number, fineSteps: boolean): Float32Array[] => {
      const world = p.createWorld({ sleep: false, fineSteps });
      expect(world.options.fineSteps).toBe(fineSteps);
      const tree = world.addTree({ joints: chain(straight(10, 0.1), { dampingRatio: 0.1, settlingTime: 0.5 }) });
      world.step(1e-6);
      tree.perturb(0, [0.3, 0, 0]);
      const frames = [Float32Array.from(tree.outputRotations)];
      for (let k = 0; k < Math.round(0.6 * hz); k++) {
        world.step(1 / hz);
        frames.push(Float32Array.from(tree.outputRotations));
      }
      world.dispose();
      return frames;
    };
    const turn = (a: Float32Array, b: Float32Array, j: number): number => {
      const d = Math.abs(a[4 * j]! * b[4 * j]! + a[4 * j + 1]! * b[4 * j + 1]! + a[4 * j + 2]! * b[4 * j + 2]! + a[4 * j + 3]! * b[4 * j + 3]!);
      return 2 * Math.acos(Math.min(1, d));
    };
    const excess = (coarse: Float32Array[], fine: Float32Array[]): number => {
      const k = (fine.length - 1) / (coarse.length - 1);
      let worst = -Infinity;
      for (let f = 1; f < coarse.length; f++)
        for (let j = 0; j < 10; j++) worst = Math.max(worst, turn(coarse[f]!, coarse[f - 1]!, j) - (1.25 * turn(fine[f * k]!, fine[(f - 1) * k]!, j) + 0.05));
      return worst;
    };
    const fine = run(2400, true);
    const withFine = excess(run(30, true), fine), whole = excess(run(30, false), run(2400, false));
    console.log(`fineSteps: rope 10, zeta 0.1, top pushed 0.3 m, 30 Hz: worst excess ${withFine.toFixed(3)} rad with fine steps, ${whole.toFixed(3)} with whole substeps`);
    expect(withFine).toBeLessThanOrEqual(0);
    expect(whole).toBeGreaterThan(0.1);
    for (const bad of ['yes', 1, null]) {
      const e = thrown(() => p.createWorld({ fineSteps: bad as unknown as boolean }));
      expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'fineSteps']);
      expect(e.message).toMatch(/^fineSteps must be a boolean, got /);
    }
  });

  it('rejects a bad push duration and a zero teleport rotation, changing nothing', async () => {
    const [world, tree] = await make({ sleep: false }, { joints: chain(straight(3)) });
    tree.perturb(2, [0.1, 0, 0]);
    world.step(1 / 60);
    const before = state(tree), settle = tree.settleTime();
    const neg = thrown(() => tree.perturb(1, [0.1, 0, 0], { duration: -1 }));
    expect([neg.code, neg.message]).toEqual(['OUT_OF_RANGE', 'duration (joint 1) must be in [0, 60] s, got -1']);
    const nan = thrown(() => tree.perturb(1, [0.1, 0, 0], { duration: NaN }));
    expect([nan.code, nan.message]).toEqual(['INVALID_ARGUMENT', 'duration (joint 1) must be a finite number, got NaN']);
    const zero = thrown(() => tree.teleport([1, 0, 0], [0, 0, 0, 0]));
    expect(zero.code).toBe('OUT_OF_RANGE');
    expect(zero.message).toMatch(/^rootRotation must be a unit quaternion \[x, y, z, w\] \(length in \[0\.99, 1\.01\]\), got length 0$/);
    expect(state(tree)).toEqual(before);
    expect(tree.settleTime()).toBe(settle);  // no push was left pending
    expect(world.treeCount).toBe(1);
    world.dispose();
  });
});

describe("the README's rope", () => {
  it('hit on its sixth segment over 0.1 s: settles within its 1.2 s after the push, and nothing swings further than the push made it', async () => {
    const world = (await pendula()).createWorld({ sleep: false });
    const rope = world.addTree({
      joints: Array.from({ length: 8 }, (_, i) => ({
        parent: i - 1, offset: [0, i === 0 ? 0 : -0.25, 0], tail: [0, -0.25, 0], settlingTime: 1.2, dampingRatio: 0.3,
      })),
      rootPosition: [0, 2, 0],
    });
    const rest = Array.from(rope.tailPositions);
    rope.perturb(5, [0.3, 0, 0], { duration: 0.1 });
    const dt = 1 / 600;
    const errors: number[] = [];
    let peakMove = 0, pushMove = 0;
    for (let k = 1; k <= 600 * 5; k++) {
      world.step(dt);
      let e = 0, d = 0;
      for (let j = 0; j < 8; j++) {
        e = Math.max(e, Math.hypot(rope.errors[2 * j]!, rope.errors[2 * j + 1]!));
        d = Math.max(d, Math.hypot(...sub(at(rope.tailPositions, j), at(rest, j))));
      }
      errors.push(e);
      peakMove = Math.max(peakMove, d);
      if (k === 60) pushMove = d;  // the end of the push
    }
    const peak = Math.max(...errors);
    let last = 0;
    errors.forEach((e, k) => { if (e > 0.05 * peak) last = (k + 1) * dt; });
    console.log(`README rope: within 5% of its peak error ${(last - 0.1).toFixed(3)} s after the push; largest mass-point move ${peakMove.toFixed(3)} m, ${pushMove.toFixed(3)} m at the end of the push`);
    expect(last - 0.1).toBeLessThanOrEqual(1.2);
    expect(last - 0.1).toBeGreaterThan(0.9);  // it does react for about its settling time
    expect(peakMove).toBeLessThanOrEqual(pushMove * 1.001);
    world.dispose();
  });
});
