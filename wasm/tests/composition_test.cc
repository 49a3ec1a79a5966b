// Composition of whole trees (README, "Trees that settle on time"): under coupling 'tree' a tree
// settles by its deadline T (the largest settling time of its non-kinematic joints), does not
// amplify a push, converges at second order (short chains, the skeleton's hand hit, a moving root;
// one step against two half steps), stays close to the fine motion under frame times that vary,
// and leaves single pendulums and joints under kinematic parents bit for bit as coupling 'joint'
// has them.
// The measurements are measure.h's, which the pendula_composition tool (bench/composition.cc) uses
// for the README's table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core.h"
#include "measure.h"
#include "scenes.h"
#include "testing.h"

namespace {

using pdltest::kPi;
using pdltest::kFine;
using pdltest::Push;
using pdltest::push;
using pdltest::Result;
using pdltest::Scene;

// pdltest::measure, and what it saw go wrong is a test failure.
Result run(const Scene& s, int coupling, double hz, bool record = false, const std::vector<double>* true_peak = nullptr) {
  Result r = pdltest::measure(s, coupling, hz, record, true_peak);
  EXPECT_EQ(r.failure, "");
  return r;
}

double checked_distance(const Result& coarse, const Result& fine) {
  std::string failure;
  const double d = pdltest::distance(coarse, fine, &failure);
  EXPECT_EQ(failure, "");
  return d;
}

const char* space_name(int s) { return s == PDL_SPACE_WORLD ? "world" : "parent"; }

// Every tree of the scene that was disturbed settles by its own deadline plus one frame.
void expect_settled_on_time(const Result& r, double hz, const std::string& what) {
  const double dt = 1.0 / hz;
  for (size_t k = 0; k < r.settle.size(); ++k) {
    if (r.peak[k] <= 0) continue;
    EXPECT_LE(r.settle[k], r.deadline[k] + dt)
        << what << ", tree " << k << ": settled " << r.settle[k] << " s after the push, deadline T = " << r.deadline[k]
        << " s + one frame " << dt << " s (" << r.settle[k] / r.deadline[k] << " T); band " << r.tolerance << " x "
        << r.peak[k] << " rad, the peak error over the frames since the push";
  }
}

// 1. Ropes of every length, damping, hit point, frame rate and target space settle by T + dt, and
// gain no energy. The
// band is 5% of the tree's real peak error: at zeta 0.05 a swing lasts 0.05 s (3 frames at 60 Hz),
// and the frames alone catch only 0.67-0.81 of its peak, which would shrink the band and read the
// settle late; so the peak is taken from the same scene at 2,400 Hz.
TEST(Composition, TreeSettlesByItsDeadline) {
  int cases = 0, late = 0;
  double worst = 0, worst_settle = 0, worst_err_gain = 0, worst_dist_gain = 0, parent_dist_gain = 0;
  std::string worst_case;
  for (int n : {2, 5, 10, 20, 40, 64})
    for (double zeta : {0.05, 0.3, 1.0, 3.0})
      for (int space : {PDL_SPACE_WORLD, PDL_SPACE_PARENT})
        for (int where = 0; where < 3; ++where)
          for (double hz : {30.0, 60.0, 144.0}) {
            const int hit = where == 0 ? 0 : where == 1 ? n / 2 : n - 1;  // top, middle, tip
            if (n == 2 && where == 1) continue;                            // the middle is the tip
            Scene s;
            auto rope = pdltest::rope(n, 0.1, zeta, 0.5);
            for (auto& d : rope) d.params.target_space = space;
            s.trees.push_back(rope);
            s.pushes.push_back(push(0, hit, 0.02, 0, 0));
            static std::vector<double> fine_peak;
            if (hz == 30.0) fine_peak = zeta < 0.1 ? run(s, PDL_COUPLING_TREE, 2400.0).peak : std::vector<double>{};
            const Result r = run(s, PDL_COUPLING_TREE, hz, false, &fine_peak);
            std::ostringstream what;
            what << "rope " << n << ", zeta " << zeta << ", " << space_name(space) << " space, hit joint " << hit
                 << ", " << hz << " Hz";
            expect_settled_on_time(r, hz, what.str());
            // No energy gain: the errors never grow past 1.5x what the push left, nor (in world
            // space) the mass points' distance from rest. In 'parent' space the targets of the
            // hit joint's descendants turn with it, and the rope follows them: that distance is
            // the animation's, and is printed, not held.
            EXPECT_LE(r.err_gain, 1.5) << what.str() << ": error gain";
            if (space == PDL_SPACE_WORLD) EXPECT_LE(r.dist_gain, 1.5) << what.str() << ": distance gain";
            ++cases;
            late += r.settle[0] > r.deadline[0] + 1 / hz;
            if (r.settle[0] / r.deadline[0] > worst) {
              worst = r.settle[0] / r.deadline[0];
              worst_settle = r.settle[0];
              worst_case = what.str();
            }
            worst_err_gain = std::max(worst_err_gain, r.err_gain);
            double& dist = space == PDL_SPACE_WORLD ? worst_dist_gain : parent_dist_gain;
            dist = std::max(dist, r.dist_gain);
          }
  std::printf("[ ropes    ] %d cases, %d later than T + dt: latest settle %.4f s = %.3f T (%s); largest error gain %.3f, "
              "distance gain %.3f in world space (%.3f in 'parent' space, following the turned targets)\n",
              cases, late, worst_settle, worst, worst_case.c_str(), worst_err_gain, worst_dist_gain, parent_dist_gain);
}

// 2. Branching trees: the skeleton, the octopus and the cloth's chains.
TEST(Composition, BranchingTreesSettleByTheirDeadline) {
  struct Case { std::string name; Scene scene; };
  std::vector<Case> cases;
  for (bool inertia : {false, true}) {
    const std::string base = inertia ? "skeleton with inertia" : "skeleton";
    Case hand{base + ", hand (19) hit", {}};
    hand.scene.trees.push_back(pdltest::skeleton(inertia));
    hand.scene.pushes.push_back(push(0, 19, 0, 0.05, 0.05));
    cases.push_back(hand);
    Case tip{base + ", fingertip (22) hit", {}};
    tip.scene.trees.push_back(pdltest::skeleton(inertia));
    tip.scene.pushes.push_back(push(0, 22, 0, 0.01, 0.01));
    cases.push_back(tip);
  }
  {
    Case root{"octopus, tentacle root (1) pulled -0.15 m x", {}};
    root.scene.trees.push_back(pdltest::octopus(1.2, 0.25, 1.0));
    root.scene.pushes.push_back(push(0, 1, -0.15, 0, 0));
    cases.push_back(root);
    Case tip{"octopus, tentacle tip (18) pulled -0.02 m x", {}};
    tip.scene.trees.push_back(pdltest::octopus(1.2, 0.25, 1.0));
    tip.scene.pushes.push_back(push(0, 18, -0.02, 0, 0));
    cases.push_back(tip);
  }
  {
    Case cloth{"cloth, chains 7 and 8 poked at joint 10 by 0.1 m z", {}};
    cloth.scene.cloth = true;
    for (int c = 7; c <= 8; ++c) cloth.scene.pushes.push_back(push(c, 10, 0, 0, 0.1));
    cases.push_back(cloth);
  }
  for (const Case& c : cases)
    for (double hz : {60.0, 30.0}) {
      const Result r = run(c.scene, PDL_COUPLING_TREE, hz);
      std::ostringstream what;
      what << c.name << ", " << hz << " Hz";
      expect_settled_on_time(r, hz, what.str());
      double settle = 0, T = 0;
      int moved = 0;
      for (size_t k = 0; k < r.settle.size(); ++k)
        if (r.peak[k] > 0) {
          ++moved;
          if (r.settle[k] >= settle) { settle = r.settle[k]; T = r.deadline[k]; }
        }
      EXPECT_GT(moved, 0) << what.str() << ": nothing moved";
      std::printf("[ branching] %-55s settle %.4f s, T %.2f s (%.3f T), %d tree(s) moved, gains %.3f / %.3f\n",
                  what.str().c_str(), settle, T, T > 0 ? settle / T : 0.0, moved, r.err_gain, r.dist_gain);
    }
}

// Random trees for the property tests. Each joint hangs under any earlier joint, a bar of 0.02-0.3 m
// in a random direction, Ts 0.1-1.5 s, zeta 0.05-3 (log-uniform), a random target space (unless
// `space` says one), inertia in 40% of the joints; one push of a random joint by up to 0.3 of its
// bar in a random direction. `chains`: every child at its parent's mass point with a bar 0.5-2x its
// parent's (ropes, tentacles, hair, cloth columns, branching at the ends); otherwise half of the
// children hang anywhere within 0.02-0.3 m of their parent's anchor, levers of any length.
struct RandomTree { Scene scene; std::string what; };

RandomTree random_tree(std::mt19937& rng, int index, bool chains, int space = -1) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto logu = [&](double a, double b) { return std::exp(uni(std::log(a), std::log(b))); };
  auto direction = [&](double out[3]) {
    double l = 0;
    do {
      for (int c = 0; c < 3; ++c) out[c] = uni(-1, 1);
      l = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
    } while (l < 0.1 || l > 1);
    for (int c = 0; c < 3; ++c) out[c] /= l;
  };
  auto length = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  const int n = std::uniform_int_distribution<int>(1, 12)(rng);
  std::vector<pdl_JointDef> j(static_cast<size_t>(n));
  std::ostringstream what;
  what << "tree #" << index << " (" << n << " joints):";
  for (int k = 0; k < n; ++k) {
    pdl_JointDef& d = j[size_t(k)];
    pdl_DefaultJointDef(&d);
    d.parent = k == 0 ? -1 : std::uniform_int_distribution<int>(0, k - 1)(rng);
    double dir[3];
    direction(dir);
    const double tail = chains && k > 0 ? length(j[size_t(d.parent)].tail) * logu(0.5, 2.0) : uni(0.02, 0.3);
    for (int c = 0; c < 3; ++c) d.tail[c] = tail * dir[c];
    if (k > 0 && (chains || uni(0, 1) < 0.5)) {
      for (int c = 0; c < 3; ++c) d.offset[c] = j[size_t(d.parent)].tail[c];  // at the parent's mass point
    } else {
      direction(dir);
      const double off = uni(0.02, 0.3);
      for (int c = 0; c < 3; ++c) d.offset[c] = off * dir[c];
    }
    d.params.settling_time = uni(0.1, 1.5);
    d.params.damping_ratio = logu(0.05, 3.0);
    d.params.target_space = space >= 0 ? space : uni(0, 1) < 0.5 ? PDL_SPACE_WORLD : PDL_SPACE_PARENT;
    d.params.inertia = uni(0, 1) < 0.4 ? uni(0, 1) : 0.0;
    char buf[200];
    std::snprintf(buf, sizeof buf, " [%d: parent %d, |tail| %.3f, Ts %.3f, zeta %.3f, %s, inertia %.2f]", k, d.parent,
                  tail, d.params.settling_time, d.params.damping_ratio, space_name(d.params.target_space),
                  d.params.inertia);
    what << buf;
  }
  const int hit = std::uniform_int_distribution<int>(0, n - 1)(rng);
  const double bar = length(j[size_t(hit)].tail);
  double dir[3];
  direction(dir);
  const double mag = uni(0.01, 0.3) * bar;
  RandomTree out;
  out.scene.trees.push_back(j);
  out.scene.pushes.push_back(push(0, hit, mag * dir[0], mag * dir[1], mag * dir[2]));
  char buf[160];
  std::snprintf(buf, sizeof buf, " hit joint %d by %.4f m (%.3f of its bar)", hit, mag, mag / bar);
  what << buf;
  out.what = what.str();
  return out;
}

// A random rope: 2-64 joints hanging straight down, the top bar 0.03-0.3 m, uniform or graded
// (lengths x0.85-1 and settling times x0.9-1 per joint), one zeta (0.05-3), Ts 0.2-1.5 s, one target
// space, inertia 0 or one value, hit at a random joint by up to 0.3 of its bar, mostly across.
RandomTree random_rope(std::mt19937& rng, int index) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const int n = std::uniform_int_distribution<int>(2, 64)(rng);
  const double bar = uni(0.03, 0.3), grade = uni(0, 1) < 0.5 ? 1.0 : uni(0.85, 1.0);
  const double zeta = std::exp(uni(std::log(0.05), std::log(3.0)));
  const double ts = uni(0.2, 1.5), ts_grade = uni(0, 1) < 0.5 ? 1.0 : uni(0.9, 1.0);
  const int space = uni(0, 1) < 0.5 ? PDL_SPACE_WORLD : PDL_SPACE_PARENT;
  const double inertia = uni(0, 1) < 0.4 ? uni(0, 1) : 0.0;
  std::vector<pdl_JointDef> j(static_cast<size_t>(n));
  double len = bar, t = ts;
  for (int k = 0; k < n; ++k) {
    pdl_JointDef& d = j[size_t(k)];
    pdl_DefaultJointDef(&d);
    d.parent = k - 1;
    if (k > 0) d.offset[1] = j[size_t(k - 1)].tail[1];
    d.tail[1] = -len;
    d.params.settling_time = t;
    d.params.damping_ratio = zeta;
    d.params.target_space = space;
    d.params.inertia = inertia;
    len *= grade;
    t *= ts_grade;
  }
  const int hit = std::uniform_int_distribution<int>(0, n - 1)(rng);
  const double mag = uni(0.01, 0.3) * std::fabs(j[size_t(hit)].tail[1]);
  double dir[3] = {uni(-1, 1), uni(-0.3, 0.3), uni(-1, 1)};
  const double l = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  RandomTree out;
  out.scene.trees.push_back(j);
  out.scene.pushes.push_back(push(0, hit, mag * dir[0] / l, mag * dir[1] / l, mag * dir[2] / l));
  char buf[300];
  std::snprintf(buf, sizeof buf, "rope #%d: %d joints, top bar %.3f m x%.3f, Ts %.3f s x%.3f, zeta %.3f, %s space, inertia %.2f, hit joint %d by %.4f m",
                index, n, bar, grade, ts, ts_grade, zeta, space_name(space), inertia, hit, mag);
  out.what = buf;
  return out;
}

// Gains and lateness over many random scenes, and the worst of each.
struct Tally {
  struct Worst { double value = -1; std::string what; };
  Worst err_gain, dist_gain, late;
  int scenes = 0, err_over = 0, dist_over = 0, late_over = 0;
  void add(const Result& r, double dt, const std::string& what, bool count_err, bool count_dist) {
    ++scenes;
    char buf[160];
    std::snprintf(buf, sizeof buf, " -> error gain %.4f, distance gain %.4f, settle %.4f s, T %.3f s", r.err_gain,
                  r.dist_gain, r.settle[0], r.deadline[0]);
    const std::string w = what + buf;
    if (count_err) {
      err_over += r.err_gain > 1.5;
      if (r.err_gain > err_gain.value) err_gain = {r.err_gain, w};
    }
    if (count_dist) {
      dist_over += r.dist_gain > 1.5;
      if (r.dist_gain > dist_gain.value) dist_gain = {r.dist_gain, w};
    }
    const double l = r.settle[0] - r.deadline[0];
    late_over += l > dt;
    if (l > late.value || late.what.empty()) late = {l, w};
  }
  void print(const char* family, double hz) const {
    char name[80];
    std::snprintf(name, sizeof name, "%s, %g Hz", family, hz);
    std::printf("[ random   ] %-40s %3d scenes: error gain over 1.5 in %d (worst %.3f), distance gain over 1.5 in %d (worst %.3f), late in %d (latest settle - T %+.4f s)\n",
                name, scenes, err_over, err_gain.value, dist_over, dist_gain.value, late_over, late.value);
  }
};

// The peak error of a scene's trees from a 2,400 Hz run: the band of the settle is 5% of it, which
// frames that step over the peak would shrink and read the settle late (at zeta 0.15 and 30 Hz by
// 0.12 s).
std::vector<double> true_peak(const RandomTree& t) { return run(t.scene, PDL_COUPLING_TREE, 2400.0).peak; }

const double kRates[3] = {30.0, 60.0, 144.0};

// 3. No energy gain, on random ropes: their errors never grow past 1.5x what the push left (world
// space, and 'parent' space without inertia), nor in world space the mass points' distance from
// rest, and they settle by T + dt. Printed, not held: 'parent' space with inertia, where the mass is
// held in the world like a spring bone's (three-vrm's model) while the target turns with the
// parent, so the two add down the rope as a whip.
TEST(Composition, RandomRopesGainNoEnergy) {
  std::mt19937 rng(20261222u);
  Tally held[3], spring_bones[3];
  for (int i = 0; i < 40; ++i) {
    const RandomTree t = random_rope(rng, i);
    const pdl_JointParams& p = t.scene.trees[0][0].params;
    const bool world = p.target_space == PDL_SPACE_WORLD, bone = !world && p.inertia > 0;
    const std::vector<double> peak = true_peak(t);
    for (int k = 0; k < 3; ++k) {
      const double hz = kRates[k];
      const Result r = run(t.scene, PDL_COUPLING_TREE, hz, false, &peak);
      (bone ? spring_bones[k] : held[k]).add(r, 1 / hz, t.what, true, world);
      EXPECT_LE(r.settle[0], r.deadline[0] + 1 / hz) << t.what << " at " << hz << " Hz: settles late";
      if (bone) continue;
      EXPECT_LE(r.err_gain, 1.5) << t.what << " at " << hz << " Hz: error gain";
      if (world) EXPECT_LE(r.dist_gain, 1.5) << t.what << " at " << hz << " Hz: distance gain";
    }
  }
  for (int k = 0; k < 3; ++k) {
    held[k].print("ropes", kRates[k]);
    spring_bones[k].print("ropes, 'parent' with inertia", kRates[k]);
  }
  std::printf("[ random   ]   worst error gain of a 'parent' rope with inertia: %s\n", spring_bones[2].err_gain.what.c_str());
}

// 4. No energy gain, on random trees (branching chains in world space): the mass points never go
// farther from rest than 1.5x where the push left them, and every random tree (any geometry, both
// spaces) settles by T + dt. Printed, not held: the errors in radians, which a short bar under an
// underdamped parent swinging through its rest (or hung on a long lever) can multiply by the ratio
// of the lengths while no mass point goes farther; and the distances in 'parent' space.
TEST(Composition, RandomTreesGainNoEnergy) {
  std::mt19937 rng(20240611u);
  Tally chains[3], any[3];
  for (int i = 0; i < 100; ++i) {
    const RandomTree c = random_tree(rng, i, true, PDL_SPACE_WORLD), t = random_tree(rng, i, false);
    const std::vector<double> c_peak = true_peak(c), t_peak = true_peak(t);
    for (int k = 0; k < 3; ++k) {
      const double hz = kRates[k];
      const Result r = run(c.scene, PDL_COUPLING_TREE, hz, false, &c_peak);
      chains[k].add(r, 1 / hz, c.what, true, true);
      EXPECT_LE(r.dist_gain, 1.5) << c.what << " at " << hz << " Hz: distance gain";
      EXPECT_LE(r.settle[0], r.deadline[0] + 1 / hz) << c.what << " at " << hz << " Hz: settles late";
      const Result q = run(t.scene, PDL_COUPLING_TREE, hz, false, &t_peak);
      any[k].add(q, 1 / hz, t.what, true, true);
      EXPECT_LE(q.settle[0], q.deadline[0] + 1 / hz) << t.what << " at " << hz << " Hz: settles late";
    }
  }
  for (int k = 0; k < 3; ++k) {
    chains[k].print("chains in world space", kRates[k]);
    any[k].print("any trees, both spaces", kRates[k]);
  }
  std::printf("[ random   ]   worst error gain of the chains (60 Hz): %s\n", chains[1].err_gain.what.c_str());
  std::printf("[ random   ]   worst error gain of any trees (60 Hz): %s\n", any[1].err_gain.what.c_str());
  std::printf("[ random   ]   worst distance gain of any trees (60 Hz): %s\n", any[1].dist_gain.what.c_str());
}

// 5. The measurement can fail: ABI 7's coupling amplifies a top hit down an underdamped rope.
TEST(Composition, ChainsWithoutGainUnderJointCouplingDoAmplify) {
  Scene s;
  s.trees.push_back(pdltest::rope(20, 0.1, 0.3, 0.5));
  s.pushes.push_back(push(0, 0, 0.01, 0, 0));
  s.span = 10;
  const Result joint = run(s, PDL_COUPLING_JOINT, 60);
  const Result tree = run(s, PDL_COUPLING_TREE, 60);
  std::printf("[ amplify  ] rope 20, zeta 0.3, top hit, 60 Hz: error gain joint %.3f, tree %.3f; distance gain joint %.3f, tree %.3f; settle joint %.3f s, tree %.3f s\n",
              joint.err_gain, tree.err_gain, joint.dist_gain, tree.dist_gain, joint.settle[0], tree.settle[0]);
  EXPECT_GT(joint.err_gain, 5.0) << "coupling 'joint' was expected to amplify the top hit (ABI 7's behaviour)";
  EXPECT_LE(tree.err_gain, 1.5) << "coupling 'tree' amplified the top hit";
  EXPECT_LE(tree.dist_gain, 1.5) << "coupling 'tree' amplified the mass points' distance";
}

// 6. Nothing to couple: a single pendulum and a joint under a kinematic parent are unchanged.
TEST(Composition, SinglePendulumAndKinematicParentAreUnchanged) {
  struct Case { std::string name; std::vector<pdl_JointDef> joints; int hit; };
  std::vector<Case> cases;
  cases.push_back({"single pendulum", {pdltest::pendulum(0.5, 0.3)}, 0});
  for (int space : {PDL_SPACE_WORLD, PDL_SPACE_PARENT}) {
    auto j = pdltest::rope(2, 0.3, 0.3, 0.5);
    j[0].params.kinematic = 1;
    for (auto& d : j) d.params.target_space = space;
    cases.push_back({std::string("kinematic root, ") + space_name(space) + " space", j, 1});
  }
  for (const Case& c : cases) {
    pdl_WorldDef a = pdltest::world_def();
    a.sleep = 0;
    pdl_WorldDef b = a;
    a.coupling = PDL_COUPLING_TREE;
    b.coupling = PDL_COUPLING_JOINT;
    pendula::World wa(a), wb(b);
    const int n = int(c.joints.size());
    pendula::Tree ta = wa.add_tree(c.joints.data(), n), tb = wb.add_tree(c.joints.data(), n);
    ASSERT_TRUE(ta && tb) << c.name;
    ASSERT_EQ(ta.perturb(c.hit, 0.1, 0, 0.05), PDL_OK);
    ASSERT_EQ(tb.perturb(c.hit, 0.1, 0, 0.05), PDL_OK);
    double peak = 0;
    int differing = -1;
    for (int f = 0; f < 200; ++f) {
      wa.step(1.0 / 60);
      wb.step(1.0 / 60);
      const bool same_err = !std::memcmp(ta.errors().data, tb.errors().data, sizeof(float) * 2 * n);
      const bool same_rot = !std::memcmp(ta.output_rotations().data, tb.output_rotations().data, sizeof(float) * 4 * n);
      if (!(same_err && same_rot)) { differing = f; break; }
      peak = std::max(peak, pdltest::swing_angle(ta, c.hit));
    }
    EXPECT_EQ(differing, -1) << c.name << ": the couplings differ from frame " << differing;
    EXPECT_GT(peak, 0.1) << c.name << ": the push did nothing, the comparison is vacuous";
    std::printf("[ unchanged] %s: 200 frames bit-identical, peak error %.4f rad\n", c.name.c_str(), peak);
  }
}

// 7. The creation pose is not a motion: with inertia 1 the first step does not react to it.
TEST(Composition, FirstStepDoesNotReact) {
  const float s = float(std::sin(kPi / 4)), c = float(std::cos(kPi / 4));
  auto make = [](const pendula::World& w) {
    auto j = pdltest::rope(2, 0.3, 0.5, 0.5);
    for (auto& d : j) d.params.inertia = 1.0;
    return w.add_tree(j.data(), 2);
  };
  auto turn = [&](const pendula::Tree& t) {
    float* q = pdl_Tree_GetView(t.id(), PDL_VIEW_LOCAL_ROTATIONS);
    for (int i = 0; i < 2; ++i) { q[4 * i] = 0; q[4 * i + 1] = 0; q[4 * i + 2] = s; q[4 * i + 3] = c; }
  };
  pdl_WorldDef wd = pdltest::world_def();
  wd.sleep = 0;
  pendula::World world(wd);
  pendula::Tree t = make(world);
  turn(t);
  for (int step = 0; step <= 10; ++step) {
    world.step(1.0 / 60);
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(t.errors()[i], 0.0f) << "step " << step << ", error component " << i << " = " << t.errors()[i];
  }
  const auto out = t.output_rotations();
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(out[4 * i + 2], s, 1e-6) << "joint " << i << " does not show the 90-degree pose";
  // Control: the same turn after a first step at rest is a motion, and inertia 1 reacts to it.
  pendula::World control(wd);
  pendula::Tree u = make(control);
  control.step(1.0 / 60);
  turn(u);
  control.step(1.0 / 60);
  const double reacted = std::max(pdltest::swing_angle(u, 0), pdltest::swing_angle(u, 1));
  EXPECT_GT(reacted, 0.1) << "control: a 90-degree turn after the first step should leave an error";
  std::printf("[ first    ] creation pose: errors 0 for 11 steps; control (turn after the first step): %.4f rad\n",
              reacted);
}

// 8. Short chains converge at second order in the frame time.
TEST(Composition, ConvergesAtSecondOrderForShortChains) {
  for (int n : {5, 10}) {
    Scene s;
    s.trees.push_back(pdltest::rope(n, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    const Result fine = run(s, PDL_COUPLING_TREE, kFine, true);
    const double d60 = checked_distance(run(s, PDL_COUPLING_TREE, 60, true), fine);
    const double d120 = checked_distance(run(s, PDL_COUPLING_TREE, 120, true), fine);
    const double order = std::log2(d60 / d120);
    std::printf("[ order    ] rope %d: distance from 7200 Hz at 60 Hz %.4f mm, at 120 Hz %.4f mm, order %.3f\n", n,
                d60 * 1e3, d120 * 1e3, order);
    if (n == 10) EXPECT_LE(d60, 2e-3) << "rope 10 at 60 Hz is " << d60 * 1e3 << " mm from the 7200 Hz run";
    EXPECT_GE(order, 1.8) << "rope " << n << ": log2(d60 / d120) = log2(" << d60 * 1e3 << " mm / " << d120 * 1e3
                          << " mm)";
  }
}

// A 10-joint rope with inertia 0.5 under a root moving 0.3 m at 1 Hz, 3 s (no push).
Scene moving_root() {
  Scene s;
  auto r = pdltest::rope(10, 0.1, 0.5, 0.5);
  for (auto& d : r) d.params.inertia = 0.5;
  s.trees.push_back(r);
  s.root_amplitude = 0.3;
  s.seconds = 3;
  return s;
}

// The 54-joint skeleton (fingers free) hit at the hand, as in the README's table.
Scene hand_hit() {
  Scene s;
  s.trees.push_back(pdltest::skeleton(false));
  s.pushes.push_back(push(0, 19, 0, 0.05, 0.05));
  return s;
}

// The scene's largest mass-point distance from its 7,200 Hz run at 30, 60 and 120 Hz, printed.
// The order is that of whole substeps (fine steps off: they adapt to the motion, so the distance
// follows their tolerance more than the step); w30 and w60 are their distances.
struct Rates { double d30, d60, d120, order, w30, w60; };
Rates rates(const Scene& s, const char* tag) {
  const Result fine = run(s, PDL_COUPLING_TREE, kFine, true);
  Rates r{};
  r.d30 = checked_distance(run(s, PDL_COUPLING_TREE, 30, true), fine);
  r.d60 = checked_distance(run(s, PDL_COUPLING_TREE, 60, true), fine);
  r.d120 = checked_distance(run(s, PDL_COUPLING_TREE, 120, true), fine);
  pdl::g_fine_steps = false;
  const Result whole = run(s, PDL_COUPLING_TREE, kFine, true);
  r.w30 = checked_distance(run(s, PDL_COUPLING_TREE, 30, true), whole);
  r.w60 = checked_distance(run(s, PDL_COUPLING_TREE, 60, true), whole);
  const double w120 = checked_distance(run(s, PDL_COUPLING_TREE, 120, true), whole);
  pdl::g_fine_steps = true;
  r.order = std::log2(r.w60 / w120);
  std::printf("[ %-8s ] %s: distance from 7200 Hz at 30 Hz %.3f mm, at 60 Hz %.3f mm, at 120 Hz %.3f mm; whole substeps "
              "%.3f, %.3f, %.3f mm (order 60/120 %.2f)\n",
              tag, s.name.c_str(), r.d30 * 1e3, r.d60 * 1e3, r.d120 * 1e3, r.w30 * 1e3, r.w60 * 1e3, w120 * 1e3, r.order);
  return r;
}

// 9. A moving root with inertia: the frame rate hardly changes the motion; whole substeps converge
// at second order, and the fine steps only bring it closer.
TEST(Composition, RootMotionWithInertiaConverges) {
  Scene s = moving_root();
  s.name = "rope 10, inertia 0.5, root 0.3 m at 1 Hz";
  const Rates r = rates(s, "root");
  EXPECT_LE(r.d60, 10e-3) << "60 Hz is " << r.d60 * 1e3 << " mm from the 7200 Hz run";
  EXPECT_LE(r.d30, 4 * r.d60) << "30 Hz is " << r.d30 * 1e3 << " mm, more than 4x the 60 Hz " << r.d60 * 1e3 << " mm";
  EXPECT_GE(r.order, 1.8) << "whole substeps";
  EXPECT_LE(r.d30, r.w30) << "the fine steps moved 30 Hz away from the fine run";
  EXPECT_LE(r.d60, r.w60) << "the fine steps moved 60 Hz away from the fine run";
}

// 10. A branching tree: the skeleton's hand hit (short fingers under a fast hand) is within 5 mm of
// the fine motion at 60 Hz; whole substeps converge at second order, and the fine steps only bring
// it closer.
TEST(Composition, SkeletonHandHitConverges) {
  Scene s = hand_hit();
  s.name = "skeleton 54, hand hit";
  const Rates r = rates(s, "hand");
  EXPECT_LE(r.d60, 5e-3) << "60 Hz is " << r.d60 * 1e3 << " mm from the 7200 Hz run";
  EXPECT_LE(r.d30, 4 * 5e-3) << "30 Hz is " << r.d30 * 1e3 << " mm from the 7200 Hz run";
  EXPECT_GE(r.order, 1.8) << "whole substeps";
  EXPECT_LE(r.d30, r.w30) << "the fine steps moved 30 Hz away from the fine run";
  EXPECT_LE(r.d60, r.w60) << "the fine steps moved 60 Hz away from the fine run";
}

// 10b. A push spread over time lands as shares that are drifts over their substeps (the pulled
// joints integrate toward where the share puts them): the response is centred on the push. As
// jumps at each substep's start it led the push by h / 2: the 10-joint rope pushed 5 cm at its top
// over 0.05, 0.1 and 0.2 s was 5.77, 4.78 and 2.83 mm from the fine motion at 60 Hz, orders
// 0.81-1.01. As drifts read at the step's start it was 3.35, 2.20 and 0.74 mm, orders 1.69-1.93
// at 60/120 Hz, falling to 0.87 at 240/480 Hz, and pushes below the top (which son pursuit passes
// up the rope) converged at first order at every rate (the tip pushed 5 cm over 0.1 s: 0.56, 0.28,
// 0.14 mm at 60, 120, 240 Hz). Now the share's turn is read at the middle of the step, and son
// pursuit takes it by central differences, extrapolated to mid-step from the last substep: 2.93,
// 1.95 and 0.71 mm for the top pushes, 1.14 mm (middle) and 0.26 mm (tip) at 60 Hz, second order
// (printed).
TEST(Composition, SpreadPushesConverge) {
  struct Case { int joint; double duration, w60_before, gain; };  // gain: at least that much closer now
  for (const Case& c : {Case{0, 0.05, 5.77e-3, 0.7}, Case{0, 0.1, 4.78e-3, 0.7}, Case{0, 0.2, 2.83e-3, 0.7},
                        Case{5, 0.1, 1.23e-3, 1.0}, Case{9, 0.1, 0.51e-3, 0.6}}) {
    Scene s;
    s.name = std::string("rope 10, ") + (c.joint == 0 ? "top" : c.joint == 5 ? "middle" : "tip") + " pushed 5 cm over " +
             std::to_string(c.duration).substr(0, 4) + " s";
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, c.joint, 0.05, 0, 0, c.duration));
    s.seconds = 2;
    const Rates r = rates(s, "spread");
    EXPECT_LE(r.w60, c.gain * c.w60_before) << s.name << ": whole substeps at 60 Hz";
    EXPECT_GE(r.order, 1.8) << s.name << ": whole substeps";
    EXPECT_LE(r.d60, r.w60) << s.name << ": the fine steps moved 60 Hz away from the fine run";
    // And still second order above 120 Hz (a first-order error took over there before).
    pdl::g_fine_steps = false;
    const Result whole = run(s, PDL_COUPLING_TREE, kFine, true);
    const double w120 = checked_distance(run(s, PDL_COUPLING_TREE, 120, true), whole);
    const double w240 = checked_distance(run(s, PDL_COUPLING_TREE, 240, true), whole);
    pdl::g_fine_steps = true;
    std::printf("[ spread   ] %s: whole substeps at 120 Hz %.4f mm, 240 Hz %.4f mm (order %.2f)\n", s.name.c_str(), w120 * 1e3,
                w240 * 1e3, std::log2(w120 / w240));
    EXPECT_GE(std::log2(w120 / w240), 1.8) << s.name << ": whole substeps, 120/240 Hz";
  }
}

// 10c. A lone pendulum pushed across its bar over time follows the motion's own equation: its error
// e (from the bar's rest toward the push) drifts at u cos(e) / L while its spring pulls it back (de/dt
// = v + u cos(e) / L, dv/dt = -w0^2 e - 2 zeta w0 v), solved here by RK4 in 10^6 steps. At the
// push's end the frames are that close to it: the share's turn read at the middle of each step is
// second order (read as a chord from the step's start it was 8.4e-3 rad off at 30 Hz and 4.3e-3 at
// 60 Hz, first order).
TEST(Composition, SpreadPushFollowsThePendulumsEquation) {
  pdl_WorldDef wd;
  pdl_DefaultWorldDef(&wd);
  const double ts = 0.5, zeta = 0.3, L = 0.1, dx = 0.05, duration = 0.1;
  const double w0 = pdl::natural_frequency(ts, zeta, false, wd.tolerance), u = dx / duration;
  auto f = [&](double e, double v, double* de, double* dv) {
    *de = v + u * std::cos(e) / L;
    *dv = -w0 * w0 * e - 2 * zeta * w0 * v;
  };
  double e = 0, v = 0;
  const int steps = 1000000;
  const double k = duration / steps;
  for (int i = 0; i < steps; ++i) {
    double e1, v1, e2, v2, e3, v3, e4, v4;
    f(e, v, &e1, &v1);
    f(e + k / 2 * e1, v + k / 2 * v1, &e2, &v2);
    f(e + k / 2 * e2, v + k / 2 * v2, &e3, &v3);
    f(e + k * e3, v + k * v3, &e4, &v4);
    e += k / 6 * (e1 + 2 * e2 + 2 * e3 + e4);
    v += k / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
  }
  for (int hz : {30, 60, 120}) {
    wd.sleep = 0;
    const pdl_WorldId w = pdl_World_Create(&wd);
    const auto r = pdltest::rope(1, L, zeta, ts);
    const pdl_TreeId id = pdl_World_AddTree(w, r.data(), 1, nullptr, nullptr);
    ASSERT_NE(id, 0u);
    pdl_World_Step(w, 1e-6);
    const double d[3] = {dx, 0, 0};
    ASSERT_EQ(pdl_Tree_Perturb(id, 0, d, duration), PDL_OK);
    for (int frame = 0; frame < int(std::lround(duration * hz)); ++frame) pdl_World_Step(w, 1.0 / hz);
    const float* err = pdl_Tree_GetView(id, PDL_VIEW_ERRORS);
    const double off = std::hypot(double(err[0]) - e, double(err[1]));
    std::printf("[ spread   ] lone pendulum pushed 5 cm over 0.1 s, at %d Hz: error %.6f rad at the push's end, the equation's "
                "%.6f (%.2e off)\n", hz, double(err[0]), e, off);
    EXPECT_LE(off, hz == 30 ? 4e-4 : hz == 60 ? 1e-4 : 2e-5) << hz << " Hz";
    pdl_World_Destroy(w);
  }
}

// 11. Frame times that vary (uniform in 8-50 ms: a mean of 29 ms, and frames over maxStep take two
// substeps) stay within 1.5x of the 60 Hz bounds (2 mm for the rope, 5 mm for the hand hit, 10 mm
// under a moving root). Against the measured 60 Hz distances they are 1.5-2.4x (printed): about
// what a second-order scheme gives for substeps of 22 ms on average against 16.7.
TEST(Composition, VaryingFrameTimes) {
  struct Case { std::string name; Scene scene; double bound; };
  std::vector<Case> cases;
  {
    Scene s;
    s.trees.push_back(pdltest::rope(10, 0.1, 0.3, 0.5));
    s.pushes.push_back(push(0, 0, 0.01, 0, 0));
    cases.push_back({"rope 10, top hit", s, 2e-3});
    s.pushes[0] = push(0, 9, 0.02, 0, 0);
    cases.push_back({"rope 10, tip hit", s, 2e-3});
  }
  cases.push_back({"skeleton 54, hand hit", hand_hit(), 5e-3});
  cases.push_back({"rope 10, inertia 0.5, moving root", moving_root(), 10e-3});
  for (const Case& c : cases) {
    const Result fine = run(c.scene, PDL_COUPLING_TREE, kFine, true);
    const double d60 = checked_distance(run(c.scene, PDL_COUPLING_TREE, 60, true), fine);
    const double seconds = c.scene.seconds > 0 ? c.scene.seconds : c.scene.span * fine.max_deadline();
    double worst = 0;
    for (uint32_t seed : {1u, 2u, 3u}) {
      const std::vector<double> times = pdltest::random_frame_times(seed, 0.008, 0.050, seconds);
      const double d = checked_distance(pdltest::measure(c.scene, PDL_COUPLING_TREE, 0, true, nullptr, &times), fine);
      worst = std::max(worst, d);
    }
    std::printf("[ varying  ] %s: distance from 7200 Hz with frames of 8-50 ms %.3f mm (worst of 3), at 60 Hz %.3f mm (ratio %.2f)\n",
                c.name.c_str(), worst * 1e3, d60 * 1e3, worst / d60);
    EXPECT_LE(worst, 1.5 * c.bound) << c.name << ": frames of 8-50 ms are " << worst * 1e3
                                    << " mm from the 7200 Hz run, over 1.5x the 60 Hz bound " << c.bound * 1e3 << " mm";
    EXPECT_LE(d60, c.bound) << c.name << ": 60 Hz is " << d60 * 1e3 << " mm from the 7200 Hz run";
  }
}

// 12. Father pursuit is second order per step: one step of h and two of h / 2 from the same state
// differ by O(h^3) (their ratio for h and h / 2 is 8 at third order, 4 at second).
TEST(Composition, FatherPursuitIsThirdOrderPerStep) {
  auto bent = pdltest::rope(2, 0.1, 0.3, 0.5);
  bent[1].tail[0] = 0.07;
  bent[1].tail[1] = -0.07;
  bent[1].params.settling_time = 3.0;
  std::vector<double> local;
  for (double h : {1.0 / 60, 1.0 / 120, 1.0 / 240}) {
    pdl_WorldDef wd = pdltest::world_def();
    wd.sleep = 0;
    pendula::World one(wd), two(wd);
    pendula::Tree a = one.add_tree(bent.data(), 2), b = two.add_tree(bent.data(), 2);
    ASSERT_TRUE(a && b);
    for (auto* w : {&one, &two}) w->step(1e-6);
    ASSERT_EQ(a.perturb(0, 0.03, 0, 0), PDL_OK);
    ASSERT_EQ(b.perturb(0, 0.03, 0, 0), PDL_OK);
    for (int k = 0; k < 60; ++k) { one.step(1.0 / 1200); two.step(1.0 / 1200); }  // the same state, mid-swing
    one.step(h);
    two.step(h / 2);
    two.step(h / 2);
    local.push_back(std::hypot(double(a.errors()[2]) - b.errors()[2], double(a.errors()[3]) - b.errors()[3]));
  }
  std::printf("[ local    ] one step of h against two of h / 2 (child error, rad): h = 1/60 %.3e, 1/120 %.3e, 1/240 %.3e\n",
              local[0], local[1], local[2]);
  EXPECT_GE(local[0] / local[1], 6.0) << "1/60 -> 1/120: " << local[0] << " -> " << local[1] << " rad";
  EXPECT_GE(local[1] / local[2], 6.0) << "1/120 -> 1/240: " << local[1] << " -> " << local[2] << " rad";
  EXPECT_GT(local[0], 1e-7) << "the comparison is vacuous: no difference at h = 1/60";
}

// 13. settleTime() forecasts the whole tree under coupling 'tree' (its driven parts, a push still to
// come): read at the push, one frame later, and halfway, it matches the settle measured from the
// frames that follow within one frame, for a rope hit at its top, the skeleton's hand hit and a
// rope whose root turns (no inertia: the animation moves the frames the errors live in).
TEST(Composition, SettleTimeForecastsTheTree) {
  struct Case { std::string name; std::vector<pdl_JointDef> joints; int joint; double d[3]; double duration; bool turning; };
  std::vector<Case> cases;
  cases.push_back({"rope 10, top hit", pdltest::rope(10, 0.1, 0.3, 0.5), 0, {0.01, 0, 0}, 0, false});
  cases.push_back({"rope 10, top pushed over 0.2 s", pdltest::rope(10, 0.1, 0.3, 0.5), 0, {0.02, 0, 0}, 0.2, false});
  cases.push_back({"skeleton 54, hand hit", pdltest::skeleton(false), 19, {0, 0.05, 0.05}, 0, false});
  cases.push_back({"rope 10, top hit, root turning", pdltest::rope(10, 0.1, 0.3, 0.5), 0, {0.01, 0, 0}, 0, true});
  const double hz = 60, dt = 1 / hz;
  for (const Case& c : cases) {
    const int n = int(c.joints.size());
    // The tree's peak error, as the core sees it (every substep): from the same scene at 7,200 Hz.
    auto simulate = [&](double step_hz, int frames, std::vector<double>* largest, std::vector<double>* forecasts,
                        const std::vector<int>& read_at) {
      pdl_WorldDef wd = pdltest::world_def();
      wd.sleep = 0;
      pendula::World w(wd);
      pendula::Tree t = w.add_tree(c.joints.data(), n);
      EXPECT_TRUE(t) << c.name;
      w.step(1e-6);
      EXPECT_EQ(t.perturb(c.joint, c.d[0], c.d[1], c.d[2], c.duration), PDL_OK);
      double time = 0;
      for (int k = 0; k <= frames; ++k) {
        if (std::find(read_at.begin(), read_at.end(), k) != read_at.end()) forecasts->push_back(t.settle_time());
        if (k == frames) break;
        time += 1 / step_hz;
        if (c.turning) {
          const double pos[3] = {0, 0, 0}, half = 0.25 * std::sin(2 * kPi * 0.5 * time);
          const double rot[4] = {0, 0, std::sin(half), std::cos(half)};
          pdl_Tree_SetRootTransform(t.id(), pos, rot);
        }
        w.step(1 / step_hz);
        double m = 0;
        for (int j = 0; j < n; ++j) m = std::max(m, std::hypot(double(t.errors()[2 * j]), double(t.errors()[2 * j + 1])));
        largest->push_back(m);
      }
    };
    double T = 0;  // the deadline: the largest settling time of a free joint
    for (const auto& j : c.joints)
      if (!j.params.kinematic) T = std::max(T, j.params.settling_time);
    const int frames = int(std::lround(3 * T * hz));
    std::vector<double> fine_err, fine_unused, err, forecast;
    simulate(kFine, int(std::lround(3 * T * kFine)), &fine_err, &fine_unused, {});
    const double band = pdltest::world_def().tolerance * *std::max_element(fine_err.begin(), fine_err.end());
    const std::vector<int> reads = {0, 1, int(std::lround(0.5 * T * hz))};
    simulate(hz, frames, &err, &forecast, reads);
    int last = -1;
    for (int k = 0; k < int(err.size()); ++k)
      if (err[size_t(k)] > band) last = k;
    // err[k] is at the end of frame k + 1: the tree is last seen outside the band at (last + 1) dt
    // and inside from (last + 2) dt on, so it settles within that frame; the forecast must be
    // within one frame of it.
    for (size_t r = 0; r < reads.size(); ++r) {
      const double lo = std::max(0.0, (last + 1 - reads[r]) * dt), hi = std::max(0.0, (last + 2 - reads[r]) * dt);
      std::printf("[ forecast ] %s: settleTime() after %d frames %.4f s, measured between %.4f and %.4f s\n",
                  c.name.c_str(), reads[r], forecast[r], lo, hi);
      EXPECT_GE(forecast[r], lo - dt - 1e-9) << c.name << ", read after " << reads[r] << " frames";
      EXPECT_LE(forecast[r], hi + dt + 1e-9) << c.name << ", read after " << reads[r] << " frames";
    }
    EXPECT_GT(last, 0) << c.name << ": never outside the band, the comparison is vacuous";
  }
}

// 14. No swing error jumps across the antipode: short bars under fast parents (the README's pop
// scenes) at 30 and 60 Hz never change their error (a, b) by more than pi in a frame under
// coupling 'tree'. Control: coupling 'joint' (which keeps ABI 7's geometry) does.
TEST(Composition, NoSwingErrorCrossesTheAntipode) {
  double joint_worst = 0;
  for (const Scene& s : pdltest::pop_scenes())
    for (double hz : {30.0, 60.0}) {
      const Result fine = run(s, PDL_COUPLING_TREE, kFine, true);
      const pdltest::Pop tree = pdltest::worst_pop(run(s, PDL_COUPLING_TREE, hz, true), fine);
      const pdltest::Pop joint = pdltest::worst_pop(run(s, PDL_COUPLING_JOINT, hz, true), run(s, PDL_COUPLING_JOINT, kFine, true));
      joint_worst = std::max(joint_worst, joint.jump);
      std::printf("[ antipode ] %s, %.0f Hz: largest error change in a frame %.3f rad ('joint': %.3f)\n", s.name.c_str(), hz,
                  tree.jump, joint.jump);
      EXPECT_LE(tree.jump, kPi) << s.name << " at " << hz << " Hz";
    }
  EXPECT_GT(joint_worst, kPi) << "control: coupling 'joint' was expected to cross the antipode in some scene";

  // A bar pushed up to 2.94 rad from its target (hanging down, now nearly up), then its anchor
  // moved across under it: the held mass is seen past the antipode. 'tree' keeps the side (the
  // limit holds the bar there); 'joint' flips to the other side, a 6 rad jump of its error.
  for (int coupling : {PDL_COUPLING_TREE, PDL_COUPLING_JOINT}) {
    pdl_WorldDef wd = pdltest::world_def();
    wd.sleep = 0;
    wd.coupling = coupling;
    pendula::World w(wd);
    const auto joints = pdltest::rope(2, 0.1, 0.3, 0.5);
    pendula::Tree t = w.add_tree(joints.data(), 2);
    ASSERT_TRUE(t);
    w.step(1e-6);
    ASSERT_EQ(t.perturb(1, 0.004, 0.2, 0), PDL_OK);
    w.step(1.0 / 60);
    const float a0 = t.errors()[2], b0 = t.errors()[3];
    ASSERT_GT(std::hypot(a0, b0), 2.9) << "the set-up did not turn the bar near its antipode";
    ASSERT_EQ(t.perturb(0, 0.04, 0, 0), PDL_OK);
    w.step(1.0 / 60);
    const double change = std::hypot(double(t.errors()[2]) - a0, double(t.errors()[3]) - b0);
    std::printf("[ antipode ] bar near its antipode, anchor moved across: error change %.3f rad (coupling '%s')\n", change,
                coupling == PDL_COUPLING_TREE ? "tree" : "joint");
    if (coupling == PDL_COUPLING_TREE) EXPECT_LE(change, kPi);
    else EXPECT_GT(change, kPi) << "control: coupling 'joint' was expected to flip across the antipode";
  }
}

// 15. No pops: short bars under fast parents (pop_scenes(): the skeleton's free fingers under a
// hand or forearm push, the octopus's tapering tentacles, an underdamped rope pushed at its top, a
// short bar folded back) turn no joint more in a 30 or 60 Hz frame than 1.25x the fine motion's
// turn over it plus 0.05 rad. The fine steps do it: with whole substeps (control) the fingers are
// 0.11-0.32 rad over at 60 Hz and 0.69 at 30 Hz (2.3-2.4 rad under coupling 'joint'). (With at most
// 16 fine steps a substep, the forearm push at 30 Hz was 0.002 rad over: the cap bound there.)
TEST(Composition, ShortBarsDoNotPop) {
  double whole_worst = -1e9;
  for (const Scene& s : pdltest::pop_scenes()) {
    const Result fine = run(s, PDL_COUPLING_TREE, kFine, true);
    for (double hz : {30.0, 60.0}) {
      const pdltest::Pop pop = pdltest::worst_pop(run(s, PDL_COUPLING_TREE, hz, true), fine);
      pdl::g_fine_steps = false;
      const pdltest::Pop whole = pdltest::worst_pop(run(s, PDL_COUPLING_TREE, hz, true), run(s, PDL_COUPLING_TREE, kFine, true));
      pdl::g_fine_steps = true;
      whole_worst = std::max(whole_worst, whole.excess);
      std::printf("[ pops     ] %s, %.0f Hz: worst excess %+.4f rad (joint %d at %.3f s: %.3f against %.3f); whole substeps %+.3f\n",
                  s.name.c_str(), hz, pop.excess, pop.joint, pop.time, pop.coarse, pop.fine, whole.excess);
      EXPECT_LE(pop.excess, 0.0)
          << s.name << " at " << hz << " Hz: joint " << pop.joint << " turned " << pop.coarse << " rad in a frame where the fine motion turned " << pop.fine;
    }
  }
  EXPECT_GT(whole_worst, 0.1) << "control: whole substeps were expected to pop";
}

// 15b. The world option: whole_substeps = 1 takes every substep whole, bit for bit as with the fine
// steps turned off, and differs from the default where a joint turns fast (a zeta 0.1 rope pushed
// 0.3 m at its top, 30 Hz).
TEST(Composition, WholeSubstepsOptionTurnsTheFineStepsOff) {
  auto tails = [](int whole) {
    pdl_WorldDef wd = pdltest::world_def();
    wd.sleep = 0;
    wd.whole_substeps = whole;
    pendula::World w(wd);
    const auto joints = pdltest::rope(10, 0.1, 0.1, 0.5);
    pendula::Tree t = w.add_tree(joints.data(), 10);
    EXPECT_TRUE(t);
    w.step(1e-6);
    EXPECT_EQ(t.perturb(0, 0.3, 0, 0), PDL_OK);
    std::vector<float> out;
    for (int f = 0; f < 18; ++f) {
      w.step(1.0 / 30);
      const auto v = t.tail_positions();
      out.insert(out.end(), v.data, v.data + 30);
    }
    return out;
  };
  const std::vector<float> fine = tails(0), whole = tails(1);
  pdl::g_fine_steps = false;
  const std::vector<float> off = tails(0);
  pdl::g_fine_steps = true;
  EXPECT_EQ(std::memcmp(whole.data(), off.data(), whole.size() * sizeof(float)), 0) << "whole_substeps differs from the fine steps off";
  double most = 0;
  for (size_t i = 0; i < fine.size(); ++i) most = std::max(most, std::abs(double(fine[i]) - whole[i]));
  std::printf("[ whole    ] rope 10, zeta 0.1, top pushed 0.3 m, 30 Hz: fine steps and whole substeps differ by up to %.2f mm\n", most * 1e3);
  EXPECT_GT(most, 1e-3) << "the fine steps changed nothing here";
}

// 16. No snap at the deadline: the driven parts go to zero at T with their rates, so the step that
// reaches T moves the mass points no more than the steps before it. (When the driven part took the
// parent's drift in full until T and the fade alone brought it to zero, the octopus's tentacle
// tips, still dragged by their moving anchors, snapped into place in the step that reached T:
// 3.1 mm in 1/7,200 s, where a step moved them 0.02 mm.)
TEST(Composition, NoSnapAtTheDeadline) {
  struct Case { const char* name; Scene scene; };
  std::vector<Case> cases(3);
  cases[0].name = "octopus, uniform Ts 1.2, zeta 0.25, tentacle root pulled 0.15 m";
  cases[0].scene.trees.push_back(pdltest::octopus(1.2, 0.25, 1.0));
  cases[0].scene.pushes.push_back(push(0, 1, -0.15, 0, 0));
  cases[1].name = "rope 20, zeta 0.3, top pushed 1 cm";
  cases[1].scene.trees.push_back(pdltest::rope(20, 0.1, 0.3, 0.5));
  cases[1].scene.pushes.push_back(push(0, 0, 0.01, 0, 0));
  cases[2].name = "cloth, chains 7 and 8 poked 0.1 m";
  cases[2].scene.cloth = true;
  for (int c = 7; c <= 8; ++c) cases[2].scene.pushes.push_back(push(c, 10, 0, 0, 0.1));
  const double hz = 2400.0;
  for (Case& c : cases) {
    c.scene.span = 1.2;
    const Result r = run(c.scene, PDL_COUPLING_TREE, hz, true);
    const double T = r.max_deadline();
    auto move = [&](size_t k) {  // the largest mass-point move of frame k, m
      double most = 0;
      for (size_t i = 0; i + 2 < r.tails[k].size(); i += 3) {
        const double dx = r.tails[k][i] - r.tails[k - 1][i], dy = r.tails[k][i + 1] - r.tails[k - 1][i + 1],
                     dz = r.tails[k][i + 2] - r.tails[k - 1][i + 2];
        most = std::max(most, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
      return most;
    };
    size_t at = 1;  // the frame that reaches T
    while (at + 1 < r.times.size() && r.times[at] < T - 1e-9) ++at;
    ASSERT_GT(at, 40u) << c.name;
    double before = 0;
    for (size_t k = at - 40; k < at; ++k) before = std::max(before, move(k));
    const double reach = move(at), after = move(at + 1);
    std::printf("[ deadline ] %-62s T %.2f s: the step to T moves %.4f mm, the 40 before it at most %.4f mm, the next %.4f mm\n",
                c.name, T, reach * 1e3, before * 1e3, after * 1e3);
    EXPECT_LE(reach, 1.5 * before + 1e-7) << c.name << ": the mass points snap into place at the deadline";
    EXPECT_LE(after, 1.5 * before + 1e-7) << c.name;
  }
}

}  // namespace
