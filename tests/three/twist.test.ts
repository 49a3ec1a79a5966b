// Twist (issue 13, point 4) through the API and the adapter: perturb's twist option (checked,
// all or nothing), the twists view, and a rig hit off a bone's axis turning it about that axis.
import { describe, expect, it } from 'vitest';
import { Raycaster, Vector3 } from 'three';
import { PendulumRig } from '@pendula/three';
import { pendula, thrown } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

describe('twist', () => {
  it("perturb's twist turns the joint about its bar and springs back; bad twists change nothing", async () => {
    const w = (await pendula()).createWorld({ sleep: false });
    const tree = w.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0], twistSettlingTime: 0.4 }] });
    tree.perturb(0, [0, 0, 0], { twist: 0.5 });
    w.step(1 / 600);
    expect(tree.twists[0]!).toBeCloseTo(0.5, 2);
    expect(Array.from(tree.tailPositions).map((x) => Math.round(x * 1e6) / 1e6)).toEqual([0, -0.5, 0]);  // the bar stays
    const e = thrown(() => tree.perturb(0, [0.1, 0, 0], { twist: 4 }));
    expect([e.code, e.message]).toEqual(['OUT_OF_RANGE', 'twist (joint 0) must be within ±3.141592653589793 rad, got 4']);
    expect(thrown(() => tree.perturb(0, [0.1, 0, 0], { twist: '1' as never })).field).toBe('twist');
    expect(thrown(() => tree.perturb(0, [2e6, 0, 0], { twist: 0.1 })).code).toBe('OUT_OF_RANGE');  // the displacement: no twist either
    for (let k = 0; k < 300; k++) w.step(1 / 600);
    expect(Math.abs(tree.twists[0]!)).toBeLessThan(0.05 * 0.5 + 1e-3);  // back within 5% by its 0.4 s
    w.dispose();
  });

  it('a rig hit tangential to a bone twists it; a hit through its axis does not', async () => {
    const twistOf = async (direction: Vector3): Promise<number> => {
      const w = (await pendula()).createWorld({ sleep: false });
      const { mesh } = skinnedColumn(4, 0.5, 0.1);
      const rig = new PendulumRig(w, mesh);
      const hits = rig.raycast(new Raycaster(new Vector3(0, 1.2, 5), new Vector3(0, 0, -1)));  // the column's front
      rig.hit(hits[0]!, direction, 0.05);
      rig.update(1 / 60);
      const t = rig.trees[0]!;
      let most = 0;
      for (let j = 0; j < t.jointCount; j++) most = Math.max(most, Math.abs(t.twists[2 * j]!));
      w.dispose();
      return most;
    };
    const tangential = await twistOf(new Vector3(1, 0, 0)), radial = await twistOf(new Vector3(0, 0, -1));
    expect(tangential).toBeGreaterThan(0.1);  // 5 cm at a radius of 10 cm: up to half a radian
    expect(radial).toBeLessThan(1e-3);
  });
});
