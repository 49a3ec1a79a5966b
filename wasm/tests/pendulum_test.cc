// A single 3D pendulum in a world: settling times measured from trajectories, frame-rate
// independence, exact playback of a rotating target, the geometry of a push, maxAngle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "spring.h"
#include "testing.h"

namespace {

using pdltest::measured_settling;
using pdltest::push_and_record;

const double kZetas[] = {0.2, 0.5, 0.8, 1.0, 1.5};

TEST(Pendulum, ExactSettlingTimeAtTwoKilohertzWithinOneMillisecond) {
  for (double ts : {0.5, 1.3}) {
    for (double zeta : kZetas) {
      const auto tr = push_and_record(pdltest::world_def(), ts, zeta, 1.0 / 2000, 3 * ts);
      const double measured = measured_settling(tr, 0.05);
      EXPECT_NEAR(measured, ts, 1e-3) << "Ts " << ts << " zeta " << zeta;
    }
  }
}

// The table of README: requested 0.5 s, measured at 2 kHz, paper vs exact.
TEST(Pendulum, SettlingTimeTable) {
  std::printf("| zeta | paper: measured | paper: error | exact: measured | exact: error |\n");
  std::printf("|---|---|---|---|---|\n");
  for (double zeta : kZetas) {
    const auto paper = push_and_record(pdltest::world_def(PDL_INTEGRATOR_EXACT, PDL_SETTLING_PAPER), 0.5, zeta, 1.0 / 2000, 8.0);
    const auto exact = push_and_record(pdltest::world_def(), 0.5, zeta, 1.0 / 2000, 2.0);
    const double tp = measured_settling(paper, 0.05), te = measured_settling(exact, 0.05);
    std::printf("| %.1f | %.4f s | %+.1f%% | %.4f s | %+.2f ms |\n", zeta, tp, 100 * (tp / 0.5 - 1), te, 1000 * (te - 0.5));
    EXPECT_NEAR(te, 0.5, 1e-3);
  }
}

// Paper mode settles where the paper's envelope formula says only for small zeta; the table of
// README is this test's output (requested 0.5 s).
TEST(Pendulum, PaperSettlingTimeIsOffForModerateDamping) {
  const auto t_crit = push_and_record(pdltest::world_def(PDL_INTEGRATOR_EXACT, PDL_SETTLING_PAPER), 0.5, 1.0, 1.0 / 2000, 2.0);
  EXPECT_NEAR(measured_settling(t_crit, 0.05) / 0.5, 1.58, 0.01);  // 58% late at zeta = 1
  const auto t_07 = push_and_record(pdltest::world_def(PDL_INTEGRATOR_EXACT, PDL_SETTLING_PAPER), 0.5, 0.7, 1.0 / 2000, 2.0);
  EXPECT_NEAR(measured_settling(t_07, 0.05) / 0.5, 0.68, 0.01);  // 32% early at zeta = 0.7
}

TEST(Pendulum, AtFrameRatesNeverOutsideTheBandAfterTs) {
  for (double hz : {30.0, 60.0, 144.0}) {
    for (double zeta : kZetas) {
      const double ts = 0.5;
      const auto tr = push_and_record(pdltest::world_def(), ts, zeta, 1.0 / hz, 4 * ts);
      double worst_after = 0, peak_before = 0;
      for (size_t k = 0; k < tr.angle.size(); ++k) {
        const double t = double(k + 1) * tr.dt;
        if (t > ts) worst_after = std::max(worst_after, tr.angle[k]);
        else peak_before = std::max(peak_before, tr.angle[k]);
      }
      EXPECT_LE(worst_after, 0.05 * tr.e0 * (1 + 1e-5)) << hz << " Hz, zeta " << zeta;
      EXPECT_GT(peak_before, 0.05 * tr.e0) << hz << " Hz, zeta " << zeta;  // it did move
    }
  }
}

// The exact integrator is the flow of the ODE: the state at t = 1 s does not depend on how the
// second was cut into frames (up to float rounding).
TEST(Pendulum, ExactIntegratorIsFrameRateIndependent) {
  for (double zeta : {0.3, 1.0, 2.0}) {
    double ref_e = 0, ref_v = 0;
    for (int hz : {1000, 30, 60, 144, 7}) {
      pendula::World world;
      const pdl_JointDef j = pdltest::pendulum(0.8, zeta);
      pendula::Tree tree = world.add_tree(&j, 1);
      tree.perturb(0, 0.2, 0, 0.1);
      for (int k = 0; k < hz; ++k) world.step(1.0 / hz);
      const double e = tree.errors()[0], v = tree.rates()[0];
      if (hz == 1000) { ref_e = e; ref_v = v; continue; }
      EXPECT_NEAR(e, ref_e, 2e-6) << hz << " Hz, zeta " << zeta;
      EXPECT_NEAR(v, ref_v, 2e-5) << hz << " Hz, zeta " << zeta;
    }
    EXPECT_GT(std::fabs(ref_e), 1e-4);  // still moving at t = 1 s, or the test proves nothing
  }
}

// Verlet is not exact: it drifts from the exact flow at 30 Hz by more than the exact one does.
TEST(Pendulum, VerletIsAnApproximation) {
  const auto exact = push_and_record(pdltest::world_def(), 0.5, 0.3, 1.0 / 30, 1.0);
  const auto fine = push_and_record(pdltest::world_def(), 0.5, 0.3, 1.0 / 3000, 1.0);
  const auto verlet = push_and_record(pdltest::world_def(PDL_INTEGRATOR_VERLET), 0.5, 0.3, 1.0 / 30, 1.0);
  const double e_exact = std::fabs(exact.angle[14] - fine.angle[1499]);
  const double e_verlet = std::fabs(verlet.angle[14] - fine.angle[1499]);
  EXPECT_LT(e_exact, 1e-5);
  EXPECT_GT(e_verlet, 10 * e_exact);
  for (double a : verlet.angle) EXPECT_TRUE(std::isfinite(a));
}

// No perturbation, a target rotating every frame: the output is the input, bit for bit.
TEST(Pendulum, NoDelayBitForBit) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  pendula::Tree tree = world.add_tree(&j, 1);
  for (int f = 0; f < 1000; ++f) {
    const double ang = 0.013 * f, s = std::sin(ang), c = std::cos(ang);
    float q[4] = {float(0.3 * s), float(0.5 * s), float(0.1 * c), float(c)};
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& x : q) x /= n;
    std::memcpy(tree.local_rotations().data, q, sizeof(q));
    const double pos[3] = {0.01 * f, 0, 0}, rot[4] = {0, std::sin(0.002 * f), 0, std::cos(0.002 * f)};
    ASSERT_EQ(tree.set_root_transform(pos, rot), PDL_OK);
    ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
    ASSERT_EQ(std::memcmp(tree.output_rotations().data, q, sizeof(q)), 0) << "frame " << f;
    ASSERT_EQ(tree.errors()[0], 0.f);
  }
}

// The push: the error becomes the angle between A1->B1 and A1->B3 (son pursuit on one joint),
// seen in the target frame, whatever the target frame's orientation.
TEST(Pendulum, PushRotatesTheBarAboutItsAnchor) {
  pdl_WorldDef wd = pdltest::world_def();
  pendula::World world(wd);
  pdl_JointDef j = pdltest::pendulum(0.5, 0.5, 2.0);
  j.offset[0] = 1.0;
  const double root_pos[3] = {3, 4, 5};
  const double h = std::sqrt(0.5);
  const double root_rot[4] = {0, 0, h, h};  // 90 degrees about +Z: the bar -Y points to +X
  pendula::Tree tree = world.add_tree(&j, 1, root_pos, root_rot);
  // Anchor: root + R * offset = (3, 5, 5); mass point: anchor + R * (0, -2, 0) = (5, 5, 5).
  EXPECT_NEAR(tree.joint_positions()[0], 3.f, 1e-6f);
  EXPECT_NEAR(tree.joint_positions()[1], 5.f, 1e-6f);
  EXPECT_NEAR(tree.tail_positions()[0], 5.f, 1e-6f);
  EXPECT_NEAR(tree.tail_positions()[1], 5.f, 1e-6f);
  // Push the mass up by 1 m (world +Y): the bar turns by atan(1 / 2) toward +Y.
  tree.perturb(0, 0, 1, 0);
  // A tiny step, so that the error is still (almost) the push itself.
  world.step(1e-6);
  EXPECT_NEAR(pdltest::swing_angle(tree), std::atan2(1.0, 2.0), 1e-5);
  // And the mass point sits on the circle of radius 2 around the anchor, toward (5, 6, 5).
  const double dx = tree.tail_positions()[0] - 3.0, dy = tree.tail_positions()[1] - 5.0;
  EXPECT_NEAR(std::hypot(dx, dy), 2.0, 1e-5);
  EXPECT_NEAR(std::atan2(dy, dx), std::atan2(1.0, 2.0), 1e-5);
}

TEST(Pendulum, MaxAngleClampsTheSwing) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.2, 1.0);
  j.params.max_angle = 0.3;
  pendula::Tree tree = world.add_tree(&j, 1);
  tree.perturb(0, 5, 0, 0);  // would be atan(5) = 1.37 rad
  world.step(1e-5);
  EXPECT_NEAR(pdltest::swing_angle(tree), 0.3, 1e-4);  // clamped at the push
  double worst = 0;
  for (int k = 0; k < 120; ++k) {
    world.step(1.0 / 60);
    worst = std::max(worst, pdltest::swing_angle(tree));
  }
  EXPECT_LE(worst, 0.3 + 1e-6);
}

TEST(Pendulum, KinematicJointIgnoresPushes) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.2, 1.0);
  j.params.kinematic = 1;
  pendula::Tree tree = world.add_tree(&j, 1);
  tree.perturb(0, 1, 0, 0);
  world.step(1.0 / 60);
  EXPECT_EQ(pdltest::swing_angle(tree), 0.0);
  EXPECT_EQ(tree.output_rotations()[3], 1.f);
}

// Changing the settling time mid-swing keeps the error and its rate, and the new time holds.
TEST(Pendulum, RuntimeParameterChangeKeepsTheState) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.5, 1.0);
  pendula::Tree tree = world.add_tree(&j, 1);
  tree.perturb(0, 0.3, 0, 0);
  for (int k = 0; k < 5; ++k) world.step(1.0 / 60);
  const float e = tree.errors()[0], v = tree.rates()[0];
  pdl_JointParams p = tree.params(0);
  p.settling_time = 2.0;
  ASSERT_EQ(tree.set_params(0, p), PDL_OK);
  EXPECT_EQ(tree.errors()[0], e);
  EXPECT_EQ(tree.rates()[0], v);
  EXPECT_EQ(tree.params(0).settling_time, 2.0);
  world.step(1e-4);
  EXPECT_NEAR(tree.errors()[0], e + v * 1e-4, 1e-5);
}

}  // namespace

namespace {

// The target position is the bar's end on its target direction: the tail with no error, the
// rest position while pushed away from it.
TEST(Pendulum, TargetPositions) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.5, 1.0);
  pendula::Tree tree = world.add_tree(&j, 1);
  const pendula::FloatSpan target = tree.view(PDL_VIEW_TARGET_POSITIONS, 3);
  ASSERT_EQ(pdl_Tree_UpdateTargets(tree.id()), PDL_OK);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(target[c], tree.tail_positions()[c]);
  tree.perturb(0, 0.5, 0, 0);
  const float before = target[0];
  world.step(1.0 / 60);
  EXPECT_GT(std::fabs(tree.tail_positions()[0]), 0.1f);
  EXPECT_EQ(target[0], before);  // on demand: the step leaves it
  ASSERT_EQ(pdl_Tree_UpdateTargets(tree.id()), PDL_OK);
  EXPECT_NEAR(target[0], 0.f, 1e-6f);
  EXPECT_NEAR(target[1], -1.f, 1e-6f);
  EXPECT_EQ(pdl_Tree_UpdateTargets(0), PDL_ERR_INVALID_HANDLE);
}

}  // namespace

namespace {

// Wind on a single pendulum is a constant forcing integrated exactly: the same state at t = 1 s
// whatever the frame rate, relaxing to the steady angle a / (L w0^2).
TEST(Pendulum, WindIsExactAtAnyFrameRate) {
  double ref = 0;
  for (int hz : {1000, 7, 30, 144}) {
    pendula::World world;
    pdl_JointDef j = pdltest::pendulum(0.6, 0.3, 0.5);
    pendula::Tree tree = world.add_tree(&j, 1);
    const pdl_WindDef wind = {{1, 0, 0}, 2.0, 0.0, 0.0};
    ASSERT_EQ(pdl_World_SetWind(world.id(), &wind, 1), PDL_OK);
    for (int k = 0; k < hz; ++k) world.step(1.0 / hz);
    if (hz == 1000) { ref = tree.errors()[0]; continue; }
    EXPECT_NEAR(tree.errors()[0], ref, 2e-6) << hz;
  }
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.6, 0.7, 0.5);
  pendula::Tree tree = world.add_tree(&j, 1);
  const pdl_WindDef wind = {{0, 0, 3}, 2.0, 0.0, 0.0};
  ASSERT_EQ(pdl_World_SetWind(world.id(), &wind, 1), PDL_OK);
  for (int k = 0; k < 300; ++k) world.step(1.0 / 60);
  const double w0 = pdl::unit_settling_time(0.7, 0.05) / 0.6;
  // Toward world +Z: the b angle; the hanging bar's target frame (+Y turned by pi about X onto
  // -Y) has its Z along world -Z, hence the sign.
  EXPECT_NEAR(tree.errors()[1], -2.0 / (0.5 * w0 * w0), 1e-5);
  EXPECT_GT(tree.tail_positions()[2], 0.01f);
  EXPECT_EQ(tree.errors()[0], 0.f);
  const pdl_WindDef bad = {{0, 0, 0}, 1.0, 0.0, 0.0};
  EXPECT_EQ(pdl_World_SetWind(world.id(), &bad, 1), PDL_ERR_OUT_OF_RANGE);
}

}  // namespace

namespace {

// Garbage in the animation views (NaN, infinities, zero quaternions) never reaches an output.
TEST(Pendulum, NonFiniteInputRotationsOutputIdentity) {
  pendula::World world;
  pdl_JointDef j = pdltest::pendulum(0.5, 0.5);
  pendula::Tree tree = world.add_tree(&j, 1);
  const float bad[][4] = {{NAN, 0, 0, 1}, {0, -INFINITY, 0, 1}, {0, 0, 0, 0}};
  for (const auto& q : bad) {
    std::memcpy(tree.local_rotations().data, q, sizeof(q));
    ASSERT_EQ(world.step(1.0 / 60), PDL_OK);
    const float* out = tree.output_rotations().data;
    EXPECT_EQ(out[0], 0.f);
    EXPECT_EQ(out[3], 1.f);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(tree.tail_positions()[c]));
  }
}

}  // namespace
