// Ropes and hair: chains whose target is gravity (world -Y), hanging from a moving anchor.
import { describe, expect, it } from 'vitest';
import { Vector3, type BufferAttribute } from 'three';
import type { World } from '@pendula/core';
import { createRope, RopeLine, type Rope } from '@pendula/three';
import { allocationsDuring } from '../allocations.js';
import { pendula } from '../core/helpers.js';

async function world(options = {}): Promise<World> {
  return (await pendula()).createWorld({ sleep: false, ...options });
}

const DT = 1 / 60;
const ANCHOR = [0.3, 2, -0.1] as const;

/** The anchor moves at 1 m/s along +X for 1 s from ANCHOR, then stops; `frame` sees each step. */
function sweep(w: World, rope: Rope, frames: number, frame: (f: number, anchorX: number, points: Float32Array) => void): void {
  const points = new Float32Array(3 * (rope.segments + 1));
  for (let f = 1; f <= frames; f++) {
    const x = ANCHOR[0] + Math.min(f, 60) * DT;
    rope.setAnchor([x, ANCHOR[1], ANCHOR[2]]);
    w.step(DT);
    frame(f, x, rope.points(points));
  }
}

describe('createRope', () => {
  it('hangs straight down from its anchor at rest: segments + 1 points, the tip at anchor - [0, length, 0]', async () => {
    const w = await world();
    const rope = createRope({ world: w, anchor: ANCHOR });
    expect(rope.tree.jointCount).toBe(12);
    const settling = Array.from({ length: 12 }, (_, j) => rope.tree.getJointParams(j).settlingTime);
    expect(settling[0]).toBeCloseTo(0.25, 9);            // stiffenTop: a quarter of the bottom's at the anchor
    expect(settling[11]).toBeCloseTo(1, 9);
    for (let j = 1; j < 12; j++) expect(settling[j]!).toBeGreaterThan(settling[j - 1]!);
    for (let f = 0; f <= 120; f++) {
      const p = rope.points();
      expect(p).toHaveLength(39);
      for (let k = 0; k <= 12; k++) {
        expect(Math.abs(p[3 * k]! - ANCHOR[0])).toBeLessThan(1e-5);
        expect(Math.abs(p[3 * k + 1]! - (ANCHOR[1] - 0.1 * k))).toBeLessThan(1e-5);
        expect(Math.abs(p[3 * k + 2]! - ANCHOR[2])).toBeLessThan(1e-5);
      }
      rope.setAnchor(ANCHOR);
      w.step(DT);
    }
    expect(Array.from(rope.tree.errors).every((e) => e === 0)).toBe(true);
    expect(() => rope.points(new Float32Array(10))).toThrow(/at least 39 floats/);
    expect(() => createRope({ world: w, segments: 0 })).toThrow(/segments must be an integer/);
    expect(() => createRope({ world: w, stiffenTop: 2 })).toThrow(/stiffenTop must be/);
    w.dispose();
  });

  it('with inertia 1 trails a moving anchor, then returns to hanging straight', async () => {
    const w = await world();
    const rope = createRope({ world: w, anchor: ANCHOR });
    let lagHalf = 0, lagPeak = 0, within1mm = 0, lag5 = Infinity;
    sweep(w, rope, 60 + 600, (f, x, p) => {
      const lag = x - p[36]!;
      if (f === 30) lagHalf = lag;
      lagPeak = Math.max(lagPeak, Math.abs(lag));
      if (f > 60 && Math.abs(lag) > 1e-3) within1mm = (f - 60) / 60;
      if (f === 60 + 300) lag5 = lag;                    // 5 settling times after the stop
      expect(p[37]!).toBeGreaterThan(ANCHOR[1] - 1.2 - 1e-5);  // lengths kept: never below a straight rope
    });
    console.log(`rope 1 m/s for 1 s: tip ${(100 * lagHalf).toFixed(1)} cm behind at 0.5 s, peak lag ${(100 * lagPeak).toFixed(1)} cm, within 1 mm of the anchor's vertical ${within1mm.toFixed(2)} s after the stop (settling time 1 s), ${(1000 * Math.abs(lag5)).toFixed(4)} mm at 5 s`);
    expect(lagHalf).toBeGreaterThan(0.05);
    expect(Math.abs(lag5)).toBeLessThan(1e-3);
    expect(within1mm).toBeLessThan(5);
    w.dispose();
  });

  it('with stiffenTop false (identical segments) the rope still settles on time; coupling \'joint\' makes it resonate', async () => {
    const within = async (coupling: 'tree' | 'joint'): Promise<number> => {
      const w = await world({ coupling });
      const rope = createRope({ world: w, anchor: ANCHOR, stiffenTop: false });
      let within1mm = 0;
      sweep(w, rope, 60 + 900, (f, x, p) => { if (f > 60 && Math.abs(x - p[36]!) > 1e-3) within1mm = (f - 60) / 60; });
      w.dispose();
      return within1mm;
    };
    const tree = await within('tree'), joint = await within('joint');
    console.log(`rope, identical segments: within 1 mm ${tree.toFixed(2)} s after the stop (coupling 'tree'), ${joint.toFixed(2)} s ('joint')`);
    expect(tree).toBeLessThan(2);   // settling time 1 s, and the tip's drag adds a little
    expect(joint).toBeGreaterThan(7);
  });

  it('with inertia 0 the same motion leaves it straight at every frame: outputs equal inputs', async () => {
    const w = await world();
    const rope = createRope({ world: w, anchor: ANCHOR, inertia: 0 });
    const tree = rope.tree;
    sweep(w, rope, 120, (f, x, p) => {
      for (let k = 0; k < tree.outputRotations.length; k++) {
        if (!Object.is(tree.outputRotations[k], tree.localRotations[k])) throw new Error(`frame ${f}: output ${k} differs from the input`);
      }
      for (let k = 0; k < tree.errors.length; k++) if (tree.errors[k] !== 0) throw new Error(`frame ${f}: error ${k} is ${tree.errors[k]}`);
      expect(Math.abs(p[36]! - x)).toBeLessThan(1e-5);
      expect(Math.abs(p[37]! - (ANCHOR[1] - 1.2))).toBeLessThan(1e-5);
    });
    w.dispose();
  });

  it('10,000 steps with random pushes and a wandering anchor: finite, and every swing within maxAngle', async () => {
    const w = await world();
    const ropes = [createRope({ world: w }), createRope({ world: w, maxAngle: 1, segments: 20, length: 2, dampingRatio: 0.15 })];
    let seed = 5;
    const random = (): number => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 4294967296);
    const peaks = [0, 0];
    for (let f = 0; f < 10000; f++) {
      ropes.forEach((rope, r) => {
        if (f % 7 === 0) rope.tree.perturb(Math.floor(random() * rope.segments), [random() - 0.5, random() - 0.5, random() - 0.5]);
        rope.setAnchor([Math.sin(f * 0.013) * (1 + r), 1 + 0.3 * Math.sin(f * 0.031), 0]);
      });
      w.step(DT);
      ropes.forEach((rope, r) => {
        const t = rope.tree, maxAngle = t.getJointParams(0).maxAngle;
        for (const view of [t.errors, t.rates, t.jointPositions, t.tailPositions, t.outputRotations]) {
          for (let k = 0; k < view.length; k++) if (!Number.isFinite(view[k]!)) throw new Error(`frame ${f}, rope ${r}: non-finite output`);
        }
        for (let j = 0; j < t.jointCount; j++) {
          const m = Math.hypot(t.errors[2 * j]!, t.errors[2 * j + 1]!);
          if (m > maxAngle + 1e-6) throw new Error(`frame ${f}, rope ${r}, joint ${j}: |error| ${m} > maxAngle ${maxAngle}`);
          peaks[r] = Math.max(peaks[r]!, m);
        }
      });
    }
    console.log(`ropes under random pushes: largest swings ${peaks.map((p) => p.toFixed(3)).join(' and ')} rad (maxAngle ${(Math.PI - 0.01).toFixed(3)} and 1)`);
    expect(peaks[0]).toBeGreaterThan(0.5);
    expect(peaks[1]).toBeGreaterThan(0.99);  // the clamp was reached, and held
    w.dispose();
  });
});

describe('RopeLine', () => {
  it('draws the rope through its points and frees its geometry', async () => {
    const w = await world();
    const rope = createRope({ world: w, segments: 4, length: 1, anchor: [0, 1, 0] });
    const line = new RopeLine(rope);
    const position = line.geometry.getAttribute('position') as BufferAttribute;
    expect(position.count).toBe(5);
    expect(position.getY(4)).toBeCloseTo(0, 6);
    const sphere = line.geometry.boundingSphere!.clone(), version = position.version;
    rope.tree.perturb(3, [0.3, 0, 0]);
    w.step(DT);
    line.update();
    expect(position.version).toBeGreaterThan(version);
    expect(Array.from(position.array)).toEqual(Array.from(rope.points()));
    expect(position.getX(4)).toBeGreaterThan(0.05);
    expect(line.geometry.boundingSphere!.equals(sphere)).toBe(false);  // recomputed around the new points
    for (let k = 0; k < 5; k++) expect(line.geometry.boundingSphere!.distanceToPoint(new Vector3().fromBufferAttribute(position, k))).toBeLessThan(1e-6);
    let disposed = false;
    line.geometry.addEventListener('dispose', () => { disposed = true; });
    line.dispose();
    expect(disposed).toBe(true);
    rope.dispose();
    rope.dispose();  // safe twice
    expect(rope.tree.disposed).toBe(true);
    w.dispose();
  });

  it('allocates nothing per frame: 10,000 frames of setAnchor, step and line update (built packages)', async () => {
    const core = await import('../../packages/core/dist/index.js');
    const three = await import('../../packages/three/dist/index.js');
    const w = (await core.loadPendula()).createWorld({ sleep: false });
    const rope = three.createRope({ world: w as never });
    const line = new three.RopeLine(rope);
    const anchor = [0, 0, 0];
    let f = 0;
    const frame = (): void => {
      anchor[0] = Math.sin(++f * 0.02);
      rope.setAnchor(anchor);
      w.step(DT);
      line.update();
    };
    // Everything below the measuring loop counts (allocations.ts). Up to 3 measurements: code that
    // V8 optimises late (a busy machine delays its compiler thread) boxes doubles for a while, but
    // a real allocation per frame shows in every one.
    let found = await allocationsDuring(frame, 10000);
    for (let i = 1; i < 3 && found.bytes >= 10000; i++) found = await allocationsDuring(frame, 10000);
    expect(Math.abs(rope.tree.errors[22]!)).toBeGreaterThan(0);  // swinging
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(10000);
    line.dispose();
    w.dispose();
  });
});

describe('rope in a steady wind', () => {
  it('leans evenly, as a real rope does: every segment at the same angle, no hook at the tip', async () => {
    const w = await world();
    const rope = createRope({ world: w, segments: 14, length: 1.4, anchor: [0, 2, 0], settlingTime: 1, dampingRatio: 0.4 });
    w.setWind({ direction: [1, 0, 0], strength: 3, gustiness: 0 });
    for (let f = 0; f < 600; f++) w.step(DT);
    const p = rope.points();
    const angles = Array.from({ length: 14 }, (_, i) => Math.atan2(p[3 * i + 3]! - p[3 * i]!, p[3 * i + 1]! - p[3 * i + 4]!));
    console.log(`rope in a 3 m/s^2 wind: segment angles ${angles.map((a) => (a * 180 / Math.PI).toFixed(1)).join(' ')} degrees, anchor to tip`);
    expect(angles[0]!).toBeGreaterThan(0.4);  // it does lean (about 30 degrees)
    for (const a of angles) expect(Math.abs(a - angles[0]!)).toBeLessThan(0.01 * angles[0]!);
    w.dispose();
  });
});
