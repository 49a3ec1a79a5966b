// pmath.h: the core's own scalar math, vectors and quaternions.
//
// Determinism: the native build and the WASM build must give bit-identical results. +, -, *, /
// and sqrt are correctly rounded IEEE operations on both, but libm's exp, log, sin, cos and atan2
// are not (glibc and musl differ in the last bits). So every transcendental function the core
// uses is written here, in double, with only correctly rounded operations, a fixed evaluation
// order and no contraction into FMA (-ffp-contract=off in both builds).
#ifndef PENDULA_PMATH_H
#define PENDULA_PMATH_H

#include <stdint.h>
#include <string.h>

namespace pdl {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = 1.57079632679489661923;
constexpr double kLn2 = 0.69314718055994530942;
constexpr double kInf = __builtin_inf();

inline bool is_finite(double x) { return x - x == 0.0; }  // false for NaN and +-Inf
inline double abs_d(double x) { return x < 0.0 ? -x : x; }
inline float abs_f(float x) { return x < 0.f ? -x : x; }
inline double sqrt_d(double x) { return __builtin_sqrt(x); }  // correctly rounded everywhere
inline float sqrt_f(float x) { return __builtin_sqrtf(x); }
inline double floor_d(double x) { return __builtin_floor(x); }  // exact everywhere

inline uint64_t bits_of(double x) { uint64_t u; memcpy(&u, &x, 8); return u; }
inline double from_bits(uint64_t u) { double x; memcpy(&x, &u, 8); return x; }

// x * 2^k for the k that exp() and log() produce (|k| <= 1100).
inline double scale2(double x, int k) {
  while (k > 1000) { x *= from_bits(uint64_t(1023 + 1000) << 52); k -= 1000; }
  while (k < -1000) { x *= from_bits(uint64_t(1023 - 1000) << 52); k += 1000; }
  return x * from_bits(uint64_t(1023 + k) << 52);
}

// e^x. Range reduction x = k ln2 + r, |r| <= ln2/2, with ln2 split in a high part of 32
// significant bits (k * kLn2Hi is exact) and the rest; then a degree-13 Taylor polynomial
// (truncation r^14/14! < 5e-18 relative) and an exact scaling by 2^k.
inline double exp_d(double x) {
  if (x != x) return x;
  if (x > 709.78) return kInf;
  if (x < -745.2) return 0.0;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double kf = floor_d(x * (1.0 / kLn2) + 0.5);
  const double r = (x - kf * kLn2Hi) - kf * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  return scale2(p, int(kf));
}

// ln x for x > 0. x = m 2^e with m in [sqrt(1/2), sqrt(2)); ln m = 2 atanh(s), s = (m-1)/(m+1),
// |s| <= 0.1716, summed to s^23 (truncation < 1e-18).
inline double log_d(double x) {
  if (x != x || x < 0.0) return __builtin_nan("");
  if (x == 0.0) return -kInf;
  if (x == kInf) return x;
  int e = 0;
  if (x < 2.2250738585072014e-308) { x *= 18014398509481984.0; e = -54; }  // subnormal: * 2^54
  uint64_t u = bits_of(x);
  e += int((u >> 52) & 0x7ff) - 1023;
  double m = from_bits((u & 0x000fffffffffffffull) | 0x3ff0000000000000ull);  // [1, 2)
  if (m > 1.41421356237309504880) { m *= 0.5; e += 1; }
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  double p = 1.0 / 23.0;
  p = p * s2 + 1.0 / 21.0;
  p = p * s2 + 1.0 / 19.0;
  p = p * s2 + 1.0 / 17.0;
  p = p * s2 + 1.0 / 15.0;
  p = p * s2 + 1.0 / 13.0;
  p = p * s2 + 1.0 / 11.0;
  p = p * s2 + 1.0 / 9.0;
  p = p * s2 + 1.0 / 7.0;
  p = p * s2 + 1.0 / 5.0;
  p = p * s2 + 1.0 / 3.0;
  p = p * s2 + 1.0;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double de = double(e);
  return de * kLn2Hi + (de * kLn2Lo + 2.0 * s * p);
}

// sin and cos of r, |r| <= pi/4: Taylor polynomials to r^17 and r^18 (truncation < 1e-19).
inline double sin_kernel(double r) {
  const double r2 = r * r;
  double p = -1.0 / 355687428096000.0;  // -1/17!
  p = p * r2 + 1.0 / 1307674368000.0;
  p = p * r2 - 1.0 / 6227020800.0;
  p = p * r2 + 1.0 / 39916800.0;
  p = p * r2 - 1.0 / 362880.0;
  p = p * r2 + 1.0 / 5040.0;
  p = p * r2 - 1.0 / 120.0;
  p = p * r2 + 1.0 / 6.0;
  return r - r * r2 * p;  // r - r^3/6 + ...
}
inline double cos_kernel(double r) {
  const double r2 = r * r;
  double p = 1.0 / 6402373705728000.0;  // 1/18!
  p = p * r2 - 1.0 / 20922789888000.0;
  p = p * r2 + 1.0 / 87178291200.0;
  p = p * r2 - 1.0 / 479001600.0;
  p = p * r2 + 1.0 / 3628800.0;
  p = p * r2 - 1.0 / 40320.0;
  p = p * r2 + 1.0 / 720.0;
  p = p * r2 - 1.0 / 24.0;
  p = p * r2 + 0.5;
  return 1.0 - r2 * p;
}

// sin and cos together. Cody-Waite reduction by pi/2 in three parts of 33 significant bits
// (fdlibm's pio2_1, pio2_2, pio2_3): k * part is exact for |k| < 2^20, so the reduced argument
// is accurate to ~1e-16 for |x| < 1.6e6 rad, far beyond what a spring step needs (w0 h < 2e5).
inline void sincos_d(double x, double* s, double* c) {
  if (!is_finite(x)) { *s = *c = __builtin_nan(""); return; }
  constexpr double kPio2_1 = 1.57079632673412561417e+00;
  constexpr double kPio2_2 = 6.07710050630396597660e-11;
  constexpr double kPio2_3 = 2.02226624871116645580e-21;
  const double kf = floor_d(x * (1.0 / kHalfPi) + 0.5);
  const double r = ((x - kf * kPio2_1) - kf * kPio2_2) - kf * kPio2_3;
  const double sr = sin_kernel(r), cr = cos_kernel(r);
  // kf may exceed the int range for absurd inputs; only its value mod 4 matters.
  const double q = kf - 4.0 * floor_d(kf * 0.25);
  switch (int(q)) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
  }
}
inline double sin_d(double x) { double s, c; sincos_d(x, &s, &c); return s; }
inline double cos_d(double x) { double s, c; sincos_d(x, &s, &c); return c; }

// atan t for t >= 0: reflect t > 1 to 1/t, shift t > tan(pi/8) by pi/4, halve the angle once
// (atan u = 2 atan(u / (1 + sqrt(1 + u^2)))), leaving |v| <= 0.2 for a series to v^25.
inline double atan_pos(double t) {
  double base = 0.0, sign = 1.0;
  if (t > 1.0) { t = 1.0 / t; base = kHalfPi; sign = -1.0; }
  double shift = 0.0;
  if (t > 0.41421356237309504880) { t = (t - 1.0) / (t + 1.0); shift = kPi / 4.0; }
  const double v = t / (1.0 + sqrt_d(1.0 + t * t));
  const double v2 = v * v;
  double p = 1.0 / 25.0;
  for (int n = 11; n >= 0; --n) p = p * -v2 + 1.0 / double(2 * n + 1);
  const double a = shift + 2.0 * v * p;
  return base + sign * a;
}
inline double atan2_d(double y, double x) {
  if (y != y || x != x) return __builtin_nan("");
  if (x == 0.0 && y == 0.0) return 0.0;
  const double ay = abs_d(y), ax = abs_d(x);
  double a;
  if (ax >= ay) a = atan_pos(ay / ax);
  else a = kHalfPi - atan_pos(ax / ay);
  if (x < 0.0) a = kPi - a;
  return y < 0.0 ? -a : a;
}

// ---- float vectors and quaternions (x, y, z, w), Hamilton convention as three.js ----

struct V3 { float x, y, z; };   // 12 bytes
struct Q4 { float x, y, z, w; };  // 16 bytes

inline V3 v3(float x, float y, float z) { return V3{x, y, z}; }
inline V3 add(V3 a, V3 b) { return V3{a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 sub(V3 a, V3 b) { return V3{a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 mul(V3 a, float s) { return V3{a.x * s, a.y * s, a.z * s}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
  return V3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(V3 a) { return sqrt_f(dot(a, a)); }

inline Q4 qidentity() { return Q4{0.f, 0.f, 0.f, 1.f}; }
inline Q4 qconj(Q4 q) { return Q4{-q.x, -q.y, -q.z, q.w}; }
inline Q4 qmul(Q4 a, Q4 b) {
  return Q4{a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
            a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
// q v q^-1 for unit q: v + 2w (u x v) + 2 u x (u x v), u = (x, y, z).
inline V3 qrot(Q4 q, V3 v) {
  const V3 u{q.x, q.y, q.z};
  const V3 t = mul(cross(u, v), 2.f);
  return add(add(v, mul(t, q.w)), cross(u, t));
}
// Unit length, or identity for a zero or non-finite quaternion.
inline Q4 qnormalize(Q4 q) {
  const float n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!(n2 > 1e-30f) || !is_finite(n2)) return qidentity();
  const float inv = 1.f / sqrt_f(n2);
  return Q4{q.x * inv, q.y * inv, q.z * inv, q.w * inv};
}
inline Q4 qload(const float* p) { return Q4{p[0], p[1], p[2], p[3]}; }
inline void qstore(float* p, Q4 q) { p[0] = q.x; p[1] = q.y; p[2] = q.z; p[3] = q.w; }
inline V3 vload(const float* p) { return V3{p[0], p[1], p[2]}; }
inline void vstore(float* p, V3 v) { p[0] = v.x; p[1] = v.y; p[2] = v.z; }

}  // namespace pdl

#endif  // PENDULA_PMATH_H
