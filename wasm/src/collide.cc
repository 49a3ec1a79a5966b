// collide.cc: colliders (pdl_World_AddCollider) and the contacts of a substep.
//
// A contact is a push (the paper's perturbation): at the end of a substep every joint whose mass
// point (a sphere of its collision radius) or bar (a capsule from its anchor) is inside a collider
// is given the displacement that puts it back on the surface; tree_step then runs son pursuit and
// the placing pass of father pursuit on those pushes, as for pdl_Tree_Perturb, and drops the part
// of each pushed joint's rate that points into the surface (an inelastic contact: nothing bounces,
// a joint resting on a collider comes to rest).
//
// No tunnelling: a collider that moves relative to a tree makes the tree take more substeps, so
// that it moves at most half its radius per substep (contact_substeps), and a mass point whose path
// over a substep crosses a sphere or a capsule stops where it enters it (a swept test, in the
// collider's frame so that the collider's own motion counts).
#include "core.h"
#include "slots.h"

namespace pdl {
namespace {

SlotTable g_colliders;

Collider* get_collider(pdl_ColliderId id) {
  Collider* c = static_cast<Collider*>(g_colliders.find(id));
  if (!c) fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_COLLIDER, -1, -1, double(id));
  return c;
}

Q4 to_q(const double* q) { return qnormalize(Q4{float(q[0]), float(q[1]), float(q[2]), float(q[3])}); }

Q4 nlerp(Q4 p, Q4 q, float k) {
  if (p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w < 0.f) q = Q4{-q.x, -q.y, -q.z, -q.w};
  return qnormalize(Q4{p.x + (q.x - p.x) * k, p.y + (q.y - p.y) * k, p.z + (q.z - p.z) * k, p.w + (q.w - p.w) * k});
}

float clamp01(float x) { return x < 0.f ? 0.f : x > 1.f ? 1.f : x; }

// A contact shallower than this share of the reach (radius plus the joint's) is none: a joint
// put on the surface is found there again only by rounding, and would be pushed forever.
constexpr float kSlop = 1e-4f;

// The point of the collider's core (its origin, or the capsule's axis segment) nearest to x, in
// the collider's frame.
V3 core_point(const pdl_ColliderDef& d, V3 x) {
  if (d.shape == PDL_SHAPE_CAPSULE || d.shape == PDL_SHAPE_INSIDE_CAPSULE) {
    const float h = float(d.half_length);
    return V3{0.f, x.y < -h ? -h : x.y > h ? h : x.y, 0.f};
  }
  return V3{0.f, 0.f, 0.f};
}

// Closest points of segments p0-p1 and q0-q1: the parameters (s on p, t on q) in [0, 1].
void closest_segments(V3 p0, V3 p1, V3 q0, V3 q1, float* s, float* t) {
  const V3 d1 = sub(p1, p0), d2 = sub(q1, q0), r = sub(p0, q0);
  const float a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  if (a <= 1e-20f && e <= 1e-20f) { *s = *t = 0.f; return; }
  if (a <= 1e-20f) { *s = 0.f; *t = clamp01(f / e); return; }
  const float c = dot(d1, r);
  if (e <= 1e-20f) { *t = 0.f; *s = clamp01(-c / a); return; }
  const float b = dot(d1, d2), den = a * e - b * b;
  float sc = den > 1e-20f ? clamp01((b * f - c * e) / den) : 0.f;
  float tc = (b * sc + f) / e;
  if (tc < 0.f) { tc = 0.f; sc = clamp01(-c / a); }
  else if (tc > 1.f) { tc = 1.f; sc = clamp01((b - c) / a); }
  *s = sc;
  *t = tc;
}

// The parameter on segment p0-p1 nearest to the collider's core, and that distance.
float nearest_on_path(const pdl_ColliderDef& d, V3 p0, V3 p1, float* dist) {
  float s, t;
  const float h = float(d.half_length);
  if (d.shape == PDL_SHAPE_CAPSULE) closest_segments(p0, p1, V3{0.f, -h, 0.f}, V3{0.f, h, 0.f}, &s, &t);
  else {
    const V3 dp = sub(p1, p0);
    const float a = dot(dp, dp);
    s = a > 1e-20f ? clamp01(-dot(p0, dp) / a) : 0.f;
  }
  const V3 x = add(p0, mul(sub(p1, p0), s));
  *dist = length(sub(x, core_point(d, x)));
  return s;
}

// The displacement (collider frame) that puts a mass point of radius r, at s at the substep's
// start and at e at its end, on the surface of the collider; zero when it is clear.
V3 point_push(const pdl_ColliderDef& d, float r, V3 s, V3 e) {
  const float R = float(d.radius);
  switch (d.shape) {
    case PDL_SHAPE_PLANE: return e.y < r - kSlop * (r > 1e-3f ? r : 1e-3f) ? V3{0.f, r - e.y, 0.f} : V3{0.f, 0.f, 0.f};
    case PDL_SHAPE_INSIDE_SPHERE:
    case PDL_SHAPE_INSIDE_CAPSULE: {
      const V3 q = core_point(d, e), off = sub(e, q);
      const float dist = length(off), lim = R - r > 0.f ? R - r : 0.f;
      if (dist <= lim + kSlop * R) return V3{0.f, 0.f, 0.f};
      return sub(add(q, mul(off, lim / dist)), e);
    }
    default: {  // sphere, capsule
      const float m = R + r;
      const V3 q = core_point(d, e), off = sub(e, q);
      const float dist = length(off);
      if (dist < m * (1.f - kSlop)) {
        V3 n = dist > 1e-6f * m ? mul(off, 1.f / dist) : sub(s, core_point(d, s));
        const float ln = length(n);
        n = ln > 1e-12f ? mul(n, 1.f / ln) : V3{0.f, 1.f, 0.f};
        return sub(add(q, mul(n, m)), e);
      }
      // Clear at the end: did the path cross the collider? (It started outside and came nearer
      // than m.) Then the point stops where it entered: bisection on the path before its nearest.
      // (The distance to the core changes by at most the path's length along it: a point that
      // ends farther than that beyond the surface never came near.)
      if (dist - length(sub(e, s)) >= m) return V3{0.f, 0.f, 0.f};
      const float ds = length(sub(s, core_point(d, s)));
      if (ds < m) return V3{0.f, 0.f, 0.f};
      float near;
      const float tn = nearest_on_path(d, s, e, &near);
      if (near >= m * (1.f - kSlop)) return V3{0.f, 0.f, 0.f};
      float lo = 0.f, hi = tn;  // outside at lo, inside at hi
      for (int k = 0; k < 24; ++k) {
        const float mid = 0.5f * (lo + hi);
        const V3 x = add(s, mul(sub(e, s), mid));
        if (length(sub(x, core_point(d, x))) < m) hi = mid; else lo = mid;
      }
      return sub(add(s, mul(sub(e, s), lo)), e);
    }
  }
}

// The displacement of the mass point (collider frame) that turns a bar from anchor a to mass
// point b, of radius r, out of a sphere or a capsule: the bar's point nearest to the core is
// pushed out, and the mass point moves by that over the point's share of the bar (about the
// anchor). Zero when the bar is clear, or touches only at its anchor (the parent's mass point).
V3 bar_push(const pdl_ColliderDef& d, float r, V3 a, V3 b) {
  if (d.shape != PDL_SHAPE_SPHERE && d.shape != PDL_SHAPE_CAPSULE) return V3{0.f, 0.f, 0.f};  // convex: the ends decide
  const float m0 = float(d.radius) + r;
  // Every point of the bar is within its length of the mass point: far from it, the bar is clear.
  if (length(sub(b, core_point(d, b))) - length(sub(b, a)) >= m0) return V3{0.f, 0.f, 0.f};
  float dist;
  const float t = nearest_on_path(d, a, b, &dist);
  const float m = float(d.radius) + r;
  if (dist >= m * (1.f - kSlop) || t < 0.05f || t >= 1.f) return V3{0.f, 0.f, 0.f};
  const V3 x = add(a, mul(sub(b, a), t));
  const V3 off = sub(x, core_point(d, x));
  const V3 n = dist > 1e-9f ? mul(off, 1.f / dist) : V3{1.f, 0.f, 0.f};
  return mul(n, (m - dist) / (t > 0.25f ? t : 0.25f));
}

// Whether joint i is joint j or one of its ancestors.
bool on_path_to(const Tree* t, int32_t i, int32_t j) {
  for (int32_t k = j; k >= 0; k = t->parent[k])
    if (k == i) return true;
  return false;
}

// The position of a collider that does not ride on this tree, relative to the tree's root, at
// fraction k of this step.
V3 position_at(const Tree* t, const Collider& c, float k) {
  double p[3];
  for (int a = 0; a < 3; ++a) p[a] = c.from_pos[a] + (c.to_pos[a] - c.from_pos[a]) * double(k) - t->root_position[a];
  return V3{float(p[0]), float(p[1]), float(p[2])};
}

// The collider's frame relative to the tree's root at fraction k of this step (riding on this
// tree: its joint's frame now).
void frame_at(const Tree* t, const Collider& c, bool own, float k, V3* pos, Q4* rot) {
  if (own) {
    const int32_t j = c.def.joint;
    const Q4 dj = qload(t->dev_rot + 4 * j);
    const double p[3] = {c.def.position[0], c.def.position[1], c.def.position[2]};
    *pos = add(vload(t->dev_pos + 3 * j), qrot(dj, V3{float(p[0]), float(p[1]), float(p[2])}));
    *rot = qmul(dj, to_q(c.def.rotation));
    return;
  }
  *pos = position_at(t, c, k);
  *rot = nlerp(c.from_rot, c.to_rot, k);
}

// The collider's frame in the world at the end of this step, from its definition (a world
// collider) or from its joint's output at the end of the last step (riding on a tree).
void world_frame(const Collider& c, double* pos, Q4* rot) {
  const Q4 local = to_q(c.def.rotation);
  if (c.def.tree == 0) {
    for (int a = 0; a < 3; ++a) pos[a] = c.def.position[a];
    *rot = local;
    return;
  }
  const Tree* t = get_tree(c.def.tree);
  const int32_t j = c.def.joint;
  const Q4 dj = qload(t->dev_rot + 4 * j);
  const V3 o = qrot(dj, V3{float(c.def.position[0]), float(c.def.position[1]), float(c.def.position[2])});
  const float* jp = t->joint_pos + 3 * j;
  pos[0] = double(jp[0]) + double(o.x);
  pos[1] = double(jp[1]) + double(o.y);
  pos[2] = double(jp[2]) + double(o.z);
  *rot = qmul(dj, local);
}

bool collides(const Tree* t, const Collider& c) { return (t->collide_mask >> c.def.group) & 1u; }

}  // namespace

bool g_broad_phase = true;
bool g_contact_subset = true;

int32_t find_contacts(Tree* t, const Contacts& cs, int32_t s, int32_t n, const float* start, float* hits, float* deepest) {
  // start null: a later pass over the same substep: the mass points are where the last pass left
  // them (no sweep), and only what that pass moved (t->changed) can have a new contact.
  const int32_t count = t->count;
  memset(hits, 0, sizeof(float) * 3 * size_t(count));
  *deepest = 0.f;
  const float k0 = float(s) / float(n), k1 = float(s + 1) / float(n);
  // Broad phase: a box around every joint's anchor and mass point, and the most any joint's test
  // below adds to a collider's reach (its radius, its bar, how far it moved). A sphere or capsule
  // farther from the box than its reach plus that cannot pass any joint's test, so it is skipped
  // whole: the same contacts, without a pass over the joints per collider (100 avatars in a world
  // would otherwise test every avatar against every avatar's colliders). `slack` keeps the skip
  // on the safe side of the joints' own float tests.
  // (Over the joints that collide with something: only they are tested below.)
  float lo[3] = {3e38f, 3e38f, 3e38f}, hi[3] = {-3e38f, -3e38f, -3e38f};
  float extra = 0.f, check = 0.f;
  for (int32_t i = 0; i < count; ++i) {
    if (!t->collide[i].mask) continue;
    const float* m = t->memory + 3 * i;
    const float* a = t->dev_pos + 3 * i;
    for (int c = 0; c < 3; ++c) {
      lo[c] = m[c] < lo[c] ? m[c] : lo[c]; hi[c] = m[c] > hi[c] ? m[c] : hi[c];
      lo[c] = a[c] < lo[c] ? a[c] : lo[c]; hi[c] = a[c] > hi[c] ? a[c] : hi[c];
      check += m[c] * 0.f + a[c] * 0.f;  // NaN if a coordinate is NaN or infinite
    }
    const float moved = start ? length(sub(vload(t->memory + 3 * i), vload(start + 3 * i))) : 0.f;
    const float e = t->collide[i].radius + t->tail_length[i] + moved;
    extra = e > extra ? e : extra;
    check += e * 0.f;
  }
  // (A NaN or an infinity anywhere: no broad phase, the joints' own tests decide as before.)
  const bool boxed = g_broad_phase && count > 0 && check == 0.f;
  for (int32_t k = 0; k < cs.total(); ++k) {
    const Collider& c = cs.at(k);
    if (!collides(t, c)) continue;
    const bool own = c.def.tree == cs.tree;
    const bool all = start || (own && t->changed[c.def.joint]);  // (its collider moved too)
    // Reach: nothing farther from the collider's origin than this (plus a joint's bar, radius and
    // motion) can touch it. Planes and the inside shapes have none.
    const bool bounded = c.def.shape == PDL_SHAPE_SPHERE || c.def.shape == PDL_SHAPE_CAPSULE;
    const float reach = float(c.def.radius + c.def.half_length);
    // The broad phase's test of a collider at c1 that moved by `swept` this substep.
    const auto far = [&](V3 c1, float swept) {
      float d2 = 0.f, size = 0.f;
      const float p[3] = {c1.x, c1.y, c1.z};
      for (int a = 0; a < 3; ++a) {
        const float out = p[a] < lo[a] ? lo[a] - p[a] : p[a] > hi[a] ? p[a] - hi[a] : 0.f;
        d2 += out * out;
        size += hi[a] - lo[a] + (p[a] < 0.f ? -p[a] : p[a]);
      }
      const float lim = reach + extra + swept;
      const float slack = 1e-4f + 1e-5f * (lim + size);
      return d2 > (lim + slack) * (lim + slack);
    };
    // Another tree's or the world's collider: its position alone first (frame_at's, without the
    // rotation), so that a far one costs no more than this.
    if (bounded && boxed && !own) {
      const V3 p0 = position_at(t, c, k0), p1 = position_at(t, c, k1);
      if (far(p1, length(sub(p1, p0)))) continue;
    }
    V3 c0, c1;
    Q4 q0, q1;
    frame_at(t, c, own, k1, &c1, &q1);
    if (own) { c0 = c1; q0 = q1; }  // (riding on this tree: its joint's frame now, whatever k)
    else frame_at(t, c, own, k0, &c0, &q0);
    const Q4 i0 = qconj(q0), i1 = qconj(q1);
    const uint32_t bit = 1u << c.def.group;
    const V3 sweep = sub(c1, c0);
    const float swept = length(sweep);
    if (bounded && boxed && own && far(c1, swept)) continue;
    for (int32_t i = 0; i < count; ++i) {
      const JointCollide& h = t->collide[i];
      if (!(h.mask & bit)) continue;
      if (!all && !t->changed[i]) continue;
      if (bounded) {
        // The bar (anchor to mass point) and the mass point's path, against the reach.
        const V3 m = vload(t->memory + 3 * i), a = vload(t->dev_pos + 3 * i);
        const float moved = start ? length(sub(m, vload(start + 3 * i))) : 0.f;
        const float lim = reach + h.radius + t->tail_length[i] + moved + swept;
        const V3 d = sub(m, c1);
        if (dot(d, d) > lim * lim) {
          const V3 e = sub(a, c1);
          if (dot(e, e) > lim * lim) continue;
        }
      }
      if (own && on_path_to(t, i, c.def.joint)) continue;
      const V3 b1 = qrot(i1, sub(vload(t->memory + 3 * i), c1));
      const V3 b0 = start ? qrot(i0, sub(vload(start + 3 * i), c0)) : b1;
      V3 push = point_push(c.def, h.radius, b0, b1);
      const V3 a1 = qrot(i1, sub(vload(t->dev_pos + 3 * i), c1));
      push = add(push, bar_push(c.def, h.radius, a1, add(b1, push)));
      if (push.x == 0.f && push.y == 0.f && push.z == 0.f) continue;
      const float depth = length(push) / (float(c.def.radius) + h.radius + 1e-6f);
      if (depth > *deepest) *deepest = depth;
      const V3 w = qrot(q1, push);
      float* hit = hits + 3 * i;
      hit[0] += w.x; hit[1] += w.y; hit[2] += w.z;
    }
  }
  int32_t pushed = 0;
  for (int32_t i = 0; i < count; ++i)
    if (hits[3 * i] != 0.f || hits[3 * i + 1] != 0.f || hits[3 * i + 2] != 0.f) ++pushed;
  return pushed;
}

int32_t contact_substeps(const Tree* t, const Contacts& cs, int32_t n, int32_t max_substeps) {
  int32_t need = n;
  for (int32_t k = 0; k < cs.total(); ++k) {
    const Collider& c = cs.at(k);
    if (c.def.tree == cs.tree || !collides(t, c)) continue;
    const float reach = float(c.def.radius) + t->min_radius;
    if (c.def.shape != PDL_SHAPE_SPHERE && c.def.shape != PDL_SHAPE_CAPSULE) continue;  // cannot be crossed
    if (!(reach > 0.f)) continue;
    double move2 = 0.0;
    for (int a = 0; a < 3; ++a) move2 += (c.to_pos[a] - c.from_pos[a]) * (c.to_pos[a] - c.from_pos[a]);
    // A turn moves the capsule's ends by up to its half length times the angle (from the chord
    // of the unit quaternions: 2 sqrt(2 (1 - |q0 . q1|)) is the angle to second order).
    double dq = abs_d(double(c.from_rot.x) * c.to_rot.x + double(c.from_rot.y) * c.to_rot.y +
                      double(c.from_rot.z) * c.to_rot.z + double(c.from_rot.w) * c.to_rot.w);
    if (dq > 1.0) dq = 1.0;
    const double angle = 2.0 * sqrt_d(2.0 * (1.0 - dq));
    const double travel = sqrt_d(move2) + angle * c.def.half_length;
    const double want = travel / (0.5 * double(reach));
    if (want > double(need)) need = want >= double(max_substeps) ? max_substeps : int32_t(want) + 1;
  }
  return need;
}

void colliders_begin_step(World* w) {
  for (int32_t k = 0; k < w->collider_count; ++k) {
    Collider& c = *w->colliders[k];
    world_frame(c, c.to_pos, &c.to_rot);
    if (c.fresh) {
      for (int a = 0; a < 3; ++a) c.last_pos[a] = c.to_pos[a];
      c.last_rot = c.to_rot;
      c.fresh = 0;
    }
    for (int a = 0; a < 3; ++a) c.from_pos[a] = c.last_pos[a];
    c.from_rot = c.last_rot;
  }
}

void colliders_order(World* w) {
  if (!w->order_stale) return;
  const int32_t trees = w->tree_count;
  for (int32_t k = 0; k < trees; ++k) { w->own_count[k] = 0; w->carries[k] = 0; }
  // The index of each collider's tree (-1: none), counted per tree; the shared ones first.
  int32_t shared = 0;
  for (int32_t c = 0; c < w->collider_count; ++c) {
    const pdl_ColliderDef& d = w->colliders[c]->def;
    const int32_t k = tree_index(w, d.tree);
    if (d.scope == PDL_SCOPE_TREE && k >= 0) {
      ++w->own_count[k];
    } else {
      w->order[shared++] = w->colliders[c];
      if (k >= 0) w->carries[k] = 1;
    }
  }
  int32_t at = shared;
  for (int32_t k = 0; k < trees; ++k) { w->own_begin[k] = at; at += w->own_count[k]; w->own_count[k] = 0; }
  for (int32_t c = 0; c < w->collider_count; ++c) {
    const pdl_ColliderDef& d = w->colliders[c]->def;
    const int32_t k = d.scope == PDL_SCOPE_TREE ? tree_index(w, d.tree) : -1;
    if (k >= 0) w->order[w->own_begin[k] + w->own_count[k]++] = w->colliders[c];
  }
  w->shared_count = shared;
  w->order_stale = 0;
}

void colliders_follow_carriers(World* w) {
  for (int32_t k = 0; k < w->collider_count; ++k) {
    Collider& c = *w->colliders[k];
    if (c.def.tree != 0) world_frame(c, c.to_pos, &c.to_rot);
  }
}

void colliders_end_step(World* w) {
  for (int32_t k = 0; k < w->collider_count; ++k) {
    Collider& c = *w->colliders[k];
    for (int a = 0; a < 3; ++a) c.last_pos[a] = c.to_pos[a];
    c.last_rot = c.to_rot;
  }
}

namespace {

void remove_collider(World* w, int32_t k) {
  Collider* c = w->colliders[k];
  g_colliders.release(c->id);
  mem_free(c);
  memmove(w->colliders + k, w->colliders + k + 1, sizeof(Collider*) * size_t(w->collider_count - k - 1));
  --w->collider_count;
  w->order_stale = 1;
}

}  // namespace

void colliders_destroy_world(World* w) {
  while (w->collider_count > 0) remove_collider(w, w->collider_count - 1);
  mem_free(w->colliders);
  mem_free(w->order);
  w->colliders = w->order = nullptr;
  w->collider_capacity = 0;
}

void colliders_destroy_tree(World* w, pdl_TreeId tree) {
  for (int32_t k = w->collider_count - 1; k >= 0; --k)
    if (w->colliders[k]->def.tree == tree) remove_collider(w, k);
}

}  // namespace pdl

using namespace pdl;

PDL_EXPORT(pdl_DefaultColliderDef) void pdl_DefaultColliderDef(pdl_ColliderDef* d) {
  if (!d) return;
  for (int a = 0; a < 3; ++a) d->position[a] = 0.0;
  d->rotation[0] = d->rotation[1] = d->rotation[2] = 0.0;
  d->rotation[3] = 1.0;
  d->radius = 0.1;
  d->half_length = 0.0;
  d->shape = PDL_SHAPE_SPHERE;
  d->group = 0;
  d->tree = 0;
  d->joint = -1;
  d->scope = PDL_SCOPE_WORLD;
  d->reserved = 0;
}

PDL_EXPORT(pdl_World_AddCollider) pdl_ColliderId pdl_World_AddCollider(pdl_WorldId id, const pdl_ColliderDef* def) {
  World* w = get_world(id);
  if (!w) return 0;
  if (!def) { fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_COLLIDER); return 0; }
  const pdl_ColliderDef& d = *def;
  if (d.shape < 0 || d.shape > PDL_SHAPE_INSIDE_CAPSULE) { fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SHAPE, -1, -1, d.shape, 0, 4); return 0; }
  const bool inside = d.shape == PDL_SHAPE_INSIDE_SPHERE || d.shape == PDL_SHAPE_INSIDE_CAPSULE;
  if (check_range(d.radius, inside ? 1e-6 : 0.0, 1e3, PDL_FIELD_RADIUS, -1)) return 0;
  if (check_range(d.half_length, 0.0, 1e3, PDL_FIELD_HALF_LENGTH, -1)) return 0;
  if (d.group < 0 || d.group > 31) { fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_GROUP, -1, -1, d.group, 0, 31); return 0; }
  if (check_vector(d.position, 3, PDL_FIELD_POSITION, -1, kLengthLimit)) return 0;
  if (check_rotation(d.rotation, PDL_FIELD_ROTATION, -1)) return 0;
  if (d.scope != PDL_SCOPE_WORLD && d.scope != PDL_SCOPE_TREE) { fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_SCOPE, -1, -1, d.scope, 0, 1); return 0; }
  if (d.scope == PDL_SCOPE_TREE && d.tree == 0) { fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SCOPE, -1, -1, d.scope); return 0; }
  if (d.tree != 0) {
    const Tree* t = get_tree(d.tree);
    if (!t || t->world != id) { fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, -1, -1, double(d.tree)); return 0; }
    if (d.joint < 0 || d.joint >= t->count) {
      fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, d.joint, -1, d.joint, 0, t->count - 1);
      return 0;
    }
  }
  if (w->collider_count == w->collider_capacity) {
    const int32_t cap = w->collider_capacity ? w->collider_capacity * 2 : 8;
    Collider** grown = static_cast<Collider**>(mem_alloc(sizeof(Collider*) * size_t(cap)));
    Collider** order = static_cast<Collider**>(mem_alloc(sizeof(Collider*) * size_t(cap)));
    if (!grown || !order) { mem_free(grown); mem_free(order); fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_COLLIDER); return 0; }
    if (w->colliders) memcpy(grown, w->colliders, sizeof(Collider*) * size_t(w->collider_count));
    mem_free(w->colliders);
    mem_free(w->order);
    w->colliders = grown;
    w->order = order;
    w->collider_capacity = cap;
  }
  if (g_colliders.full()) { fail(PDL_ERR_LIMIT_REACHED, PDL_FIELD_COLLIDER, -1, -1, SlotTable::kLimit); return 0; }
  Collider* c = static_cast<Collider*>(mem_alloc(sizeof(Collider)));
  if (!c) { fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_COLLIDER); return 0; }
  const uint32_t cid = g_colliders.insert(c);
  if (!cid) { mem_free(c); fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_COLLIDER); return 0; }
  c->def = d;
  c->id = cid;
  c->world = id;
  c->fresh = 1;  // (the transforms are set by its first step; until then they are the origin)
  c->last_rot = c->from_rot = c->to_rot = qidentity();
  w->colliders[w->collider_count++] = c;
  w->order_stale = 1;
  ok();
  return cid;
}

PDL_EXPORT(pdl_Collider_Destroy) pdl_Status pdl_Collider_Destroy(pdl_ColliderId id) {
  Collider* c = get_collider(id);
  if (!c) return PDL_ERR_INVALID_HANDLE;
  World* w = get_world(c->world);
  for (int32_t k = 0; k < w->collider_count; ++k)
    if (w->colliders[k] == c) { remove_collider(w, k); break; }
  return ok();
}

PDL_EXPORT(pdl_Collider_SetTransform)
pdl_Status pdl_Collider_SetTransform(pdl_ColliderId id, const double* position, const double* rotation) {
  Collider* c = get_collider(id);
  if (!c) return PDL_ERR_INVALID_HANDLE;
  pdl_Status s;
  if ((s = check_vector(position, 3, PDL_FIELD_POSITION, -1, kLengthLimit))) return s;
  if ((s = check_rotation(rotation, PDL_FIELD_ROTATION, -1))) return s;
  for (int a = 0; a < 3; ++a) c->def.position[a] = position[a];
  for (int a = 0; a < 4; ++a) c->def.rotation[a] = rotation[a];
  return ok();
}

PDL_EXPORT(pdl_Collider_Teleport)
pdl_Status pdl_Collider_Teleport(pdl_ColliderId id, const double* position, const double* rotation) {
  const pdl_Status s = pdl_Collider_SetTransform(id, position, rotation);
  if (s == PDL_OK) get_collider(id)->fresh = 1;  // the next step starts where it is: no sweep
  return s;
}
