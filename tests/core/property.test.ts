// Property-based tests (fast-check): random trees, parameters, pushes and time steps, both
// integrators. Whatever the input, no NaN or Inf reaches an output, every error stays within its
// maxAngle, and once the pushes stop every joint settles; the same with random colliders.
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import type { JointDef } from '@pendula/core';
import { pendula } from './helpers.js';

const finite = (v: ArrayLike<number>): boolean => { for (let i = 0; i < v.length; i++) if (!Number.isFinite(v[i]!)) return false; return true; };

const vec = (scale: number) => fc.tuple(fc.double({ min: -scale, max: scale, noNaN: true }), fc.double({ min: -scale, max: scale, noNaN: true }), fc.double({ min: -scale, max: scale, noNaN: true }));

/** A random tree of 1 to 200 joints: each joint's parent is any earlier joint (or -1). */
const tree = fc.integer({ min: 1, max: 200 }).chain((n) => fc.tuple(
  fc.array(fc.double({ min: 0, max: 1, noNaN: true }), { minLength: n, maxLength: n }),  // parent picks
  fc.array(vec(0.5), { minLength: n, maxLength: n }),                                     // tails
  fc.array(fc.record({
    settlingTime: fc.double({ min: 0.05, max: 3, noNaN: true }),
    dampingRatio: fc.double({ min: 0.05, max: 3, noNaN: true }),
    inertia: fc.double({ min: 0, max: 1, noNaN: true }),
    maxAngle: fc.double({ min: 0, max: Math.PI - 0.01, noNaN: true }),
    targetSpace: fc.constantFrom('world' as const, 'parent' as const),
    kinematic: fc.boolean(),
  }), { minLength: n, maxLength: n }),
).map(([picks, tails, params]): JointDef[] => picks.map((u, i) => {
  const t = tails[i]!;
  const len = Math.hypot(...t);
  return {
    parent: i === 0 ? -1 : Math.min(i - 1, Math.floor(u * i)) - (u > 0.97 ? i : 0) < -1 ? -1 : Math.min(i - 1, Math.floor(u * i)),
    offset: i === 0 ? [0, 0, 0] : tails[Math.max(0, Math.floor(u * i))]!,
    tail: len > 1e-3 ? t : [0, -0.2, 0],
    ...params[i]!,
  };
})));

const pushes = fc.array(fc.record({
  joint: fc.nat(), d: vec(1.5), duration: fc.constantFrom(0, 0, 0.1), twist: fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
}), { maxLength: 6 });
const steps = fc.array(fc.double({ min: 1e-4, max: 1, noNaN: true }), { minLength: 1, maxLength: 12 });

describe('properties', () => {
  for (const integrator of ['exact', 'verlet'] as const) {
    it(`${integrator}: outputs finite, errors within maxAngle, and it settles once pushes stop`, async () => {
      const p = await pendula();
      fc.assert(fc.property(tree, pushes, steps, (joints, hits, dts) => {
        const world = p.createWorld({ integrator, sleep: true });
        try {
          const t = world.addTree({ joints, rootPosition: [1, 2, 3] });
          const maxAngle = joints.map((j) => j.maxAngle!);
          const check = (): void => {
            for (const v of [t.outputRotations, t.tailPositions, t.jointPositions, t.errors, t.rates, t.targetPositions, t.twists, t.contacts]) {
              if (!finite(v)) throw new Error('a non-finite output');
            }
            const e = t.errors;
            for (let j = 0; j < t.jointCount; j++) {
              if (Math.hypot(e[2 * j]!, e[2 * j + 1]!) > maxAngle[j]! + 1e-6) throw new Error(`joint ${j} beyond maxAngle`);
            }
          };
          for (const [k, dt] of dts.entries()) {
            const h = hits[k];
            if (h) t.perturb(h.joint % t.jointCount, h.d, { duration: h.duration, twist: h.twist });
            world.step(dt);
            check();
          }
          // Pushes stop: every joint settles (a tree asleep is settled) within a generous bound
          // (chains re-excite each other; the slowest joint sets the pace).
          const slowest = Math.max(...joints.map((j) => j.settlingTime! * Math.max(1, j.dampingRatio!)));
          let settled = false;
          for (let s = 0; s < 600 && !settled; s++) {
            world.step(Math.max(0.05, slowest / 20));
            check();
            settled = t.sleeping || t.isSettled();
          }
          expect(settled).toBe(true);
        } finally {
          world.dispose();
        }
      }), { numRuns: 60, seed: 20261213 });
    }, 120_000);
  }

  // Issue 13: colliders of every shape, static and moving (some fast: metres in one step), against
  // random trees with random collision radii and masks: outputs stay finite and within maxAngle.
  // (Where the penetration is measured: the Collide suite and tests/three/colliders.test.ts.)
  it('colliders: outputs finite and within maxAngle whatever the shapes, motions, radii and masks', async () => {
    const p = await pendula();
    const collider = fc.record({
      shape: fc.constantFrom('sphere' as const, 'capsule' as const, 'plane' as const, 'insideSphere' as const, 'insideCapsule' as const),
      radius: fc.double({ min: 0.02, max: 0.6, noNaN: true }),
      halfLength: fc.double({ min: 0, max: 0.5, noNaN: true }),
      position: vec(1.5),
      rotation: vec(1).map(([x, y, z]) => { const n = Math.hypot(x, y, z, 1); return [x / n, y / n, z / n, 1 / n]; }),
      group: fc.integer({ min: 0, max: 3 }),
      moveTo: vec(2),
    });
    const collision = fc.array(fc.record({ radius: fc.double({ min: 0, max: 0.05, noNaN: true }), mask: fc.integer({ min: -1, max: 15 }) }), { minLength: 200, maxLength: 200 });
    fc.assert(fc.property(tree, fc.array(collider, { minLength: 1, maxLength: 4 }), collision, pushes, steps, (joints, colliders, radii, hits, dts) => {
      const world = p.createWorld({ sleep: true });
      try {
        const t = world.addTree({
          joints: joints.map((j, i) => ({ ...j, collisionRadius: radii[i]!.radius, collisionMask: radii[i]!.mask })),
          rootPosition: [0, 1, 0],
        });
        const made = colliders.map((c) => world.addCollider({
          shape: c.shape, radius: c.radius, halfLength: c.halfLength, position: c.position, rotation: c.rotation, group: c.group,
        }));
        const check = (): void => {
          for (const v of [t.outputRotations, t.tailPositions, t.jointPositions, t.errors, t.rates, t.twists, t.contacts]) {
            if (!finite(v)) throw new Error('a non-finite output');
          }
          const e = t.errors;
          for (let j = 0; j < t.jointCount; j++) {
            if (Math.hypot(e[2 * j]!, e[2 * j + 1]!) > joints[j]!.maxAngle! + 1e-4) throw new Error(`joint ${j} beyond maxAngle`);
          }
        };
        for (const [k, dt] of dts.entries()) {
          const h = hits[k];
          if (h) t.perturb(h.joint % t.jointCount, h.d, { duration: h.duration });
          // Half the colliders fly to a new place over the steps (some fast: 4 m in one step).
          made.forEach((m, i) => {
            const c = colliders[i]!;
            if (i % 2 === 1) m.setTransform(c.position.map((x, a) => x + (c.moveTo[a]! * (k + 1)) / dts.length), c.rotation);
          });
          world.step(dt);
          check();
        }
        for (let s = 0; s < 40; s++) { world.step(1 / 30); check(); }
        // The forecast from where the colliders hold it: a time, or Infinity while it still moves.
        const settle = t.settleTime();
        if (!(settle >= 0)) throw new Error(`settleTime() ${settle}`);
      } finally {
        world.dispose();
      }
    }), { numRuns: 60, seed: 20261220 });
  }, 120_000);
});
