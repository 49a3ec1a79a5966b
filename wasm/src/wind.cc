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

V3 wind_at(const Wind& w, double t) {
  if (w.strength == 0.0) return V3{0.f, 0.f, 0.f};
  // Two octaves of noise, weighted to stay within [-1, 1].
  const double x = t * w.gust_frequency;
  const double n = 0.65 * value_noise(x, w.seed) + 0.35 * value_noise(2.3 * x + 17.0, w.seed ^ 0x5bd1e995u);
  const float a = float(w.strength * (1.0 + w.gustiness * n));
  return V3{w.dir[0] * a, w.dir[1] * a, w.dir[2] * a};
}

}  // namespace pdl
