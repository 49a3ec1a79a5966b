// Trees of pendulums: the paper's figure 4 situations, exact playback of a branching skeleton,
// aggregation, inertia, teleport, scale and position invariance, sleeping, settle times.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "testing.h"

namespace {

struct P3 { double x, y, z; };
P3 at(const pendula::FloatSpan& s, int i) { return P3{s[3 * i], s[3 * i + 1], s[3 * i + 2]}; }
P3 sub(P3 a, P3 b) { return P3{a.x - b.x, a.y - b.y, a.z - b.z}; }
P3 add(P3 a, P3 b) { return P3{a.x + b.x, a.y + b.y, a.z + b.z}; }
P3 scale(P3 a, double k) { return P3{a.x * k, a.y * k, a.z * k}; }
double dot(P3 a, P3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(P3 a) { return std::sqrt(dot(a, a)); }
P3 unit(P3 a) { return scale(a, 1 / norm(a)); }
double angle(P3 a, P3 b) { return std::acos(std::min(1.0, std::max(-1.0, dot(unit(a), unit(b))))); }

pdl_WorldDef awake_world() {
  pdl_WorldDef d = pdltest::world_def();
  d.sleep = 0;
  return d;
}

// A chain hanging along -Y: joint i's anchor is joint i-1's mass point.
std::vector<pdl_JointDef> chain(int n, double len, double zeta = 0.5, double ts = 0.5) {
  std::vector<pdl_JointDef> j(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    pdl_DefaultJointDef(&j[size_t(i)]);
    j[size_t(i)].parent = i - 1;
    j[size_t(i)].tail[1] = -len;
    if (i > 0) j[size_t(i)].offset[1] = -len;
    j[size_t(i)].params.damping_ratio = zeta;
    j[size_t(i)].params.settling_time = ts;
  }
  return j;
}

double err(const pendula::Tree& t, int i) { return std::hypot(double(t.errors()[2 * i]), double(t.errors()[2 * i + 1])); }

// Figure 4(a): A moves; B's mass is held, its error gains the angle A1->B1 vs A2->B1.
TEST(Trees, FatherPursuit) {
  pendula::World world(awake_world());
  auto j = chain(2, 1.0);
  pendula::Tree t = world.add_tree(j.data(), 2);
  const P3 a1{0, -1, 0}, b1{0, -2, 0};
  t.perturb(0, 0.3, 0, 0);
  world.step(1e-6);
  const P3 a2 = at(t.tail_positions(), 0);
  EXPECT_NEAR(norm(a2), 1.0, 1e-6);
  EXPECT_NEAR(angle(a2, P3{0, -1, 0}), std::atan(0.3), 1e-5);
  EXPECT_NEAR(norm(sub(at(t.joint_positions(), 1), a2)), 0.0, 1e-6);
  EXPECT_NEAR(err(t, 1), angle(sub(b1, a1), sub(b1, a2)), 1e-5);
  // B's bar now points from A2 at B1, where its mass was held (not at B3, the rigidly carried
  // point of the paper's green bar), and keeps its length.
  const P3 b2 = at(t.tail_positions(), 1);
  EXPECT_NEAR(angle(sub(b2, a2), sub(b1, a2)), 0.0, 1e-5);
  EXPECT_NEAR(norm(sub(b2, a2)), 1.0, 1e-6);
}

// Figure 4(b) with a kinematic parent: the anchor is fixed, B turns by angle(A1B1, A1B3).
TEST(Trees, SonPursuitWithKinematicParent) {
  pendula::World world(awake_world());
  auto j = chain(2, 1.0);
  j[0].params.kinematic = 1;
  pendula::Tree t = world.add_tree(j.data(), 2);
  const P3 a1{0, -1, 0}, b1{0, -2, 0}, d{0.4, 0.1, -0.2};
  t.perturb(1, d.x, d.y, d.z);
  world.step(1e-6);
  EXPECT_EQ(err(t, 0), 0.0);
  EXPECT_NEAR(err(t, 1), angle(sub(b1, a1), sub(add(b1, d), a1)), 1e-5);
  EXPECT_NEAR(norm(sub(at(t.joint_positions(), 1), a1)), 0.0, 1e-7);
}

// Figure 4(b) with a free parent: the anchor is pulled by |A1B3| - L_B along A1B3, A turns onto
// it, and B's bar then points from its new anchor to B3.
TEST(Trees, SonPursuitWithFreeParent) {
  pendula::World world(awake_world());
  auto j = chain(2, 1.0);
  pendula::Tree t = world.add_tree(j.data(), 2);
  const P3 a1{0, -1, 0}, b1{0, -2, 0}, d{0.5, 0, 0};
  const P3 b3 = add(b1, d);
  const P3 drag = scale(unit(sub(b3, a1)), norm(sub(b3, a1)) - 1.0);
  t.perturb(1, d.x, d.y, d.z);
  world.step(1e-6);
  const P3 a_bar = at(t.tail_positions(), 0);  // A's mass point = B's new anchor
  EXPECT_NEAR(angle(a_bar, add(a1, drag)), 0.0, 1e-5);
  const P3 b_bar = sub(at(t.tail_positions(), 1), at(t.joint_positions(), 1));
  EXPECT_NEAR(angle(b_bar, sub(b3, a_bar)), 0.0, 1e-5);
  EXPECT_GT(err(t, 0), 0.04);  // the parent really turned (atan(0.0528 / 1.1))
}

// A 20-joint branching skeleton, every joint animated every frame, nothing perturbed: the output
// is the input bit for bit, in both target spaces, sleeping or not.
TEST(Trees, BranchingSkeletonPlaysTheAnimationExactly) {
  for (int space : {PDL_SPACE_WORLD, PDL_SPACE_PARENT}) {
    for (int sleep : {0, 1}) {
      pdl_WorldDef wd = pdltest::world_def();
      wd.sleep = sleep;
      pendula::World world(wd);
      std::vector<pdl_JointDef> j(20);
      for (int i = 0; i < 20; ++i) {
        pdl_DefaultJointDef(&j[size_t(i)]);
        j[size_t(i)].parent = i == 0 ? -1 : (i - 1) / 3;  // up to three children each
        j[size_t(i)].offset[0] = 0.1 * (i % 3) - 0.1;
        j[size_t(i)].offset[1] = 0.2;
        j[size_t(i)].tail[0] = 0.05 * (i % 4);
        j[size_t(i)].tail[1] = 0.2;
        j[size_t(i)].tail[2] = -0.03 * (i % 2);
        j[size_t(i)].params.target_space = space;
      }
      pendula::Tree t = world.add_tree(j.data(), 20);
      std::vector<float> q(80);
      for (int f = 0; f < 1000; ++f) {
        for (int i = 0; i < 20; ++i) {
          const double a = 0.01 * f * (1 + i % 5), s = std::sin(a), c = std::cos(a);
          const double v[4] = {0.2 * s, 0.3 * c * s, 0.1 * s * s, 1.0};
          const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
          for (int k = 0; k < 4; ++k) q[size_t(4 * i + k)] = float(v[k] / n);
        }
        std::memcpy(t.local_rotations().data, q.data(), q.size() * sizeof(float));
        const double pos[3] = {0.003 * f, 0, 0}, rot[4] = {0, std::sin(0.001 * f), 0, std::cos(0.001 * f)};
        t.set_root_transform(pos, rot);
        ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
        ASSERT_EQ(std::memcmp(t.output_rotations().data, q.data(), q.size() * sizeof(float)), 0)
            << "frame " << f << " space " << space << " sleep " << sleep;
      }
    }
  }
}

// Two children pushed alike: 'average' pulls the parent half as far as 'sum'.
TEST(Trees, AggregationModes) {
  auto root_error = [](int aggregate, double m1, double m2, double z1, double z2) {
    pdl_WorldDef wd = awake_world();
    wd.aggregate = aggregate;
    pendula::World world(wd);
    pdl_JointDef j[3];
    for (auto& d : j) pdl_DefaultJointDef(&d);
    j[0].tail[1] = 1;
    j[1].parent = 0; j[1].offset[1] = 1; j[1].tail[0] = 0.5; j[1].tail[1] = 0.5; j[1].params.mass = m1; j[1].params.weight = m1;
    j[2].parent = 0; j[2].offset[1] = 1; j[2].tail[0] = -0.5; j[2].tail[1] = 0.5; j[2].params.mass = m2; j[2].params.weight = m2;
    pendula::Tree t = world.add_tree(j, 3);
    t.perturb(1, 0, 0, z1);
    t.perturb(2, 0, 0, z2);
    world.step(1e-6);
    return std::make_pair(double(t.errors()[0]), double(t.errors()[1]));
  };
  const double sum = std::hypot(root_error(PDL_AGGREGATE_SUM, 1, 1, 0.2, 0.2).first, root_error(PDL_AGGREGATE_SUM, 1, 1, 0.2, 0.2).second);
  const auto avg_e = root_error(PDL_AGGREGATE_AVERAGE, 1, 1, 0.2, 0.2);
  const double avg = std::hypot(avg_e.first, avg_e.second);
  EXPECT_GT(avg, 1e-3);
  EXPECT_NEAR(avg / sum, 0.5, 0.02);
  // Opposite pulls: equal masses cancel; a heavier child wins (its side: sign of the error).
  const auto even = root_error(PDL_AGGREGATE_MASS, 1, 1, 0.2, -0.2);
  EXPECT_LT(std::hypot(even.first, even.second), 1e-6);
  const auto heavy1 = root_error(PDL_AGGREGATE_MASS, 3, 1, 0.2, -0.2);
  const auto heavy2 = root_error(PDL_AGGREGATE_MASS, 1, 3, 0.2, -0.2);
  EXPECT_GT(std::hypot(heavy1.first, heavy1.second), 1e-3);
  EXPECT_NEAR(heavy1.second, -heavy2.second, 1e-6);
  const auto weighted = root_error(PDL_AGGREGATE_WEIGHT, 3, 1, 0.2, -0.2);
  EXPECT_NEAR(weighted.second, heavy1.second, 1e-7);
}

// inertia 1: a chain under a root moving at constant velocity trails behind and settles back;
// inertia 0: the same motion is pure animation, so the output is the input.
TEST(Trees, InertiaTrailsAMovingRoot) {
  for (double inertia : {0.0, 0.5, 1.0}) {
    pendula::World world(awake_world());
    auto j = chain(4, 0.25, 0.4, 0.5);
    for (auto& d : j) d.params.inertia = inertia;
    pendula::Tree t = world.add_tree(j.data(), 4);
    const double rot[4] = {0, 0, 0, 1};
    double peak = 0, lag = 0;
    for (int f = 0; f < 180; ++f) {
      const double pos[3] = {std::min(f, 60) / 60.0, 0, 0};  // 1 m/s for 1 s, then still
      t.set_root_transform(pos, rot);
      world.step(1.0 / 60);
      for (int i = 0; i < 4; ++i) peak = std::max(peak, err(t, i));
      if (f == 30) lag = t.joint_positions()[0] - t.tail_positions()[9];
      if (inertia == 0.0) ASSERT_EQ(err(t, 3), 0.0);
    }
    if (inertia == 0.0) { EXPECT_EQ(peak, 0.0); continue; }
    EXPECT_GT(lag, 0.01) << inertia;  // the leaf is behind the root while moving
    for (int i = 0; i < 4; ++i) EXPECT_LT(err(t, i), 0.05 * peak) << inertia << " joint " << i;
  }
}

// The inertial frame (a VRM spring's `center`): inertia holds the mass points still in it, so a
// frame that moves and turns with the root drags nothing, at any frame rate, while the same motion
// in the world makes the chain trail; another frame's motion is felt relative to it; snapshots
// hold it; bad frames are refused and change nothing.
TEST(Trees, AnInertialFrameCarriesTheHeldMassPoints) {
  for (double hz : {30.0, 60.0, 144.0}) {
    double most[2] = {0, 0};
    for (int framed = 0; framed < 2; ++framed) {
      pendula::World world(awake_world());
      auto j = chain(4, 0.25, 0.4, 0.5);
      for (auto& d : j) d.params.inertia = 1.0;
      pendula::Tree t = world.add_tree(j.data(), 4);
      for (int f = 0; f < int(2 * hz); ++f) {
        const double time = f / hz, a = 0.6 * std::sin(2.0 * time);
        const double pos[3] = {0.3 * std::sin(6.0 * time), 0.1 * std::sin(9.0 * time), 0}, rot[4] = {0, std::sin(a / 2), 0, std::cos(a / 2)};
        ASSERT_EQ(t.set_root_transform(pos, rot), PDL_OK);
        if (framed) ASSERT_EQ(pdl_Tree_SetInertialFrame(t.id(), pos, rot, 0), PDL_OK);
        world.step(1.0 / hz);
        for (int i = 0; i < 4; ++i) most[framed] = std::max(most[framed], err(t, i));
      }
    }
    std::printf("a chain with inertia 1 under a root moving 0.3 m and turning 0.6 rad, %.0f Hz: largest error %.3g rad in the world, %.3g in the root's frame\n",
                hz, most[0], most[1]);
    EXPECT_GT(most[0], 0.3);
    EXPECT_LT(most[1], 1e-4);
  }
  // A frame that moves while the root stays: the chain trails it, as it trails a moving root.
  {
    pendula::World world(awake_world());
    auto j = chain(4, 0.25, 0.4, 0.5);
    for (auto& d : j) d.params.inertia = 1.0;
    pendula::Tree t = world.add_tree(j.data(), 4);
    double most = 0;
    for (int f = 0; f < 60; ++f) {
      const double pos[3] = {-std::min(f, 30) / 60.0, 0, 0}, rot[4] = {0, 0, 0, 1};
      ASSERT_EQ(pdl_Tree_SetInertialFrame(t.id(), pos, rot, 0), PDL_OK);
      world.step(1.0 / 60);
      for (int i = 0; i < 4; ++i) most = std::max(most, err(t, i));
    }
    EXPECT_GT(most, 0.1);
    // Another frame, 5 m away and turned, chosen with teleport: nothing moves.
    for (int k = 0; k < 120; ++k) world.step(1.0 / 60);
    const std::vector<float> before(t.tail_positions().data, t.tail_positions().data + 12);
    const double far[3] = {5, 1, -2}, turned[4] = {0, std::sqrt(0.5), 0, std::sqrt(0.5)};
    ASSERT_EQ(pdl_Tree_SetInertialFrame(t.id(), far, turned, 1), PDL_OK);
    world.step(1.0 / 60);
    double moved = 0;
    for (int c = 0; c < 12; ++c) moved = std::max(moved, std::fabs(double(t.tail_positions()[c] - before[size_t(c)])));
    EXPECT_LT(moved, 1e-4);
    ASSERT_EQ(pdl_Tree_SetInertialFrame(t.id(), far, turned, 0), PDL_OK);  // (the same again: still)
  }
  // Snapshots hold it: a twin restored mid-motion steps on bit for bit.
  {
    pendula::World a(awake_world()), b(awake_world());
    auto j = chain(4, 0.25, 0.4, 0.5);
    for (auto& d : j) d.params.inertia = 1.0;
    pendula::Tree ta = a.add_tree(j.data(), 4), tb = b.add_tree(j.data(), 4);
    auto frame = [](double time, double* pos, double* rot) {
      pos[0] = 0.2 * std::sin(5.0 * time); pos[1] = 0; pos[2] = 0.1 * time;
      rot[0] = 0; rot[1] = std::sin(0.2 * time); rot[2] = 0; rot[3] = std::cos(0.2 * time);
    };
    double pos[3], rot[4];
    for (int f = 0; f < 30; ++f) {
      frame(f / 60.0, pos, rot);
      ASSERT_EQ(pdl_Tree_SetInertialFrame(ta.id(), pos, rot, 0), PDL_OK);
      a.step(1.0 / 60);
    }
    std::vector<unsigned char> snap(size_t(pdl_World_SnapshotSize(a.id())));
    ASSERT_EQ(pdl_World_Snapshot(a.id(), snap.data(), int32_t(snap.size())), PDL_OK);
    ASSERT_EQ(pdl_World_Restore(b.id(), snap.data(), int32_t(snap.size())), PDL_OK);
    for (int f = 30; f < 60; ++f) {
      frame(f / 60.0, pos, rot);
      for (const pendula::Tree* t : {&ta, &tb}) ASSERT_EQ(pdl_Tree_SetInertialFrame(t->id(), pos, rot, 0), PDL_OK);
      a.step(1.0 / 60);
      b.step(1.0 / 60);
      ASSERT_EQ(std::memcmp(ta.output_rotations().data, tb.output_rotations().data, sizeof(float) * 16), 0) << "frame " << f;
    }
    EXPECT_GT(err(ta, 3), 1e-3);
    // Bad frames: refused by name, nothing changes.
    const double nan_pos[3] = {NAN, 0, 0}, zero_rot[4] = {0, 0, 0, 0}, ok_pos[3] = {0, 0, 0}, ok_rot[4] = {0, 0, 0, 1};
    EXPECT_EQ(pdl_Tree_SetInertialFrame(ta.id(), nan_pos, ok_rot, 0), PDL_ERR_INVALID_ARGUMENT);
    EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_POSITION);
    EXPECT_NE(pdl_Tree_SetInertialFrame(ta.id(), ok_pos, zero_rot, 0), PDL_OK);
    EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_ROTATION);
    EXPECT_EQ(pdl_Tree_SetInertialFrame(0, ok_pos, ok_rot, 0), PDL_ERR_INVALID_HANDLE);
    a.step(1.0 / 60);
    b.step(1.0 / 60);
    EXPECT_EQ(std::memcmp(ta.output_rotations().data, tb.output_rotations().data, sizeof(float) * 16), 0);
  }
}

TEST(Trees, TeleportDoesNotReact) {
  pendula::World world(awake_world());
  auto j = chain(4, 0.25);
  for (auto& d : j) d.params.inertia = 1.0;
  pendula::Tree t = world.add_tree(j.data(), 4);
  world.step(1.0 / 60);
  const double pos[3] = {100, 2, -50}, h = std::sqrt(0.5), rot[4] = {0, h, 0, h};
  ASSERT_EQ(t.teleport(pos, rot), PDL_OK);
  for (int k = 0; k < 10; ++k) {
    world.step(1.0 / 60);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(err(t, i), 0.0);
  }
  EXPECT_NEAR(t.joint_positions()[0], 100.0, 1e-4);
  // The same jump as a plain root motion makes it swing.
  const double back[3] = {0, 0, 0}, id[4] = {0, 0, 0, 1};
  t.set_root_transform(back, id);
  world.step(1.0 / 60);
  EXPECT_GT(err(t, 1), 0.01);
}

// A reset ends every reaction at once: mid-swing, with a push still under way and a twist, the
// outputs are the animation at once, bit for bit, and stay so across a cut (a jump of the
// root and of the animation that inertia would otherwise react to); the tree sleeps; a later
// push reacts as on a fresh tree.
TEST(Trees, ResetEndsEveryReaction) {
  pendula::World world;
  auto j = chain(4, 0.25);
  for (auto& d : j) { d.params.inertia = 1.0; d.params.twist_settling_time = 0.3; }
  pendula::Tree t = world.add_tree(j.data(), 4);
  t.perturb(3, 0.2, 0, 0.1, 0.5);
  ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 2, 0.4, 0.5), PDL_OK);
  for (int k = 0; k < 10; ++k) world.step(1.0 / 60);
  ASSERT_GT(err(t, 3), 0.01);
  ASSERT_EQ(pdl_Tree_Reset(t.id()), PDL_OK);
  const pendula::FloatSpan out = t.output_rotations(), in = t.local_rotations();
  for (int i = 0; i < 16; ++i) ASSERT_EQ(out[i], in[i]) << i;
  for (int i = 0; i < 4; ++i) ASSERT_EQ(err(t, i), 0.0);
  // The cut: the root jumps 3 m and turns, the animation turns joint 1 by 0.6 rad.
  const double pos[3] = {3, 0, 0}, h = std::sqrt(0.5), rot[4] = {0, h, 0, h};
  t.set_root_transform(pos, rot);
  t.local_rotations()[4 + 2] = float(std::sin(0.3));
  t.local_rotations()[4 + 3] = float(std::cos(0.3));
  for (int k = 0; k < 60; ++k) {
    world.step(1.0 / 60);
    for (int i = 0; i < 16; ++i) ASSERT_EQ(out[i], in[i]) << "step " << k << ", component " << i;
  }
  EXPECT_TRUE(t.sleeping());
  EXPECT_EQ(t.settle_time(), 0.0);
  // Pushed again, it moves as a new tree there pushed the same way does.
  pendula::Tree fresh = world.add_tree(j.data(), 4);
  fresh.set_root_transform(pos, rot);
  for (int i = 0; i < 16; ++i) fresh.local_rotations()[i] = in[i];
  world.step(1.0 / 60);
  t.perturb(3, 0.1, 0, 0);
  fresh.perturb(3, 0.1, 0, 0);
  for (int k = 0; k < 20; ++k) world.step(1.0 / 60);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(err(t, i), err(fresh, i), 1e-6) << i;
  EXPECT_EQ(pdl_Tree_Reset(0), PDL_ERR_INVALID_HANDLE);
}

// Scale by 4 (exact in float): identical errors. At 1 km from the origin: identical errors.
TEST(Trees, ScaleAndPositionInvariance) {
  auto run = [](double s, const double* root, std::vector<float>* errors, std::vector<float>* tails) {
    pendula::World world(awake_world());
    auto j = chain(5, 0.3 * s, 0.3);
    pendula::Tree t = world.add_tree(j.data(), 5, root);
    t.perturb(4, 0.2 * s, 0, 0.1 * s);
    t.perturb(1, -0.05 * s, 0, 0);
    for (int k = 0; k < 100; ++k) {
      world.step(1.0 / 60);
      errors->insert(errors->end(), t.errors().data, t.errors().data + 10);
      tails->insert(tails->end(), t.tail_positions().data, t.tail_positions().data + 15);
    }
  };
  std::vector<float> e1, t1, e4, t4, e3, t3, ef, tf;
  const double origin[3] = {0, 0, 0}, far[3] = {1000, 0, -1000};
  run(1, origin, &e1, &t1);
  run(4, origin, &e4, &t4);
  run(3, origin, &e3, &t3);
  run(1, far, &ef, &tf);
  EXPECT_EQ(e1, e4);
  EXPECT_EQ(e1, ef);
  for (size_t k = 0; k < e1.size(); ++k) ASSERT_NEAR(e3[k], e1[k], 1e-5) << k;
  for (size_t k = 0; k < t1.size(); ++k) {
    ASSERT_NEAR(t4[k], 4 * t1[k], 1e-6) << k;
    ASSERT_NEAR(t3[k], 3 * t1[k], 3e-5) << k;
    ASSERT_NEAR(tf[k], t1[k] + far[k % 3], 1e-3) << k;
  }
  EXPECT_GT(*std::max_element(e1.begin(), e1.end()), 0.1f);
}

// A kinematic joint is a fixed anchor: pulls stop there.
TEST(Trees, KinematicJointAbsorbsPulls) {
  pendula::World world(awake_world());
  auto j = chain(5, 0.3);
  j[2].params.kinematic = 1;
  pendula::Tree t = world.add_tree(j.data(), 5);
  t.perturb(4, 0.3, 0, 0);
  for (int k = 0; k < 60; ++k) {
    world.step(1.0 / 60);
    for (int i = 0; i <= 2; ++i) ASSERT_EQ(err(t, i), 0.0) << "joint " << i;
  }
  EXPECT_GT(err(t, 3) + err(t, 4), 0.0);
}

// A settled tree sleeps: no integration, the output is the animation; a push wakes it.
TEST(Trees, SleepingCostsNothing) {
  pendula::World world;
  auto j = chain(6, 0.3, 0.7);
  pendula::Tree t = world.add_tree(j.data(), 6);
  t.perturb(5, 0.2, 0, 0);
  int32_t stats[4];
  int frames = 0;
  while (!t.sleeping() && frames < 600) { world.step(1.0 / 60); ++frames; }
  ASSERT_TRUE(t.sleeping());
  EXPECT_LT(frames, 240);  // within a few settling times
  world.step(1.0 / 60);
  world.stats(stats);
  EXPECT_EQ(stats[0], 0);
  EXPECT_EQ(stats[2], 1);
  EXPECT_EQ(t.settle_time(), 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(t.output_rotations()[4 * i + 3], 1.f);
  t.perturb(2, 0.1, 0, 0);
  world.step(1.0 / 60);
  world.stats(stats);
  EXPECT_EQ(stats[1], 1);
  EXPECT_GT(stats[0], 0);
}

// settleTime: from the closed form, right after a push it is the settling time left.
TEST(Trees, SettleTimePredictsTheMeasuredSettling) {
  for (double zeta : {0.3, 1.0, 1.5}) {
    pendula::World world(awake_world());
    pdl_JointDef j = pdltest::pendulum(0.5, zeta);
    pendula::Tree t = world.add_tree(&j, 1);
    t.perturb(0, 0.1, 0, 0);
    // A push is pending: the forecast counts from the push (the next step), not infinity.
    EXPECT_NEAR(t.settle_time(), 0.5, 0.01) << zeta;
    const double h = 1.0 / 600;
    world.step(h);
    const double predicted = t.settle_time();
    EXPECT_NEAR(predicted, 0.5 - h, 0.01) << zeta;
    double settled_at = -1;
    for (int k = 1; k < 1200; ++k) {
      world.step(h);
      const double s = t.settle_time(0);
      if (s == 0.0 && settled_at < 0) settled_at = (k + 1) * h;
      if (settled_at >= 0) ASSERT_EQ(s, 0.0) << "settled, then not, at " << (k + 1) * h;
    }
    EXPECT_NEAR(settled_at, 0.5, 0.01) << zeta;
  }
}

TEST(Trees, IterationsBringThePushCloser) {
  double prev = 1e9;
  for (int iterations : {1, 2, 4}) {
    pendula::World world(awake_world());
    auto j = chain(5, 0.3);
    pendula::Tree t = world.add_tree(j.data(), 5);
    ASSERT_EQ(pdl_Tree_SetOptions(t.id(), iterations, -1), PDL_OK);
    const P3 aim = add(at(t.tail_positions(), 4), P3{0.4, 0.1, 0});
    t.perturb(4, 0.4, 0.1, 0);
    world.step(1e-6);
    const double miss = norm(sub(at(t.tail_positions(), 4), aim));
    EXPECT_LT(miss, prev) << iterations;
    prev = miss;
  }
  EXPECT_EQ(pdl_Tree_SetOptions(0, 1, 0), PDL_ERR_INVALID_HANDLE);
}

}  // namespace

// Posing (creation, teleport, a sleeping tree following its animation) puts every mass point on
// its bar, with or without inertia: inertia only holds masses while stepping. (A regression: the
// pose once took the inertia memory, still zero at creation, for the mass points.)
TEST(Trees, PoseIgnoresTheInertiaMemory) {
  pendula::World world(awake_world());
  auto j = chain(3, 0.5);
  for (auto& d : j) d.params.inertia = 1.0;
  const double root[3] = {1, 2, 3};
  pendula::Tree t = world.add_tree(j.data(), 3, root);
  for (int k = 0; k < 3; ++k) {
    const P3 tip = at(t.tail_positions(), k);
    EXPECT_NEAR(tip.x, 1.0, 1e-6);
    EXPECT_NEAR(tip.y, 2.0 - 0.5 * (k + 1), 1e-6);
    EXPECT_NEAR(tip.z, 3.0, 1e-6);
  }
  const double moved[3] = {-4, 0, 7}, identity[4] = {0, 0, 0, 1};
  EXPECT_EQ(t.teleport(moved, identity), PDL_OK);
  world.step(1.0 / 60);  // teleported: nothing reacts
  for (int k = 0; k < 3; ++k) {
    const P3 tip = at(t.tail_positions(), k);
    EXPECT_NEAR(tip.x, -4.0, 1e-6);
    EXPECT_NEAR(tip.y, -0.5 * (k + 1), 1e-6);
    EXPECT_NEAR(tip.z, 7.0, 1e-6);
    EXPECT_EQ(err(t, k), 0.0);
  }
}

// A step far below a nanosecond (subnormal as a float) takes father pursuit as a jump: its
// drift would divide by h (0 * inf = NaN once 1 / h overflows; the fuzzer found it).
TEST(Trees, SubnanosecondStepsStayFinite) {
  pendula::World world(awake_world());
  auto j = chain(3, 0.5);
  for (auto& d : j) d.params.inertia = 0.5;  // a moving root holds the masses: father pursuit
  pendula::Tree t = world.add_tree(j.data(), 3);
  t.perturb(0, 0.2, 0, 0.1);
  world.step(1.0 / 60);
  const double identity[4] = {0, 0, 0, 1};
  double x = 0;
  for (double dt : {1e-40, 1e-30, 1e-12, 1e-9}) {
    const double root[3] = {x += 0.01, 0, 0};
    ASSERT_EQ(t.set_root_transform(root, identity), PDL_OK);
    ASSERT_EQ(world.step(dt), PDL_OK);
    for (auto span : {t.errors(), t.rates(), t.output_rotations(), t.tail_positions()})
      for (int32_t k = 0; k < span.size; ++k) ASSERT_TRUE(std::isfinite(span[k])) << dt << " " << k;
  }
  EXPECT_GT(err(t, 1), 0.01);  // still swinging
}
