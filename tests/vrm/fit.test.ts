// The mapping's fit: Pendula's VRM chains against three-vrm's on the same avatar and motion
// (RMS and largest tip difference in degrees per chain at 60 Hz), and frame-rate independence
// (30 and 144 Hz against each engine's own 60 Hz run). Prints the tables of the README section.
import { beforeAll, describe, expect, test } from 'vitest';
import { Vector3 } from 'three';
import type { Object3D } from 'three';
import type { GLTF } from 'three/addons/loaders/GLTFLoader.js';
import { loadPendula } from '@pendula/core';
import type { Pendula } from '@pendula/core';
import { PendulaVRM, unitSettlingTime, vrmOscillator } from '@pendula/vrm';
import { parseJSON, strandJSON } from './synthetic.js';
import type { StrandOptions } from './synthetic.js';
import { compare, rateDifference, run } from './run.js';
import type { Run } from './run.js';

let pendula: Pendula;
beforeAll(async () => { pendula = await loadPendula(); });

test('T1(zeta) is the core\'s (pendula.gains), so settling times map to the same w0', () => {
  for (const zeta of [0.05, 0.2, 0.2956, 0.5, 0.69, 0.9, 1, 1.5, 4]) {
    expect(unitSettlingTime(zeta), `zeta ${zeta}`).toBeCloseTo(pendula.gains(1, zeta).unitSettlingTime, 4);
    expect(unitSettlingTime(zeta, 'paper')).toBeCloseTo(pendula.gains(1, zeta, { settling: 'paper' }).unitSettlingTime, 10);
  }
});

test('the poles: VRM\'s linearised rule and the mapped oscillator agree frame by frame at 60 Hz', () => {
  // theta[n+1] = theta[n] + (1 - d)(theta[n] - theta[n-1]) - (s h / L) theta[n], from theta = 1 at rest.
  for (const [s, d, L] of [[2.5, 0.4, 0.076], [4, 0.1, 0.07], [1, 0.4, 0.1], [0.5, 0.8, 0.2]] as const) {
    const h = 1 / 60, { w0, zeta } = vrmOscillator(s, d, L, 60);
    let prev = 1, cur = 1, most = 0;
    // The oscillator from x(0) = 1 with the recurrence's first move: v(0) from theta[1] - theta[0].
    const next = () => { const n = cur + (1 - d) * (cur - prev) - (s * h / L) * cur; prev = cur; cur = n; };
    const x: number[] = [1];
    for (let k = 0; k < 120; k++) { next(); x.push(cur); }
    // Fit x[k] = Re(A z^k) from x[0], x[1]: the recurrence is exactly a sampled oscillator.
    const wd = w0 * Math.sqrt(Math.max(0, 1 - zeta * zeta));
    for (let k = 2; k < x.length; k++) {
      // Two-term recurrence of the sampled oscillator: x[k] = 2 e^{-zeta w0 h} cos(wd h) x[k-1] - e^{-2 zeta w0 h} x[k-2]
      const b = zeta < 1 ? 2 * Math.exp(-zeta * w0 * h) * Math.cos(wd * h) : 2 * Math.exp(-zeta * w0 * h) * Math.cosh(w0 * h * Math.sqrt(zeta * zeta - 1));
      const c = Math.exp(-2 * zeta * w0 * h);
      most = Math.max(most, Math.abs(b * x[k - 1]! - c * x[k - 2]! - x[k]!));
    }
    expect(most, `s ${s} d ${d} L ${L}`).toBeLessThan(1e-12);
  }
});

/** Runs the synthetic VRM 1.0 strand with one engine: its root node swings (a smooth function of t). */
// Worlds with coupling 'joint': each joint's own spring takes its parent's motion, as VRM's rule
// does (the default 'tree' drives a critically damped follower instead: a worse fit, printed below).
async function strand(engine: 'three-vrm' | 'pendula', rate: number, o: StrandOptions = {}, seconds = 3, coupling: 'joint' | 'tree' = 'joint'): Promise<Vector3[]> {
  const json = strandJSON(o);
  const gltf: GLTF = await parseJSON(json, engine === 'three-vrm');
  const root = gltf.scene.getObjectByName('root')!;
  const first = gltf.scene.getObjectByName('strand0')!, end: Object3D = gltf.scene.getObjectByName('strand_end')!;
  const manager = gltf.userData.vrmSpringBoneManager as { update(dt: number): void } | undefined;
  const world = pendula.createWorld({ coupling });
  const springs = engine === 'pendula' ? new PendulaVRM(world, gltf as never) : null;
  const out: Vector3[] = [];
  const dt = 1 / rate;
  for (let k = 1; k <= Math.round(seconds * rate); k++) {
    const t = k * dt, ramp = Math.min(1, t / 0.3);
    root.rotation.set(0.3 * Math.sin(2 * Math.PI * 0.7 * t) * ramp, 0.8 * Math.sin(2 * Math.PI * 0.5 * t) * ramp, 0.5 * Math.sin(2 * Math.PI * 1.1 * t) * ramp);
    root.position.set(0.2 * Math.sin(2 * Math.PI * 0.9 * t) * ramp, 1.5, 0);
    root.updateMatrixWorld(true);
    if (manager) manager.update(dt);
    else springs!.update(dt);
    const a = first.getWorldPosition(new Vector3());
    out.push(end.getWorldPosition(new Vector3()).sub(a).normalize());
  }
  world.dispose();
  return out;
}
const deg = (a: Vector3, b: Vector3): number => (Math.acos(Math.min(1, Math.max(-1, a.dot(b)))) * 180) / Math.PI;
function diff(a: Vector3[], b: Vector3[], from = 18): { rms: number; max: number } {
  let s = 0, m = 0, n = 0;
  for (let k = from; k < a.length; k++) { const d = deg(a[k]!, b[k]!); s += d * d; m = Math.max(m, d); n++; }
  return { rms: Math.sqrt(s / n), max: m };
}
/** Largest difference at multiples of 1/6 s between a run at `rate` and one at 60 Hz. */
function rateGap(r: Vector3[], rate: number, ref: Vector3[]): number {
  let m = 0;
  for (let j = 1; j * rate / 6 <= r.length; j++) m = Math.max(m, deg(r[j * rate / 6 - 1]!, ref[j * 10 - 1]!));
  return m;
}

describe('a VRM 1.0 strand (made in synthetic.ts) swung by its root', () => {
  // fits: Pendula is closer to three-vrm than a rigid strand is. Not yet for a stiff, lightly
  // damped chain of several joints (s 4, d 0.1): Pendula's father pursuit passes the root's motion
  // down differently from VRM's world-space Verlet, and the fit is worse than rigid (the README
  // section lists it as missing).
  for (const [name, o, fits] of [
    ['1 joint, stiffness 1, drag 0.4', { n: 1 }, true],
    ['3 joints, stiffness 1, drag 0.4', { n: 3 }, true],
    ['3 joints, stiffness 4, drag 0.1', { n: 3, stiffness: 4, dragForce: 0.1 }, false],
    ['3 joints, gravity 0.5, horizontal', { n: 3, gravityPower: 0.5, horizontal: true }, true],
  ] as [string, StrandOptions, boolean][]) {
    test(name, async () => {
      const ref = await strand('three-vrm', 60, o), p = await strand('pendula', 60, o);
      const rigid = await strand('pendula', 60, { ...o, stiffness: 1e4, dragForce: 1 });  // (near) no spring
      const fit = diff(ref, p), none = diff(ref, rigid), tree = diff(ref, await strand('pendula', 60, o, 3, 'tree'));
      const gapP = Math.max(rateGap(await strand('pendula', 30, o), 30, p), rateGap(await strand('pendula', 144, o), 144, p));
      const gapV = Math.max(rateGap(await strand('three-vrm', 30, o), 30, ref), rateGap(await strand('three-vrm', 144, o), 144, ref));
      console.log(`${name}: at 60 Hz Pendula vs three-vrm RMS ${fit.rms.toFixed(2)} deg, largest ${fit.max.toFixed(2)} deg ` +
        `(coupling 'tree': ${tree.rms.toFixed(2)} / ${tree.max.toFixed(2)}; a rigid strand: ${none.rms.toFixed(2)} / ${none.max.toFixed(2)}); 30 and 144 Hz vs 60 Hz: Pendula ${gapP.toFixed(2)} deg, three-vrm ${gapV.toFixed(2)} deg`);
      if (fits) expect(fit.rms).toBeLessThan(0.5 * none.rms);  // the springs' motion, not just the rigid pose
      else expect(fit.rms).toBeGreaterThan(none.rms);          // (the known gap: this fails once it is fixed)
      expect(gapP).toBeLessThan(0.7 * gapV);
    });
  }
});

describe('Godette (VRM 0.x), the procedural motion of avatar.ts, 3 s', () => {
  test('per chain: 60 Hz fit against three-vrm; 30 and 144 Hz against each engine\'s 60 Hz', async () => {
    const ref = await run('three-vrm', 60);
    const J = { coupling: 'joint' } as const;
    const p = await run('pendula', 60, 3, {}, J);
    const tree = compare(ref, await run('pendula', 60), 30);
    const rigid = await run('pendula', 60, 3, { springParams: () => ({ kinematic: true }) }, J);
    const fit = compare(ref, p, 30), none = compare(ref, rigid, 30);
    const gaps = async (engine: 'three-vrm' | 'pendula', r60: Run) => {
      const a = rateDifference(await run(engine, 30, 3, {}, J), r60), b = rateDifference(await run(engine, 144, 3, {}, J), r60);
      return a.map((x, i) => ({ name: x.name, d30: x.max, d144: b[i]!.max }));
    };
    const gp = await gaps('pendula', p), gv = await gaps('three-vrm', ref);
    const rows = fit.map((f, i) => `| ${f.name} | ${f.rms.toFixed(2)} | ${f.max.toFixed(2)} | ${tree[i]!.rms.toFixed(2)} | ${none[i]!.rms.toFixed(2)} | ` +
      `${gp[i]!.d30.toFixed(2)} / ${gp[i]!.d144.toFixed(2)} | ${gv[i]!.d30.toFixed(2)} / ${gv[i]!.d144.toFixed(2)} |`);
    console.log(['| chain | RMS deg | largest deg | coupling tree: RMS deg | rigid RMS deg | Pendula 30 / 144 Hz vs 60, largest deg | three-vrm 30 / 144 Hz vs 60, largest deg |', '|---|---|---|---|---|---|---|', ...rows].join('\n'));
    for (let i = 0; i < fit.length; i++) {
      const name = fit[i]!.name;
      // Every chain follows three-vrm's motion, not just the rigid pose: within 0.8-3.2 deg RMS,
      // about a quarter of the rigid pose's distance (0.16-0.28 of it; the front hair and the
      // ribbon rest on the head and chest spheres). Before capture() read the hips' bob (an animated
      // translation under Godette's armature root), the chains on colliders were no closer than
      // rigid.
      expect(fit[i]!.rms, name).toBeLessThan(4);
      expect(fit[i]!.rms, name).toBeLessThan(0.35 * none[i]!.rms);
      // The three HairBall chains meet no collider: there Pendula keeps its motion at 30 and 144 Hz
      // (within 1 deg) and three-vrm does not (3 to 8 deg). With contacts Pendula's 30 Hz motion is
      // up to 6.6 deg from its 60 Hz one (printed above; listed as missing).
      if (name.startsWith('HairBall')) {
        expect(Math.max(gp[i]!.d30, gp[i]!.d144), name).toBeLessThan(0.5 * Math.max(gv[i]!.d30, gv[i]!.d144));
      }
    }
    // With substeps of 1/120 s the contacts are resolved alike at every frame rate: every chain
    // within 1 deg of its own 60 Hz motion at 30 and 144 Hz, under half of three-vrm's change,
    // and still within 0.4 of the rigid pose's distance from three-vrm at 60 Hz.
    const F = { coupling: 'joint', maxStep: 1 / 120 } as const;
    const pf = await run('pendula', 60, 3, {}, F);
    const fitF = compare(ref, pf, 30);
    const a30 = rateDifference(await run('pendula', 30, 3, {}, F), pf), a144 = rateDifference(await run('pendula', 144, 3, {}, F), pf);
    console.log(`maxStep 1/120: RMS vs three-vrm ${fitF.map((f) => f.rms.toFixed(2)).join(', ')} deg; 30 / 144 Hz vs 60 Hz, largest ${a30.map((x, i) => `${x.max.toFixed(2)} / ${a144[i]!.max.toFixed(2)}`).join(', ')} deg`);
    for (let i = 0; i < fitF.length; i++) {
      const name = fitF[i]!.name, most = Math.max(a30[i]!.max, a144[i]!.max);
      expect(most, name).toBeLessThan(1);
      expect(most, name).toBeLessThan(0.5 * Math.max(gv[i]!.d30, gv[i]!.d144));
      expect(fitF[i]!.rms, name).toBeLessThan(0.4 * none[i]!.rms);
    }
  });
});
