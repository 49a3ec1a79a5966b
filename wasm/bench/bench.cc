// pendula_bench: the native side of the shared benchmark (spec: tests/bench/SCENES.md).
//
//   pendula_bench <scene.txt> [--seconds S] [--check-frames N] [--warmup N]
//
// Replays a benchmark scene (the text file written by tests/bench/scene-file.mjs, parsed by
// scene.h) on the native build of the core, through the public C API only:
//   1. builds the world: pdl_DefaultWorldDef + the scene's WorldOptions, every tree from
//      pdl_DefaultJointDef + its JointParams (added at its rootPosition, as world.addTree does),
//      every cloth from pdl_DefaultClothDef + its ClothOptions;
//   2. runs the spec's frame loop for --check-frames frames (default 2 F) and hashes the outputs
//      (FNV-1a 32 over output rotations, tail and joint positions of every scene tree, then every
//      cloth's vertices), which must match the WASM engine's hash for the same scene;
//   3. continues the same world: --warmup frames (default 300), then timed batches of B frames
//      (B ~ 2 ms of frames, steady_clock) for at least --seconds (default env BENCH_SECONDS, else
//      1) and at least 20 batches; median and p95 of the per-frame batch times, in microseconds,
//      picked as tests/bench/run.mjs does (sorted[floor(n/2)], sorted[floor(0.95 n)]).
// Prints one line of JSON to stdout:
//   {"engine":"native","name":...,"joints":...,"frames_timed":...,"median_us":...,"p95_us":...,"hash":"xxxxxxxx"}
// Any error (usage, scene file, a non-OK pdl status with pdl_LastError) goes to stderr; exit code 2.
// Everything the frame loop touches is allocated before it: a frame allocates nothing.
#include <stdint.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "pendula/pendula.h"
#include "scene.h"

namespace {

using bench::Scene;

// pdl_Field names, as packages/core/src/abi.ts FIELD_NAMES.
const char* const kFieldNames[] = {
  "", "world", "tree", "joint", "joints", "parent", "offset", "tail", "settlingTime",
  "dampingRatio", "inertia", "mass", "weight", "maxAngle", "targetSpace", "kinematic",
  "integrator", "settling", "tolerance", "maxStep", "dt", "displacement", "rootPosition",
  "rootRotation", "view", "iterations", "aggregate", "sleep", "duration", "wind", "wind.direction",
  "wind.strength", "wind.gustiness", "wind.gustFrequency", "cloth", "columns", "rows", "perSide", "width",
  "height", "blend", "sag", "pin", "position", "rotation", "horizontals",
  "snapshot", "snapshot.magic", "snapshot.version", "snapshot.checksum", "snapshot.trees", "snapshot.treeId",
  "snapshot.jointCount", "snapshot.structure", "snapshot.world", "snapshot.state",
};
const char* const kStatusNames[] = {"OK", "INVALID_ARGUMENT", "OUT_OF_RANGE", "INVALID_STRUCTURE",
                                    "INVALID_HANDLE", "OUT_OF_MEMORY", "UNKNOWN_JOINT"};

[[noreturn]] void FailPdl(const char* call, const char* what, long index) {
  const pdl_ErrorInfo* e = pdl_LastError();
  const int nf = int(sizeof kFieldNames / sizeof *kFieldNames), ns = int(sizeof kStatusNames / sizeof *kStatusNames);
  std::fprintf(stderr, "pendula_bench: %s (%s %ld) failed: %s, field '%s'", call, what, index,
               e->status >= 0 && e->status < ns ? kStatusNames[e->status] : "?",
               e->field >= 0 && e->field < nf ? kFieldNames[e->field] : "?");
  if (e->joint >= 0) std::fprintf(stderr, ", joint %d", e->joint);
  if (e->component >= 0) std::fprintf(stderr, ", component %d", e->component);
  std::fprintf(stderr, ", value %.17g", e->value);
  if (e->status == PDL_ERR_OUT_OF_RANGE) std::fprintf(stderr, ", valid range [%.17g, %.17g]", e->min, e->max);
  std::fputc('\n', stderr);
  std::exit(2);
}

inline void Check(pdl_Status s, const char* call, const char* what, long index) {
  if (s != PDL_OK) FailPdl(call, what, index);
}

// The distance as cloth.poke() computes it in JavaScript (a square root of the sum of squares, in
// this order), so that it picks the same nodes and falloffs, bit for bit.
double PokeDistance(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

struct RunTree {
  pdl_TreeId id;
  int32_t n;
  float *local, *out, *tails, *joints;
};

struct RunCloth {
  pdl_ClothId id;
  std::vector<pdl_TreeId> trees;
  std::vector<const float*> tails;  // of every chain
  int32_t vertex_rows;
  const float* vertices;
  int32_t vertex_floats;
};

// Items of a cycle-frame schedule (events, pokes) bucketed by frame, array order kept.
struct Schedule {
  std::vector<int32_t> start;  // F + 1
  std::vector<int32_t> items;
  template <typename FrameOf>
  void Build(int32_t frames, int32_t count, FrameOf frame_of) {
    start.assign(frames + 1, 0);
    for (int32_t i = 0; i < count; ++i) ++start[frame_of(i) + 1];
    for (int32_t c = 0; c < frames; ++c) start[c + 1] += start[c];
    items.resize(count);
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (int32_t i = 0; i < count; ++i) items[fill[frame_of(i)]++] = i;
  }
};

class Bench {
 public:
  explicit Bench(const Scene& s) : s_(s) {
    world_ = pdl_World_Create(&s.world);
    if (!world_) FailPdl("pdl_World_Create", "world record at line", s.world_line);
    for (size_t t = 0; t < s.trees.size(); ++t) {
      const bench::SceneTree& st = s.trees[t];
      const int32_t n = int32_t(st.joints.size());
      const pdl_TreeId id = pdl_World_AddTree(world_, st.joints.data(), n, st.root_position, nullptr);
      if (!id) FailPdl("pdl_World_AddTree", "tree record at line", st.line);
      Check(pdl_Tree_SetOptions(id, -1, -1), "pdl_Tree_SetOptions", "tree", long(t));  // as world.ts
      trees_.push_back({id, n, pdl_Tree_GetView(id, PDL_VIEW_LOCAL_ROTATIONS), pdl_Tree_GetView(id, PDL_VIEW_OUTPUT_ROTATIONS),
                        pdl_Tree_GetView(id, PDL_VIEW_TAIL_POSITIONS), pdl_Tree_GetView(id, PDL_VIEW_JOINT_POSITIONS)});
      joints_ += n;
    }
    for (const bench::SceneCloth& sc : s.cloths) {
      RunCloth c;
      c.trees.resize(std::max(2, std::min(256, sc.def.columns)));  // as world.ts sizes the id block
      c.id = pdl_World_AddCloth(world_, &sc.def, c.trees.data());
      if (!c.id) FailPdl("pdl_World_AddCloth", "cloth record at line", sc.line);
      c.trees.resize(sc.def.columns);
      for (pdl_TreeId id : c.trees) {
        c.tails.push_back(pdl_Tree_GetView(id, PDL_VIEW_TAIL_POSITIONS));
        joints_ += pdl_Tree_JointCount(id);
      }
      int32_t info[4];
      Check(pdl_Cloth_GetInfo(c.id, info), "pdl_Cloth_GetInfo", "cloth at line", sc.line);
      c.vertex_rows = info[1];
      c.vertices = pdl_Cloth_GetView(c.id, 0);
      c.vertex_floats = 3 * info[0] * info[1];
      cloths_.push_back(std::move(c));
    }
    for (const bench::SceneCollider& sc : s.colliders) {  // after the cloths, as wasm.mjs adds them
      pdl_ColliderDef d = sc.def;
      d.tree = sc.tree >= 0 ? trees_[size_t(sc.tree)].id : 0;
      if (!pdl_World_AddCollider(world_, &d)) FailPdl("pdl_World_AddCollider", "collider record at line", sc.line);
    }
    const int32_t F = s.frames;
    events_.Build(F, int32_t(s.events.size()), [&](int32_t i) { return s.events[i].frame; });
    for (size_t c = 0; c < s.cloths.size(); ++c) {  // every poke as (cloth, index), cloth order first
      for (size_t p = 0; p < s.cloths[c].pokes.size(); ++p) pokes_.push_back({int32_t(c), int32_t(p)});
    }
    poke_schedule_.Build(F, int32_t(pokes_.size()), [&](int32_t i) {
      return s.cloths[pokes_[i].cloth].pokes[pokes_[i].poke].frame;
    });
  }
  ~Bench() { pdl_World_Destroy(world_); }

  int64_t joints() const { return joints_; }

  // One frame of the spec's loop, cycle frame c = f % F.
  void Frame(int64_t f) {
    const int32_t F = s_.frames;
    const int32_t c = int32_t(f % F);
    for (size_t t = 0; t < trees_.size(); ++t) {  // 1. animation and root
      const bench::SceneTree& st = s_.trees[t];
      if (st.clip < 0) continue;
      const bench::Clip& clip = s_.clips[st.clip];
      const int32_t k = (c + st.phase) % F, n = trees_[t].n;
      std::memcpy(trees_[t].local, clip.rotations.data() + size_t(k) * n * 4, sizeof(float) * 4 * n);
      const double* root = clip.root.data() + size_t(k) * 7;
      const double position[3] = {st.root_position[0] + root[0], st.root_position[1] + root[1], st.root_position[2] + root[2]};
      Check(pdl_Tree_SetRootTransform(trees_[t].id, position, root + 3), "pdl_Tree_SetRootTransform", "tree", long(t));
    }
    for (int32_t i = events_.start[c]; i < events_.start[c + 1]; ++i) {  // 2. perturbs
      const int32_t e = events_.items[i];
      const bench::Event& ev = s_.events[e];
      Check(pdl_Tree_Perturb(trees_[ev.tree].id, ev.joint, ev.delta, ev.duration), "pdl_Tree_Perturb", "event", e);
    }
    for (int32_t i = poke_schedule_.start[c]; i < poke_schedule_.start[c + 1]; ++i) {  // 3. pokes
      const PokeRef& p = pokes_[poke_schedule_.items[i]];
      Poke(cloths_[p.cloth], s_.cloths[p.cloth].pokes[p.poke], 0.0);
    }
    Check(pdl_World_Step(world_, s_.dt < s_.max_delta ? s_.dt : s_.max_delta), "pdl_World_Step", "frame", long(f));  // 4. (as world.step clamps)
    for (size_t k = 0; k < cloths_.size(); ++k) Check(pdl_Cloth_Update(cloths_[k].id), "pdl_Cloth_Update", "cloth", long(k));  // 5.
  }

  // FNV-1a 32 over the little-endian float32 bytes of the outputs (the spec's result hash).
  uint32_t Hash() const {
    uint32_t h = 2166136261u;
    auto add = [&h](const float* p, size_t count) {
      const unsigned char* b = reinterpret_cast<const unsigned char*>(p);  // x86-64: little-endian
      for (size_t i = 0; i < count * sizeof(float); ++i) h = (h ^ b[i]) * 16777619u;
    };
    for (const RunTree& t : trees_) {
      add(t.out, size_t(4) * t.n);
      add(t.tails, size_t(3) * t.n);
      add(t.joints, size_t(3) * t.n);
    }
    for (const RunCloth& c : cloths_) add(c.vertices, size_t(c.vertex_floats));
    return h;
  }

 private:
  struct PokeRef { int32_t cloth, poke; };

  // cloth.poke(point, delta, radius, duration) of packages/core/src/cloth.ts, the same arithmetic:
  // a finger's press. Every chain that passes within the reach of point (radius, widened to 3
  // times the depth across the sheet and 10 times the part along it) is pushed at its node nearest
  // the point on the sheet at rest, until that node is pressed delta times (1 - (d / reach)^2)^2
  // deep along delta (nothing when it already is).
  void Poke(const RunCloth& cl, const bench::Poke& p, double duration) {
    const double dx = p.delta[0], dy = p.delta[1], dz = p.delta[2];
    const double depth = PokeDistance(dx, dy, dz);
    if (!(depth > 0)) return;
    const double ux = dx / depth, uy = dy / depth, uz = dz / depth;
    const float* first = pdl_Tree_GetView(cl.trees.front(), PDL_VIEW_JOINT_POSITIONS);
    const float* last = pdl_Tree_GetView(cl.trees.back(), PDL_VIEW_JOINT_POSITIONS);
    double nx = -(double(last[2]) - double(first[2])), nz = double(last[0]) - double(first[0]);
    const double nl = std::sqrt(nx * nx + nz * nz);
    nx /= nl; nz /= nl;
    const double across = std::fabs(dx * nx + dz * nz), along = std::sqrt(std::max(0.0, depth * depth - across * across));
    const double reach = std::max(std::max(p.radius, 3 * across), 10 * along);
    const int32_t rows = cl.vertex_rows - 1;
    for (size_t c = 0; c < cl.trees.size(); ++c) {
      const pdl_TreeId tree = cl.trees[c];
      const float* joints = pdl_Tree_GetView(tree, PDL_VIEW_JOINT_POSITIONS);
      Check(pdl_Tree_UpdateTargets(tree), "pdl_Tree_UpdateTargets", "cloth chain", long(c));
      const float* targets = pdl_Tree_GetView(tree, PDL_VIEW_TARGET_POSITIONS);
      const float* tails = cl.tails[c];
      double rx = joints[0], ry = joints[1], rz = joints[2];  // walking the chain at rest
      int32_t best = -1;
      double best_d = reach, bx = 0, by = 0, bz = 0;
      for (int32_t r = 0; r < rows; ++r) {
        rx += double(targets[3 * r]) - double(joints[3 * r]);
        ry += double(targets[3 * r + 1]) - double(joints[3 * r + 1]);
        rz += double(targets[3 * r + 2]) - double(joints[3 * r + 2]);
        const double d = PokeDistance(rx - p.point[0], ry - p.point[1], rz - p.point[2]);
        if (d < best_d) { best_d = d; best = r; bx = rx; by = ry; bz = rz; }
      }
      if (best < 0) continue;
      const double q = best_d / reach, k = (1 - q * q) * (1 - q * q);
      const double pressed = (tails[3 * best] - bx) * ux + (tails[3 * best + 1] - by) * uy + (tails[3 * best + 2] - bz) * uz;
      const double push = k * depth - pressed;
      if (!(push > 0)) continue;
      const double d3[3] = {ux * push, uy * push, uz * push};
      Check(pdl_Tree_Perturb(tree, best, d3, duration), "pdl_Tree_Perturb", "cloth chain", long(c));
    }
  }

  const Scene& s_;
  pdl_WorldId world_ = 0;
  std::vector<RunTree> trees_;
  std::vector<RunCloth> cloths_;
  std::vector<PokeRef> pokes_;
  Schedule events_, poke_schedule_;
  int64_t joints_ = 0;
};

[[noreturn]] void Usage(const char* message, const char* arg) {
  std::fprintf(stderr, "pendula_bench: %s%s%s\n"
               "usage: pendula_bench <scene.txt> [--seconds S] [--check-frames N] [--warmup N]\n",
               message, arg ? ": " : "", arg ? arg : "");
  std::exit(2);
}

double ParseSeconds(const char* s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end || !(v >= 0) || !std::isfinite(v)) Usage(what, s);
  return v;
}

int64_t ParseCount(const char* s, const char* what) {
  char* end = nullptr;
  const long long v = std::strtoll(s, &end, 10);
  if (end == s || *end || v < 0 || v > (1LL << 40)) Usage(what, s);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const char* path = nullptr;
  const char* env = std::getenv("BENCH_SECONDS");
  double seconds = env && *env ? ParseSeconds(env, "BENCH_SECONDS must be a number of seconds >= 0") : 1.0;
  int64_t check_frames = -1, warmup = 300;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(a, "--seconds") && has_value) seconds = ParseSeconds(argv[++i], "--seconds takes a number >= 0");
    else if (!std::strcmp(a, "--check-frames") && has_value) check_frames = ParseCount(argv[++i], "--check-frames takes an integer >= 0");
    else if (!std::strcmp(a, "--warmup") && has_value) warmup = ParseCount(argv[++i], "--warmup takes an integer >= 0");
    else if (a[0] == '-' && a[1]) Usage("unknown option or missing value", a);
    else if (path) Usage("more than one scene file", a);
    else path = a;
  }
  if (!path) Usage("no scene file given", nullptr);

  const Scene scene = bench::LoadScene(path);
  if (check_frames < 0) check_frames = 2 * int64_t(scene.frames);
  Bench b(scene);

  // The check run from the fresh world, then its hash.
  int64_t f = 0;
  while (f < check_frames) b.Frame(f++);
  const uint32_t hash = b.Hash();

  // Warm-up, which also estimates the frame time for the batch size.
  using Clock = std::chrono::steady_clock;
  auto us = [](Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); };
  const int64_t estimate_frames = std::max<int64_t>(warmup, 1);
  const Clock::time_point w0 = Clock::now();
  for (int64_t i = 0; i < estimate_frames; ++i) b.Frame(f++);
  const double frame_us = std::max(us(Clock::now() - w0) / double(estimate_frames), 1e-3);
  const int64_t batch = std::max<int64_t>(1, std::llround(2000.0 / frame_us));

  // Timed batches; the samples are reserved for twice the expected count (a push_back between
  // batches, outside the timed spans, is the only possible allocation).
  std::vector<double> samples;
  samples.reserve(size_t(std::max(64.0, 2.0 * seconds * 1e6 / (double(batch) * frame_us) + 64)));
  const Clock::time_point start = Clock::now();
  int64_t frames_timed = 0;
  for (Clock::time_point now = start; us(now - start) < seconds * 1e6 || samples.size() < 20;) {
    const Clock::time_point t0 = Clock::now();
    for (int64_t i = 0; i < batch; ++i) b.Frame(f++);
    now = Clock::now();
    samples.push_back(us(now - t0) / double(batch));
    frames_timed += batch;
  }
  std::sort(samples.begin(), samples.end());
  const double median = samples[samples.size() / 2];
  const double p95 = samples[size_t(std::floor(double(samples.size()) * 0.95))];

  std::printf("{\"engine\":\"native\",\"name\":\"%s\",\"joints\":%lld,\"frames_timed\":%lld,"
              "\"median_us\":%.3f,\"p95_us\":%.3f,\"hash\":\"%08x\"}\n",
              scene.name.c_str(), (long long)b.joints(), (long long)frames_timed, median, p95, hash);
  return 0;
}
