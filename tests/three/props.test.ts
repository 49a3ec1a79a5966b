// A prop thrown through the paper's other applications (issue 13, point 2): an ObjectCollider
// ball flying through an octopus's tentacle and through the cloth sheet pushes them aside as a hit
// would, leaves no bar inside it at any frame (30 and 60 Hz), and they settle back after it.
import { describe, expect, it } from 'vitest';
import { Mesh, SphereGeometry, Vector3 } from 'three';
import type { Tree, World } from '@pendula/core';
import { createOctopus, ObjectCollider, PendulumCloth } from '@pendula/three';
import { pendula } from '../core/helpers.js';

const R = 0.15, SPEED = 4;  // m, m/s

/** The deepest a bar (anchor to mass point) of `joints` of a tree reaches into the sphere (c, R), m. */
function depth(tree: Tree, joints: number, c: Vector3): number {
  const a = new Vector3(), b = new Vector3(), x = new Vector3();
  let worst = -Infinity;
  for (let j = 0; j < joints; j++) {
    a.fromArray(tree.jointPositions, 3 * j);
    b.fromArray(tree.tailPositions, 3 * j);
    let best = Infinity;
    for (let k = 0; k <= 40; k++) best = Math.min(best, x.copy(a).lerp(b, k / 40).distanceTo(c));
    worst = Math.max(worst, R - best);
  }
  return worst;
}

/**
 * Flies a ball from 1 m before `through` (along -z) to 1 m past it at SPEED, stepping at hz, then
 * 2 s more with the ball gone. Returns the deepest bar in it, how far the mass points went from where
 * they were, and how far they are from it at the end.
 */
function throwBall(world: World, trees: readonly Tree[], joints: (t: Tree) => number, through: Vector3, hz: number, step: (dt: number) => void) {
  const ball = new Mesh(new SphereGeometry(R));
  const start = through.clone().add(new Vector3(0, 0, 1));
  ball.position.copy(start);
  ball.updateMatrixWorld(true);
  const collider = new ObjectCollider(world, ball, { radius: R });
  const rest = trees.map((t) => Array.from(t.tailPositions));
  let deepest = -Infinity, pushed = 0;
  const moved = (): number => {
    let most = 0;
    trees.forEach((t, i) => { for (let j = 0; j < joints(t); j++) most = Math.max(most, new Vector3().fromArray(t.tailPositions, 3 * j).distanceTo(new Vector3().fromArray(rest[i]!, 3 * j))); });
    return most;
  };
  const frames = Math.round((2 / SPEED) * hz);
  for (let f = 1; f <= frames; f++) {
    ball.position.copy(start).add(new Vector3(0, 0, -2 * (f / frames)));
    ball.updateMatrixWorld(true);
    collider.update();
    step(1 / hz);
    for (const t of trees) deepest = Math.max(deepest, depth(t, joints(t), ball.position));
    pushed = Math.max(pushed, moved());
  }
  collider.dispose();
  for (let f = 0; f < 2 * hz; f++) step(1 / hz);
  return { deepest, pushed, after: moved() };
}

/** Prints a throw and checks it: under 1 mm inside the ball, pushed more than 5 cm, back within 2 mm. */
function holds(what: string, hz: number, r: { deepest: number; pushed: number; after: number }): void {
  console.log(`ball through ${what} at ${hz} Hz: deepest bar ${(r.deepest * 1e3).toFixed(2)} mm into it, pushed ${r.pushed.toFixed(3)} m, ${(r.after * 1e3).toFixed(2)} mm from its rest 2 s after`);
  expect(r.deepest, what).toBeLessThan(1e-3);
  expect(r.pushed, what).toBeGreaterThan(0.05);
  expect(r.after, what).toBeLessThan(2e-3);
}

describe('a thrown prop', () => {
  it("pushes an octopus's tentacle aside without passing through it, and it comes back", async () => {
    for (const hz of [30, 60]) {
      const world = (await pendula()).createWorld();
      const octopus = createOctopus({ world, pullEvery: [Infinity, Infinity] });
      octopus.update(1 / hz);
      const tree = octopus.rig.trees[0]!;
      const through = new Vector3().fromArray(tree.tailPositions, 3 * 9);  // joint 9: halfway down the first tentacle
      holds('a tentacle', hz, throwBall(world, [tree], (t) => t.jointCount, through, hz, (dt) => octopus.update(dt)));
      octopus.dispose();
      world.dispose();
    }
  });

  it('pushes the cloth sheet aside without passing through it, and it comes back', async () => {
    for (const hz of [30, 60]) {
      const world = (await pendula()).createWorld();
      const sheet = new PendulumCloth(world, { position: [0, 2, 0] });
      const rows = 20;  // the default sheet: the first 20 joints of each tree are its vertical chain
      world.step(1 / hz);
      holds('the cloth', hz, throwBall(world, sheet.cloth.trees, () => rows, new Vector3(0.05, 1.1, 0), hz, (dt) => sheet.update(dt)));
      sheet.dispose();
      world.dispose();
    }
  });
});
