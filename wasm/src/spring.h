// spring.h: settling time -> spring gains, and the two integrators of a damped oscillator.
//
// Every swing component obeys x'' + 2 zeta w0 x' + w0^2 x = 0 (x the error, per unit mass: the
// mass cancels out of the motion, k = m w0^2 and c = 2 zeta m w0 only scale forces).
#ifndef PENDULA_SPRING_H
#define PENDULA_SPRING_H

#include <stdint.h>

namespace pdl {

// T1(zeta, tol): the last time the unit-frequency step response (x0 = 1, v0 = 0, w0 = 1) is
// outside the band |x| <= tol; it stays inside after. Exact to a few ulps, any zeta > 0.
double unit_settling_time(double zeta, double tol);

// Natural frequency w0 (rad/s) for settling time ts (s) and damping ratio zeta.
// exact: w0 = T1(zeta, tol) / ts. paper (eq. 1): w0 = -ln(tol) / (zeta ts).
double natural_frequency(double ts, double zeta, bool paper, double tol);

// Closed-form transition of the oscillator over h, with two constant inputs held over the step:
// a drift r of the error (dx/dt = v + r) and a forcing f of its rate (dv/dt = f - w0^2 x - 2 zeta w0 v):
//   [x, v](t + h) = P(h) [x, v](t) + D(h) r + F(h) f,
// where, with A the system matrix, D = (integral of P) (1, 0) = A^-1 (P - I) (1, 0) and
// F = A^-1 (P - I) (0, 1). Both are computed in double from 1 - p00, which is taken from its
// series at small w0 h (it is 1e-11 at h = 1 us), so that small steps keep their inputs. 32 bytes.
struct Transition { float p00, p01, p10, p11, d0, d1, f0, f1; };
struct TransitionD { double p00, p01, p10, p11, one_minus_p00; };  // in double, for queries
TransitionD exact_transition_d(double w0, double zeta, double h);
Transition exact_transition(double w0, double zeta, double h);

// A bound B on the free response from (x, v): |x(t)| <= B for every t >= 0.
//   zeta < 1: the amplitude sqrt(x^2 + ((v + zeta w0 x) / wd)^2) (|x(t)| <= B e^(-zeta w0 t));
//   zeta >= 1: |x| + |v + zeta w0 x| max_t e^(-zeta w0 t) S(t), since e^(-zeta w0 t) C(t) <= 1.
double response_bound(double w0, double zeta, double x, double v);

// The paper's Verlet scheme (Stormer-Verlet with the backward-difference velocity that the
// damper needs): x1 = 2 x - x_prev + h^2 a, v = (x - x_prev) / h, substepped so that
// w0 h <= 0.5 (its stability needs w0 h < 2 undamped; 0.5 keeps the damping honest) and
// 2 zeta w0 h <= 1 (the explicit damper diverges beyond c h = 2: a property test found it at
// zeta = 2.25 with w0 h = 0.5). 0 when that takes more than kMaxVerletSubsteps: the step then
// integrates the joint exactly (the explicit scheme has no stable step that cheap; past a cap it
// would diverge to NaN, as it did at the former cap of 1e6 for zeta 1000 and Ts 0.02 s).
constexpr int kMaxVerletSubsteps = 10000;
int verlet_substeps(double w0, double zeta, double h);
// force: a constant acceleration of the error over the step (wind), rad/s^2.
void verlet_step(float w0, float zeta, float h, int substeps, float force, float* x, float* v);

}  // namespace pdl

#endif  // PENDULA_SPRING_H
