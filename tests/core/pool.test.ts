// WorldPool (issue 17, point 4: crowds on every core): trees stepped by worker_threads, each worker
// a world in its own instance of the core. The pool's trees must move exactly as the same trees in
// one World on this thread (bit for bit, in shared and in copy mode, with pushes, teleports,
// resets, parameter changes and removals), and every bad call must throw at once, naming the
// field, as World and Tree do, leaving the pool as it was.
// Runs against the built package (`npm run build`; `npm test` builds first): the workers load
// dist/pool-worker.js, so this file takes the whole package from dist, its errors included.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { loadPendula, PendulaError, type Pendula, type Tree, type World } from '../../packages/core/dist/index.js';
import { createWorldPool, type PooledTree, type WorldPool } from '../../packages/core/dist/pool.js';

const rope = (n: number, inertia = 0.7) => ({
  joints: Array.from({ length: n }, (_, j) => ({
    parent: j - 1, offset: [0, j ? -0.2 : 0, 0], tail: [0, -0.2, 0], settlingTime: 0.5, dampingRatio: 0.3, inertia,
  })),
});

let pendula: Pendula;
beforeAll(async () => { pendula = await loadPendula(); });

function thrown(f: () => unknown): PendulaError {
  try { f(); } catch (e) { if (e instanceof PendulaError) return e; throw e; }
  throw new Error('expected a PendulaError, nothing was thrown');
}

/** The largest difference between the views of a pooled tree and a tree (0: bit for bit). */
function differs(p: PooledTree, t: Tree): number {
  let worst = 0;
  for (const key of ['outputRotations', 'tailPositions', 'jointPositions'] as const) {
    const a = p[key], b = t[key];
    if (a.length !== b.length) return Infinity;
    for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) worst = Math.max(worst, Math.abs(a[i]! - b[i]!) || Infinity);
  }
  return worst;
}

describe.each([true, false])('WorldPool, shared %s', (shared) => {
  let pool: WorldPool;
  let world: World;
  afterAll(() => { pool?.dispose(); world?.dispose(); });

  it('moves its trees bit for bit as one World on this thread moves them, through every call', async () => {
    pool = await createWorldPool(pendula, { workers: 2, shared, world: { maxStep: 1 / 60 } });
    world = pendula.createWorld({ maxStep: 1 / 60 });
    expect(pool.shared).toBe(shared);
    expect(pool.workers).toBe(2);
    expect(pool.options.maxStep).toBe(1 / 60);
    const sizes = [3, 5, 2, 8, 4];
    const pooled = sizes.map((n) => pool.addTree(rope(n)));
    const trees = sizes.map((n) => world.addTree(rope(n)));
    expect(new Set(pooled.map((p) => p.worker))).toEqual(new Set([0, 1]));  // spread over both
    // Before any step: the rest pose, as a new Tree has it.
    for (let k = 0; k < sizes.length; k++) expect(differs(pooled[k]!, trees[k]!)).toBe(0);
    const rest = pooled[1]!.tailPositions[12]!;
    let removed: PooledTree | undefined;
    let moved = 0;
    for (let f = 0; f < 150; f++) {
      const transforms = new Float64Array(7 * pooled.length);
      for (let k = 0; k < pooled.length; k++) {
        const q = [0, Math.sin(f / 40) * 0.1, 0, Math.cos(f / 40) * 0.1];
        const len = Math.hypot(...q);
        transforms.set([0.2 * Math.sin(f / 15 + k), 1 + k, 0, ...q.map((x) => x / len)], 7 * k);
        // The animation: joint 1 turning back and forth.
        const a = 0.3 * Math.sin(f / 10), s = Math.sin(a / 2), c = Math.cos(a / 2);
        pooled[k]!.localRotations.set([0, 0, s, c], 4);
        trees[k]!.localRotations.set([0, 0, s, c], 4);
      }
      // Tree 2 teleported at frame 80 stays there. (A pool applies the calls before it reads the
      // roots, so its teleport is the World's teleport before this frame's root transform.)
      if (f >= 80) transforms.set([5, 1, 0, 0, 0, 0, 1], 14);
      if (f === 80) {
        const p = [5, 1, 0], q = [0, 0, 0, 1];
        pooled[2]!.teleport(p, q); trees[2]!.teleport(p, q);
        pooled[3]!.reset(); trees[3]!.reset();
      }
      pool.setRootTransforms(pooled, transforms);
      world.setRootTransforms(trees, transforms);
      if (f === 10) { pooled[1]!.perturb(4, [0.1, 0, 0.05], { duration: 0.1 }); trees[1]!.perturb(4, [0.1, 0, 0.05], { duration: 0.1 }); }
      if (f === 30) { pooled[3]!.perturb(7, { x: 0, y: 0, z: 0.2 }); trees[3]!.perturb(7, { x: 0, y: 0, z: 0.2 }); }
      if (f === 50) { pooled[0]!.setJointParams(2, { dampingRatio: 0.05 }); trees[0]!.setJointParams(2, { dampingRatio: 0.05 }); }
      if (f === 60) { pooled[0]!.perturb(2, [0.2, 0, 0]); trees[0]!.perturb(2, [0.2, 0, 0]); }
      if (f === 100) {
        removed = pooled.pop()!;
        removed.dispose();
        trees.pop()!.dispose();
      }
      if (f === 110) {  // a tree of the removed one's size takes its place in the worker's buffers
        pooled.push(pool.addTree(rope(4)));
        trees.push(world.addTree(rope(4)));
        if (removed!.worker === pooled[4]!.worker) expect(pooled[4]!.tailPositions.byteOffset).toBe(removed!.tailPositions.byteOffset);
      }
      await pool.step(1 / 60);
      world.step(1 / 60);
      for (let k = 0; k < pooled.length; k++) expect(differs(pooled[k]!, trees[k]!), `frame ${f}, tree ${k}`).toBe(0);
      moved = Math.max(moved, Math.abs(pooled[1]!.tailPositions[12]! - rest));
    }
    expect(moved).toBeGreaterThan(0.1);  // the trees moved: the comparison is not vacuous
    expect(pool.treeCount).toBe(5);
    expect(pooled[1]!.jointCount).toBe(5);
    // dt 0: nothing changes (as world.step(0)).
    const before = Float32Array.from(pooled[1]!.tailPositions);
    await pool.step(0);
    expect(Array.from(pooled[1]!.tailPositions)).toEqual(Array.from(before));
  });

  it('throws at once for bad calls, naming the field as World and Tree do, and steps on as before', async () => {
    const p = pool.addTree(rope(3)), t = world.addTree(rope(3));
    const same = (a: () => unknown, b: () => unknown) => {
      const x = thrown(a), y = thrown(b);
      expect([x.code, x.field, x.message]).toEqual([y.code, y.field, y.message]);
      return x;
    };
    const bad = rope(3);
    (bad.joints[1] as { settlingTime: number }).settlingTime = -1;
    expect(same(() => pool.addTree(bad), () => world.addTree(bad)).field).toBe('joints[1].settlingTime');
    same(() => pool.addTree({ joints: [{ parent: 3, tail: [0, -1, 0] }] }), () => world.addTree({ joints: [{ parent: 3, tail: [0, -1, 0] }] }));
    same(() => p.perturb(3, [0, 0, 0]), () => t.perturb(3, [0, 0, 0]));
    same(() => p.perturb(0, [Number.NaN, 0, 0]), () => t.perturb(0, [Number.NaN, 0, 0]));
    same(() => p.perturb(0, [0.1, 0, 0], { duration: -1 }), () => t.perturb(0, [0.1, 0, 0], { duration: -1 }));
    same(() => p.setRootTransform([0, 0, 0], [0, 0, 0, 0]), () => t.setRootTransform([0, 0, 0], [0, 0, 0, 0]));
    same(() => p.teleport([Infinity, 0, 0], [0, 0, 0, 1]), () => t.teleport([Infinity, 0, 0], [0, 0, 0, 1]));
    same(() => p.setJointParams(1, { dampingRatio: Number.NaN }), () => t.setJointParams(1, { dampingRatio: Number.NaN }));
    expect(thrown(() => pool.setRootTransforms([p], [0, 0, 0, 0, 0, 0])).field).toBe('transforms');
    const e = thrown(() => pool.setRootTransforms([p, p], [0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0]));
    expect(e.field).toBe('transforms[1].rootRotation');
    expect(thrown(() => pool.step(-1)).code).toBe('OUT_OF_RANGE');
    expect(thrown(() => pool.step(Number.NaN)).field).toBe('dt');
    expect(thrown(() => pool.step('0.1' as unknown as number)).code).toBe('INVALID_ARGUMENT');
    // One step at a time; nothing that changes the workers' trees while one is under way.
    const stepping = pool.step(1 / 60);
    expect(pool.stepping).toBe(true);
    expect(thrown(() => pool.step(1 / 60)).message).toMatch(/await pool.step\(\) first/);
    expect(thrown(() => pool.addTree(rope(2))).message).toMatch(/addTree during a step/);
    await stepping;
    world.step(1 / 60);
    expect(pool.stepping).toBe(false);
    // Nothing that threw changed anything: the trees still step as the World's.
    p.perturb(2, [0.1, 0, 0]); t.perturb(2, [0.1, 0, 0]);
    for (let f = 0; f < 20; f++) { await pool.step(1 / 60); world.step(1 / 60); }
    expect(differs(p, t)).toBe(0);
  });

  it('refuses bad options and use after dispose', async () => {
    await expect(createWorldPool(pendula, { workers: 0 })).rejects.toMatchObject({ code: 'OUT_OF_RANGE', field: 'workers' });
    await expect(createWorldPool(pendula, { workers: 1.5 })).rejects.toMatchObject({ code: 'INVALID_ARGUMENT', field: 'workers' });
    await expect(createWorldPool(pendula, { workers: 65 })).rejects.toMatchObject({ code: 'OUT_OF_RANGE', field: 'workers' });
    await expect(createWorldPool(pendula, { shared: 'yes' as never })).rejects.toMatchObject({ field: 'shared' });
    await expect(createWorldPool(pendula, { world: { maxStep: -1 } })).rejects.toMatchObject({ field: 'maxStep' });
    await expect(createWorldPool(pendula, { threads: 2 } as never)).rejects.toMatchObject({ field: 'options.threads' });
    const tree = pool.addTree(rope(2));
    // Disposed during a step: the step's promise rejects, naming it; the pool is dead after.
    const stepping = pool.step(1 / 60);
    pool.dispose();
    await expect(stepping).rejects.toMatchObject({ code: 'DISPOSED' });
    expect(pool.stepping).toBe(false);
    expect(pool.disposed).toBe(true);
    expect(tree.disposed).toBe(true);
    expect(thrown(() => pool.step(1 / 60)).code).toBe('DISPOSED');
    expect(thrown(() => pool.addTree(rope(2))).code).toBe('DISPOSED');
    expect(thrown(() => tree.perturb(0, [0.1, 0, 0])).code).toBe('DISPOSED');
    pool.dispose();  // idempotent
  });
});
