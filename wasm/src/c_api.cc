// c_api.cc: the whole WebAssembly boundary (pendula.h). Ids map to objects through generation-
// checked slot tables; every entry point validates all of its input before it changes anything.
#include "core.h"
#include "slots.h"


namespace pdl {
namespace {

SlotTable g_worlds, g_trees;

void world_remove_tree(World* w, uint32_t tree_id) {
  for (int32_t k = 0; k < w->tree_count; ++k) {
    if (w->trees[k] != tree_id) continue;
    memmove(w->trees + k, w->trees + k + 1, sizeof(uint32_t) * size_t(w->tree_count - k - 1));
    --w->tree_count;
    w->order_stale = 1;
    return;
  }
}

// Equal substeps of at most max_step (a tiny slack so that dt == max_step is one substep).
int32_t substep_count(double dt, double max_step) {
  const double r = dt / max_step * (1.0 - 1e-9);
  const double c = floor_d(r);
  return int32_t(c < r ? c + 1.0 : (c < 1.0 ? 1.0 : c));
}

Q4 to_rotation(const double* q) {
  return qnormalize(Q4{float(q[0]), float(q[1]), float(q[2]), float(q[3])});
}

// Validates a root transform: position (3, m) and rotation (4, unit quaternion).
// entry: the index reported as the error's joint (pdl_World_SetRootTransforms's entry; -1: none).
pdl_Status check_root_transform(const double* position, const double* rotation, int32_t entry = -1) {
  pdl_Status s;
  if ((s = check_vector(position, 3, PDL_FIELD_ROOT_POSITION, entry, kLengthLimit))) return s;
  return check_rotation(rotation, PDL_FIELD_ROOT_ROTATION, entry);
}

}  // namespace

World* get_world(pdl_WorldId id) {
  World* w = static_cast<World*>(g_worlds.find(id));
  if (!w) fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_WORLD, -1, -1, double(id));
  return w;
}

Tree* get_tree(pdl_TreeId id) {
  Tree* t = static_cast<Tree*>(g_trees.find(id));
  if (!t) fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, -1, -1, double(id));
  return t;
}

}  // namespace pdl

using namespace pdl;

extern "C" {

PDL_EXPORT(pdl_AbiVersion) int32_t pdl_AbiVersion(void) { return PDL_ABI_VERSION; }

PDL_EXPORT(pdl_SizeOf) int32_t pdl_SizeOf(int32_t which) {
  switch (which) {
    case 0: return int32_t(sizeof(pdl_WorldDef));
    case 1: return int32_t(sizeof(pdl_JointParams));
    case 2: return int32_t(sizeof(pdl_JointDef));
    case 3: return int32_t(sizeof(pdl_ErrorInfo));
    case 4: return int32_t(sizeof(pdl_ClothDef));
    case 5: return int32_t(sizeof(pdl_WindDef));
    case 6: return int32_t(sizeof(pdl_ColliderDef));
    default: return -1;
  }
}

PDL_EXPORT(pdl_LastError) const pdl_ErrorInfo* pdl_LastError(void) { return last_error(); }

PDL_EXPORT(pdl_Alloc) void* pdl_Alloc(int32_t bytes) {
  return bytes > 0 ? mem_alloc(size_t(bytes)) : nullptr;
}
PDL_EXPORT(pdl_Free) void pdl_Free(void* ptr) { mem_free(ptr); }
PDL_EXPORT(pdl_HeapInUse) int32_t pdl_HeapInUse(void) { return int32_t(mem_in_use()); }
PDL_EXPORT(pdl_SetDebug) void pdl_SetDebug(int32_t on) { set_debug(on != 0); }
PDL_EXPORT(pdl_StaleWrites) int32_t pdl_StaleWrites(void) { return stale_writes(); }

PDL_EXPORT(pdl_DefaultWorldDef) void pdl_DefaultWorldDef(pdl_WorldDef* d) {
  if (!d) return;
  d->tolerance = 0.05;
  d->max_step = 1.0 / 30.0;
  d->integrator = PDL_INTEGRATOR_EXACT;
  d->settling = PDL_SETTLING_EXACT;
  d->iterations = 1;
  d->aggregate = PDL_AGGREGATE_SUM;
  d->sleep = 1;
  d->coupling = PDL_COUPLING_TREE;
  d->max_substeps = 64;
  d->whole_substeps = 0;
}

PDL_EXPORT(pdl_DefaultJointParams) void pdl_DefaultJointParams(pdl_JointParams* p) {
  if (!p) return;
  p->settling_time = 0.5;
  p->damping_ratio = 0.5;
  p->inertia = 0.0;
  p->mass = 1.0;
  p->weight = 1.0;
  p->max_angle = kPi - 0.01;
  p->wind = 1.0;
  p->target_space = PDL_SPACE_WORLD;
  p->kinematic = 0;
  p->collision_radius = 0.0;
  p->collision_mask = -1;
  p->reserved_ = 0;
  p->limit_swing[0] = p->limit_swing[1] = kPi;
  p->limit_rest[0] = p->limit_rest[1] = p->limit_rest[2] = 0.0;
  p->limit_rest[3] = 1.0;
  p->twist_settling_time = 0.0;
  p->twist_damping_ratio = 0.0;
  p->limit_twist[0] = -kPi;
  p->limit_twist[1] = kPi;
  p->gravity[0] = p->gravity[1] = p->gravity[2] = 0.0;
}

PDL_EXPORT(pdl_DefaultJointDef) void pdl_DefaultJointDef(pdl_JointDef* d) {
  if (!d) return;
  for (int c = 0; c < 3; ++c) d->offset[c] = d->tail[c] = 0.0;
  d->tail[1] = -1.0;  // hanging down, 1 m
  pdl_DefaultJointParams(&d->params);
  d->parent = -1;
  d->reserved_ = 0;
}

PDL_EXPORT(pdl_Gains)
pdl_Status pdl_Gains(double ts, double zeta, int32_t settling, double tolerance, double* out) {
  pdl_JointParams p;
  pdl_DefaultJointParams(&p);
  p.settling_time = ts;
  p.damping_ratio = zeta;
  pdl_Status s;
  if ((s = check_joint_params(p, -1))) return s;
  pdl_WorldDef wd;
  pdl_DefaultWorldDef(&wd);
  wd.settling = settling;
  wd.tolerance = tolerance;
  if ((s = check_world_def(wd))) return s;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  const bool paper = settling == PDL_SETTLING_PAPER;
  const double w0 = natural_frequency(ts, zeta, paper, tolerance);
  out[0] = w0;
  out[1] = w0 * w0;
  out[2] = 2.0 * zeta * w0;
  out[3] = paper ? -log_d(tolerance) / zeta : unit_settling_time(zeta, tolerance);
  return ok();
}

PDL_EXPORT(pdl_World_Create) pdl_WorldId pdl_World_Create(const pdl_WorldDef* def) {
  pdl_WorldDef d;
  pdl_DefaultWorldDef(&d);
  if (def) d = *def;
  if (check_world_def(d)) return 0;
  if (g_worlds.full()) { fail(PDL_ERR_LIMIT_REACHED, PDL_FIELD_WORLD, -1, -1, SlotTable::kLimit); return 0; }
  World* w = static_cast<World*>(mem_alloc(sizeof(World)));
  if (!w) { fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_WORLD); return 0; }
  w->def = d;
  const uint32_t id = g_worlds.insert(w);
  if (!id) { mem_free(w); fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_WORLD); return 0; }
  ok();
  return id;
}

PDL_EXPORT(pdl_World_Destroy) pdl_Status pdl_World_Destroy(pdl_WorldId id) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  for (int32_t k = 0; k < w->tree_count; ++k) {
    tree_destroy(static_cast<Tree*>(g_trees.find(w->trees[k])));
    g_trees.release(w->trees[k]);
  }
  cloth_destroy_world(id);
  colliders_destroy_world(w);
  mem_free(w->trees);
  mem_free(w->own_begin);
  mem_free(w->own_count);
  mem_free(w->carries);
  mem_free(w);
  g_worlds.release(id);
  return ok();
}

PDL_EXPORT(pdl_World_GetDef) pdl_Status pdl_World_GetDef(pdl_WorldId id, pdl_WorldDef* out) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  *out = w->def;
  return ok();
}

PDL_EXPORT(pdl_World_TreeCount) int32_t pdl_World_TreeCount(pdl_WorldId id) {
  World* w = get_world(id);
  return w ? w->tree_count : -1;
}

PDL_EXPORT(pdl_World_GetStats) pdl_Status pdl_World_GetStats(pdl_WorldId id, int32_t* out) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  for (int k = 0; k < kStatCount; ++k) out[k] = w->stats[k];
  return ok();
}

PDL_EXPORT(pdl_World_SetWind)
pdl_Status pdl_World_SetWind(pdl_WorldId id, const pdl_WindDef* def, uint32_t seed) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (!def) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_WIND_DIRECTION);
  pdl_Status s;
  if ((s = check_vector(def->direction, 3, PDL_FIELD_WIND_DIRECTION, -1, 1e6))) return s;
  if ((s = check_range(def->strength, 0.0, 1e3, PDL_FIELD_WIND_STRENGTH, -1))) return s;
  if ((s = check_range(def->gustiness, 0.0, 1.0, PDL_FIELD_GUSTINESS, -1))) return s;
  if ((s = check_range(def->gust_frequency, 0.0, 100.0, PDL_FIELD_GUST_FREQUENCY, -1))) return s;
  const double* d = def->direction;
  const double len = sqrt_d(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (def->strength > 0.0 && !(len > 1e-9))
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_WIND_DIRECTION, -1, -1, len, 1e-9, 1e6);
  Wind& wind = w->wind;
  for (int c = 0; c < 3; ++c) wind.dir[c] = def->strength > 0.0 ? float(d[c] / len) : 0.f;
  wind.strength = def->strength;
  wind.gustiness = def->gustiness;
  wind.gust_frequency = def->gust_frequency;
  wind.seed = seed;
  return ok();
}

PDL_EXPORT(pdl_World_GetWindAcceleration)
pdl_Status pdl_World_GetWindAcceleration(pdl_WorldId id, double* out) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  const V3 a = wind_at(w->wind, w->time);
  out[0] = a.x; out[1] = a.y; out[2] = a.z;
  return ok();
}

PDL_EXPORT(pdl_World_Step) pdl_Status pdl_World_Step(pdl_WorldId id, double dt) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (!is_finite(dt)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_DT, -1, -1, dt, 0.0, 1.0);
  if (!(dt > 0.0) || dt > 1.0) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_DT, -1, -1, dt, 0.0, 1.0);
  const int32_t wanted = substep_count(dt, w->def.max_step);
  const int32_t n = wanted < w->def.max_substeps ? wanted : w->def.max_substeps;
  const float h = float(dt / double(n));
  int32_t integrated = 0, awake = 0, contacts = 0;
  auto step_tree = [&](int32_t k) {
    Tree* t = static_cast<Tree*>(g_trees.find(w->trees[k]));
    const Contacts env = w->collider_count > 0 ? tree_contacts(w, k) : Contacts{nullptr, 0, 0};
    if (env.total() > 0 && t->collide_mask) {
      // A collider moving fast relative to this tree: more substeps for it alone.
      const int32_t m = contact_substeps(t, env, n, w->def.max_substeps);
      tree_step(t, w->def, m == n ? h : float(dt / double(m)), m, w->wind, w->time, &env);
      contacts += t->contacts;
    } else {
      tree_step(t, w->def, h, n, w->wind, w->time);
    }
    integrated += t->integrated;
    awake += t->awake;
  };
  if (w->collider_count == 0) {
    for (int32_t k = 0; k < w->tree_count; ++k) step_tree(k);
  } else {
    colliders_order(w);
    // The trees that carry colliders step first; then the colliders riding on them are where
    // their joints are now, for the other trees (trees are independent: the order changes
    // nothing else). A carrier meets another carrier's riders where they were one step ago.
    colliders_begin_step(w);
    for (int32_t k = 0; k < w->tree_count; ++k) if (w->carries[k]) step_tree(k);
    colliders_follow_carriers(w);
    for (int32_t k = 0; k < w->tree_count; ++k) if (!w->carries[k]) step_tree(k);
    colliders_end_step(w);
  }
  w->stats[0] = integrated;
  w->stats[1] = awake;
  w->stats[2] = w->tree_count - awake;
  w->stats[3] = n;
  w->stats[4] = wanted;
  w->stats[5] = contacts;
  w->time += double(h) * double(n);
  return ok();
}

PDL_EXPORT(pdl_World_AddTree)
pdl_TreeId pdl_World_AddTree(pdl_WorldId id, const pdl_JointDef* joints, int32_t count,
                             const double* root_position, const double* root_rotation) {
  World* w = get_world(id);
  if (!w) return 0;
  if (tree_validate(joints, count)) return 0;
  if (root_position && check_vector(root_position, 3, PDL_FIELD_ROOT_POSITION, -1, kLengthLimit)) return 0;
  if (root_rotation && check_rotation(root_rotation, PDL_FIELD_ROOT_ROTATION, -1)) return 0;
  // Grow the world's list first: if a later allocation fails, a larger list changes nothing.
  if (w->tree_count == w->tree_capacity) {
    const int32_t cap = w->tree_capacity ? w->tree_capacity * 2 : 8;
    uint32_t* grown = static_cast<uint32_t*>(mem_alloc(sizeof(uint32_t) * size_t(cap)));
    // (and the colliders' order by tree: rebuilt at the next step, so nothing to copy)
    int32_t* begin = static_cast<int32_t*>(mem_alloc(sizeof(int32_t) * size_t(cap)));
    int32_t* own = static_cast<int32_t*>(mem_alloc(sizeof(int32_t) * size_t(cap)));
    uint8_t* carries = static_cast<uint8_t*>(mem_alloc(size_t(cap)));
    if (!grown || !begin || !own || !carries) {
      mem_free(grown); mem_free(begin); mem_free(own); mem_free(carries);
      fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_TREE);
      return 0;
    }
    if (w->trees) memcpy(grown, w->trees, sizeof(uint32_t) * size_t(w->tree_count));
    mem_free(w->trees); mem_free(w->own_begin); mem_free(w->own_count); mem_free(w->carries);
    w->trees = grown;
    w->own_begin = begin;
    w->own_count = own;
    w->carries = carries;
    w->tree_capacity = cap;
    w->order_stale = 1;
  }
  if (g_trees.full()) { fail(PDL_ERR_LIMIT_REACHED, PDL_FIELD_TREE, -1, -1, SlotTable::kLimit); return 0; }
  Tree* t = tree_create(w->def, joints, count);
  if (!t) { fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_TREE); return 0; }
  const uint32_t tid = g_trees.insert(t);
  if (!tid) { tree_destroy(t); fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_TREE); return 0; }
  t->world = id;
  if (root_position) for (int c = 0; c < 3; ++c) t->root_position[c] = root_position[c];
  if (root_rotation) t->root_rotation = to_rotation(root_rotation);
  for (int c = 0; c < 3; ++c) t->prev_root_position[c] = t->root_position[c];
  t->prev_root_rotation = t->root_rotation;
  tree_pose(t);  // outputs of the initial pose
  w->trees[w->tree_count++] = tid;
  w->order_stale = 1;
  ok();
  return tid;
}

PDL_EXPORT(pdl_Tree_Destroy) pdl_Status pdl_Tree_Destroy(pdl_TreeId id) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  World* w = static_cast<World*>(g_worlds.find(t->world));
  if (w) {
    colliders_destroy_tree(w, id);
    world_remove_tree(w, id);
  }
  tree_destroy(t);
  g_trees.release(id);
  return ok();
}

PDL_EXPORT(pdl_Tree_JointCount) int32_t pdl_Tree_JointCount(pdl_TreeId id) {
  Tree* t = get_tree(id);
  return t ? t->count : -1;
}

PDL_EXPORT(pdl_Tree_SetRootTransform)
pdl_Status pdl_Tree_SetRootTransform(pdl_TreeId id, const double* position, const double* rotation) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (pdl_Status s = check_root_transform(position, rotation)) return s;
  for (int c = 0; c < 3; ++c) t->root_position[c] = position[c];
  t->root_rotation = to_rotation(rotation);
  return ok();
}

PDL_EXPORT(pdl_World_SetRootTransforms)
pdl_Status pdl_World_SetRootTransforms(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const double* transforms) {
  World* w = get_world(world);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (count < 0 || count > 1000000) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, -1, -1, count, 0, 1000000);
  if (count > 0 && (!trees || !transforms)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TREES, -1, -1, count);
  // Every entry checked before any is set: all or nothing.
  for (int32_t k = 0; k < count; ++k) {
    const Tree* t = static_cast<const Tree*>(g_trees.find(trees[k]));
    if (!t || t->world != world) return fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, k, -1, double(trees[k]));
    if (pdl_Status s = check_root_transform(transforms + 7 * k, transforms + 7 * k + 3, k)) return s;
  }
  for (int32_t k = 0; k < count; ++k) {
    Tree* t = static_cast<Tree*>(g_trees.find(trees[k]));
    const double* x = transforms + 7 * k;
    for (int c = 0; c < 3; ++c) t->root_position[c] = x[c];
    t->root_rotation = to_rotation(x + 3);
  }
  return ok();
}

PDL_EXPORT(pdl_World_SetInputs)
pdl_Status pdl_World_SetInputs(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const int32_t* at,
                               const float* inputs, const double* roots) {
  World* w = get_world(world);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (count < 0 || count > 1000000) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, -1, -1, count, 0, 1000000);
  if (count > 0 && (!trees || !at || (!inputs && !roots))) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TREES, -1, -1, count);
  // Every entry checked before any is set: all or nothing.
  for (int32_t k = 0; k < count; ++k) {
    const Tree* t = static_cast<const Tree*>(g_trees.find(trees[k]));
    if (!t || t->world != world) return fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, k, -1, double(trees[k]));
    if (at[2 * k] < 0 || at[2 * k + 1] < 0) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, k, -1, double(at[2 * k] < 0 ? at[2 * k] : at[2 * k + 1]), 0, 2147483647.0);
    const double* x = roots ? roots + at[2 * k + 1] : nullptr;
    if (x) if (pdl_Status s = check_root_transform(x, x + 3, k)) return s;
  }
  for (int32_t k = 0; k < count; ++k) {
    Tree* t = static_cast<Tree*>(g_trees.find(trees[k]));
    const size_t n = size_t(t->count);
    if (inputs) {
      const float* in = inputs + at[2 * k];
      memcpy(t->local_in, in, sizeof(float) * 4 * n);
      memcpy(t->offset_in, in + 4 * n, sizeof(float) * 3 * n);
    }
    if (roots) {
      const double* x = roots + at[2 * k + 1];
      for (int c = 0; c < 3; ++c) t->root_position[c] = x[c];
      t->root_rotation = to_rotation(x + 3);
    }
  }
  return ok();
}

PDL_EXPORT(pdl_World_GetOutputs)
pdl_Status pdl_World_GetOutputs(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const int32_t* at, float* outputs) {
  World* w = get_world(world);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  if (count < 0 || count > 1000000) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, -1, -1, count, 0, 1000000);
  if (count > 0 && (!trees || !at || !outputs)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TREES, -1, -1, count);
  for (int32_t k = 0; k < count; ++k) {
    const Tree* t = static_cast<const Tree*>(g_trees.find(trees[k]));
    if (!t || t->world != world) return fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, k, -1, double(trees[k]));
    if (at[k] < 0) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, k, -1, double(at[k]), 0, 2147483647.0);
  }
  for (int32_t k = 0; k < count; ++k) {
    const Tree* t = static_cast<const Tree*>(g_trees.find(trees[k]));
    const size_t n = size_t(t->count);
    float* out = outputs + at[k];
    memcpy(out, t->local_out, sizeof(float) * 4 * n);
    memcpy(out + 4 * n, t->tail_pos, sizeof(float) * 3 * n);
    memcpy(out + 7 * n, t->joint_pos, sizeof(float) * 3 * n);
  }
  return ok();
}

PDL_EXPORT(pdl_Tree_SetInertialFrame)
pdl_Status pdl_Tree_SetInertialFrame(pdl_TreeId id, const double* position, const double* rotation, int32_t teleport) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  pdl_Status s;
  if ((s = check_vector(position, 3, PDL_FIELD_POSITION, -1, kLengthLimit))) return s;
  if ((s = check_rotation(rotation, PDL_FIELD_ROTATION, -1))) return s;
  for (int c = 0; c < 3; ++c) t->frame_position[c] = position[c];
  t->frame_rotation = to_rotation(rotation);
  if (teleport) {
    for (int c = 0; c < 3; ++c) t->prev_frame_position[c] = t->frame_position[c];
    t->prev_frame_rotation = t->frame_rotation;
  }
  return ok();
}

PDL_EXPORT(pdl_Tree_Perturb)
pdl_Status pdl_Tree_Perturb(pdl_TreeId id, int32_t joint, const double* displacement, double duration) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (joint < 0 || joint >= t->count)
    return fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, joint, -1, joint, 0, t->count - 1);
  pdl_Status s;
  if ((s = check_vector(displacement, 3, PDL_FIELD_DISPLACEMENT, joint, kLengthLimit))) return s;
  if (!is_finite(duration)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_DURATION, joint, -1, duration, 0, 60);
  if (duration < 0.0 || duration > 60.0)
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_DURATION, joint, -1, duration, 0, 60);
  // Pushes under way add up, saturating at the bound of a single one: a call that passes the
  // checks above never fails on what earlier calls left, so a loop of them (a poke's chains, a
  // hit's bones) is all or nothing once its arguments are checked.
  float* left = t->push_left + 3 * joint;
  for (int c = 0; c < 3; ++c) {
    const double sum = double(left[c]) + displacement[c];
    left[c] = float(sum > kLengthLimit ? kLengthLimit : sum < -kLengthLimit ? -kLengthLimit : sum);
  }
  t->pushing = 1;
  t->share_h = 0.f;  // the shares change: the next is taken as a first
  if (float(duration) > t->push_time[joint]) t->push_time[joint] = float(duration);
  t->awake = 1;
  return ok();
}

PDL_EXPORT(pdl_Tree_PerturbTwist)
pdl_Status pdl_Tree_PerturbTwist(pdl_TreeId id, int32_t joint, double angle, double duration) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (joint < 0 || joint >= t->count)
    return fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, joint, -1, joint, 0, t->count - 1);
  if (!is_finite(angle)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TWIST, joint, -1, angle, -kPi, kPi);
  if (abs_d(angle) > kPi) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TWIST, joint, -1, angle, -kPi, kPi);
  if (!is_finite(duration)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_DURATION, joint, -1, duration, 0, 60);
  if (duration < 0.0 || duration > 60.0)
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_DURATION, joint, -1, duration, 0, 60);
  const double sum = double(t->twist_left[joint]) + angle;  // under way: add up, saturating
  t->twist_left[joint] = float(sum > 2.0 * kPi ? 2.0 * kPi : sum < -2.0 * kPi ? -2.0 * kPi : sum);
  t->pushing = 1;
  t->share_h = 0.f;  // the shares change: the next is taken as a first
  if (float(duration) > t->push_time[joint]) t->push_time[joint] = float(duration);
  t->awake = 1;
  return ok();
}

PDL_EXPORT(pdl_Tree_Teleport)
pdl_Status pdl_Tree_Teleport(pdl_TreeId id, const double* position, const double* rotation) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (pdl_Status s = check_root_transform(position, rotation)) return s;
  tree_teleport(t, position, to_rotation(rotation));
  return ok();
}

PDL_EXPORT(pdl_Tree_Reset)
pdl_Status pdl_Tree_Reset(pdl_TreeId id) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  tree_reset(t);
  return ok();
}

PDL_EXPORT(pdl_Tree_SetOptions)
pdl_Status pdl_Tree_SetOptions(pdl_TreeId id, int32_t iterations, int32_t aggregate) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (iterations != -1 && (iterations < 1 || iterations > 16))
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ITERATIONS, -1, -1, iterations, 1, 16);
  if (aggregate < -1 || aggregate > PDL_AGGREGATE_WEIGHT)
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_AGGREGATE, -1, -1, aggregate, 0, PDL_AGGREGATE_WEIGHT);
  t->iterations = iterations;
  t->aggregate = aggregate;
  return ok();
}

PDL_EXPORT(pdl_Tree_SettleTime) double pdl_Tree_SettleTime(pdl_TreeId id, int32_t joint) {
  Tree* t = get_tree(id);
  if (!t) return -1.0;
  if (joint < -1 || joint >= t->count) {
    fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, joint, -1, joint, 0, t->count - 1);
    return -1.0;
  }
  World* w = static_cast<World*>(g_worlds.find(t->world));
  ok();
  if (w->collider_count == 0) return tree_settle_time(t, w->def, joint, nullptr);
  colliders_order(w);
  const Contacts env = tree_contacts(w, tree_index(w, id));  // (a tree is in its world's list)
  return tree_settle_time(t, w->def, joint, env.total() > 0 ? &env : nullptr);
}

PDL_EXPORT(pdl_Tree_IsSleeping) int32_t pdl_Tree_IsSleeping(pdl_TreeId id) {
  Tree* t = get_tree(id);
  return t ? (t->awake ? 0 : 1) : -1;
}

PDL_EXPORT(pdl_Tree_GetJointParams)
pdl_Status pdl_Tree_GetJointParams(pdl_TreeId id, int32_t joint, pdl_JointParams* out) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (joint < 0 || joint >= t->count)
    return fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, joint, -1, joint, 0, t->count - 1);
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  *out = t->params[joint];
  return ok();
}

PDL_EXPORT(pdl_Tree_SetJointParams)
pdl_Status pdl_Tree_SetJointParams(pdl_TreeId id, int32_t joint, const pdl_JointParams* params) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  if (joint < 0 || joint >= t->count)
    return fail(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, joint, -1, joint, 0, t->count - 1);
  if (!params) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  pdl_Status s;
  if ((s = check_joint_params(*params, joint))) return s;
  World* w = static_cast<World*>(g_worlds.find(t->world));
  tree_reexpress(t, joint, *params);
  tree_set_params(t, w->def, joint, *params);
  tree_update_flags(t, w->def);
  return ok();
}

PDL_EXPORT(pdl_Tree_GetView) float* pdl_Tree_GetView(pdl_TreeId id, int32_t view) {
  Tree* t = get_tree(id);
  if (!t) return nullptr;
  float* v = tree_view(t, view);
  if (!v) fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_VIEW, -1, -1, view, 0, PDL_VIEW_COUNT_ - 1);
  else ok();
  return v;
}

PDL_EXPORT(pdl_Tree_UpdateTargets) pdl_Status pdl_Tree_UpdateTargets(pdl_TreeId id) {
  Tree* t = get_tree(id);
  if (!t) return PDL_ERR_INVALID_HANDLE;
  tree_targets(t);
  return ok();
}

}  // extern "C"
