// snapshot.cc: a world's whole simulation state as bytes, and back (pdl_World_Snapshot/Restore).
//
// Restore needs the same world structure: the same trees in the same order, each with the same
// joints (parents, offsets, tails), and the same world settings. It never creates or destroys
// anything, so every handle and every view stays valid. Cloths are covered through their trees
// (a cloth's vertical chains are ordinary trees of the world); a cloth's own arrays (vertices,
// normals, stretch) are derived from its trees by pdl_Cloth_Update.
//
// Layout (little-endian, as WASM and x86-64 are; every field 4-byte aligned in the buffer, read
// and written through memcpy so the buffer itself needs no alignment):
//   header, 152 bytes
//     0  u32 magic 'PDLS'          4  u32 PDL_ABI_VERSION      8  u32 total bytes   12 u32 colliders
//     16 u64 checksum of bytes [0, 16) and [24, total)
//     24 u32 world id (the source)  28 i32 tree count
//     32 pdl_WorldDef (48)  80 f64 time  88 f32 wind direction[3]  100 u32 wind seed
//     104 f64 wind strength, gustiness, gust frequency  128 i32 stats[6]
//   directory, 16 bytes per tree: u32 id, i32 joint count, u64 structure hash
//   per tree: 192 bytes of scalars (root and previous root transforms, iterations, aggregate,
//     awake, integrated, peak, quiet, fresh, share_h, the inertial frame and its previous), then per joint, array by array: params (184), w0 (8)
//     and 59 floats (err 2, rate 2, drv 2, drv_rate 2, push_left 3, push_time 1, memory 3, last_input 4, local_in 4, local_out 4,
//     tail_pos 3, joint_pos 3, target_pos 3, anim_rot 4, dev_rot 4, twist 2, twist_left 1, contact 3,
//     offset_in 3, last_offset 3, share_move 3).
//   per collider, 136 bytes: i32 shape, group, tree (its index in the world, -1: none), joint;
//     f64 radius, half length, position[3], rotation[4] (as last set), the world position at the
//     end of the last step[3]; f32 that rotation[4]; i32 fresh; u32 scope.
// The outputs are included because a sleeping tree whose animation does not move keeps them as
// they are; anim_rot and dev_rot because changing a joint's target space or kinematic flag
// re-expresses its error from them (tree_reexpress). The rest of the step's scratch is written
// before it is read in every step. The transition caches (phi, verlet_n) are marked stale and
// rebuilt by the next step, from the same w0, zeta and h: bit for bit what they were.
#include "core.h"
#include "slots.h"

namespace pdl {
namespace {

constexpr uint32_t kMagic = 0x534c4450u;  // "PDLS" in memory order
constexpr size_t kHeaderBytes = 152;
constexpr size_t kDirectoryBytes = 16;   // per tree
constexpr size_t kTreeScalarBytes = 192;
constexpr size_t kColliderBytes = 136;
constexpr int32_t kMaxTrees = 0xffff;     // ids hold 16-bit indices

// The per-joint float arrays, in snapshot order, and what restore accepts in each: the values a
// step can produce, so that no buffer, however forged, puts the core where no step would (the
// animation inputs may hold anything: the step takes a non-finite rotation for the identity).
enum Kind : uint8_t {
  kAny,       // animation inputs
  kFinite,    // rates (a drift over a tiny dt is huge), output rotations (an input, verbatim)
  kValue,     // finite, |x| <= kValueLimit: positions, errors, pushes
  kRotation,  // finite, unit length within kUnitSlack (products of normalised rotations)
};
constexpr double kValueLimit = 1e15;  // m, rad: far beyond any pose, far below a float square's overflow
constexpr double kUnitSlack = 0.5;  // rounding drifts by ~1e-7 per product; 0.5 still rules out overflow
struct FloatArray {
  float* Tree::*member;
  int32_t per_joint;
  Kind kind;
};
constexpr FloatArray kArrays[] = {
    {&Tree::err, 2, kValue},         {&Tree::rate, 2, kFinite},       {&Tree::drv, 2, kValue},
    {&Tree::drv_rate, 2, kFinite},   {&Tree::push_left, 3, kValue},
    {&Tree::push_time, 1, kValue},   {&Tree::memory, 3, kValue},      {&Tree::last_input, 4, kAny},
    {&Tree::local_in, 4, kAny},      {&Tree::local_out, 4, kFinite},  {&Tree::tail_pos, 3, kValue},
    {&Tree::joint_pos, 3, kValue},   {&Tree::target_pos, 3, kValue},  {&Tree::anim_rot, 4, kRotation},
    {&Tree::dev_rot, 4, kRotation},  {&Tree::twist, 2, kValue},      {&Tree::twist_left, 1, kValue},
    {&Tree::contact, 3, kValue},     {&Tree::offset_in, 3, kAny},     {&Tree::last_offset, 3, kValue},
    {&Tree::share_move, 3, kValue},
};
constexpr size_t floats_per_joint() {
  size_t n = 0;
  for (const FloatArray& a : kArrays) n += size_t(a.per_joint);
  return n;
}
constexpr size_t kFloatsPerJoint = floats_per_joint();
static_assert(kFloatsPerJoint == 59, "the layout in the comment above");
constexpr size_t kJointBytes = sizeof(pdl_JointParams) + sizeof(double) + kFloatsPerJoint * sizeof(float);
static_assert(sizeof(pdl_JointParams) == 184, "the snapshot stores pdl_JointParams raw");
static_assert(sizeof(pdl_WorldDef) == 48, "the snapshot stores pdl_WorldDef raw");

// The index of a collider's tree in its world (-1: a world collider).
int32_t tree_index(const World* w, const Collider& c) { return pdl::tree_index(w, c.def.tree); }

size_t tree_bytes(int32_t joints) { return kTreeScalarBytes + size_t(joints) * kJointBytes; }

// FNV-1a over 32-bit words, 64-bit state, with a final avalanche. Every step is a bijection of
// the state, so any change of a single word always changes the result.
struct Hash {
  uint64_t h = 14695981039346656037ull;
  void words(const void* p, size_t bytes) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i + 4 <= bytes; i += 4) {
      uint32_t w;
      memcpy(&w, b + i, 4);
      h ^= w;
      h *= 1099511628211ull;
    }
  }
  template <class T> void value(const T& v) { words(&v, sizeof(T)); }
  uint64_t done() const {
    uint64_t x = h;
    x ^= x >> 33; x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33; x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
  }
};

// The joints of a tree as created: what restore needs to be the same.
uint64_t structure_hash(const Tree* t) {
  const size_t n = size_t(t->count);
  Hash h;
  h.value(t->count);
  h.words(t->parent, 4 * n);
  h.words(t->offset, 12 * n);
  h.words(t->tail, 12 * n);
  return h.done();
}

uint64_t checksum(const unsigned char* p, size_t total) {
  Hash h;
  h.words(p, 16);
  h.words(p + 24, total - 24);
  return h.done();
}

struct Writer {
  unsigned char* p;
  template <class T> void put(const T& v) { memcpy(p, &v, sizeof(T)); p += sizeof(T); }
  void raw(const void* src, size_t n) { memcpy(p, src, n); p += n; }
};

struct Reader {
  const unsigned char* p;
  template <class T> T get() { T v; memcpy(&v, p, sizeof(T)); p += sizeof(T); return v; }
  const unsigned char* take(size_t n) { const unsigned char* q = p; p += n; return q; }
};

// Bytes of the world's snapshot, or 0 when it would not fit an int32 (then the error is set).
size_t snapshot_size(const World* w) {
  size_t total = kHeaderBytes + kDirectoryBytes * size_t(w->tree_count);
  for (int32_t k = 0; k < w->tree_count; ++k) total += tree_bytes(get_tree(w->trees[k])->count);
  total += kColliderBytes * size_t(w->collider_count);
  if (total > size_t(INT32_MAX)) {
    fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_SNAPSHOT, -1, -1, double(total), 0, double(INT32_MAX));
    return 0;
  }
  return total;
}

pdl_Status bad_state(int32_t tree, int32_t joint) {
  return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_STATE, joint, tree);
}

bool values_ok(const double* v, int n, double limit) {
  for (int c = 0; c < n; ++c) if (!is_finite(v[c]) || abs_d(v[c]) > limit) return false;
  return true;
}
float float_at(const unsigned char* p, size_t i) {
  float f;
  memcpy(&f, p + 4 * i, 4);
  return f;
}
bool floats_ok(const unsigned char* p, size_t n, Kind kind) {
  if (kind == kAny) return true;
  double n2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double f = double(float_at(p, i));
    if (!is_finite(f) || (kind != kFinite && abs_d(f) > kValueLimit)) return false;
    n2 += f * f;
  }
  return kind != kRotation || abs_d(n2 - 1.0) <= kUnitSlack;
}
bool rotation_ok(const Q4& q) { return floats_ok(reinterpret_cast<const unsigned char*>(&q), 4, kRotation); }

// The scalars of one tree's block, as read.
struct TreeScalars {
  double root_position[3], prev_root_position[3];
  Q4 root_rotation, prev_root_rotation;
  int32_t iterations, aggregate, awake, integrated;
  float peak, quiet;
  int32_t fresh;
  float share_h;
  double frame_position[3], prev_frame_position[3];
  Q4 frame_rotation, prev_frame_rotation;
};

TreeScalars read_scalars(Reader& r) {
  TreeScalars s;
  for (double& v : s.root_position) v = r.get<double>();
  for (double& v : s.prev_root_position) v = r.get<double>();
  s.root_rotation = r.get<Q4>();
  s.prev_root_rotation = r.get<Q4>();
  s.iterations = r.get<int32_t>();
  s.aggregate = r.get<int32_t>();
  s.awake = r.get<int32_t>();
  s.integrated = r.get<int32_t>();
  s.peak = r.get<float>();
  s.quiet = r.get<float>();
  s.fresh = r.get<int32_t>();
  s.share_h = r.get<float>();
  for (double& v : s.frame_position) v = r.get<double>();
  for (double& v : s.prev_frame_position) v = r.get<double>();
  s.frame_rotation = r.get<Q4>();
  s.prev_frame_rotation = r.get<Q4>();
  return s;
}

bool same_def(const pdl_WorldDef& a, const pdl_WorldDef& b) {
  return a.tolerance == b.tolerance && a.max_step == b.max_step && a.integrator == b.integrator &&
         a.settling == b.settling && a.iterations == b.iterations && a.aggregate == b.aggregate &&
         a.sleep == b.sleep && a.coupling == b.coupling && a.max_substeps == b.max_substeps &&
         a.whole_substeps == b.whole_substeps;
}

// Everything restore checks, before it changes anything. On success the world's trees match the
// snapshot's directory and every value is one the core can step from.
pdl_Status check_snapshot(pdl_WorldId id, const World* w, const unsigned char* in, int32_t bytes) {
  if (!in) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT, -1, -1, __builtin_nan(""), kHeaderBytes, kHeaderBytes);
  Reader r{in};
  if (bytes >= 4) {
    const uint32_t magic = r.get<uint32_t>();
    if (magic != kMagic) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_MAGIC, -1, -1, magic, kMagic, kMagic);
  }
  if (bytes >= 8) {
    const uint32_t version = r.get<uint32_t>();
    if (version != PDL_ABI_VERSION)
      return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_VERSION, -1, -1, version, PDL_ABI_VERSION, PDL_ABI_VERSION);
  }
  if (bytes < int32_t(kHeaderBytes))
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT, -1, -1, bytes, kHeaderBytes, kHeaderBytes);
  const uint32_t total = r.get<uint32_t>();
  // Exactly the snapshot: a shorter buffer is truncated, a longer one has bytes nobody wrote.
  if (total != uint32_t(bytes)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT, -1, -1, bytes, total, total);
  if (total < kHeaderBytes || total % 4 != 0) return bad_state(-1, -1);
  const uint32_t colliders = r.get<uint32_t>();
  uint64_t stored;
  memcpy(&stored, in + 16, 8);
  if (stored != checksum(in, total)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_CHECKSUM);
  if (colliders > uint32_t(SlotTable::kLimit)) return bad_state(-1, -1);
  if (colliders != uint32_t(w->collider_count))
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_COLLIDERS, -1, -1, colliders, w->collider_count, w->collider_count);

  r.p = in + 24;
  const uint32_t source = r.get<uint32_t>();
  const int32_t trees = r.get<int32_t>();
  if (trees < 0 || trees > kMaxTrees || kHeaderBytes + kDirectoryBytes * size_t(trees) > total) return bad_state(-1, -1);
  if (trees != w->tree_count)
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_TREES, -1, -1, trees, w->tree_count, w->tree_count);
  const pdl_WorldDef def = r.get<pdl_WorldDef>();
  const double time = r.get<double>();
  float dir[3];
  for (float& d : dir) d = r.get<float>();
  r.get<uint32_t>();  // seed: any
  const double strength = r.get<double>(), gustiness = r.get<double>(), frequency = r.get<double>();
  int32_t stats[kStatCount];
  for (int32_t& v : stats) v = r.get<int32_t>();

  // The directory: the same trees, in the same order (by id too within the source world).
  size_t expected = kHeaderBytes + kDirectoryBytes * size_t(trees);
  for (int32_t k = 0; k < trees; ++k) {
    const uint32_t tid = r.get<uint32_t>();
    const int32_t count = r.get<int32_t>();
    const uint64_t shape = r.get<uint64_t>();
    const Tree* t = get_tree(w->trees[k]);
    if (source == id && tid != w->trees[k])
      return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_TREE_ID, -1, k, tid, w->trees[k], w->trees[k]);
    if (count != t->count)
      return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_JOINT_COUNT, -1, k, count, t->count, t->count);
    if (shape != structure_hash(t)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_STRUCTURE, -1, k);
    expected += tree_bytes(count);
  }
  expected += kColliderBytes * size_t(colliders);
  if (expected != total) return bad_state(-1, -1);
  if (!same_def(def, w->def)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_WORLD);

  // The values: what the core could have produced (the checksum only says they were not damaged),
  // within the ranges the API enforces. The wind: no strength and no direction, or a strength of
  // at most 1e3 m/s^2 along a unit direction (as pdl_World_SetWind stores them).
  const double dir2 = double(dir[0]) * dir[0] + double(dir[1]) * dir[1] + double(dir[2]) * dir[2];
  const bool calm = strength == 0.0 && dir2 == 0.0, windy = strength > 0.0 && strength <= 1e3 && abs_d(dir2 - 1.0) <= 1e-5;
  if (!(time >= 0.0 && is_finite(time)) || !(calm || windy) || !(gustiness >= 0.0 && gustiness <= 1.0) ||
      !(frequency >= 0.0 && frequency <= 100.0))
    return bad_state(-1, -1);
  // The last step's counts: joints integrated, trees awake and asleep, substeps taken and asked for.
  if (stats[0] < 0 || stats[1] < 0 || stats[2] < 0 || stats[3] < 0 || stats[1] > trees || stats[2] > trees ||
      stats[3] > def.max_substeps || stats[4] < stats[3] || stats[4] > kMaxSubsteps || stats[5] < 0)
    return bad_state(-1, -1);
  for (int32_t k = 0; k < trees; ++k) {
    const int32_t n = get_tree(w->trees[k])->count;
    const TreeScalars s = read_scalars(r);
    if (!values_ok(s.root_position, 3, kLengthLimit) || !values_ok(s.prev_root_position, 3, kLengthLimit) ||
        !rotation_ok(s.root_rotation) || !(s.share_h >= 0.f && s.share_h <= 1.f) ||
        !rotation_ok(s.prev_root_rotation) || !(s.iterations == -1 || (s.iterations >= 1 && s.iterations <= 16)) ||
        s.aggregate < -1 || s.aggregate > PDL_AGGREGATE_WEIGHT || (s.awake != 0 && s.awake != 1) ||
        s.integrated < 0 || !(s.peak >= 0.f && s.peak <= 4.f) || !(s.quiet >= 0.f && s.quiet <= 1e3f) ||
        (s.fresh != 0 && s.fresh != 1) || !values_ok(s.frame_position, 3, kLengthLimit) ||
        !values_ok(s.prev_frame_position, 3, kLengthLimit) || !rotation_ok(s.frame_rotation) || !rotation_ok(s.prev_frame_rotation))
      return bad_state(k, -1);
    const unsigned char* params = r.take(sizeof(pdl_JointParams) * size_t(n));
    const unsigned char* w0s = r.take(sizeof(double) * size_t(n));
    for (int32_t j = 0; j < n; ++j) {
      pdl_JointParams p;
      double w0;
      memcpy(&p, params + sizeof(pdl_JointParams) * size_t(j), sizeof p);
      memcpy(&w0, w0s + sizeof(double) * size_t(j), sizeof w0);
      if (check_joint_params(p, j)) return bad_state(k, j);
      // w0 follows from the parameters and the world's settings, bit for bit on every platform
      // (the tree's own w0 when its parameters are these: the common case, and no work).
      const Tree* t = get_tree(w->trees[k]);
      const double expect = memcmp(&p, t->params + j, sizeof p) == 0 ? t->w0[j]
          : natural_frequency(p.settling_time, p.damping_ratio, w->def.settling == PDL_SETTLING_PAPER, w->def.tolerance);
      if (bits_of(w0) != bits_of(expect)) return bad_state(k, j);
    }
    for (const FloatArray& a : kArrays) {
      const unsigned char* v = r.take(sizeof(float) * size_t(a.per_joint) * size_t(n));
      for (int32_t j = 0; j < n; ++j) {
        const unsigned char* at = v + sizeof(float) * size_t(a.per_joint) * size_t(j);
        if (!floats_ok(at, size_t(a.per_joint), a.kind)) return bad_state(k, j);
        if (a.member == &Tree::err) {  // within the joint's max angle (as clamped, give or take rounding)
          pdl_JointParams p;
          memcpy(&p, params + sizeof(pdl_JointParams) * size_t(j), sizeof p);
          const double ea = float_at(at, 0), eb = float_at(at, 1);
          if (sqrt_d(ea * ea + eb * eb) > p.max_angle + 1e-4) return bad_state(k, j);
        }
        if (a.member == &Tree::push_time && !(float_at(at, 0) >= 0.f && float_at(at, 0) <= 60.f)) return bad_state(k, j);
        if (a.member == &Tree::twist_left && !(abs_d(double(float_at(at, 0))) <= 2.0 * kPi + 1e-5)) return bad_state(k, j);
        if (a.member == &Tree::twist) {  // within the joint's twist range
          pdl_JointParams p;
          memcpy(&p, params + sizeof(pdl_JointParams) * size_t(j), sizeof p);
          const double tw = float_at(at, 0);
          if (!(tw >= p.limit_twist[0] - 1e-5 && tw <= p.limit_twist[1] + 1e-5)) return bad_state(k, j);
        }
        if (a.member == &Tree::push_left)
          for (int c = 0; c < 3; ++c)
            if (abs_d(double(float_at(at, size_t(c)))) > kLengthLimit) return bad_state(k, j);
      }
    }
  }
  // The colliders: the same ones (shape, size, group, the joint they ride on), at transforms the
  // API could have set. (component: the collider's index; joint -1.)
  for (int32_t k = 0; k < w->collider_count; ++k) {
    const Collider& c = *w->colliders[k];
    const int32_t shape = r.get<int32_t>(), group = r.get<int32_t>(), tree = r.get<int32_t>(), joint = r.get<int32_t>();
    const double radius = r.get<double>(), half = r.get<double>();
    double position[3], rotation[4], last[3];
    for (double& v : position) v = r.get<double>();
    for (double& v : rotation) v = r.get<double>();
    for (double& v : last) v = r.get<double>();
    const Q4 last_rot = r.get<Q4>();
    const int32_t fresh = r.get<int32_t>();
    const uint32_t scope = r.get<uint32_t>();
    if (shape != c.def.shape || group != c.def.group || tree != tree_index(w, c) || joint != c.def.joint || scope != uint32_t(c.def.scope) ||
        bits_of(radius) != bits_of(c.def.radius) || bits_of(half) != bits_of(c.def.half_length))
      return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_COLLIDERS, -1, k);
    if (!values_ok(position, 3, kLengthLimit) || check_rotation(rotation, PDL_FIELD_ROTATION, -1) != PDL_OK ||
        !values_ok(last, 3, kValueLimit) || !rotation_ok(last_rot) || (fresh != 0 && fresh != 1))
      return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT_STATE, -1, -1);
  }
  return PDL_OK;
}

}  // namespace

uint64_t snapshot_checksum(const unsigned char* bytes, size_t total) { return checksum(bytes, total); }

}  // namespace pdl

using namespace pdl;

extern "C" {

PDL_EXPORT(pdl_World_SnapshotSize) int32_t pdl_World_SnapshotSize(pdl_WorldId id) {
  World* w = get_world(id);
  if (!w) return -1;
  const size_t total = snapshot_size(w);
  if (!total) return -1;
  ok();
  return int32_t(total);
}

PDL_EXPORT(pdl_World_Snapshot) pdl_Status pdl_World_Snapshot(pdl_WorldId id, void* out, int32_t bytes) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  const size_t total = snapshot_size(w);
  if (!total) return PDL_ERR_OUT_OF_RANGE;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT, -1, -1, __builtin_nan(""), double(total), double(total));
  if (bytes < 0 || size_t(bytes) < total)
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SNAPSHOT, -1, -1, bytes, double(total), double(total));
  unsigned char* base = static_cast<unsigned char*>(out);
  Writer o{base};
  o.put(kMagic);
  o.put(uint32_t(PDL_ABI_VERSION));
  o.put(uint32_t(total));
  o.put(uint32_t(w->collider_count));
  o.put(uint64_t(0));  // the checksum, below
  o.put(uint32_t(id));
  o.put(w->tree_count);
  o.put(w->def);
  o.put(w->time);
  for (float d : w->wind.dir) o.put(d);
  o.put(w->wind.seed);
  o.put(w->wind.strength);
  o.put(w->wind.gustiness);
  o.put(w->wind.gust_frequency);
  for (int32_t s : w->stats) o.put(s);
  for (int32_t k = 0; k < w->tree_count; ++k) {
    const Tree* t = get_tree(w->trees[k]);
    o.put(w->trees[k]);
    o.put(t->count);
    o.put(structure_hash(t));
  }
  for (int32_t k = 0; k < w->tree_count; ++k) {
    const Tree* t = get_tree(w->trees[k]);
    const size_t n = size_t(t->count);
    for (double v : t->root_position) o.put(v);
    for (double v : t->prev_root_position) o.put(v);
    o.put(t->root_rotation);
    o.put(t->prev_root_rotation);
    o.put(t->iterations);
    o.put(t->aggregate);
    o.put(t->awake);
    o.put(t->integrated);
    o.put(t->peak);
    o.put(t->quiet);
    o.put(t->fresh);
    o.put(t->share_h);
    for (double v : t->frame_position) o.put(v);
    for (double v : t->prev_frame_position) o.put(v);
    o.put(t->frame_rotation);
    o.put(t->prev_frame_rotation);
    o.raw(t->params, sizeof(pdl_JointParams) * n);
    o.raw(t->w0, sizeof(double) * n);
    for (const FloatArray& a : kArrays) o.raw(t->*a.member, sizeof(float) * size_t(a.per_joint) * n);
  }
  for (int32_t k = 0; k < w->collider_count; ++k) {
    const Collider& c = *w->colliders[k];
    o.put(c.def.shape);
    o.put(c.def.group);
    o.put(tree_index(w, c));
    o.put(c.def.joint);
    o.put(c.def.radius);
    o.put(c.def.half_length);
    for (double v : c.def.position) o.put(v);
    for (double v : c.def.rotation) o.put(v);
    for (double v : c.last_pos) o.put(v);
    o.put(c.last_rot);
    o.put(c.fresh);
    o.put(uint32_t(c.def.scope));
  }
  const uint64_t sum = checksum(base, total);
  memcpy(base + 16, &sum, 8);
  return ok();
}

PDL_EXPORT(pdl_World_Restore) pdl_Status pdl_World_Restore(pdl_WorldId id, const void* in, int32_t bytes) {
  World* w = get_world(id);
  if (!w) return PDL_ERR_INVALID_HANDLE;
  const unsigned char* base = static_cast<const unsigned char*>(in);
  if (pdl_Status s = check_snapshot(id, w, base, bytes)) return s;
  // Checked whole: from here on nothing can fail.
  Reader r{base + 32};
  r.take(sizeof(pdl_WorldDef));
  w->time = r.get<double>();
  for (float& d : w->wind.dir) d = r.get<float>();
  w->wind.seed = r.get<uint32_t>();
  w->wind.strength = r.get<double>();
  w->wind.gustiness = r.get<double>();
  w->wind.gust_frequency = r.get<double>();
  for (int32_t& s : w->stats) s = r.get<int32_t>();
  r.take(kDirectoryBytes * size_t(w->tree_count));
  for (int32_t k = 0; k < w->tree_count; ++k) {
    Tree* t = get_tree(w->trees[k]);
    const size_t n = size_t(t->count);
    const TreeScalars s = read_scalars(r);
    for (int c = 0; c < 3; ++c) {
      t->root_position[c] = s.root_position[c];
      t->prev_root_position[c] = s.prev_root_position[c];
    }
    t->root_rotation = s.root_rotation;
    t->prev_root_rotation = s.prev_root_rotation;
    t->iterations = s.iterations;
    t->aggregate = s.aggregate;
    t->awake = s.awake;
    t->integrated = s.integrated;
    t->peak = s.peak;
    t->quiet = s.quiet;
    t->fresh = s.fresh;
    t->share_h = s.share_h;
    for (int c = 0; c < 3; ++c) {
      t->frame_position[c] = s.frame_position[c];
      t->prev_frame_position[c] = s.prev_frame_position[c];
    }
    t->frame_rotation = s.frame_rotation;
    t->prev_frame_rotation = s.prev_frame_rotation;
    t->pose_valid = 0;  // the step's scratch (dev_pos) is not in the snapshot
    t->twisting = 1;    // (its twists are read again; the next forward pass knows whether any is left)
    t->pushing = 1;     // (recomputed by the next step from push_left)
    t->touched = 1;     // (the contacts view is the snapshot's until the next step)
    // The parameters and w0 (checked: what tree_set_params would compute); the transition
    // caches are rebuilt by the next step.
    memcpy(t->params, r.take(sizeof(pdl_JointParams) * n), sizeof(pdl_JointParams) * n);
    memcpy(t->w0, r.take(sizeof(double) * n), sizeof(double) * n);
    for (size_t j = 0; j < n; ++j) {
      t->phi_h[j] = t->verlet_h[j] = t->phif_h[j] = t->phit_h[j] = 0.f;
      const pdl_JointParams& p = t->params[j];  // the twist's frequency, as tree_set_params makes it
      t->w0t[j] = natural_frequency(p.twist_settling_time > 0.0 ? p.twist_settling_time : p.settling_time,
                                    p.twist_damping_ratio > 0.0 ? p.twist_damping_ratio : p.damping_ratio,
                                    w->def.settling == PDL_SETTLING_PAPER, w->def.tolerance);
      tree_derive_hot(t, int32_t(j));
    }
    tree_update_flags(t, w->def);
    for (const FloatArray& a : kArrays) {
      const size_t len = sizeof(float) * size_t(a.per_joint) * n;
      memcpy(t->*a.member, r.take(len), len);
    }
  }
  for (int32_t k = 0; k < w->collider_count; ++k) {
    Collider& c = *w->colliders[k];
    r.take(4 * sizeof(int32_t) + 2 * sizeof(double));  // the structure: checked equal
    for (double& v : c.def.position) v = r.get<double>();
    for (double& v : c.def.rotation) v = r.get<double>();
    for (double& v : c.last_pos) v = r.get<double>();
    c.last_rot = r.get<Q4>();
    c.fresh = r.get<int32_t>();
    r.take(sizeof(uint32_t));
  }
  return ok();
}

}  // extern "C"
