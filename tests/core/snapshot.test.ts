// Snapshot and restore: stepping after world.restore() is bit for bit what stepping the original
// gives, into the same world, another world built the same way or another instance; every bad
// buffer throws a PendulaError naming its problem and leaves the world as it was.
import { describe, expect, it } from 'vitest';
import { loadPendula, PendulaError, type JointDef, type Pendula, type Tree, type World, type WorldOptions } from '@pendula/core';
import type { Cloth } from '@pendula/core';
import { skeleton54 } from '../scenes/skeleton.mjs';
import { pendula, thrown } from './helpers.js';

const same = (a: Uint8Array, b: Uint8Array): boolean => Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(b);

/** The 54-joint skeleton of tests/scenes (as wasm/tests/snapshot_test.cc), with inertia. */
const skeleton = (bend = 0): JointDef[] => skeleton54({ inertia: true, bend });

interface Scene {
  world: World;
  body: Tree;
  rope: Tree;
  cloth: Cloth;
  trees: Tree[];
}

/** A mixed world: the skeleton (animated every frame), a rope with inertia, a small cloth. */
function build(p: Pendula, options: WorldOptions = {}, windy = false, ropeJoints = 8, bend = 0): Scene {
  const world = p.createWorld(options);
  const body = world.addTree({ joints: skeleton(bend), rootPosition: [0, 1, 0] });
  const rope = world.addTree({
    joints: Array.from({ length: ropeJoints }, (_, i) => ({
      parent: i - 1, offset: [0, i ? -0.15 : 0, 0] as [number, number, number], tail: [0, -0.15, 0] as [number, number, number],
      settlingTime: 0.6 + 0.05 * i, dampingRatio: 0.3, inertia: 1,
    })),
    rootPosition: [2, 2, 0], iterations: 3, aggregate: 'average',
  });
  const cloth = world.addCloth({ columns: 5, rows: 6, perSide: 1, position: [-2, 0, 0] });
  if (windy) world.setWind({ direction: [1, 0, 0.4], strength: 2, gustiness: 0.6, gustFrequency: 0.7, seed: 7 });
  return { world, body, rope, cloth, trees: [body, rope, ...cloth.trees] };
}

const IDENTITY = [0, 0, 0, 1] as const;
const anchor = [0, 0, 0];
const push = [0, 0, 0];

/** Frame f's inputs: the skeleton's sway, the rope's anchor, pushes every 31 frames (98 is under way at 100). */
function drive(s: Scene, f: number): void {
  const q = s.body.localRotations;
  for (let j = 0; j < s.body.jointCount; j++) {
    const a = 0.15 * Math.sin(0.07 * f + 0.3 * j);
    const ax = [Math.sin(0.5 * j), Math.cos(0.5 * j), 0.3];
    const len = Math.hypot(ax[0]!, ax[1]!, ax[2]!);
    for (let c = 0; c < 3; c++) q[4 * j + c] = (ax[c]! / len) * Math.sin(a / 2);
    q[4 * j + 3] = Math.cos(a / 2);
  }
  anchor[0] = 2 + 0.3 * Math.sin(0.05 * f); anchor[1] = 2; anchor[2] = 0;
  s.rope.setRootTransform(anchor, IDENTITY);
  if (f % 31 === 5) {
    push[0] = 0.05 * Math.cos(f); push[1] = 0.02; push[2] = 0.04 * Math.sin(f);
    s.body.perturb((f * 7) % s.body.jointCount, push, { duration: f % 2 ? 0 : 0.25 });
    s.rope.perturb(f % s.rope.jointCount, push, { duration: 0.1 });
    s.cloth.trees[f % 5]!.perturb(f % 6, push, { duration: 0.05 });
  }
}

/** FNV-1a (32 bits) over every output of every tree and the cloth's vertices, frame after frame. */
function run(s: Scene, from: number, frames: number, dt: number): string {
  let h = 0x811c9dc5;
  const add = (v: Float32Array): void => {
    const b = new Uint8Array(v.buffer, v.byteOffset, v.byteLength);
    for (let i = 0; i < b.length; i++) h = Math.imul(h ^ b[i]!, 16777619) >>> 0;
  };
  for (let f = from; f < from + frames; f++) {
    drive(s, f);
    s.world.step(dt);
    s.cloth.update();
    for (const t of s.trees) {
      add(t.outputRotations); add(t.tailPositions); add(t.jointPositions); add(t.errors); add(t.rates); add(t.targetPositions);
    }
    add(s.cloth.vertices);
  }
  return h.toString(16).padStart(8, '0');
}

describe('snapshot and restore', () => {
  const cases: [string, WorldOptions, boolean, number][] = [
    ['exact', {}, false, 1 / 60],
    ['exact in wind', {}, true, 1 / 24],
    ['verlet', { integrator: 'verlet' }, false, 1 / 60],
    ['verlet in wind', { integrator: 'verlet', settling: 'paper' }, true, 1 / 45],
  ];
  for (const [name, options, windy, dt] of cases) {
    it(`steps on bit for bit after a restore (${name}): same world, a fresh world, another instance`, async () => {
      const p = await pendula();
      const a = build(p, options, windy);
      run(a, 0, 100, dt);
      drive(a, 100);  // mid-frame: new animation and root in, not stepped (frame 100 pushes nothing)
      const snap = a.world.snapshot();
      const expected = run(a, 100, 200, dt);

      const views = a.trees.map((t) => t.outputRotations);
      a.world.restore(snap);
      expect(a.trees.map((t) => t.outputRotations)).toEqual(views);  // the same views, still valid
      expect(same(a.world.snapshot(), snap)).toBe(true);
      expect(run(a, 100, 200, dt)).toBe(expected);
      expect(run(a, 100, 200, dt)).not.toBe(expected);  // from frame 300's state: the state matters

      const b = build(p, options, windy);  // other tree ids, stepped differently meanwhile
      run(b, 0, 13, 1 / 30);
      b.world.restore(snap);
      expect(run(b, 100, 200, dt)).toBe(expected);

      const q = await loadPendula();  // another instance: the bytes travel
      const c = build(q, options, windy);
      c.world.restore(snap.slice().buffer);
      expect(run(c, 100, 200, dt)).toBe(expected);
      for (const s of [a, b, c]) s.world.dispose();
    });
  }

  it('is a copy, of the documented size', async () => {
    const p = await pendula();
    const world = p.createWorld();
    expect(world.snapshot().byteLength).toBe(152);  // an empty world: the header
    const body = world.addTree({ joints: skeleton() });
    expect(body.jointCount).toBe(54);
    const snap = world.snapshot();
    expect(snap.byteLength).toBe(152 + 16 + 192 + 54 * 428);  // 23,472 bytes
    expect(snap.buffer).not.toBe(p.memory.buffer);
    expect(String.fromCharCode(...snap.subarray(0, 4))).toBe('PDLS');
    const cloth = p.createWorld();
    cloth.addCloth();
    expect(cloth.snapshot().byteLength).toBe(152 + 16 * (16 + 192) + 1520 * 428);  // 654,040 bytes
    snap.fill(0);  // changing the copy changes nothing
    world.step(1 / 60);
    world.dispose();
    cloth.dispose();
  });

  it('refuses bad bytes with a message naming the problem, and changes nothing', async () => {
    const p = await pendula();
    const a = build(p, {}, true);
    run(a, 0, 50, 1 / 60);
    const good = a.world.snapshot();
    run(a, 50, 10, 1 / 60);
    const now = a.world.snapshot();
    const refused = (bytes: unknown, message: RegExp, world = a.world): PendulaError => {
      const before = world.snapshot();
      const heap = p.heapBytes();
      const e = thrown(() => world.restore(bytes as Uint8Array));
      expect(e.code, e.message).toBe('INVALID_ARGUMENT');
      expect(e.message).toMatch(message);
      expect(same(world.snapshot(), before)).toBe(true);
      expect(p.heapBytes()).toBe(heap);
      return e;
    };
    refused(good.subarray(0, good.length - 1), new RegExp(`^the snapshot is truncated: it has ${good.length - 1} bytes, but needs ${good.length}$`));
    refused(good.subarray(0, 100), /^the snapshot is truncated: it has 100 bytes, but needs 152$/);
    refused(new Uint8Array(0), /^the snapshot is truncated: it has 0 bytes, but needs 152$/);
    const bad = (at: number, xor: number): Uint8Array => { const b = good.slice(); b[at]! ^= xor; return b; };
    refused(bad(0, 1), /^these bytes are not a Pendula snapshot \(they do not start with 'PDLS'\)/);
    const version = new DataView(good.buffer).getUint32(4, true);
    refused(bad(4, 3), new RegExp(`^the snapshot was made by a Pendula core of ABI version ${version ^ 3}, but this one has version ${version}: snapshots do not cross versions$`));
    for (const at of [20, 40, 200, good.length >> 1, good.length - 1]) {
      refused(bad(at, 0x40), /^the snapshot is corrupted: its checksum does not match its contents$/);
    }
    refused('PDLS', /^snapshot must be the Uint8Array of world\.snapshot\(\), got 'PDLS'$/);
    expect(same(a.world.snapshot(), now)).toBe(true);

    // Other structures.
    const more = build(p);
    more.world.addTree({ joints: [{ parent: -1, tail: [0, -1, 0] }] });
    refused(good, /^the snapshot holds 7 trees, but this world has 8: restore needs the same world structure/, more.world);
    const shorter = build(p, {}, false, 7);
    refused(good, /^the snapshot's tree 1 has 8 joints, but this world's tree 1 has 7: restore needs the same world structure/, shorter.world);
    const bent = build(p, {}, false, 8, 0.01);
    refused(good, /^the snapshot's tree 0 has other joints \(parents, offsets or tails\) than this world's tree 0/, bent.world);
    const verlet = build(p, { integrator: 'verlet' });
    refused(good, /^the snapshot was taken of a world with other options \(integrator, settling, tolerance, maxStep, iterations, aggregate or sleep\)/, verlet.world);
    // The same world, with its last tree disposed and an identical one added: another tree.
    const single = p.createWorld();
    const one = { joints: [{ parent: -1, tail: [0, -0.5, 0] as [number, number, number] }] };
    const first = single.addTree(one);
    const old = single.snapshot();
    first.dispose();
    single.addTree(one);
    refused(old, /^the snapshot's tree 0 \(id \d+\) is no longer this world's tree 0 \(id \d+\): a tree was disposed and another added since the snapshot/, single);
    const twin = p.createWorld();
    twin.addTree(one);
    twin.restore(old);  // another world of that structure takes it, in creation order

    a.world.restore(good);  // and the good bytes still restore
    for (const w of [a.world, more.world, shorter.world, bent.world, verlet.world, single, twin]) w.dispose();
  });

  it('restores a sleeping world, whose outputs do not move until something does', async () => {
    const p = await pendula();
    const make = (): [World, Tree] => {
      const w = p.createWorld();
      return [w, w.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.3, dampingRatio: 0.7 }] })];
    };
    const [w1, t1] = make();
    const [w2, t2] = make();
    t1.perturb(0, [0.1, 0, 0]);
    while (!t1.sleeping) w1.step(1 / 60);
    t1.localRotations.set([0, 0, Math.sin(0.2), Math.cos(0.2)]);
    w1.step(1 / 60);  // asleep: the output follows the animation
    w2.restore(w1.snapshot());
    expect(t2.sleeping).toBe(true);
    expect(t2.outputRotations).toEqual(t1.outputRotations);
    expect(t2.localRotations).toEqual(t1.localRotations);
    w1.step(1 / 60);
    w2.step(1 / 60);
    expect(t2.tailPositions).toEqual(t1.tailPositions);
    w1.dispose();
    w2.dispose();
  });
});
