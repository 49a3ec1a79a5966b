// lanes.cc: a probe for the next step of the speed work (not part of the library). A joint's
// typical arithmetic (a quaternion product and two rotations) on 4,096 joints, two ways: one
// joint at a time from structure-of-arrays-of-structs storage (the core's layout), and four
// joints at a time from lane-major storage (each component of four consecutive joints in one
// 16-byte run: plain vector loads, no gathers). Same values either way (the printed sums differ
// only by their own summation order).
//
//   emcc -O3 -msimd128 -ffp-contract=off --no-entry -sSTANDALONE_WASM -sERROR_ON_UNDEFINED_SYMBOLS=0 \
//     wasm/bench/probe/lanes.cc -o /tmp/lanes.wasm && node wasm/bench/probe/lanes.mjs /tmp/lanes.wasm
//   g++ -O3 -ffp-contract=off -Wno-attributes -DPROBE_MAIN wasm/bench/probe/lanes.cc -o /tmp/lanes && /tmp/lanes
//
// Measured on the project's machine (Node 20.20.2, g++ 12.2): V8 11.9 ns per joint one at a time,
// 3.3 ns four at a time (3.6x); native 6.9 and 3.1 ns. The core's own 4-lane attempt gathered
// each lane from the per-joint layout and ran at 0.82x in V8: the layout is what matters.
#include <stdint.h>
struct Q { float x, y, z, w; };
struct V { float x, y, z; };
static inline Q qmul(Q a, Q b) { return Q{a.w*b.x + a.x*b.w + a.y*b.z - a.z*b.y, a.w*b.y - a.x*b.z + a.y*b.w + a.z*b.x, a.w*b.z + a.x*b.y - a.y*b.x + a.z*b.w, a.w*b.w - a.x*b.x - a.y*b.y - a.z*b.z}; }
static inline V cross(V a, V b) { return V{a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x}; }
static inline V qrot(Q q, V v) { V u{q.x,q.y,q.z}; V c = cross(u, v); V t{2*c.x,2*c.y,2*c.z}; V d = cross(u, t); return V{v.x + t.x*q.w + d.x, v.y + t.y*q.w + d.y, v.z + t.z*q.w + d.z}; }
enum { N = 4096 };
static float qa[4*N], qb[4*N], va[3*N], out[4*N];
// SoA copies
static float Sqa[4][N], Sqb[4][N], Sva[3][N], Sout[4][N];
extern "C" __attribute__((export_name("init"))) void init() {
  for (int i = 0; i < N; ++i) { for (int c = 0; c < 4; ++c) { qa[4*i+c] = Sqa[c][i] = 0.1f*c + 0.001f*i; qb[4*i+c] = Sqb[c][i] = 0.3f - 0.05f*c; } for (int c = 0; c < 3; ++c) va[3*i+c] = Sva[c][i] = 0.2f*c - 0.0003f*i; }
}
extern "C" __attribute__((export_name("scalar"))) float scalar(int reps) {
  float s = 0;
  for (int r = 0; r < reps; ++r)
    for (int i = 0; i < N; ++i) {
      Q a{qa[4*i], qa[4*i+1], qa[4*i+2], qa[4*i+3]}, b{qb[4*i], qb[4*i+1], qb[4*i+2], qb[4*i+3]};
      V v{va[3*i], va[3*i+1], va[3*i+2]};
      Q m = qmul(a, b); V p = qrot(m, v); V p2 = qrot(a, p);
      out[4*i] = p2.x; out[4*i+1] = p2.y; out[4*i+2] = p2.z; out[4*i+3] = m.w; s += p2.x;
    }
  return s;
}
typedef float f4 __attribute__((vector_size(16)));
struct Q4 { f4 x, y, z, w; };
struct V4 { f4 x, y, z; };
static inline Q4 qmul(Q4 a, Q4 b) { return Q4{a.w*b.x + a.x*b.w + a.y*b.z - a.z*b.y, a.w*b.y - a.x*b.z + a.y*b.w + a.z*b.x, a.w*b.z + a.x*b.y - a.y*b.x + a.z*b.w, a.w*b.w - a.x*b.x - a.y*b.y - a.z*b.z}; }
static inline V4 cross(V4 a, V4 b) { return V4{a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x}; }
static inline V4 qrot(Q4 q, V4 v) { V4 u{q.x,q.y,q.z}; V4 c = cross(u, v); f4 two = {2,2,2,2}; V4 t{two*c.x,two*c.y,two*c.z}; V4 d = cross(u, t); return V4{v.x + t.x*q.w + d.x, v.y + t.y*q.w + d.y, v.z + t.z*q.w + d.z}; }
static inline f4 ld(const float* p) { f4 r; __builtin_memcpy(&r, p, 16); return r; }
static inline void st(float* p, f4 v) { __builtin_memcpy(p, &v, 16); }
extern "C" __attribute__((export_name("lanes"))) float lanes(int reps) {
  float s = 0;
  for (int r = 0; r < reps; ++r)
    for (int i = 0; i < N; i += 4) {
      Q4 a{ld(&Sqa[0][i]), ld(&Sqa[1][i]), ld(&Sqa[2][i]), ld(&Sqa[3][i])}, b{ld(&Sqb[0][i]), ld(&Sqb[1][i]), ld(&Sqb[2][i]), ld(&Sqb[3][i])};
      V4 v{ld(&Sva[0][i]), ld(&Sva[1][i]), ld(&Sva[2][i])};
      Q4 m = qmul(a, b); V4 p = qrot(m, v); V4 p2 = qrot(a, p);
      st(&Sout[0][i], p2.x); st(&Sout[1][i], p2.y); st(&Sout[2][i], p2.z); st(&Sout[3][i], m.w); s += p2.x[0] + p2.x[1] + p2.x[2] + p2.x[3];
    }
  return s;
}

#ifdef PROBE_MAIN
#include <chrono>
#include <cstdio>
int main() {
  init();
  float (*fs[2])(int) = {scalar, lanes};
  const char* names[2] = {"one at a time", "four at a time"};
  for (int k = 0; k < 2; ++k)
    for (int m = 0; m < 2; ++m) {
      fs[m](50);
      const auto t0 = std::chrono::steady_clock::now();
      const float s = fs[m](500);
      const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / (500 * 4096.0);
      std::printf("%-15s %.2f ns/joint (sum %.3f)\n", names[m], ns, s);
    }
}
#endif
