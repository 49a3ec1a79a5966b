// step.cc: one step of a tree, the paper's final workflow (section 3.3.3) in two linear passes.
//
// Frames of joint i (rotations world space, positions relative to the tree's root position):
//   W_i = W_parent * q_i                  the animated frame (q_i: the animated local rotation)
//   F_i = W_i ('world', the paper) or D_parent * q_i ('parent')     the target frame
//   G_i = F_i * rest_i                    the frame in which the bar at rest is +Y
//   D_i = G_i * swing(e_i) * rest_i^-1 = F_i * (rest_i swing(e_i) rest_i^-1)   the deviated frame
// A root's parent frame is the root transform. The anchor of joint i is its deviated joint
// position A_i = A_parent + D_parent * offset_i, its mass point B_i = A_i + L_i * G_i bar(e_i).
//
// Each substep:
//  1. Pre-pose: this frame's animation with the last errors: W, D1, A1, B1. A joint with inertia
//     lambda > 0 holds its mass between B1 and where it was at the end of the last step.
//  2. Son pursuit, bottom-up (a backward FABRIK pass): a pushed joint's mass goes B1 -> B3 =
//     B1 + delta, its bar turns about A1 onto B3, and its anchor is pulled onto the line A1B3 with
//     |A3B3| = L: the pull A3 - A1 = unit(A1B3) (|A1B3| - L) perturbs the parent at the point
//     where the joint attaches, and so on up to a root or kinematic joint, which absorbs it. A
//     joint's own push and its children's pulls (combined by `aggregate`) add up.
//  3. Father pursuit, top-down, with integration: each joint's mass is held where step 2 left it,
//     its anchor goes where the parent now puts it (A2), the bar A2 -> mass gives the error, then
//     the springs integrate and the joint's new frame moves its children in turn.
// `iterations` > 1 repeats 2 and 3 (without integrating) on what the pushes have not reached yet.
#include "core.h"
#include "swing.h"

namespace pdl {
namespace {

// Keeps |e| <= max_angle; at the limit the outward part of the rate is removed. d and dv (2 each,
// or null): the driven part of e and of its rate (coupling 'tree'), scaled and cut alike.
inline void clamp_swing(float max_angle, float* a, float* b, float* va, float* vb, float* d = nullptr,
                        float* dv = nullptr) {
  const float th2 = *a * *a + *b * *b;
  if (th2 <= max_angle * max_angle) return;
  if (max_angle <= 0.f) {
    *a = *b = *va = *vb = 0.f;
    if (d) d[0] = d[1] = dv[0] = dv[1] = 0.f;
    return;
  }
  const float k = max_angle / sqrt_f(th2);
  *a *= k;
  *b *= k;
  const float ra = *a / max_angle, rb = *b / max_angle;  // unit radial direction
  const float vr = *va * ra + *vb * rb;
  if (vr > 0.f) { *va -= vr * ra; *vb -= vr * rb; }
  if (!d) return;
  d[0] *= k;
  d[1] *= k;
  const float dr = dv[0] * ra + dv[1] * rb;
  if (dr > 0.f) { dv[0] -= dr * ra; dv[1] -= dr * rb; }
}

// An anatomical limit (limit_swing, limit_rest): the bar stays in the elliptical cone of
// half-angles limit_swing about the rest axes of L = D_parent limit_rest, the parent's output frame
// turned by the joint's rest rotation, whatever the target space. The edge is soft: over the outer
// kSoftZone of the cone (in its normalised radius) the rate's outward part is braked evenly to stop
// at the edge, with no jump; a joint still past the edge (a push's jump) is put back on it
// (radially, in the cone's coordinates) and loses its outward rate: an inelastic stop.
constexpr float kSoftZone = 0.15f;
// (Out of line: a rare path, kept out of the forward pass's loop.)
// (The error and rate go in and out by value: taking their addresses in the forward pass's loop
// cost 13% of the octopus's step, even with no limit.)
struct ErrorRate { float a, b, va, vb; };
__attribute__((noinline)) ErrorRate limit_swing(const JointLimit& prm, Q4 dp, Q4 f, const float* axes, float h, ErrorRate in) {
  float* a = &in.a;
  float* b = &in.b;
  float* va = &in.va;
  float* vb = &in.vb;
  const V3 X = vload(axes), Y = vload(axes + 3), Z = vload(axes + 6);
  auto in_frame = [&](V3 g) { return add(add(mul(X, g.x), mul(Y, g.y)), mul(Z, g.z)); };  // G -> the joint's frame
  auto to_axes = [&](V3 v) { return V3{dot(v, X), dot(v, Y), dot(v, Z)}; };             // the joint's frame -> G
  const Q4 l = qmul(dp, prm.rest);
  const Q4 lf = qmul(qconj(l), f);  // F in L
  float la, lb;
  swing_error(to_axes(qrot(lf, in_frame(swing_bar_f(*a, *b)))), &la, &lb);
  const float ua = la * prm.inv[0], ub = lb * prm.inv[1];
  const float r2 = ua * ua + ub * ub;
  if (!(r2 > (1.f - kSoftZone) * (1.f - kSoftZone))) return in;
  const float rho = sqrt_f(r2);
  // The cone point a little farther out along its radius, in F: the outward direction there.
  float oa, ob;
  swing_error(to_axes(qrot(qconj(lf), in_frame(swing_bar_f(la * 1.01f, lb * 1.01f)))), &oa, &ob);
  float na = *a, nb = *b;
  if (rho > 1.f) {
    swing_error(to_axes(qrot(qconj(lf), in_frame(swing_bar_f(la / rho, lb / rho)))), &na, &nb);
    oa -= na; ob -= nb;
  } else {
    oa -= *a; ob -= *b;
  }
  const float o2 = oa * oa + ob * ob;
  *a = na;
  *b = nb;
  if (!(o2 > 0.f)) return in;
  const float q = 1.f / sqrt_f(o2), ia = oa * q, ib = ob * q;  // outward, in F's error coordinates
  const float vout = *va * ia + *vb * ib;
  if (!(vout > 0.f)) return in;
  // In the zone: the deceleration that stops it exactly at the edge, v^2 / 2d (d: how far the edge
  // is along the radius); a joint braked so decelerates evenly, its rate changing by that over h
  // each substep, never in one jump. Past the edge: stopped.
  float cut = vout;
  if (rho < 1.f) {
    const float d = (1.f - rho) / rho * sqrt_f(la * la + lb * lb);
    const float dv = vout * vout / (2.f * d) * h;
    if (dv < vout) cut = dv;
  }
  *va -= cut * ia;
  *vb -= cut * ib;
  return in;
}

// Below this an error or a rate is exactly zero: keeps subnormals out of the arithmetic
// (1e-30 rad is no motion at any scale).
constexpr float kFlush = 1e-30f;
inline float flush(float x) { return (x < kFlush && x > -kFlush) ? 0.f : x; }

// The shortest substep over which father pursuit is spread as a drift, s.
constexpr float kMinDriftStep = 1e-9f;

// The offsets the pose reads: this frame's, or a substep's between the last frame's and these.
inline const float* pose_offsets(const Tree* t) { return t->lerp_offsets ? t->lerp_offset : t->offset_in; }

// Takes the animated offsets as written (a value that is not finite or beyond kOffsetLimit is
// the defined offset: no pose is made of it), and notes whether they moved since the last step.
constexpr float kOffsetLimit = 1e6f;  // m, as a defined offset's
void take_offsets(Tree* t) {
  float* in = t->offset_in;
  const float* last = t->last_offset;
  t->lerp_offsets = 0;
  // Most steps write nothing here: a branch-free pass over the bits first.
  typedef uint32_t __attribute__((may_alias)) Word;
  const Word* x = reinterpret_cast<const Word*>(in);
  const Word* y = reinterpret_cast<const Word*>(last);
  Word differ = 0;
  for (int32_t i = 0; i < 3 * t->count; ++i) differ |= x[i] ^ y[i];
  if (!differ) { t->offsets_moved = 0; return; }
  bool moved = false;
  for (int32_t i = 0; i < 3 * t->count; ++i) {
    if (in[i] == last[i]) continue;
    if (!(abs_f(in[i]) <= kOffsetLimit)) in[i] = t->offset[i];  // (NaN fails the test)
    moved = moved || in[i] != last[i];
  }
  t->offsets_moved = moved ? 1 : 0;
}

// Joint i's exact transition over h, own (its w0 and zeta) and of its driven part (wf, critical),
// from the caches, rebuilt when h changed.
inline const Transition& own_transition(Tree* t, int32_t i, float h) {
  if (t->phi_h[i] != h) {
    t->phi[i] = exact_transition(t->w0[i], t->params[i].damping_ratio, h);
    t->phi_h[i] = h;
  }
  return t->phi[i];
}
inline const Transition& twist_transition(Tree* t, int32_t i, float h) {
  if (t->phit_h[i] != h) {
    const pdl_JointParams& p = t->params[i];
    t->phit[i] = exact_transition(t->w0t[i], p.twist_damping_ratio > 0.0 ? p.twist_damping_ratio : p.damping_ratio, h);
    t->phit_h[i] = h;
  }
  return t->phit[i];
}
inline const Transition& follow_transition(Tree* t, int32_t i, float h) {
  if (t->phif_h[i] != h) {
    t->phif[i] = exact_transition(t->wf[i], 1.0, h);
    t->phif_h[i] = h;
  }
  return t->phif[i];
}

// fa, fb: a constant forcing of each error component over the step (wind), rad/s^2.
// ra, rb: a constant drift of each error over the step, rad/s: father pursuit spread over the
// step in which the anchor moved, instead of a jump at its start (see forward_pass).
inline void integrate(Tree* t, const pdl_WorldDef& wd, int32_t i, float h, float fa, float fb,
                      float ra, float rb, float* a, float* b, float* va, float* vb) {
  const pdl_JointParams& p = t->params[i];
  bool exact = wd.integrator == PDL_INTEGRATOR_EXACT;
  if (!exact) {
    if (t->verlet_h[i] != h) {
      t->verlet_n[i] = verlet_substeps(t->w0[i], p.damping_ratio, h);
      t->verlet_h[i] = h;
    }
    exact = t->verlet_n[i] == 0;  // too stiff for the explicit scheme over this step: exactly instead
  }
  if (exact) {
    // [e, v] <- P [e, v] + D r + F f: exact for inputs constant over the step (spring.h).
    const Transition m = own_transition(t, i, h);
    const float a1 = m.p00 * *a + m.p01 * *va + m.d0 * ra + m.f0 * fa;
    const float va1 = m.p10 * *a + m.p11 * *va + m.d1 * ra + m.f1 * fa;
    const float b1 = m.p00 * *b + m.p01 * *vb + m.d0 * rb + m.f0 * fb;
    const float vb1 = m.p10 * *b + m.p11 * *vb + m.d1 * rb + m.f1 * fb;
    *a = a1; *va = va1; *b = b1; *vb = vb1;
  } else {
    // The paper's scheme takes the pursuit as a jump at the start of the step.
    *a += ra * h;
    *b += rb * h;
    const float w0 = float(t->w0[i]), zeta = float(p.damping_ratio);
    verlet_step(w0, zeta, h, t->verlet_n[i], fa, a, va);
    verlet_step(w0, zeta, h, t->verlet_n[i], fb, b, vb);
  }
  *a = flush(*a); *b = flush(*b); *va = flush(*va); *vb = flush(*vb);
}

// Coupling 'tree', a joint under a free parent: its error is its own response plus the driven part
// (da, db) that father pursuit feeds. The own part (e - d, v - dv) integrates as `integrate` does
// (the joint's settling time and damping, the wind); the driven part takes the drift (ra, rb)
// through a critically damped follower of frequency wf (its impulse response is positive, so a
// chain of them passes a motion on without gain), then the fade of the tree's deadline.
// (pa, pb): a drift of the own part (a push spread over time, see forward_pass), rad/s.
inline void integrate_driven(Tree* t, const pdl_WorldDef& wd, int32_t i, float h, float fa, float fb,
                             float pa, float pb, float ra, float rb, const float* fade, float* a, float* b,
                             float* va, float* vb, float* d, float* dv) {
  float oa = *a - d[0], ob = *b - d[1], ova = *va - dv[0], ovb = *vb - dv[1];
  if (oa != 0.f || ob != 0.f || ova != 0.f || ovb != 0.f || fa != 0.f || fb != 0.f || pa != 0.f || pb != 0.f)
    integrate(t, wd, i, h, fa, fb, pa, pb, &oa, &ob, &ova, &ovb);
  // The fade in two halves about the integration (Strang splitting: second order in h). The
  // drift the parent's motion feeds is taken at the fade's level at mid-step, fade[2]: what the
  // driven part no longer takes, the bar follows its anchor with (as it does from the deadline on),
  // so the driven part goes to zero at the deadline with its rate, and the tree does not snap
  // into place there.
  const Transition m = follow_transition(t, i, h);
  const float r[2] = {ra * fade[2], rb * fade[2]};
  for (int c = 0; c < 2; ++c) {
    const float x = d[c] * fade[0], v = dv[c] * fade[0];
    d[c] = flush((m.p00 * x + m.p01 * v + m.d0 * r[c]) * fade[1]);
    dv[c] = flush((m.p10 * x + m.p11 * v + m.d1 * r[c]) * fade[1]);
  }
  *a = oa + d[0]; *b = ob + d[1]; *va = ova + dv[0]; *vb = ovb + dv[1];
}

constexpr float kNoFade[3] = {1.f, 1.f, 1.f};

// Coupling 'tree', exact integrator: where joint i's error would be after h with no input (no
// drift, no wind), from (a, b) and its rate; d and dv (or null): its driven part.
inline void free_end(Tree* t, int32_t i, float h, const float* e, const float* v, const float* d,
                     const float* dv, float* out) {
  const Transition m = own_transition(t, i, h);
  if (!d) {
    for (int c = 0; c < 2; ++c) out[c] = m.p00 * e[c] + m.p01 * v[c];
    return;
  }
  const Transition f = follow_transition(t, i, h);
  for (int c = 0; c < 2; ++c) out[c] = m.p00 * (e[c] - d[c]) + m.p01 * (v[c] - dv[c]) + f.p00 * d[c] + f.p01 * dv[c];
}

inline bool same3(const float* a, const float* b) { return memcmp(a, b, 12) == 0; }
inline bool same4(const float* a, const float* b) { return memcmp(a, b, 16) == 0; }
inline bool is_zero3(const float* v) { return v[0] == 0.f && v[1] == 0.f && v[2] == 0.f; }

// The rotation vector (axis * angle) turning direction u onto direction v; zero when they are
// parallel (or antiparallel: no preferred axis) or degenerate.
inline V3 rotation_between(V3 u, V3 v) {
  const V3 c = cross(u, v);
  const double s = sqrt_d(double(c.x) * c.x + double(c.y) * c.y + double(c.z) * c.z);
  const double d = double(u.x) * v.x + double(u.y) * v.y + double(u.z) * v.z;
  if (!(s > 1e-12 * (double(length(u)) * length(v)))) return V3{0.f, 0.f, 0.f};
  const float k = float(atan2_d(s, d) / s);
  return mul(c, k);
}

// v turned by the rotation vector w (Rodrigues, through the unit quaternion of w).
inline V3 rotate_by(V3 w, V3 v) {
  const double th = sqrt_d(double(w.x) * w.x + double(w.y) * w.y + double(w.z) * w.z);
  if (th == 0.0) return v;
  double s, c;
  sincos_d(0.5 * th, &s, &c);
  const float k = float(s / th);
  return qrot(Q4{w.x * k, w.y * k, w.z * k, float(c)}, v);
}

// The direction of a bar (unit `bar`, from its anchor to its mass) after the anchor moves by `move`
// with the mass dragged behind it, moving only along the bar so that the length `len` is kept: a
// tractrix. The angle phi from the trailing direction -u (u = move / |move|) obeys
// tan(phi / 2) = tan(phi0 / 2) exp(-|move| / len), in the plane of u and the bar; written with
// x = 1 + cos phi0 and the bar's part p across u (|p| = sin phi0), without dividing by either.
inline V3 drag_bar(V3 bar, V3 move, float len) {
  const double mx = move.x, my = move.y, mz = move.z;
  const double s = sqrt_d(mx * mx + my * my + mz * mz);
  if (!(s > 0.0) || !(len > 0.f)) return bar;
  const double ux = mx / s, uy = my / s, uz = mz / s;
  const double c = -(bar.x * ux + bar.y * uy + bar.z * uz);  // cos phi0
  const double px = bar.x + ux * c, py = bar.y + uy * c, pz = bar.z + uz * c;
  const double x = 1.0 + c, y2 = px * px + py * py + pz * pz;
  const double k = exp_d(-s / double(len)), yk2 = y2 * k * k;
  const double den = x * x + yk2;
  if (!(den > 1e-30)) return bar;  // along the move, ahead of the anchor: it stays
  const double cos1 = (x * x - yk2) / den, across = 2.0 * x * k / den;
  return V3{float(-ux * cos1 + px * across), float(-uy * cos1 + py * across), float(-uz * cos1 + pz * across)};
}

// The swing error of a direction near the antipode of the target can be taken from either side:
// (na, nb) with |n| = theta, or the opposite vector of length 2 pi - theta. A change of more than
// pi from the error (ra, rb) it comes from would cross the antipode, which a bar under maxAngle
// <= pi - 0.01 cannot reach moving continuously: then the other side is kept (and the limit holds
// the bar on it).
inline void keep_side(float ra, float rb, float* na, float* nb) {
  const float da = *na - ra, db = *nb - rb;
  if (da * da + db * db <= float(kPi * kPi)) return;
  const float m = sqrt_f(*na * *na + *nb * *nb);
  if (!(m > 0.f)) return;
  const float k = (m - float(2.0 * kPi)) / m;  // the other side: length 2 pi - m, opposite
  const float oa = *na * k - ra, ob = *nb * k - rb;
  if (oa * oa + ob * ob < da * da + db * db) { *na *= k; *nb *= k; }
}

// A world vector in joint frame G (target frame f, rest axes `axes`), and back from G to F.
inline V3 to_g(Q4 f, const float* axes, V3 v) {
  const V3 vf = qrot(qconj(f), v);
  return V3{dot(vf, vload(axes)), dot(vf, vload(axes + 3)), dot(vf, vload(axes + 6))};
}
inline V3 from_g(const float* axes, V3 v) {
  return add(add(mul(vload(axes), v.x), mul(vload(axes + 3), v.y)), mul(vload(axes + 6), v.z));
}

// drag_bar for a bar r (len long, from the anchor to the mass; inv_len2 = 1 / len^2), as a vector
// from the moved anchor toward the mass (any length). For moves up to len / 8 (all but the fastest
// steps) its expansion to second order in x = |move| / len, without a square root or exp, within
// 3e-4 rad of the tractrix: the held mass (r - move) turned by -(x^2 / 2) sin(phi0) cos(phi0),
// which is (k / 2) (move - k r) with k = r.move / len^2.
inline V3 drag(V3 r, V3 move, float len, float inv_len2) {
  if (dot(move, move) * inv_len2 <= 0.015625f) {
    const float k = dot(r, move) * inv_len2;
    return add(sub(r, move), mul(sub(move, mul(r, k)), 0.5f * k));
  }
  return drag_bar(mul(r, 1.f / len), move, len);
}

// A pull at point x of a pendulum anchored at a: the displacement d of x turns the bar a->x
// onto a->(x + d) (returned as a rotation vector), and drags the anchor along the new line
// so that the distance is kept: the anchor's displacement unit(r3) (|r3| - |r|).
inline void pull_about(V3 anchor, V3 x, V3 d, V3* spin, V3* drag) {
  const V3 r = sub(x, anchor), r3 = add(r, d);
  const float lr = length(r), lr3 = length(r3);
  *spin = rotation_between(r, r3);
  *drag = lr3 > 0.f ? mul(r3, (lr3 - lr) / lr3) : V3{0.f, 0.f, 0.f};
}

int32_t tree_iterations(const Tree* t, const pdl_WorldDef& wd) {
  return t->iterations > 0 ? t->iterations : wd.iterations;
}
int32_t tree_aggregate(const Tree* t, const pdl_WorldDef& wd) {
  return t->aggregate >= 0 ? t->aggregate : wd.aggregate;
}

// The swing of joint i in its target frame F, from the axes of its rest rotation: the local
// rotation rest swing(e) rest^-1 (a quaternion conjugated by rest keeps its w and turns its
// vector part) and the bar's direction rest bar(e). Nothing but products and sums.
struct JointSwing { Q4 local; V3 bar; };
inline JointSwing joint_swing(const float* axes, float a, float b) {
  const Swing s = swing_of(a, b);
  const V3 x = vload(axes), y = vload(axes + 3), z = vload(axes + 6);
  const float ka = a * s.hs, kb = b * s.hs, sa = a * s.sinc, sb = b * s.sinc;
  return JointSwing{Q4{kb * x.x - ka * z.x, kb * x.y - ka * z.y, kb * x.z - ka * z.z, s.hc},
                    V3{sa * x.x + s.cos * y.x + sb * z.x, sa * x.y + s.cos * y.y + sb * z.y,
                       sa * x.z + s.cos * y.z + sb * z.z}};
}

// The deviated frame and the mass point of joint i for error (a, b), in target frame f with
// anchor `anchor`: shared by the pre-pose and the forward pass, so that the same inputs give
// the same bits in both.
// `local` receives the swing's local rotation (identity for a zero error).
// The twist tw about the bar's rest axis (Y of the joint's rest frame, in the joint's frame).
inline Q4 twist_of(const float* axes, float tw) {
  double sd, cd;
  sincos_d(0.5 * double(tw), &sd, &cd);  // (pmath's: the same bits everywhere)
  const float sh = float(sd), ch = float(cd);
  return Q4{axes[3] * sh, axes[4] * sh, axes[5] * sh, ch};
}

// The local rotation of swing (a, b) then twist tw (about the bar, which the twist leaves alone).
inline Q4 joint_local(const float* axes, float a, float b, float tw) {
  const Q4 s = a == 0.f && b == 0.f ? qidentity() : joint_swing(axes, a, b).local;
  return tw == 0.f ? s : qmul(s, twist_of(axes, tw));
}

__attribute__((always_inline)) inline void deviate(const Tree* t, int32_t i, Q4 f, V3 anchor, float a, float b,
                                                   float tw, Q4* dev, V3* tip, Q4* local) {
  const float* axes = t->axes + 9 * i;
  if (a == 0.f && b == 0.f) {
    *tip = add(anchor, mul(qrot(f, vload(axes + 3)), t->tail_length[i]));
    if (tw == 0.f) {
      *dev = f;
      *local = qidentity();
    } else {
      *local = twist_of(axes, tw);
      *dev = qmul(f, *local);
    }
    return;
  }
  const JointSwing js = joint_swing(axes, a, b);
  *local = tw == 0.f ? js.local : qmul(js.local, twist_of(axes, tw));
  *dev = qmul(f, *local);
  *tip = add(anchor, mul(qrot(f, js.bar), t->tail_length[i]));
}

// A point relative to the root, in world space: the root position is kept in double, so that
// precision does not depend on where the tree stands.
inline void world_point(const double* root, V3 p, float* out) {
  out[0] = float(root[0] + double(p.x));
  out[1] = float(root[1] + double(p.y));
  out[2] = float(root[2] + double(p.z));
}

// An animated input that can be a rotation: finite and not zero (else the identity is taken).
inline bool is_rotation_input(const float* in) {
  return is_finite(in[0] + in[1] + in[2] + in[3]) && (in[0] != 0.f || in[1] != 0.f || in[2] != 0.f || in[3] != 0.f);
}

// 1. The pre-pose, and the mass points the forward pass would hold with no push; with `hold`
// false (posing, not stepping), inertia holds nothing.
void pre_pose(Tree* t, bool hold, const float* input) {
  const int32_t n = t->count;
  const float* offsets = pose_offsets(t);
  for (int32_t i = 0; i < n; ++i) {
    const int32_t p = t->parent[i];
    const JointHot& prm = t->hot[i];
    const Q4 q = qnormalize(qload(input + 4 * i));
    Q4 wp = t->root_rotation, dp = t->root_rotation;
    V3 ap{0.f, 0.f, 0.f};
    if (p >= 0) {
      wp = qload(t->anim_rot + 4 * p);
      dp = qload(t->pre_rot + 4 * p);
      ap = vload(t->pre_pos + 3 * p);
    }
    const Q4 w = qmul(wp, q);
    const V3 anchor = add(ap, qrot(dp, vload(offsets + 3 * i)));
    const Q4 f = prm.parent_space ? qmul(dp, q) : w;
    Q4 dev, local;
    V3 b1;
    deviate(t, i, f, anchor, t->err[2 * i], t->err[2 * i + 1], t->twisting ? t->twist[2 * i] : 0.f, &dev, &b1, &local);
    qstore(t->anim_rot + 4 * i, w);
    qstore(t->pre_rot + 4 * i, dev);
    vstore(t->pre_pos + 3 * i, anchor);
    V3 held = b1;
    uint8_t moved = 0;
    if (hold && prm.holds) {
      // Inertia: the mass stays (a fraction lambda of the way) where it was in world space; the
      // forward pass turns the bar from the new anchor toward it.
      const V3 mem = vload(t->memory + 3 * i);
      held = add(b1, mul(sub(mem, b1), prm.inertia));
      moved = same3(&held.x, &b1.x) ? 0 : 2;  // held by inertia: a drift, not a jump
    }
    vstore(t->mass + 3 * i, held);
    t->pulled[i] = moved;
  }
}

// The pre-pose when the animation and the root are those of the last forward pass: that pass's
// frames and mass points, bit for bit what pre_pose would compute (the same arithmetic on the
// same inputs; with inertia, the memory is the mass point itself, so nothing is held off it).
void reuse_pose(Tree* t) {
  const size_t n = size_t(t->count);
  memcpy(t->pre_rot, t->dev_rot, sizeof(float) * 4 * n);
  memcpy(t->pre_pos, t->dev_pos, sizeof(float) * 3 * n);
  memcpy(t->mass, t->memory, sizeof(float) * 3 * n);
  memset(t->pulled, 0, n);
}

// This substep's share of each joint's push, spread over its duration; whether there is any.
// *spread: every push of this substep is a share of one spread over time (none lands at once);
// *full: and each is a whole substep's share (none is what was left of its push).
bool take_pushes(Tree* t, float h, bool* spread, bool* full) {
  *spread = *full = true;
  if (!t->pushing) return false;  // (the hits are read only when this returns true)
  bool any = false, left_over = false, twisted = false;
  for (int32_t i = 0; i < t->count; ++i) {
    float* left = t->push_left + 3 * i;
    float* hit = t->hit + 3 * i;
    float& tleft = t->twist_left[i];
    float& thit = t->twist_hit[i];
    if (is_zero3(left) && tleft == 0.f) { hit[0] = hit[1] = hit[2] = 0.f; thit = 0.f; continue; }
    float& time = t->push_time[i];
    if (!(time > 0.f) && !t->hot[i].kinematic && !is_zero3(left)) *spread = false;
    // (The last share takes what is left when under a thousandth of a substep would remain: time
    // counts down in floats, and a rounding crumb would land one substep late and restart the
    // deadline's clock there.)
    if (time > h * 1.001f) {
      const float k = h / time;
      for (int c = 0; c < 3; ++c) { hit[c] = left[c] * k; left[c] -= hit[c]; }
      thit = tleft * k;
      tleft -= thit;
      time -= h;
    } else {
      *full = false;
      for (int c = 0; c < 3; ++c) { hit[c] = left[c]; left[c] = 0.f; }
      thit = tleft;
      tleft = 0.f;
      time = 0.f;
    }
    if (t->hot[i].kinematic) { hit[0] = hit[1] = hit[2] = 0.f; thit = 0.f; }  // absorbed
    any = any || !is_zero3(hit);
    twisted = twisted || thit != 0.f;
    left_over = left_over || !is_zero3(left) || tleft != 0.f;
  }
  t->pushing = left_over ? 1 : 0;
  t->twist_pushed = twisted ? 1 : 0;
  return any || twisted;
}

// Whether a turn `spin` (a rotation vector) of a bar r is across it: its part along r is under
// 1e-4 of it, or under 1e-6 rad (rounding: for a pull on the bar's axis, and in the direction of
// tiny turns, which rotation_between takes from the cross product of nearly parallel vectors).
inline bool across_bar(V3 spin, V3 r) {
  const float along = dot(spin, r), r2 = dot(r, r);
  return along * along <= 1e-8f * dot(spin, spin) * r2 || along * along <= 1e-12f * r2;
}

// Son pursuit's twist: the part of joint i's turn `spin` about its bar r, a jump of its twist in
// the next forward pass (as a twist push; within its range there). (Out of line: rare.)
__attribute__((noinline)) void twist_pull(Tree* t, int32_t i, V3 spin, V3 r) {
  const float r2 = dot(r, r);
  if (!(r2 > 0.f) || t->hot[i].kinematic) return;
  if (!t->twist_pushed) {  // the first twist of this pass: the others are none
    memset(t->twist_hit, 0, sizeof(float) * size_t(t->count));
    t->twist_pushed = 1;
  }
  t->twist_hit[i] += dot(spin, r) / sqrt_f(r2);
}

// 2. Son pursuit. hits[i]: the displacement of joint i's own mass point (3n), or null.
// Returns whether anything was pulled.
bool backward_pass(Tree* t, const pdl_WorldDef& wd, const float* hits, bool contact = false) {
  const int32_t n = t->count;
  const int32_t mode = tree_aggregate(t, wd);
  bool any = false;
  for (int32_t i = 0; i < n; ++i) {
    t->spin[3 * i] = t->spin[3 * i + 1] = t->spin[3 * i + 2] = 0.f;
    t->pull[3 * i] = t->pull[3 * i + 1] = t->pull[3 * i + 2] = 0.f;
    t->pull_weight[i] = 0.f;
  }
  for (int32_t i = n - 1; i >= 0; --i) {
    const pdl_JointParams& prm = t->params[i];
    const float* hit = hits + 3 * i;
    const bool own = !is_zero3(hit);
    if (prm.kinematic || (!own && t->pull_weight[i] == 0.f)) continue;  // absorbed, or untouched
    const V3 anchor = vload(t->pre_pos + 3 * i);
    const V3 m = vload(t->mass + 3 * i);
    // The children's pulls, combined: sums for 'sum', weighted means otherwise.
    V3 spin = vload(t->spin + 3 * i), drag = vload(t->pull + 3 * i);
    if (mode != PDL_AGGREGATE_SUM && t->pull_weight[i] > 0.f) {
      const float k = 1.f / t->pull_weight[i];
      spin = mul(spin, k);
      drag = mul(drag, k);
    }
    if (own) {
      V3 s, d;
      pull_about(anchor, m, vload(hit), &s, &d);
      spin = add(spin, s);
      drag = add(drag, d);
    }
    // The parent moves rigidly: turned about its anchor, then dragged (FABRIK). For a single push
    // this puts the mass point exactly at B3 = B1 + delta, where the forward pass holds it.
    const V3 bar = sub(m, anchor);
    vstore(t->mass + 3 * i, add(add(anchor, drag), rotate_by(spin, bar)));
    // The turn's part about the bar's own axis leaves the mass point where it is: it is the
    // twist (a pull on a child attached off the axis, a shoulder on the chest, turns the bar
    // about it). A push's own spin, and a pull on the axis, are across it (only rounding is
    // along it, below 1e-4 of the turn). A contact does not twist.
    if (!contact && !across_bar(spin, bar)) twist_pull(t, i, spin, bar);
    t->pulled[i] = 1;
    any = true;
    const int32_t p = t->parent[i];
    // A fixed anchor; and a contact's pull stops at a joint that collides with nothing (the body a
    // strand of hair lies on is not pushed by it).
    if (p < 0 || t->params[p].kinematic || is_zero3(&drag.x) || (contact && t->collide[p].mask == 0)) continue;
    // The pull reaches the parent at the point where this joint attaches: its anchor.
    V3 s, d;
    pull_about(vload(t->pre_pos + 3 * p), anchor, drag, &s, &d);
    const float w = mode == PDL_AGGREGATE_MASS ? float(prm.mass)
                  : mode == PDL_AGGREGATE_WEIGHT ? float(prm.weight) : 1.f;
    if (w == 0.f) continue;
    float* ps = t->spin + 3 * p;
    float* pp = t->pull + 3 * p;
    ps[0] += w * s.x; ps[1] += w * s.y; ps[2] += w * s.z;
    pp[0] += w * d.x; pp[1] += w * d.y; pp[2] += w * d.z;
    t->pull_weight[p] += w;
  }
  return any;
}

// 3. Father pursuit, integrating when `advance`; the last pass also writes the outputs.
// `input`: the animated local rotations of this substep (local_in, or between the last frame's and
// this one's); `fade`: the factors of the driven parts over the first and the second half of this
// substep (coupling 'tree').
// Joint i's twist over a pass (forward_pass, while some twist may be nonzero): a jump where
// take_pushes left one, then its own damped spring when advancing, within its range. *tw: the
// twist now, returned. (Out of line: most trees never twist.)
__attribute__((noinline)) float step_twist(Tree* t, int32_t i, float h, bool advance) {
  const float tw0 = t->twist[2 * i];
  float tw = tw0, tv = t->twist[2 * i + 1];
  if (t->hot[i].kinematic) {
    tw = tv = 0.f;
  } else {
    if (t->twist_pushed) tw += t->twist_hit[i];
    if (advance && (tw != 0.f || tv != 0.f)) {
      const Transition& m = twist_transition(t, i, h);
      const float tw1 = m.p00 * tw + m.p01 * tv, tv1 = m.p10 * tw + m.p11 * tv;
      tw = flush(tw1);
      tv = flush(tv1);
    }
    const JointLimit& lim = t->limit[i];
    if (tw < lim.twist_min) { tw = lim.twist_min; if (tv < 0.f) tv = 0.f; }  // its range: an inelastic stop
    if (tw > lim.twist_max) { tw = lim.twist_max; if (tv > 0.f) tv = 0.f; }
  }
  t->twist[2 * i] = tw;
  t->twist[2 * i + 1] = tv;
  if (abs_f(tw) > t->peak) t->peak = abs_f(tw);
  (void)tw0;
  return tw;
}

// swing_error out of line, for share_turn (swing_error is always inlined: five copies cost the
// module 4 KB).
__attribute__((noinline)) void swing_error_of(V3 d, float* a, float* b) { swing_error(d, a, b); }

// A share of a spread push, as a drift: its turn of a bar over the step (*ca, *cb), read at the
// middle of the step (forward_pass). start: the mass's offset from its anchor at the step's start,
// dg: after the share (both in G); (a, b): the error at the start, (ma, mb): where the bar's own
// swing puts it halfway; f0: the pre-pose's target frame (F, in 'parent' space). (Out of line:
// rare.)
__attribute__((noinline)) void share_turn(Q4 f, Q4 f0, bool parent_space, const float* axes, float len, V3 start, V3 dg,
                                          float a, float b, float ma, float mb, float* ca, float* cb) {
  auto from_g0 = [&](V3 v) { return parent_space ? to_g(f, axes, qrot(f0, from_g(axes, v))) : v; };
  const V3 half = mul(sub(dg, start), 0.5f);
  const V3 held_off = sub(start, from_g0(mul(swing_bar_f(a, b), len)));  // inertia's lag (or 0)
  auto turn = [&](float ea, float eb) {  // the share's turn about the bar at error (ea, eb)
    const V3 m = add(from_g0(mul(swing_bar_f(ea, eb), len)), held_off);
    float pa, pb, qa, qb;
    swing_error_of(add(m, half), &pa, &pb);
    swing_error_of(sub(m, half), &qa, &qb);
    keep_side(ea, eb, &pa, &pb);
    keep_side(ea, eb, &qa, &qb);
    *ca = pa - qa;
    *cb = pb - qb;
  };
  turn(ma, mb);                              // about the swing's midpoint, then
  turn(ma + 0.5f * *ca, mb + 0.5f * *cb);   // about the motion's (the swing's and half the share's)
  if (parent_space) {  // the target frame's turn: the start's offset read in this frame
    float sa, sb;
    swing_error_of(start, &sa, &sb);
    keep_side(a, b, &sa, &sb);
    *ca += sa - a;
    *cb += sb - b;
  }
}

// kExtras: the tree has swing limits or twists (compiled out of the common instantiation: even a
// cold call in this loop cost 13% of the octopus's step).
// only (or null: every joint): the joints to pass over; the others keep their frames, mass
// points, state and outputs as they are, which is what the pass would give them when neither
// they nor an ancestor moved (a contact pass: only what the contacts moved).
template <bool kExtras>
void forward_pass_impl(Tree* t, const pdl_WorldDef& wd, float h, bool advance, bool outputs, V3 wind,
                       const float* input, const float* fade, const uint8_t* only, int32_t first, int32_t end,
                       bool push_drift) {
  const bool windy = wind.x != 0.f || wind.y != 0.f || wind.z != 0.f;
  const bool coupled = wd.coupling == PDL_COUPLING_TREE;
  const int32_t n = t->count;
  const double* r = t->root_position;
  // Father pursuit as a drift needs 1 / h; below a nanosecond a step is its own limit, a jump (and
  // 1 / h would overflow for subnormal h, making a zero drift 0 * inf = NaN: found by the fuzzer).
  const bool drift = advance && h > kMinDriftStep;
  const float inv_h = drift ? 1.f / h : 0.f;
  const bool twisting = kExtras && (t->twisting || t->twist_pushed);
  bool any_twist = only != nullptr;  // (a part of the tree: the others may twist)
  const float* offsets = pose_offsets(t);
  if (end < 0) end = n;
  for (int32_t i = first; i < end; ++i) {
    if (only && !only[i]) continue;
    const int32_t p = t->parent[i];
    const JointHot& prm = t->hot[i];
    const float* in = input + 4 * i;
    const float* axes = t->axes + 9 * i;
    Q4 dp = t->root_rotation;
    bool parent_changed = false, parent_deviated = false;
    if (p >= 0) {
      dp = qload(t->dev_rot + 4 * p);
      parent_changed = t->changed[p] != 0;
      parent_deviated = t->deviated[p] != 0;
    }
    // With the parent's frame unchanged, the anchor and the target frame are the pre-pose's
    // (computed there by the same arithmetic from the same inputs).
    const V3 anchor = parent_changed ? add(vload(t->dev_pos + 3 * p), qrot(dp, vload(offsets + 3 * i)))
                                     : vload(t->pre_pos + 3 * i);
    const bool parent_space = prm.parent_space != 0;
    const Q4 q = parent_space ? qnormalize(qload(in)) : Q4{};
    const Q4 f = parent_space ? qmul(dp, q) : qload(t->anim_rot + 4 * i);
    const float len = t->tail_length[i];

    const float a0 = t->err[2 * i], b0 = t->err[2 * i + 1];  // the pre-pose's error
    float a = a0, b = b0;
    float va = t->rate[2 * i], vb = t->rate[2 * i + 1];
    bool moved = t->pulled[i] != 0 || parent_changed;  // the pose may differ from the pre-pose's
    // Coupling 'tree': under a free parent, what father pursuit feeds is the driven part.
    const bool driven = coupled && p >= 0 && !t->hot[p].kinematic && !prm.kinematic;
    float drv[2] = {0.f, 0.f}, drv_rate[2] = {0.f, 0.f};  // its driven part, and its rate
    if (driven) { drv[0] = t->drv[2 * i]; drv[1] = t->drv[2 * i + 1]; drv_rate[0] = t->drv_rate[2 * i]; drv_rate[1] = t->drv_rate[2 * i + 1]; }
    if (prm.kinematic) {
      a = b = va = vb = 0.f;
    } else {
      float ra = 0.f, rb = 0.f;  // father pursuit as a drift over the step
      // A push spread over time (push_drift): its share pulled this joint (son pursuit), and the
      // pull is a drift over the substep too, into its own part, as the push is.
      const bool pull_drift = push_drift && t->pulled[i] == 1;
      if (moved) {
        // The mass is held; the bar from the new anchor to it gives the error.
        const bool spread = (t->pulled[i] != 1 || pull_drift) && drift;
        float ma = a, mb = b;  // the error the drift starts from
        V3 dg;                 // from the new anchor toward the mass, in G (the bar at rest is +Y)
        const V3 a1 = vload(t->pre_pos + 3 * i);
        const V3 move_w = sub(anchor, a1);  // the anchor's move past the held mass, world
        // Where the bar's own swing puts the error halfway through the step (the mean of its ends
        // with no input), for a drift taken about the middle of the step (Strang splitting).
        auto mid_swing = [&](float* ea, float* eb) {
          if (wd.integrator != PDL_INTEGRATOR_EXACT || (va == 0.f && vb == 0.f && a == 0.f && b == 0.f)) return;
          const float e0[2] = {a, b}, v0[2] = {va, vb};
          float e1[2];
          free_end(t, i, h, e0, v0, driven ? drv : nullptr, driven ? drv_rate : nullptr, e1);
          *ea = 0.5f * (a + e1[0]);
          *eb = 0.5f * (b + e1[1]);
          // No farther than the step lets the error go (swing_bar_f is accurate up to pi; a
          // restored driven part of 3,000 rad put this at 50 rad and the bar at 1e16 m: found
          // by the fuzzer's resealed snapshots).
          float dva = 0.f, dvb = 0.f;
          clamp_swing(prm.max_angle, ea, eb, &dva, &dvb);
        };
        // The pre-pose's target frame (F turns with the parent's deviation in 'parent' space).
        auto pre_frame = [&]() { return parent_space ? qmul(p >= 0 ? qload(t->pre_rot + 4 * p) : t->root_rotation, q) : f; };
        const bool dragged = spread && coupled && !pull_drift && (prm.holds || dot(move_w, move_w) > 1e-6f * len * len);
        if (dragged || (pull_drift && coupled)) mid_swing(&ma, &mb);
        if (dragged) {
          // Coupling 'tree': the anchor moved during the step while the bar swung. The mass is
          // dragged behind the anchor (the limit of holding it over many small steps: a tractrix,
          // not one projection, which is first order in h), from where the bar's swing puts it
          // halfway through the step (the mean of its ends with no input: Strang, half swing,
          // the anchor's move, half swing). Second order in h. Inertia's lag is kept. All in G.
          // (An anchor that moved under a thousandth of the bar is held as below: the two differ
          // by under a thousandth of the swing over the step.)
          // The held bar from the pre-pose's anchor, len long, from the pre-pose's G to this one's.
          const Q4 f0 = pre_frame();
          auto from_g0 = [&](V3 v) { return parent_space ? to_g(f, axes, qrot(f0, from_g(axes, v))) : v; };
          const V3 bar = from_g0(mul(swing_bar_f(ma, mb), len));
          // In 'parent' space the target turns with the parent, and the mass is held against the
          // parent's deviation only as far as inertia holds it: with inertia 0 the bar keeps its
          // world direction and rides on the anchor (holding the mass as well would double the
          // error the parent's turn gives, and a chain would crack like a whip).
          V3 move = to_g(f, axes, (parent_space && coupled) ? mul(move_w, prm.inertia) : move_w);
          if (prm.holds) {  // inertia held the mass off the bar's end: that lag moves the anchor too
            const V3 lag = sub(to_g(f, axes, sub(vload(t->mass + 3 * i), a1)), from_g0(mul(swing_bar_f(a, b), len)));
            move = sub(move, lag);
          }
          dg = drag(bar, move, len, t->inv_length2[i]);
        } else {
          V3 held = vload(t->mass + 3 * i);
          // As above: in 'parent' space the parent's deviation carries the mass, but for inertia's share.
          if (parent_space && coupled && t->pulled[i] != 1) held = add(held, mul(move_w, 1.f - prm.inertia));
          dg = to_g(f, axes, sub(held, anchor));
        }
        // A share of a spread push, as a drift (pull_drift): the rate at which the share turns
        // the bar, read at the bar's direction halfway through the step (its own swing's and
        // half the share's: the midpoint rule). The share moves the mass by x past its anchor (in
        // G) over the step; its turn at a bar m is the central difference e(m + x / 2) -
        // e(m - x / 2). A chord from the step's start, e(start + x) - e(start), reads the turn at
        // the start's bar, and a straight move turns a bar that keeps its length by twice the
        // x^2 term of one that turns as it goes: both first order in h (a lone pendulum pushed
        // 5 cm over 0.1 s was 2.3e-3 rad off at 60 Hz, halving with the step). In 'parent' space
        // the turn of the target frame with the parent's deviation is added as it is.
        float ca = 0.f, cb = 0.f;  // that drift's angles over the step
        const bool off_anchor = dot(dg, dg) > 1e-12f * len * len;
        const bool central = pull_drift && coupled && off_anchor;
        if (central) {
          const V3 start = to_g(f, axes, sub(vload(t->goal + 3 * i), a1));  // the mass's offset at the step's start
          share_turn(f, pre_frame(), parent_space, axes, len, start, dg, a, b, ma, mb, &ca, &cb);
        }
        if (off_anchor) {
          float na, nb;
          swing_error(dg, &na, &nb);
          if (coupled) keep_side(spread ? ma : a, spread ? mb : b, &na, &nb);
          if (central) { na = ma + ca; nb = mb + cb; }
          if (spread) {
            // Only the anchor (or the root, with inertia) moved: it moved during this step, so
            // its effect is spread over it as a constant drift rather than a jump at its start.
            ra = (na - ma) * inv_h;
            rb = (nb - mb) * inv_h;
          } else {
            // A jump: a push or a pull of son pursuit (the joint's own), or the parent's jump
            // (driven, when a push step places the tree before integrating).
            if (driven && t->pulled[i] != 1) { drv[0] += na - a; drv[1] += nb - b; }
            a = na;
            b = nb;
            if (driven) clamp_swing(prm.max_angle, &a, &b, &va, &vb, drv, drv_rate);
            else clamp_swing(prm.max_angle, &a, &b, &va, &vb);
          }
        }
      }
      // Wind: the acceleration's components along the bar's two swing directions (the target
      // frame G's X and Z), over the bar's length, force the two angles.
      float fa = 0.f, fb = 0.f;
      if (windy && prm.windy) {
        const float k = prm.wind / len;
        const V3 wf = qrot(qconj(f), wind);
        fa = k * dot(wf, vload(axes));
        fb = k * dot(wf, vload(axes + 6));
      }
      // Gravity: the joint's own constant acceleration (world space), forcing the angles as the
      // wind does. (Read only in a tree where some joint has it: the common path is unchanged.)
      if (t->heavy) {
        const double* g = t->params[i].gravity;
        if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0) {
          const float k = 1.f / len;
          const V3 gf = qrot(qconj(f), V3{float(g[0]), float(g[1]), float(g[2])});
          fa += k * dot(gf, vload(axes));
          fb += k * dot(gf, vload(axes + 6));
        }
      }
      if (advance && (a != 0.f || b != 0.f || va != 0.f || vb != 0.f || fa != 0.f || fb != 0.f || ra != 0.f || rb != 0.f ||
                      drv[0] != 0.f || drv[1] != 0.f || drv_rate[0] != 0.f || drv_rate[1] != 0.f)) {
        if (driven) {
          // (A pulled joint's drift is its own; father pursuit's drives the driven part.)
          const float pa = pull_drift ? ra : 0.f, pb = pull_drift ? rb : 0.f;
          integrate_driven(t, wd, i, h, fa, fb, pa, pb, ra - pa, rb - pb, fade, &a, &b, &va, &vb, drv, drv_rate);
          clamp_swing(prm.max_angle, &a, &b, &va, &vb, drv, drv_rate);
        } else {
          integrate(t, wd, i, h, fa, fb, ra, rb, &a, &b, &va, &vb);
          clamp_swing(prm.max_angle, &a, &b, &va, &vb);
        }
        ++t->integrated;
      }
    }
    if (kExtras && t->limited && t->limit[i].limited) {
      const ErrorRate r = limit_swing(t->limit[i], dp, f, axes, h, ErrorRate{a, b, va, vb});
      a = r.a; b = r.b; va = r.va; vb = r.vb;
    }
    // The twist about the bar: a jump where take_pushes left one, then its own damped spring.
    // (Read only while some twist may be nonzero: most trees never twist.)
    float tw = 0.f;
    if (kExtras && twisting) {
      const float tw0 = t->twist[2 * i];
      tw = step_twist(t, i, h, advance);
      if (tw != tw0) moved = true;
      if (tw != 0.f || t->twist[2 * i + 1] != 0.f) any_twist = true;
    }
    if (driven) { t->drv[2 * i] = drv[0]; t->drv[2 * i + 1] = drv[1]; t->drv_rate[2 * i] = drv_rate[0]; t->drv_rate[2 * i + 1] = drv_rate[1]; }
    if (a != a0 || b != b0) moved = true;
    t->err[2 * i] = a; t->err[2 * i + 1] = b;
    t->rate[2 * i] = va; t->rate[2 * i + 1] = vb;
    const float mag2 = a * a + b * b;
    if (mag2 > t->peak * t->peak) t->peak = sqrt_f(mag2);

    const bool zero = a == 0.f && b == 0.f && tw == 0.f;
    Q4 dev, local;
    V3 tip;
    bool have_local = true;
    if (moved) {
      deviate(t, i, f, anchor, a, b, tw, &dev, &tip, &local);
    } else {  // the pre-pose's frame and mass point, as they are
      dev = qload(t->pre_rot + 4 * i);
      tip = vload(t->mass + 3 * i);
      have_local = zero;
      local = qidentity();
    }
    qstore(t->dev_rot + 4 * i, dev);
    vstore(t->dev_pos + 3 * i, anchor);
    vstore(t->memory + 3 * i, tip);
    t->changed[i] = (same4(&dev.x, t->pre_rot + 4 * i) && same3(&anchor.x, t->pre_pos + 3 * i)) ? 0 : 1;
    t->deviated[i] = (parent_deviated || !zero) ? 1 : 0;
    if (!outputs) continue;

    // Output local rotation D_parent^-1 D_i. When the parent frame is the animated one (or the
    // target rides on it) this is q S, and q itself, verbatim, when the error is zero: the
    // animation plays bit for bit with no delay.
    float* out = t->local_out + 4 * i;
    if (parent_space || !parent_deviated) {
      // Verbatim, unless the input is not a rotation at all (NaN, infinite, zero): then the
      // identity it was taken for, so that no NaN ever reaches a bone.
      const bool finite = is_rotation_input(in);
      if (zero && finite) { out[0] = in[0]; out[1] = in[1]; out[2] = in[2]; out[3] = in[3]; }
      else {
        const Q4 qn = parent_space ? q : qnormalize(qload(in));
        if (!have_local) local = joint_local(axes, a, b, tw);
        qstore(out, zero ? qn : qmul(qn, local));
      }
    } else {
      qstore(out, qmul(qconj(dp), dev));
    }
    world_point(r, anchor, t->joint_pos + 3 * i);
    world_point(r, tip, t->tail_pos + 3 * i);
  }
  if (kExtras) {
    t->twist_pushed = 0;  // the twist hits are in twist[] now
    if (twisting) t->twisting = any_twist ? 1 : 0;
  }
}

// only: the joints it takes (null: all), all of them in [first, end) (end -1: the count).
// push_drift: this substep's pushes are shares of pushes spread over time, and the joints son
// pursuit pulled take the pull as a drift (tree_step).
void forward_pass(Tree* t, const pdl_WorldDef& wd, float h, bool advance, bool outputs, V3 wind,
                  const float* input, const float* fade, const uint8_t* only = nullptr, int32_t first = 0,
                  int32_t end = -1, bool push_drift = false) {
  if (t->limited || t->twisting || t->twist_pushed) forward_pass_impl<true>(t, wd, h, advance, outputs, wind, input, fade, only, first, end, push_drift);
  else forward_pass_impl<false>(t, wd, h, advance, outputs, wind, input, fade, only, first, end, push_drift);
}

// Whether this substep's shares extrapolate the last substep's moves: all are whole substeps'
// shares, and so were the last substep's, of about this one's length (within 2x: farther, the
// extrapolation would reach past what the last substep tells).
bool extrapolates(const Tree* t, float h, bool full) {
  return full && t->share_h > 0.f && h <= 2.f * t->share_h && t->share_h <= 2.f * h;
}

// Son pursuit for shares of pushes spread over time (push_drift; t->goal holds the mass points
// before it), in the substeps that extrapolate the last one's moves (extrapolate_shares). The pull
// of a share on the joints it reaches is not linear in the share: a finite share turns and drags
// them by its first-order part plus terms of its square, which over the push's many substeps add
// up to a first-order error in h. Pulled by half the share and by minus half, from the same pose,
// the difference has no even terms: the tangent, which the extrapolation carries to mid-step. (The
// first substep of a push keeps the one pull of the whole share: once per push it costs only an
// h^2, and its square terms carry part of the way to mid-step, which a tangent from the start does
// not. The benchmark character, its forearm pushed 0.1 m over 0.05 s, was 5.7 mm from the fine
// motion at 60 Hz with tangents there too, 1.65 mm with the chord.)
void central_pull(Tree* t, const pdl_WorldDef& wd) {
  const int32_t n3 = 3 * t->count;
  // (t->memory is scratch here: the substep's forward pass writes it for every joint before
  // anything reads it.)
  float* plus = t->memory;
  for (int32_t i = 0; i < n3; ++i) t->hit[i] *= 0.5f;
  backward_pass(t, wd, t->hit);
  memcpy(plus, t->mass, sizeof(float) * size_t(n3));
  for (int32_t i = 0; i < n3; ++i) { t->mass[i] = t->goal[i]; t->hit[i] = -t->hit[i]; }
  if (t->twist_pushed)
    for (int32_t i = 0; i < t->count; ++i) t->twist_hit[i] = -t->twist_hit[i];
  backward_pass(t, wd, t->hit);
  if (t->twist_pushed)  // the twist's too: T(+) - T(-)
    for (int32_t i = 0; i < t->count; ++i) t->twist_hit[i] = -t->twist_hit[i];
  for (int32_t i = 0; i < n3; ++i) {
    t->mass[i] = t->goal[i] + (plus[i] - t->mass[i]);
    t->hit[i] *= -2.f;
  }
}

// A push spread over time pulls joints up to the root (son pursuit) by moves that depend on the
// pose: taken from the substep's start, they lag the motion by h / 2, a first-order error (the
// 10-joint rope pushed 5 cm at its tip over 0.1 s: 0.56, 0.28, 0.14 and 0.07 mm from the fine motion
// at 60, 120, 240 and 480 Hz). Each pulled mass point's move is taken instead as it is halfway
// through the substep, extrapolated from the last substep's (Adams-Bashforth: the move changes with
// the pose, smoothly, over a push). The first substep of a push, one that takes what is left of a
// push and one over twice or under half the last keep the start's move (once per push, or where
// the frame time jumps: second order still). t->goal holds where the substep found the mass
// points; full: every share is a whole substep's.
void extrapolate_shares(Tree* t, float h, bool full) {
  const bool have = extrapolates(t, h, full);
  const float k = have ? 0.5f * h / t->share_h : 0.f, scale = have ? h / t->share_h : 0.f;
  for (int32_t i = 0; i < t->count; ++i) {
    float* m = t->mass + 3 * i;
    float* s = t->share_move + 3 * i;
    const float* g = t->goal + 3 * i;
    if (t->pulled[i] != 1) { s[0] = s[1] = s[2] = 0.f; continue; }
    const bool before = have && !is_zero3(s);
    for (int c = 0; c < 3; ++c) {
      const float d = m[c] - g[c];
      if (before) m[c] = g[c] + (d + k * (d - scale * s[c]));
      s[c] = d;
    }
  }
  t->share_h = full ? h : 0.f;
}

// The positions that pushes aim at (iterations > 1): the mass point plus the push.
void aim_goals(Tree* t) {
  for (int32_t i = 0; i < 3 * t->count; ++i) t->goal[i] = t->mass[i] + t->hit[i];
}

// What the pushes have not reached yet: goal minus where the mass point is now.
void residual_hits(Tree* t) {
  for (int32_t i = 0; i < t->count; ++i) {
    float* hit = t->hit + 3 * i;
    if (is_zero3(hit)) continue;
    for (int c = 0; c < 3; ++c) hit[c] = t->goal[3 * i + c] - t->memory[3 * i + c];
  }
}

// The pose of the last forward pass becomes the pre-pose of the next iteration.
void adopt_pose(Tree* t) {
  memcpy(t->pre_rot, t->dev_rot, sizeof(float) * 4 * size_t(t->count));
  memcpy(t->pre_pos, t->dev_pos, sizeof(float) * 3 * size_t(t->count));
  memcpy(t->mass, t->memory, sizeof(float) * 3 * size_t(t->count));
  memset(t->pulled, 0, size_t(t->count));
}

bool root_or_animation_moved(const Tree* t) {
  if (t->offsets_moved) return true;
  for (int c = 0; c < 3; ++c)
    if (t->root_position[c] != t->prev_root_position[c]) return true;
  const Q4& r = t->root_rotation;
  const Q4& pr = t->prev_root_rotation;
  if (r.x != pr.x || r.y != pr.y || r.z != pr.z || r.w != pr.w) return true;
  return memcmp(t->local_in, t->last_input, sizeof(float) * 4 * size_t(t->count)) != 0;
}


// Settled below kSleepAngle everywhere, no push under way: snap to rest and sleep.
bool try_sleep(Tree* t) {
  if (tree_has_pushes(t)) return false;
  for (int32_t i = 0; i < t->count; ++i) {
    const float lim = kSleepAngle * float(t->w0[i]);
    const float* e = t->err + 2 * i;
    const float* v = t->rate + 2 * i;
    // (Written so that NaN compares as not settled: a broken state must never snap to rest.)
    if (!(e[0] * e[0] + e[1] * e[1] <= kSleepAngle * kSleepAngle)) return false;
    if (!(v[0] * v[0] + v[1] * v[1] <= lim * lim)) return false;
    const float* w = t->twist + 2 * i;
    if (!(abs_f(w[0]) <= kSleepAngle) || !(abs_f(w[1]) <= kSleepAngle * float(t->w0t[i]))) return false;
  }
  memset(t->err, 0, sizeof(float) * 2 * size_t(t->count));
  memset(t->rate, 0, sizeof(float) * 2 * size_t(t->count));
  memset(t->drv, 0, sizeof(float) * 2 * size_t(t->count));
  memset(t->drv_rate, 0, sizeof(float) * 2 * size_t(t->count));
  memset(t->twist, 0, sizeof(float) * 2 * size_t(t->count));
  t->awake = 0;
  t->peak = 0.f;
  return true;
}

// The inertia memory is relative to the root position: when the root goes from `from` to `to`,
// the memory follows.
void shift_memory(Tree* t, const double* from, const double* to) {
  if (!t->has_inertia) return;
  const float d[3] = {float(from[0] - to[0]), float(from[1] - to[1]), float(from[2] - to[2])};
  for (int32_t i = 0; i < t->count; ++i)
    for (int c = 0; c < 3; ++c) t->memory[3 * i + c] += d[c];
}

// This step's root transform and animation become the previous ones.
void remember_input(Tree* t) {
  for (int c = 0; c < 3; ++c) t->prev_root_position[c] = t->root_position[c];
  t->prev_root_rotation = t->root_rotation;
  memcpy(t->last_input, t->local_in, sizeof(float) * 4 * size_t(t->count));
  if (t->offsets_moved) {
    memcpy(t->last_offset, t->offset_in, sizeof(float) * 3 * size_t(t->count));
    t->offsets_moved = 0;
  }
}

// Whether the inertial frame moved since the last step.
bool frame_moved(const Tree* t) {
  for (int c = 0; c < 3; ++c)
    if (t->frame_position[c] != t->prev_frame_position[c]) return true;
  return memcmp(&t->frame_rotation, &t->prev_frame_rotation, sizeof(Q4)) != 0;
}

// The inertial frame of this step becomes the previous one.
void remember_frame(Tree* t) {
  for (int c = 0; c < 3; ++c) t->prev_frame_position[c] = t->frame_position[c];
  t->prev_frame_rotation = t->frame_rotation;
}

// The inertial frame goes from (p0, q0) to (p1, q1): each mass point inertia holds keeps its
// place in it (the memory, relative to the root position, moves with the frame).
void carry_memory(Tree* t, const double* p0, Q4 q0, const double* p1, Q4 q1) {
  const Q4 r = qmul(q1, qconj(q0));
  const double* root = t->root_position;
  for (int32_t i = 0; i < t->count; ++i) {
    if (!t->hot[i].holds) continue;
    float* m = t->memory + 3 * i;
    const V3 x = qrot(r, V3{float(double(m[0]) + root[0] - p0[0]), float(double(m[1]) + root[1] - p0[1]),
                            float(double(m[2]) + root[2] - p0[2])});
    m[0] = float(double(x.x) + p1[0] - root[0]);
    m[1] = float(double(x.y) + p1[1] - root[1]);
    m[2] = float(double(x.z) + p1[2] - root[2]);
  }
}

// The inertia memory is relative to the root position of the last step: follow the root.
void follow_root(Tree* t) {
  shift_memory(t, t->prev_root_position, t->root_position);
  remember_input(t);
}

}  // namespace

namespace {

// tree_pose for a tree at rest (every error and rate zero: asleep), in one pass: then every
// target frame is the animated frame and so is the deviated one (bit for bit: the same products
// of the same factors), and every bar is on its target direction. Writes exactly what
// pre_pose + forward_pass would.
void pose_at_rest(Tree* t) {
  const int32_t n = t->count;
  const double* r = t->root_position;
  for (int32_t i = 0; i < n; ++i) {
    const int32_t p = t->parent[i];
    const float* in = t->local_in + 4 * i;
    const Q4 q = qnormalize(qload(in));
    Q4 wp = t->root_rotation;
    V3 ap{0.f, 0.f, 0.f};
    if (p >= 0) {
      wp = qload(t->anim_rot + 4 * p);
      ap = vload(t->pre_pos + 3 * p);
    }
    const Q4 w = qmul(wp, q);
    const V3 anchor = add(ap, qrot(wp, vload(t->offset_in + 3 * i)));
    const V3 tip = add(anchor, mul(qrot(w, vload(t->axes + 9 * i + 3)), t->tail_length[i]));
    qstore(t->anim_rot + 4 * i, w);
    qstore(t->pre_rot + 4 * i, w);
    qstore(t->dev_rot + 4 * i, w);
    vstore(t->pre_pos + 3 * i, anchor);
    vstore(t->dev_pos + 3 * i, anchor);
    vstore(t->mass + 3 * i, tip);
    vstore(t->memory + 3 * i, tip);
    t->pulled[i] = t->changed[i] = t->deviated[i] = 0;
    float* out = t->local_out + 4 * i;
    const bool finite = is_rotation_input(in);
    if (finite) { out[0] = in[0]; out[1] = in[1]; out[2] = in[2]; out[3] = in[3]; }
    else qstore(out, q);
    world_point(r, anchor, t->joint_pos + 3 * i);
    world_point(r, tip, t->tail_pos + 3 * i);
  }
  t->pose_valid = 1;
}

}  // namespace

bool tree_has_pushes(const Tree* t) {
  if (!t->pushing) return false;
  for (int32_t i = 0; i < 3 * t->count; ++i)
    if (t->push_left[i] != 0.f) return true;
  for (int32_t i = 0; i < t->count; ++i)
    if (t->twist_left[i] != 0.f) return true;
  return false;
}

void tree_targets(Tree* t) {
  // From what the views and the snapshot hold (so a restored tree gives the same): the joint
  // positions, the animated frames and the parents' deviated rotations.
  for (int32_t i = 0; i < t->count; ++i) {
    float* gp = t->target_pos + 3 * i;
    const float* tp = t->tail_pos + 3 * i;
    if (t->err[2 * i] == 0.f && t->err[2 * i + 1] == 0.f) {  // the bar is on its target direction
      gp[0] = tp[0]; gp[1] = tp[1]; gp[2] = tp[2];
      continue;
    }
    const int32_t p = t->parent[i];
    const Q4 f = t->hot[i].parent_space
        ? qmul(p >= 0 ? qload(t->dev_rot + 4 * p) : t->root_rotation, qnormalize(qload(t->local_in + 4 * i)))
        : qload(t->anim_rot + 4 * i);
    const V3 aim = add(vload(t->joint_pos + 3 * i), mul(qrot(f, vload(t->axes + 9 * i + 3)), t->tail_length[i]));
    vstore(gp, aim);
  }
}

void tree_pose(Tree* t) {
  take_offsets(t);
  pre_pose(t, false, t->local_in);
  memset(t->changed, 0, size_t(uint32_t(t->count)));
  forward_pass(t, pdl_WorldDef{}, 0.f, false, true, V3{0.f, 0.f, 0.f}, t->local_in, kNoFade);
  t->pose_valid = 1;
}

namespace {

// The fade of the driven parts (coupling 'tree') `quiet` seconds after the tree's last input,
// for deadline T: 1 until kFadeFrom T, then smoothly (C1: no jolt) down to 0 at T.
double fade_at(double quiet, double deadline) {
  if (!(deadline > 0.0)) return 0.0;
  const double x = (quiet / deadline - kFadeFrom) / (1.0 - kFadeFrom);
  if (x <= 0.0) return 1.0;
  if (x >= 1.0) return 0.0;
  return (1.0 - x) * (1.0 - x) * (1.0 + 2.0 * x);
}

// The fade's factors over a step of h from `quiet` (integrate_driven): the ratios over its two
// halves, and its level at mid-step.
void fade_over(double quiet, double h, float deadline, float* fade) {
  const double w0 = fade_at(quiet, deadline), wm = fade_at(quiet + 0.5 * h, deadline), w1 = fade_at(quiet + h, deadline);
  fade[0] = w0 > 0.0 ? float(wm / w0) : 0.f;
  fade[1] = wm > 0.0 ? float(w1 / wm) : 0.f;
  fade[2] = float(wm);
}

// The rotation a fraction k of the way from p to q (normalised lerp, the short way round).
Q4 qblend(Q4 p, Q4 q, float k) {
  if (p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w < 0.f) q = Q4{-q.x, -q.y, -q.z, -q.w};
  return qnormalize(Q4{p.x + (q.x - p.x) * k, p.y + (q.y - p.y) * k, p.z + (q.z - p.z) * k, p.w + (q.w - p.w) * k});
}

// Contact passes per substep, at most (each finds the joints still inside and pushes them out).
constexpr int32_t kContactPasses = 4;
constexpr float kPassDepth = 2e-3f;  // share of the reach: 0.3 mm for a 15 cm sphere

// Whether a collider the tree could touch moved this step (then a sleeping tree wakes).
bool colliders_moved(const Tree* t, const Contacts& cs) {
  for (int32_t k = 0; k < cs.total(); ++k) {
    const Collider& c = cs.at(k);
    if (!((t->collide_mask >> c.def.group) & 1u)) continue;
    if (c.def.tree != 0) return true;  // riding on a tree: assume it moves
    for (int a = 0; a < 3; ++a) if (c.from_pos[a] != c.to_pos[a]) return true;
    if (memcmp(&c.from_rot, &c.to_rot, sizeof(Q4)) != 0) return true;
  }
  return false;
}

// The contacts of this substep (find_contacts left each pushed joint's displacement in t->hit):
// the pose of the substep takes them as pushes (son pursuit, then father pursuit placing the
// tree, no integration), and each pushed joint loses the part of its rate that points back into
// the collider. The deadline counts from here, as from a push.
void take_contacts(Tree* t, const pdl_WorldDef& wd, float h, bool last, V3 air, const float* input) {
  const int32_t n = t->count;
  float* before = t->goal;  // (the pushes' scratch: each pushed joint's error before, 2 of its 3 slots)
  for (int32_t i = 0; i < n; ++i) {
    before[3 * i] = t->err[2 * i];
    before[3 * i + 1] = t->err[2 * i + 1];
  }
  adopt_pose(t);
  memset(t->changed, 0, size_t(uint32_t(n)));
  backward_pass(t, wd, t->hit, true);
  // Only what the contacts moved (son pursuit stops at joints that collide with nothing: the body
  // under a strand of hair) and what hangs below it is posed again: the rest is as it was. (Not
  // with limits: their soft edge brakes in every pass.)
  const uint8_t* only = nullptr;
  if (g_contact_subset && !t->limited) {
    uint8_t* reach = t->reach;
    for (int32_t i = 0; i < n; ++i) {
      const int32_t p = t->parent[i];
      reach[i] = (t->pulled[i] != 0 || (p >= 0 && reach[p] != 0)) ? 1 : 0;
    }
    only = reach;
  }
  forward_pass(t, wd, h, false, last, air, input, kNoFade, only);
  for (int32_t i = 0; i < n; ++i) {
    const float* hit = t->hit + 3 * i;
    if (hit[0] == 0.f && hit[1] == 0.f && hit[2] == 0.f) continue;
    const float da = t->err[2 * i] - before[3 * i], db = t->err[2 * i + 1] - before[3 * i + 1];
    const float d2 = da * da + db * db;
    if (!(d2 > 0.f)) continue;
    const float k = 1.f / sqrt_f(d2), na = da * k, nb = db * k;  // out of the collider, in error space
    float* v = t->rate + 2 * i;
    const float vn = v[0] * na + v[1] * nb;
    if (vn < 0.f) { v[0] -= vn * na; v[1] -= vn * nb; }
    float* dv = t->drv_rate + 2 * i;
    const float dn = dv[0] * na + dv[1] * nb;
    if (dn < 0.f) { dv[0] -= dn * na; dv[1] -= dn * nb; }
  }
  t->quiet = 0.f;
  t->awake = 1;
}

// Fine steps (coupling 'tree'): a joint that would turn by more than kMaxTurn over a substep (a
// short bar under a parent that was hit hard: a finger under a hand, a tentacle's tip) takes the
// substep in finer steps, with all its descendants, its parent's motion over the substep
// interpolated (its anchor on the arc the parent's turn sweeps). Over one long step its drag would
// follow one chord of that path, and its swing could wrap: a pop. The rest of the tree takes the
// substep whole, as before.

// About how much of its error a spring of natural frequency w0 and damping ratio zeta closes from
// rest over h, 1 - p00 of its transition, from y = w0 h: y^2 / 2 for a short step, y / (2 zeta)
// for a long one overdamped, at most 2 (within 1.5x of it for y up to 3: an estimate, without the
// exponentials).
inline float closing(float y, float zeta) {
  const float c = y * y / (2.f + 2.f * zeta * y);
  return c < 2.f ? c : 2.f;
}

// The subtrees that take a substep in finer steps (fine_steps): each one's root's parent (-1: the
// tree's root or a kinematic joint, whose motion there is nothing to interpolate of) and its count.
struct FineRoots {
  int32_t count;
  int32_t parent[kMaxFineRoots];
  int32_t steps[kMaxFineRoots];
};

// Coupling 'tree': the finer steps this substep of h needs (the most of any subtree; 1: none).
// t->fine_group labels each joint: 0, it takes the substep whole; r + 1, it is in the subtree of
// root r (a joint that would turn by more than kMaxTurn, with all its descendants; past
// kMaxFineRoots roots, the rest take it whole), whose count is the most any of its joints needs.
int32_t fine_steps(Tree* t, float h, FineRoots* fr) {
  const int32_t n = t->count;
  uint8_t* group = t->fine_group;
  int32_t fine = 1;
  fr->count = 0;
  float* turns = t->pull_weight;  // each joint's turn over the substep (son pursuit's scratch)
  for (int32_t i = 0; i < n; ++i) {
    const int32_t p = t->parent[i];
    group[i] = p >= 0 ? group[p] : 0;  // (under a finely stepped joint: finely stepped as well)
    turns[i] = 0.f;
    if (t->hot[i].kinematic) continue;
    // Its turn over the substep, where one long step would be off: its driven part's (from where it
    // is now toward zero by about 1 - p00 of its follower's transition), and its own part's (the
    // same with its own spring, its rate's on top) only where it sweeps a child's anchor by more
    // than kMaxTurn of that child's bar (the children follow a chord of its path: a joint's own
    // motion is exact over any step). Then its anchor's sweep by its parent's turn, over its bar.
    const float va = t->rate[2 * i], vb = t->rate[2 * i + 1], ea = t->err[2 * i], eb = t->err[2 * i + 1];
    const float da = t->drv[2 * i], db = t->drv[2 * i + 1];
    float own = 0.f, driven = 0.f;
    if (va != 0.f || vb != 0.f || ea != 0.f || eb != 0.f) {
      const float oa = ea - da, ob = eb - db;
      own = sqrt_f(va * va + vb * vb) * h;
      if (oa != 0.f || ob != 0.f) own += sqrt_f(oa * oa + ob * ob) * closing(float(t->w0[i]) * h, float(t->params[i].damping_ratio));
      if (da != 0.f || db != 0.f) driven = sqrt_f(da * da + db * db) * closing(float(t->wf[i]) * h, 1.f);
    }
    turns[i] = own + driven;
    // (Under the root or the animation, there is no parent's motion to interpolate: the anchor is
    // where the pre-pose put it.)
    const bool free_parent = p >= 0 && !t->hot[p].kinematic;
    const float turn = driven + (own * t->child_lever[i] > kMaxTurn ? own : 0.f) +
                       (free_parent && turns[p] > 0.f ? turns[p] * t->lever[i] : 0.f);
    if (!(turn > kMaxTurn)) continue;
    if (group[i] == 0) {
      if (fr->count == kMaxFineRoots) continue;
      fr->parent[fr->count] = free_parent ? p : -1;
      fr->steps[fr->count] = 1;
      group[i] = uint8_t(++fr->count);
    }
    const double want = double(turn) / double(kMaxTurn);
    const int32_t k = want >= double(kMaxFineSteps) ? kMaxFineSteps : int32_t(want) + 1;
    int32_t& steps = fr->steps[group[i] - 1];
    if (k > steps) steps = k;
    if (k > fine) fine = k;
  }
  return fine;
}

// The substep's integrating pass when fine_steps found subtrees that take finer steps: the rest of
// the tree whole, then the subtrees of each count together. faded_from: the quiet time the
// substep's fade starts from (-1: `fade` is not a fade). (Out of line: most passes have none.)
__attribute__((noinline)) void fine_pass(Tree* t, const pdl_WorldDef& wd, float h, bool last, V3 air,
                                         const float* input, const float* fade, double faded_from, const FineRoots& fr,
                                         bool push_drift) {
  const int32_t n = t->count;
  const uint8_t* group = t->fine_group;
  uint8_t* part = t->reach;  // the joints of a pass (the contact passes' scratch)
  for (int32_t i = 0; i < n; ++i) part[i] = group[i] == 0 ? 1 : 0;
  forward_pass(t, wd, h, true, last, air, input, fade, part, 0, -1, push_drift);
  uint8_t done[kMaxFineRoots] = {};
  for (;;) {
    int32_t fine = 0;  // the largest count left
    for (int32_t r = 0; r < fr.count; ++r)
      if (!done[r] && fr.steps[r] > fine) fine = fr.steps[r];
    if (fine == 0) break;
    // This count's subtrees; their roots' parents' frames and anchors at the substep's start and
    // end, and whether they moved.
    int32_t parents[kMaxFineRoots], count = 0;
    Q4 from_rot[kMaxFineRoots], to_rot[kMaxFineRoots];
    V3 from_pos[kMaxFineRoots], to_pos[kMaxFineRoots];
    uint8_t moved[kMaxFineRoots];
    uint8_t in[kMaxFineRoots + 1] = {};
    for (int32_t r = 0; r < fr.count; ++r) {
      if (done[r] || fr.steps[r] != fine) continue;
      done[r] = 1;
      in[r + 1] = 1;
      const int32_t p = fr.parent[r];
      if (p < 0) continue;
      int32_t k = 0;
      while (k < count && parents[k] != p) ++k;
      if (k < count) continue;
      parents[count] = p;
      from_rot[count] = qload(t->pre_rot + 4 * p);
      to_rot[count] = qload(t->dev_rot + 4 * p);
      from_pos[count] = vload(t->pre_pos + 3 * p);
      to_pos[count] = vload(t->dev_pos + 3 * p);
      moved[count] = t->changed[p];
      ++count;
    }
    int32_t first = n, end = 0;  // the range of the part's joints
    for (int32_t i = 0; i < n; ++i) {
      part[i] = in[group[i]];
      if (part[i]) { if (i < first) first = i; end = i + 1; }
    }
    // Inertia's hold (the mass kept off the pre-pose's bar end): a share of it in each finer step.
    float* lag = t->spin;  // (son pursuit's scratch)
    for (int32_t i = first; i < end; ++i) {
      if (!part[i] || t->pulled[i] != 2) continue;
      const int32_t p = t->parent[i];
      const Q4 f = t->hot[i].parent_space ? qmul(p >= 0 ? qload(t->pre_rot + 4 * p) : t->root_rotation, qnormalize(qload(input + 4 * i)))
                                          : qload(t->anim_rot + 4 * i);
      Q4 dev, local;
      V3 tip;
      deviate(t, i, f, vload(t->pre_pos + 3 * i), t->err[2 * i], t->err[2 * i + 1], t->twisting ? t->twist[2 * i] : 0.f,
              &dev, &tip, &local);
      vstore(lag + 3 * i, mul(sub(vload(t->mass + 3 * i), tip), 1.f / float(fine)));
      vstore(t->mass + 3 * i, add(tip, vload(lag + 3 * i)));
    }
    const float hf = float(double(h) / double(fine));
    float fade_k[3] = {fade[0], fade[1], fade[2]};
    for (int32_t k = 1; k <= fine; ++k) {
      const float u = float(k) / float(fine);
      for (int32_t r = 0; r < count; ++r) {
        if (!moved[r]) continue;
        const int32_t p = parents[r];
        qstore(t->pre_rot + 4 * p, k == 1 ? from_rot[r] : qload(t->dev_rot + 4 * p));  // (where the last step left it)
        qstore(t->dev_rot + 4 * p, k == fine ? to_rot[r] : qblend(from_rot[r], to_rot[r], u));
        vstore(t->dev_pos + 3 * p, k == fine ? to_pos[r] : add(from_pos[r], mul(sub(to_pos[r], from_pos[r]), u)));
        t->changed[p] = 1;
      }
      if (faded_from >= 0.0) fade_over(faded_from + double(k - 1) * double(hf), double(hf), t->deadline, fade_k);
      // (A joint of a fine subtree that son pursuit pulled takes the pull as a jump, at its first step.)
      forward_pass(t, wd, hf, true, last && k == fine, air, input, fade_k, part, first, end);
      if (k == fine) break;
      for (int32_t i = first; i < end; ++i) {  // this step's pose is the next one's pre-pose
        if (!part[i]) continue;
        memcpy(t->pre_rot + 4 * i, t->dev_rot + 4 * i, sizeof(float) * 4);
        memcpy(t->pre_pos + 3 * i, t->dev_pos + 3 * i, sizeof(float) * 3);
        if (t->pulled[i] == 2) {
          vstore(t->mass + 3 * i, add(vload(t->memory + 3 * i), vload(lag + 3 * i)));
        } else {
          memcpy(t->mass + 3 * i, t->memory + 3 * i, sizeof(float) * 3);
          t->pulled[i] = 0;
        }
      }
    }
    for (int32_t r = 0; r < count; ++r) {
      const int32_t p = parents[r];
      qstore(t->pre_rot + 4 * p, from_rot[r]);
      t->changed[p] = moved[r];
    }
  }
  // (The pre-pose of the fine joints is their last finer step's: what a contact pass reads of it,
  // the anchors and frames at the substep's end, are the same.)
}

// Moves the root to `position` within a step: the inertia memory, relative to the root, follows.
void move_root(Tree* t, const double* position, Q4 rotation) {
  shift_memory(t, t->root_position, position);
  for (int c = 0; c < 3; ++c) t->root_position[c] = position[c];
  t->root_rotation = rotation;
}

}  // namespace

bool g_fine_steps = true;

void tree_step(Tree* t, const pdl_WorldDef& wd, float h, int32_t substeps, const Wind& wind, double t0,
               const Contacts* contacts) {
  t->integrated = 0;
  if (t->contacts != 0 || t->touched) {
    memset(t->contact, 0, sizeof(float) * 3 * size_t(t->count));  // (a view: zero where none)
    t->touched = 0;
  }
  t->contacts = 0;
  if (t->count <= 0) return;  // (never: trees have at least one joint)
  take_offsets(t);
  if (t->fresh) {
    // The first step takes its own pose (this animation, this root) as the previous one, so that
    // inertia reacts to motion, not to the pose the tree was created in.
    remember_input(t);
    remember_frame(t);
    tree_pose(t);
    t->fresh = 0;
  }
  // The inertial frame's motion is not felt: it carries the held mass points with it.
  const bool frame_move = t->has_inertia && frame_moved(t);
  if (!t->awake) {
    if (tree_has_pushes(t) || wind.strength > 0.0 || t->heavy || (t->has_inertia && root_or_animation_moved(t)) || frame_move) t->awake = 1;
    // A collider may touch it: one that moved, or any while the tree's animation or root moves.
    if (contacts && (root_or_animation_moved(t) || colliders_moved(t, *contacts))) t->awake = 1;
    if (!t->awake) {  // asleep: the output is the animation, nothing is integrated
      remember_frame(t);
      if (!root_or_animation_moved(t)) return;  // and it is already there: no work at all
      follow_root(t);
      pose_at_rest(t);
      return;
    }
  }
  const bool moved_input = root_or_animation_moved(t) || frame_move;
  // Unchanged animation and root (a still character, a settling cloth, later substeps): the
  // last pose is the pre-pose.
  const bool same_input = t->pose_valid && !moved_input;
  const bool coupled = wd.coupling == PDL_COUPLING_TREE;
  const bool felt = t->has_inertia && moved_input;  // the motion drives the tree (inertia)
  // With inertia, a frame's root and animation move across its substeps, not in the first one.
  const bool lerp = felt && substeps > 1;
  double from_position[3], to_position[3];
  const Q4 from_rotation = t->prev_root_rotation, to_rotation = t->root_rotation;
  for (int c = 0; c < 3; ++c) { from_position[c] = t->prev_root_position[c]; to_position[c] = t->root_position[c]; }
  // Where the inertial frame is, as the substeps go (its motion is spread as the root's is).
  double frame_at[3] = {t->prev_frame_position[0], t->prev_frame_position[1], t->prev_frame_position[2]};
  Q4 frame_rot = t->prev_frame_rotation;
  if (lerp) {
    for (int c = 0; c < 3; ++c) t->root_position[c] = from_position[c];  // (the memory is relative to it)
    t->root_rotation = from_rotation;
  } else {
    follow_root(t);
    if (frame_move) carry_memory(t, frame_at, frame_rot, t->frame_position, t->frame_rotation);
  }
  const int32_t iterations = tree_iterations(t, wd);
  for (int32_t s = 0; s < substeps; ++s) {
    const bool last = s == substeps - 1;
    const float* input = t->local_in;
    if (lerp) {
      if (last) {
        t->lerp_offsets = 0;
        move_root(t, to_position, to_rotation);
        if (frame_move) carry_memory(t, frame_at, frame_rot, t->frame_position, t->frame_rotation);
      } else {
        const float k = float(s + 1) / float(substeps);
        double at[3];
        for (int c = 0; c < 3; ++c) at[c] = from_position[c] + (to_position[c] - from_position[c]) * double(k);
        move_root(t, at, qblend(from_rotation, to_rotation, k));
        if (frame_move) {
          double next[3];
          for (int c = 0; c < 3; ++c) next[c] = t->prev_frame_position[c] + (t->frame_position[c] - t->prev_frame_position[c]) * double(k);
          const Q4 next_rot = qblend(t->prev_frame_rotation, t->frame_rotation, k);
          carry_memory(t, frame_at, frame_rot, next, next_rot);
          for (int c = 0; c < 3; ++c) frame_at[c] = next[c];
          frame_rot = next_rot;
        }
        for (int32_t i = 0; i < t->count; ++i)
          qstore(t->lerp_in + 4 * i, qblend(qload(t->last_input + 4 * i), qload(t->local_in + 4 * i), k));
        input = t->lerp_in;
        if (t->offsets_moved) {
          for (int32_t i = 0; i < 3 * t->count; ++i)
            t->lerp_offset[i] = t->last_offset[i] + (t->offset_in[i] - t->last_offset[i]) * k;
          t->lerp_offsets = 1;
        }
      }
      pre_pose(t, true, input);
    } else if (same_input || s > 0) {
      reuse_pose(t);
    } else {
      pre_pose(t, true, input);
    }
    bool spread_pushes, full_shares;
    const bool pushed = take_pushes(t, h, &spread_pushes, &full_shares);
    // Shares of pushes spread over time (and one son-pursuit pass, no twist) are drifts over the
    // substep: the pulled joints integrate toward where the share puts them, the rest feel their
    // motion as father pursuit does, all centred on the push (orders 1.69-1.93 where the jumps gave
    // 0.8-1.0: pendula_composition --spread-pushes). A push that lands at once is a jump, which the
    // tree takes before it integrates (below).
    const bool push_drift = pushed && coupled && spread_pushes && iterations == 1 && !t->twist_pushed;
    // The deadline's clock: it starts again at every input; the driven parts fade out after. An
    // input that lasts the substep (motion felt through inertia, wind, a share of a push spread
    // over time) starts it at its end; a push that lands at once is applied at the start of its
    // substep, so the deadline counts from there, the same instant at any frame rate.
    float fade[3] = {1.f, 1.f, 1.f};  // the two halves' ratios, and the level at mid-step
    double faded_from = -1.0;         // the quiet time the fade starts from (-1: no fade)
    if (felt || wind.strength > 0.0 || t->heavy || (!pushed && !coupled) || push_drift) {
      t->quiet = 0.f;
    } else if (pushed) {
      t->quiet = h < t->deadline ? h : t->deadline;
    } else {
      faded_from = double(t->quiet);
      const double q1 = faded_from + double(h);
      fade_over(faded_from, double(h), t->deadline, fade);
      t->quiet = float(q1 < double(t->deadline) ? q1 : double(t->deadline));
    }
    memset(t->changed, 0, size_t(uint32_t(t->count)));
    // Held over the substep; gusts as they reach this tree's root (so each cloth chain has its own).
    const V3 air = wind_at(wind, t0 + (double(s) + 0.5) * double(h), t->root_position);
    if (pushed && iterations > 1) {
      aim_goals(t);
      for (int32_t k = 1; k < iterations; ++k) {
        backward_pass(t, wd, t->hit);
        forward_pass(t, wd, h, false, false, air, input, kNoFade);
        residual_hits(t);
        adopt_pose(t);
        memset(t->changed, 0, size_t(uint32_t(t->count)));
      }
    }
    if (pushed) {
      // (A spread push's drift reads where the pulled mass points started: t->goal, free here as
      // push_drift takes one son-pursuit pass.)
      if (push_drift) {
        memcpy(t->goal, t->mass, sizeof(float) * 3 * size_t(t->count));
        if (extrapolates(t, h, full_shares)) central_pull(t, wd);
        else backward_pass(t, wd, t->hit);
        extrapolate_shares(t, h, full_shares);
      } else {
        backward_pass(t, wd, t->hit);
      }
      if (coupled && !push_drift) {
        // A push is a jump: the tree takes it (and father pursuit passes it down) before it
        // integrates, so that the children feel the jump when it happens and not as a drift
        // over the substep (which would make every response to a push late by h / 2).
        forward_pass(t, wd, h, false, false, air, input, kNoFade);
        adopt_pose(t);
        memset(t->changed, 0, size_t(uint32_t(t->count)));
      }
    }
    if (!push_drift) t->share_h = 0.f;
    float* start = t->pull;  // the mass points at the substep's start (son pursuit's scratch)
    if (contacts) memcpy(start, t->memory, sizeof(float) * 3 * size_t(t->count));
    FineRoots fr;
    if (coupled && g_fine_steps && !wd.whole_substeps && fine_steps(t, h, &fr) > 1) fine_pass(t, wd, h, last, air, input, fade, faded_from, fr, push_drift);
    else forward_pass(t, wd, h, true, last, air, input, fade, nullptr, 0, -1, push_drift);
    if (contacts) {
      // Several joints pushed at once do not all land exactly (son pursuit sums their pulls,
      // father pursuit holds the children of what moved): a few passes settle them.
      // A later pass is taken only for a push deeper than kPassDepth of its reach.
      for (int32_t pass = 0; pass < kContactPasses; ++pass) {
        float deepest;
        const int32_t found = find_contacts(t, *contacts, s, substeps, pass == 0 ? start : nullptr, t->hit, &deepest);
        if (pass == 0 && found > t->contacts) t->contacts = found;
        if (found == 0 || (pass > 0 && deepest < kPassDepth)) break;
        for (int32_t i = 0; i < 3 * t->count; ++i) t->contact[i] += t->hit[i];
        t->touched = 1;
        take_contacts(t, wd, h, last, air, input);
      }
    }
    t->pose_valid = 1;
  }
  if (lerp) remember_input(t);
  remember_frame(t);
  if (wd.sleep && wind.strength == 0.0 && !t->heavy && t->contacts == 0 && try_sleep(t)) pose_at_rest(t);
}

void tree_teleport(Tree* t, const double* position, Q4 rotation) {
  // The pose at the new root transform, with the current errors, is the old one moved rigidly:
  // posing there makes it the inertia memory, exactly (so nothing reacts).
  for (int c = 0; c < 3; ++c) t->root_position[c] = t->prev_root_position[c] = position[c];
  t->root_rotation = t->prev_root_rotation = rotation;
  remember_frame(t);  // (the inertial frame's move since the last step is not felt either)
  tree_pose(t);
}

void tree_reset(Tree* t) {
  const size_t n = sizeof(float) * size_t(uint32_t(t->count));
  memset(t->err, 0, 2 * n);
  memset(t->rate, 0, 2 * n);
  memset(t->drv, 0, 2 * n);
  memset(t->drv_rate, 0, 2 * n);
  memset(t->twist, 0, 2 * n);
  memset(t->twist_left, 0, n);
  memset(t->twist_hit, 0, n);
  memset(t->push_time, 0, n);
  memset(t->push_left, 0, 3 * n);
  memset(t->hit, 0, 3 * n);
  memset(t->contact, 0, 3 * n);
  t->pushing = t->twist_pushed = t->twisting = 0;
  t->peak = 0.f;
  t->quiet = t->deadline;  // nothing is driven any more
  t->contacts = 0;
  t->awake = 1;  // (its next step finds nothing to do and sleeps)
  t->fresh = 1;  // the next step takes its pose as the previous one: inertia does not react to the cut
  tree_pose(t);  // the output is the animation now
}

namespace {

// Gives joint j the error and twist that keep its deviated frame (as of the last step: its bar's
// world direction and its turn about it) in the target frame of `space`, or zero when kinematic;
// updates its deviated rotation. Only maxAngle and the twist's range (`twist_range`) can move it.
// Returns whether that rotation changed (then its 'parent'-space children must follow).
bool reexpress_joint(Tree* t, int32_t j, int32_t space, bool kinematic, double max_angle, const double* twist_range) {
  const int32_t p = t->parent[j];
  const Q4 q = qnormalize(qload(t->local_in + 4 * j));
  const Q4 dp = p >= 0 ? qload(t->dev_rot + 4 * p) : t->root_rotation;
  const Q4 f = space == PDL_SPACE_PARENT ? qmul(dp, q) : qload(t->anim_rot + 4 * j);
  const float* axes = t->axes + 9 * j;
  float* e = t->err + 2 * j;
  float* v = t->rate + 2 * j;
  float* w = t->twist + 2 * j;
  t->drv[2 * j] = t->drv[2 * j + 1] = t->drv_rate[2 * j] = t->drv_rate[2 * j + 1] = 0.f;  // all its own now
  if (kinematic) {
    e[0] = e[1] = v[0] = v[1] = w[0] = w[1] = 0.f;
  } else {
    const Q4 d = qload(t->dev_rot + 4 * j);
    const V3 bar = qrot(d, vload(axes + 3));  // world direction, kept
    const V3 bf = qrot(qconj(f), bar);
    swing_error(V3{dot(bf, vload(axes)), dot(bf, vload(axes + 3)), dot(bf, vload(axes + 6))}, &e[0], &e[1]);
    clamp_swing(float(max_angle), &e[0], &e[1], &v[0], &v[1]);
    // The rest of the frame's turn, (F swing)^-1 D, is about the bar: the twist (its rate kept).
    const Q4 s = e[0] == 0.f && e[1] == 0.f ? qidentity() : joint_swing(axes, e[0], e[1]).local;
    Q4 r = qmul(qconj(qmul(f, s)), d);
    if (r.w < 0.f) r = Q4{-r.x, -r.y, -r.z, -r.w};
    const float along = r.x * axes[3] + r.y * axes[4] + r.z * axes[5];
    double tw = 2.0 * atan2_d(double(along), double(r.w));
    if (abs_d(tw) < 1e-6) tw = 0.0;  // rounding (a frame the two spaces share but for the swing)
    if (tw < twist_range[0]) tw = twist_range[0];
    if (tw > twist_range[1]) tw = twist_range[1];
    w[0] = flush(float(tw));
    if (w[0] != 0.f || w[1] != 0.f) t->twisting = 1;
  }
  const bool zero = e[0] == 0.f && e[1] == 0.f && w[0] == 0.f;
  const Q4 dev = zero ? f : qmul(f, joint_local(axes, e[0], e[1], w[0]));
  const bool changed = !same4(&dev.x, t->dev_rot + 4 * j);
  qstore(t->dev_rot + 4 * j, dev);
  if (!zero || w[1] != 0.f) t->awake = 1;
  return changed;
}

}  // namespace

void tree_reexpress(Tree* t, int32_t i, const pdl_JointParams& next) {
  const pdl_JointParams& prev = t->params[i];
  if (next.kinematic != prev.kinematic) {
    // The children's driven parts (coupling 'tree') become their own: a child under a kinematic
    // parent has none, and under a newly free one it starts without.
    for (int32_t c = i + 1; c < t->count; ++c)
      if (t->parent[c] == i) t->drv[2 * c] = t->drv[2 * c + 1] = t->drv_rate[2 * c] = t->drv_rate[2 * c + 1] = 0.f;
  }
  if (next.target_space == prev.target_space && next.kinematic == prev.kinematic) return;
  if (!next.kinematic && !prev.kinematic) {
    // A root's 'world' and 'parent' frames are one and the same: then nothing changes.
    const int32_t p = t->parent[i];
    const Q4 f_parent = qmul(p >= 0 ? qload(t->dev_rot + 4 * p) : t->root_rotation,
                             qnormalize(qload(t->local_in + 4 * i)));
    if (same4(&f_parent.x, t->anim_rot + 4 * i)) return;
  }
  // The new frame keeps the joint's deviated frame, bar and twist, up to rounding and to maxAngle
  // and the twist's range; where those moved it, the 'parent'-space joints riding on it are
  // re-expressed in turn, keeping theirs.
  memset(t->changed, 0, size_t(uint32_t(t->count)));
  t->changed[i] = reexpress_joint(t, i, next.target_space, next.kinematic != 0, next.max_angle, next.limit_twist) ? 1 : 0;
  for (int32_t c = i + 1; c < t->count; ++c) {
    const int32_t p = t->parent[c];
    const pdl_JointParams& prm = t->params[c];
    if (p < 0 || !t->changed[p] || prm.target_space != PDL_SPACE_PARENT || prm.kinematic) continue;
    t->changed[c] = reexpress_joint(t, c, PDL_SPACE_PARENT, false, prm.max_angle, prm.limit_twist) ? 1 : 0;
  }
}

}  // namespace pdl
