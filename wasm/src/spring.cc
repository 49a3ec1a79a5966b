// spring.cc: settling time -> gains, the exact transition and the Verlet scheme.
#include "spring.h"

#include "pmath.h"

namespace pdl {
namespace {

// The damped oscillator's response over t with w0 = 1, in the two functions every entry of the
// transition is made of:  E(t) C(t) and E(t) S(t), where E = e^(-zeta t) and
//   zeta < 1:  C = cos(wd t),  S = sin(wd t) / wd,   wd = sqrt(1 - zeta^2)
//   zeta = 1:  C = 1,          S = t
//   zeta > 1:  C = cosh(w t),  S = sinh(w t) / w,    w = sqrt(zeta^2 - 1)
// (x'' + 2 zeta x' + x = 0 gives x(t) = E [(C + zeta S) x0 + S v0],
//  v(t) = E [-S x0 + (C - zeta S) v0].) Near zeta = 1 the argument wd t or w t is tiny and the
// ratio S is taken from its series, which makes critical damping the limit of both sides.
// With a general w0 the same formulas hold with t -> w0 t and S -> S / w0 (see exact_transition).
struct EC_ES { double ec, es; };

EC_ES response(double zeta, double t) {
  const double decay = zeta * t;
  if (zeta <= 1.0) {
    const double wd = sqrt_d((1.0 - zeta) * (1.0 + zeta));
    const double arg = wd * t;
    const double e = exp_d(-decay);
    double c, s;
    if (arg < 1e-3) {
      const double a2 = arg * arg;
      c = 1.0 - a2 * (0.5 - a2 * (1.0 / 24.0));
      s = t * (1.0 - a2 * (1.0 / 6.0 - a2 * (1.0 / 120.0)));
    } else {
      double sn, cs;
      sincos_d(arg, &sn, &cs);
      c = cs;
      s = sn / wd;
    }
    return EC_ES{e * c, e * s};
  }
  const double w = sqrt_d((zeta - 1.0) * (zeta + 1.0));
  const double arg = w * t;
  if (arg < 1e-3) {
    const double e = exp_d(-decay);
    const double a2 = arg * arg;
    const double c = 1.0 + a2 * (0.5 + a2 * (1.0 / 24.0));
    const double s = t * (1.0 + a2 * (1.0 / 6.0 + a2 * (1.0 / 120.0)));
    return EC_ES{e * c, e * s};
  }
  // e^(-zeta t) cosh(w t) as a sum of the two modes, so that neither factor overflows when
  // zeta t is large: the slow rate zeta - w is written 1 / (zeta + w) to avoid cancellation.
  const double slow = exp_d(-t / (zeta + w));
  const double fast = exp_d(-(zeta + w) * t);
  return EC_ES{0.5 * (slow + fast), 0.5 * (slow - fast) / w};
}

// x(t) of the unit step response: x0 = 1, v0 = 0.
double step_response(double zeta, double t) {
  const EC_ES r = response(zeta, t);
  return r.ec + zeta * r.es;
}

// The single t in [lo, hi] where |x| crosses tol downward, given |x(lo)| > tol, |x(hi)| <= tol
// and |x| - tol changing sign once on [lo, hi]. Bisection to the last representable interval.
double bisect_crossing(double zeta, double tol, double lo, double hi) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (abs_d(step_response(zeta, mid)) > tol) lo = mid; else hi = mid;
  }
  return hi;
}

double compute_settling_time(double zeta, double tol) {
  if (zeta < 1.0) {
    // Extremes at t_n = n pi / wd, with |x(t_n)| = e^(-zeta t_n). |x| falls from the extreme t_n to
    // zero and rises to the next extreme, so if peak n is the last one above tol (peak n + 1 is
    // inside the band), the response crosses tol exactly once in [t_n, t_(n+1)] and never after.
    const double wd = sqrt_d((1.0 - zeta) * (1.0 + zeta));
    const double half_period = kPi / wd;
    const double peaks_above = -log_d(tol) / (zeta * half_period);  // n < this: peak n > tol
    double n = floor_d(peaks_above);
    if (n == peaks_above && n > 0.0) n -= 1.0;
    // Guard the boundary against rounding: move n so that peak n > tol >= peak n + 1.
    while (n > 0.0 && exp_d(-zeta * n * half_period) <= tol) n -= 1.0;
    while (exp_d(-zeta * (n + 1.0) * half_period) > tol) n += 1.0;
    return bisect_crossing(zeta, tol, n * half_period, (n + 1.0) * half_period);
  }
  // Critical and overdamped: x decreases monotonically from 1 to 0.
  double hi = 1.0;
  while (step_response(zeta, hi) > tol) hi *= 2.0;
  return bisect_crossing(zeta, tol, 0.0, hi);
}

}  // namespace

// T1 is a bisection (about 2 us); a crowd of one character repeats a handful of (zeta, tol) pairs
// thousands of times. A pure function: a small direct-mapped memo by the bits of its arguments
// returns the same bits. (An empty entry holds zeta = +0, which is never valid: zeta > 0.)
double unit_settling_time(double zeta, double tol) {
  struct Entry { uint64_t zeta, tol; double t1; };
  static Entry memo[64];
  const uint64_t z = bits_of(zeta), t = bits_of(tol);
  Entry& e = memo[((z ^ (t * 0x9E3779B97F4A7C15ull)) * 0xBF58476D1CE4E5B9ull) >> 58];
  if (e.zeta != z || e.tol != t || z == 0) e = Entry{z, t, compute_settling_time(zeta, tol)};
  return e.t1;
}

double natural_frequency(double ts, double zeta, bool paper, double tol) {
  if (paper) return -log_d(tol) / (zeta * ts);
  return unit_settling_time(zeta, tol) / ts;
}

TransitionD exact_transition_d(double w0, double zeta, double h) {
  // The unit-frequency response over the dimensionless time w0 h; S scales by 1 / w0.
  const double tau = w0 * h;
  const EC_ES r = response(zeta, tau);
  const double es = r.es / w0;
  const double a = zeta * w0;
  const double p00 = r.ec + a * es;
  // 1 - p00 = tau^2/2 - zeta tau^3/3 - (1 - 4 zeta^2) tau^4/24 + O(tau^5), the Taylor series of
  // the unit step response (its 2nd, 3rd and 4th derivatives at 0 are -1, 2 zeta, 1 - 4 zeta^2).
  const double t2 = tau * tau;
  const double one_minus = tau < 1e-3 ? t2 * (0.5 - tau * (zeta / 3.0 + tau * (1.0 - 4.0 * zeta * zeta) / 24.0))
                                      : 1.0 - p00;
  return TransitionD{p00, es, -(w0 * w0) * es, r.ec - a * es, one_minus};
}

Transition exact_transition(double w0, double zeta, double h) {
  const TransitionD d = exact_transition_d(w0, zeta, h);
  // D = A^-1 (P - I) (1, 0) = ((2 zeta w0 (1 - p00) - p10) / w0^2, p00 - 1);
  // F = A^-1 (P - I) (0, 1) = ((1 - p00) / w0^2, p01)  (using 1 - p11 - 2 zeta w0 p01 = 1 - p00).
  const double k = 1.0 / (w0 * w0);
  return Transition{float(d.p00), float(d.p01), float(d.p10), float(d.p11),
                    float((2.0 * zeta * w0 * d.one_minus_p00 - d.p10) * k), float(-d.one_minus_p00),
                    float(d.one_minus_p00 * k), float(d.p01)};
}

double response_bound(double w0, double zeta, double x, double v) {
  const double a = zeta * w0;
  if (zeta < 1.0) {
    const double wd = w0 * sqrt_d((1.0 - zeta) * (1.0 + zeta));
    const double y = (v + a * x) / wd;
    return sqrt_d(x * x + y * y);
  }
  // max over t of e^(-a t) sinh(w t) / w = (e^(r1 t) - e^(r2 t)) / (2 w), r1,2 = -a +- w, reached
  // at t* = ln(r2 / r1) / (r1 - r2); 1 / (e a) in the critical limit w -> 0.
  const double w = w0 * sqrt_d((zeta - 1.0) * (zeta + 1.0));
  double smax;
  if (w < 1e-6 * a) {
    smax = 1.0 / (2.71828182845904523536 * a);
  } else {
    const double r1 = -w0 / (zeta + sqrt_d((zeta - 1.0) * (zeta + 1.0))), r2 = -a - w;
    const double ts = log_d(r2 / r1) / (r1 - r2);
    smax = (exp_d(r1 * ts) - exp_d(r2 * ts)) / (2.0 * w);
  }
  return abs_d(x) + abs_d(v + a * x) * smax;
}

int verlet_substeps(double w0, double zeta, double h) {
  const double by_frequency = w0 * h / 0.5, by_damping = 2.0 * zeta * w0 * h;
  const double n = by_frequency > by_damping ? by_frequency : by_damping;
  if (!(n > 1.0)) return 1;
  if (n > double(kMaxVerletSubsteps)) return 0;
  const double c = floor_d(n);
  return int(c < n ? c + 1.0 : c);
}

void verlet_step(float w0, float zeta, float h, int substeps, float force, float* x, float* v) {
  const float hs = h / float(substeps);
  const float k = w0 * w0, c = 2.f * zeta * w0;
  float xs = *x, vs = *v;
  for (int i = 0; i < substeps; ++i) {
    const float acc = force - (k * xs + c * vs);
    const float x1 = xs + hs * vs + (hs * hs) * acc;  // = 2 x - x_prev + h^2 a
    vs = (x1 - xs) / hs;
    xs = x1;
  }
  *x = xs;
  *v = vs;
}

}  // namespace pdl
