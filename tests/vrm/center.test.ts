// A VRM spring's `center` (issue 14, point 1): its tails move in that node's space, so the node's
// motion drags nothing. PendulaVRM makes it the rig's inertial frame: a strand whose center is the
// root it hangs from stays on its rest pose in that root however the root moves and turns, where
// the same strand without a center trails the motion.
import { describe, expect, test } from 'vitest';
import { Vector3, type Object3D } from 'three';
import { loadPendula } from '@pendula/core';
import { PendulaVRM } from '@pendula/vrm';
import { parseJSON, strandJSON } from './synthetic.js';

/** The strand's tip direction against where it would be rigid in its root, degrees, largest over 2 s; and the warnings. */
async function swing(center: boolean): Promise<{ most: number; warnings: readonly string[] }> {
  const gltf = await parseJSON(strandJSON({ n: 3, center }), false);
  const root = gltf.scene.getObjectByName('root')!;
  const first = gltf.scene.getObjectByName('strand0')!, end: Object3D = gltf.scene.getObjectByName('strand_end')!;
  const world = (await loadPendula()).createWorld({ coupling: 'joint' });
  const springs = new PendulaVRM(world, gltf as never);
  const dt = 1 / 60, down = new Vector3(), tip = new Vector3();
  let most = 0;
  for (let k = 1; k <= 120; k++) {
    const t = k * dt;
    root.position.set(0, 1.5 + 0.1 * Math.sin(2 * Math.PI * 2 * t), 0.4 * Math.sin(2 * Math.PI * 1.3 * t));  // (away from the file's ball)
    root.rotation.set(0, 0.8 * Math.sin(2 * Math.PI * 0.6 * t), 0.3 * Math.sin(2 * Math.PI * 0.9 * t));
    root.updateMatrixWorld(true);
    springs.update(dt);
    tip.copy(end.getWorldPosition(new Vector3())).sub(first.getWorldPosition(new Vector3())).normalize();
    down.set(0, -1, 0).applyQuaternion(root.quaternion);  // rigid in the root: straight down in it
    most = Math.max(most, (Math.acos(Math.min(1, tip.dot(down))) * 180) / Math.PI);
  }
  const warnings = springs.warnings;
  world.dispose();
  return { most, warnings };
}

describe('a VRM spring with a center', () => {
  test('does not trail its center: the strand stays on its rest pose in the root it hangs from', async () => {
    const centred = await swing(true), free = await swing(false);
    console.log(`strand under a root moving 0.4 m and turning 0.8 rad: largest swing off its rest in the root, with center ${centred.most.toFixed(4)} deg, without ${free.most.toFixed(1)} deg`);
    expect(centred.warnings).toEqual([]);  // modelled: no warning
    expect(centred.most).toBeLessThan(0.01);
    expect(free.most).toBeGreaterThan(10);
  });
});
