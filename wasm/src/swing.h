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

// The rotation of +Y onto bar(e): about (b, 0, -a) / |e| by |e|.
inline Q4 swing_rotation(float a, float b) {
  const double th = sqrt_d(double(a) * a + double(b) * b);
  if (th == 0.0) return qidentity();
  double s, c;
  sincos_d(0.5 * th, &s, &c);
  const double k = s / th;
  return Q4{float(b * k), 0.f, float(-a * k), float(c)};
}

// bar(e), unit length.
inline V3 swing_bar(float a, float b) {
  const double th = sqrt_d(double(a) * a + double(b) * b);
  if (th == 0.0) return V3{0.f, 1.f, 0.f};
  double s, c;
  sincos_d(th, &s, &c);
  const double k = s / th;
  return V3{float(a * k), float(c), float(b * k)};
}

// The inverse: the error whose bar points along d (any length > 0) in the target frame.
// For d along -Y exactly (the antipode) the direction is ambiguous: +X is chosen.
inline void swing_error(V3 d, float* a, float* b) {
  const double dx = d.x, dy = d.y, dz = d.z;
  const double s = sqrt_d(dx * dx + dz * dz);
  const double th = atan2_d(s, dy);
  if (s == 0.0) {
    *a = dy < 0.0 ? float(kPi) : 0.f;
    *b = 0.f;
    return;
  }
  *a = float(th * dx / s);
  *b = float(th * dz / s);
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
