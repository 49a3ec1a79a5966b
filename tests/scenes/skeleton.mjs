// A character-like skeleton of 54 joints, parents first, shared by the soak script and the
// snapshot tests (wasm/tests/snapshot_test.cc builds the same one in C++): hips (kinematic),
// spine, neck, head with jaw, eyes and top, two legs, two arms with five three-joint fingers each.

/**
 * @param {{ inertia?: boolean, parentForearms?: boolean, bend?: number }} [options]
 *   inertia: the spine (0.2) and upper arms (0.3) keep part of their world position;
 *   parentForearms: the forearms' targets ride their parents ('parent' target space);
 *   bend: added to joint 20's offset x (a structurally different twin for refusals).
 */
export function skeleton54({ inertia = false, parentForearms = false, bend = 0 } = {}) {
  const j = [];
  const add = (parent, offset, tail, settlingTime, dampingRatio, extra = {}) => {
    j.push({ parent, offset, tail, settlingTime, dampingRatio, ...extra });
    return j.length - 1;
  };
  const hips = add(-1, [0, 0, 0], [0, 0.1, 0], 0.4, 0.7, { kinematic: true });
  let spine = hips;
  for (let k = 0; k < 3; k++) spine = add(spine, [0, 0.1, 0], [0, 0.12, 0], 0.5, 0.5, inertia ? { inertia: 0.2 } : {});
  const neck = add(spine, [0, 0.12, 0], [0, 0.08, 0], 0.4, 0.4);
  const head = add(neck, [0, 0.08, 0], [0, 0.2, 0], 0.6, 0.35);
  add(head, [0, 0.05, 0.08], [0, -0.05, 0.05], 0.3, 0.5);
  add(head, [0.03, 0.1, 0.08], [0, 0, 0.02], 0.2, 0.8);
  add(head, [-0.03, 0.1, 0.08], [0, 0, 0.02], 0.2, 0.8);
  add(head, [0, 0.2, 0], [0, 0.05, 0], 0.3, 0.6);
  for (const side of [-1, 1]) {
    let leg = add(hips, [0.1 * side, 0, 0], [0, -0.45, 0], 0.7, 0.45);
    leg = add(leg, [0, -0.45, 0], [0, -0.42, 0], 0.6, 0.4);
    add(leg, [0, -0.42, 0], [0, -0.05, 0.15], 0.4, 0.5);
  }
  for (const side of [-1, 1]) {
    let arm = add(spine, [0.05 * side, 0.1, 0], [0.15 * side, 0, 0], 0.5, 0.5);
    arm = add(arm, [0.15 * side, 0, 0], [0.28 * side, 0, 0], 0.8, 0.3, inertia ? { inertia: 0.3 } : {});
    arm = add(arm, [0.28 * side, 0, 0], [0.25 * side, 0, 0], 0.7, 0.3, parentForearms ? { targetSpace: 'parent' } : {});
    const hand = add(arm, [0.25 * side, 0, 0], [0.08 * side, 0, 0], 0.5, 0.4);
    for (let f = 0; f < 5; f++) {
      let finger = add(hand, [0.08 * side, 0, 0.02 * (f - 2)], [0.03 * side, 0, 0], 0.3, 0.5);
      finger = add(finger, [0.03 * side, 0, 0], [0.025 * side, 0, 0], 0.3, 0.5);
      add(finger, [0.025 * side, 0, 0], [0.02 * side, 0, 0], 0.3, 0.5);
    }
  }
  j[20].offset = [j[20].offset[0] + bend, j[20].offset[1], j[20].offset[2]];
  return j;
}
