// A Vector3 and a Quaternion cost no allocation per call (issue 15, point 8). A file of its own:
// V8 boxes the doubles it reads at a property load that has seen more than four object shapes
// (megamorphic), as gameloop.test.ts's sweep of literals and partial objects makes the core's.
import { describe, expect, it } from 'vitest';
import { allocationsDuring } from '../allocations.js';
import { pendula, Quaternion, Vector3 } from './helpers.js';

describe('vectors and quaternions as three.js gives them', () => {
  it('allocates nothing per call for a Vector3 or a Quaternion', async () => {
    const world = (await pendula()).createWorld();
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -0.5, 0] }, { parent: 0, tail: [0, -0.5, 0] }] });
    tree.perturb(1, [0.2, 0, 0]);  // arrays too, as the adapter passes them
    const v = new Vector3(0.01, 0, 0), q = new Quaternion();
    const frame = (): void => {
      tree.setRootTransform(v, q);
      tree.perturb(1, v);
      world.step(1 / 60);
    };
    // As in rig.test.ts: up to 3 measurements (code V8 optimises late boxes doubles for a while);
    // under 1 byte per call, where one object per call would be over 16.
    let found = await allocationsDuring(frame, 10000);
    for (let i = 1; i < 3 && found.bytes >= 10000; i++) found = await allocationsDuring(frame, 10000);
    expect(found.bytes, found.stacks.join('\n')).toBeLessThan(10000);
    world.dispose();
  });
});
