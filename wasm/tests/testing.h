// testing.h: shared helpers of the native suites (single pendulums, measured settling times).
#ifndef PENDULA_TESTING_H
#define PENDULA_TESTING_H

#include <cmath>
#include <vector>

#include "pendula/world.h"

namespace pdltest {

inline pdl_WorldDef world_def(int integrator = PDL_INTEGRATOR_EXACT, int settling = PDL_SETTLING_EXACT) {
  pdl_WorldDef d;
  pdl_DefaultWorldDef(&d);
  d.integrator = integrator;
  d.settling = settling;
  return d;
}

// One hanging pendulum: anchor at the origin, bar [0, -length, 0].
inline pdl_JointDef pendulum(double ts, double zeta, double length = 0.5) {
  pdl_JointDef j;
  pdl_DefaultJointDef(&j);
  j.tail[1] = -length;
  j.params.settling_time = ts;
  j.params.damping_ratio = zeta;
  return j;
}

inline double swing_angle(const pendula::Tree& t, int joint = 0) {
  const pendula::FloatSpan e = t.errors();
  return std::hypot(double(e[2 * joint]), double(e[2 * joint + 1]));
}

// |e| after each step of dt, for `steps` steps, after a sideways push of the mass point
// at the start of the first step. e0 is the angle of the push: atan(push / length).
struct Trajectory {
  std::vector<double> angle;  // angle[k] at t = (k + 1) dt
  double dt = 0, e0 = 0;
};

inline Trajectory push_and_record(const pdl_WorldDef& wd, double ts, double zeta, double dt, double duration,
                                  double push = 0.1, double length = 0.5) {
  pendula::World world(wd);
  const pdl_JointDef j = pendulum(ts, zeta, length);
  pendula::Tree tree = world.add_tree(&j, 1);
  tree.perturb(0, push, 0, 0);
  Trajectory tr;
  tr.dt = dt;
  tr.e0 = std::atan2(push, length);
  const int steps = int(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    world.step(dt);
    tr.angle.push_back(swing_angle(tree));
  }
  return tr;
}

// The last time |e| is above tol * e0, interpolated linearly between the samples around it
// (the sample before the push is e0 itself, at t = 0).
inline double measured_settling(const Trajectory& tr, double tol) {
  const double band = tol * tr.e0;
  double prev_t = 0, prev = tr.e0, last = 0;
  for (size_t k = 0; k < tr.angle.size(); ++k) {
    const double t = double(k + 1) * tr.dt, a = tr.angle[k];
    if (prev > band && a <= band) last = prev_t + tr.dt * (prev - band) / (prev - a);
    prev_t = t;
    prev = a;
  }
  return last;
}

}  // namespace pdltest

#endif  // PENDULA_TESTING_H
