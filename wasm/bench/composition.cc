// composition.cc: measures how whole trees settle, amplify and converge (README, "Trees that settle
// on time"). Every figure of that section comes from this program:
//   cmake -S wasm -B build/native && cmake --build build/native --target pendula_composition
//   build/native/pendula_composition [--plot DIR] [--tree-only]
// For each scene it prints, under coupling 'tree' (the default) and 'joint' (ABI 7's): the
// requested deadline T (the largest settling time), the whole-tree settle time after the push
// (the last frame where some joint is outside tolerance x the tree's peak error since the push
// ended, minus that end), the peak amplification (largest joint error over the reaction / the
// largest at the end of the push step; the same for the mass points' distances from rest), and
// the largest mass-point distance from the same scene stepped at 7,200 Hz, at 30, 60 and 120 Hz,
// with the convergence order log2(d30 / d60) and log2(d60 / d120).
// --plot DIR writes the joint errors (signed: the push is in one swing plane) of a 10-joint rope hit
// at its top, both couplings, as CSV (node scripts/plot-composition.mjs DIR draws them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "../tests/scenes.h"
#include "pendula/pendula.h"

namespace {

constexpr double kFine = 7200.0;  // Hz: 30, 60, 120 and 144 Hz frames fall on its steps

struct Push { int tree, joint; double d[3]; double duration; };

struct Scene {
  std::string name;
  std::vector<std::vector<pdl_JointDef>> trees;
  std::vector<Push> pushes;
  bool cloth = false;          // a default PendulumCloth-like sheet instead of `trees`
  double root_amplitude = 0;   // m, the root moving along x at 1 Hz (every tree)
  double seconds = 0;          // simulated time; 0: 4 T
};

struct Result {
  double deadline = 0, settle = 0, err_gain = 0, dist_gain = 0;
  std::vector<double> times;                 // frame ends
  std::vector<std::vector<float>> tails;     // per frame, every tree's tail positions
  std::vector<std::vector<float>> errors;    // per frame, |e| of every joint of tree 0
};

double norm2(const float* e) { return std::sqrt(double(e[0]) * e[0] + double(e[1]) * e[1]); }

// Steps the scene with frames from `frame` (s) until `seconds`, recording every frame.
Result run(const Scene& s, int coupling, const std::function<double(int)>& frame, double span = 4) {
  const bool sleep = false;
  pdl_WorldDef wd;
  pdl_DefaultWorldDef(&wd);
  wd.coupling = coupling;
  wd.sleep = sleep ? 1 : 0;
  const pdl_WorldId w = pdl_World_Create(&wd);
  std::vector<pdl_TreeId> ids;
  if (s.cloth) {
    pdl_ClothDef cd;
    pdl_DefaultClothDef(&cd);
    ids.resize(size_t(cd.columns));
    pdl_World_AddCloth(w, &cd, ids.data());
  } else {
    for (const auto& t : s.trees) ids.push_back(pdl_World_AddTree(w, t.data(), int32_t(t.size()), nullptr, nullptr));
  }
  Result r;
  std::vector<int32_t> counts;
  for (pdl_TreeId id : ids) {
    const int32_t n = pdl_Tree_JointCount(id);
    counts.push_back(n);
    for (int32_t j = 0; j < n; ++j) {
      pdl_JointParams p;
      pdl_Tree_GetJointParams(id, j, &p);
      if (!p.kinematic) r.deadline = std::max(r.deadline, p.settling_time);
    }
  }
  std::vector<float> rest;
  auto tails = [&](std::vector<float>& out) {
    out.clear();
    for (size_t k = 0; k < ids.size(); ++k) {
      const float* tp = pdl_Tree_GetView(ids[k], PDL_VIEW_TAIL_POSITIONS);
      out.insert(out.end(), tp, tp + 3 * counts[k]);
    }
  };
  // A first step of 1 us at the start pose: the first step takes its pose as the previous one.
  pdl_World_Step(w, 1e-6);
  tails(rest);
  for (const Push& p : s.pushes) pdl_Tree_Perturb(ids[size_t(p.tree)], p.joint, p.d, p.duration);
  double push_end = 0;
  for (const Push& p : s.pushes) push_end = std::max(push_end, p.duration);
  const double seconds = s.seconds > 0 ? s.seconds : span * r.deadline;
  // Per tree: the peak error since the push ended, and the last frame above the band.
  const size_t trees = ids.size();
  std::vector<double> peak(trees, 0.0), last(trees, -1.0), start_err(trees, -1.0);
  double start_dist = -1, max_dist = 0;
  std::vector<std::vector<double>> frame_err;  // per frame, per tree: max |e|
  std::vector<double> ends;
  double t = 0;
  bool started = false;
  double t0 = 0;
  for (int k = 0; t < seconds - 1e-9; ++k) {
    const double dt = frame(k);
    t += dt;
    if (s.root_amplitude != 0) {
      const double pos[3] = {s.root_amplitude * std::sin(2 * 3.14159265358979 * t), 0, 0};
      const double identity[4] = {0, 0, 0, 1};
      for (pdl_TreeId id : ids) pdl_Tree_SetRootTransform(id, pos, identity);
    }
    pdl_World_Step(w, dt);
    std::vector<float> now;
    tails(now);
    r.times.push_back(t);
    r.tails.push_back(now);
    std::vector<float> e0(static_cast<size_t>(counts[0]), 0.f);
    const float* ev0 = pdl_Tree_GetView(ids[0], PDL_VIEW_ERRORS);
    for (int32_t j = 0; j < counts[0]; ++j) e0[size_t(j)] = ev0[2 * j] + ev0[2 * j + 1];  // signed: one of them is 0 here
    r.errors.push_back(e0);
    std::vector<double> fe(trees, 0.0);
    for (size_t k2 = 0; k2 < trees; ++k2) {
      const float* ev = pdl_Tree_GetView(ids[k2], PDL_VIEW_ERRORS);
      for (int32_t j = 0; j < counts[k2]; ++j) fe[k2] = std::max(fe[k2], norm2(ev + 2 * j));
    }
    double dist = 0;
    for (size_t c = 0; c + 2 < now.size(); c += 3) {
      const double dx = now[c] - rest[c], dy = now[c + 1] - rest[c + 1], dz = now[c + 2] - rest[c + 2];
      dist = std::max(dist, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    if (!started && t >= push_end - 1e-9) { started = true; t0 = t; start_dist = dist; for (size_t k2 = 0; k2 < trees; ++k2) start_err[k2] = fe[k2]; }
    if (started) {
      max_dist = std::max(max_dist, dist);
      frame_err.push_back(fe);
      ends.push_back(t);
      for (size_t k2 = 0; k2 < trees; ++k2) peak[k2] = std::max(peak[k2], fe[k2]);
    }
  }
  double gain = 0;
  for (size_t f = 0; f < frame_err.size(); ++f)
    for (size_t k2 = 0; k2 < trees; ++k2) {
      if (frame_err[f][k2] > wd.tolerance * peak[k2] && peak[k2] > 0) last[k2] = ends[f];
      if (start_err[k2] > 0) gain = std::max(gain, frame_err[f][k2] / start_err[k2]);
    }
  r.settle = 0;
  for (size_t k2 = 0; k2 < trees; ++k2) if (last[k2] >= 0) r.settle = std::max(r.settle, last[k2] - t0);
  r.err_gain = gain;
  r.dist_gain = start_dist > 0 ? max_dist / start_dist : 0;
  pdl_World_Destroy(w);
  return r;
}

// Largest distance between the coarse run's tails and the fine run's at the coarse frame ends.
double distance(const Result& coarse, const Result& fine) {
  double worst = 0;
  size_t f = 0;
  for (size_t k = 0; k < coarse.times.size(); ++k) {
    while (f < fine.times.size() && fine.times[f] < coarse.times[k] - 1e-9) ++f;
    if (f >= fine.times.size()) break;
    const auto& a = coarse.tails[k];
    const auto& b = fine.tails[f];
    for (size_t c = 0; c + 2 < a.size(); c += 3) {
      const double dx = a[c] - b[c], dy = a[c + 1] - b[c + 1], dz = a[c + 2] - b[c + 2];
      worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  }
  return worst;
}

std::function<double(int)> fixed(double hz) { return [hz](int) { return 1.0 / hz; }; }

Push push(int tree, int joint, double dx, double dy, double dz, double duration = 0) {
  return Push{tree, joint, {dx, dy, dz}, duration};
}

std::vector<Scene> scenes() {
  std::vector<Scene> out;
  for (int n : {5, 10, 20, 40, 64}) {
    Scene s;
    s.name = "rope " + std::to_string(n) + ", zeta 0.3, top hit";
    s.trees.push_back(pdltest::rope(n, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "rope 10, zeta 0.3, tip hit";
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 9, 0.02, 0, 0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "rope 20, zeta 0.05, top hit";
    s.trees.push_back(pdltest::rope(20, 0.1, 0.05, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "rope 20, zeta 3, middle hit";
    s.trees.push_back(pdltest::rope(20, 0.1, 3.0, 0.5));
    s.pushes.push_back(push(0, 10, 0.02, 0, 0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "rope 20 graded (x0.9), zeta 0.3, top hit";
    s.trees.push_back(pdltest::rope(20, 0.1, 0.3, 0.5, 0.9));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "octopus, uniform Ts 1.2, zeta 0.25, pull";
    s.trees.push_back(pdltest::octopus(1.2, 0.25, 1.0));
    s.pushes.push_back(push(0, 1, -0.15, 0, 0, 0.0));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "skeleton 54, hand hit";
    s.trees.push_back(pdltest::skeleton(false));
    s.pushes.push_back(push(0, 19, 0, 0.05, 0.05));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "skeleton 54 with inertia, hand hit";
    s.trees.push_back(pdltest::skeleton(true));
    s.pushes.push_back(push(0, 19, 0, 0.05, 0.05));
    out.push_back(s);
  }
  {
    Scene s;
    s.name = "cloth 16 x 20, poke";
    s.cloth = true;
    for (int c = 7; c <= 8; ++c) s.pushes.push_back(push(c, 10, 0, 0, 0.1));
    out.push_back(s);
  }
  return out;
}

void print_row(const Scene& s, int coupling) {
  // The settling and gains over 40 T (ABI 7's coupling rings for tens of T), the frame rates over 4 T.
  const Result slow = run(s, coupling, fixed(kFine), coupling == PDL_COUPLING_TREE ? 4 : 40);
  const Result fine = run(s, coupling, fixed(kFine));
  const Result f30 = run(s, coupling, fixed(30)), f60 = run(s, coupling, fixed(60)), f120 = run(s, coupling, fixed(120));
  const double d30 = distance(f30, fine), d60 = distance(f60, fine), d120 = distance(f120, fine);
  std::printf("| %s | %s | %.2f | %.3f (%.2fx) | %.2fx | %.2fx | %.2f | %.2f | %.2f | %.2f | %.2f |\n", s.name.c_str(),
              coupling == PDL_COUPLING_TREE ? "tree" : "joint", slow.deadline, slow.settle, slow.settle / slow.deadline,
              slow.err_gain, slow.dist_gain, d30 * 1e3, d60 * 1e3, d120 * 1e3, std::log2(d30 / d60), std::log2(d60 / d120));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const char* plot = nullptr;
  bool joint = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--plot") && i + 1 < argc) plot = argv[++i];
    else if (!std::strcmp(argv[i], "--tree-only")) joint = false;
  }
  std::printf("| scene | coupling | T (s) | settled after (s, / T) | error gain | distance gain | 30 Hz (mm) | 60 Hz (mm) | 120 Hz (mm) | order 30/60 | order 60/120 |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Scene& s : scenes()) {
    print_row(s, PDL_COUPLING_TREE);
    if (joint) print_row(s, PDL_COUPLING_JOINT);
  }
  // Root motion: a 10-joint rope with inertia 0.5 under a root moving 0.3 m at 1 Hz, 3 s.
  for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
    if (!joint && coupling == PDL_COUPLING_JOINT) continue;
    Scene s;
    s.name = "rope 10, inertia 0.5, root 0.3 m at 1 Hz";
    auto r = pdltest::rope(10, 0.1, 0.5, 0.5);
    for (auto& d : r) d.params.inertia = 0.5;
    s.trees.push_back(r);
    s.root_amplitude = 0.3;
    s.seconds = 3;
    const Result fine = run(s, coupling, fixed(kFine));
    const double d30 = distance(run(s, coupling, fixed(30)), fine), d60 = distance(run(s, coupling, fixed(60)), fine),
                 d120 = distance(run(s, coupling, fixed(120)), fine);
    std::printf("| %s | %s | | | | | %.2f | %.2f | %.2f | %.2f | %.2f |\n", s.name.c_str(),
                coupling == PDL_COUPLING_TREE ? "tree" : "joint", d30 * 1e3, d60 * 1e3, d120 * 1e3, std::log2(d30 / d60),
                std::log2(d60 / d120));
  }
  if (plot) {
    Scene s;
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    s.seconds = 3;
    for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
      const Result r = run(s, coupling, fixed(240));
      const std::string path = std::string(plot) + (coupling == PDL_COUPLING_TREE ? "/rope-tree.csv" : "/rope-joint.csv");
      FILE* f = std::fopen(path.c_str(), "w");
      if (!f) { std::perror(path.c_str()); return 1; }
      for (size_t k = 0; k < r.times.size(); ++k) {
        std::fprintf(f, "%.6f", r.times[k]);
        for (float e : r.errors[k]) std::fprintf(f, ",%.7g", double(e));
        std::fprintf(f, "\n");
      }
      std::fclose(f);
    }
  }
  return 0;
}
