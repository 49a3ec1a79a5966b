// support.cc: memory accounting, the last-error record and the validation of defs.
#include <stdlib.h>
#include <unistd.h>

#include "core.h"

namespace pdl {

// ---- memory ----
// A 16-byte header in front of every block holds its size, so that the bytes in use are exact
// (the leak tests compare them before and after) whatever the allocator underneath.
namespace {
size_t g_in_use = 0;
constexpr size_t kHeader = 16;
}  // namespace

}  // namespace pdl
#if defined(__EMSCRIPTEN__)
extern "C" void emscripten_notify_memory_growth(size_t memory_index);  // the module's one import
#endif
namespace pdl {
namespace {
#if defined(__EMSCRIPTEN__)
// In a standalone module sbrk grows the memory by exactly what it lacks, page by page: building
// 20,000 trees grew it 1,614 times, a third of the build time. So when an allocation may reach
// past the end, grow first by a quarter of the memory (at least 1 MB): a few growths in all.
void reserve(size_t bytes) {
  constexpr size_t kPage = 65536;
  const size_t size = __builtin_wasm_memory_size(0) * kPage;
  const size_t top = reinterpret_cast<size_t>(sbrk(0));
  if (top + bytes + 2 * kPage <= size) return;
  size_t grow = size / 4;
  if (grow < (size_t(1) << 20)) grow = size_t(1) << 20;
  if (grow < bytes + 2 * kPage) grow = bytes + 2 * kPage;
  if (__builtin_wasm_memory_grow(0, (grow + kPage - 1) / kPage) != size_t(-1)) emscripten_notify_memory_growth(0);
}
#else
void reserve(size_t) {}
#endif
}  // namespace

void* mem_alloc(size_t bytes) {
  if (bytes > (size_t(1) << 30)) return nullptr;
  reserve(bytes + kHeader);
  unsigned char* p = static_cast<unsigned char*>(calloc(1, bytes + kHeader));
  if (!p) return nullptr;
  memcpy(p, &bytes, sizeof(bytes));
  g_in_use += bytes;
  return p + kHeader;
}

// ---- the stale-view guard (pdl_SetDebug) ----
// With it on, a freed block is not given back at once: its bytes are poisoned (a NaN in every
// float) and it waits in a FIFO of at most kQuarantineBytes (and kQuarantineBlocks) before it goes
// back to the allocator. A view kept after dispose() then reads NaN, and what it writes lands in
// quarantined memory, never in a newer object; pdl_StaleWrites finds those writes.
namespace {
constexpr uint32_t kPoison = 0x7fc0dead;  // a quiet NaN as a float, recognisable in a dump
constexpr size_t kQuarantineBytes = size_t(16) << 20;
constexpr int32_t kQuarantineBlocks = 1024;
bool g_debug = false;
unsigned char* g_held[kQuarantineBlocks];  // the blocks, with their headers, oldest at g_first
int32_t g_first = 0, g_count = 0;
size_t g_held_bytes = 0;
int32_t g_stale = 0;  // blocks found written since the last pdl_StaleWrites

size_t payload(const unsigned char* block) {
  size_t bytes;
  memcpy(&bytes, block, sizeof(bytes));
  return bytes;
}
void poison(unsigned char* block) {
  const size_t n = payload(block) / 4;
  for (size_t k = 0; k < n; ++k) memcpy(block + kHeader + 4 * k, &kPoison, 4);
}
// True if the block still holds its poison (the tail of a size that is not a multiple of 4 is not
// poisoned, so it is not checked).
bool intact(const unsigned char* block) {
  const size_t n = payload(block) / 4;
  for (size_t k = 0; k < n; ++k) {
    uint32_t w;
    memcpy(&w, block + kHeader + 4 * k, 4);
    if (w != kPoison) return false;
  }
  return true;
}
void release_oldest() {
  unsigned char* block = g_held[g_first];
  if (!intact(block)) ++g_stale;
  g_held_bytes -= payload(block) + kHeader;
  g_first = (g_first + 1) % kQuarantineBlocks;
  --g_count;
  free(block);
}
}  // namespace

void mem_free(void* ptr) {
  if (!ptr) return;
  unsigned char* p = static_cast<unsigned char*>(ptr) - kHeader;
  const size_t bytes = payload(p);
  g_in_use -= bytes;
  if (!g_debug || bytes + kHeader > kQuarantineBytes) {
    free(p);
    return;
  }
  poison(p);
  while (g_count == kQuarantineBlocks || (g_count > 0 && g_held_bytes + bytes + kHeader > kQuarantineBytes)) release_oldest();
  g_held[(g_first + g_count) % kQuarantineBlocks] = p;
  ++g_count;
  g_held_bytes += bytes + kHeader;
}

size_t mem_in_use() { return g_in_use; }

void set_debug(bool on) {
  if (!on) while (g_count > 0) release_oldest();
  g_debug = on;
}

int32_t stale_writes() {
  for (int32_t k = 0; k < g_count; ++k) {
    unsigned char* block = g_held[(g_first + k) % kQuarantineBlocks];
    if (!intact(block)) {
      ++g_stale;
      poison(block);  // each write is reported once
    }
  }
  const int32_t found = g_stale;
  g_stale = 0;
  return found;
}

// ---- errors ----
namespace {
pdl_ErrorInfo g_error = {PDL_OK, PDL_FIELD_NONE, -1, -1, 0.0, 0.0, 0.0};
}  // namespace

pdl_Status fail(pdl_Status status, pdl_Field field, int32_t joint, int32_t component, double value,
                double min, double max) {
  g_error.status = status;
  g_error.field = field;
  g_error.joint = joint;
  g_error.component = component;
  g_error.value = value;
  g_error.min = min;
  g_error.max = max;
  return status;
}

pdl_Status ok() {
  g_error.status = PDL_OK;
  g_error.field = PDL_FIELD_NONE;
  g_error.joint = -1;
  g_error.component = -1;
  return PDL_OK;
}

const pdl_ErrorInfo* last_error() { return &g_error; }

// ---- validation ----
namespace {

}  // namespace

// A finite value in [min, max]: NaN and +-Inf are invalid arguments, the rest out of range.
pdl_Status check_range(double v, double min, double max, pdl_Field field, int32_t joint) {
  if (!is_finite(v)) return fail(PDL_ERR_INVALID_ARGUMENT, field, joint, -1, v, min, max);
  if (v < min || v > max) return fail(PDL_ERR_OUT_OF_RANGE, field, joint, -1, v, min, max);
  return PDL_OK;
}

namespace {

pdl_Status check_enum(int32_t v, int32_t count, pdl_Field field, int32_t joint) {
  if (v < 0 || v >= count) return fail(PDL_ERR_INVALID_ARGUMENT, field, joint, -1, v, 0, count - 1);
  return PDL_OK;
}

}  // namespace

// Ranges of DESIGN.md, "Decisions where the paper is silent".
constexpr double kMaxAngleLimit = kPi - 0.01;
constexpr double kCoordinateLimit = 1e6;  // m

pdl_Status check_world_def(const pdl_WorldDef& d) {
  pdl_Status s;
  if ((s = check_range(d.tolerance, 1e-4, 0.5, PDL_FIELD_TOLERANCE, -1))) return s;
  if ((s = check_range(d.max_step, 1e-4, 1.0, PDL_FIELD_MAX_STEP, -1))) return s;
  if ((s = check_enum(d.integrator, 2, PDL_FIELD_INTEGRATOR, -1))) return s;
  if ((s = check_enum(d.settling, 2, PDL_FIELD_SETTLING, -1))) return s;
  if (d.iterations < 1 || d.iterations > 16)
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ITERATIONS, -1, -1, d.iterations, 1, 16);
  if ((s = check_enum(d.aggregate, 4, PDL_FIELD_AGGREGATE, -1))) return s;
  if ((s = check_enum(d.sleep, 2, PDL_FIELD_SLEEP, -1))) return s;
  if ((s = check_enum(d.coupling, 2, PDL_FIELD_COUPLING, -1))) return s;
  if (d.max_substeps < 1 || d.max_substeps > kMaxSubsteps)
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_MAX_SUBSTEPS, -1, -1, d.max_substeps, 1, kMaxSubsteps);
  if ((s = check_enum(d.whole_substeps, 2, PDL_FIELD_FINE_STEPS, -1))) return s;
  return PDL_OK;
}

pdl_Status check_joint_params(const pdl_JointParams& p, int32_t j) {
  pdl_Status s;
  if ((s = check_range(p.settling_time, 1e-3, 1e3, PDL_FIELD_SETTLING_TIME, j))) return s;
  if ((s = check_range(p.damping_ratio, 1e-3, 1e3, PDL_FIELD_DAMPING_RATIO, j))) return s;
  if ((s = check_range(p.inertia, 0.0, 1.0, PDL_FIELD_INERTIA, j))) return s;
  if ((s = check_range(p.mass, 1e-6, 1e6, PDL_FIELD_MASS, j))) return s;
  if ((s = check_range(p.weight, 0.0, 1e6, PDL_FIELD_WEIGHT, j))) return s;
  if ((s = check_range(p.max_angle, 0.0, kMaxAngleLimit, PDL_FIELD_MAX_ANGLE, j))) return s;
  if ((s = check_range(p.wind, 0.0, 1e3, PDL_FIELD_WIND, j))) return s;
  if ((s = check_range(p.collision_radius, 0.0, 1e3, PDL_FIELD_COLLISION_RADIUS, j))) return s;
  if (p.reserved_ != 0) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_JOINT, j, -1, p.reserved_, 0, 0);
  for (int c = 0; c < 2; ++c) {
    const double v = p.limit_swing[c];
    if (!is_finite(v)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_LIMIT_SWING, j, c, v, 1e-3, kPi);
    if (v < 1e-3 || v > kPi) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_SWING, j, c, v, 1e-3, kPi);
  }
  if ((s = check_rotation(p.limit_rest, PDL_FIELD_LIMIT_REST, j))) return s;
  if (p.twist_settling_time != 0.0 && (s = check_range(p.twist_settling_time, 1e-3, 1e3, PDL_FIELD_TWIST_SETTLING_TIME, j))) return s;
  if (p.twist_damping_ratio != 0.0 && (s = check_range(p.twist_damping_ratio, 1e-3, 1e3, PDL_FIELD_TWIST_DAMPING_RATIO, j))) return s;
  for (int c = 0; c < 2; ++c) {
    const double v = p.limit_twist[c];
    if (!is_finite(v)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_LIMIT_TWIST, j, c, v, -kPi, kPi);
    if (v < -kPi || v > kPi) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_TWIST, j, c, v, -kPi, kPi);
  }
  if (p.limit_twist[0] > p.limit_twist[1])
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_TWIST, j, 0, p.limit_twist[0], -kPi, p.limit_twist[1]);
  for (int c = 0; c < 3; ++c) {
    const double v = p.gravity[c];
    if (!is_finite(v)) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_GRAVITY, j, c, v, -1e3, 1e3);
    if (v < -1e3 || v > 1e3) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_GRAVITY, j, c, v, -1e3, 1e3);
  }
  if ((s = check_enum(p.target_space, 2, PDL_FIELD_TARGET_SPACE, j))) return s;
  if ((s = check_enum(p.kinematic, 2, PDL_FIELD_KINEMATIC, j))) return s;
  return PDL_OK;
}

pdl_Status check_vector(const double* v, int n, pdl_Field field, int32_t joint, double limit) {
  if (!v) return fail(PDL_ERR_INVALID_ARGUMENT, field, joint);
  for (int c = 0; c < n; ++c) {
    if (!is_finite(v[c])) return fail(PDL_ERR_INVALID_ARGUMENT, field, joint, c, v[c], -limit, limit);
    if (abs_d(v[c]) > limit) return fail(PDL_ERR_OUT_OF_RANGE, field, joint, c, v[c], -limit, limit);
  }
  return PDL_OK;
}

// A unit quaternion, to within 1e-2 in length (it is normalised on use).
pdl_Status check_rotation(const double* q, pdl_Field field, int32_t joint) {
  pdl_Status s;
  if ((s = check_vector(q, 4, field, joint, 2.0))) return s;
  const double len = sqrt_d(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (abs_d(len - 1.0) > 1e-2) return fail(PDL_ERR_OUT_OF_RANGE, field, joint, -1, len, 0.99, 1.01);
  return PDL_OK;
}

pdl_Status tree_validate(const pdl_JointDef* joints, int32_t count) {
  constexpr int32_t kMaxJoints = 1 << 20;
  if (!joints) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_JOINTS);
  if (count < 1 || count > kMaxJoints)
    return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_JOINTS, -1, -1, count, 1, kMaxJoints);
  pdl_Status s;
  for (int32_t j = 0; j < count; ++j) {
    const pdl_JointDef& d = joints[j];
    // Parents first: a parent index below j also rules out every cycle.
    if (d.parent < -1 || d.parent >= count)
      return fail(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, j, -1, d.parent, -1, j - 1);
    if (d.parent >= j)
      return fail(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, j, -1, d.parent, -1, j - 1);
    if ((s = check_vector(d.offset, 3, PDL_FIELD_OFFSET, j, kCoordinateLimit))) return s;
    if ((s = check_vector(d.tail, 3, PDL_FIELD_TAIL, j, kCoordinateLimit))) return s;
    const double len = sqrt_d(d.tail[0] * d.tail[0] + d.tail[1] * d.tail[1] + d.tail[2] * d.tail[2]);
    if (len < 1e-6) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TAIL, j, -1, len, 1e-6, kCoordinateLimit);
    if ((s = check_joint_params(d.params, j))) return s;
  }
  return PDL_OK;
}

}  // namespace pdl
