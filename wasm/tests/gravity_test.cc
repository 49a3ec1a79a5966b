// Gravity (issue 14, point 2): a joint's own constant acceleration (pdl_JointParams::gravity, world
// space, m/s^2), the pull of a VRM spring bone's gravityPower / gravityDir. Integrated as the wind
// is, as a forcing term of the exact transition: the bar settles where the spring balances it,
// e = g_across / (w0^2 L), on the same trajectory at any frame rate; zero gravity changes nothing
// (the golden hashes cover that), bad values are refused and change nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "testing.h"

namespace {

double w0_of(double ts, double zeta) {
  double g[4];
  EXPECT_EQ(pdl_Gains(ts, zeta, PDL_SETTLING_EXACT, 0.05, g), PDL_OK);
  return g[0];
}

TEST(Gravity, TheBarSettlesWhereTheSpringBalancesIt) {
  const double ts = 0.5, zeta = 0.7, len = 0.5;
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(ts, zeta, len);  // hanging along -Y
  j.params.gravity[0] = 2.0;                            // pulled sideways, +X
  j.params.gravity[1] = -9.81;                          // along the bar: no torque
  pendula::Tree t = world.add_tree(&j, 1);
  for (int k = 0; k < 600; ++k) ASSERT_EQ(world.step(1.0 / 60), PDL_OK);  // 10 s: 20 settling times
  const double w0 = w0_of(ts, zeta);
  const double want = 2.0 / (w0 * w0 * len);
  const double got = pdltest::swing_angle(t);
  const pendula::FloatSpan tail = t.tail_positions();
  std::printf("gravity 2 m/s^2 across a 0.5 m bar, w0 %.3f rad/s: error %.6f rad (expected %.6f), mass point x %.4f m\n", w0, got,
              want, double(tail[0]));
  EXPECT_NEAR(got, want, 1e-5);
  EXPECT_NEAR(double(tail[0]), len * std::sin(want), 1e-5);  // toward +X, the pull's side
  EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 0);                 // held there: it does not snap back and sleep
}

TEST(Gravity, TheSameTrajectoryAtAnyFrameRate) {
  // A 0.3 m bar pulled by 3 m/s^2 from rest, sampled at 1/6 s (a common multiple of 30, 60, 144
  // Hz frames: 5, 10 and 24 frames).
  const double rates[3] = {30, 60, 144};
  std::vector<double> at[3];
  for (int r = 0; r < 3; ++r) {
    pendula::World world;
    pdl_JointDef j = pdltest::pendulum(0.6, 0.3, 0.3);
    j.params.gravity[2] = -3.0;
    pendula::Tree t = world.add_tree(&j, 1);
    const int per = int(std::lround(rates[r] / 6));
    for (int k = 1; k <= 6 * 3 * per; ++k) {  // 3 s
      ASSERT_EQ(world.step(1.0 / rates[r]), PDL_OK);
      if (k % per == 0) at[r].push_back(pdltest::swing_angle(t));
    }
  }
  double peak = 0, most = 0;
  for (size_t k = 0; k < at[1].size(); ++k) {
    peak = std::fmax(peak, at[1][k]);
    most = std::fmax(most, std::fmax(std::fabs(at[0][k] - at[1][k]), std::fabs(at[2][k] - at[1][k])));
  }
  std::printf("gravity from rest, 3 s: peak %.4f rad; largest difference of 30 and 144 Hz from 60 Hz %.2e rad\n", peak, most);
  EXPECT_GT(peak, 0.04);
  EXPECT_LT(most, 1e-5 * peak + 1e-7);
}

TEST(Gravity, AKinematicJointIgnoresItAndNoneSleeps) {
  pendula::World world;
  std::vector<pdl_JointDef> j(2);
  j[0] = pdltest::pendulum(0.5, 0.5);
  j[0].params.kinematic = 1;
  j[0].params.gravity[0] = 5.0;  // pinned: no effect
  j[1] = pdltest::pendulum(0.5, 0.5);
  j[1].parent = 0;
  j[1].offset[1] = -0.5;
  pendula::Tree t = world.add_tree(j.data(), 2);
  for (int k = 0; k < 120; ++k) ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
  EXPECT_EQ(pdltest::swing_angle(t, 0), 0.0);
  EXPECT_EQ(pdltest::swing_angle(t, 1), 0.0);
  EXPECT_EQ(pdl_Tree_IsSleeping(t.id()), 1);  // a pinned joint's gravity keeps nothing awake
}

TEST(Gravity, BadValuesAreRefusedAndChangeNothing) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.5);
  pendula::Tree t = world.add_tree(&j, 1);
  pdl_JointParams p;
  ASSERT_EQ(pdl_Tree_GetJointParams(t.id(), 0, &p), PDL_OK);
  p.gravity[1] = 2e3;
  EXPECT_EQ(pdl_Tree_SetJointParams(t.id(), 0, &p), PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_GRAVITY);
  EXPECT_EQ(pdl_LastError()->component, 1);
  EXPECT_EQ(pdl_LastError()->value, 2e3);
  p.gravity[1] = std::nan("");
  EXPECT_EQ(pdl_Tree_SetJointParams(t.id(), 0, &p), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_LastError()->field, PDL_FIELD_GRAVITY);
  pdl_JointParams now;
  ASSERT_EQ(pdl_Tree_GetJointParams(t.id(), 0, &now), PDL_OK);
  EXPECT_EQ(now.gravity[1], 0.0);
  for (int k = 0; k < 60; ++k) ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
  EXPECT_EQ(pdltest::swing_angle(t), 0.0);
  // At run time: a pull switched on takes effect at the next step, with nothing jumping.
  p.gravity[1] = 0.0;
  p.gravity[0] = 1.0;
  ASSERT_EQ(pdl_Tree_SetJointParams(t.id(), 0, &p), PDL_OK);
  ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
  EXPECT_GT(pdltest::swing_angle(t), 0.0);
  EXPECT_LT(pdltest::swing_angle(t), 1e-3);
}

// settleTime() measures from where gravity holds the bar, not from its target: 0 at that rest,
// and after a push the settle measured from the frames, within two frames.
TEST(Gravity, SettleTimeMeasuresFromTheRestGravityGives) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.4);
  j.params.gravity[0] = 2.0;
  pendula::Tree t = world.add_tree(&j, 1);
  for (int f = 0; f < 180; ++f) world.step(1.0 / 60);
  EXPECT_GT(std::fabs(double(t.errors()[0])) + std::fabs(double(t.errors()[1])), 0.005);  // off its target
  EXPECT_EQ(pdl_Tree_SettleTime(t.id(), -1), 0.0);
  ASSERT_EQ(t.perturb(0, 0.0, 0.0, 0.1), PDL_OK);
  const double forecast = pdl_Tree_SettleTime(t.id(), -1);
  std::vector<float> frames;
  double peak = 0;
  for (int f = 0; f < 300; ++f) {
    world.step(1.0 / 60);
    frames.push_back(t.errors()[0]);
    frames.push_back(t.errors()[1]);
    peak = std::fmax(peak, std::hypot(double(t.errors()[0]), double(t.errors()[1])));
  }
  const double ra = frames[frames.size() - 2], rb = frames.back();
  double last = 0;
  for (size_t f = 0; f < frames.size() / 2; ++f)
    if (std::hypot(frames[2 * f] - ra, frames[2 * f + 1] - rb) > 0.05 * peak) last = double(f + 1) / 60;
  std::printf("gravity 2 m/s^2 across the bar, pushed: settleTime() %.4f s, settled (from its rest) at %.4f s\n", forecast, last);
  EXPECT_NEAR(forecast, last, 2.0 / 60);
  EXPECT_EQ(pdl_Tree_SettleTime(t.id(), -1), 0.0);
}

}  // namespace
