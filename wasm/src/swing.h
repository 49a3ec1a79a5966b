// swing.h: the two-angle swing error of a pendulum and its exponential map.
//
// In a joint's target frame G the bar at rest is +Y. The error e = (a, b) holds the angles in the
// XY and ZY planes of the paper (two springs, no spiral); for a finite deflection the bar is +Y
// rotated about the axis (b, 0, -a) / |e| by |e|:
//     bar(e) = (a sin|e| / |e|, cos|e|, b sin|e| / |e|),
// which is (sin a, cos a, 0) for b = 0 and (0, cos b, sin b) for a = 0, and has no singularity
// below |e| = pi (the antipode, excluded by maxAngle <= pi - 0.01).
#ifndef PENDULA_SWING_H
#define PENDULA_SWING_H

#include "pmath.h"

namespace pdl {

// Everything a step needs of the swing e = (a, b), theta = |e| <= pi, without a trig call: sin x / x
// and cos x for x = theta / 2 are Taylor polynomials in u = x^2 <= pi^2/4 (to x^14 each:
// truncation below 1e-10), in double, by Estrin's scheme (short dependency chains). Then, exactly
// in the algebra:
//   the rotation of +Y onto bar(e) is about (b, 0, -a) / theta by theta: (b hs, 0, -a hs, hc),
//   bar(e) = (a sinc, cos, b sinc), with sinc = sin(theta) / theta = S C, cos(theta) = 1 - 2 u S^2.
struct Swing {
  float hs;    // sin(theta / 2) / theta
  float hc;    // cos(theta / 2)
  float sinc;  // sin(theta) / theta
  float cos;   // cos(theta)
};
inline Swing swing_of(float a, float b) {
  const double u = 0.25 * (double(a) * a + double(b) * b), u2 = u * u, u4 = u2 * u2;
  // sin x / x = sum (-1)^k u^k / (2k+1)!, cos x = sum (-1)^k u^k / (2k)!, k <= 7
  const double s = ((1.0 - u * (1.0 / 6.0)) + u2 * (1.0 / 120.0 - u * (1.0 / 5040.0))) +
                   u4 * ((1.0 / 362880.0 - u * (1.0 / 39916800.0)) + u2 * (1.0 / 6227020800.0 - u * (1.0 / 1307674368000.0)));
  const double c = ((1.0 - u * 0.5) + u2 * (1.0 / 24.0 - u * (1.0 / 720.0))) +
                   u4 * ((1.0 / 40320.0 - u * (1.0 / 3628800.0)) + u2 * (1.0 / 479001600.0 - u * (1.0 / 87178291200.0)));
  return Swing{float(0.5 * s), float(c), float(s * c), float(1.0 - 2.0 * u * s * s)};
}

// The rotation of +Y onto bar(e): about (b, 0, -a) / |e| by |e|.
inline Q4 swing_rotation(float a, float b) {
  const Swing s = swing_of(a, b);
  return Q4{b * s.hs, 0.f, -a * s.hs, s.hc};
}

// bar(e), unit length.
inline V3 swing_bar(float a, float b) {
  const Swing s = swing_of(a, b);
  return V3{a * s.sinc, s.cos, b * s.sinc};
}

// swing_bar in float, to a few ulps of float (the polynomials of swing_of to x^12, truncation
// below 1e-8): for the step's own estimates, where float rounding is below everything else.
inline V3 swing_bar_f(float a, float b) {
  const float u = 0.25f * (a * a + b * b), u2 = u * u, u4 = u2 * u2;
  const float s = ((1.f - u * (1.f / 6.f)) + u2 * (1.f / 120.f - u * (1.f / 5040.f))) +
                  u4 * ((1.f / 362880.f - u * (1.f / 39916800.f)) + u2 * (1.f / 6227020800.f));
  const float c = ((1.f - u * 0.5f) + u2 * (1.f / 24.f - u * (1.f / 720.f))) +
                  u4 * ((1.f / 40320.f - u * (1.f / 3628800.f)) + u2 * (1.f / 479001600.f));
  const float sinc = s * c;
  return V3{a * sinc, 1.f - 2.f * u * s * s, b * sinc};
}

// atan2(y, x) for y > 0, to 5e-10: t = min/max in [0, 1], moved to |t| <= tan(pi/8) by
// atan t = pi/4 + atan((t - 1) / (t + 1)), then the series to t^19 (truncation < 5e-10).
inline double atan2_up(double y, double x) {
  const double ax = abs_d(x);
  const bool flip = y > ax;
  double t = flip ? ax / y : y / ax;
  double a = 0.0;
  if (t > 0.41421356237309504880) { t = (t - 1.0) / (t + 1.0); a = kPi / 4.0; }
  const double t2 = t * t;
  double p = 1.0 / 19.0;
  p = 1.0 / 17.0 - t2 * p;
  p = 1.0 / 15.0 - t2 * p;
  p = 1.0 / 13.0 - t2 * p;
  p = 1.0 / 11.0 - t2 * p;
  p = 1.0 / 9.0 - t2 * p;
  p = 1.0 / 7.0 - t2 * p;
  p = 1.0 / 5.0 - t2 * p;
  p = 1.0 / 3.0 - t2 * p;
  p = 1.0 - t2 * p;
  a += t * p;
  if (flip) a = kHalfPi - a;
  return x < 0.0 ? kPi - a : a;
}

// The inverse: the error whose bar points along d (any length > 0) in the target frame, that is
// theta (dx, dz) / s with s = |(dx, dz)| and theta = atan2(s, dy).
// Up to 45 degrees (s <= dy), without a square root and with one division: theta / s =
// atan(t) / (t dy) for t = s / dy <= 1, and atan(t) / t = Q(t^2) / P(t^2), the 10th convergent of
// its continued fraction (1 + t^2 / (3 + 4 t^2 / (5 + 9 t^2 / ...))), integer coefficients, within
// 5e-9 on [0, 1]. Written homogeneous in (s^2, dy^2), so t^2 is never formed.
// Beyond 45 degrees: the general atan2. For d along -Y exactly (the antipode) the direction is
// ambiguous: +X is chosen.
__attribute__((always_inline)) inline void swing_error(V3 d, float* a, float* b) {
  const double dx = d.x, dy = d.y, dz = d.z;
  const double r = dx * dx + dz * dz, y2 = dy * dy;
  double k;
  if (dy > 0.0 && r <= y2) {
    // Q and P times dy^10: sum c_i r^i y2^(5-i) = (c0 y2^2 + c1 r y2 + c2 r^2) y2^3 +
    // (c3 y2^2 + c4 r y2 + c5 r^2) r^3, the four brackets side by side.
    const double r2 = r * r, r3 = r2 * r, y6 = y2 * y2 * y2;
    const double qa = (13749310575.0 * y2 + 31426995600.0 * r) * y2 + 24861326490.0 * r2;
    const double qb = (7913505600.0 * y2 + 865153575.0 * r) * y2 + 14745600.0 * r2;
    const double pa = (13749310575.0 * y2 + 36010099125.0 * r) * y2 + 34114830750.0 * r2;
    const double pb = (14047283250.0 * y2 + 2341213875.0 * r) * y2 + 108056025.0 * r2;
    k = (qa * y6 + qb * r3) / ((pa * y6 + pb * r3) * dy);
  } else if (r == 0.0) {
    *a = dy < 0.0 ? float(kPi) : 0.f;
    *b = 0.f;
    return;
  } else {
    const double s = sqrt_d(r);
    k = atan2_up(s, dy) / s;
  }
  *a = float(dx * k);
  *b = float(dz * k);
}

// The shortest rotation taking +Y onto the unit vector u; for u = -Y, pi about +X.
inline Q4 rotation_from_y(V3 u) {
  const float d = u.y;  // dot(Y, u)
  if (d < -0.999999f) return Q4{1.f, 0.f, 0.f, 0.f};
  // q = (Y x u, 1 + Y.u) normalised; Y x u = (u.z, 0, -u.x).
  return qnormalize(Q4{u.z, 0.f, -u.x, 1.f + d});
}

}  // namespace pdl

#endif  // PENDULA_SWING_H
