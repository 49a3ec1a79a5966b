// The adapter's options (issue 16, point 6: numbers must be numbers): a wrong type, an unknown
// option or a bad callback result is a PendulaError naming the field, never a TypeError and never
// coerced, and a refused builder leaves no tree in the world.
import { describe, expect, it } from 'vitest';
import { Bone, Skeleton, Vector3 } from 'three';
import { PendulaError, type World } from '@pendula/core';
import { createCapsuleBody, createOctopus, createRope, PendulumCloth, PendulumRig, PendulumRigHelper } from '@pendula/three';
import { pendula } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

// Each of these was coerced or threw a TypeError before.
const HOSTILE: unknown[] = ['0.1', true, [0.1], { valueOf: () => 0.1 }, 1n, Symbol('s'), null, NaN, () => 1];

function refusal(call: () => unknown): PendulaError {
  try {
    call();
  } catch (e) {
    if (!(e instanceof PendulaError)) throw new Error(`expected a PendulaError, got ${String(e)}`);
    return e;
  }
  throw new Error('expected a PendulaError, nothing was thrown');
}

/** Two separate bone chains: a rig of two trees. */
function twoRoots(): Skeleton {
  const bones: Bone[] = [];
  for (const x of [0, 1]) {
    let parent: Bone | null = null;
    for (let i = 0; i < 3; i++) {
      const b = new Bone();
      b.name = `chain${x}_${i}`;
      if (parent) { b.position.y = -0.3; parent.add(b); } else b.position.x = x;
      bones.push(b);
      parent = b;
    }
  }
  for (const b of bones) if (!b.parent) b.updateMatrixWorld(true);
  return new Skeleton(bones);
}

describe('adapter options', () => {
  it('are refused with the field named when they are not of their type, and the world gets no tree', async () => {
    const p = await pendula();
    const w: World = p.createWorld();
    const { mesh } = skinnedColumn(4, 0.5);
    // [option, make, values of HOSTILE the option takes (a function, an object or a boolean)]
    const isFunction = (v: unknown) => typeof v === 'function';
    const isObject = (v: unknown) => typeof v === 'object' && v !== null && !Array.isArray(v);
    const isBoolean = (v: unknown) => typeof v === 'boolean';
    const cases: [string, (v: unknown) => unknown, ((v: unknown) => boolean)?][] = [
      ['pinShorterThan', (v) => new PendulumRig(w, mesh, { pinShorterThan: v as number })],
      ['leafTail', (v) => new PendulumRig(w, mesh, { leafTail: v as number }), isFunction],
      ['rootKinematic', (v) => new PendulumRig(w, mesh, { rootKinematic: v as boolean }), isBoolean],
      ['updateMatrices', (v) => new PendulumRig(w, mesh, { updateMatrices: v as boolean }), isBoolean],
      ['defaults', (v) => new PendulumRig(w, mesh, { defaults: v as never }), isObject],
      ['segments', (v) => createRope({ world: w, segments: v as number })],
      ['length', (v) => createRope({ world: w, length: v as number })],
      ['settlingTime', (v) => createRope({ world: w, settlingTime: v as number })],
      ['stiffenTop', (v) => createRope({ world: w, stiffenTop: v as number }), isBoolean],
      ['anchor', (v) => createRope({ world: w, anchor: v as never })],
      ['scale', (v) => createOctopus({ world: w, scale: v as number })],
      ['seed', (v) => createOctopus({ world: w, seed: v as number })],
      ['pullEvery', (v) => createOctopus({ world: w, pullEvery: v as never })],
    ];
    for (const [field, make, takes] of cases) {
      for (const v of HOSTILE) {
        if (takes?.(v)) continue;
        const e = refusal(() => make(v));
        expect([field, e.field ?? '']).toEqual([field, expect.stringMatching(new RegExp(`^${field}`))]);
        expect(w.treeCount).toBe(0);
      }
    }
    w.dispose();
  });

  it('name an unknown option and refuse options that are not objects', async () => {
    const w = (await pendula()).createWorld();
    const { mesh } = skinnedColumn(3, 0.5);
    expect(refusal(() => new PendulumRig(w, mesh, { pinShorterthan: 0.1 } as never)).message)
      .toBe("PendulumRig: options has an unknown field 'pinShorterthan' (known: defaults, bones, primaryChild, leafTail, rootKinematic, pinShorterThan, iterations, aggregate, updateMatrices, tail, include, only, inertialFrame)");
    expect(refusal(() => new PendulumRig(w, mesh, null as never)).message).toBe('PendulumRig: options must be an object of options, got null');
    expect(refusal(() => createRope(null as never)).message).toBe('createRope: options must be an object of options, got null');
    expect(refusal(() => createRope({ segments: 3 } as never)).message).toBe('createRope: world must be a World (pendula.createWorld()), got undefined');
    expect(refusal(() => createRope({ world: w, segment: 3 } as never)).field).toBe('options.segment');
    expect(refusal(() => createOctopus('big' as never)).message).toBe("createOctopus: options must be an object of options, got 'big'");
    expect(refusal(() => new PendulumCloth(w, true as never)).message).toBe('PendulumCloth: options must be an object of cloth options, got true');
    expect(refusal(() => new PendulumCloth(w, { material: 5 } as never)).message).toBe('PendulumCloth: material must be a three.js Material, got 5');
    expect(refusal(() => createRope({ world: w, segments: 2.5 })).message).toBe('createRope: segments must be an integer in [1, 4096], got 2.5');
    expect(refusal(() => createRope({ world: w, length: -1 })).code).toBe('OUT_OF_RANGE');
    const rig = new PendulumRig(w, mesh);
    expect(refusal(() => new PendulumRigHelper(rig, { hitScale: '2' } as never)).message).toBe("PendulumRigHelper: hitScale must be a number in [0, 1000000], got '2'");
    expect(refusal(() => createCapsuleBody(null as never)).message).toBe('createCapsuleBody: skeleton must be a three.js Skeleton, got null');
    expect(w.treeCount).toBe(1);
    w.dispose();
  });

  it('check what their callbacks return, and a rig refused part-way leaves no tree behind', async () => {
    const w = (await pendula()).createWorld();
    const { mesh } = skinnedColumn(3, 0.5);
    expect(refusal(() => new PendulumRig(w, mesh, { primaryChild: () => new Bone() })).message)
      .toMatch(/^PendulumRig: primaryChild must return one of the children of bone 'bone0' or undefined, got an object$/);
    expect(refusal(() => new PendulumRig(w, mesh, { leafTail: () => [0, Number.NaN, 0] })).message)
      .toMatch(/^PendulumRig: leafTail\('bone2'\)\[1\] must be a finite number, got NaN$/);
    expect(refusal(() => new PendulumRig(w, mesh, { bones: () => 5 as never })).message)
      .toMatch(/^PendulumRig: bones must give an object of joint parameters or undefined for bone 'bone0', got 5$/);
    // The second root's tree is refused by the core (a bad settling time): the first is not kept.
    const skeleton = twoRoots();
    const e = refusal(() => new PendulumRig(w, skeleton, { bones: { chain1_1: { settlingTime: -1 } } }));
    expect(e.code).toBe('OUT_OF_RANGE');
    expect(w.treeCount).toBe(0);
    expect(new PendulumRig(w, skeleton).trees).toHaveLength(2);  // the control: two trees
    // hit(): a strength or direction of the wrong type names it.
    const rig = new PendulumRig(w, mesh);
    const point = { point: new Vector3(), object: mesh } as never;
    expect(refusal(() => rig.hit(point, new Vector3(1, 0, 0), Symbol('s') as never)).message).toBe('strength must be a finite number >= 0, got Symbol(s)');
    expect(refusal(() => rig.hit(point, null as never, 0.1)).message).toBe('direction must be a Vector3, got null');
    expect(refusal(() => rig.hit(null as never, new Vector3(1, 0, 0), 0.1)).message).toBe('intersection must be a raycast Intersection (with a point), got null');
    w.dispose();
  });
});
