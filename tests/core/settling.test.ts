// Settling-time control, measured from trajectories of the real WASM core.
import { describe, expect, it } from 'vitest';
import { measuredSettling, pendula, pushAndRecord } from './helpers.js';

const ZETAS = [0.2, 0.5, 0.8, 1, 1.5];

describe('exact settling', () => {
  it.each(ZETAS)('settles at Ts within 1 ms at 2 kHz, zeta %s', async (zeta) => {
    for (const ts of [0.5, 1.3]) {
      const tr = await pushAndRecord({}, ts, zeta, 1 / 2000, 3 * ts);
      expect(Math.abs(measuredSettling(tr, 0.05) - ts)).toBeLessThan(1e-3);
    }
  });

  it.each([30, 60, 144])('is never outside the band after Ts at %s Hz', async (hz) => {
    for (const zeta of ZETAS) {
      const ts = 0.5;
      const tr = await pushAndRecord({}, ts, zeta, 1 / hz, 4 * ts);
      let worstAfter = 0, peakBefore = 0;
      tr.angle.forEach((a, k) => {
        if ((k + 1) * tr.dt > ts) worstAfter = Math.max(worstAfter, a);
        else peakBefore = Math.max(peakBefore, a);
      });
      expect(worstAfter, `zeta ${zeta}`).toBeLessThanOrEqual(0.05 * tr.e0 * (1 + 1e-5));
      expect(peakBefore, `zeta ${zeta}`).toBeGreaterThan(0.05 * tr.e0);
    }
  });

  it('uses the same state at t = 1 s whatever the frame rate', async () => {
    const p = await pendula();
    for (const zeta of [0.3, 1, 2]) {
      const at1s = (hz: number): [number, number] => {
        const world = p.createWorld({ maxDelta: 1 });  // 7 Hz frames are 0.14 s: over the default 0.1
        const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], settlingTime: 0.8, dampingRatio: zeta }] });
        tree.perturb(0, [0.2, 0, 0.1]);
        for (let k = 0; k < hz; k++) world.step(1 / hz);
        const out: [number, number] = [tree.errors[0]!, tree.rates[0]!];
        world.dispose();
        return out;
      };
      const [e, v] = at1s(1000);
      expect(Math.abs(e)).toBeGreaterThan(1e-4);  // still moving: the comparison means something
      for (const hz of [7, 30, 60, 144]) {
        const [e2, v2] = at1s(hz);
        expect(Math.abs(e2 - e), `${hz} Hz zeta ${zeta}`).toBeLessThan(2e-6);
        expect(Math.abs(v2 - v), `${hz} Hz zeta ${zeta}`).toBeLessThan(2e-5);
      }
    }
  });
});

describe('paper settling', () => {
  it('has the gains of the paper: zeta w0 = -ln(tol) / Ts, k = w0^2, c = 2 zeta w0', async () => {
    const p = await pendula();
    for (const [ts, zeta, tol] of [[0.5, 0.2, 0.05], [1.2, 1, 0.05], [0.3, 1.5, 0.02]] as const) {
      const g = p.gains(ts, zeta, { settling: 'paper', tolerance: tol });
      const w0 = -Math.log(tol) / (zeta * ts);
      expect(g.w0).toBeCloseTo(w0, 12);
      expect(g.k).toBeCloseTo(w0 * w0, 10);
      expect(g.c).toBeCloseTo(2 * zeta * w0, 12);
    }
  });

  it('settles 58% late at zeta = 1 and 32% early at zeta = 0.7 (why exact is the default)', async () => {
    const late = await pushAndRecord({ settling: 'paper' }, 0.5, 1, 1 / 2000, 2);
    expect(measuredSettling(late, 0.05) / 0.5).toBeCloseTo(1.58, 2);
    const early = await pushAndRecord({ settling: 'paper' }, 0.5, 0.7, 1 / 2000, 2);
    expect(measuredSettling(early, 0.05) / 0.5).toBeCloseTo(0.68, 2);
  });

  it('exact gains put the unit settling time T1 in w0 = T1 / Ts', async () => {
    const p = await pendula();
    const g = p.gains(0.5, 1);
    expect(g.unitSettlingTime).toBeCloseTo(4.74386, 5);  // (1 + t) e^-t = 0.05
    expect(g.w0).toBeCloseTo(g.unitSettlingTime / 0.5, 12);
  });
});

describe('verlet', () => {
  it('is an approximation that stays finite and settles', async () => {
    const fine = await pushAndRecord({}, 0.5, 0.3, 1 / 3000, 1);
    const exact = await pushAndRecord({}, 0.5, 0.3, 1 / 30, 1);
    const verlet = await pushAndRecord({ integrator: 'verlet' }, 0.5, 0.3, 1 / 30, 1);
    const ref = fine.angle[1499]!;
    expect(Math.abs(exact.angle[14]! - ref)).toBeLessThan(1e-5);
    expect(Math.abs(verlet.angle[14]! - ref)).toBeGreaterThan(10 * Math.abs(exact.angle[14]! - ref));
    expect(verlet.angle.every(Number.isFinite)).toBe(true);
    expect(verlet.angle[verlet.angle.length - 1]!).toBeLessThan(0.05 * verlet.e0);
  });
});
