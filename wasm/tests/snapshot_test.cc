// Snapshot and restore: stepping after a restore is bit-identical to stepping the original, into
// the same world or another one built the same way; every bad buffer fails, names its problem and
// leaves the world as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core.h"  // (pdl::snapshot_checksum)
#include "scenes.h"
#include "testing.h"

namespace {

constexpr size_t kHeader = 152;  // bytes of a snapshot's header (snapshot.cc)

const pdl_ErrorInfo& err() { return *pdl_LastError(); }
pdl_ErrorInfo g_saved;  // the failure a helper checked, before its later calls cleared it
const pdl_ErrorInfo& saved() { return g_saved; }

std::vector<pdl_JointDef> skeleton() { return pdltest::skeleton(true); }

// A mixed world: the skeleton (animated every frame), a rope with inertia under a moving anchor,
// a small cloth; pushes at fixed frames, optionally wind.
struct Scene {
  pdl_WorldId world = 0;
  pdl_TreeId body = 0, rope = 0;
  pdl_ClothId cloth = 0;
  std::vector<pdl_TreeId> chains;

  // rope_joints and bend: other structures, for the tests of refusals.
  explicit Scene(const pdl_WorldDef& def, bool windy, int rope_joints = 8, double bend = 0.0) {
    world = pdl_World_Create(&def);
    std::vector<pdl_JointDef> s = skeleton();
    s[20].offset[0] += bend;
    const double at[3] = {0, 1, 0};
    body = pdl_World_AddTree(world, s.data(), int32_t(s.size()), at, nullptr);
    std::vector<pdl_JointDef> r(static_cast<size_t>(rope_joints));
    for (int i = 0; i < rope_joints; ++i) {
      pdl_DefaultJointDef(&r[i]);
      r[i].parent = i - 1;
      r[i].offset[1] = i ? -0.15 : 0.0;
      r[i].tail[1] = -0.15;
      r[i].params.settling_time = 0.6 + 0.05 * i;
      r[i].params.damping_ratio = 0.3;
      r[i].params.inertia = 1.0;
    }
    const double anchor[3] = {2, 2, 0};
    rope = pdl_World_AddTree(world, r.data(), rope_joints, anchor, nullptr);
    pdl_Tree_SetOptions(rope, 3, PDL_AGGREGATE_AVERAGE);
    pdl_ClothDef cd;
    pdl_DefaultClothDef(&cd);
    cd.columns = 5;
    cd.rows = 6;
    cd.per_side = 1;
    cd.position[0] = -2;
    chains.resize(5);
    cloth = pdl_World_AddCloth(world, &cd, chains.data());
    if (windy) {
      const pdl_WindDef wind = {{1, 0, 0.4}, 2.0, 0.6, 0.7};
      pdl_World_SetWind(world, &wind, 7);
    }
  }
  ~Scene() { pdl_World_Destroy(world); }

  // Frame f's inputs: the skeleton's sway, the rope's anchor, pushes every 31 frames.
  void drive(int f) const {
    float* q = pdl_Tree_GetView(body, PDL_VIEW_LOCAL_ROTATIONS);
    const int32_t n = pdl_Tree_JointCount(body), nr = pdl_Tree_JointCount(rope);
    for (int32_t j = 0; j < n; ++j) {
      const double a = 0.15 * std::sin(0.07 * f + 0.3 * j);
      const double ax[3] = {std::sin(0.5 * j), std::cos(0.5 * j), 0.3};
      const double len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
      for (int c = 0; c < 3; ++c) q[4 * j + c] = float(ax[c] / len * std::sin(a / 2));
      q[4 * j + 3] = float(std::cos(a / 2));
    }
    const double anchor[3] = {2 + 0.3 * std::sin(0.05 * f), 2, 0}, id[4] = {0, 0, 0, 1};
    pdl_Tree_SetRootTransform(rope, anchor, id);
    if (f % 31 == 5) {  // frames 5, 36, 67, 98 (pushes still under way at the snapshot, 100), 129...
      const double push[3] = {0.05 * std::cos(f), 0.02, 0.04 * std::sin(f)};
      pdl_Tree_Perturb(body, (f * 7) % n, push, (f % 2) ? 0.0 : 0.25);
      pdl_Tree_Perturb(rope, f % nr, push, 0.1);
      pdl_Tree_Perturb(chains[f % 5], f % 6, push, 0.05);
      pdl_Tree_PerturbTwist(body, (f * 5) % n, 0.3, (f % 2) ? 0.1 : 0.0);  // and a twist
    }
  }

  // FNV-1a of every output of every tree and of the cloth's vertices.
  void hash(uint32_t& h) const {
    std::vector<pdl_TreeId> all = {body, rope};
    all.insert(all.end(), chains.begin(), chains.end());
    const int per[] = {4, 4, 3, 3, 2, 2, 3, 2, 3, 3};
    static_assert(sizeof(per) / sizeof(per[0]) == PDL_VIEW_COUNT_, "a size for every view");
    for (pdl_TreeId t : all) {
      const int32_t n = pdl_Tree_JointCount(t);
      for (int v = 0; v < PDL_VIEW_COUNT_; ++v) add(h, pdl_Tree_GetView(t, v), per[v] * n);
    }
    int32_t info[4];
    pdl_Cloth_GetInfo(cloth, info);
    add(h, pdl_Cloth_GetView(cloth, 0), 3 * info[0] * info[1]);
  }
  static void add(uint32_t& h, const float* p, int32_t n) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(p);
    for (int32_t i = 0; i < 4 * n; ++i) { h ^= b[i]; h *= 16777619u; }
  }

  uint32_t run(int from, int frames, double dt) const {
    uint32_t h = 2166136261u;
    for (int f = from; f < from + frames; ++f) {
      drive(f);
      EXPECT_EQ(pdl_World_Step(world, dt), PDL_OK);
      EXPECT_EQ(pdl_Cloth_Update(cloth), PDL_OK);
      hash(h);
    }
    return h;
  }

  std::vector<unsigned char> snapshot() const {
    const int32_t n = pdl_World_SnapshotSize(world);
    EXPECT_GT(n, 0);
    std::vector<unsigned char> b(size_t(n > 0 ? n : 0));
    EXPECT_EQ(pdl_World_Snapshot(world, b.data(), n), PDL_OK);
    return b;
  }
};

struct Case { int integrator; bool windy; double dt; };

class SnapshotReplay : public ::testing::TestWithParam<Case> {};

TEST_P(SnapshotReplay, RestoredWorldsStepBitForBit) {
  const Case c = GetParam();
  const pdl_WorldDef def = pdltest::world_def(c.integrator);
  Scene a(def, c.windy);
  a.run(0, 100, c.dt);
  a.drive(100);  // mid-frame: new animation and root in, not stepped yet (frame 100 pushes nothing)
  const std::vector<unsigned char> snap = a.snapshot();
  const uint32_t expected = a.run(100, 200, c.dt);
  // Into the same world.
  ASSERT_EQ(pdl_World_Restore(a.world, snap.data(), int32_t(snap.size())), PDL_OK);
  EXPECT_EQ(a.snapshot(), snap);  // restored state, re-snapshotted, is the same bytes
  EXPECT_EQ(a.run(100, 200, c.dt), expected);
  // Into a fresh world built the same way (other ids), which stepped differently meanwhile.
  Scene b(def, c.windy);
  b.run(0, 13, 1.0 / 30);
  ASSERT_EQ(pdl_World_Restore(b.world, snap.data(), int32_t(snap.size())), PDL_OK) << err().field;
  EXPECT_EQ(b.run(100, 200, c.dt), expected);
  // Into a world whose trees all sleep: the outputs come from the snapshot too.
  Scene s(def, false);
  for (int k = 0; k < 3; ++k) s.run(0, 1, 1.0 / 30);
  ASSERT_EQ(pdl_World_Restore(s.world, snap.data(), int32_t(snap.size())), PDL_OK);
  EXPECT_EQ(s.run(100, 200, c.dt), expected);
}

INSTANTIATE_TEST_SUITE_P(Cases, SnapshotReplay,
                         ::testing::Values(Case{PDL_INTEGRATOR_EXACT, false, 1.0 / 60}, Case{PDL_INTEGRATOR_EXACT, true, 1.0 / 24},
                                           Case{PDL_INTEGRATOR_VERLET, false, 1.0 / 60}, Case{PDL_INTEGRATOR_VERLET, true, 1.0 / 45}));

TEST(Snapshot, SleepingTreesKeepTheirPoseAcrossRestore) {
  // A tree that sleeps while its animation does not move does no work: a restore must bring
  // back its outputs as well, or the next step would leave the restored world's outputs.
  pendula::World w1, w2;
  const pdl_JointDef j = pdltest::pendulum(0.3, 0.7);
  pendula::Tree t1 = w1.add_tree(&j, 1), t2 = w2.add_tree(&j, 1);
  t1.perturb(0, 0.1, 0, 0);
  for (int k = 0; k < 5; ++k) w1.step(1.0 / 60);
  std::vector<unsigned char> snap(size_t(pdl_World_SnapshotSize(w1.id())));
  ASSERT_EQ(pdl_World_Snapshot(w1.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  while (!t1.sleeping()) w1.step(1.0 / 60);
  ASSERT_EQ(pdl_World_Snapshot(w1.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  ASSERT_EQ(pdl_World_Restore(w2.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  EXPECT_TRUE(t2.sleeping());
  w1.step(1.0 / 60);
  w2.step(1.0 / 60);
  for (auto [a, b] : {std::pair{t1.tail_positions(), t2.tail_positions()}, {t1.output_rotations(), t2.output_rotations()}})
    EXPECT_EQ(std::memcmp(a.data, b.data, sizeof(float) * size_t(a.size)), 0);
  // And a changed parameter re-expressed after a restore acts as on the original.
  pdl_JointParams p = t1.params(0);
  p.target_space = PDL_SPACE_PARENT;
  p.kinematic = 1;
  EXPECT_EQ(t1.set_params(0, p), PDL_OK);
  EXPECT_EQ(t2.set_params(0, p), PDL_OK);
  w1.step(1.0 / 60);
  w2.step(1.0 / 60);
  EXPECT_EQ(std::memcmp(t1.errors().data, t2.errors().data, 8), 0);
}

TEST(Snapshot, ReexpressionAfterRestoreMatches) {
  // Switching a swinging joint to 'parent' space re-expresses its error from the last step's
  // frames: a restored world must hold them too.
  const pdl_WorldDef def = pdltest::world_def();
  pendula::World w1(def), w2(def);
  const std::vector<pdl_JointDef> s = skeleton();
  pendula::Tree t1 = w1.add_tree(s.data(), 54), t2 = w2.add_tree(s.data(), 54);
  for (int k = 0; k < 20; ++k) {
    float* q = pdl_Tree_GetView(t1.id(), PDL_VIEW_LOCAL_ROTATIONS);
    for (int j = 0; j < 54; ++j) { q[4 * j] = float(0.1 * std::sin(0.2 * k + j)); q[4 * j + 3] = 1.f; }
    if (k % 5 == 0) t1.perturb(10 + k, 0.05, 0.01, -0.03);
    w1.step(1.0 / 60);
  }
  std::vector<unsigned char> snap(size_t(pdl_World_SnapshotSize(w1.id())));
  ASSERT_EQ(pdl_World_Snapshot(w1.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  ASSERT_EQ(pdl_World_Restore(w2.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  for (int j : {4, 5, 20, 30}) {
    pdl_JointParams p = t1.params(j);
    p.target_space = PDL_SPACE_PARENT;
    ASSERT_EQ(t1.set_params(j, p), PDL_OK);
    ASSERT_EQ(t2.set_params(j, p), PDL_OK);
  }
  EXPECT_EQ(std::memcmp(t1.errors().data, t2.errors().data, sizeof(float) * 2 * 54), 0);
  w1.step(1.0 / 60);
  w2.step(1.0 / 60);
  EXPECT_EQ(std::memcmp(t1.output_rotations().data, t2.output_rotations().data, sizeof(float) * 4 * 54), 0);
  EXPECT_GT(std::fabs(t1.errors()[2 * 30]) + std::fabs(t1.errors()[2 * 20]), 0.f);
}

TEST(Snapshot, ParametersComeBackWithTheirGains) {
  // The target's parameters changed since (another settling time, another w0): the snapshot's
  // come back, and the step is the original's.
  pendula::World w1, w2;
  const pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  pendula::Tree t1 = w1.add_tree(&j, 1), t2 = w2.add_tree(&j, 1);
  t1.perturb(0, 0.1, 0, 0);
  w1.step(1.0 / 60);
  pdl_JointParams p = t2.params(0);
  p.settling_time = 2.0;
  p.inertia = 0.5;
  ASSERT_EQ(t2.set_params(0, p), PDL_OK);
  w2.step(1.0 / 60);
  std::vector<unsigned char> snap(size_t(pdl_World_SnapshotSize(w1.id())));
  ASSERT_EQ(pdl_World_Snapshot(w1.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  ASSERT_EQ(pdl_World_Restore(w2.id(), snap.data(), int32_t(snap.size())), PDL_OK);
  EXPECT_EQ(t2.params(0).settling_time, 0.5);
  EXPECT_EQ(t2.params(0).inertia, 0.0);
  for (int k = 0; k < 30; ++k) { w1.step(1.0 / 60); w2.step(1.0 / 60); }
  EXPECT_EQ(std::memcmp(t1.errors().data, t2.errors().data, 8), 0);
  EXPECT_EQ(std::memcmp(t1.rates().data, t2.rates().data, 8), 0);
  EXPECT_EQ(t1.settle_time(), t2.settle_time());
}

TEST(Snapshot, SizesAndHeader) {
  pendula::World w;
  EXPECT_EQ(pdl_World_SnapshotSize(w.id()), kHeader);  // an empty world: the header
  const std::vector<pdl_JointDef> s = skeleton();
  ASSERT_EQ(s.size(), 54u);
  pendula::Tree t = w.add_tree(s.data(), 54);
  EXPECT_EQ(pdl_World_SnapshotSize(w.id()), kHeader + 16 + 192 + 54 * 428);
  pendula::World wc;
  pdl_ClothDef d;
  pdl_DefaultClothDef(&d);
  ASSERT_NE(pdl_World_AddCloth(wc.id(), &d, nullptr), 0u);
  EXPECT_EQ(pdl_World_SnapshotSize(wc.id()), kHeader + 16 * (16 + 192) + 1520 * 428);  // the default cloth
  std::vector<unsigned char> b(size_t(pdl_World_SnapshotSize(w.id())));
  ASSERT_EQ(pdl_World_Snapshot(w.id(), b.data(), int32_t(b.size())), PDL_OK);
  EXPECT_EQ(std::memcmp(b.data(), "PDLS", 4), 0);
  uint32_t version, total;
  std::memcpy(&version, b.data() + 4, 4);
  std::memcpy(&total, b.data() + 8, 4);
  EXPECT_EQ(version, uint32_t(PDL_ABI_VERSION));
  EXPECT_EQ(total, b.size());
  // Too small an output buffer, a null one, a stale world.
  EXPECT_EQ(pdl_World_Snapshot(w.id(), b.data(), int32_t(b.size()) - 1), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().field, PDL_FIELD_SNAPSHOT);
  EXPECT_EQ(err().min, double(b.size()));
  EXPECT_EQ(pdl_World_Snapshot(w.id(), nullptr, 1 << 20), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_World_SnapshotSize(0), -1);
  EXPECT_EQ(pdl_World_Restore(0, b.data(), int32_t(b.size())), PDL_ERR_INVALID_HANDLE);
  // A larger buffer is refused: its trailing bytes are not the snapshot's (issue 16).
  const size_t exact = b.size();
  b.resize(b.size() + 64, 0xab);
  EXPECT_EQ(pdl_World_Restore(w.id(), b.data(), int32_t(b.size())), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().field, PDL_FIELD_SNAPSHOT);
  EXPECT_EQ(err().value, double(exact + 64));
  EXPECT_EQ(err().min, double(exact));
  EXPECT_EQ(pdl_World_Restore(w.id(), b.data(), int32_t(exact)), PDL_OK);
}

// Writes the checksum a buffer of these bytes would have (to forge buffers whose checksum matches).
uint64_t forge_checksum(std::vector<unsigned char>& b) {
  const uint64_t x = pdl::snapshot_checksum(b.data(), b.size());
  std::memcpy(b.data() + 16, &x, 8);
  return x;
}

TEST(Snapshot, BadBuffersFailAndChangeNothing) {
  const pdl_WorldDef def = pdltest::world_def();
  Scene a(def, true);
  a.run(0, 50, 1.0 / 60);
  const std::vector<unsigned char> good = a.snapshot();
  a.run(50, 10, 1.0 / 60);
  const std::vector<unsigned char> now = a.snapshot();
  const int32_t base = pdl_HeapInUse();
  auto rejects = [&](std::vector<unsigned char> b, pdl_Field field, int32_t bytes = -1) {
    const pdl_Status s = pdl_World_Restore(a.world, b.data(), bytes >= 0 ? bytes : int32_t(b.size()));
    EXPECT_EQ(s, PDL_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(err().status, PDL_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(err().field, field);
    g_saved = err();
    EXPECT_EQ(a.snapshot(), now) << "field " << field;  // unchanged
    EXPECT_EQ(pdl_HeapInUse(), base);
  };
  // Truncated: anywhere, down to nothing.
  for (int32_t cut : {int32_t(good.size()) - 1, int32_t(good.size()) / 2, 200, 135, 12, 0}) {
    rejects(good, PDL_FIELD_SNAPSHOT, cut);
    EXPECT_EQ(saved().value, cut);
  }
  EXPECT_EQ(saved().min, kHeader);
  rejects(good, PDL_FIELD_SNAPSHOT, int32_t(good.size()) - 4);
  EXPECT_EQ(saved().min, double(good.size()));
  EXPECT_EQ(pdl_World_Restore(a.world, nullptr, 100), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().field, PDL_FIELD_SNAPSHOT);
  // Not a snapshot; another version.
  std::vector<unsigned char> b = good;
  b[0] = 'X';
  rejects(b, PDL_FIELD_SNAPSHOT_MAGIC);
  b = good;
  b[4] = uint8_t(PDL_ABI_VERSION - 1);
  rejects(b, PDL_FIELD_SNAPSHOT_VERSION);
  EXPECT_EQ(saved().value, PDL_ABI_VERSION - 1);
  EXPECT_EQ(saved().min, PDL_ABI_VERSION);
  // A damaged byte anywhere after the header's first 16: the checksum.
  for (size_t at : {size_t(12), size_t(17), size_t(30), size_t(140), good.size() / 2, good.size() - 1}) {
    b = good;
    b[at] ^= 0x10;
    rejects(b, PDL_FIELD_SNAPSHOT_CHECKSUM);
  }
  // A damaged size: not the buffer's, larger or smaller.
  for (int32_t delta : {4, -4}) {
    b = good;
    const uint32_t total = uint32_t(int32_t(good.size()) + delta);
    std::memcpy(b.data() + 8, &total, 4);
    rejects(b, PDL_FIELD_SNAPSHOT);
  }
  // Forged with a matching checksum: values no step produces.
  b = good;
  const size_t params = kHeader + 16 * 7 + 192;  // the first tree's first joint's params
  const double nan = NAN;
  std::memcpy(b.data() + params + 8, &nan, 8);  // damping ratio
  forge_checksum(b);
  rejects(b, PDL_FIELD_SNAPSHOT_STATE);
  EXPECT_EQ(saved().component, 0);
  EXPECT_EQ(saved().joint, 0);
  b = good;
  double w0;
  std::memcpy(&w0, b.data() + params + 54 * 184, 8);  // the first joint's w0, after the 54 params (184 bytes each)
  w0 *= 1.5;
  std::memcpy(b.data() + params + 54 * 184, &w0, 8);
  forge_checksum(b);
  rejects(b, PDL_FIELD_SNAPSHOT_STATE);
  EXPECT_EQ(saved().joint, 0);
  b = good;
  const int32_t iterations = 99;
  std::memcpy(b.data() + kHeader + 16 * 7 + 80, &iterations, 4);
  forge_checksum(b);
  rejects(b, PDL_FIELD_SNAPSHOT_STATE);
  b = good;
  const int32_t trees = 60000;
  std::memcpy(b.data() + 28, &trees, 4);
  forge_checksum(b);
  rejects(b, PDL_FIELD_SNAPSHOT_STATE);
  // Forged with a matching checksum, values out of the API's ranges (issue 16): each refused and the
  // world left as it was. (A wind of [3e38, 3e38, 3e38] or [1e6, 0, 0] was accepted, and the next
  // step was NaN in every tree.)
  auto forged = [&](size_t at, const void* value, size_t size, const char* what) {
    std::vector<unsigned char> f = good;
    std::memcpy(f.data() + at, value, size);
    forge_checksum(f);
    SCOPED_TRACE(what);
    rejects(f, PDL_FIELD_SNAPSHOT_STATE);
  };
  const float huge_wind[3] = {3e38f, 3e38f, 3e38f}, long_wind[3] = {1e6f, 0.f, 0.f}, half_wind[3] = {0.5f, 0.f, 0.f},
              no_wind[3] = {0.f, 0.f, 0.f};
  forged(88, huge_wind, 12, "wind direction [3e38, 3e38, 3e38]");
  forged(88, long_wind, 12, "wind direction [1e6, 0, 0]");
  forged(88, half_wind, 12, "wind direction of length 0.5");
  forged(88, no_wind, 12, "a wind strength with no direction");
  const double no_time = -1.0;
  forged(80, &no_time, 8, "time -1 s");
  const int32_t minus = -1, many = 8;
  forged(128, &minus, 4, "stats: -1 joints integrated");
  forged(132, &many, 4, "stats: 8 trees awake of 7");
  const int32_t past_bound[2] = {65, 65}, fewer = 0;
  forged(140, past_bound, 8, "stats: 65 substeps taken under a bound of 64");
  forged(144, &fewer, 4, "stats: fewer substeps asked for than taken");
  forged(148, &minus, 4, "stats: -1 joints in contact");
  const uint32_t one = 1;
  {  // the header's collider count: another one is another structure
    std::vector<unsigned char> f = good;
    std::memcpy(f.data() + 12, &one, 4);
    forge_checksum(f);
    rejects(f, PDL_FIELD_SNAPSHOT_COLLIDERS);
    EXPECT_EQ(saved().value, 1);
    EXPECT_EQ(saved().min, 0);
  }
  const size_t tree0 = kHeader + 16 * 7;  // the first tree's scalars
  const float minus_share = -1.f, long_share = 2.f, nan_share = std::nanf("");
  forged(tree0 + 108, &minus_share, 4, "the first tree's last spread-push substep, -1 s");
  forged(tree0 + 108, &long_share, 4, "the first tree's last spread-push substep, 2 s (over any maxStep)");
  forged(tree0 + 108, &nan_share, 4, "the first tree's last spread-push substep, NaN");
  const double far = 2e6;
  forged(tree0, &far, 8, "a root 2e6 m away");
  forged(tree0 + 24, &far, 8, "a previous root 2e6 m away");
  const size_t joints = 54;  // the first tree's (Scene(def, true): the skeleton first)
  const size_t floats = tree0 + 192 + joints * (184 + 8);
  const float push = 2e6f;
  forged(floats + 4 * joints * (2 + 2 + 2 + 2), &push, 4, "a push under way of 2e6 m");
  // The good one still restores.
  EXPECT_EQ(pdl_World_Restore(a.world, good.data(), int32_t(good.size())), PDL_OK);
}

TEST(Snapshot, OtherStructuresAreRefused) {
  const pdl_WorldDef def = pdltest::world_def();
  Scene a(def, false);
  a.run(0, 20, 1.0 / 60);
  const std::vector<unsigned char> snap = a.snapshot();
  auto refused = [&](pdl_WorldId w, pdl_Field field) {
    std::vector<unsigned char> before(size_t(pdl_World_SnapshotSize(w)));
    pdl_World_Snapshot(w, before.data(), int32_t(before.size()));
    EXPECT_EQ(pdl_World_Restore(w, snap.data(), int32_t(snap.size())), PDL_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(err().field, field);
    g_saved = err();
    std::vector<unsigned char> after(before.size());
    pdl_World_Snapshot(w, after.data(), int32_t(after.size()));
    EXPECT_EQ(after, before);
  };
  // One tree more.
  {
    Scene b(def, false);
    const pdl_JointDef j = pdltest::pendulum(0.5, 0.5);
    pdl_World_AddTree(b.world, &j, 1, nullptr, nullptr);
    refused(b.world, PDL_FIELD_SNAPSHOT_TREES);
    EXPECT_EQ(saved().value, 7);
    EXPECT_EQ(saved().min, 8);
  }
  // The same trees but another world setting.
  {
    pdl_WorldDef other = def;
    other.tolerance = 0.02;
    Scene b(other, false);
    refused(b.world, PDL_FIELD_SNAPSHOT_WORLD);
  }
  // A tree of another joint count, and one with the same count but other joints.
  {
    Scene b(def, false, 7);
    refused(b.world, PDL_FIELD_SNAPSHOT_JOINT_COUNT);
    EXPECT_EQ(saved().component, 1);
    EXPECT_EQ(saved().value, 8);
    EXPECT_EQ(saved().min, 7);
  }
  {
    Scene b(def, false, 8, 0.01);
    refused(b.world, PDL_FIELD_SNAPSHOT_STRUCTURE);
    EXPECT_EQ(saved().component, 0);
  }
  // The world it was taken of, after a tree was destroyed and an identical one added in its
  // place: another tree, refused by id; another world of that structure takes the same bytes.
  {
    pendula::World w;
    const pdl_JointDef j = pdltest::pendulum(0.5, 0.5);
    pdl_TreeId t = pdl_World_AddTree(w.id(), &j, 1, nullptr, nullptr);
    std::vector<unsigned char> own(size_t(pdl_World_SnapshotSize(w.id())));
    pdl_World_Snapshot(w.id(), own.data(), int32_t(own.size()));
    pdl_Tree_Destroy(t);
    const pdl_TreeId t2 = pdl_World_AddTree(w.id(), &j, 1, nullptr, nullptr);
    EXPECT_EQ(pdl_World_Restore(w.id(), own.data(), int32_t(own.size())), PDL_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(err().field, PDL_FIELD_SNAPSHOT_TREE_ID);
    EXPECT_EQ(err().component, 0);
    EXPECT_EQ(err().value, t);
    EXPECT_EQ(err().min, t2);
    // Into another world with that structure the same bytes restore (matched by order).
    pendula::World other;
    pdl_World_AddTree(other.id(), &j, 1, nullptr, nullptr);
    EXPECT_EQ(pdl_World_Restore(other.id(), own.data(), int32_t(own.size())), PDL_OK);
  }
}

TEST(Snapshot, NoLeaks) {
  { Scene warm(pdltest::world_def(), true); }  // the id tables may grow once
  const int32_t base = pdl_HeapInUse();
  {
    Scene a(pdltest::world_def(), true);
    a.run(0, 30, 1.0 / 60);
    const std::vector<unsigned char> snap = a.snapshot();
    for (int k = 0; k < 10; ++k) ASSERT_EQ(pdl_World_Restore(a.world, snap.data(), int32_t(snap.size())), PDL_OK);
  }
  EXPECT_EQ(pdl_HeapInUse(), base);
}

// Every 4-byte word of a mixed world's snapshot (the skeleton, an inertial rope under a moving
// anchor, a cloth, wind, pushes under way) set to each of five values, the checksum recomputed (as
// a forger would): each buffer is refused, or accepted and then stepped 5 frames with every output
// finite and every error within its maxAngle. Unsealed, a changed word is always refused (the
// checksum). The counts are printed (the README's Reliability section gives one run's).
TEST(Snapshot, EveryWordMutatedIsRefusedOrStaysFinite) {
  pdl_WorldDef def = pdltest::world_def();
  Scene a(def, true);
  a.run(0, 100, 1.0 / 60);
  const std::vector<unsigned char> good = a.snapshot();
  std::vector<pdl_TreeId> all = {a.body, a.rope};
  all.insert(all.end(), a.chains.begin(), a.chains.end());
  const uint32_t kValues[] = {0u, 0xffffffffu, 0x7149f2cau /* 1e30f */, 0xbf800000u /* -1.f */, 0u /* a bit flip */};
  int refused = 0, accepted = 0, unsealed_accepted = 0;
  std::vector<unsigned char> b;
  for (size_t at = 24; at + 4 <= good.size(); at += 4) {  // (bytes [16, 24) are the checksum itself)
    for (size_t v = 0; v < sizeof kValues / sizeof kValues[0]; ++v) {
      b = good;
      uint32_t w;
      std::memcpy(&w, b.data() + at, 4);
      const uint32_t x = v == 4 ? w ^ (1u << (at / 4 % 32)) : kValues[v];
      if (x == w) continue;  // not a mutation
      std::memcpy(b.data() + at, &x, 4);
      if (v == 4 && pdl_World_Restore(a.world, b.data(), int32_t(b.size())) == PDL_OK) ++unsealed_accepted;
      forge_checksum(b);
      if (pdl_World_Restore(a.world, b.data(), int32_t(b.size())) != PDL_OK) { ++refused; continue; }
      ++accepted;
      for (int f = 100; f < 105; ++f) {
        a.drive(f);
        ASSERT_EQ(pdl_World_Step(a.world, 1.0 / 60), PDL_OK);
      }
      for (pdl_TreeId t : all) {
        const int32_t n = pdl_Tree_JointCount(t);
        const float* views[] = {pdl_Tree_GetView(t, PDL_VIEW_OUTPUT_ROTATIONS), pdl_Tree_GetView(t, PDL_VIEW_TAIL_POSITIONS),
                                pdl_Tree_GetView(t, PDL_VIEW_JOINT_POSITIONS), pdl_Tree_GetView(t, PDL_VIEW_ERRORS),
                                pdl_Tree_GetView(t, PDL_VIEW_RATES)};
        const int per[] = {4, 3, 3, 2, 2};
        for (int k = 0; k < 5; ++k)
          for (int32_t i = 0; i < per[k] * n; ++i)
            ASSERT_TRUE(std::isfinite(views[k][i])) << "word at byte " << at << " set to " << x << ": view " << k << ", value " << i;
        for (int32_t j = 0; j < n; ++j) {
          pdl_JointParams p;
          ASSERT_EQ(pdl_Tree_GetJointParams(t, j, &p), PDL_OK);
          const float* e = views[3] + 2 * j;
          ASSERT_LE(std::hypot(double(e[0]), double(e[1])), p.max_angle + 1e-4) << "word at byte " << at << " set to " << x;
        }
      }
    }
  }
  EXPECT_EQ(unsealed_accepted, 0);
  EXPECT_GT(refused, 0);
  EXPECT_GT(accepted, 0);
  std::printf("snapshot of %zu bytes: %d resealed mutations, %d refused, %d accepted and stepped finite; "
              "every unsealed bit flip refused\n", good.size(), refused + accepted, refused, accepted);
}

}  // namespace
