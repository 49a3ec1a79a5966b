// The WASM heap and the instance's life: creating and disposing returns the heap to its baseline,
// memory growth in the middle of a frame keeps every view right, disposing twice is harmless, and
// a trap kills the instance cleanly (every later call throws ABORTED).
import { describe, expect, it } from 'vitest';
import { loadPendula, PendulaError, type Pendula, type Tree, type World } from '@pendula/core';
import { thrown } from './helpers.js';

const chain = (n: number, ts = 0.5) => ({
  joints: Array.from({ length: n }, (_, i) => ({
    parent: i - 1, offset: [0, i ? -0.1 : 0, 0], tail: [0, -0.1, 0], settlingTime: ts, dampingRatio: 0.4, inertia: i % 2 ? 0.5 : 0,
  })),
});

/** Grows the id tables to their first size, so that later measures compare like with like. */
function warm(p: Pendula): void {
  const w = p.createWorld();
  w.addCloth({ columns: 3, rows: 2 });
  w.dispose();
}

describe('heap', () => {
  it('returns to its baseline after 10,000 trees and 1,000 worlds', async () => {
    const p = await loadPendula();
    const defs = [chain(1), chain(3), chain(12)];
    // 1,000 worlds of 10 trees; half the trees disposed one by one, the rest with their world.
    const round = (): void => {
      const worlds: World[] = [];
      for (let w = 0; w < 1000; w++) {
        const world = p.createWorld();
        worlds.push(world);
        const trees: Tree[] = [];
        for (let t = 0; t < 10; t++) trees.push(world.addTree(defs[(w + t) % 3]!));
        if (w % 10 === 0) {
          trees[0]!.perturb(0, [0.1, 0, 0]);
          world.step(1 / 60);
        }
        for (let t = 0; t < 10; t += 2) trees[t]!.dispose();
      }
      for (const world of worlds) world.dispose();
    };
    const start = p.heapBytes();
    round();  // warm-up: the id tables grow to their size once
    const base = p.heapBytes();
    expect(base - start).toBeLessThan(16 * 1024 + 16 * 16384);  // the tables: 16 bytes a slot
    round();
    expect(p.heapBytes()).toBe(base);
    round();
    expect(p.heapBytes()).toBe(base);
  });

  it('keeps every view right when memory grows between writing the inputs and the step', async () => {
    const p = await loadPendula();
    const world = p.createWorld();
    const twin = p.createWorld();
    const def = chain(40, 0.7);
    const tree = world.addTree(def);
    const other = twin.addTree(def);
    const cloth = world.addCloth({ columns: 4, rows: 5, perSide: 1 });
    const sway = (q: Float32Array, f: number): void => {
      for (let j = 0; j < 40; j++) {
        const a = 0.2 * Math.sin(0.1 * f + j);
        q[4 * j] = Math.sin(a / 2); q[4 * j + 1] = 0; q[4 * j + 2] = 0; q[4 * j + 3] = Math.cos(a / 2);
      }
    };
    tree.perturb(30, [0.1, 0, 0.05]);
    other.perturb(30, [0.1, 0, 0.05]);
    for (let f = 0; f < 10; f++) {
      sway(tree.localRotations, f); sway(other.localRotations, f);
      world.step(1 / 60); twin.step(1 / 60);
    }
    const buffer = p.memory.buffer;
    const local = tree.localRotations, out = tree.outputRotations, vertices = cloth.vertices;
    sway(local, 10);  // written before the growth
    sway(other.localRotations, 10);
    const big = p.createWorld();
    const hog: Tree[] = [];
    while (p.memory.buffer === buffer) hog.push(big.addTree(chain(20000)));
    expect(hog.length).toBeGreaterThan(0);
    expect(local.byteLength).toBe(0);  // the old views are detached
    expect(out.byteLength).toBe(0);
    expect(vertices.byteLength).toBe(0);
    world.step(1 / 60);
    twin.step(1 / 60);
    cloth.update();
    // New views over the grown memory, holding what was written before it grew.
    expect(tree.localRotations === local).toBe(false);
    expect(tree.localRotations.byteLength).toBe(40 * 16);
    const expectLocal = new Float32Array(160);
    sway(expectLocal, 10);
    expect(tree.localRotations).toEqual(expectLocal);
    for (const v of ['outputRotations', 'tailPositions', 'jointPositions', 'errors', 'rates', 'targetPositions'] as const) {
      expect(Buffer.from(tree[v].buffer, tree[v].byteOffset, tree[v].byteLength)
        .equals(Buffer.from(other[v].buffer, other[v].byteOffset, other[v].byteLength)), v).toBe(true);
    }
    expect(Array.from(tree.errors).some((e) => e !== 0)).toBe(true);
    expect(cloth.vertices.length).toBe(3 * cloth.vertexColumns * cloth.vertexRows);
    expect(cloth.vertices.every(Number.isFinite)).toBe(true);
    expect(hog[0]!.localRotations.length).toBe(4 * 20000);
    expect(hog[0]!.outputRotations[3]).toBe(1);
    big.dispose();
    world.dispose();
    twin.dispose();
  });

  it('disposes twice harmlessly, in any order', async () => {
    const p = await loadPendula();
    warm(p);
    const base = p.heapBytes();
    const world = p.createWorld();
    const tree = world.addTree(chain(5));
    const cloth = world.addCloth({ columns: 3, rows: 2 });
    const kept = world.addTree(chain(2));
    tree.dispose();
    tree.dispose();
    cloth.dispose();
    cloth.dispose();
    expect(tree.disposed).toBe(true);
    expect(world.treeCount).toBe(1);
    world.dispose();
    world.dispose();
    kept.dispose();  // after its world: nothing left to free
    tree.dispose();
    expect(kept.disposed).toBe(true);
    expect(p.heapBytes()).toBe(base);
    expect(thrown(() => world.step(1 / 60)).code).toBe('DISPOSED');
    expect(thrown(() => kept.localRotations).code).toBe('DISPOSED');
  });

  it('[Symbol.dispose] disposes, where the runtime has it', async () => {
    const dispose = (Symbol as { dispose?: symbol }).dispose;
    if (typeof dispose !== 'symbol') return;  // `using` itself needs a newer TypeScript target
    const p = await loadPendula();
    warm(p);
    const base = p.heapBytes();
    const world = p.createWorld();
    const tree = world.addTree(chain(3));
    (tree as unknown as Record<symbol, () => void>)[dispose]!();
    expect(tree.disposed).toBe(true);
    (tree as unknown as Record<symbol, () => void>)[dispose]!();
    (world as unknown as Record<symbol, () => void>)[dispose]!();
    expect(world.disposed).toBe(true);
    expect(p.heapBytes()).toBe(base);
  });
});

describe('the stale-view guard (loadPendula({ debug: true }))', () => {
  // Issue 16, point 13: a view kept after dispose() silently wrote into the next tree that reused
  // its memory. With the guard, the freed memory is poisoned (NaN) and held back from reuse.
  const state = (t: Tree): number[] =>
    [t.localRotations, t.outputRotations, t.tailPositions, t.errors, t.rates].flatMap((v) => Array.from(v));

  it('a kept view reads NaN, never aliases a newer tree, and writing it throws STALE_VIEW at the next step', async () => {
    for (const debug of [false, true]) {
      const p = await loadPendula({ debug });
      const world = p.createWorld({ sleep: false }), twin = p.createWorld({ sleep: false });
      const old = world.addTree(chain(6));
      const stale = old.localRotations, staleOut = old.tailPositions;
      old.dispose();
      const fresh = world.addTree(chain(6)), other = twin.addTree(chain(6));
      fresh.perturb(5, [0.1, 0, 0]);
      other.perturb(5, [0.1, 0, 0]);
      const overlaps = (a: Float32Array, b: Float32Array): boolean =>
        a.byteOffset < b.byteOffset + b.byteLength && b.byteOffset < a.byteOffset + a.byteLength;
      const views = [fresh.localRotations, fresh.outputRotations, fresh.tailPositions, fresh.jointPositions, fresh.errors, fresh.rates];
      if (!debug) {
        // The hazard: without the guard the allocator hands the freed arrays to the next tree.
        expect(views.some((v) => overlaps(v, stale) || overlaps(v, staleOut))).toBe(true);
        world.dispose();
        twin.dispose();
        continue;
      }
      expect(views.some((v) => overlaps(v, stale) || overlaps(v, staleOut))).toBe(false);
      expect(Array.from(stale).every(Number.isNaN)).toBe(true);
      expect(Array.from(staleOut).every(Number.isNaN)).toBe(true);
      world.step(1 / 60);
      twin.step(1 / 60);
      stale[1] = 0.5;  // a write through the kept view
      const before = state(fresh);
      const e = thrown(() => world.step(1 / 60));
      expect(e).toBeInstanceOf(PendulaError);
      expect(e.code).toBe('STALE_VIEW');
      expect(e.message).toBe('a view kept after dispose() was written (1 freed block of memory changed): typed arrays of a tree or cloth die with it; read them again from a live object (nothing was stepped)');
      expect(state(fresh)).toEqual(before);  // nothing was stepped
      world.step(1 / 60);  // reported once
      twin.step(1 / 60);
      expect(state(fresh)).toEqual(state(other));  // the kept view never reached the new tree
      world.dispose();
      twin.dispose();
    }
  });

  it('refuses a debug option that is not a boolean', async () => {
    await expect(loadPendula({ debug: 'yes' as never })).rejects.toMatchObject({ code: 'INVALID_ARGUMENT', field: 'debug' });
  });
});

describe('limits', () => {
  it('65,535 live worlds per instance: the next one is LIMIT_REACHED, naming the limit', async () => {
    // Issue 16: it was OUT_OF_MEMORY, "the WebAssembly heap could not grow", at 74 MB of heap.
    const p = await loadPendula();
    const worlds: World[] = [];
    let error: unknown;
    try {
      for (;;) worlds.push(p.createWorld());
    } catch (e) {
      error = e;
    }
    expect(worlds.length).toBe(65535);
    expect((error as PendulaError).code).toBe('LIMIT_REACHED');
    expect((error as PendulaError).message).toBe('at most 65535 worlds can be alive at once in one instance (their ids hold a 16-bit index): dispose some, or load another instance (nothing was changed)');
    worlds.pop()!.dispose();
    worlds.push(p.createWorld());  // room again
    for (const w of worlds) w.dispose();
  }, 60_000);
});

describe('traps', () => {
  const aborted = /^the Pendula core trapped \(RuntimeError: memory access out of bounds in pdl_DefaultWorldDef\) and this instance is dead; load a new instance with loadPendula\(\)$/;

  it('a trap marks the instance dead: every later call throws ABORTED', async () => {
    const p: Pendula = await loadPendula();
    const world = p.createWorld();
    const tree = world.addTree(chain(3));
    world.step(1 / 60);
    // A write far outside the memory: the core traps (a RuntimeError inside the export).
    const exports = (world as unknown as { heap: { exports: { pdl_DefaultWorldDef(ptr: number): void } } }).heap.exports;
    const first = thrown(() => exports.pdl_DefaultWorldDef(-16));
    expect(first.code).toBe('ABORTED');
    expect(first.message).toMatch(aborted);
    expect((first as { cause?: unknown }).cause).toBeInstanceOf(WebAssembly.RuntimeError);
    for (const call of [
      () => world.step(1 / 60),
      () => p.createWorld(),
      () => world.addTree(chain(1)),
      () => tree.perturb(0, [0.1, 0, 0]),
      () => tree.localRotations,
      () => world.snapshot(),
      () => p.heapBytes(),
      () => p.gains(0.5, 0.5),
      () => exports.pdl_DefaultWorldDef(0),
    ]) {
      const e = thrown(call);
      expect(e.code).toBe('ABORTED');
      expect(e.message).toMatch(aborted);
    }
    tree.dispose();  // disposing a dead instance's objects is harmless
    world.dispose();
    // A new instance works.
    const q = await loadPendula();
    const w = q.createWorld();
    w.addTree(chain(2)).perturb(1, [0.1, 0, 0]);
    w.step(1 / 60);
    w.dispose();
  });

  it("an exception from the caller's own code (a RangeError from valueOf) is not a trap", async () => {
    // Issue 16: any RangeError was taken for a core trap (a stack overflow is one), so this marked
    // the instance dead and every later call threw ABORTED.
    const p = await loadPendula();
    const world = p.createWorld();
    const tree = world.addTree(chain(3));
    const hostile = { valueOf(): number { throw new RangeError('from user code'); } };
    // The public API refuses a non-number first; a value reaching an export's guard (any path that
    // would not check) throws its own RangeError there, before the core runs.
    expect(thrown(() => world.step(hostile as unknown as number)).code).toBe('INVALID_ARGUMENT');
    const exports = (world as unknown as { heap: { exports: { pdl_World_Step(id: number, dt: number): number } } }).heap.exports;
    const id = (world as unknown as { id: number }).id;
    expect(() => exports.pdl_World_Step(id, hostile as unknown as number)).toThrow(RangeError);
    expect(() => exports.pdl_World_Step(id, hostile as unknown as number)).toThrow(/^from user code$/);
    world.step(1 / 60);  // alive
    tree.perturb(2, [0.1, 0, 0]);
    world.step(1 / 60);
    expect(tree.settleTime()).toBeGreaterThan(0);
    expect(() => p.createWorld()).not.toThrow();
  });

  it('a trap inside world.step is caught the same way', async () => {
    const p = await loadPendula();
    const world = p.createWorld();
    const tree = world.addTree(chain(3));
    // Corrupt the core's memory as a bug would: the tree's pointer to its animation inputs (found
    // by value: the address of the localRotations view) now points outside memory.
    const address = tree.localRotations.byteOffset;
    const u32 = new Uint32Array(p.memory.buffer);
    let patched = 0;
    for (let i = 0; i < u32.length; i++) if (u32[i] === address) { u32[i] = 0xfffffff0; patched++; }
    expect(patched).toBeGreaterThan(0);
    const e = thrown(() => world.step(1 / 60));
    expect(e.code).toBe('ABORTED');
    expect(e.message).toMatch(/^the Pendula core trapped \(RuntimeError: memory access out of bounds in pdl_World_Step\) and this instance is dead; load a new instance with loadPendula\(\)$/);
    expect(thrown(() => p.createWorld()).code).toBe('ABORTED');
    expect(thrown(() => world.step(1 / 60)).message).toMatch(/in pdl_World_Step\) and this instance is dead/);
  });
});
