// settle.cc: isSettled / settleTime, from the closed-form response of each joint.
#include "core.h"

namespace pdl {
namespace {

// The last time |e(t)| > band for the free response of one joint from its state, sampled at a
// step fine against both its settling time and its period; it stops as soon as the bound of
// the response from the current state is inside the band (then it stays inside for good).
double joint_settle_time(double w0, double zeta, double ts, const float* e, const float* v, double band) {
  double a = e[0], b = e[1], va = v[0], vb = v[1];
  if (!is_finite(a + b + va + vb)) return kInf;  // a broken state never settles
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

namespace {

// Coupling 'joint' (and the end of a 'tree' forecast, when no driven part is left): each joint's
// closed-form free response.
double free_settle_time(const Tree* t, int32_t joint, double band) {
  double worst = 0.0;
  const int32_t from = joint < 0 ? 0 : joint, to = joint < 0 ? t->count : joint + 1;
  for (int32_t i = from; i < to; ++i) {
    if (t->params[i].kinematic) continue;
    const double s = joint_settle_time(t->w0[i], t->params[i].damping_ratio, t->params[i].settling_time,
                                       t->err + 2 * i, t->rate + 2 * i, band);
    if (!(s <= worst)) worst = s;  // (NaN wins)
    const float* w = t->twist + 2 * i;
    if (w[0] != 0.f || w[1] != 0.f) {  // the twist: a 1D response of its own
      const pdl_JointParams& p = t->params[i];
      const float e[2] = {w[0], 0.f}, v[2] = {w[1], 0.f};
      const double st = joint_settle_time(t->w0t[i], p.twist_damping_ratio > 0.0 ? p.twist_damping_ratio : p.damping_ratio,
                                          p.twist_settling_time > 0.0 ? p.twist_settling_time : p.settling_time, e, v, band);
      if (!(st <= worst)) worst = st;
    }
  }
  return worst;
}

float largest_error(const Tree* t, int32_t joint) {
  float worst = 0.f;
  const int32_t from = joint < 0 ? 0 : joint, to = joint < 0 ? t->count : joint + 1;
  for (int32_t i = from; i < to; ++i) {
    const float* e = t->err + 2 * i;
    const float m = sqrt_f(e[0] * e[0] + e[1] * e[1]);
    if (!(m <= worst)) worst = m;  // (NaN wins: never settled)
    const float tw = abs_f(t->twist[2 * i]);
    if (!(tw <= worst)) worst = tw;
  }
  return worst;
}

bool any_driven(const Tree* t) {
  for (int32_t i = 0; i < 2 * t->count; ++i)
    if (t->drv[i] != 0.f || t->drv_rate[i] != 0.f) return true;
  return false;
}


}  // namespace

namespace {

// Every error, rate, driven part and the peak are finite.
bool finite_state(const Tree* t) {
  if (!is_finite(t->peak)) return false;
  for (int32_t i = 0; i < 2 * t->count; ++i)  // (a sum of five floats in double cannot overflow)
    if (!is_finite(double(t->err[i]) + t->rate[i] + t->drv[i] + t->drv_rate[i] + t->twist[i])) return false;
  return true;
}

}  // namespace

double tree_settle_time(const Tree* t, const pdl_WorldDef& wd, int32_t joint) {
  if (!finite_state(t)) return kInf;  // a broken state never settles (nor reports it has)
  const bool push_pending = tree_has_pushes(t);
  if (wd.coupling == PDL_COUPLING_JOINT || (!push_pending && !any_driven(t))) {
    if (push_pending) return kInf;  // a push is still to come
    return free_settle_time(t, joint, wd.tolerance * double(t->peak));
  }
  // Coupling 'tree' with driven parts or a push to come: the parents' motion drives the driven
  // parts, so forecast it. A copy of the tree is stepped with no new input at a fine step (about
  // 1/240 s) until its pushes are spent and its driven parts have faded (the deadline); from
  // there every joint is a lone free pendulum, whose settle time is closed-form.
  Tree* c = tree_clone(t);
  if (!c) return kInf;  // (out of memory: nothing is known)
  pdl_WorldDef calm_def = wd;
  calm_def.sleep = 0;
  const Wind calm{{0.f, 0.f, 0.f}, 0.0, 0.0, 0.0, 0};
  double left = 0.0;  // the longest push still to come, s
  for (int32_t i = 0; i < c->count; ++i)
    if (c->push_left[3 * i] != 0.f || c->push_left[3 * i + 1] != 0.f || c->push_left[3 * i + 2] != 0.f ||
        c->twist_left[i] != 0.f)
      if (double(c->push_time[i]) > left) left = double(c->push_time[i]);
  const double span = left + double(c->deadline) - (push_pending ? 0.0 : double(c->quiet));
  int32_t steps = int32_t(span * 240.0) + 2;
  if (steps < 2) steps = 2;
  if (steps > 100000) steps = 100000;
  const float h = float((span > 0.0 ? span : 1.0 / 240.0) / double(steps));
  float* err = static_cast<float*>(mem_alloc(sizeof(float) * size_t(steps)));
  if (!err) { tree_destroy(c); return kInf; }
  int32_t k = 0;
  for (; k < steps; ++k) {
    tree_step(c, calm_def, h, 1, calm, 0.0);
    err[k] = largest_error(c, joint);
    if (!tree_has_pushes(c) && !any_driven(c)) { ++k; break; }
  }
  const double band = wd.tolerance * double(c->peak);
  double settle = -1.0;
  const double rest = free_settle_time(c, joint, band);
  if (rest > 0.0 || !(rest >= 0.0)) settle = double(k) * double(h) + rest;
  else
    for (int32_t s = k - 1; s >= 0; --s)
      if (!(err[s] <= band)) { settle = double(s + 1) * double(h); break; }
  mem_free(err);
  tree_destroy(c);
  return settle < 0.0 ? 0.0 : settle;
}

}  // namespace pdl
