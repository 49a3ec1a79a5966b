// step.cc: one step of a tree: pose, perturbation, integration, outputs.
//
// Frames of joint i (rotations are world space, positions relative to the tree's root position):
//   W_i = W_parent * q_i                  the animated frame (q_i: the animated local rotation)
//   F_i = W_i ('world', the paper) or D_parent * q_i ('parent')     the target frame
//   G_i = F_i * rest_i                    the frame in which the bar at rest is +Y
//   D_i = G_i * swing(e_i) * rest_i^-1 = F_i * (rest_i swing(e_i) rest_i^-1)   the deviated frame
// A root's parent frame is the root transform. The anchor of joint i is its deviated joint
// position A_i = A_parent + D_parent * offset_i, its mass point B_i = A_i + L_i * G_i bar(e_i).
#include "core.h"
#include "swing.h"

namespace pdl {
namespace {

// Keeps |e| <= max_angle; at the limit the outward part of the rate is removed.
inline void clamp_swing(float max_angle, float* a, float* b, float* va, float* vb) {
  const float th2 = *a * *a + *b * *b;
  if (th2 <= max_angle * max_angle) return;
  if (max_angle <= 0.f) { *a = *b = *va = *vb = 0.f; return; }
  const float k = max_angle / sqrt_f(th2);
  *a *= k;
  *b *= k;
  const float ra = *a / max_angle, rb = *b / max_angle;  // unit radial direction
  const float vr = *va * ra + *vb * rb;
  if (vr > 0.f) { *va -= vr * ra; *vb -= vr * rb; }
}

// Below this an error or a rate is exactly zero: keeps subnormals out of the arithmetic
// (1e-30 rad is no motion at any scale).
constexpr float kFlush = 1e-30f;
inline float flush(float x) { return (x < kFlush && x > -kFlush) ? 0.f : x; }

inline void integrate(Tree* t, const pdl_WorldDef& wd, int32_t i, float h, float* a, float* b,
                      float* va, float* vb) {
  const pdl_JointParams& p = t->params[i];
  if (wd.integrator == PDL_INTEGRATOR_EXACT) {
    if (t->phi_h[i] != h) {
      t->phi[i] = exact_transition(t->w0[i], p.damping_ratio, h);
      t->phi_h[i] = h;
    }
    const Transition m = t->phi[i];
    const float a1 = m.p00 * *a + m.p01 * *va, va1 = m.p10 * *a + m.p11 * *va;
    const float b1 = m.p00 * *b + m.p01 * *vb, vb1 = m.p10 * *b + m.p11 * *vb;
    *a = a1; *va = va1; *b = b1; *vb = vb1;
  } else {
    if (t->verlet_h[i] != h) {
      t->verlet_n[i] = verlet_substeps(t->w0[i], h);
      t->verlet_h[i] = h;
    }
    const float w0 = float(t->w0[i]), zeta = float(p.damping_ratio);
    verlet_step(w0, zeta, h, t->verlet_n[i], a, va);
    verlet_step(w0, zeta, h, t->verlet_n[i], b, vb);
  }
  *a = flush(*a); *b = flush(*b); *va = flush(*va); *vb = flush(*vb);
}

}  // namespace

// substeps == 0 poses the tree (outputs from the current state) without advancing it.
void tree_step(Tree* t, const pdl_WorldDef& wd, float h, int32_t substeps) {
  const int32_t n = t->count;
  const Q4 root = t->root_rotation;
  const int32_t passes = substeps > 0 ? substeps : 1;
  for (int32_t s = 0; s < passes; ++s) {
    const bool advance = substeps > 0;
    const bool last = s == passes - 1;
    for (int32_t i = 0; i < n; ++i) {
      const int32_t p = t->parent[i];
      const pdl_JointParams& prm = t->params[i];
      const float* in = t->local_in + 4 * i;
      const Q4 q = qnormalize(qload(in));
      Q4 wp = root, dp = root;
      V3 ap{0.f, 0.f, 0.f};
      bool parent_deviated = false;
      if (p >= 0) {
        wp = qload(t->anim_rot + 4 * p);
        dp = qload(t->dev_rot + 4 * p);
        ap = vload(t->dev_pos + 3 * p);
        parent_deviated = t->deviated[p] != 0;
      }
      const Q4 w = qmul(wp, q);
      const V3 anchor = add(ap, qrot(dp, vload(t->offset + 3 * i)));
      const bool parent_space = prm.target_space == PDL_SPACE_PARENT;
      const Q4 f = parent_space ? qmul(dp, q) : w;
      const Q4 rest = qload(t->rest + 4 * i);
      const Q4 g = qmul(f, rest);
      const float len = t->tail_length[i];

      float a = t->err[2 * i], b = t->err[2 * i + 1];
      float va = t->rate[2 * i], vb = t->rate[2 * i + 1];
      float* pend = t->pending + 3 * i;
      if (prm.kinematic) {
        a = b = va = vb = 0.f;
        pend[0] = pend[1] = pend[2] = 0.f;
      } else if (advance) {
        if (s == 0 && (pend[0] != 0.f || pend[1] != 0.f || pend[2] != 0.f)) {
          // Son pursuit on the joint's own mass: B3 = B1 + delta; the error becomes the swing
          // that points the bar from the anchor A1 at B3 (the paper's error + angle(A1B1, A1B3)).
          const V3 b1 = add(anchor, mul(qrot(g, swing_bar(a, b)), len));
          const V3 d = sub(add(b1, vload(pend)), anchor);
          if (length(d) > 1e-6f * len) swing_error(qrot(qconj(g), d), &a, &b);
          pend[0] = pend[1] = pend[2] = 0.f;
          clamp_swing(float(prm.max_angle), &a, &b, &va, &vb);
        }
        integrate(t, wd, i, h, &a, &b, &va, &vb);
        clamp_swing(float(prm.max_angle), &a, &b, &va, &vb);
      }
      t->err[2 * i] = a; t->err[2 * i + 1] = b;
      t->rate[2 * i] = va; t->rate[2 * i + 1] = vb;

      const bool zero = a == 0.f && b == 0.f;
      // S = rest swing rest^-1, the swing in the joint's own frame; D = F S.
      const Q4 sj = zero ? qidentity() : qmul(qmul(rest, swing_rotation(a, b)), qconj(rest));
      const Q4 dev = zero ? f : qmul(f, sj);
      qstore(t->anim_rot + 4 * i, w);
      qstore(t->dev_rot + 4 * i, dev);
      vstore(t->dev_pos + 3 * i, anchor);
      t->deviated[i] = (parent_deviated || !zero) ? 1 : 0;
      if (!last) continue;

      // Output local rotation D_parent^-1 D_i. When the parent frame is the animated one (or the
      // target rides on it) this is q S, and q itself, verbatim, when the error is zero: the
      // animation plays bit for bit with no delay.
      float* out = t->local_out + 4 * i;
      if (parent_space || !parent_deviated) {
        if (zero) { out[0] = in[0]; out[1] = in[1]; out[2] = in[2]; out[3] = in[3]; }
        else qstore(out, qmul(q, sj));
      } else {
        qstore(out, qmul(qconj(dp), dev));
      }
      const V3 tip = add(anchor, mul(qrot(g, swing_bar(a, b)), len));
      const double* r = t->root_position;
      float* jp = t->joint_pos + 3 * i;
      float* tp = t->tail_pos + 3 * i;
      jp[0] = float(r[0] + double(anchor.x)); jp[1] = float(r[1] + double(anchor.y));
      jp[2] = float(r[2] + double(anchor.z));
      tp[0] = float(r[0] + double(tip.x)); tp[1] = float(r[1] + double(tip.y));
      tp[2] = float(r[2] + double(tip.z));
    }
  }
}

}  // namespace pdl
