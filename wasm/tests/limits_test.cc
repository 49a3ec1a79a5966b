// Anatomical limits (issue 13, point 3): the bar stays in an elliptical cone about the joint's rest
// direction relative to its parent's output, in both target spaces, at 30, 60 and 144 Hz, however
// hard it is pushed; a limited joint still settles on time; bad limits are refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "testing.h"

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

struct Vec { double x, y, z; };
Vec at(const float* v, int i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }
Vec sub(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double angle(Vec a, Vec b) {
  const double d = a.x * b.x + a.y * b.y + a.z * b.z, n = std::sqrt((a.x * a.x + a.y * a.y + a.z * a.z) * (b.x * b.x + b.y * b.y + b.z * b.z));
  return std::acos(std::fmax(-1.0, std::fmin(1.0, d / n)));
}

// A chain hanging along -Y from a kinematic root: joint i's bar [0, -len, 0], its anchor the
// previous mass point. Joint `limited` gets the cone (A, B).
std::vector<pdl_JointDef> chain(int n, double A, double B, int limited, int space) {
  std::vector<pdl_JointDef> j(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    pdl_DefaultJointDef(&j[size_t(i)]);
    j[size_t(i)].parent = i - 1;
    j[size_t(i)].tail[1] = -0.5;
    if (i > 0) j[size_t(i)].offset[1] = -0.5;
    j[size_t(i)].params.damping_ratio = 0.3;
    j[size_t(i)].params.target_space = space;
  }
  j[0].params.kinematic = 1;
  j[size_t(limited)].params.limit_swing[0] = A;
  j[size_t(limited)].params.limit_swing[1] = B;
  return j;
}

TEST(Limits, ABarStaysInItsConeRelativeToItsParentAtAnyFrameRate) {
  {  // the control: unlimited, the same push swings the joint (relative to its parent) far past the cone
    pendula::World world;
    const std::vector<pdl_JointDef> j = chain(3, 3.14159265358979323846, 3.14159265358979323846, 2, PDL_SPACE_WORLD);
    pendula::Tree t = world.add_tree(j.data(), 3);
    ASSERT_EQ(t.perturb(2, 1.0, 0.0, 0.4), PDL_OK);
    const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
    const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
    double reached = 0;
    for (int f = 0; f < 120; ++f) {
      ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
      reached = std::fmax(reached, angle(sub(at(tails, 2), at(anchors, 2)), sub(at(tails, 1), at(anchors, 1))));
    }
    EXPECT_GT(reached, 0.5);
  }
  for (int space : {PDL_SPACE_WORLD, PDL_SPACE_PARENT}) {
    for (double hz : {30.0, 60.0, 144.0}) {
      for (int limited : {1, 2}) {  // under the kinematic root, or under a free joint that swings too
        pendula::World world;
        const std::vector<pdl_JointDef> j = chain(3, 0.3, 0.3, limited, space);
        pendula::Tree t = world.add_tree(j.data(), 3);
        ASSERT_EQ(t.perturb(2, 1.0, 0.0, 0.4), PDL_OK);  // hard: unlimited it swings past 1 rad
        const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
        const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
        double worst = 0, reached = 0;
        for (int f = 0; f < int(2 * hz); ++f) {
          ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / hz), PDL_OK);
          // The rest direction of the limited joint: its parent's bar (every bar is [0, -len, 0]).
          const Vec rest = sub(at(tails, limited - 1), at(anchors, limited - 1));
          const double rel = angle(sub(at(tails, limited), at(anchors, limited)), rest);
          worst = std::fmax(worst, rel - 0.3);
          reached = std::fmax(reached, rel);
        }
        EXPECT_LE(worst, 1 * kDegree) << "space " << space << ", " << hz << " Hz, joint " << limited;
        EXPECT_GT(reached, 0.2) << "the push reaches the limit (unlimited: past 0.5 rad, above)";
      }
    }
  }
}

TEST(Limits, AnEllipticalConeHasTwoHalfAngles) {
  // 'parent' space, identity animation, identity rest: the errors are the cone's coordinates.
  for (int axis = 0; axis < 2; ++axis) {
    pendula::World world;
    const std::vector<pdl_JointDef> j = chain(2, 0.2, 0.6, 1, PDL_SPACE_PARENT);
    pendula::Tree t = world.add_tree(j.data(), 2);
    ASSERT_EQ(t.perturb(1, axis == 0 ? 1.0 : 0.0, 0.0, axis == 0 ? 0.0 : 1.0), PDL_OK);
    double a = 0, b = 0, outside = 0;
    for (int f = 0; f < 120; ++f) {
      ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
      const pendula::FloatSpan e = t.errors();
      a = std::fmax(a, std::fabs(double(e[2]))); b = std::fmax(b, std::fabs(double(e[3])));
      outside = std::fmax(outside, std::hypot(e[2] / 0.2, e[3] / 0.6) - 1.0);
    }
    std::printf("elliptical cone (0.2, 0.6), push along %s: |a| up to %.4f, |b| up to %.4f\n", axis == 0 ? "X" : "Z", a, b);
    EXPECT_LE(outside, 1e-4);
    if (axis == 0) EXPECT_GT(std::fmax(a, b), 0.18);  // up against the narrow half-angle
    else EXPECT_GT(std::fmax(a, b), 0.54);            // and the wide one
  }
}

TEST(Limits, TheRestRotationTurnsTheCone) {
  // The cone about a rest rotation of 0.8 rad about Z: the animation (straight down) is outside
  // it, so the joint sits on its edge, 0.8 - 0.3 = 0.5 rad from straight down, with no push.
  pendula::World world;
  std::vector<pdl_JointDef> j = chain(2, 0.3, 0.3, 1, PDL_SPACE_WORLD);
  j[1].params.limit_rest[2] = std::sin(0.4);
  j[1].params.limit_rest[3] = std::cos(0.4);
  pendula::Tree t = world.add_tree(j.data(), 2);
  const float* tails = pdl_Tree_GetView(t.id(), PDL_VIEW_TAIL_POSITIONS);
  const float* anchors = pdl_Tree_GetView(t.id(), PDL_VIEW_JOINT_POSITIONS);
  for (int f = 0; f < 120; ++f) ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
  const double from_down = angle(sub(at(tails, 1), at(anchors, 1)), {0, -1, 0});
  EXPECT_NEAR(from_down, 0.5, 1 * kDegree);
}

TEST(Limits, ALimitedJointStillSettlesOnTime) {
  // Ts 0.5 s: pushed into its limit, it is back within 5% of its peak by Ts after the push, at
  // 60 Hz (one frame of slack), as the unlimited joint is.
  for (double A : {0.3, 3.14159265358979323846}) {
    pendula::World world;
    std::vector<pdl_JointDef> j = chain(2, A, A, 1, PDL_SPACE_WORLD);
    j[1].params.damping_ratio = 0.6;
    pendula::Tree t = world.add_tree(j.data(), 2);
    ASSERT_EQ(t.perturb(1, 0.6, 0.0, 0.0), PDL_OK);
    double peak = 0, last_out = 0;
    for (int f = 1; f <= 120; ++f) {
      ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 60), PDL_OK);
      const double e = pdltest::swing_angle(t, 1);
      peak = std::fmax(peak, e);
      if (e > 0.05 * peak) last_out = f / 60.0;
    }
    std::printf("limit %.2f rad: peak %.3f rad, last above 5%% of it at %.3f s (Ts 0.5 s)\n", A, peak, last_out);
    EXPECT_LE(last_out, 0.5 + 1.0 / 60) << "limit " << A;
  }
}

// The soft edge: a joint swung into its limit by its own dynamics (a gust of wind: the rate
// carries it, not a push's jumps, which the hard stop takes) is braked over the outer 15% of the
// cone, so its rate changes smoothly: at 240 Hz the largest change of the rate in one frame is a
// small share of the speed it arrived with (a hard stop drops all of it in one frame), and it
// never passes the edge by more than 1 degree.
TEST(Limits, TheEdgeIsSoft) {
  pendula::World world;
  std::vector<pdl_JointDef> j = chain(2, 0.4, 0.4, 1, PDL_SPACE_PARENT);
  j[1].params.damping_ratio = 0.5;
  pendula::Tree t = world.add_tree(j.data(), 2);
  const pdl_WindDef wind = {{1, 0, 0}, 40.0, 0.0, 0.0};  // about 0.8 rad of equilibrium, unlimited
  ASSERT_EQ(pdl_World_SetWind(world.id(), &wind, 1), PDL_OK);
  double speed = 0, jump = 0, last = 0, most = 0;
  for (int f = 0; f < 240; ++f) {
    ASSERT_EQ(pdl_World_Step(world.id(), 1.0 / 240), PDL_OK);
    const pendula::FloatSpan v = t.rates(), e = t.errors();
    const double rate = std::hypot(double(v[2]), double(v[3])), angle = std::hypot(double(e[2]), double(e[3]));
    if (angle < 0.4 * 0.85) speed = std::fmax(speed, rate);  // before the zone
    else jump = std::fmax(jump, std::fabs(rate - last));
    last = rate;
    most = std::fmax(most, angle);
  }
  std::printf("soft edge: arrives at %.3f rad/s, the largest change of its rate in one 240 Hz frame in the zone %.3f rad/s; the most %.4f rad (limit 0.4)\n",
              speed, jump, most);
  EXPECT_GT(speed, 0.5);
  EXPECT_LT(jump, 0.25 * speed);
  EXPECT_LE(most, 0.4 + 1 * kDegree);
}

TEST(Limits, BadLimitsAreRefusedByName) {
  pendula::World world;
  std::vector<pdl_JointDef> j = chain(2, 0.3, 0.3, 1, PDL_SPACE_WORLD);
  auto refused = [&](pdl_Status status, pdl_Field field, int component) {
    EXPECT_EQ(pdl_World_AddTree(world.id(), j.data(), 2, nullptr, nullptr), 0u);
    EXPECT_EQ(pdl_LastError()->status, status);
    EXPECT_EQ(pdl_LastError()->field, field);
    EXPECT_EQ(pdl_LastError()->joint, 1);
    if (component >= 0) EXPECT_EQ(pdl_LastError()->component, component);
    j = chain(2, 0.3, 0.3, 1, PDL_SPACE_WORLD);
  };
  j[1].params.limit_swing[1] = 0.0; refused(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_SWING, 1);
  j[1].params.limit_swing[0] = NAN; refused(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_LIMIT_SWING, 0);
  j[1].params.limit_swing[0] = 4.0; refused(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_SWING, 0);
  j[1].params.limit_rest[3] = 0.0; refused(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_LIMIT_REST, -1);
  EXPECT_EQ(pdl_World_TreeCount(world.id()), 0);
}

}  // namespace
