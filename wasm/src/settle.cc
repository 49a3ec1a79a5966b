// settle.cc: isSettled / settleTime, from the closed-form response of each joint.
#include "core.h"

namespace pdl {
namespace {

// The last time |e(t)| > band for the free response of one joint from its state, sampled at a
// step fine against both its settling time and its period; it stops as soon as the bound of
// the response from the current state is inside the band (then it stays inside for good).
double joint_settle_time(double w0, double zeta, double ts, const float* e, const float* v, double band) {
  double a = e[0], b = e[1], va = v[0], vb = v[1];
  if (a == 0.0 && b == 0.0 && va == 0.0 && vb == 0.0) return 0.0;
  if (!(band > 0.0)) return kInf;
  double step = ts / 400.0;
  if (zeta < 1.0) {
    const double period = 2.0 * kPi / (w0 * sqrt_d((1.0 - zeta) * (1.0 + zeta)));
    if (period / 100.0 < step) step = period / 100.0;
  }
  const TransitionD m = exact_transition_d(w0, zeta, step);
  double t = 0.0, last = -1.0;
  if (a * a + b * b > band * band) last = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double ba = response_bound(w0, zeta, a, va), bb = response_bound(w0, zeta, b, vb);
    if (ba * ba + bb * bb <= band * band) break;
    const double a1 = m.p00 * a + m.p01 * va, va1 = m.p10 * a + m.p11 * va;
    const double b1 = m.p00 * b + m.p01 * vb, vb1 = m.p10 * b + m.p11 * vb;
    a = a1; va = va1; b = b1; vb = vb1;
    t += step;
    if (a * a + b * b > band * band) last = t;
  }
  return last < 0.0 ? 0.0 : last + step;  // the crossing lies within one sample after `last`
}

}  // namespace

double tree_settle_time(const Tree* t, const pdl_WorldDef& wd, int32_t joint) {
  for (int32_t i = 0; i < 3 * t->count; ++i)
    if (t->push_left[i] != 0.f) return kInf;  // a push is still to come
  const double band = wd.tolerance * double(t->peak);
  double worst = 0.0;
  const int32_t from = joint < 0 ? 0 : joint, to = joint < 0 ? t->count : joint + 1;
  for (int32_t i = from; i < to; ++i) {
    if (t->params[i].kinematic) continue;
    const double s = joint_settle_time(t->w0[i], t->params[i].damping_ratio, t->params[i].settling_time,
                                       t->err + 2 * i, t->rate + 2 * i, band);
    if (s > worst) worst = s;
  }
  return worst;
}

}  // namespace pdl
