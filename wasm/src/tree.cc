// tree.cc: a tree's storage (one block of SoA arrays), its parameters and its views.
#include "core.h"
#include "swing.h"

namespace pdl {
namespace {

// Carves the block into arrays, 16-byte aligned. With base == nullptr it only measures.
struct Carver {
  unsigned char* base;
  size_t used = 0;
  template <class T>
  T* take(T*& out, size_t n) {
    used = (used + 15) & ~size_t(15);
    out = base ? reinterpret_cast<T*>(base + used) : nullptr;
    used += n * sizeof(T);
    return out;
  }
};

void carve(Tree* t, Carver& c) {
  const size_t n = size_t(t->count);
  c.take(t->parent, n);
  c.take(t->offset, 3 * n);
  c.take(t->tail, 3 * n);
  c.take(t->tail_length, n);
  c.take(t->inv_length2, n);
  c.take(t->lever, n);
  c.take(t->child_lever, n);
  c.take(t->rest, 4 * n);
  c.take(t->axes, 9 * n);
  c.take(t->params, n);
  c.take(t->hot, n);
  c.take(t->collide, n);
  c.take(t->limit, n);
  c.take(t->w0, n);
  c.take(t->phi, n);
  c.take(t->phi_h, n);
  c.take(t->wf, n);
  c.take(t->phif, n);
  c.take(t->phif_h, n);
  c.take(t->verlet_n, n);
  c.take(t->verlet_h, n);
  c.take(t->err, 2 * n);
  c.take(t->rate, 2 * n);
  c.take(t->drv, 2 * n);
  c.take(t->drv_rate, 2 * n);
  c.take(t->twist, 2 * n);
  c.take(t->twist_left, n);
  c.take(t->twist_hit, n);
  c.take(t->w0t, n);
  c.take(t->phit, n);
  c.take(t->phit_h, n);
  c.take(t->push_left, 3 * n);
  c.take(t->push_time, n);
  c.take(t->memory, 3 * n);
  c.take(t->last_input, 4 * n);
  c.take(t->last_offset, 3 * n);
  c.take(t->local_in, 4 * n);
  c.take(t->offset_in, 3 * n);
  c.take(t->local_out, 4 * n);
  c.take(t->tail_pos, 3 * n);
  c.take(t->joint_pos, 3 * n);
  c.take(t->target_pos, 3 * n);
  c.take(t->contact, 3 * n);
  c.take(t->lerp_in, 4 * n);
  c.take(t->lerp_offset, 3 * n);
  c.take(t->anim_rot, 4 * n);
  c.take(t->pre_rot, 4 * n);
  c.take(t->pre_pos, 3 * n);
  c.take(t->dev_rot, 4 * n);
  c.take(t->dev_pos, 3 * n);
  c.take(t->mass, 3 * n);
  c.take(t->spin, 3 * n);
  c.take(t->pull, 3 * n);
  c.take(t->pull_weight, n);
  c.take(t->hit, 3 * n);
  c.take(t->goal, 3 * n);
  c.take(t->share_move, 3 * n);
  c.take(t->pulled, n);
  c.take(t->changed, n);
  c.take(t->deviated, n);
  c.take(t->reach, n);
  c.take(t->fine_group, n);
}

size_t block_bytes(int32_t count) {
  Tree shape{};
  shape.count = count;
  Carver measure{nullptr};
  carve(&shape, measure);
  return measure.used;
}

// A tree of `count` joints, its header a copy of `header` (or zeroed) and its arrays carved from
// one new block: the header is the first allocation, the block the second. Null when out of memory.
Tree* tree_alloc(int32_t count, const Tree* header) {
  Tree* t = static_cast<Tree*>(mem_alloc(sizeof(Tree)));
  if (!t) return nullptr;
  unsigned char* block = static_cast<unsigned char*>(mem_alloc(block_bytes(count)));
  if (!block) { mem_free(t); return nullptr; }
  if (header) *t = *header;
  t->count = count;
  Carver cut{block};
  carve(t, cut);
  return t;
}

}  // namespace

Tree* tree_create(const pdl_WorldDef& world_def, const pdl_JointDef* joints, int32_t count) {
  Tree* t = tree_alloc(count, nullptr);
  if (!t) return nullptr;
  t->root_rotation = qidentity();
  t->frame_rotation = t->prev_frame_rotation = qidentity();
  t->iterations = -1;
  t->aggregate = -1;
  t->awake = 1;
  t->fresh = 1;
  for (int32_t j = 0; j < count; ++j) {
    const pdl_JointDef& d = joints[j];
    t->parent[j] = d.parent;
    for (int c = 0; c < 3; ++c) {
      t->offset[3 * j + c] = t->offset_in[3 * j + c] = t->last_offset[3 * j + c] = float(d.offset[c]);
      t->tail[3 * j + c] = float(d.tail[c]);
    }
    const double len = sqrt_d(d.tail[0] * d.tail[0] + d.tail[1] * d.tail[1] + d.tail[2] * d.tail[2]);
    t->tail_length[j] = float(len);
    t->inv_length2[j] = 1.f / (t->tail_length[j] * t->tail_length[j]);
    const float* o = t->offset + 3 * j;
    t->lever[j] = sqrt_f((o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) * t->inv_length2[j]);
    t->child_lever[j] = 0.f;  // (parents come first: the children below raise it)
    if (d.parent >= 0 && t->lever[j] > t->child_lever[d.parent]) t->child_lever[d.parent] = t->lever[j];
    const V3 u{float(d.tail[0] / len), float(d.tail[1] / len), float(d.tail[2] / len)};
    const Q4 rest = rotation_from_y(u);
    qstore(t->rest + 4 * j, rest);
    vstore(t->axes + 9 * j, qrot(rest, V3{1.f, 0.f, 0.f}));
    vstore(t->axes + 9 * j + 3, qrot(rest, V3{0.f, 1.f, 0.f}));
    vstore(t->axes + 9 * j + 6, qrot(rest, V3{0.f, 0.f, 1.f}));
    qstore(t->local_in + 4 * j, qidentity());
    qstore(t->local_out + 4 * j, qidentity());
    qstore(t->last_input + 4 * j, qidentity());
    tree_set_params(t, world_def, j, d.params);
  }
  tree_update_flags(t, world_def);
  t->prev_root_rotation = qidentity();
  return t;
}

Tree* tree_clone(const Tree* src) {
  Tree* t = tree_alloc(src->count, src);
  if (!t) return nullptr;
  // The same layout: the first array starts each block.
  memcpy(t->parent, src->parent, block_bytes(src->count));
  return t;
}

// The block is the second allocation; the Tree header the first.
void tree_destroy(Tree* t) {
  if (!t) return;
  mem_free(t->parent);  // the first array starts the block
  mem_free(t);
}

void tree_derive_hot(Tree* t, int32_t j) {
  const pdl_JointParams& p = t->params[j];
  JointHot& h = t->hot[j];
  h.max_angle = float(p.max_angle);
  h.wind = float(p.wind);
  h.inertia = float(p.inertia);
  h.kinematic = p.kinematic ? 1 : 0;
  h.parent_space = p.target_space == PDL_SPACE_PARENT ? 1 : 0;
  h.holds = p.inertia > 0.0 && !p.kinematic ? 1 : 0;
  h.windy = p.wind > 0.0 ? 1 : 0;
  JointCollide& c = t->collide[j];
  c.radius = float(p.collision_radius);
  c.mask = p.kinematic ? 0u : uint32_t(p.collision_mask);
  JointLimit& l = t->limit[j];
  l.limited = !p.kinematic && (p.limit_swing[0] < kPi || p.limit_swing[1] < kPi) ? 1u : 0u;
  l.inv[0] = float(1.0 / p.limit_swing[0]);
  l.inv[1] = float(1.0 / p.limit_swing[1]);
  l.rest = qnormalize(Q4{float(p.limit_rest[0]), float(p.limit_rest[1]), float(p.limit_rest[2]), float(p.limit_rest[3])});
  l.twist_min = float(p.limit_twist[0]);
  l.twist_max = float(p.limit_twist[1]);
}

void tree_set_params(Tree* t, const pdl_WorldDef& wd, int32_t j, const pdl_JointParams& p) {
  t->params[j] = p;
  tree_derive_hot(t, j);
  t->w0[j] = natural_frequency(p.settling_time, p.damping_ratio,
                               wd.settling == PDL_SETTLING_PAPER, wd.tolerance);
  t->w0t[j] = natural_frequency(p.twist_settling_time > 0.0 ? p.twist_settling_time : p.settling_time,
                                p.twist_damping_ratio > 0.0 ? p.twist_damping_ratio : p.damping_ratio,
                                wd.settling == PDL_SETTLING_PAPER, wd.tolerance);
  t->phit_h[j] = 0.f;
  t->phi_h[j] = 0.f;     // the transition is rebuilt at the next step
  t->pose_valid = 0;
  t->verlet_h[j] = 0.f;
}

void tree_update_flags(Tree* t, const pdl_WorldDef& wd) {
  t->has_inertia = 0;
  t->deadline = 0.f;
  t->collide_mask = 0u;
  t->min_radius = 0.f;
  t->limited = 0;
  t->heavy = 0;
  for (int32_t i = 0; i < t->count; ++i) {
    if (t->limit[i].limited) t->limited = 1;
    const pdl_JointParams& p = t->params[i];
    if (!p.kinematic && (p.gravity[0] != 0.0 || p.gravity[1] != 0.0 || p.gravity[2] != 0.0)) t->heavy = 1;
  }
  bool first = true;
  for (int32_t i = 0; i < t->count; ++i) {
    const JointCollide& h = t->collide[i];
    if (!h.mask) continue;
    t->collide_mask |= h.mask;
    if (first || h.radius < t->min_radius) t->min_radius = h.radius;
    first = false;
  }
  int32_t height = 0;  // the most driven joints on a path from a root: the longest cascade
  float* depth = t->pull_weight;  // (the step's scratch, written before it is read)
  for (int32_t i = 0; i < t->count; ++i) {
    const pdl_JointParams& p = t->params[i];
    if (p.inertia > 0.0 && p.kinematic == 0) t->has_inertia = 1;
    if (!p.kinematic && float(p.settling_time) > t->deadline) t->deadline = float(p.settling_time);
    const int32_t parent = t->parent[i];
    const bool driven = parent >= 0 && !t->params[parent].kinematic && !p.kinematic;
    depth[i] = driven ? depth[parent] + 1.f : 0.f;
    if (int32_t(depth[i]) > height) height = int32_t(depth[i]);
  }
  // The driven part of a joint follows its parent's motion critically damped (it cannot
  // resonate), within the joint's own settling time, and fast enough that a cascade down the
  // longest path fits in kCascadeShare of the tree's deadline (each stage delays by 2 / wf).
  const double critical = unit_settling_time(1.0, wd.tolerance);
  const double cascade = t->deadline > 0.f ? 2.0 * height / (kCascadeShare * double(t->deadline)) : 0.0;
  for (int32_t i = 0; i < t->count; ++i) {
    const double own = critical / t->params[i].settling_time;
    const double wf = own > cascade ? own : cascade;
    if (t->wf[i] != wf) { t->wf[i] = wf; t->phif_h[i] = 0.f; }
  }
}

float* tree_view(Tree* t, int32_t view) {
  switch (view) {
    case PDL_VIEW_LOCAL_ROTATIONS: return t->local_in;
    case PDL_VIEW_LOCAL_OFFSETS: return t->offset_in;
    case PDL_VIEW_OUTPUT_ROTATIONS: return t->local_out;
    case PDL_VIEW_TAIL_POSITIONS: return t->tail_pos;
    case PDL_VIEW_JOINT_POSITIONS: return t->joint_pos;
    case PDL_VIEW_ERRORS: return t->err;
    case PDL_VIEW_RATES: return t->rate;
    case PDL_VIEW_TARGET_POSITIONS: return t->target_pos;
    case PDL_VIEW_TWISTS: return t->twist;
    case PDL_VIEW_CONTACTS: return t->contact;
    default: return nullptr;
  }
}

}  // namespace pdl
