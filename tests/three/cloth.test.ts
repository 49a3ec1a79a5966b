// The paper's cloth (section 4.2) as PendulumCloth: structure, pokes, stretch, sleep, cost.
import { describe, expect, it } from 'vitest';
import { Vector3 } from 'three';
import { PendulaError } from '@pendula/core';
import { PendulumCloth } from '@pendula/three';
import { pendula } from '../core/helpers.js';

async function sheet(options = {}): Promise<PendulumCloth> {
  return new PendulumCloth((await pendula()).createWorld(), options);
}

const bounds = (v: ArrayLike<number>): { w: number; h: number } => {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (let i = 0; i < v.length; i += 3) { x0 = Math.min(x0, v[i]!); x1 = Math.max(x1, v[i]!); y0 = Math.min(y0, v[i + 1]!); y1 = Math.max(y1, v[i + 1]!); }
  return { w: x1 - x0, h: y1 - y0 };
};

/** The sharpest bend (rad) between neighbouring edges of a vertex row: across the chains. */
function acrossCrease(cloth: PendulumCloth): number {
  const v = cloth.cloth.vertices, W = cloth.cloth.vertexColumns, H = cloth.cloth.vertexRows;
  let most = 0;
  for (let r = 0; r < H; r++) {
    for (let c = 1; c + 1 < W; c++) {
      const a = 3 * (r * W + c - 1), b = a + 3, e = b + 3;
      const ux = v[b]! - v[a]!, uy = v[b + 1]! - v[a + 1]!, uz = v[b + 2]! - v[a + 2]!;
      const wx = v[e]! - v[b]!, wy = v[e + 1]! - v[b + 1]!, wz = v[e + 2]! - v[b + 2]!;
      const cos = (ux * wx + uy * wy + uz * wz) / Math.hypot(ux, uy, uz) / Math.hypot(wx, wy, wz);
      most = Math.max(most, Math.acos(Math.max(-1, Math.min(1, cos))));
    }
  }
  return most;
}

describe('PendulumCloth', () => {
  it('is about 1,500 pendulums hanging as a flat sheet of the given size', async () => {
    const cloth = await sheet({ width: 2, height: 1.5, position: [0, 2, 0] });
    expect(cloth.pendulumCount).toBe(16 * 20 + 2 * 2 * 15 * 20);  // 1,520
    expect(cloth.cloth.vertexColumns).toBe(46);
    expect(cloth.cloth.vertexRows).toBe(21);
    const v = cloth.geometry.getAttribute('position').array;
    expect(Array.from(v.slice(0, 3))).toEqual([-1, 2, 0]);                // top left
    const last = v.length - 3;
    expect(v[last]).toBeCloseTo(1, 5);
    expect(v[last + 1]).toBeCloseTo(0.5, 5);                                // bottom right
    expect(cloth.stretch).toBeLessThan(1e-5);
    expect(cloth.geometry.getIndex()!.count).toBe(45 * 20 * 6);
    cloth.world.dispose();
  });

  it('a poke moves only the chains near it, keeps its dimensions, never tears, and settles back to rest', async () => {
    const cloth = await sheet({ width: 2, height: 1.5 });
    const rest = Float32Array.from(cloth.geometry.getAttribute('position').array);
    const poked = cloth.poke(new Vector3(0, -0.75, 0), new Vector3(0, 0, 0.1), 0.4);
    expect(poked).toBeGreaterThanOrEqual(4);
    expect(poked).toBeLessThanOrEqual(7);
    let worstStretch = 0, worstSize = 0, settledAt = -1, activeAfterPoke = 0, peak = 0;
    for (let f = 0; f < 60 * 12; f++) {
      cloth.update(1 / 60);
      if (f === 0) activeAfterPoke = cloth.activeCount;
      worstStretch = Math.max(worstStretch, cloth.stretch);
      const b = bounds(cloth.geometry.getAttribute('position').array);
      worstSize = Math.max(worstSize, Math.abs(b.w - 2) / 2, Math.abs(b.h - 1.5) / 1.5);
      const v = cloth.geometry.getAttribute('position').array;
      let dev = 0;
      for (let i = 0; i < v.length; i++) dev = Math.max(dev, Math.abs(v[i]! - rest[i]!));
      peak = Math.max(peak, dev);
      if (settledAt < 0 && cloth.activeCount === 0) settledAt = (f + 1) / 60;
      if (f === 20) {  // deformed: the bounds follow the sheet (raycasts and culling see it there)
        const sphere = cloth.geometry.boundingSphere!, pos = cloth.geometry.getAttribute('position'), p = new Vector3();
        // (within rounding: three.js squares the square root of the largest squared distance)
        for (let i = 0; i < pos.count; i++) expect(sphere.distanceToPoint(p.fromBufferAttribute(pos, i))).toBeLessThan(1e-6);
      }
    }
    console.log(`cloth poke: ${poked} chains, max edge stretch ${(100 * worstStretch).toFixed(1)}%, size change ${(100 * worstSize).toFixed(2)}%, asleep at ${settledAt.toFixed(2)} s (settling times 0.9 s at the top, 0.6 s at the bottom)`);
    console.log(`peak displacement ${peak.toFixed(3)} m`);
    expect(activeAfterPoke).toBe(poked);        // only the poked chains are simulated
    expect(peak).toBeGreaterThan(0.05);           // it really moved
    expect(worstSize).toBeLessThan(0.05);         // width and height kept within 5%
    expect(worstStretch).toBeLessThan(0.1);       // local edge stretch, measured and documented in README
    for (const x of cloth.geometry.getAttribute('position').array) expect(Number.isFinite(x)).toBe(true);
    expect(settledAt).toBeGreaterThan(0);         // every chain sleeps again
    expect(cloth.activeCount).toBe(0);
    const back = cloth.geometry.getAttribute('position').array;
    for (let i = 0; i < back.length; i++) expect(Math.abs(back[i]! - rest[i]!)).toBeLessThan(1e-5);
    cloth.world.dispose();
  });

  it('keeps looking like cloth at any strength: the largest edge stretch under any poke or drag within 15%, no zig-zag crease', async () => {
    // Issue 18, point 4: four 1 m pokes tore a notch in the hem, a drag left a beaded crease, a
    // 0.6 m poke of radius 0.3 m stretched edges by 138% (before this change: 232%, 108% and 103% here).
    const run = (pokes: [number[], number[], number][][]): { stretch: number; crease: number; moved: number } => {
      const cloth = new PendulumCloth(world, { position: [0, 2, 0] });
      cloth.update(0);
      const rest = Float32Array.from(cloth.cloth.vertices);
      let stretch = 0, crease = 0, moved = 0;
      for (let f = 0; f < pokes.length + 180; f++) {
        for (const [point, d, radius] of pokes[f] ?? []) cloth.poke(point, d, radius);
        cloth.update(1 / 60);
        stretch = Math.max(stretch, cloth.stretch);
        crease = Math.max(crease, acrossCrease(cloth));
        const v = cloth.cloth.vertices;
        for (let i = 0; i < v.length; i += 3) moved = Math.max(moved, Math.hypot(v[i]! - rest[i]!, v[i + 1]! - rest[i + 1]!, v[i + 2]! - rest[i + 2]!));
      }
      cloth.dispose();
      return { stretch, crease, moved };
    };
    const world = (await pendula()).createWorld();
    const rows: string[] = [];
    let worst = 0, worstCrease = 0;
    const check = (name: string, pokes: [number[], number[], number][][], least: number): void => {
      const { stretch, crease, moved } = run(pokes);
      rows.push(`${name}: stretch ${(100 * stretch).toFixed(1)}%, crease ${(crease * 180 / Math.PI).toFixed(0)} deg, moved ${moved.toFixed(2)} m`);
      expect(moved, name).toBeGreaterThan(least);  // it does press the sheet
      worst = Math.max(worst, stretch);
      worstCrease = Math.max(worstCrease, crease);
    };
    for (const [where, at] of [['middle', [0, 1.25, 0]], ['hem', [0.3, 0.55, 0]]] as const) {
      for (const depth of [0.1, 0.3, 0.6, 1]) {
        for (const radius of [0.1, 0.3, 0.5]) check(`${where} ${depth} m radius ${radius}`, [[[[...at], [0, 0, -depth], radius]]], 0.5 * depth);
      }
    }
    for (const d of [[0.3, 0, 0], [0.6, 0, 0], [0.4, 0, -0.4]]) check(`along the sheet ${d}`, [[[[0, 1.25, 0], d, 0.3]]], 0.2);
    check('four 1 m pokes along the hem', Array.from({ length: 61 }, (_, f) => (f % 20 === 0 ? [[[-0.3 + 0.01 * f, 0.6, 0], [0, 0, -1], 0.3]] : [])), 0.5);
    for (const [depth, radius] of [[0.3, 0.3], [0.6, 0.3], [1, 0.5]]) {
      // A drag: a poke a frame, moving 4 cm a frame across the sheet (2.4 m/s).
      check(`drag ${depth} m radius ${radius}`, Array.from({ length: 41 }, (_, f) => [[[-0.8 + 0.04 * f, 1, 0], [0, 0, -depth], radius]]), 0.5 * depth);
    }
    console.log(`cloth pokes and drags:\n${rows.join('\n')}`);
    expect(worst).toBeLessThan(0.15);
    expect(worstCrease).toBeLessThan(0.5);  // rad, between neighbouring edges across the chains
    world.dispose();
  });

  it("swinging horizontals ('pendulum') swing and stretch more than rigid ones, for the same poke, with no whip", async () => {
    const rows = 20;  // each tree: its vertical's 20 joints, then the horizontals
    const worst = async (horizontals: 'rigid' | 'pendulum'): Promise<{ stretch: number; swing: number }> => {
      const cloth = await sheet({ horizontals });
      cloth.poke([0, -0.75, 0], [0, 0, 0.1], 0.4);
      let stretch = 0, swing = 0;
      for (let f = 0; f < 120; f++) {
        cloth.update(1 / 60);
        stretch = Math.max(stretch, cloth.stretch);
        for (const t of cloth.cloth.trees) {
          const e = t.errors;
          for (let j = rows; j < t.jointCount; j++) swing = Math.max(swing, Math.hypot(e[2 * j]!, e[2 * j + 1]!));
        }
      }
      cloth.world.dispose();
      return { stretch, swing };
    };
    const rigid = await worst('rigid'), pendulum = await worst('pendulum');
    console.log(`10 cm poke: rigid horizontals stretch ${(100 * rigid.stretch).toFixed(1)}%, swing ${rigid.swing.toFixed(3)} rad; ` +
      `pendulum ones ${(100 * pendulum.stretch).toFixed(1)}%, ${pendulum.swing.toFixed(3)} rad`);
    expect(rigid.swing).toBe(0);
    expect(pendulum.swing).toBeGreaterThan(0.2);
    expect(pendulum.stretch).toBeGreaterThan(2 * rigid.stretch);
    // World-space pendulums: nothing whips them. (As 'parent'-space ones, before, the drag added to
    // their node's turn: 0.81 rad and 30.7% for this poke.)
    expect(pendulum.stretch).toBeLessThan(0.3);
  });

  it('pins at the corners with a sagging top edge', async () => {
    const cloth = await sheet({ pin: 'corners', sag: 0.1, width: 2 });
    const v = cloth.geometry.getAttribute('position').array;
    const mid = 3 * Math.floor(cloth.cloth.vertexColumns / 2);
    expect(v[1]).toBeCloseTo(0, 6);
    expect(v[mid + 1]).toBeCloseTo(-0.2, 3);  // sag 10% of 2 m at the middle of the top
    cloth.world.dispose();
  });

  it('rejects bad options with the field and value, and adds nothing', async () => {
    const world = (await pendula()).createWorld();
    const bad = (o: unknown): PendulaError => { try { new PendulumCloth(world, o as never); } catch (e) { return e as PendulaError; } throw new Error('no error'); };
    expect(bad({ columns: 1 }).message).toBe('columns must be in [2, 256], got 1');
    // Checked before the int32 write, which wrapped 2^32 + 4 to 4 (issue 16, point 5's class).
    expect(bad({ columns: 2 ** 32 + 4 }).message).toBe('columns must be in [2, 256], got 4294967300');
    expect(bad({ rows: -(2 ** 32) + 3 }).message).toBe('rows must be in [1, 256], got -4294967293');
    expect(bad({ perSide: 1.5 }).message).toBe('perSide must be an integer in [1, 8], got 1.5');
    expect(bad({ width: 0 }).message).toBe('width must be in [0.001, 1000], got 0');
    expect(bad({ pin: 'top' }).message).toBe("pin must be 'edge' or 'corners', got 'top'");
    expect(bad({ settlingTime: [0.5, -1] }).message).toBe('settlingTime must be in [0.001, 1000] s, got -1');
    expect(bad({ colums: 3 }).message).toMatch(/unknown field 'colums'/);
    expect(bad({ horizontals: 'soft' }).message).toBe("horizontals must be 'rigid' or 'pendulum', got 'soft'");
    expect(world.treeCount).toBe(0);
    world.dispose();
  });
});
