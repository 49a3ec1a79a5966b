// settle.cc: isSettled / settleTime: the closed-form response of each joint, or a forecast by stepping a copy.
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

// Whether the tree rests off its targets: gravity, or a collider it may touch.
bool rests_off_target(const Tree* t, const Contacts* cs) {
  if (t->heavy) return true;
  if (!cs) return false;
  for (int32_t k = 0; k < cs->total(); ++k)
    if ((t->collide_mask >> cs->at(k).def.group) & 1u) return true;
  return false;
}

// The largest distance of joint `joint`'s (or every joint's) error and twist from `rest` (3 per
// joint: a, b, twist).
float distance_from(const Tree* t, int32_t joint, const float* rest) {
  float worst = 0.f;
  const int32_t from = joint < 0 ? 0 : joint, to = joint < 0 ? t->count : joint + 1;
  for (int32_t i = from; i < to; ++i) {
    const float da = t->err[2 * i] - rest[3 * i], db = t->err[2 * i + 1] - rest[3 * i + 1];
    const float m = sqrt_f(da * da + db * db), tw = abs_f(t->twist[2 * i] - rest[3 * i + 2]);
    if (!(m <= worst)) worst = m;  // (NaN wins)
    if (!(tw <= worst)) worst = tw;
  }
  return worst;
}

// Every joint's error and twist (3 per joint: a, b, twist), into `out`.
void keep_state(const Tree* t, float* out) {
  for (int32_t i = 0; i < t->count; ++i) {
    out[3 * i] = t->err[2 * i];
    out[3 * i + 1] = t->err[2 * i + 1];
    out[3 * i + 2] = t->twist[2 * i];
  }
}

// A tree with gravity or colliders comes to rest where they hold it, not on its targets: the
// settle time is measured from that rest. A copy is stepped at 1/240 s with no new input (the
// colliders frozen where they are) until nothing moves (for 0.25 s every error and twist stays
// within max(kSleepAngle, band / 20) of where it was), which gives the rest; a second copy,
// stepped as far again, gives the last time it is farther from the rest than the band (tolerance
// times the peak, at least kSleepAngle). Infinity if it is still moving by more than a quarter of
// the band after every push, the deadline and four of its longest settling times.
double rest_settle_time(const Tree* t, const pdl_WorldDef& wd, int32_t joint, const Contacts* cs) {
  constexpr double kH = 1.0 / 240.0;
  constexpr int32_t kStill = 60;  // steps: 0.25 s
  const Wind calm{{0.f, 0.f, 0.f}, 0.0, 0.0, 0.0, 0};
  pdl_WorldDef calm_def = wd;
  calm_def.sleep = 0;
  // How far to look: the longest push still to come, then the deadline and four settling times.
  double longest_push = 0.0, longest_ts = 0.0;
  for (int32_t i = 0; i < t->count; ++i) {
    if (double(t->push_time[i]) > longest_push) longest_push = double(t->push_time[i]);
    const pdl_JointParams& p = t->params[i];
    if (p.kinematic) continue;
    if (p.settling_time > longest_ts) longest_ts = p.settling_time;
    if (p.twist_settling_time > longest_ts) longest_ts = p.twist_settling_time;
  }
  const double span = longest_push + double(t->deadline) + 4.0 * longest_ts;
  int64_t cap = int64_t(span / kH) + kStill + 2;
  if (cap > 100000) cap = 100000;
  // Frozen copies of the colliders: where they were at the end of the last step.
  Collider* frozen = nullptr;
  Collider** list = nullptr;
  Contacts still{nullptr, 0, cs ? cs->tree : 0};
  if (cs && cs->total() > 0) {
    const int32_t count = cs->total();
    frozen = static_cast<Collider*>(mem_alloc(sizeof(Collider) * size_t(count)));
    list = static_cast<Collider**>(mem_alloc(sizeof(Collider*) * size_t(count)));
    if (!frozen || !list) { mem_free(frozen); mem_free(list); return kInf; }
    for (int32_t k = 0; k < count; ++k) {
      frozen[k] = cs->at(k);
      for (int a = 0; a < 3; ++a) frozen[k].from_pos[a] = frozen[k].last_pos[a] = frozen[k].to_pos[a];
      frozen[k].from_rot = frozen[k].last_rot = frozen[k].to_rot;
      list[k] = frozen + k;
    }
    still = Contacts{list, count, cs->tree};
  }
  const Contacts* env = still.count > 0 ? &still : nullptr;
  const size_t n = size_t(t->count);
  float* rest = static_cast<float*>(mem_alloc(sizeof(float) * 3 * n));
  Tree* c = rest ? tree_clone(t) : nullptr;
  double settle = kInf;
  if (c) {
    // 1. To rest: windows of kStill steps, until one stays within max(kSleepAngle, band / 20)
    // of its first state (a contact's creep below the colliders' slop stays, at fine steps).
    int64_t k = 0;
    bool rested = false;
    float spread = kInf;  // of the last whole window
    while (k < cap && !rested) {
      keep_state(c, rest);
      float moved = 0.f;
      for (int32_t s = 0; s < kStill; ++s, ++k) {
        tree_step(c, calm_def, float(kH), 1, calm, 0.0, env);
        const float d = distance_from(c, -1, rest);
        if (!(d <= moved)) moved = d;
      }
      spread = moved;
      const float lim = float(wd.tolerance) * c->peak / 20.f;
      rested = !tree_has_pushes(c) && spread <= (lim > kSleepAngle ? lim : kSleepAngle);
    }
    // Still moving at the cap: taken as at rest only if it moves well within the band.
    if (!rested && spread <= float(wd.tolerance) * c->peak / 4.f && !tree_has_pushes(c)) rested = true;
    if (rested && finite_state(c)) {
      keep_state(c, rest);
      double band = wd.tolerance * double(c->peak);
      if (band < double(kSleepAngle)) band = double(kSleepAngle);
      tree_destroy(c);
      // 2. The last time it is out of the band about the rest.
      c = tree_clone(t);
      if (c) {
        int64_t last = distance_from(c, joint, rest) > band ? 0 : -1;
        for (int64_t s = 0; s < k; ++s) {
          tree_step(c, calm_def, float(kH), 1, calm, 0.0, env);
          if (!(double(distance_from(c, joint, rest)) <= band)) last = s + 1;
        }
        settle = last < 0 ? 0.0 : double(last) * kH;
      }
    }
  }
  tree_destroy(c);
  mem_free(rest);
  mem_free(frozen);
  mem_free(list);
  return settle;
}

}  // namespace

double tree_settle_time(const Tree* t, const pdl_WorldDef& wd, int32_t joint, const Contacts* cs) {
  if (!finite_state(t)) return kInf;  // a broken state never settles (nor reports it has)
  const bool push_pending = tree_has_pushes(t);
  if (rests_off_target(t, cs)) {
    if (!t->awake && !push_pending) return 0.0;  // asleep: at rest (gravity never sleeps)
    return rest_settle_time(t, wd, joint, cs);
  }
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
