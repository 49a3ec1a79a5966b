// measure.h: how whole trees settle, amplify and converge, measured on scenes of trees (or a cloth)
// pushed at rest: shared by the Composition suite and the pendula_composition tool (README, "Trees
// that settle on time"). A first step of 1 us at the start pose, then the pushes, then frames; the
// settle is the last frame where some joint of a tree is outside tolerance x the tree's peak error
// since the push ended, minus the end of the push step; the gains are the largest joint error (and
// mass-point distance from rest) over the reaction over their values as the push left the tree.
#ifndef PENDULA_TEST_MEASURE_H
#define PENDULA_TEST_MEASURE_H

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "pendula/pendula.h"
#include "scenes.h"

namespace pdltest {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFine = 7200.0;  // Hz: 30, 60, 120 and 144 Hz frames fall on its steps

struct Push { int tree, joint; double d[3]; double duration; };

inline Push push(int tree, int joint, double dx, double dy, double dz, double duration = 0) {
  return Push{tree, joint, {dx, dy, dz}, duration};
}

struct Scene {
  std::string name;
  std::vector<std::vector<pdl_JointDef>> trees;
  std::vector<Push> pushes;
  bool cloth = false;         // a default cloth (pdl_DefaultClothDef) instead of `trees`
  double root_amplitude = 0;  // m: every root moves x = amplitude sin(2 pi t), identity rotation
  double seconds = 0;         // simulated time; 0: span x the largest deadline
  double span = 4;
  double max_step = 0;        // s: the world's maxStep (0: its default)
};

struct Result {
  double tolerance = 0;
  std::vector<double> deadline;  // per tree: largest settling time of its non-kinematic joints
  std::vector<double> settle;    // per tree: last frame above the band - end of the push step
  std::vector<double> peak;      // per tree: peak error since the push ended
  double err_gain = 0, dist_gain = 0;
  std::vector<double> times;              // frame ends (recorded only when asked)
  std::vector<std::vector<float>> tails;  // per frame, every tree's tail positions
  std::vector<std::vector<float>> errors; // per frame, tree 0's signed errors a + b (one is 0 for a push in one plane)
  std::vector<std::vector<float>> rotations;  // per frame, tree 0's output rotations (4 per joint)
  std::vector<std::vector<float>> swings;     // per frame, tree 0's errors (a, b per joint)
  std::string failure;                    // what went wrong in the harness itself (empty: nothing)
  double max_deadline() const { return *std::max_element(deadline.begin(), deadline.end()); }
};

inline double norm2(const float* e) { return std::hypot(double(e[0]), double(e[1])); }

// A scene's world, sleep off: its trees (or cloth), their joint counts and deadlines, and what
// went wrong in making it.
struct Staged {
  pdl_WorldId w = 0;
  std::vector<pdl_TreeId> ids;
  std::vector<int32_t> counts;
  std::vector<double> deadline;  // per tree: the largest settling time of its non-kinematic joints
  double tolerance = 0;
  std::string failure;

  Staged(const Scene& s, int coupling) {
    pdl_WorldDef wd;
    pdl_DefaultWorldDef(&wd);
    wd.coupling = coupling;
    wd.sleep = 0;
    if (s.max_step > 0) wd.max_step = s.max_step;
    tolerance = wd.tolerance;
    w = pdl_World_Create(&wd);
    if (s.cloth) {
      pdl_ClothDef cd;
      pdl_DefaultClothDef(&cd);
      ids.resize(size_t(cd.columns));
      if (!pdl_World_AddCloth(w, &cd, ids.data())) failure += "pdl_World_AddCloth failed; ";
    } else {
      for (const auto& t : s.trees) {
        ids.push_back(pdl_World_AddTree(w, t.data(), int32_t(t.size()), nullptr, nullptr));
        if (!ids.back())
          failure += "pdl_World_AddTree failed, field " + std::to_string(pdl_LastError()->field) + " joint " +
                     std::to_string(pdl_LastError()->joint) + "; ";
      }
    }
    for (pdl_TreeId id : ids) {
      const int32_t n = pdl_Tree_JointCount(id);
      counts.push_back(n);
      double T = 0;
      for (int32_t j = 0; j < n; ++j) {
        pdl_JointParams p;
        pdl_Tree_GetJointParams(id, j, &p);
        if (!p.kinematic) T = std::max(T, p.settling_time);
      }
      deadline.push_back(T);
    }
  }
  ~Staged() { pdl_World_Destroy(w); }
  Staged(const Staged&) = delete;
  Staged& operator=(const Staged&) = delete;

  // Every tree's tail positions, one after the other.
  void tails(std::vector<float>& out) const {
    out.clear();
    for (size_t k = 0; k < ids.size(); ++k) {
      const float* tp = pdl_Tree_GetView(ids[k], PDL_VIEW_TAIL_POSITIONS);
      out.insert(out.end(), tp, tp + 3 * counts[k]);
    }
  }
  // Per tree, its largest joint error.
  void errors(std::vector<double>& out) const {
    out.assign(ids.size(), 0.0);
    for (size_t k = 0; k < ids.size(); ++k) {
      const float* ev = pdl_Tree_GetView(ids[k], PDL_VIEW_ERRORS);
      for (int32_t j = 0; j < counts[k]; ++j) out[k] = std::max(out[k], norm2(ev + 2 * j));
    }
  }
  // The largest mass-point distance from `rest` (now: filled with the tails).
  double distance(const std::vector<float>& rest, std::vector<float>& now) const {
    tails(now);
    double dist = 0;
    for (size_t c = 0; c + 2 < now.size(); c += 3) {
      const double dx = now[c] - rest[c], dy = now[c + 1] - rest[c + 1], dz = now[c + 2] - rest[c + 2];
      dist = std::max(dist, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    return dist;
  }
  // A first step of 1 us at the start pose (the first step takes its pose as the previous one),
  // the rest pose, then the pushes; returns when the last push ends.
  double start(const Scene& s, std::vector<float>& rest) {
    pdl_World_Step(w, 1e-6);
    tails(rest);
    double push_end = 0;
    for (const Push& p : s.pushes) {
      if (pdl_Tree_Perturb(ids[size_t(p.tree)], p.joint, p.d, p.duration) != PDL_OK) failure += "a push was refused; ";
      push_end = std::max(push_end, p.duration);
    }
    return push_end;
  }
};

// Steps the scene at `hz` under `coupling`, sleep off. record: keep every frame's tails and tree 0's
// errors. true_peak: per tree, the peak error of the same scene at a fine step (the frames may step
// over it). frame_times (or null): the length of every frame instead (hz is then ignored).
// The gains of pushes that are jumps are measured against the tree as the push leaves it: a twin
// world steps 1 us past the push. (The frame that takes the push would let an underdamped joint
// swing back within it: at zeta 0.05 and 60 Hz a lone pendulum ends that frame at 0.42 of its
// push, and its own free swing would read as a gain.)
inline Result measure(const Scene& s, int coupling, double hz, bool record = false,
                      const std::vector<double>* true_peak = nullptr,
                      const std::vector<double>* frame_times = nullptr) {
  Staged st(s, coupling);
  const pdl_WorldId w = st.w;
  const std::vector<pdl_TreeId>& ids = st.ids;
  const std::vector<int32_t>& counts = st.counts;
  Result r;
  r.tolerance = st.tolerance;
  r.deadline = st.deadline;
  std::vector<float> rest, now;
  const double push_end = st.start(s, rest);
  double reference_dist = -1;
  std::vector<double> reference_err;
  if (push_end == 0 && !s.pushes.empty()) {
    Staged twin(s, coupling);
    std::vector<float> twin_rest;
    twin.start(s, twin_rest);
    pdl_World_Step(twin.w, 1e-6);
    twin.errors(reference_err);
    reference_dist = twin.distance(twin_rest, now);
    r.failure += twin.failure;
  }
  const double seconds = s.seconds > 0 ? s.seconds : s.span * r.max_deadline();
  const size_t trees = ids.size();
  std::vector<double> start_err(trees, -1.0), last(trees, -1.0);
  r.peak.assign(trees, 0.0);
  double start_dist = -1, max_dist = 0, t = 0, t0 = 0;
  bool started = false;
  std::vector<std::vector<double>> frame_err;
  std::vector<double> ends;
  const int frames = frame_times ? int(frame_times->size()) : int(std::lround(seconds * hz));
  for (int k = 0; k < frames; ++k) {
    const double dt = frame_times ? (*frame_times)[size_t(k)] : 1.0 / hz;
    t += dt;
    if (s.root_amplitude != 0) {
      const double pos[3] = {s.root_amplitude * std::sin(2 * kPi * t), 0, 0};
      const double identity[4] = {0, 0, 0, 1};
      for (pdl_TreeId id : ids) pdl_Tree_SetRootTransform(id, pos, identity);
    }
    pdl_World_Step(w, dt);
    const double dist = st.distance(rest, now);
    if (record) {
      r.times.push_back(t);
      r.tails.push_back(now);
      const float* e0 = pdl_Tree_GetView(ids[0], PDL_VIEW_ERRORS);
      std::vector<float> signed_errors(static_cast<size_t>(counts[0]), 0.f);
      for (int32_t j = 0; j < counts[0]; ++j) signed_errors[size_t(j)] = e0[2 * j] + e0[2 * j + 1];
      r.errors.push_back(signed_errors);
      const float* q = pdl_Tree_GetView(ids[0], PDL_VIEW_OUTPUT_ROTATIONS);
      r.rotations.emplace_back(q, q + 4 * counts[0]);
      r.swings.emplace_back(e0, e0 + 2 * counts[0]);
    }
    std::vector<double> fe;
    st.errors(fe);
    if (!started && t >= push_end - 1e-9) {
      started = true;
      t0 = t;
      start_dist = reference_dist >= 0 ? reference_dist : dist;
      start_err = reference_dist >= 0 ? reference_err : fe;
    }
    if (started) {
      max_dist = std::max(max_dist, dist);
      frame_err.push_back(fe);
      ends.push_back(t);
      for (size_t k2 = 0; k2 < trees; ++k2) r.peak[k2] = std::max(r.peak[k2], fe[k2]);
    }
  }
  if (true_peak)
    for (size_t k2 = 0; k2 < trees && k2 < true_peak->size(); ++k2) r.peak[k2] = std::max(r.peak[k2], (*true_peak)[k2]);
  for (size_t f = 0; f < frame_err.size(); ++f)
    for (size_t k2 = 0; k2 < trees; ++k2) {
      if (r.peak[k2] > 0 && frame_err[f][k2] > r.tolerance * r.peak[k2]) last[k2] = ends[f];
      if (start_err[k2] > 0) r.err_gain = std::max(r.err_gain, frame_err[f][k2] / start_err[k2]);
    }
  r.settle.assign(trees, 0.0);
  for (size_t k2 = 0; k2 < trees; ++k2)
    if (last[k2] >= 0) r.settle[k2] = last[k2] - t0;
  r.dist_gain = start_dist > 0 ? max_dist / start_dist : 0;
  r.failure += st.failure;
  return r;
}

// The angle between two rotations (quaternions, either sign), rad.
inline double rotation_angle(const float* a, const float* b) {
  const double d = std::abs(double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3]);
  return 2.0 * std::acos(std::min(1.0, d));
}

// Pops (issue 12, point 4): over every coarse frame after the first and every joint of tree 0, how
// far the frame's output rotation change exceeds 1.25 x the fine run's change over the same
// interval plus 0.05 rad (negative: within), where it is worst. Both runs recorded.
// jump: the largest change of a joint's swing error (a, b) in one frame, rad; more than pi would
// cross the antipode (the error of the same direction taken from the other side).
struct Pop { double excess = -1e9; int joint = -1; double time = 0, coarse = 0, fine = 0, jump = 0; };
inline Pop worst_pop(const Result& coarse, const Result& fine) {
  Pop w;
  size_t f = 0, prev = 0;
  for (size_t k = 0; k < coarse.times.size(); ++k) {
    while (f < fine.times.size() && fine.times[f] < coarse.times[k] - 1e-9) ++f;
    if (f >= fine.times.size()) break;
    if (k > 0) {
      const size_t n = coarse.rotations[k].size() / 4;
      for (size_t i = 0; i < n; ++i) {
        const double c = rotation_angle(&coarse.rotations[k][4 * i], &coarse.rotations[k - 1][4 * i]);
        const double g = rotation_angle(&fine.rotations[f][4 * i], &fine.rotations[prev][4 * i]);
        const double e = c - (1.25 * g + 0.05);
        if (e > w.excess) w = Pop{e, int(i), coarse.times[k], c, g, w.jump};
        const float* s1 = &coarse.swings[k][2 * i];
        const float* s0 = &coarse.swings[k - 1][2 * i];
        w.jump = std::max(w.jump, std::hypot(double(s1[0]) - s0[0], double(s1[1]) - s0[1]));
      }
    }
    prev = f;
  }
  return w;
}

// A 10 cm bar hanging down with a 2 cm bar folded back up at its end (zeta 0.3, Ts 0.3 s): pushing
// the first one up moves the second's anchor past its mass, toward its target's antipode.
inline std::vector<pdl_JointDef> folded() {
  std::vector<pdl_JointDef> j = rope(2, 0.1, 0.3, 0.3);
  j[1].tail[1] = 0.02;
  return j;
}

// Short bars under fast parents (issue 12, point 4), 1.5 s each: the skeleton's free fingers under a
// hand or forearm push, the octopus's tapering tentacles, an underdamped rope pushed at its top.
inline std::vector<Scene> pop_scenes() {
  struct Case { const char* name; std::vector<pdl_JointDef> joints; Push hit; };
  const Case cases[] = {
      {"skeleton 54 (fingers free), hand pushed 0.22 m", skeleton(false), push(0, 19, 0, 0.1, 0.2)},
      {"skeleton 54 (fingers free), hand pushed 0.40 m", skeleton(false), push(0, 19, 0, 0.2, 0.35)},
      {"skeleton 54 (fingers free), forearm pushed 0.32 m", skeleton(false), push(0, 18, 0, 0.1, 0.3)},
      {"octopus (taper 0.93), tentacle base pushed 0.32 m", octopus(1.2, 0.25, 0.93), push(0, 1, 0, 0.3, 0.1)},
      {"octopus (taper 0.93), mid-tentacle pushed 0.32 m", octopus(1.2, 0.25, 0.93), push(0, 9, 0.1, 0.3, 0)},
      {"rope 10, zeta 0.1, top pushed 0.1 m", rope(10, 0.1, 0.1, 0.5), push(0, 0, 0.1, 0, 0)},
      {"rope 10, zeta 0.1, top pushed 0.3 m", rope(10, 0.1, 0.1, 0.5), push(0, 0, 0.3, 0, 0)},
      {"2 cm bar folded back on a 10 cm bar, pushed 0.25 m up past it", folded(), push(0, 0, 0.05, 0.25, 0.02)},
  };
  std::vector<Scene> out;
  for (const Case& c : cases) {
    Scene s;
    s.name = c.name;
    s.trees.push_back(c.joints);
    s.pushes.push_back(c.hit);
    s.seconds = 1.5;
    out.push_back(s);
  }
  return out;
}

// Frame times drawn uniformly from [lo, hi] s, each a whole number of kFine steps (so that the fine
// run has a frame end at every one of theirs), until they cover `seconds`.
inline std::vector<double> random_frame_times(uint32_t seed, double lo, double hi, double seconds) {
  std::vector<double> out;
  uint32_t x = seed ? seed : 1u;
  const long a = std::lround(std::ceil(lo * kFine)), b = std::lround(std::floor(hi * kFine));
  double sum = 0;
  while (sum < seconds) {
    x ^= x << 13; x ^= x >> 17; x ^= x << 5;  // xorshift32
    const double dt = double(a + long(x % uint32_t(b - a + 1))) / kFine;
    out.push_back(dt);
    sum += dt;
  }
  return out;
}

// Largest distance between the coarse run's tails and the fine run's at the coarse frame ends (both
// recorded); `failure` (or null) is told when the frame ends do not line up.
inline double distance(const Result& coarse, const Result& fine, std::string* failure = nullptr) {
  double worst = 0;
  size_t f = 0;
  for (size_t k = 0; k < coarse.times.size(); ++k) {
    while (f < fine.times.size() && fine.times[f] < coarse.times[k] - 1e-9) ++f;
    if (f >= fine.times.size()) break;
    if (failure && std::abs(fine.times[f] - coarse.times[k]) > 1e-7) *failure += "frame ends do not line up; ";
    const auto& a = coarse.tails[k];
    const auto& b = fine.tails[f];
    for (size_t c = 0; c + 2 < a.size(); c += 3) {
      const double dx = a[c] - b[c], dy = a[c + 1] - b[c + 1], dz = a[c + 2] - b[c + 2];
      worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  }
  return worst;
}

}  // namespace pdltest

#endif  // PENDULA_TEST_MEASURE_H
