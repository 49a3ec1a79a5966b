// Twist (issue 13, point 4): a third degree of freedom about the bar's axis, with its own settling
// time and damping ratio (by default the swing's), pushed by pdl_Tree_PerturbTwist, within its
// range, in the outputs (the mass point does not move, off-axis children do), in the settle
// queries and in snapshots; with no twist the output is the animation bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "testing.h"

namespace {

double twist(const pendula::Tree& t, int j) { return double(pdl_Tree_GetView(t.id(), PDL_VIEW_TWISTS)[2 * j]); }

TEST(Twist, ATwistSettlesOnItsOwnTimeAndLeavesTheBarWhereItIs) {
  for (double ts : {0.0, 0.3}) {  // 0: the swing's 0.5 s
    pendula::World world;
    pdl_JointDef j = pdltest::pendulum(0.5, 0.6);
    j.params.twist_settling_time = ts;
    pendula::Tree t = world.add_tree(&j, 1);
    ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 0.5, 0.0), PDL_OK);
    const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
    const float* out = pdl_Tree_GetView(t.id(), PDL_VIEW_OUTPUT_ROTATIONS);
    double peak = 0, last = 0, bar_moved = 0, turned = 0;
    const double dt = 1.0 / 600;
    for (int k = 1; k <= 1200; ++k) {
      ASSERT_EQ(pdl_World_Step(world.id(), dt), PDL_OK);
      const double tw = std::fabs(twist(t, 0));
      peak = std::fmax(peak, tw);
      if (tw > 0.05 * peak) last = k * dt;
      bar_moved = std::fmax(bar_moved, std::hypot(double(tails[0]), double(tails[1]) + 0.5, double(tails[2])));
      turned = std::fmax(turned, 2.0 * std::asin(std::fmin(1.0, std::hypot(double(out[0]), double(out[1]), double(out[2])))));
    }
    const double want = ts > 0 ? ts : 0.5;
    std::printf("twist 0.5 rad, Ts %.1f s: peak %.3f rad, within 5%% from %.4f s; the mass point moved %.2g m; the output turned up to %.3f rad\n",
                want, peak, last, bar_moved, turned);
    EXPECT_NEAR(last, want, 0.005);
    EXPECT_LT(bar_moved, 1e-6);
    EXPECT_NEAR(turned, 0.5, 1e-3);
    EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 1);  // settled: back to the animation
    EXPECT_EQ(out[3], 1.f);
  }
}

TEST(Twist, ATwistedParentCarriesItsOffAxisChildren) {
  pendula::World world;
  std::vector<pdl_JointDef> j(2);
  j[0] = pdltest::pendulum(0.5, 0.5);
  j[1] = pdltest::pendulum(0.5, 0.5, 0.3);
  j[1].parent = 0;
  j[1].offset[0] = 0.2;  // off the parent's bar axis
  j[1].offset[1] = -0.5;
  pendula::Tree t = world.add_tree(j.data(), 2);
  const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
  ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  const double x0 = anchors[3], z0 = anchors[5];
  ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 0.6, 0.0), PDL_OK);
  ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  const double turned = std::atan2(double(anchors[5]) - z0 * 0 , double(anchors[3]));  // about -Y: (0.2, 0) turns in XZ
  std::printf("the child's anchor: from (%.3f, %.3f) to (%.3f, %.3f) in XZ, %.3f rad about the bar\n", x0, z0, double(anchors[3]),
              double(anchors[5]), std::fabs(turned));
  EXPECT_NEAR(std::hypot(double(anchors[3]), double(anchors[5])), 0.2, 1e-5);  // on its circle about the bar
  EXPECT_GT(std::fabs(turned), 0.3);
}

TEST(Twist, TheRangeStopsItAndBadInputIsRefused) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  j.params.limit_twist[0] = -0.2;
  j.params.limit_twist[1] = 0.2;
  pendula::Tree t = world.add_tree(&j, 1);
  ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 0.8, 0.0), PDL_OK);
  double most = 0;
  for (int k = 0; k < 120; ++k) {
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
    most = std::fmax(most, std::fabs(twist(t, 0)));
  }
  EXPECT_LE(most, 0.2 + 1e-6);
  EXPECT_GT(most, 0.18);  // (stopped at 0.2 at the substep's start, the output is after it)
  EXPECT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 4.0, 0.0), PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_TWIST);
  EXPECT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, NAN, 0.0), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_Tree_PerturbTwist(t.id(), 1, 0.1, 0.0), PDL_ERR_UNKNOWN_JOINT);
  EXPECT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 0.1, -1.0), PDL_ERR_OUT_OF_RANGE);
  pdl_JointDef bad = pdltest::pendulum(0.5, 0.3);
  bad.params.limit_twist[0] = 0.5;
  bad.params.limit_twist[1] = 0.1;
  EXPECT_EQ(pdl_World_AddTree(world.id(), &bad, 1, nullptr, nullptr), 0u);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_LIMIT_TWIST);
  bad = pdltest::pendulum(0.5, 0.3);
  bad.params.twist_settling_time = -1.0;
  EXPECT_EQ(pdl_World_AddTree(world.id(), &bad, 1, nullptr, nullptr), 0u);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_TWIST_SETTLING_TIME);
}

// Son pursuit twists: a pull on a child attached off its parent's bar axis turns the parent about
// it (a push along an arm held forward twists the torso), mirror for mirror; a pull on the axis
// (a chain) twists nothing, bit for bit; the twist settles on its own time.
struct Torso {
  pendula::World world;
  pendula::Tree tree;
};
Torso torso(bool twist_free, bool on_axis = false) {
  Torso t;
  std::vector<pdl_JointDef> j(3);
  j[0] = pdltest::pendulum(0.5, 0.6);  // the torso: its bar hangs along -Y, 0.5 m
  for (int k = 1; k <= 2; ++k) {       // two arms held forward (+Z), 0.3 m, at the shoulders
    j[k] = pdltest::pendulum(0.5, 0.6, 0.3);
    j[k].parent = 0;
    j[k].offset[0] = on_axis ? 0.0 : (k == 1 ? 0.2 : -0.2);
    j[k].offset[1] = -0.5;
    j[k].tail[1] = 0.0;
    j[k].tail[2] = 0.3;
  }
  if (!twist_free) j[0].params.limit_twist[0] = j[0].params.limit_twist[1] = 0.0;
  t.tree = t.world.add_tree(j.data(), 3);
  return t;
}

TEST(Twist, APullOffTheAxisTwistsTheParent) {
  double peak[2] = {0, 0}, reach[2] = {0, 0};
  for (int arm = 1; arm <= 2; ++arm) {
    Torso t = torso(true);
    ASSERT_EQ(pdl_World_Step(t.world.id(), 1.0 / 60), PDL_OK);
    t.tree.perturb(arm, 0.0, 0.0, 0.1);  // along the arm
    double last = 0;
    for (int k = 1; k <= 120; ++k) {
      ASSERT_EQ(pdl_World_Step(t.world.id(), 1.0 / 60), PDL_OK);
      const double tw = twist(t.tree, 0);
      if (std::fabs(tw) > std::fabs(peak[arm - 1])) peak[arm - 1] = tw;
      if (std::fabs(tw) > 0.05 * std::fabs(peak[arm - 1])) last = k / 60.0;
      if (k == 1) reach[arm - 1] = double(pdl_Tree_GetView(t.tree.id(), PDL_VIEW_JOINT_POSITIONS)[3 * arm + 2]);
    }
    std::printf("a 0.1 m pull along the %s arm twists the torso %.4f rad, within 5%% of it from %.4f s; the shoulder moves %.4f m forward\n",
                arm == 1 ? "right" : "left", peak[arm - 1], last, reach[arm - 1]);
    EXPECT_GT(std::fabs(peak[arm - 1]), 0.05);
    EXPECT_LE(last, 0.5 + 1.0 / 60);
    EXPECT_EQ(pdl_Tree_IsSleeping(t.tree.id()), 1);
  }
  EXPECT_NEAR(peak[0], -peak[1], 1e-6);  // mirror for mirror
  EXPECT_NEAR(reach[0], reach[1], 1e-6);
  // With its twist held (limitTwist [0, 0]) the torso only leans: the shoulder follows less of
  // the arm's 0.1 m.
  Torso held = torso(false);
  ASSERT_EQ(pdl_World_Step(held.world.id(), 1.0 / 60), PDL_OK);
  held.tree.perturb(1, 0.0, 0.0, 0.1);
  ASSERT_EQ(pdl_World_Step(held.world.id(), 1.0 / 60), PDL_OK);
  const double held_reach = double(pdl_Tree_GetView(held.tree.id(), PDL_VIEW_JOINT_POSITIONS)[5]);
  std::printf("held: the shoulder moves %.4f m forward\n", held_reach);
  EXPECT_EQ(twist(held.tree, 0), 0.0);
  EXPECT_GT(reach[0], 0.095);
  EXPECT_LT(held_reach, 0.09);
  // On the axis: no twist at all, ever.
  Torso chain = torso(true, true);
  ASSERT_EQ(pdl_World_Step(chain.world.id(), 1.0 / 60), PDL_OK);
  chain.tree.perturb(1, 0.03, 0.0, 0.1);
  for (int k = 0; k < 60; ++k) {
    ASSERT_EQ(pdl_World_Step(chain.world.id(), 1.0 / 60), PDL_OK);
    for (int j = 0; j < 3; ++j) ASSERT_EQ(twist(chain.tree, j), 0.0) << "joint " << j << ", step " << k;
  }
}

// A change of target space keeps a twisted joint's frame: its off-axis child does not jump.
TEST(Twist, AChangeOfTargetSpaceKeepsTheTwist) {
  pendula::World world;
  std::vector<pdl_JointDef> j(3);
  j[0] = pdltest::pendulum(0.5, 0.4);
  j[1] = pdltest::pendulum(0.5, 0.4, 0.4);
  j[1].parent = 0;
  j[1].offset[1] = -0.5;
  j[2] = pdltest::pendulum(0.5, 0.4, 0.2);
  j[2].parent = 1;
  j[2].offset[0] = 0.15;  // off joint 1's bar
  j[2].offset[1] = -0.4;
  pendula::Tree t = world.add_tree(j.data(), 3);
  t.perturb(0, 0.1, 0.0, 0.05);
  ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 1, 0.6, 0.0), PDL_OK);
  for (int k = 0; k < 6; ++k) world.step(1.0 / 60);
  const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
  const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
  const std::vector<float> a0(anchors, anchors + 9), b0(tails, tails + 9);
  const double tw0 = twist(t, 1);
  pdl_JointParams p = t.params(1);
  p.target_space = PDL_SPACE_PARENT;
  ASSERT_EQ(t.set_params(1, p), PDL_OK);
  world.step(1e-6);
  double moved = 0;
  for (int k = 0; k < 9; ++k) moved = std::fmax(moved, std::fmax(std::fabs(anchors[k] - a0[k]), std::fabs(tails[k] - b0[k])));
  std::printf("'world' -> 'parent' under a swinging parent, twist %.4f -> %.4f rad: the points move %.2g m\n", tw0, twist(t, 1), moved);
  EXPECT_GT(std::fabs(tw0), 0.1);
  EXPECT_LT(moved, 1e-5);
}

TEST(Twist, SettleTimeForecastsAPendingTwist) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.6);
  pendula::Tree t = world.add_tree(&j, 1);
  ASSERT_EQ(pdl_Tree_PerturbTwist(t.id(), 0, 0.4, 0.0), PDL_OK);
  const double forecast = pdl_Tree_SettleTime(t.id(), -1);
  EXPECT_TRUE(std::isfinite(forecast));
  EXPECT_NEAR(forecast, 0.5, 1.0 / 60);
}

}  // namespace
