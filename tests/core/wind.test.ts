// Wind: a world acceleration field on mass points, a forcing term in the exact integrator.
import { describe, expect, it } from 'vitest';
import { PendulaError, type JointDef } from '@pendula/core';
import { pendula } from './helpers.js';

const rope = (n = 8, seg = 0.15, extra: Partial<JointDef> = {}): JointDef[] =>
  Array.from({ length: n }, (_, i) => ({ parent: i - 1, offset: [0, i ? -seg : 0, 0], tail: [0, -seg, 0], dampingRatio: 0.4, settlingTime: 0.8, ...extra }));

describe('wind', () => {
  it('blows a hanging rope downwind; a single pendulum settles at its exact steady angle', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const single = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.5, dampingRatio: 0.7 }] });
    const chain = world.addTree({ joints: rope(), rootPosition: [2, 0, 0] });
    world.setWind({ direction: [1, 0, 0], strength: 2, gustiness: 0 });
    for (let f = 0; f < 600; f++) world.step(1 / 60);
    // Steady state of e'' + 2 zeta w0 e' + w0^2 e = a / L: e* = a / (L w0^2).
    const w0 = p.gains(0.5, 0.7).w0;
    expect(single.errors[0]).toBeCloseTo(2 / (0.5 * w0 * w0), 5);
    expect(single.tailPositions[0]).toBeGreaterThan(0.01);
    expect(chain.tailPositions[3 * 7]! - 2).toBeGreaterThan(0.05);  // the rope's tip is downwind
    expect(single.sleeping).toBe(false);
    expect(Array.from(world.windAcceleration())).toEqual([2, 0, 0]);
    world.dispose();
  });

  // A single pendulum in wind is exact at any step. A rope couples its joints by father pursuit
  // over each substep, which converges at second order: at maxStep 1/30 this rope's tip differs
  // by 12 mm between 30 and 144 Hz, at 1/120 by 0.6 mm (README, "Wind").
  it('is frame-rate independent: the same rope tip at t = 2 s at 30 and 144 Hz, gusts on, within 1 mm', async () => {
    const p = await pendula();
    const tipAt2s = (hz: number): number[] => {
      const world = p.createWorld({ maxStep: 1 / 120 });
      const tree = world.addTree({ joints: rope(10, 0.12) });
      world.setWind({ direction: [1, 0, 0.5], strength: 3, gustiness: 0.8, gustFrequency: 0.7, seed: 42 });
      for (let f = 0; f < 2 * hz; f++) world.step(1 / hz);
      const tip = Array.from(tree.tailPositions.subarray(27, 30));
      world.dispose();
      return tip;
    };
    const a = tipAt2s(30), b = tipAt2s(144);
    expect(Math.hypot(a[0]! , a[2]!)).toBeGreaterThan(0.05);  // it did blow
    expect(Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!)).toBeLessThan(1e-3);
  });

  it('gusts travel downwind and vary across it: a cloth flutters chain by chain instead of moving as a plate', async () => {
    // Issue 18, point 4: the gusts were one function of time, so every chain of a sheet took the
    // same push at the same instant and the sheet moved like a rigid plate.
    const p = await pendula();
    const world = p.createWorld();
    const cloth = world.addCloth({ position: [0, 2, 0] });
    world.setWind({ direction: [0.3, 0, -1], strength: 2, gustiness: 0.8, gustFrequency: 0.5, seed: 7 });
    const first = cloth.trees[0]!, last = cloth.trees[cloth.trees.length - 1]!, bottom = 19;
    let spread = 0, mean = 0;
    for (let f = 0; f < 600; f++) {
      world.step(1 / 60);
      if (f < 120) continue;
      const a = first.errors[2 * bottom]!, b = last.errors[2 * bottom]!;
      spread = Math.max(spread, Math.abs(a - b));
      mean = Math.max(mean, Math.abs(a), Math.abs(b));
    }
    console.log(`cloth in gusty wind: the edge chains' bottom errors differ by up to ${spread.toFixed(3)} rad (largest ${mean.toFixed(3)})`);
    expect(mean).toBeGreaterThan(0.05);
    expect(spread).toBeGreaterThan(0.2 * mean);
    // A steady wind (no gusts) is still the same everywhere.
    const calm = p.createWorld();
    const c2 = calm.addCloth({ position: [0, 2, 0] });
    calm.setWind({ direction: [0.3, 0, -1], strength: 2, gustiness: 0 });
    for (let f = 0; f < 120; f++) calm.step(1 / 60);
    expect(c2.trees[0]!.errors[2 * bottom]).toBe(c2.trees[c2.trees.length - 1]!.errors[2 * bottom]);
    world.dispose();
    calm.dispose();
  });

  it('a pendulum away from the origin meets its gusts the same at any frame rate', async () => {
    const p = await pendula();
    const at1s = (hz: number): number[] => {
      const world = p.createWorld();
      const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.6, dampingRatio: 0.3 }], rootPosition: [3, 1, -2] });
      world.setWind({ direction: [1, 0, 0.5], strength: 3, gustiness: 0.8, gustFrequency: 0.7, seed: 42 });
      for (let f = 0; f < hz; f++) world.step(1 / hz);
      const out = [tree.errors[0]!, tree.errors[1]!];
      world.dispose();
      return out;
    };
    const [a, b] = at1s(1000);
    expect(Math.abs(a!) + Math.abs(b!)).toBeGreaterThan(1e-3);
    for (const hz of [30, 60, 144]) {
      const [x, y] = at1s(hz);
      expect(Math.abs(x! - a!) + Math.abs(y! - b!), `${hz} Hz`).toBeLessThan(2e-3 * (Math.abs(a!) + Math.abs(b!)) + 1e-5);
    }
  });

  it('gusts come from the seed: same seed, same gusts; stopping the wind lets trees settle and sleep', async () => {
    const p = await pendula();
    const gusts = (seed: number): number[] => {
      const world = p.createWorld();
      world.setWind({ strength: 1, gustiness: 1, gustFrequency: 2, seed });
      const out: number[] = [];
      for (let f = 0; f < 120; f++) { world.step(1 / 60); out.push(world.windAcceleration()[0]!); }
      world.dispose();
      return out;
    };
    expect(gusts(7)).toEqual(gusts(7));
    expect(gusts(7)).not.toEqual(gusts(8));
    expect(Math.max(...gusts(7)) - Math.min(...gusts(7))).toBeGreaterThan(0.3);
    expect(Math.min(...gusts(7))).toBeGreaterThanOrEqual(0);
    const world = p.createWorld();
    const tree = world.addTree({ joints: rope(5), rootPosition: [0, 0, 0] });
    world.setWind({ strength: 2 });
    for (let f = 0; f < 120; f++) world.step(1 / 60);
    world.setWind(null);
    for (let f = 0; f < 600 && !tree.sleeping; f++) world.step(1 / 60);
    expect(tree.sleeping).toBe(true);
    world.dispose();
  });

  it('a joint with wind 0 ignores it; bad wind options are rejected and change nothing', async () => {
    const p = await pendula();
    const world = p.createWorld();
    const calm = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], wind: 0 }] });
    world.setWind({ strength: 5, gustiness: 0 });
    for (let f = 0; f < 60; f++) world.step(1 / 60);
    expect(calm.errors[0]).toBe(0);
    const bad = (w: unknown): PendulaError => { try { world.setWind(w as never); } catch (e) { return e as PendulaError; } throw new Error('no error'); };
    expect(bad({ strength: 1, direction: [0, 0, 0] }).message).toMatch(/^wind\.direction must be in/);
    expect(bad({ strength: -1 }).message).toBe('wind.strength must be in [0, 1000] m/s², got -1');
    expect(bad({ strength: 1, gustiness: 2 }).message).toBe('wind.gustiness must be in [0, 1], got 2');
    expect(bad({ strength: 1, gustFrequency: NaN }).message).toBe('wind.gustFrequency must be a finite number, got NaN');
    expect(bad({ strength: 1, gust: 1 }).code).toBe('INVALID_ARGUMENT');
    expect(Array.from(world.windAcceleration())).toEqual([5, 0, 0]);  // unchanged
    world.dispose();
  });
});
