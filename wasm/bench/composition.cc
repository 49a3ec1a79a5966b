// composition.cc: measures how whole trees settle, amplify and converge (README, "Trees that settle
// on time"). Every figure of that section comes from this program:
//   cmake -S wasm -B build/native && cmake --build build/native --target pendula_composition
//   build/native/pendula_composition [--plot DIR] [--tree-only] [--pops] [--spread-pushes] [--orders] [--max-step S] [--whole-substeps]
// For each scene it prints, under coupling 'tree' (the default) and 'joint' (ABI 7's): the
// requested deadline T (the largest settling time), the whole-tree settle time after the push
// (the last frame where some joint is outside tolerance x the tree's peak error since the push
// ended, minus that end), the peak amplification (largest joint error over the reaction / the
// largest at the end of the push step; the same for the mass points' distances from rest), and
// the largest mass-point distance from the same scene stepped at 7,200 Hz, at 30, 60 and 120 Hz,
// with the convergence order log2(d30 / d60) and log2(d60 / d120) of whole substeps (the same
// distances with the fine steps off, which adapt to the motion).
// --pops adds the frame rotation check of short bars under fast parents (issue 12, point 4): for
// each scene and frame rate, the worst excess of a frame's output rotation change over 1.25 x the
// 7,200 Hz motion's change over the same interval plus 0.05 rad (within the check when negative).
// --max-step S (seconds, or a fraction such as 1/120) sets the worlds' maxStep (default 1/30 s) for
// the frame rates compared; the fine 7,200 Hz steps are shorter than any.
// --plot DIR writes the joint errors (signed: the push is in one swing plane) of a 10-joint rope hit
// at its top, both couplings, as CSV (node scripts/plot-composition.mjs DIR draws them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "../src/core.h"
#include "../tests/measure.h"
#include "../tests/scenes.h"
#include "pendula/pendula.h"

namespace {

using pdltest::kFine;
using pdltest::measure;
using pdltest::Pop;
using pdltest::push;
using pdltest::Result;
using pdltest::Scene;

// One tree, its joint `joint` pushed by dx along x (or dy, dz).
Scene pushed(std::string name, std::vector<pdl_JointDef> joints, int joint, double dx, double dy = 0, double dz = 0) {
  Scene s;
  s.name = std::move(name);
  s.trees.push_back(std::move(joints));
  s.pushes.push_back(push(0, joint, dx, dy, dz));
  return s;
}

std::vector<Scene> scenes() {
  std::vector<Scene> out;
  for (int n : {5, 10, 20, 40, 64})
    out.push_back(pushed("rope " + std::to_string(n) + ", zeta 0.3, top hit", pdltest::rope(n, 0.1, 0.3, 0.5), 0, 0.01));
  out.push_back(pushed("rope 10, zeta 0.3, tip hit", pdltest::rope(10, 0.1, 0.3, 0.5), 9, 0.02));
  out.push_back(pushed("rope 20, zeta 0.05, top hit", pdltest::rope(20, 0.1, 0.05, 0.5), 0, 0.01));
  out.push_back(pushed("rope 20, zeta 3, middle hit", pdltest::rope(20, 0.1, 3.0, 0.5), 10, 0.02));
  out.push_back(pushed("rope 20 graded (x0.9), zeta 0.3, top hit", pdltest::rope(20, 0.1, 0.3, 0.5, 0.9), 0, 0.01));
  for (int n : {10, 40}) {
    auto r = pdltest::rope(n, 0.1, 0.3, 0.5);
    for (auto& d : r) d.params.target_space = PDL_SPACE_PARENT;
    out.push_back(pushed("rope " + std::to_string(n) + " in 'parent' space, zeta 0.3, top hit", r, 0, 0.01));
  }
  out.push_back(pushed("octopus, uniform Ts 1.2, zeta 0.25, pull", pdltest::octopus(1.2, 0.25, 1.0), 1, -0.15));
  out.push_back(pushed("skeleton 54, hand hit", pdltest::skeleton(false), 19, 0, 0.05, 0.05));
  out.push_back(pushed("skeleton 54 with inertia, hand hit", pdltest::skeleton(true), 19, 0, 0.05, 0.05));
  {
    Scene s;
    s.name = "cloth 16 x 20, poke";
    s.cloth = true;
    for (int c = 7; c <= 8; ++c) s.pushes.push_back(push(c, 10, 0, 0, 0.1));
    out.push_back(s);
  }
  {
    // No push: a 10-joint rope with inertia 0.5 under a root moving 0.3 m at 1 Hz, 3 s.
    Scene s;
    s.name = "rope 10, inertia 0.5, root 0.3 m at 1 Hz";
    auto r = pdltest::rope(10, 0.1, 0.5, 0.5);
    for (auto& d : r) d.params.inertia = 0.5;
    s.trees.push_back(r);
    s.root_amplitude = 0.3;
    s.seconds = 3;
    out.push_back(s);
  }
  return out;
}

const char* coupling_name(int coupling) { return coupling == PDL_COUPLING_TREE ? "tree" : "joint"; }

void print_row(Scene s, int coupling) {
  // The frame rates over 4 T (or the scene's seconds); the settling and gains over 40 T under
  // 'joint', which rings for tens of T.
  const Result fine = measure(s, coupling, kFine, true);
  const Result f30 = measure(s, coupling, 30, true), f60 = measure(s, coupling, 60, true),
               f120 = measure(s, coupling, 120, true);
  std::string failure = fine.failure + f30.failure + f60.failure + f120.failure;
  const double d30 = pdltest::distance(f30, fine, &failure), d60 = pdltest::distance(f60, fine, &failure),
               d120 = pdltest::distance(f120, fine, &failure);
  if (!failure.empty()) {
    std::fprintf(stderr, "%s: %s\n", s.name.c_str(), failure.c_str());
    std::exit(1);
  }
  std::printf("| %s | %s |", s.name.c_str(), coupling_name(coupling));
  if (s.pushes.empty()) {
    std::printf(" | | | |");
  } else {
    if (coupling == PDL_COUPLING_JOINT) s.span = 40;
    const Result slow = coupling == PDL_COUPLING_JOINT ? measure(s, coupling, kFine) : fine;
    const double settle = *std::max_element(slow.settle.begin(), slow.settle.end()), deadline = slow.max_deadline();
    std::printf(" %.2f | %.3f (%.2fx) | %.2fx | %.2fx |", deadline, settle, settle / deadline, slow.err_gain,
                slow.dist_gain);
  }
  // The orders: of whole substeps (the fine steps adapt to the motion, so with them the distances
  // follow their tolerance more than the frame rate). Coupling 'joint' takes no fine steps.
  double w30 = d30, w60 = d60, w120 = d120;
  if (coupling == PDL_COUPLING_TREE && pdl::g_fine_steps) {
    pdl::g_fine_steps = false;
    const Result whole = measure(s, coupling, kFine, true);
    w30 = pdltest::distance(measure(s, coupling, 30, true), whole);
    w60 = pdltest::distance(measure(s, coupling, 60, true), whole);
    w120 = pdltest::distance(measure(s, coupling, 120, true), whole);
    pdl::g_fine_steps = true;
  }
  std::printf(" %.2f | %.2f | %.2f | %.2f | %.2f |\n", d30 * 1e3, d60 * 1e3, d120 * 1e3, std::log2(w30 / w60),
              std::log2(w60 / w120));
  std::fflush(stdout);
}

double g_max_step = 0;  // --max-step (0: the default)

// --spread-pushes (alone): a push spread over time lands in shares, each a drift over its substep;
// how the 10-joint rope (zeta 0.3, Ts 0.5 s) pushed 5 cm at its top over D converges (whole
// substeps: the scheme's order).
void print_spread_pushes() {
  std::printf("\n| rope 10, top pushed 5 cm over | 30 Hz (mm) | 60 Hz (mm) | 120 Hz (mm) | order 30/60 | order 60/120 |\n|---|---|---|---|---|---|\n");
  const bool fine_steps = pdl::g_fine_steps;
  pdl::g_fine_steps = false;
  for (double d : {0.05, 0.1, 0.2}) {
    Scene s;
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.05, 0, 0, d));
    s.seconds = 2;
    s.max_step = g_max_step;
    const Result fine = measure(s, PDL_COUPLING_TREE, kFine, true);
    const double d30 = pdltest::distance(measure(s, PDL_COUPLING_TREE, 30, true), fine);
    const double d60 = pdltest::distance(measure(s, PDL_COUPLING_TREE, 60, true), fine);
    const double d120 = pdltest::distance(measure(s, PDL_COUPLING_TREE, 120, true), fine);
    std::printf("| %.2f s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", d, d30 * 1e3, d60 * 1e3, d120 * 1e3, std::log2(d30 / d60), std::log2(d60 / d120));
  }
  pdl::g_fine_steps = fine_steps;
  std::fflush(stdout);
}

// --orders (alone): how the whole substeps converge as the frame rate rises (60 to 480 Hz) for the
// scenes whose order at 60/120 Hz is below 2: deep ropes, the 'parent' ropes and short spread
// pushes. Their driven parts are fast against a 60 Hz frame, so the order there is not yet the
// scheme's; above the driven parts' own rates it is.
void print_orders() {
  std::printf("\n| scene (whole substeps) | 60 Hz (mm) | 120 Hz (mm) | 240 Hz (mm) | 480 Hz (mm) | order 60/120 | order 120/240 | order 240/480 |\n|---|---|---|---|---|---|---|---|\n");
  const bool fine_steps = pdl::g_fine_steps;
  pdl::g_fine_steps = false;
  std::vector<Scene> list;
  for (Scene s : scenes())
    if (s.name.rfind("rope", 0) == 0 && s.name.find("tip hit") == std::string::npos) list.push_back(s);
  struct Spread { const char* name; int joint; double d; bool parent; double inertia; };
  for (const Spread& c : {Spread{"top", 0, 0.05, false, 0}, Spread{"top", 0, 0.1, false, 0}, Spread{"middle", 5, 0.1, false, 0},
                          Spread{"tip", 9, 0.1, false, 0}, Spread{"top", 0, 0.1, true, 0}, Spread{"middle", 5, 0.1, true, 0},
                          Spread{"top", 0, 0.1, false, 0.5}, Spread{"middle", 5, 0.1, true, 1}}) {
    Scene s;
    s.name = std::string("rope 10") + (c.parent ? " in 'parent' space" : "") +
             (c.inertia > 0 ? ", inertia " + std::to_string(c.inertia).substr(0, 3) : std::string()) + ", " + c.name +
             " pushed 5 cm over " + std::to_string(c.d).substr(0, 4) + " s";
    auto r = pdltest::rope(10, 0.1, 0.3, 0.5);
    for (auto& j : r) {
      if (c.parent) j.params.target_space = PDL_SPACE_PARENT;
      j.params.inertia = c.inertia;
    }
    s.trees.push_back(r);
    s.pushes.push_back(push(0, c.joint, 0.05, 0, 0, c.d));
    s.seconds = 2;
    list.push_back(s);
  }
  for (Scene s : list) {
    s.max_step = g_max_step;
    const Result fine = measure(s, PDL_COUPLING_TREE, kFine, true);
    double d[4];
    const int rates[4] = {60, 120, 240, 480};
    for (int k = 0; k < 4; ++k) d[k] = pdltest::distance(measure(s, PDL_COUPLING_TREE, rates[k], true), fine);
    std::printf("| %s | %.3f | %.3f | %.4f | %.4f | %.2f | %.2f | %.2f |\n", s.name.c_str(), d[0] * 1e3, d[1] * 1e3, d[2] * 1e3,
                d[3] * 1e3, std::log2(d[0] / d[1]), std::log2(d[1] / d[2]), std::log2(d[2] / d[3]));
    std::fflush(stdout);
  }
  pdl::g_fine_steps = fine_steps;
}

void print_pops() {
  std::printf("\n| scene (frames over 1.5 s) | coupling | worst excess at 30 Hz (rad) | at 60 Hz (rad) | worst at 60 Hz: joint, frame change / fine change (rad) | largest error jump in a frame, 30 / 60 Hz (rad) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (Scene s : pdltest::pop_scenes())
    for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
      s.max_step = g_max_step;
      const Result fine = measure(s, coupling, kFine, true);
      const Pop p30 = pdltest::worst_pop(measure(s, coupling, 30, true), fine);
      const Pop p60 = pdltest::worst_pop(measure(s, coupling, 60, true), fine);
      std::printf("| %s | %s | %+.3f | %+.3f | %d, %.3f / %.3f | %.2f / %.2f |\n", s.name.c_str(), coupling_name(coupling),
                  p30.excess, p60.excess, p60.joint, p60.coarse, p60.fine, p30.jump, p60.jump);
    }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const char* plot = nullptr;
  bool joint = true, pops = false, spread = false, orders = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--plot") && i + 1 < argc) plot = argv[++i];
    else if (!std::strcmp(argv[i], "--tree-only")) joint = false;
    else if (!std::strcmp(argv[i], "--pops")) pops = true;
    else if (!std::strcmp(argv[i], "--spread-pushes")) spread = true;
    else if (!std::strcmp(argv[i], "--orders")) orders = true;
    else if (!std::strcmp(argv[i], "--whole-substeps")) pdl::g_fine_steps = false;
    else if (!std::strcmp(argv[i], "--max-step") && i + 1 < argc) {
      const char* v = argv[++i];
      const char* slash = std::strchr(v, '/');
      g_max_step = slash ? std::atof(v) / std::atof(slash + 1) : std::atof(v);
      if (!(g_max_step > 0 && g_max_step <= 1)) { std::fprintf(stderr, "--max-step: a time in (0, 1] s, got '%s'\n", v); return 2; }
    } else {
      std::fprintf(stderr, "unknown argument '%s'\nusage: pendula_composition [--plot DIR] [--tree-only] [--pops] [--spread-pushes] [--orders] [--max-step S] [--whole-substeps]\n", argv[i]);
      return 2;
    }
  }
  if (spread || orders) {  // (alone: the other tables take minutes)
    if (spread) print_spread_pushes();
    if (orders) print_orders();
    return 0;
  }
  std::printf("| scene | coupling | T (s) | settled after (s, / T) | error gain | distance gain | 30 Hz (mm) | 60 Hz (mm) | 120 Hz (mm) | order 30/60 | order 60/120 |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (Scene s : scenes()) {
    s.max_step = g_max_step;
    print_row(s, PDL_COUPLING_TREE);
    if (joint) print_row(s, PDL_COUPLING_JOINT);
  }
  if (pops) print_pops();
  if (plot) {
    Scene s;
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    s.seconds = 3;
    for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
      const Result r = measure(s, coupling, 240, true);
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
