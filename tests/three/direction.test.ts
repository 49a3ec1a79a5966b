// hitDirection (issue 18, point 3): pushes that read on screen instead of going into depth.
import { describe, expect, it } from 'vitest';
import { PerspectiveCamera, Raycaster, Vector3 } from 'three';
import { PendulaError } from '@pendula/core';
import { hitDirection, PendulumRig } from '@pendula/three';
import { allocationsDuring } from '../allocations.js';
import { pendula } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

/** A camera 5 m in front of a 2 m column of radius 0.1 m, looking at it (-z). */
function scene() {
  const { mesh, bones } = skinnedColumn(4, 0.5, 0.1);
  const camera = new PerspectiveCamera(40, 1, 0.1, 100);
  camera.position.set(0, 1, 5);
  camera.lookAt(0, 1, 0);
  camera.updateMatrixWorld();
  const ray = (x: number, y = 1.5): Raycaster => new Raycaster(new Vector3(x, y, 5), new Vector3(0, 0, -1));
  return { mesh, bones, camera, ray };
}

describe('hitDirection', () => {
  it("'ray' is the view ray; 'surface' tilts a hit on the side of a body across the screen, and keeps a hit square on along the ray", async () => {
    const { mesh, ray } = scene();
    const square = ray(0), side = ray(0.095);
    const [front] = square.intersectObject(mesh), [edge] = side.intersectObject(mesh);
    expect(hitDirection(front!, square.ray, { mode: 'ray' }).toArray()).toEqual([0, 0, -1]);
    // Square on (a facet of the 12-sided column, 15 degrees off): mostly in depth still.
    const f = hitDirection(front!, square.ray);
    expect(f.z).toBeLessThan(-0.6);
    const s = hitDirection(edge!, side.ray);
    expect(s.length()).toBeCloseTo(1, 6);
    expect(s.x).toBeLessThan(-0.8);          // into the side: pushed across the screen (toward -x)
    expect(Math.abs(s.z)).toBeLessThan(0.35); // with a little depth (depth 0.3 of its part along the ray)
    const flat = hitDirection(edge!, side.ray, { depth: 0 });
    expect(Math.abs(flat.z)).toBeLessThan(1e-6);
  });

  it("'swipe' follows a drag on screen, with `depth` of the view ray", () => {
    const { camera, ray } = scene();
    const r = ray(0);
    const right = hitDirection(null, r.ray, { mode: 'swipe', swipe: { x: 120, y: 0 }, camera });
    const expected = new Vector3(0.7, 0, -0.3).normalize();
    for (const c of ['x', 'y', 'z'] as const) expect(right[c]).toBeCloseTo(expected[c], 6);
    const up = hitDirection(null, r.ray, { mode: 'swipe', swipe: { x: 0, y: -40 }, camera, depth: 0 });
    expect(up.y).toBeCloseTo(1, 6);  // screen y grows down: a drag up pushes up
    expect(hitDirection(null, r.ray, { mode: 'swipe', swipe: { x: 0, y: 0 }, camera }).toArray()).toEqual([0, 0, -1]);
  });

  it('a rig hit along it moves the body across the screen, where the ray moved it in depth', async () => {
    const across = async (mode: 'ray' | 'surface'): Promise<[number, number]> => {
      const world = (await pendula()).createWorld();
      const { mesh, ray } = scene();
      const rig = new PendulumRig(world, mesh);
      rig.update(1 / 60);
      const r = ray(0.09, 1.7);
      const [hit] = rig.raycast(r);
      const top = rig.trees[0]!.tailPositions, k = 3 * 3;
      const x0 = top[k]!, z0 = top[k + 2]!;
      rig.hit(hit!, hitDirection(hit!, r.ray, { mode }), 0.1);
      let x = 0, z = 0;
      for (let f = 0; f < 10; f++) { rig.update(1 / 60); x = Math.max(x, Math.abs(top[k]! - x0)); z = Math.max(z, Math.abs(top[k + 2]! - z0)); }
      world.dispose();
      return [x, z];
    };
    const [rayX, rayZ] = await across('ray'), [surfaceX, surfaceZ] = await across('surface');
    expect(rayZ).toBeGreaterThan(5 * rayX);        // along the ray: in depth
    expect(surfaceX).toBeGreaterThan(2 * surfaceZ); // into the side: across the screen
    expect(surfaceX).toBeGreaterThan(0.5 * rayZ);   // about as far
  });

  it('names a bad option, and allocates nothing', async () => {
    const { mesh, camera, ray } = scene();
    const r = ray(0);
    const [hit] = r.intersectObject(mesh);
    const bad = (options: object, message: RegExp, i: unknown = hit): void => {
      let e: unknown;
      try { hitDirection(i as never, r.ray, options as never); } catch (x) { e = x; }
      expect(e).toBeInstanceOf(PendulaError);
      expect((e as Error).message).toMatch(message);
    };
    bad({ mode: 'normal' }, /^hitDirection: mode must be 'ray', 'surface' or 'swipe', got 'normal'$/);
    bad({ depth: 2 }, /^hitDirection: depth must be a number in \[0, 1\], got 2$/);
    bad({ mode: 'swipe', swipe: { x: 1, y: 0 } }, /^hitDirection: camera must be a Camera, got undefined$/);
    bad({ mode: 'swipe', swipe: { x: Number.NaN, y: 0 }, camera }, /^hitDirection: swipe must be an \{ x, y \} drag in pixels/);
    bad({}, /^hitDirection: intersection must be a mesh Intersection/, null);
    bad({ colour: 1 }, /unknown field 'colour'/);
    const out = new Vector3(), swipe = { x: 3, y: 4 }, options = { mode: 'swipe' as const, swipe, camera }, surface = {};
    let found = await allocationsDuring(() => { hitDirection(hit!, r.ray, surface, out); hitDirection(null, r.ray, options, out); }, 10000, null, 20000);
    for (let i = 1; i < 3 && found.bytes >= 10000; i++) found = await allocationsDuring(() => { hitDirection(hit!, r.ray, surface, out); hitDirection(null, r.ray, options, out); }, 10000, null, 20000);
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(10000);
  });
});
