// The core's own transcendental functions against libm: within a few ulps over the ranges the
// spring math uses (they must be accurate, and they are deterministic by construction).
#include <gtest/gtest.h>

#include <cmath>

#include "pmath.h"

namespace {

double rel_err(double got, double want) {
  if (want == 0.0) return std::fabs(got);
  return std::fabs(got - want) / std::fabs(want);
}

TEST(Math, ExpMatchesLibm) {
  double worst = 0;
  for (double x = -740.0; x <= 709.0; x += 0.37117) worst = std::max(worst, rel_err(pdl::exp_d(x), std::exp(x)));
  for (double x = -1.0; x <= 1.0; x += 1e-3) worst = std::max(worst, rel_err(pdl::exp_d(x), std::exp(x)));
  EXPECT_LT(worst, 4e-16);
  EXPECT_EQ(pdl::exp_d(0.0), 1.0);
  EXPECT_EQ(pdl::exp_d(-800.0), 0.0);
  EXPECT_TRUE(std::isinf(pdl::exp_d(710.0)));
  EXPECT_TRUE(std::isnan(pdl::exp_d(NAN)));
}

TEST(Math, LogMatchesLibm) {
  double worst = 0;
  for (double x = 1e-300; x < 1e300; x *= 1.7311) worst = std::max(worst, std::fabs(pdl::log_d(x) - std::log(x)) / std::max(1.0, std::fabs(std::log(x))));
  for (double x = 0.5; x <= 2.0; x += 1e-4) worst = std::max(worst, std::fabs(pdl::log_d(x) - std::log(x)));
  EXPECT_LT(worst, 4e-16);
  EXPECT_EQ(pdl::log_d(1.0), 0.0);
  EXPECT_NEAR(pdl::log_d(0.05), std::log(0.05), 1e-16);
  EXPECT_NEAR(pdl::log_d(4.9e-324), std::log(4.9e-324), 1e-12);  // subnormal
  EXPECT_TRUE(std::isnan(pdl::log_d(-1.0)));
}

TEST(Math, SinCosMatchLibm) {
  double worst = 0;
  for (double x = -1e5; x <= 1e5; x += 1.3711) {
    double s, c;
    pdl::sincos_d(x, &s, &c);
    worst = std::max(worst, std::max(std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))));
  }
  for (double x = -7.0; x <= 7.0; x += 1e-4) {
    double s, c;
    pdl::sincos_d(x, &s, &c);
    worst = std::max(worst, std::max(std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(pdl::sin_d(0.0), 0.0);
  EXPECT_EQ(pdl::cos_d(0.0), 1.0);
}

TEST(Math, Atan2MatchesLibm) {
  double worst = 0;
  for (double y = -3.0; y <= 3.0; y += 0.0173)
    for (double x = -3.0; x <= 3.0; x += 0.0191) worst = std::max(worst, std::fabs(pdl::atan2_d(y, x) - std::atan2(y, x)));
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(pdl::atan2_d(0.0, 1.0), 0.0);
  EXPECT_NEAR(pdl::atan2_d(1.0, 0.0), M_PI / 2, 1e-16);
  EXPECT_NEAR(pdl::atan2_d(0.0, -1.0), M_PI, 1e-15);
}

TEST(Math, QuaternionRotation) {
  // 90 degrees about +Z takes +X to +Y.
  const float h = float(std::sqrt(0.5));
  const pdl::V3 r = pdl::qrot(pdl::Q4{0, 0, h, h}, pdl::V3{1, 0, 0});
  EXPECT_NEAR(r.x, 0.f, 1e-7f);
  EXPECT_NEAR(r.y, 1.f, 1e-7f);
  EXPECT_NEAR(r.z, 0.f, 1e-7f);
  const pdl::Q4 n = pdl::qnormalize(pdl::Q4{0, 0, 0, 0});
  EXPECT_EQ(n.w, 1.f);
}

}  // namespace
