// The paper's octopus (section 4.1): structure, smooth skinning, stability under random pulls,
// determinism, overshoot and return after pulls, no allocation per frame.
import { describe, expect, it } from 'vitest';
import { Vector3 } from 'three';
import type { World } from '@pendula/core';
import { createOctopus, type Octopus } from '@pendula/three';
import { allocationsDuring } from '../allocations.js';
import { pendula } from '../core/helpers.js';

async function world(options = {}): Promise<World> {
  return (await pendula()).createWorld({ sleep: false, ...options });
}

const DT = 1 / 60;
const magnitude = (e: Float32Array, j: number): number => Math.hypot(e[2 * j]!, e[2 * j + 1]!);
const maxError = (e: Float32Array): number => { let m = 0; for (let j = 0; j < e.length / 2; j++) m = Math.max(m, magnitude(e, j)); return m; };
/** Seconds from the start of a trace (one value per step) until it stays within `band`. */
const backWithin = (trace: readonly number[], band: number): number => { let f = trace.length; while (f > 0 && trace[f - 1]! <= band) f--; return f * DT; };

describe('createOctopus structure', () => {
  it('has a kinematic body bone and 8 tentacles of 18 swinging bones: 145 joints, settling times tapered along each', async () => {
    const w = await world();
    const o = createOctopus({ world: w });
    const tree = o.rig.trees[0]!;
    expect(o.rig.trees).toHaveLength(1);
    expect(tree.jointCount).toBe(145);
    expect(o.mesh.skeleton.bones).toHaveLength(145);
    expect(o.tentacles.map((t) => t.length)).toEqual(Array(8).fill(18));
    expect(tree.getJointParams(0).kinematic).toBe(true);
    for (let j = 1; j < 145; j++) expect(tree.getJointParams(j).kinematic).toBe(false);  // none pinned
    const first = tree.getJointParams(o.rig.jointOf(o.tentacles[3]![0]!)), tip = tree.getJointParams(o.rig.jointOf(o.tentacles[3]![17]!));
    expect(first).toMatchObject({ settlingTime: 1.2, dampingRatio: 0.25 });
    expect(tip.settlingTime).toBeCloseTo(1.2 * 0.85 ** 17, 9);
    // Rest pose: tentacles leave the rim below the body's centre, then go outward and down.
    const p = new Vector3(), q = new Vector3();
    for (const t of o.tentacles) {
      t[0]!.getWorldPosition(p);
      t[17]!.getWorldPosition(q);
      expect(p.y).toBeLessThan(0);
      expect(Math.hypot(q.x, q.z)).toBeGreaterThan(Math.hypot(p.x, p.z) + 0.5);
      expect(q.y).toBeLessThan(p.y - 0.5);
    }
    expect(() => createOctopus({ world: w, pullEvery: [2, 1] })).toThrow(/pullEvery must be/);
    expect(() => createOctopus({ world: w, scale: 0 })).toThrow(/scale must be/);
    expect(() => o.pull(8)).toThrow(/tentacle must be an integer in \[0, 7\]/);
    o.dispose();
    w.dispose();
  });

  it('skins every tentacle vertex smoothly: weights sum to 1 over at most 2 adjacent bones of its tentacle, by position along the chain', async () => {
    const w = await world();
    const o = createOctopus({ world: w });
    const g = o.mesh.geometry;
    const index = g.getAttribute('skinIndex'), weight = g.getAttribute('skinWeight'), position = g.getAttribute('position');
    // Each bone's centre (midway along its bar) at rest, in the model's frame (= world here).
    const tree = o.rig.trees[0]!;
    const centre = (k: number): Vector3 => new Vector3(
      (tree.jointPositions[3 * k]! + tree.tailPositions[3 * k]!) / 2,
      (tree.jointPositions[3 * k + 1]! + tree.tailPositions[3 * k + 1]!) / 2,
      (tree.jointPositions[3 * k + 2]! + tree.tailPositions[3 * k + 2]!) / 2,
    );
    let body = 0, tentacle = 0, blended = 0, worstSum = 0, worstAlong = 0;
    const v = new Vector3();
    for (let i = 0; i < position.count; i++) {
      const used: [number, number][] = [];
      let sum = 0;
      for (let k = 0; k < 4; k++) {
        const wk = weight.getComponent(i, k);
        sum += wk;
        if (wk > 0) used.push([index.getComponent(i, k), wk]);
      }
      worstSum = Math.max(worstSum, Math.abs(sum - 1));
      if (used.length === 1 && used[0]![0] === 0) { body++; continue; }
      tentacle++;
      expect(used.length).toBeLessThanOrEqual(2);
      const bones = used.map(([b]) => b).sort((a, b) => a - b);
      const t = Math.floor((bones[0]! - 1) / 18);
      for (const b of bones) expect(Math.floor((b - 1) / 18), `vertex ${i}`).toBe(t);  // one tentacle, not the body
      if (bones.length === 2) {
        expect(bones[1]! - bones[0]!, `vertex ${i}`).toBe(1);                         // adjacent bones
        blended++;
        // The weight of the farther bone is the vertex's position between the two centres.
        const a = centre(bones[0]!), b = centre(bones[1]!), f = used.find(([x]) => x === bones[1])![1];
        v.fromBufferAttribute(position, i).sub(a);
        const along = v.dot(b.clone().sub(a)) / a.distanceToSquared(b);
        worstAlong = Math.max(worstAlong, Math.abs(along - f));
      }
    }
    expect(worstSum).toBeLessThan(1e-6);
    expect(body).toBeGreaterThan(100);
    expect(tentacle).toBe(8 * (18 * 4 + 1) * 10 + 8);  // 73 rings of 10 and a tip vertex per tentacle
    expect(blended).toBeGreaterThan(0.6 * tentacle);    // smooth: all but the rings at bone centres and ends blend two
    console.log(`octopus skin: ${blended} of ${tentacle} tentacle vertices blend two bones; weight vs position between bone centres within ${worstAlong.toFixed(3)}`);
    expect(worstAlong).toBeLessThan(0.03);
    o.dispose();
    w.dispose();
  });
});

describe('octopus dynamics', () => {
  it('10,000 steps of random pulls: every output finite and every swing within maxAngle', async () => {
    const w = await world();
    for (const options of [{}, { pullEvery: [0.05, 0.2] as const, pullStrength: 0.4 }]) {  // the defaults, then a storm
      const o = createOctopus({ world: w, seed: 3, ...options });
      const tree = o.rig.trees[0]!;
      const maxAngle = tree.getJointParams(5).maxAngle;
      let peak = 0;
      for (let f = 0; f < 10000; f++) {
        o.update(DT);
        for (const view of [tree.errors, tree.tailPositions, tree.outputRotations]) {
          for (let k = 0; k < view.length; k++) if (!Number.isFinite(view[k]!)) throw new Error(`frame ${f}: non-finite output at ${k}`);
        }
        const m = maxError(tree.errors);
        if (m > maxAngle + 1e-6) throw new Error(`frame ${f}: |error| ${m} > maxAngle ${maxAngle}`);
        peak = Math.max(peak, m);
      }
      console.log(`octopus ${options.pullStrength ?? 0.15} m pulls: largest swing over 10,000 steps ${peak.toFixed(3)} rad (maxAngle ${maxAngle.toFixed(3)})`);
      expect(peak).toBeGreaterThan(0.15);  // it did move (0.24 rad with the drooping rest pose, 0.3+ with the old splayed one)
      o.dispose();
    }
    w.dispose();
  });

  it('is deterministic: the same seed gives bit-identical outputs after 600 steps, another seed differs', async () => {
    const run = async (seed: number): Promise<Float32Array[]> => {
      const w = await world();
      const o = createOctopus({ world: w, seed });
      for (let f = 0; f < 600; f++) o.update(DT);
      const t = o.rig.trees[0]!;
      const out = [t.errors, t.rates, t.tailPositions, t.outputRotations].map((a) => a.slice());
      w.dispose();
      return out;
    };
    const a = await run(7), b = await run(7), c = await run(8);
    for (let v = 0; v < a.length; v++) {
      for (let k = 0; k < a[v]!.length; k++) if (!Object.is(a[v]![k], b[v]![k])) throw new Error(`view ${v}[${k}]: ${a[v]![k]} != ${b[v]![k]}`);
    }
    expect(maxError(a[0]!)).toBeGreaterThan(0.01);  // pulled, not at rest
    expect(a.some((view, v) => view.some((x, k) => !Object.is(x, c[v]![k])))).toBe(true);
  });

  it('a pulled tentacle swings, its tip overshoots, and it comes back within tolerance', async () => {
    const w = await world();
    const o = createOctopus({ world: w, pullEvery: [Infinity, Infinity] });
    const tree = o.rig.trees[0]!;
    const chain = o.tentacles[2]!.map((b) => o.rig.jointOf(b)), tip = chain[17]!;
    const e = tree.errors;
    o.pull(2);
    // The tip's error along its first clear swing, split into lobes of one sign: each lobe after
    // the first that reaches 5% of the tip's peak is an overshoot.
    let ref: [number, number] | null = null, peakTip = 0, peakAll = 0;
    const lobes: number[] = [], tipTrace: number[] = [], allTrace: number[] = [];
    for (let f = 0; f < 600; f++) {
      o.update(DT);
      const m = magnitude(e, tip), all = maxError(e);
      tipTrace.push(m); allTrace.push(all);
      peakTip = Math.max(peakTip, m); peakAll = Math.max(peakAll, all);
      if (!ref && m > 0.05) ref = [e[2 * tip]! / m, e[2 * tip + 1]! / m];
      if (!ref) continue;
      const along = ref[0] * e[2 * tip]! + ref[1] * e[2 * tip + 1]!;
      if (!lobes.length || Math.sign(along) * Math.sign(lobes.at(-1)!) < 0) lobes.push(along);
      else if (Math.abs(along) > Math.abs(lobes.at(-1)!)) lobes[lobes.length - 1] = along;
    }
    const flips = lobes.slice(1).filter((x) => Math.abs(x) > 0.05 * peakTip).length;
    for (let j = 0; j < 145; j++) if (!chain.includes(j)) expect(magnitude(e, j)).toBe(0);  // the other tentacles never moved
    const tipBack = backWithin(tipTrace, 0.05 * peakTip), allBack = backWithin(allTrace, 0.05 * peakAll);
    console.log(`octopus pull: tip peak ${peakTip.toFixed(3)} rad, ${flips} overshoots; tip within 5% of its peak after ${tipBack.toFixed(2)} s, the whole tentacle after ${allBack.toFixed(2)} s (settling time 1.2 s)`);
    expect(peakTip).toBeGreaterThan(0.1);
    expect(flips).toBeGreaterThanOrEqual(1);
    expect(tipBack).toBeLessThan(3 * 1.2);
    expect(allBack).toBeLessThan(3 * 1.2);
    expect(maxError(e)).toBeLessThan(1e-3 * peakAll);  // 10 s later: at rest
    w.dispose();
  });

  it('tapered or identical settling times keep a small pull small; identical ones resonate under coupling \'joint\'', async () => {
    const gain = async (settlingTaper: number, coupling: 'tree' | 'joint' = 'tree'): Promise<number> => {
      const w = await world({ coupling });
      const o = createOctopus({ world: w, pullEvery: [Infinity, Infinity], settlingTaper });
      const root = o.rig.jointOf(o.tentacles[5]![0]!), tip = o.rig.jointOf(o.tentacles[5]![17]!), e = o.rig.trees[0]!.errors;
      o.pull(5, 0.001);  // 1 mm
      let r = 0, t = 0;
      for (let f = 0; f < 1200; f++) { o.update(DT); r = Math.max(r, magnitude(e, root)); t = Math.max(t, magnitude(e, tip)); }
      w.dispose();
      return t / r;
    };
    const tapered = await gain(0.85), uniform = await gain(1), resonant = await gain(1, 'joint');
    console.log(`octopus 1 mm pull: tip swing / root swing ${tapered.toFixed(1)} with settlingTaper 0.85, ${uniform.toFixed(1)} with 1, ${resonant.toFixed(0)} with 1 under coupling 'joint'`);
    expect(tapered).toBeLessThan(5);
    expect(uniform).toBeLessThan(5);
    expect(resonant).toBeGreaterThan(100);
  });

  it('after random pulls stop, the whole octopus comes back to its rest pose', async () => {
    const w = await world();
    const o = createOctopus({ world: w, seed: 11 });
    let peak = 0;
    for (let f = 0; f < 600; f++) { o.update(DT); peak = Math.max(peak, maxError(o.rig.trees[0]!.errors)); }
    o.pulling = false;
    const trace: number[] = [];
    for (let f = 0; f < 900; f++) { o.update(DT); trace.push(maxError(o.rig.trees[0]!.errors)); }
    const back = backWithin(trace, 0.05 * peak);
    console.log(`octopus: after 10 s of random pulls (peak ${peak.toFixed(3)} rad), every bone within 5% of it ${back.toFixed(2)} s after the pulls stopped (settling time 1.2 s)`);
    expect(peak).toBeGreaterThan(0.15);  // (0.27 rad)
    expect(back).toBeLessThan(3 * 1.2);
    expect(trace.at(-1)).toBeLessThan(1e-3 * peak);
    w.dispose();
  });
});

// On the built packages, as in rig.test.ts. A pull every frame keeps the pull path optimised: a
// path V8 runs once a second stays in the interpreter, which boxes every double it computes.
describe('octopus per-frame cost', () => {
  it('allocates nothing per frame: 10,000 updates, each with a pull', async () => {
    const core = await import('../../packages/core/dist/index.js');
    const three = await import('../../packages/three/dist/index.js');
    const w = (await core.loadPendula()).createWorld({ sleep: false });
    const o: Octopus = three.createOctopus({ world: w as never, pullEvery: [DT, DT], pullStrength: 0.002 }) as never;
    // Counted as in rope.test.ts: everything below the measuring loop, up to 3 times.
    const frame = (): void => o.update(DT);
    let found = await allocationsDuring(frame, 10000);
    for (let i = 1; i < 3 && found.bytes >= 10000; i++) found = await allocationsDuring(frame, 10000);
    expect(maxError(o.rig.trees[0]!.errors)).toBeGreaterThan(0.001);  // it moves (2 mm pulls)
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(10000);
    w.dispose();
  });
});
