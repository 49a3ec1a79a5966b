// Anatomical limits through the adapter and the API (issue 13, point 3): a rig's bone stays in its
// cone about its rest pose however hard it is hit; bad limits are refused by name.
import { describe, expect, it } from 'vitest';
import { Quaternion, Vector3 } from 'three';
import { PendulumRig } from '@pendula/three';
import { pendula, thrown } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

describe('limits', () => {
  it('keep a hit bone within its cone about its rest pose (the rig sets limitRest), in both target spaces', async () => {
    for (const [targetSpace, limit] of [['world', 0.25], ['parent', 0.25], ['world', Math.PI]] as const) {
      const w = (await pendula()).createWorld();
      const { mesh, bones } = skinnedColumn(4, 0.5);
      bones[2]!.quaternion.setFromAxisAngle(new Vector3(0, 0, 1), 0.4);  // a rest pose that is not the identity
      mesh.updateMatrixWorld(true);
      const rest = bones[2]!.quaternion.clone();
      const rig = new PendulumRig(w, mesh, { defaults: { targetSpace }, bones: { bone2: { limitSwing: [limit, limit] } } });
      const { tree, joint } = rig.treeJointOf(bones[2]!)!;
      expect(Array.from(tree.getJointParams(joint).limitRest, (x) => Math.fround(x))).toEqual(rest.toArray().map((x) => Math.fround(x)));
      const bar = new Vector3(0, 0.5, 0), a = new Vector3(), b = new Vector3(), rel = new Quaternion();
      let worst = 0, reached = 0;
      for (let f = 0; f < 90; f++) {
        if (f === 2) rig.hitBone(bones[3]!, [0.8, 0, 0.3]);  // hard: unlimited the bone swings far
        rig.update(1 / 60);
        rel.copy(bones[2]!.quaternion);
        a.copy(bar).applyQuaternion(rel);
        b.copy(bar).applyQuaternion(rest);
        const angle = a.angleTo(b);
        worst = Math.max(worst, angle - limit);
        reached = Math.max(reached, angle);
      }
      if (limit === Math.PI) {  // the control: unlimited, the same hit swings it well past the cone
        expect(reached).toBeGreaterThan(0.4);
      } else {
        expect(worst, targetSpace).toBeLessThan(Math.PI / 180);  // 1 degree
        expect(reached, targetSpace).toBeGreaterThan(0.2);
      }
      w.dispose();
    }
  });

  it('are refused by name', async () => {
    const w = (await pendula()).createWorld();
    const joints = [{ parent: -1, tail: [0, -0.5, 0] }];
    const e = thrown(() => w.addTree({ joints: [{ ...joints[0]!, limitSwing: [0.3, 0] }] }));
    expect([e.code, e.message]).toEqual(['OUT_OF_RANGE', 'joints[0].limitSwing[1] must be in [0.001, 3.141592653589793] rad, got 0']);
    expect(thrown(() => w.addTree({ joints: [{ ...joints[0]!, limitSwing: 0.3 as never }] })).field).toBe('joints[0].limitSwing');
    expect(thrown(() => w.addTree({ joints: [{ ...joints[0]!, limitRest: [0, 0, 0, 0] }] })).field).toBe('joints[0].limitRest');
    expect(w.treeCount).toBe(0);
    w.dispose();
  });
});
