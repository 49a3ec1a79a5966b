// The inertial frame (issue 14's `center`, in the core as tree.setInertialFrame and in the adapter
// as PendulumRig's `inertialFrame`): inertia holds the mass points still in a moving object, so
// its motion drags nothing; choosing another frame mid-run moves nothing; bad values are refused
// by name and change nothing.
import { describe, expect, it } from 'vitest';
import { Group, Object3D } from 'three';
import { PendulumRig } from '@pendula/three';
import { pendula, thrown } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

/** A column rig with inertia 1 under a holder that moves and turns; the largest swing error over 1 s. */
async function carried(frame: 'holder' | 'none' | 'late'): Promise<number> {
  const w = (await pendula()).createWorld();
  const { mesh } = skinnedColumn(4, 0.5);
  const holder = new Group();
  holder.add(mesh);
  holder.updateMatrixWorld(true);
  const rig = new PendulumRig(w, mesh, { defaults: { inertia: 1 }, rootKinematic: true, inertialFrame: frame === 'holder' ? holder : null });
  let most = 0;
  for (let f = 1; f <= 60; f++) {
    if (frame === 'late' && f === 30) {
      // The holder put 5 m away (a teleport), then chosen: from there its motion drags nothing.
      holder.position.set(5, 0, 0);
      holder.updateMatrixWorld(true);
      rig.teleport();
      rig.inertialFrame = holder;
    }
    if (frame === 'late' && f < 30) { rig.update(1 / 60); continue; }  // still, until the frame is chosen
    const t = f / 60;
    holder.position.x += 0.02 * Math.sin(8 * t);
    holder.rotation.set(0, 0.6 * Math.sin(3 * t), 0.2 * Math.sin(5 * t));
    holder.updateMatrixWorld(true);
    rig.update(1 / 60);
    const e = rig.trees[0]!.errors;
    for (let j = 0; j < rig.trees[0]!.jointCount; j++) most = Math.max(most, Math.hypot(e[2 * j]!, e[2 * j + 1]!));
  }
  w.dispose();
  return most;
}

describe('an inertial frame', () => {
  it("carries a rig's held mass points: a moving, turning holder drags nothing", async () => {
    const holder = await carried('holder'), none = await carried('none'), late = await carried('late');
    console.log(`a column with inertia 1 in a moving holder: largest error ${none.toFixed(3)} rad in the world, ${holder.toExponential(2)} in the holder, ${late.toExponential(2)} with the holder chosen mid-run`);
    expect(none).toBeGreaterThan(0.05);
    expect(holder).toBeLessThan(1e-4);
    expect(late).toBeLessThan(1e-4);
  });

  it('is refused by name when it is not one, and nothing changes', async () => {
    const w = (await pendula()).createWorld();
    const { mesh } = skinnedColumn(2, 0.5);
    expect(thrown(() => new PendulumRig(w, mesh, { inertialFrame: 5 as never })).message).toBe('PendulumRig: inertialFrame must be an Object3D or null, got 5');
    const rig = new PendulumRig(w, mesh);
    const frame = new Object3D();
    rig.inertialFrame = frame;
    const e = thrown(() => { rig.inertialFrame = {} as never; });
    expect([e.code, e.field]).toEqual(['INVALID_ARGUMENT', 'inertialFrame']);
    expect(rig.inertialFrame).toBe(frame);
    const tree = rig.trees[0]!;
    expect(thrown(() => tree.setInertialFrame([Number.NaN, 0, 0], [0, 0, 0, 1])).field).toBe('position[0]');
    expect(thrown(() => tree.setInertialFrame([0, 0, 0], [0, 0, 0, 0])).field).toBe('rotation');
    expect(thrown(() => tree.setInertialFrame([0, 0, 0], [0, 0, 0, 1], 'yes' as never)).field).toBe('teleport');
    rig.inertialFrame = null;
    expect(rig.inertialFrame).toBe(null);
    w.dispose();
  });
});
