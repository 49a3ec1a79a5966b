// scenes.h: trees shared by the native suites and tools: hanging ropes, the 54-joint skeleton
// (tests/scenes/skeleton.mjs builds the same one in JavaScript) and an octopus like the paper's.
#ifndef PENDULA_TEST_SCENES_H
#define PENDULA_TEST_SCENES_H

#include <cmath>
#include <vector>

#include "pendula/pendula.h"

namespace pdltest {

// A rope hanging along -Y from its root: joint i's anchor is joint i-1's mass point. Settling
// times graded from ts at the top by `taper` per joint (1: uniform).
inline std::vector<pdl_JointDef> rope(int n, double len, double zeta, double ts, double taper = 1.0) {
  std::vector<pdl_JointDef> j(static_cast<size_t>(n));
  double t = ts;
  for (int i = 0; i < n; ++i) {
    pdl_JointDef& d = j[size_t(i)];
    pdl_DefaultJointDef(&d);
    d.parent = i - 1;
    d.tail[1] = -len;
    if (i > 0) d.offset[1] = -len;
    d.params.damping_ratio = zeta;
    d.params.settling_time = t;
    t *= taper;
  }
  return j;
}

// A character-like skeleton of 54 joints: hips (kinematic), spine, neck, head, jaw and eyes, two
// legs, two arms with five three-joint fingers each. Parents first. inertia: the spine (0.2) and
// upper arms (0.3) keep part of their world position.
inline std::vector<pdl_JointDef> skeleton(bool inertia = true) {
  std::vector<pdl_JointDef> j;
  auto add = [&](int parent, double ox, double oy, double oz, double tx, double ty, double tz, double ts, double zeta,
                 double lambda = 0.0) {
    pdl_JointDef d;
    pdl_DefaultJointDef(&d);
    d.parent = parent;
    d.offset[0] = ox; d.offset[1] = oy; d.offset[2] = oz;
    d.tail[0] = tx; d.tail[1] = ty; d.tail[2] = tz;
    d.params.settling_time = ts;
    d.params.damping_ratio = zeta;
    d.params.inertia = inertia ? lambda : 0.0;
    j.push_back(d);
    return int(j.size()) - 1;
  };
  const int hips = add(-1, 0, 0, 0, 0, 0.1, 0, 0.4, 0.7);
  j[0].params.kinematic = 1;
  int spine = hips;
  for (int k = 0; k < 3; ++k) spine = add(spine, 0, 0.1, 0, 0, 0.12, 0, 0.5, 0.5, 0.2);
  const int neck = add(spine, 0, 0.12, 0, 0, 0.08, 0, 0.4, 0.4);
  const int head = add(neck, 0, 0.08, 0, 0, 0.2, 0, 0.6, 0.35);
  add(head, 0, 0.05, 0.08, 0, -0.05, 0.05, 0.3, 0.5);  // jaw
  add(head, 0.03, 0.1, 0.08, 0, 0, 0.02, 0.2, 0.8);    // eyes
  add(head, -0.03, 0.1, 0.08, 0, 0, 0.02, 0.2, 0.8);
  add(head, 0, 0.2, 0, 0, 0.05, 0, 0.3, 0.6);           // top
  for (int side = -1; side <= 1; side += 2) {
    int leg = add(hips, 0.1 * side, 0, 0, 0, -0.45, 0, 0.7, 0.45);
    leg = add(leg, 0, -0.45, 0, 0, -0.42, 0, 0.6, 0.4);
    add(leg, 0, -0.42, 0, 0, -0.05, 0.15, 0.4, 0.5);
  }
  for (int side = -1; side <= 1; side += 2) {
    int arm = add(spine, 0.05 * side, 0.1, 0, 0.15 * side, 0, 0, 0.5, 0.5);
    arm = add(arm, 0.15 * side, 0, 0, 0.28 * side, 0, 0, 0.8, 0.3, 0.3);
    arm = add(arm, 0.28 * side, 0, 0, 0.25 * side, 0, 0, 0.7, 0.3);
    const int hand = add(arm, 0.25 * side, 0, 0, 0.08 * side, 0, 0, 0.5, 0.4);
    for (int f = 0; f < 5; ++f) {
      int finger = add(hand, 0.08 * side, 0, 0.02 * (f - 2), 0.03 * side, 0, 0, 0.3, 0.5);
      finger = add(finger, 0.03 * side, 0, 0, 0.025 * side, 0, 0, 0.3, 0.5);
      add(finger, 0.025 * side, 0, 0, 0.02 * side, 0, 0, 0.3, 0.5);
    }
  }
  return j;
}

// The paper's octopus (section 4.1), as createOctopus shapes it: a kinematic body and 8 tentacles
// of 18 bones (145 joints), each tentacle curving out and down with bones shortening by 7% each;
// settling time ts at the tentacle's root times taper per bone (1: uniform), damping zeta.
inline std::vector<pdl_JointDef> octopus(double ts = 1.2, double zeta = 0.25, double taper = 1.0) {
  std::vector<pdl_JointDef> j(1);
  pdl_DefaultJointDef(&j[0]);
  j[0].tail[1] = 0.2;
  j[0].params.kinematic = 1;
  for (int arm = 0; arm < 8; ++arm) {
    const double az = arm * 3.14159265358979 / 4;
    const double cx = std::cos(az), cz = std::sin(az);
    int parent = 0;
    double len = 0.12, t = ts;
    for (int k = 0; k < 18; ++k) {
      const double down = 0.25 + 1.1 * k / 17.0;  // the bar's angle below the horizontal
      pdl_JointDef d;
      pdl_DefaultJointDef(&d);
      d.parent = parent;
      const double dir[3] = {cx * std::cos(down), -std::sin(down), cz * std::cos(down)};
      if (k == 0) { d.offset[0] = 0.15 * cx; d.offset[1] = -0.05; d.offset[2] = 0.15 * cz; }
      else for (int c = 0; c < 3; ++c) d.offset[c] = j[size_t(parent)].tail[c];
      for (int c = 0; c < 3; ++c) d.tail[c] = len * dir[c];
      d.params.settling_time = t;
      d.params.damping_ratio = zeta;
      j.push_back(d);
      parent = int(j.size()) - 1;
      len *= 0.93;
      t *= taper;
    }
  }
  return j;
}

}  // namespace pdltest

#endif  // PENDULA_TEST_SCENES_H
