// wind.cc: the world's wind field: a direction, a strength and seeded smooth gusts.
#include "core.h"

namespace pdl {
namespace {

// A well-mixed 32-bit hash (the murmur3 finaliser) of a knot index and the seed.
uint32_t hash32(uint32_t x, uint32_t seed) {
  x ^= seed * 0x9e3779b9u;
  x ^= x >> 16; x *= 0x85ebca6bu;
  x ^= x >> 13; x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

// Value noise in [-1, 1]: seeded values at integer knots, joined by a smoothstep (C1, so gusts
// rise and fall without kinks).
double value_noise(double x, uint32_t seed) {
  const double k = floor_d(x);
  const double f = x - k;
  // The knot's index modulo 2^32, in double: exactly int64_t(k) wrapped for |k| < 2^53, and defined
  // for any k (a restored world time can be huge: int64_t(k) past 2^63 was undefined, found by the
  // fuzzer through a resealed snapshot). Past 2^53 every double is a knot, so any index will do.
  double r = k - 4294967296.0 * floor_d(k * (1.0 / 4294967296.0));
  if (!(r >= 0.0 && r < 4294967296.0)) r = 0.0;
  const uint32_t i = uint32_t(r);
  const double a = double(hash32(i, seed)) * (2.0 / 4294967295.0) - 1.0;
  const double b = double(hash32(i + 1u, seed)) * (2.0 / 4294967295.0) - 1.0;
  const double s = f * f * (3.0 - 2.0 * f);
  return a + (b - a) * s;
}

}  // namespace

V3 wind_at(const Wind& w, double t, const double* where) {
  if (w.strength == 0.0) return V3{0.f, 0.f, 0.f};
  // Two octaves of noise, weighted to stay within [-1, 1], in knots of the gusts' time scale.
  double x = t * w.gust_frequency;
  if (where != nullptr && w.gustiness > 0.0) {
    // Gusts are not a plate: they travel downwind at kGustSpeed and vary across the wind over
    // kGustWidth, so a point meets its own (a cloth's chains flutter one after another).
    const double d0 = w.dir[0], d1 = w.dir[1], d2 = w.dir[2];
    const double along = where[0] * d0 + where[1] * d1 + where[2] * d2;
    // Two directions across the wind: e1 = (dir x up) or (dir x x) when dir is vertical, e2 = dir x e1.
    double e[3] = {-d2, 0.0, d0};
    if (e[0] * e[0] + e[2] * e[2] < 1e-6) { e[0] = 0.0; e[1] = d2; e[2] = -d1; }
    const double l = sqrt_d(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    e[0] /= l; e[1] /= l; e[2] /= l;
    const double f[3] = {d1 * e[2] - d2 * e[1], d2 * e[0] - d0 * e[2], d0 * e[1] - d1 * e[0]};
    const double a1 = where[0] * e[0] + where[1] * e[1] + where[2] * e[2];
    const double a2 = where[0] * f[0] + where[1] * f[1] + where[2] * f[2];
    x += -along / kGustSpeed * w.gust_frequency + (a1 + 0.7 * a2) / kGustWidth;
  }
  const double n = 0.65 * value_noise(x, w.seed) + 0.35 * value_noise(2.3 * x + 17.0, w.seed ^ 0x5bd1e995u);
  const float a = float(w.strength * (1.0 + w.gustiness * n));
  return V3{w.dir[0] * a, w.dir[1] * a, w.dir[2] * a};
}

}  // namespace pdl
