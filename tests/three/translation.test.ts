// PendulumRig with an animated translation below the skeleton's root (a hips' bob under an armature
// root joint, as Blender's glTF exports and VRM avatars have): the rig feeds it to the trees
// (tree.localOffsets), so the pose follows three.js's own, and inertia feels the bob. Before, only
// the roots' positions were read and such a body stood still in the trees.
import { describe, expect, it } from 'vitest';
import { AnimationClip, AnimationMixer, VectorKeyframeTrack, Vector3 } from 'three';
import { PendulumRig } from '@pendula/three';
import { pendula } from '../core/helpers.js';
import { skinnedColumn } from './fixtures.js';

/** bone1 (the "hips") bobbing 8 cm sideways and 3 cm up and down, 1.2 s a cycle. */
function bobClip(rest: Vector3): AnimationClip {
  const times: number[] = [], values: number[] = [];
  for (let k = 0; k <= 36; k++) {
    const t = (1.2 * k) / 36, a = (2 * Math.PI * k) / 36;
    times.push(t);
    values.push(rest.x + 0.08 * Math.sin(a), rest.y + 0.03 * Math.sin(2 * a), rest.z);
  }
  return new AnimationClip('bob', 1.2, [new VectorKeyframeTrack('bone1.position', times, values)]);
}

describe('PendulumRig: animated translations below the root', () => {
  for (const inertia of [0, 1]) {
    it(`puts every joint where three.js does${inertia ? ', and inertia feels the bob (the rope swings)' : ''}`, async () => {
      const world = (await pendula()).createWorld({ sleep: false });
      const { mesh, bones } = skinnedColumn(5, 0.2);
      const rig = new PendulumRig(world, mesh, { defaults: { inertia, settlingTime: 0.6, dampingRatio: 0.3 } });
      const mixer = new AnimationMixer(mesh);
      mixer.clipAction(bobClip(bones[1]!.position.clone())).play();
      const tree = rig.trees[0]!;
      let far = 0, swing = 0;
      const at = new Vector3();
      for (let f = 0; f < 120; f++) {
        mixer.update(1 / 60);
        rig.update(1 / 60);
        mesh.updateMatrixWorld(true);
        // The joint of the bobbing bone, and (with no inertia, nothing deviates) every joint.
        for (let j = 1; j < (inertia ? 2 : 5); j++) far = Math.max(far, bones[j]!.getWorldPosition(at).distanceTo(new Vector3().fromArray(tree.jointPositions, 3 * j)));
        for (let j = 0; j < 5; j++) swing = Math.max(swing, Math.hypot(tree.errors[2 * j]!, tree.errors[2 * j + 1]!));
      }
      console.log(`inertia ${inertia}: largest joint distance from three.js's bones ${far.toExponential(2)} m, largest swing ${swing.toFixed(4)} rad`);
      expect(far).toBeLessThan(1e-6);
      if (inertia) expect(swing).toBeGreaterThan(0.05);
      else expect(swing).toBe(0);
      world.dispose();
    });
  }
});
