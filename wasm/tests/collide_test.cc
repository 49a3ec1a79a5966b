// Colliders (issue 13, point 1): joints kept out of spheres, capsules and planes and inside the
// inside shapes, measured at every output frame against the geometry computed here; contacts that
// come to rest without jitter; no tunnelling through a fast capsule; riding colliders; the API's
// refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core.h"
#include "scenes.h"
#include "testing.h"

namespace {

struct Vec { double x, y, z; };
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec operator*(Vec a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double norm(Vec a) { return std::sqrt(dot(a, a)); }

// Distance between segments p0-p1 and q0-q1 (sampled finely: exact enough for a test's check).
double segment_distance(Vec p0, Vec p1, Vec q0, Vec q1) {
  double best = 1e30;
  for (int i = 0; i <= 200; ++i) {
    const Vec p = p0 + (p1 - p0) * (i / 200.0);
    const Vec d = q1 - q0;
    const double dd = dot(d, d);
    const double t = dd > 0 ? std::fmin(1.0, std::fmax(0.0, dot(p - q0, d) / dd)) : 0.0;
    best = std::fmin(best, norm(p - (q0 + d * t)));
  }
  return best;
}

Vec at(const float* v, int i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }

// A rope hanging from the origin along -Y: n joints of len, collision radius r.
std::vector<pdl_JointDef> rope(int n, double len, double r, double zeta = 0.5, double ts = 0.5) {
  std::vector<pdl_JointDef> j = pdltest::rope(n, len, zeta, ts);
  for (auto& d : j) d.params.collision_radius = r;
  return j;
}

pdl_ColliderDef sphere(double x, double y, double z, double radius) {
  pdl_ColliderDef d;
  pdl_DefaultColliderDef(&d);
  d.position[0] = x; d.position[1] = y; d.position[2] = z;
  d.radius = radius;
  return d;
}

// The deepest penetration of the tree's mass points (spheres of r) and bars (capsules of r) into
// a sphere (c, R), m (0 or less: clear).
double sphere_penetration(const pendula::Tree& t, int n, Vec c, double R, double r) {
  double worst = -1e30;
  const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
  const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
  for (int i = 0; i < n; ++i) {
    const double d = segment_distance(at(anchors, i), at(tails, i), c, c);
    worst = std::fmax(worst, R + r - d);
  }
  return worst;
}

// The largest change of any output rotation component between two frames.
double output_change(const std::vector<float>& a, const float* b, int n) {
  double m = 0;
  for (int i = 0; i < 4 * n; ++i) m = std::fmax(m, std::fabs(double(a[size_t(i)]) - double(b[i])));
  return m;
}

TEST(Collide, ARopeAgainstASphereRestsOnItsSurfaceWithoutJitter) {
  pendula::World world;
  const int n = 10;
  const double r = 0.01, R = 0.15;
  const std::vector<pdl_JointDef> joints = rope(n, 0.1, r);
  pendula::Tree t = world.add_tree(joints.data(), n);
  // A sphere through the rope's rest line, a little to its side: the rope must drape over it.
  const pdl_ColliderDef d = sphere(0.06, -0.55, 0.0, R);
  ASSERT_NE(pdl_World_AddCollider(world.id(), &d), 0u);
  double worst = -1;
  std::vector<float> last(4 * n);
  double jitter = 0;
  int32_t stats[6];
  for (int f = 0; f < 600; ++f) {
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
    const double pen = sphere_penetration(t, n, {0.06, -0.55, 0.0}, R, r);
    if (f > 0) worst = std::fmax(worst, pen);
    const float* out = pdl_Tree_GetView(t.id(), PDL_VIEW_OUTPUT_ROTATIONS);
    if (f >= 540) jitter = std::fmax(jitter, output_change(last, out, n));
    for (int i = 0; i < 4 * n; ++i) last[size_t(i)] = out[i];
  }
  ASSERT_EQ(pdl_World_GetStats(world.id(), stats), PDL_OK);
  std::printf("rope on a sphere: deepest penetration %.3g mm after the first frame, last-second jitter %.3g, %d joints in contact\n",
              worst * 1e3, jitter, stats[5]);
  EXPECT_LE(worst, 1e-3);
  EXPECT_LT(jitter, 1e-4);
  EXPECT_GT(stats[5], 0);  // resting on it
  // The rope was pushed aside: its lowest mass point is off the vertical.
  const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
  EXPECT_LT(tails[3 * (n - 1)], -0.05f);
  // The contacts view: a push out of the sphere on the joints that touch it, zero on the others.
  const float* contact = pdl_Tree_GetView(t.id(), PDL_VIEW_CONTACTS);
  int touching = 0;
  for (int i = 0; i < n; ++i) {
    const Vec push = at(contact, i), out = at(tails, i) - Vec{0.06, -0.55, 0.0};
    if (norm(push) == 0) continue;
    ++touching;
    EXPECT_GT(dot(push, out), 0.5 * norm(push) * norm(out)) << "joint " << i;  // outward
  }
  std::printf("the contacts view: %d joints pushed out (the stats: %d)\n", touching, stats[5]);
  EXPECT_GE(touching, stats[5]);
  EXPECT_GT(touching, 0);
  // At rest on the sphere, held off its targets: settled (measured from that rest, not from them).
  EXPECT_EQ(pdl_Tree_SettleTime(t.id(), -1), 0.0);
}

// settleTime() of a tree that colliders hold off its targets forecasts when it settles where they
// hold it: a rope lying on a sphere, hit, within two frames of the settle measured from the frames
// (the last time any joint is farther than 5% of the peak error from where it comes to rest).
TEST(Collide, SettleTimeMeasuresFromWhereTheCollidersHoldIt) {
  for (double zeta : {0.3, 1.0}) {
    pendula::World world;
    const int n = 10;
    const std::vector<pdl_JointDef> joints = rope(n, 0.1, 0.01, zeta);
    pendula::Tree t = world.add_tree(joints.data(), n);
    const pdl_ColliderDef d = sphere(0.06, -0.55, 0.0, 0.15);
    ASSERT_NE(pdl_World_AddCollider(world.id(), &d), 0u);
    double peak = 0;
    auto largest = [&] {
      for (int i = 0; i < n; ++i) peak = std::fmax(peak, std::hypot(double(t.errors()[2 * i]), double(t.errors()[2 * i + 1])));
    };
    for (int f = 0; f < 300; ++f) { world.step(1.0 / 60); largest(); }
    ASSERT_EQ(t.perturb(6, -0.08, 0.0, 0.06), PDL_OK);  // along the sphere and across
    const double forecast = pdl_Tree_SettleTime(t.id(), -1);
    std::vector<std::vector<float>> frames;
    for (int f = 0; f < 600; ++f) {
      world.step(1.0 / 60);
      largest();
      frames.emplace_back(t.errors().data, t.errors().data + 2 * n);
    }
    const std::vector<float>& rest = frames.back();
    double last = 0;
    for (size_t f = 0; f < frames.size(); ++f) {
      double far = 0;
      for (int i = 0; i < n; ++i)
        far = std::fmax(far, std::hypot(double(frames[f][2 * i] - rest[2 * i]), double(frames[f][2 * i + 1] - rest[2 * i + 1])));
      if (far > 0.05 * peak) last = double(f + 1) / 60;
    }
    std::printf("zeta %.1f, a rope on a sphere hit: settleTime() %.4f s, settled (from its rest) at %.4f s\n", zeta, forecast, last);
    EXPECT_GT(last, 0.1);
    EXPECT_NEAR(forecast, last, 2.0 / 60);
    EXPECT_EQ(pdl_Tree_SettleTime(t.id(), -1), 0.0);
  }
}

TEST(Collide, ACapsuleSweepingThroughARopeAt6MetresASecondDoesNotTunnel) {
  for (double hz : {30.0, 60.0}) {
    pendula::World world;
    const int n = 10;
    const double r = 0.005, R = 0.05, half = 0.3;
    const std::vector<pdl_JointDef> joints = rope(n, 0.1, r, 0.4, 0.6);
    pendula::Tree t = world.add_tree(joints.data(), n);
    pdl_ColliderDef d;
    pdl_DefaultColliderDef(&d);
    d.shape = PDL_SHAPE_CAPSULE;
    d.radius = R;
    d.half_length = half;
    const double s = std::sqrt(0.5);
    d.rotation[0] = s; d.rotation[3] = s;  // local Y onto world Z: an arm across the rope
    d.position[0] = -1.0; d.position[1] = -0.5;
    const pdl_ColliderId arm = pdl_World_AddCollider(world.id(), &d);
    ASSERT_NE(arm, 0u);
    double worst = -1, pushed = 0;
    const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
    const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
    int32_t stats[6] = {0};
    int max_substeps_seen = 0;
    for (int f = 0; f < int(hz); ++f) {  // 1 s: the arm crosses from x = -1 to 5 m
      double pos[3] = {-1.0 + 6.0 * (f + 1) / hz, -0.5, 0.0};
      ASSERT_EQ(pdl_Collider_SetTransform(arm, pos, d.rotation), PDL_OK);
      ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / hz), PDL_OK);
      ASSERT_EQ(pdl_World_GetStats(world.id(), stats), PDL_OK);
      max_substeps_seen = std::max(max_substeps_seen, stats[3]);
      const Vec a0{pos[0], pos[1], -half}, a1{pos[0], pos[1], half};
      for (int i = 0; i < n; ++i) {
        worst = std::fmax(worst, R + r - segment_distance(at(anchors, i), at(tails, i), a0, a1));
        pushed = std::fmax(pushed, double(tails[3 * i]));
      }
    }
    std::printf("capsule at 6 m/s, %.0f Hz: deepest penetration %.3g mm at any output frame, rope pushed %.3g m along the sweep\n",
                hz, worst * 1e3, pushed);
    EXPECT_LE(worst, 1e-3) << hz << " Hz";
    EXPECT_GT(pushed, 0.1) << hz << " Hz: the arm pushed the rope aside";
  }
}

TEST(Collide, APlaneAndAnInsideSphereHoldTheRope) {
  pendula::World world;
  const int n = 6;
  const std::vector<pdl_JointDef> joints = rope(n, 0.1, 0.0);
  pendula::Tree t = world.add_tree(joints.data(), n);
  pdl_ColliderDef floor;
  pdl_DefaultColliderDef(&floor);
  floor.shape = PDL_SHAPE_PLANE;
  floor.position[1] = -0.4;  // a floor above the rope's tip: the lower joints lie on it
  pdl_ColliderDef ball = sphere(0.0, -0.3, 0.0, 0.35);
  ball.shape = PDL_SHAPE_INSIDE_SPHERE;
  ASSERT_NE(pdl_World_AddCollider(world.id(), &floor), 0u);
  ASSERT_NE(pdl_World_AddCollider(world.id(), &ball), 0u);
  ASSERT_EQ(t.perturb(n - 1, 0.3, 0.0, 0.2), PDL_OK);
  const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
  double below = 0, outside = 0;
  for (int f = 0; f < 240; ++f) {
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
    for (int i = 0; i < n; ++i) {
      below = std::fmax(below, -0.4 - double(tails[3 * i + 1]));
      outside = std::fmax(outside, norm(at(tails, i) - Vec{0.0, -0.3, 0.0}) - 0.35);
    }
  }
  EXPECT_LE(below, 1e-4);
  EXPECT_LE(outside, 1e-4);
}

TEST(Collide, GroupsAndMasksChooseWhatCollides) {
  // A collider in a group no joint's mask holds changes nothing, bit for bit.
  const int n = 8;
  std::vector<pdl_JointDef> joints = rope(n, 0.1, 0.01);
  for (auto& j : joints) j.params.collision_mask = 1 << 3;
  pendula::World a, b;
  pendula::Tree ta = a.add_tree(joints.data(), n), tb = b.add_tree(joints.data(), n);
  pdl_ColliderDef d = sphere(0.0, -0.5, 0.0, 0.2);
  d.group = 4;
  ASSERT_NE(pdl_World_AddCollider(a.id(), &d), 0u);
  ASSERT_EQ(ta.perturb(n - 1, 0.1, 0.0, 0.0), PDL_OK);
  ASSERT_EQ(tb.perturb(n - 1, 0.1, 0.0, 0.0), PDL_OK);
  for (int f = 0; f < 60; ++f) {
    ASSERT_EQ(pdl_World_Step(a.id(), 1.0 / 60), PDL_OK);
    ASSERT_EQ(pdl_World_Step(b.id(), 1.0 / 60), PDL_OK);
    const pendula::FloatSpan x = ta.tail_positions(), y = tb.tail_positions();
    for (int32_t i = 0; i < x.size; ++i) ASSERT_EQ(x[i], y[i]);
  }
  // In group 3, it collides.
  d.group = 3;
  ASSERT_NE(pdl_World_AddCollider(a.id(), &d), 0u);
  ASSERT_EQ(pdl_World_Step(a.id(), 1.0 / 60), PDL_OK);
  int32_t stats[6];
  ASSERT_EQ(pdl_World_GetStats(a.id(), stats), PDL_OK);
  EXPECT_GT(stats[5], 0);
}

TEST(Collide, AColliderRidingOnAJointMovesWithItsOutputAndSparesItsOwnChain) {
  // A head (joint 0, turning) with a sphere riding on it, and a hair chain hanging from its side:
  // the hair stays out of the head as it turns; the head itself is not pushed by its own sphere.
  auto run = [](bool collide) {
    pendula::World world;
    std::vector<pdl_JointDef> j(7);
    for (auto& d : j) pdl_DefaultJointDef(&d);
    j[0].tail[1] = 0.2;  // the head bar points up
    j[0].params.kinematic = 1;
    for (int i = 1; i < 7; ++i) {
      j[i].parent = i - 1;
      j[i].tail[0] = 0.0; j[i].tail[1] = -0.06;
      j[i].offset[1] = i == 1 ? 0.1 : -0.06;
      if (i == 1) j[i].offset[0] = 0.12;  // the hair root on the side of the head
      j[i].params.collision_radius = 0.005;
      j[i].params.damping_ratio = 0.3;
      j[i].params.inertia = 1.0;
    }
    pendula::Tree t = world.add_tree(j.data(), 7);
    pdl_ColliderDef head;
    pdl_DefaultColliderDef(&head);
    head.radius = 0.11;
    head.position[1] = 0.1;
    head.tree = t.id();
    head.joint = 0;
    if (collide) EXPECT_NE(pdl_World_AddCollider(world.id(), &head), 0u);
    double worst = -1;
    const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
    const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
    float* q = pdl_Tree_GetView(t.id(), PDL_VIEW_LOCAL_ROTATIONS);
    for (int f = 0; f < 180; ++f) {
      const double a = 2.5 * std::sin(f * 0.1);  // the head turns about Z, swinging the hair into it
      q[0] = 0.f; q[1] = 0.f; q[2] = float(std::sin(a / 2)); q[3] = float(std::cos(a / 2));
      EXPECT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
      const Vec c = at(anchors, 0) + Vec{-std::sin(a) * 0.1, std::cos(a) * 0.1, 0.0};  // the sphere's centre
      for (int i = 2; i < 7; ++i)  // (joint 1's bar starts at the head's surface, where it is attached)
        worst = std::fmax(worst, 0.11 + 0.005 - segment_distance(at(anchors, i), at(tails, i), c, c));
    }
    return worst;
  };
  const double free = run(false), held = run(true);
  std::printf("hair riding on a turning head: deepest penetration %.3g mm (%.3g mm without the collider)\n", held * 1e3, free * 1e3);
  EXPECT_GT(free, 0.02);  // the motion does throw the hair into the head
  EXPECT_LE(held, 1e-3);
}

// Scope tree: a collider meets only the tree it rides on. Two ropes side by side, each with a
// sphere riding on its root that reaches into the other rope: with scope world rope a is pushed by
// b's sphere, with scope tree it moves as if b were not there, and it still meets its own sphere.
// Refusals name the field.
TEST(Collide, AColliderOfScopeTreeMeetsOnlyItsOwnTree) {
  auto run = [](int scope, bool with_b, bool a_sphere) {
    pendula::World world;
    std::vector<pdl_JointDef> j = rope(6, 0.1, 0.01);
    for (auto& d : j) d.params.inertia = 1.0;
    const double left[3] = {-0.05, 0, 0}, right[3] = {0.05, 0, 0}, id[4] = {0, 0, 0, 1};
    const pdl_TreeId a = pdl_World_AddTree(world.id(), j.data(), 6, left, id);
    const pdl_TreeId b = with_b ? pdl_World_AddTree(world.id(), j.data(), 6, right, id) : 0;
    // Each rope's sphere rides on its root, 0.3 m down, 0.05 m toward the other rope, radius 0.06:
    // it reaches into both ropes.
    for (const pdl_TreeId t : {a, b}) {
      if (!t || (t == a && !a_sphere)) continue;
      pdl_ColliderDef s = sphere(t == a ? 0.05 : -0.05, -0.3, 0.0, 0.06);
      s.tree = t;
      s.joint = 0;
      s.scope = scope;
      EXPECT_NE(pdl_World_AddCollider(world.id(), &s), 0u);
    }
    std::vector<float> out;
    for (int f = 0; f < 120; ++f) {
      const double x[3] = {-0.05 + 0.1 * std::sin(f * 0.05), 0, 0};
      EXPECT_EQ(pdl_Tree_SetRootTransform(a, x, id), PDL_OK);  // rope a swings
      EXPECT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
      const float* tails = pdl_Tree_GetView(a, PDL_VIEW_TAIL_POSITIONS);
      out.insert(out.end(), tails, tails + 18);
    }
    return out;
  };
  const std::vector<float> tree_both = run(PDL_SCOPE_TREE, true, true);
  EXPECT_EQ(tree_both, run(PDL_SCOPE_TREE, false, true));   // b's sphere changes nothing for a
  EXPECT_NE(run(PDL_SCOPE_WORLD, true, true), tree_both);   // where with scope world it pushes a
  EXPECT_NE(run(PDL_SCOPE_TREE, false, false), tree_both);  // and a meets its own sphere
  EXPECT_NE(run(PDL_SCOPE_WORLD, true, false), run(PDL_SCOPE_TREE, true, false));

  pendula::World w;
  std::vector<pdl_JointDef> j = rope(3, 0.1, 0.01);
  pendula::Tree t = w.add_tree(j.data(), 3);
  pdl_ColliderDef s = sphere(0, -0.2, 0, 0.05);
  s.scope = PDL_SCOPE_TREE;  // with no tree to ride on
  EXPECT_EQ(pdl_World_AddCollider(w.id(), &s), 0u);
  EXPECT_EQ(pdl_LastError()->status, PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_SCOPE);
  s.scope = 2;
  s.tree = t.id();
  s.joint = 0;
  EXPECT_EQ(pdl_World_AddCollider(w.id(), &s), 0u);
  EXPECT_EQ(pdl_LastError()->status, PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_SCOPE);
  EXPECT_EQ(pdl_World_SnapshotSize(w.id()), pdl_World_SnapshotSize(pendula::World().id()) + 16 + 192 + 3 * 428);  // no collider was added

  // Snapshots hold the scope: one restores into its own world, not into a world whose collider
  // has the other scope.
  pendula::World other;
  pendula::Tree u = other.add_tree(j.data(), 3);
  s.scope = PDL_SCOPE_TREE;
  ASSERT_NE(pdl_World_AddCollider(w.id(), &s), 0u);
  s.tree = u.id();
  s.scope = PDL_SCOPE_WORLD;
  ASSERT_NE(pdl_World_AddCollider(other.id(), &s), 0u);
  std::vector<unsigned char> bytes(size_t(pdl_World_SnapshotSize(w.id())));
  ASSERT_EQ(pdl_World_Snapshot(w.id(), bytes.data(), int32_t(bytes.size())), PDL_OK);
  EXPECT_EQ(pdl_World_Restore(w.id(), bytes.data(), int32_t(bytes.size())), PDL_OK);
  EXPECT_EQ(pdl_World_Restore(other.id(), bytes.data(), int32_t(bytes.size())), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_SNAPSHOT_COLLIDERS);
}

TEST(Collide, ASleepingTreeWakesWhenAColliderComes) {
  pendula::World world;
  const int n = 6;
  const std::vector<pdl_JointDef> joints = rope(n, 0.1, 0.01);
  pendula::Tree t = world.add_tree(joints.data(), n);
  pdl_ColliderDef d = sphere(1.0, -0.4, 0.0, 0.1);
  const pdl_ColliderId ball = pdl_World_AddCollider(world.id(), &d);
  for (int f = 0; f < 10; ++f) ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 1);
  double pos[3] = {0.0, -0.4, 0.0};
  ASSERT_EQ(pdl_Collider_SetTransform(ball, pos, d.rotation), PDL_OK);  // through the rope
  ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 0);
  EXPECT_LE(sphere_penetration(t, n, {0.0, -0.4, 0.0}, 0.1, 0.01), 1e-3);
}

// A teleport moves a collider with no sweep: jumped across a rope, it does not push it; moved
// across with SetTransform, it does.
TEST(Collide, ATeleportDoesNotSweep) {
  for (bool teleport : {true, false}) {
    pendula::World world;
    const std::vector<pdl_JointDef> joints = rope(8, 0.1, 0.01);
    pendula::Tree t = world.add_tree(joints.data(), 8);
    pdl_ColliderDef d = sphere(-1.0, -0.5, 0.0, 0.1);
    const pdl_ColliderId ball = pdl_World_AddCollider(world.id(), &d);
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
    const double there[3] = {1.0, -0.5, 0.0};
    ASSERT_EQ((teleport ? pdl_Collider_Teleport : pdl_Collider_SetTransform)(ball, there, d.rotation), PDL_OK);
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
    double moved = 0;  // the rope's largest sideways displacement
    const pendula::FloatSpan x = t.tail_positions();
    for (int i = 0; i < 8; ++i) moved = std::fmax(moved, std::fabs(double(x[3 * i])));
    if (teleport) EXPECT_EQ(moved, 0.0);
    else EXPECT_GT(moved, 0.05);
  }
}

TEST(Collide, BadCollidersAreRefusedAndNameTheField) {
  pendula::World world, other;
  const std::vector<pdl_JointDef> joints = rope(3, 0.1, 0.0);
  pendula::Tree t = world.add_tree(joints.data(), 3), u = other.add_tree(joints.data(), 3);
  auto refused = [&](pdl_ColliderDef d, pdl_Status status, pdl_Field field) {
    EXPECT_EQ(pdl_World_AddCollider(world.id(), &d), 0u);
    EXPECT_EQ(pdl_LastError()->status, status);
    EXPECT_EQ(pdl_LastError()->field, field);
  };
  pdl_ColliderDef d = sphere(0, 0, 0, 0.1);
  d.shape = 7; refused(d, PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_SHAPE);
  d = sphere(0, 0, 0, -1); refused(d, PDL_ERR_OUT_OF_RANGE, PDL_FIELD_RADIUS);
  d = sphere(0, 0, 0, NAN); refused(d, PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_RADIUS);
  d = sphere(0, 0, 0, 0.0); d.shape = PDL_SHAPE_INSIDE_SPHERE; refused(d, PDL_ERR_OUT_OF_RANGE, PDL_FIELD_RADIUS);
  d = sphere(0, 0, 0, 0.1); d.group = 32; refused(d, PDL_ERR_OUT_OF_RANGE, PDL_FIELD_GROUP);
  d = sphere(2e6, 0, 0, 0.1); refused(d, PDL_ERR_OUT_OF_RANGE, PDL_FIELD_POSITION);
  d = sphere(0, 0, 0, 0.1); d.rotation[3] = 0; refused(d, PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ROTATION);
  d = sphere(0, 0, 0, 0.1); d.tree = u.id(); d.joint = 0; refused(d, PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE);
  d = sphere(0, 0, 0, 0.1); d.tree = t.id(); d.joint = 3; refused(d, PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT);
  EXPECT_EQ(pdl_World_AddCollider(world.id(), nullptr), 0u);
  // A riding collider goes with its tree; a destroyed one's id is stale.
  d = sphere(0, 0, 0, 0.1); d.tree = t.id(); d.joint = 1;
  const pdl_ColliderId riding = pdl_World_AddCollider(world.id(), &d);
  ASSERT_NE(riding, 0u);
  const double p[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1};
  EXPECT_EQ(pdl_Collider_SetTransform(riding, p, q), PDL_OK);
  t.reset();
  EXPECT_EQ(pdl_Collider_SetTransform(riding, p, q), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_Collider_Destroy(riding), PDL_ERR_INVALID_HANDLE);
  const pdl_ColliderDef e = sphere(0, 0, 0, 0.1);
  const pdl_ColliderId c = pdl_World_AddCollider(world.id(), &e);
  EXPECT_EQ(pdl_Collider_Destroy(c), PDL_OK);
  EXPECT_EQ(pdl_Collider_Destroy(c), PDL_ERR_INVALID_HANDLE);
}

// A world with colliders (a moving capsule, a sphere riding on a joint) snapshots and restores bit
// for bit, also into a twin world; another collider structure is refused, naming the collider.
TEST(Collide, SnapshotsHoldTheColliders) {
  struct Scene {
    pendula::World world;
    pendula::Tree body, hanging;
    pdl_ColliderId arm = 0;
    Scene() {
      const std::vector<pdl_JointDef> b = pdltest::rope(4, 0.2, 0.5, 0.5);
      const std::vector<pdl_JointDef> r = rope(10, 0.1, 0.01, 0.3, 0.6);
      const double at[3] = {0.3, 0, 0};
      body = world.add_tree(b.data(), 4);
      hanging = world.add_tree(r.data(), 10, at);
      pdl_ColliderDef d;
      pdl_DefaultColliderDef(&d);
      d.shape = PDL_SHAPE_CAPSULE; d.radius = 0.05; d.half_length = 0.3;
      arm = pdl_World_AddCollider(world.id(), &d);
      pdl_ColliderDef h = sphere(0, 0, 0, 0.12);
      h.tree = body.id(); h.joint = 2;
      pdl_World_AddCollider(world.id(), &h);
    }
    void frame(int f) {
      const double p[3] = {-1.0 + 0.04 * f, -0.5, 0.0}, q[4] = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
      pdl_Collider_SetTransform(arm, p, q);
      if (f == 3) body.perturb(3, 0.2, 0.0, 0.1);
      pdl_World_Step(world.id(), 1.0 / 60);
    }
    std::vector<unsigned char> snapshot() const {
      std::vector<unsigned char> b(size_t(pdl_World_SnapshotSize(world.id())));
      EXPECT_EQ(pdl_World_Snapshot(world.id(), b.data(), int32_t(b.size())), PDL_OK);
      return b;
    }
  };
  Scene a, twin;
  for (int f = 0; f < 30; ++f) a.frame(f);
  const std::vector<unsigned char> snap = a.snapshot();
  std::vector<std::vector<float>> later;
  for (int f = 30; f < 60; ++f) {
    a.frame(f);
    const pendula::FloatSpan x = a.hanging.tail_positions();
    later.emplace_back(x.data, x.data + x.size);
  }
  int32_t stats[6];
  ASSERT_EQ(pdl_World_GetStats(a.world.id(), stats), PDL_OK);
  for (Scene* s : {&a, &twin}) {
    ASSERT_EQ(pdl_World_Restore(s->world.id(), snap.data(), int32_t(snap.size())), PDL_OK);
    for (int f = 30; f < 60; ++f) {
      s->frame(f);
      const pendula::FloatSpan x = s->hanging.tail_positions();
      for (int32_t i = 0; i < x.size; ++i) ASSERT_EQ(x[i], later[size_t(f - 30)][size_t(i)]) << "frame " << f << ", value " << i;
    }
  }
  // Another collider structure: refused, naming it.
  Scene other;
  pdl_Collider_Destroy(other.arm);
  pdl_ColliderDef d;
  pdl_DefaultColliderDef(&d);
  d.radius = 0.05;  // a sphere where the snapshot has a capsule
  other.arm = pdl_World_AddCollider(other.world.id(), &d);
  EXPECT_EQ(pdl_World_Restore(other.world.id(), snap.data(), int32_t(snap.size())), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_SNAPSHOT_COLLIDERS);
  EXPECT_EQ(pdl_LastError()->component, 0);  // (the riding sphere is first now, where the capsule was)
}

}  // namespace

// The broad phase (a box around each tree against each collider's reach) only skips colliders
// that no joint's own test would pass, and a contact pass that re-poses only what the contacts
// moved (and what hangs below) gives what a pass over the whole tree gives: twin worlds, one
// stepped with the shortcut and one without, stay bit for bit equal through a crowd of ropes
// swinging through each other's riding spheres and past moving world spheres and capsules, near
// and far, with many contacts, and a figure whose strands lie on a sphere riding on its body
// (which collides with nothing, as an avatar's does).
void twins_stay_equal(bool* hook, const char* what) {
  struct Scene {
    pendula::World world;
    std::vector<pendula::Tree> ropes;
    std::vector<pdl_ColliderId> moving;
    pendula::Tree figure;
  };
  // The figure: a swaying body of 4 joints (mask 0) and two strands of 6 from its top, over a
  // sphere riding on it.
  std::vector<pdl_JointDef> figure(16);
  for (int j = 0; j < 4; ++j) {
    figure[size_t(j)] = pdltest::pendulum(0.5, 0.4, 0.15);
    figure[size_t(j)].parent = j - 1;
    figure[size_t(j)].tail[1] = 0.15;
    figure[size_t(j)].offset[1] = j ? 0.15 : 0.0;
    figure[size_t(j)].params.collision_mask = 0;
  }
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 6; ++j) {
      pdl_JointDef& d = figure[size_t(4 + 6 * k + j)];
      d = pdltest::pendulum(0.4, 0.3, 0.06);
      d.parent = j ? 4 + 6 * k + j - 1 : 3;
      d.offset[0] = j ? 0.0 : (k ? -0.03 : 0.03);
      d.offset[1] = j ? -0.06 : 0.15;
      d.params.collision_radius = 0.005;
      d.params.inertia = 1.0;
    }
  const int kRopes = 12, kJoints = 8;
  auto build = [&](Scene& s) {
    const double where[3] = {-1.0, 0.0, 0.0};
    s.figure = s.world.add_tree(figure.data(), 16, where);
    pdl_ColliderDef head = sphere(0.0, 0.05, 0.04, 0.06);  // under the strands' roots: they lie on it
    head.tree = s.figure.id();
    head.joint = 3;
    ASSERT_NE(pdl_World_AddCollider(s.world.id(), &head), 0u);
    const std::vector<pdl_JointDef> joints = rope(kJoints, 0.1, 0.01, 0.3, 0.6);
    for (int i = 0; i < kRopes; ++i) {
      const double at[3] = {0.12 * i, 0.0, 0.05 * (i % 3)};
      s.ropes.push_back(s.world.add_tree(joints.data(), kJoints, at));
      pdl_ColliderDef d = sphere(0.0, 0.0, 0.0, 0.04);  // riding on the rope's 5th joint, in its group
      d.tree = s.ropes.back().id();
      d.joint = 4;
      d.group = uint32_t(i % 3);
      ASSERT_NE(pdl_World_AddCollider(s.world.id(), &d), 0u);
    }
    for (int k = 0; k < 6; ++k) {
      pdl_ColliderDef d = sphere(0.2 * k, -0.4, 0.3, 0.05 + 0.02 * k);
      if (k % 2) { d.shape = PDL_SHAPE_CAPSULE; d.half_length = 0.15; }
      s.moving.push_back(pdl_World_AddCollider(s.world.id(), &d));
      ASSERT_NE(s.moving.back(), 0u);
    }
  };
  Scene with, without;
  build(with);
  build(without);
  int32_t contacts = 0, figure_contacts = 0;
  for (int step = 0; step < 600; ++step) {
    const double t = step / 60.0;
    for (Scene* s : {&with, &without}) {
      {
        const double p[3] = {-1.0 + 0.2 * std::sin(2.3 * t), 0.05 * std::sin(4.1 * t), 0.0};
        const double q[4] = {std::sin(0.3 * std::sin(1.7 * t)), 0, 0, std::cos(0.3 * std::sin(1.7 * t))};
        ASSERT_EQ(s->figure.set_root_transform(p, q), PDL_OK);
        if (step % 90 == 10) ASSERT_EQ(s->figure.perturb(9, 0.03, 0.0, 0.02), PDL_OK);  // a strand, hit
      }
      for (int i = 0; i < kRopes; ++i) {  // each rope's anchor sways, out of phase
        const double p[3] = {0.12 * i + 0.25 * std::sin(2.1 * t + i), 0.05 * std::sin(3.3 * t), 0.05 * (i % 3)};
        const double q[4] = {0, std::sin(0.2 * std::sin(t + i)), 0, std::cos(0.2 * std::sin(t + i))};
        ASSERT_EQ(s->ropes[size_t(i)].set_root_transform(p, q), PDL_OK);
      }
      for (size_t k = 0; k < s->moving.size(); ++k) {  // the world's colliders sweep through the crowd and far off
        const double p[3] = {0.7 + 1.5 * std::sin(0.7 * t + double(k)), -0.4 - 0.3 * std::cos(1.3 * t + double(k)), 0.05 + 0.4 * std::sin(0.5 * t * double(k + 1))};
        const double q[4] = {std::sin(0.5 * t), 0, 0, std::cos(0.5 * t)};
        ASSERT_EQ(pdl_Collider_SetTransform(s->moving[k], p, q), PDL_OK);
      }
      *hook = s == &with;
      ASSERT_EQ(pdl_World_Step(s->world.id(), 1.0 / 60), PDL_OK);
    }
    *hook = true;
    int32_t stats[6];
    ASSERT_EQ(pdl_World_GetStats(with.world.id(), stats), PDL_OK);
    contacts += stats[5];
    for (int i = 0; i < kRopes; ++i) {
      const pendula::FloatSpan a = with.ropes[size_t(i)].tail_positions(), b = without.ropes[size_t(i)].tail_positions();
      for (int32_t c = 0; c < 3 * kJoints; ++c) ASSERT_EQ(a[c], b[c]) << "step " << step << ", rope " << i;
    }
    const pendula::FloatSpan a = with.figure.output_rotations(), b = without.figure.output_rotations();
    for (int32_t c = 0; c < 4 * 16; ++c) ASSERT_EQ(a[c], b[c]) << "step " << step << ", the figure";
    const pendula::FloatSpan e = with.figure.errors(), f = without.figure.errors();
    for (int32_t c = 0; c < 2 * 16; ++c) ASSERT_EQ(e[c], f[c]) << "step " << step << ", the figure";
    const float* touch = pdl_Tree_GetView(with.figure.id(), PDL_VIEW_CONTACTS);
    bool any = false;
    for (int j = 4; j < 16; ++j) any = any || touch[3 * j] != 0.f || touch[3 * j + 1] != 0.f || touch[3 * j + 2] != 0.f;
    figure_contacts += any ? 1 : 0;
  }
  std::printf("%s: 600 steps, %d joint contacts (the figure's strands touch in %d steps), twins identical\n", what, int(contacts), figure_contacts);
  EXPECT_GT(contacts, 600);
  EXPECT_GT(figure_contacts, 100);
}

TEST(Collide, TheBroadPhaseChangesNoContact) { twins_stay_equal(&pdl::g_broad_phase, "broad phase"); }
TEST(Collide, ContactPassesOverWhatMovedChangeNothing) { twins_stay_equal(&pdl::g_contact_subset, "contact subset"); }
