// PendulumRigHelper's contacts and twists (issue 13): a tick along each contact's normal from the
// mass points that a collider pushed in the last step, and two ticks across each twisted bar
// whose angle is its twist; nothing drawn where nothing touches or twists.
import { describe, expect, it } from 'vitest';
import { BufferAttribute, LineSegments, Mesh, Raycaster, SphereGeometry, Vector3 } from 'three';
import { ObjectCollider, PendulumRig, PendulumRigHelper } from '@pendula/three';
import { pendula } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

/** The vertices a helper's child draws now. */
function drawn(helper: PendulumRigHelper, name: string): Vector3[] {
  const lines = helper.getObjectByName(name) as LineSegments;
  expect(lines, name).toBeInstanceOf(LineSegments);
  const v = (lines.geometry.getAttribute('position') as BufferAttribute).array as Float32Array;
  const out: Vector3[] = [];
  for (let i = 0; i < lines.geometry.drawRange.count; i++) out.push(new Vector3().fromArray(v, 3 * i));
  return out;
}

describe('PendulumRigHelper: contacts and twists', () => {
  it('draws a tick along the normal of each contact of the last step, from the mass point', async () => {
    const w = (await pendula()).createWorld({ sleep: false });
    const { mesh } = skinnedColumn(4, 0.5);
    const rig = new PendulumRig(w, mesh, { defaults: { collisionMask: 1 << 1, collisionRadius: 0.01 } });
    const helper = new PendulumRigHelper(rig);
    rig.update(1 / 60);
    helper.update();
    expect(drawn(helper, 'contacts')).toHaveLength(0);  // nothing touches yet
    const ball = new Mesh(new SphereGeometry(0.15));
    ball.position.set(0.1, 1.5, 0);  // through the column's bars, a little to the side
    ball.updateMatrixWorld(true);
    const collider = new ObjectCollider(w, ball, { radius: 0.15, group: 1 });
    rig.update(1 / 60);
    helper.update();
    const tree = rig.trees[0]!;
    const pushed: number[] = [];
    for (let j = 0; j < tree.jointCount; j++) if (Math.hypot(tree.contacts[3 * j]!, tree.contacts[3 * j + 1]!, tree.contacts[3 * j + 2]!) > 0) pushed.push(j);
    const ticks = drawn(helper, 'contacts');
    console.log(`contacts drawn: joints ${pushed.join(', ')}; ${ticks.length / 2} ticks`);
    expect(pushed.length).toBeGreaterThan(0);
    expect(ticks).toHaveLength(2 * pushed.length);
    pushed.forEach((j, k) => {
      const from = ticks[2 * k]!, to = ticks[2 * k + 1]!;
      expect(from.distanceTo(new Vector3().fromArray(tree.tailPositions, 3 * j))).toBeLessThan(1e-6);
      const normal = new Vector3().fromArray(tree.contacts, 3 * j).normalize();
      const tick = to.clone().sub(from);
      expect(tick.length()).toBeCloseTo(0.04 * rig.size, 5);
      expect(tick.normalize().dot(normal)).toBeCloseTo(1, 5);
      expect(normal.x).toBeLessThan(0);  // out of the ball, which sits on the +x side
    });
    collider.dispose();
    helper.dispose();
    w.dispose();
  });

  it("draws a twisted bar's turn: two ticks across it at its middle, as far apart as the twist", async () => {
    const w = (await pendula()).createWorld({ sleep: false });
    const { mesh } = skinnedColumn(4, 0.5, 0.1);
    const rig = new PendulumRig(w, mesh);
    const helper = new PendulumRigHelper(rig);
    rig.update(1 / 60);
    helper.update();
    expect(drawn(helper, 'twists')).toHaveLength(0);
    const hits = rig.raycast(new Raycaster(new Vector3(0, 1.2, 5), new Vector3(0, 0, -1)));
    rig.hit(hits[0]!, new Vector3(1, 0, 0), 0.05);  // tangential: twists the bone it lands on
    rig.update(1 / 60);
    helper.update();
    const tree = rig.trees[0]!;
    const twisted: number[] = [];
    for (let j = 0; j < tree.jointCount; j++) if (Math.abs(tree.twists[2 * j]!) > 0.01) twisted.push(j);
    const now = drawn(helper, 'twists'), before = drawn(helper, 'untwisted');
    expect(twisted.length).toBeGreaterThan(0);
    expect(now).toHaveLength(2 * twisted.length);
    expect(before).toHaveLength(2 * twisted.length);
    twisted.forEach((j, k) => {
      const a = new Vector3().fromArray(tree.jointPositions, 3 * j), b = new Vector3().fromArray(tree.tailPositions, 3 * j);
      const axis = b.clone().sub(a).normalize(), mid = a.clone().lerp(b, 0.5);
      const u = now[2 * k + 1]!.clone().sub(now[2 * k]!), v = before[2 * k + 1]!.clone().sub(before[2 * k]!);
      expect(now[2 * k]!.distanceTo(mid)).toBeLessThan(1e-5);
      expect(Math.abs(u.dot(axis)) / u.length()).toBeLessThan(1e-5);  // across the bar
      const angle = Math.atan2(v.clone().cross(u).dot(axis), v.dot(u));  // from the untwisted tick to the twisted one, about the bar
      console.log(`joint ${j}: twist ${tree.twists[2 * j]!.toFixed(4)} rad, drawn ${angle.toFixed(4)} rad`);
      expect(angle).toBeCloseTo(tree.twists[2 * j]!, 4);
    });
    helper.dispose();
    w.dispose();
  });
});
