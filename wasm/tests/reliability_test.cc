// Reliability, second pass (issue 16): each test here failed on the main it was filed against.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core.h"
#include "scenes.h"
#include "testing.h"

namespace {

// Every output view of the tree is finite; returns the count of non-finite values.
int non_finite(const pendula::Tree& t, int n) {
  int bad = 0;
  for (int v : {PDL_VIEW_OUTPUT_ROTATIONS, PDL_VIEW_TAIL_POSITIONS, PDL_VIEW_JOINT_POSITIONS, PDL_VIEW_ERRORS, PDL_VIEW_RATES}) {
    const int per = v == PDL_VIEW_OUTPUT_ROTATIONS ? 4 : v == PDL_VIEW_ERRORS || v == PDL_VIEW_RATES ? 2 : 3;
    const float* x = pdl_Tree_GetView(t.id(), v);
    for (int i = 0; i < per * n; ++i) bad += std::isfinite(x[i]) ? 0 : 1;
  }
  return bad;
}

// 1. Verlet at the edges of the accepted parameters: a joint so stiff that the explicit scheme
// would need more than kMaxVerletSubsteps substeps in a step is integrated exactly, never to NaN.
// (Filed: 29 of 120 frames NaN for the first case; the former cap of 1e6 substeps diverged.)
TEST(Reliability, VerletStaysFiniteAtItsEdges) {
  struct Case { std::string name; double ts, zeta, max_step, dt; int frames; };
  const Case cases[] = {
      {"joint 2: Ts 0.02 s, zeta 1000, 60 Hz", 0.02, 1000, 1.0 / 30, 1.0 / 60, 120},
      {"joint 2: Ts 5 ms, zeta 300, 60 Hz", 0.005, 300, 1.0 / 30, 1.0 / 60, 120},
      {"joint 2: Ts 1 ms, zeta 1e-3, maxStep 1 s, 1 s steps", 1e-3, 1e-3, 1.0, 1.0, 20},
      {"joint 2: Ts 1 ms, zeta 1e-3, maxStep 0.8 s, 0.8 s steps", 1e-3, 1e-3, 0.8, 0.8, 20},
  };
  for (const Case& c : cases) {
    pdl_WorldDef wd = pdltest::world_def(PDL_INTEGRATOR_VERLET);
    wd.max_step = c.max_step;
    pendula::World w(wd);
    // (The others settle over several frames: in one long frame they would be back at its end, now
    // that the joints that turn fast take fine steps within it.)
    auto joints = pdltest::rope(4, 0.1, 0.5, std::max(0.5, 5 * c.dt));
    joints[2].params.settling_time = c.ts;
    joints[2].params.damping_ratio = c.zeta;
    pendula::Tree t = w.add_tree(joints.data(), 4);
    ASSERT_TRUE(t) << c.name;
    ASSERT_EQ(t.perturb(3, 0.2, 0, 0, 0.5), PDL_OK) << c.name;
    int bad_frames = 0;
    double largest = 0;
    for (int f = 0; f < c.frames; ++f) {
      w.step(c.dt);
      if (non_finite(t, 4)) ++bad_frames;
      for (int j = 0; j < 4; ++j) largest = std::max(largest, pdltest::swing_angle(t, j));
    }
    std::printf("[ verlet   ] %s: %d non-finite frames of %d, largest swing %.3f rad\n", c.name.c_str(), bad_frames,
                c.frames, largest);
    EXPECT_EQ(bad_frames, 0) << c.name;
    EXPECT_GT(largest, 0.01) << c.name << ": the push moved nothing, the check is vacuous";
  }
  // Ordinary joints keep the paper's scheme: a few substeps, not the fallback.
  EXPECT_EQ(pdl::verlet_substeps(100.0, 0.5, 1.0 / 30), 7);
  EXPECT_EQ(pdl::verlet_substeps(1e6, 1000.0, 1.0 / 60), 0);  // past kMaxVerletSubsteps: exactly
}

// 2. NaN is never "settled": not by the sleep test (which snapped the tree to rest, hiding it), not
// by settleTime() / isSettled() (0, settled, for a NaN tree). A NaN state cannot come from an accepted input any more,
// so it is planted in the core's storage.
TEST(Reliability, NaNIsNeverSettled) {
  for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
    pdl_WorldDef wd = pdltest::world_def();
    wd.coupling = coupling;
    pendula::World w(wd);
    auto joints = pdltest::rope(3, 0.1, 0.5, 0.5);
    pendula::Tree t = w.add_tree(joints.data(), 3);
    ASSERT_TRUE(t);
    w.step(1.0 / 60);
    pdl::Tree* core = pdl::get_tree(t.id());
    ASSERT_NE(core, nullptr);
    core->err[2] = std::numeric_limits<float>::quiet_NaN();  // joint 1's error
    core->awake = 1;
    EXPECT_EQ(t.settle_time(), std::numeric_limits<double>::infinity()) << "coupling " << coupling;
    EXPECT_EQ(t.settle_time(1), std::numeric_limits<double>::infinity()) << "coupling " << coupling;
    w.step(1.0 / 60);  // every other joint at rest: the sleep test used to pass NaN as "below"
    EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 0) << "coupling " << coupling << ": a NaN tree went to sleep";
  }
}

}  // namespace

namespace {

// 9. The id tables hold 65,535 live entries (a 16-bit index): the next creation fails with its own
// status, naming the limit, instead of OUT_OF_MEMORY; a freed slot makes room again.
TEST(Reliability, IdTablesReportTheirLimit) {
  std::vector<pdl_WorldId> worlds;
  for (;;) {
    const pdl_WorldId w = pdl_World_Create(nullptr);
    if (!w) break;
    worlds.push_back(w);
    ASSERT_LE(worlds.size(), 70000u);
  }
  EXPECT_EQ(pdl_LastError()->status, PDL_ERR_LIMIT_REACHED);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_WORLD);
  EXPECT_EQ(pdl_LastError()->value, 65535);
  EXPECT_EQ(worlds.size(), 65535u);  // (no other test's world is alive: each destroys its own)
  ASSERT_EQ(pdl_World_Destroy(worlds.back()), PDL_OK);
  worlds.back() = pdl_World_Create(nullptr);
  EXPECT_NE(worlds.back(), 0u) << "a freed slot makes room again";
  for (pdl_WorldId w : worlds) pdl_World_Destroy(w);

  const pdl_WorldId w = pdl_World_Create(nullptr);
  const pdl_JointDef j = pdltest::pendulum(0.5, 0.5);
  int trees = 0;
  while (pdl_World_AddTree(w, &j, 1, nullptr, nullptr)) ASSERT_LE(++trees, 70000);
  EXPECT_EQ(pdl_LastError()->status, PDL_ERR_LIMIT_REACHED);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_TREE);
  EXPECT_EQ(trees, 65535);
  pdl_World_Destroy(w);
}

}  // namespace

namespace {

// The wind at any world time (a restored snapshot may hold a huge one): finite, within its bounds,
// and the same as before for ordinary times. (The fuzzer found int64_t(floor(t f)) undefined past
// 2^63 through a resealed snapshot; the corpus keeps that input.)
TEST(Reliability, WindIsDefinedAtAnyTime) {
  pdl::Wind w{{1.f, 0.f, 0.f}, 2.0, 0.5, 100.0, 7u};
  for (double t : {0.0, 1.5, 1e6, 1e12, 1.9e23, 1e25, 1e300, -1e25}) {
    const pdl::V3 a = pdl::wind_at(w, t);
    EXPECT_TRUE(std::isfinite(a.x)) << "t = " << t;
    EXPECT_LE(std::abs(a.x), 2.0 * 1.5 + 1e-6) << "t = " << t;
    EXPECT_GE(a.x, 2.0 * 0.5 - 1e-6) << "t = " << t;  // strength (1 + gustiness n), n in [-1, 1]
  }
}

// 14. A bound on the substeps of one step, so that a small max_step cannot make a step block for
// minutes (filed: a 100,000-joint chain with max_step 1e-4 took 28 s for one step of 0.01 s).
// Past the bound the step takes max_substeps longer substeps: the same trajectory as a world whose
// max_step is that substep, bit for bit, and the stats say how many substeps max_step asked for.
TEST(Reliability, SubstepsPerStepAreBounded) {
  pdl_WorldDef d = pdltest::world_def();
  EXPECT_EQ(d.max_substeps, 64);
  d.max_step = 1e-4;
  const std::vector<pdl_JointDef> joints = pdltest::rope(10, 0.1, 0.3, 0.5);
  pendula::World bounded(d);
  pdl_WorldDef fine = d;
  fine.max_step = 0.01 / 64;
  fine.max_substeps = 10000;
  pendula::World same(fine);
  pendula::Tree a = bounded.add_tree(joints.data(), 10), b = same.add_tree(joints.data(), 10);
  ASSERT_EQ(a.perturb(9, 0.05, 0.0, 0.0), PDL_OK);
  ASSERT_EQ(b.perturb(9, 0.05, 0.0, 0.0), PDL_OK);
  int32_t stats[5];
  for (int frame = 0; frame < 30; ++frame) {
    ASSERT_EQ(pdl_World_Step(bounded.id(), 0.01), PDL_OK);
    ASSERT_EQ(pdl_World_Step(same.id(), 0.01), PDL_OK);
    ASSERT_EQ(pdl_World_GetStats(bounded.id(), stats), PDL_OK);
    EXPECT_EQ(stats[3], 64);   // taken
    EXPECT_EQ(stats[4], 100);  // asked for by max_step
    EXPECT_LE(stats[0], 64 * 10);
    const pendula::FloatSpan x = a.tail_positions(), y = b.tail_positions();
    for (size_t i = 0; i < x.size; ++i) ASSERT_EQ(x.data[i], y.data[i]) << "frame " << frame << ", value " << i;
  }
  ASSERT_EQ(pdl_World_GetStats(same.id(), stats), PDL_OK);
  EXPECT_EQ(stats[3], 64);
  EXPECT_EQ(stats[4], 64);  // not bounded
  // The default max_step never reaches the default bound: dt <= 1 s is at most 30 substeps.
  pendula::World plain;
  pendula::Tree c = plain.add_tree(joints.data(), 10);
  ASSERT_EQ(pdl_World_Step(plain.id(), 1.0), PDL_OK);
  ASSERT_EQ(pdl_World_GetStats(plain.id(), stats), PDL_OK);
  EXPECT_EQ(stats[3], 30);
  EXPECT_EQ(stats[4], 30);
  // Out of [1, 10000], and a reserved word that is not 0: refused, naming the field and value.
  for (int32_t bad : {0, -1, 10001}) {
    pdl_WorldDef e = pdltest::world_def();
    e.max_substeps = bad;
    EXPECT_EQ(pdl_World_Create(&e), 0u);
    EXPECT_EQ(pdl_LastError()->status, PDL_ERR_OUT_OF_RANGE);
    EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_MAX_SUBSTEPS);
    EXPECT_EQ(pdl_LastError()->value, bad);
    EXPECT_EQ(pdl_LastError()->max, 10000);
  }
  pdl_WorldDef e = pdltest::world_def();
  e.whole_substeps = 3;
  EXPECT_EQ(pdl_World_Create(&e), 0u);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_FINE_STEPS);
  EXPECT_EQ(pdl_LastError()->value, 3);
}

// A restored driven part far beyond any swing (its checksum recomputed, as the fuzzer's resealed
// snapshots do; the fuzzer's was 3,067 rad) once put the drag's start at 50 rad, where the swing polynomials do not hold:
// the bar came out 1e16 m long and the next step was NaN. The drag now starts no farther than
// maxAngle, as the error itself. (Found by the fuzzer on a cloth's horizontals; corpus seed
// restore-huge-driven-part.)
TEST(Reliability, AHugeRestoredDrivenPartStaysFinite) {
  pendula::World world;
  const std::vector<pdl_JointDef> joints = pdltest::rope(3, 0.25, 0.45, 0.6);
  pendula::Tree t = world.add_tree(joints.data(), 3);
  ASSERT_EQ(t.perturb(1, 0.1, 0.0, 0.0), PDL_OK);
  double pos[3] = {0, 0, 0};
  const double rot[4] = {0, 0, 0, 1};
  for (int k = 0; k < 5; ++k) {
    pos[0] = 0.01 * k;
    ASSERT_EQ(pdl_Tree_SetRootTransform(t.id(), pos, rot), PDL_OK);
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  }
  std::vector<unsigned char> b(size_t(pdl_World_SnapshotSize(world.id())));
  ASSERT_EQ(pdl_World_Snapshot(world.id(), b.data(), int32_t(b.size())), PDL_OK);
  // The tree's floats follow its 192 bytes of scalars, 3 params (184) and 3 w0 (8): err (2n),
  // rate (2n), then drv (2n). Joint 2's second component:
  const size_t n = 3, floats = 152 + 16 + 192 + n * 192;
  const float huge = 8600.f;  // puts the drag's start at 50 rad, as in the fuzzer's input
  std::memcpy(b.data() + floats + 4 * (4 * n + 2 * 2 + 1), &huge, 4);
  const uint64_t sum = pdl::snapshot_checksum(b.data(), b.size());
  std::memcpy(b.data() + 16, &sum, 8);
  ASSERT_EQ(pdl_World_Restore(world.id(), b.data(), int32_t(b.size())), PDL_OK);
  for (int k = 5; k < 60; ++k) {
    pos[0] = 0.01 * k;
    ASSERT_EQ(pdl_Tree_SetRootTransform(t.id(), pos, rot), PDL_OK);
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 155), PDL_OK);
    ASSERT_EQ(non_finite(t, 3), 0) << "step " << k;
  }
}

// 13. The stale-view guard: with pdl_SetDebug(1) a destroyed tree's arrays are poisoned with NaN
// and held back, so a pointer kept past pdl_Tree_Destroy never reaches the next tree, and a write
// through it is counted once by pdl_StaleWrites. Off, the held blocks are released.
TEST(Reliability, StaleViewGuard) {
  {  // the id tables grow once and are kept
    pendula::World warm;
    const pdl_JointDef one = pdltest::pendulum(0.5, 0.5);
    warm.add_tree(&one, 1);
  }
  const int32_t heap = pdl_HeapInUse();
  pdl_SetDebug(1);
  {
    pendula::World world;
    const std::vector<pdl_JointDef> joints = pdltest::rope(6, 0.1, 0.4, 0.5);
    pendula::Tree old = world.add_tree(joints.data(), 6);
    float* stale = pdl_Tree_GetView(old.id(), PDL_VIEW_LOCAL_ROTATIONS);
    old.reset();
    for (int k = 0; k < 24; ++k) EXPECT_TRUE(std::isnan(stale[k])) << k;
    pendula::Tree fresh = world.add_tree(joints.data(), 6);
    for (int v : {PDL_VIEW_LOCAL_ROTATIONS, PDL_VIEW_OUTPUT_ROTATIONS, PDL_VIEW_TAIL_POSITIONS, PDL_VIEW_ERRORS}) {
      const float* x = pdl_Tree_GetView(fresh.id(), pdl_View(v));
      EXPECT_TRUE(x + 24 <= stale || x >= stale + 24) << "view " << v << " reuses the destroyed tree's memory";
    }
    EXPECT_EQ(pdl_StaleWrites(), 0);
    stale[3] = 1.f;
    stale[7] = 1.f;  // the same block: one report
    EXPECT_EQ(pdl_StaleWrites(), 1);
    EXPECT_EQ(pdl_StaleWrites(), 0);  // reported once
    EXPECT_EQ(non_finite(fresh, 6), 0);
  }
  pdl_SetDebug(0);
  EXPECT_EQ(pdl_StaleWrites(), 0);
  EXPECT_EQ(pdl_HeapInUse(), heap);
}

// 4. Pushes under way add up, saturating at 1e6 m per component: a valid push is never refused
// for what earlier pushes left (it was, and cloth.poke and PendulumRig.hit, which push in a loop,
// could then fail part-way). Two pushes of 9e5 m are one of 1e6 m, bit for bit.
TEST(Reliability, PendingPushesSaturate) {
  const std::vector<pdl_JointDef> joints = pdltest::rope(3, 0.5, 0.5, 0.5);
  pendula::World a, b;
  pendula::Tree ta = a.add_tree(joints.data(), 3), tb = b.add_tree(joints.data(), 3);
  ASSERT_EQ(ta.perturb(2, 9e5, -1.0, 0.0), PDL_OK);
  ASSERT_EQ(ta.perturb(2, 9e5, -1.0, 0.0), PDL_OK);  // was OUT_OF_RANGE (a pending sum of 1.8e6 m)
  ASSERT_EQ(tb.perturb(2, 1e6, -2.0, 0.0), PDL_OK);
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(pdl_World_Step(a.id(), 1.0 / 60), PDL_OK);
    ASSERT_EQ(pdl_World_Step(b.id(), 1.0 / 60), PDL_OK);
    const pendula::FloatSpan x = ta.tail_positions(), y = tb.tail_positions();
    for (int32_t i = 0; i < x.size; ++i) ASSERT_EQ(x[i], y[i]) << "step " << k << ", value " << i;
    EXPECT_EQ(non_finite(ta, 3), 0);
  }
  EXPECT_EQ(ta.perturb(2, 2e6, 0.0, 0.0), PDL_ERR_OUT_OF_RANGE);  // a single push past the bound: refused
}

}  // namespace
