// The scene the worker runs, in a module of its own so that a test can run it in Node too and
// compare (the core is deterministic: a worker in any browser steps to the same bits).

/** Joints of a 2 m rope of `segments` bars hanging from its first joint. */
export function ropeJoints(segments = 8) {
  const length = 2 / segments;
  return Array.from({ length: segments }, (_, i) => ({
    parent: i - 1,
    offset: [0, i === 0 ? 0 : -length, 0],
    tail: [0, -length, 0],
    settlingTime: 1.2,
    dampingRatio: 0.3,
  }));
}

/** Adds the rope to a world, anchored 2 m up; returns its tree. */
export function addRope(world, segments = 8) {
  return world.addTree({ joints: ropeJoints(segments), rootPosition: [0, 2, 0] });
}

/** The first frame's push: 40 cm sideways on the sixth segment, over a tenth of a second. */
export const FIRST_HIT = { joint: 5, push: [0.4, 0, 0], duration: 0.1 };
