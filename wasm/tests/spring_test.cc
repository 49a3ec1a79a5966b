// Settling time -> gains and the two integrators, checked against independent computations.
#include <gtest/gtest.h>

#include <cmath>

#include "spring.h"

namespace {

// The unit step response by brute force: RK4 at a tiny step, scanning for the last exit from
// the band. Independent of the closed form the core uses.
double brute_settling(double zeta, double tol) {
  const double h = 1e-4;
  double x = 1, v = 0, t = 0, last = 0;
  auto acc = [&](double xx, double vv) { return -(xx + 2 * zeta * vv); };
  const double t_end = 40.0 / std::min(zeta, 1.0) + 30 * zeta;
  while (t < t_end) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (std::fabs(x) > tol && std::fabs(xn) <= tol) last = t + h * (std::fabs(x) - tol) / (std::fabs(x) - std::fabs(xn));
    x = xn;
    t += h;
  }
  return last;
}

TEST(Spring, UnitSettlingTimeMatchesBruteForce) {
  for (double zeta : {0.05, 0.2, 0.3, 0.43, 0.5, 0.69, 0.7, 0.8, 0.95, 0.999, 1.0, 1.001, 1.5, 3.0}) {
    const double t1 = pdl::unit_settling_time(zeta, 0.05);
    EXPECT_NEAR(t1, brute_settling(zeta, 0.05), 2e-4) << "zeta " << zeta;
  }
}

TEST(Spring, KnownValues) {
  // Critical damping: (1 + t) e^-t = 0.05 at t = 4.7439 (the paper's 3.0 is 58% short).
  EXPECT_NEAR(pdl::unit_settling_time(1.0, 0.05), 4.74386, 1e-5);
  EXPECT_NEAR(pdl::unit_settling_time(1.0, 0.05) / 3.0, 1.5813, 1e-3);
  // Paper mode: zeta w0 = -ln(tol) / Ts exactly.
  for (double zeta : {0.2, 0.5, 1.0, 1.5})
    EXPECT_DOUBLE_EQ(pdl::natural_frequency(0.5, zeta, true, 0.05), -std::log(0.05) / (zeta * 0.5));
  EXPECT_DOUBLE_EQ(pdl::natural_frequency(0.5, 0.7, false, 0.05), pdl::unit_settling_time(0.7, 0.05) / 0.5);
}

TEST(Spring, ContinuousAcrossCriticalDamping) {
  const double below = pdl::unit_settling_time(1.0 - 1e-9, 0.05);
  const double at = pdl::unit_settling_time(1.0, 0.05);
  const double above = pdl::unit_settling_time(1.0 + 1e-9, 0.05);
  EXPECT_NEAR(below, at, 1e-6);
  EXPECT_NEAR(above, at, 1e-6);
}

TEST(Spring, ExtremeDampingStaysFinite) {
  for (double zeta : {1e-3, 1e3}) {
    const double t1 = pdl::unit_settling_time(zeta, 0.05);
    EXPECT_TRUE(std::isfinite(t1) && t1 > 0) << zeta;
    const double w0 = t1 / 1e-3;  // the stiffest allowed spring
    const pdl::Transition p = pdl::exact_transition(w0, zeta, 1.0);
    EXPECT_TRUE(std::isfinite(p.p00) && std::isfinite(p.p01) && std::isfinite(p.p10) && std::isfinite(p.p11));
  }
  // zeta = 1e3: the slow mode decays at ~1 / (2 zeta), T1 ~ 2 zeta ln 20.
  EXPECT_NEAR(pdl::unit_settling_time(1e3, 0.05), 2e3 * std::log(20.0), 5.0);
}

// The transition is the flow of the ODE: P(h1 + h2) = P(h2) P(h1), and P(0) = I.
TEST(Spring, TransitionComposes) {
  for (double zeta : {0.2, 1.0, 1.5}) {
    const double w0 = 9.0;
    const pdl::Transition a = pdl::exact_transition(w0, zeta, 0.01);
    const pdl::Transition b = pdl::exact_transition(w0, zeta, 0.02);
    const pdl::Transition c = pdl::exact_transition(w0, zeta, 0.03);
    EXPECT_NEAR(b.p00 * a.p00 + b.p01 * a.p10, c.p00, 1e-6);
    EXPECT_NEAR(b.p00 * a.p01 + b.p01 * a.p11, c.p01, 1e-6);
    EXPECT_NEAR(b.p10 * a.p00 + b.p11 * a.p10, c.p10, 1e-5);
    EXPECT_NEAR(b.p10 * a.p01 + b.p11 * a.p11, c.p11, 1e-6);
    const pdl::Transition z = pdl::exact_transition(w0, zeta, 0.0);
    EXPECT_EQ(z.p00, 1.f);
    EXPECT_EQ(z.p01, 0.f);
    EXPECT_EQ(z.p11, 1.f);
  }
}

// Verlet converges to the closed form as h shrinks, and substeps keep w0 h <= 0.5.
TEST(Spring, VerletTracksTheExactSolution) {
  const double zeta = 0.5, w0 = 10.0;
  EXPECT_EQ(pdl::verlet_substeps(w0, zeta, 1.0 / 60), 1);
  EXPECT_EQ(pdl::verlet_substeps(w0, zeta, 1.0 / 10), 2);
  EXPECT_EQ(pdl::verlet_substeps(100.0, zeta, 1.0 / 30), 7);
  EXPECT_EQ(pdl::verlet_substeps(240.0, 2.25, 0.032), 35);  // the damping bound: 2 zeta w0 h = 34.6
  // Heavily damped and stiff, at a coarse step: it decays instead of diverging.
  float hx = 1, hv = 0;
  const int n = pdl::verlet_substeps(240.0, 2.25, 0.45);
  for (int i = 0; i < 100; ++i) pdl::verlet_step(240.f, 2.25f, 0.45f, n, 0.f, &hx, &hv);
  EXPECT_LT(std::fabs(hx), 1e-6);
  float x = 1, v = 0;
  for (int i = 0; i < 1000; ++i) pdl::verlet_step(float(w0), float(zeta), 1e-3f, 1, 0.f, &x, &v);
  const pdl::Transition p = pdl::exact_transition(w0, zeta, 1.0);
  EXPECT_NEAR(x, p.p00, 5e-3);
}

}  // namespace
