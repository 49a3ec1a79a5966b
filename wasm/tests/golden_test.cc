// Recorded scenarios, hashed: the same constants natively and in WASM (tests/core/golden.test.ts
// runs the same scenarios through the TypeScript API). Any change of the core's arithmetic shows.
// To re-record after an intended change: PENDULA_UPDATE_GOLDEN=1 ctest (and explain it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "testing.h"

namespace {

const char* kGolden = PENDULA_GOLDEN_DIR "/scenarios.json";

// FNV-1a, 32 bits, over the bytes of floats (little-endian on x86-64 and WASM alike).
struct Fnv {
  uint32_t h = 2166136261u;
  void add(const float* p, int32_t n) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(p);
    for (int32_t i = 0; i < 4 * n; ++i) { h ^= b[i]; h *= 16777619u; }
  }
};

// The scenario, step for step as in tests/core/golden.test.ts. Its inputs use only +, -, *, /,
// sqrt and % in double, which both languages round identically.
uint32_t run_scenario() {
  pdl_WorldDef wa = pdltest::world_def();
  pdl_WorldDef wb = pdltest::world_def(PDL_INTEGRATOR_VERLET, PDL_SETTLING_PAPER);
  wb.tolerance = 0.02;
  wb.max_step = 1.0 / 60;
  pendula::World worlds[2] = {pendula::World(wa), pendula::World(wb)};
  const double base[3][3] = {{0, 0, 0}, {1000, 0, -2000}, {-1, 2, 0}};
  pdl_JointDef defs[3];
  for (auto& d : defs) pdl_DefaultJointDef(&d);
  defs[0].offset[1] = 0.1; defs[0].tail[1] = -0.5;
  defs[0].params.settling_time = 0.5; defs[0].params.damping_ratio = 0.2;
  defs[1].tail[0] = 0.3; defs[1].tail[1] = -0.4; defs[1].tail[2] = 0.1;
  defs[1].params.settling_time = 0.3; defs[1].params.damping_ratio = 1.0;
  defs[2].offset[0] = 0.2; defs[2].tail[1] = 0; defs[2].tail[2] = 1;
  defs[2].params.settling_time = 0.8; defs[2].params.damping_ratio = 1.5;
  defs[2].params.max_angle = 1.0; defs[2].params.target_space = PDL_SPACE_PARENT;
  pendula::Tree trees[2][3];
  for (int w = 0; w < 2; ++w)
    for (int k = 0; k < 3; ++k) trees[w][k] = worlds[w].add_tree(&defs[k], 1, base[k], nullptr);

  Fnv fnv;
  for (int f = 0; f < 600; ++f) {
    const double dt = f % 7 == 6 ? 0.05 : 1.0 / 60;
    for (int w = 0; w < 2; ++w) {
      for (int k = 0; k < 3; ++k) {
        const double u = double(f % 97) / 97 - 0.5 + 0.1 * k, v = double(f % 53) / 53 - 0.5;
        double q[4] = {0.3 * u, 0.2 * v, u * v, 1};
        double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        float* in = trees[w][k].local_rotations().data;
        for (int c = 0; c < 4; ++c) in[c] = float(q[c] / n);
        double r[4] = {0, 0.1 * u, 0, 1};
        n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        for (double& x : r) x = x / n;
        const double p[3] = {base[k][0] + 0.001 * f, base[k][1], base[k][2]};
        EXPECT_EQ(trees[w][k].set_root_transform(p, r), PDL_OK);
      }
      if (f % 50 == 10) EXPECT_EQ(trees[w][(f / 50) % 3].perturb(0, 0.1, 0.02 * (f % 3), -0.05), PDL_OK);
      EXPECT_EQ(worlds[w].step(dt), PDL_OK);
    }
    for (int w = 0; w < 2; ++w)
      for (int k = 0; k < 3; ++k) {
        const pendula::Tree& t = trees[w][k];
        for (auto span : {t.output_rotations(), t.tail_positions(), t.joint_positions(), t.errors(), t.rates()})
          fnv.add(span.data, span.size);
      }
  }
  return fnv.h;
}

void set_rotation(float* q, double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  q[0] = float(x / n); q[1] = float(y / n); q[2] = float(z / n); q[3] = float(w / n);
}

void normalized(double* r, double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  r[0] = x / n; r[1] = y / n; r[2] = z / n; r[3] = w / n;
}

// Trees: a branching figure (kinematic root, 'parent' arms, masses) and an inertial rope on a
// moving root; timed pushes with and without duration, a teleport, run-time parameter changes;
// one world as defaults, one with Verlet, 2 iterations, 'mass' aggregate and no sleep.
uint32_t run_tree_scenario() {
  pdl_WorldDef wa = pdltest::world_def();
  pdl_WorldDef wb = pdltest::world_def(PDL_INTEGRATOR_VERLET, PDL_SETTLING_EXACT);
  wb.iterations = 2;
  wb.aggregate = PDL_AGGREGATE_MASS;
  wb.sleep = 0;
  pendula::World worlds[2] = {pendula::World(wa), pendula::World(wb)};
  pdl_JointDef fig[7];
  for (int i = 0; i < 7; ++i) {
    pdl_DefaultJointDef(&fig[i]);
    fig[i].params.mass = 1 + i;
    fig[i].tail[1] = 0;
  }
  const double figure[7][7] = {  // parent, offset, tail
      {-1, 0, 1, 0, 0, 0.3, 0},     {0, 0, 0.3, 0, 0, 0.3, 0},     {1, 0, 0.3, 0, 0, 0.2, 0},
      {1, -0.2, 0.25, 0, -0.3, 0, 0}, {3, -0.3, 0, 0, -0.1, 0, 0}, {1, 0.2, 0.25, 0, 0.3, 0, 0},
      {5, 0.3, 0, 0, 0.1, 0, 0}};
  for (int i = 0; i < 7; ++i) {
    fig[i].parent = int32_t(figure[i][0]);
    for (int c = 0; c < 3; ++c) { fig[i].offset[c] = figure[i][1 + c]; fig[i].tail[c] = figure[i][4 + c]; }
  }
  fig[0].params.kinematic = 1;
  fig[2].params.settling_time = 0.3; fig[2].params.damping_ratio = 0.8;
  fig[3].params.target_space = PDL_SPACE_PARENT; fig[4].params.target_space = PDL_SPACE_PARENT;
  fig[6].params.damping_ratio = 1.5;
  pdl_JointDef rope[6];
  for (int i = 0; i < 6; ++i) {
    pdl_DefaultJointDef(&rope[i]);
    rope[i].parent = i - 1;
    rope[i].tail[1] = -0.2;
    if (i > 0) rope[i].offset[1] = -0.2;
    rope[i].params.inertia = i == 0 ? 0.0 : (i == 1 ? 0.5 : 1.0);
    rope[i].params.damping_ratio = 0.3;
    rope[i].params.settling_time = 0.8;
  }
  const double rope_base[3] = {2, 3, 0};
  pendula::Tree trees[2][2];
  for (int w = 0; w < 2; ++w) {
    trees[w][0] = worlds[w].add_tree(fig, 7);
    trees[w][1] = worlds[w].add_tree(rope, 6, rope_base);
  }
  Fnv fnv;
  for (int f = 0; f < 600; ++f) {
    const double dt = f % 7 == 6 ? 0.05 : 1.0 / 60;
    const double u0 = double(f % 89) / 89 - 0.5;
    const double tri = 0.01 * double(f % 120 < 60 ? f % 120 : 120 - f % 120);
    for (int w = 0; w < 2; ++w) {
      const pendula::Tree& a = trees[w][0];
      const pendula::Tree& r = trees[w][1];
      for (int i = 0; i < 7; ++i) {
        const double u = double((f + 13 * i) % 89) / 89 - 0.5, v = double((3 * f + 7 * i) % 61) / 61 - 0.5;
        set_rotation(a.local_rotations().data + 4 * i, 0.1 * u, 0.1 * v, 0.05 * u * v, 1);
      }
      double rot[4];
      normalized(rot, 0, 0.05 * u0, 0, 1);
      const double pos[3] = {0.001 * f, 0, 0};
      EXPECT_EQ(a.set_root_transform(pos, rot), PDL_OK);
      if (f == 300) {
        const double tp[3] = {5, 3, 1};
        normalized(rot, 0, 0.3, 0, 1);
        EXPECT_EQ(r.teleport(tp, rot), PDL_OK);
      }
      if (f >= 300) {
        const double rp[3] = {5 + tri, 3, 1};
        normalized(rot, 0, 0.3, 0, 1);
        EXPECT_EQ(r.set_root_transform(rp, rot), PDL_OK);
      } else {
        const double rp[3] = {2 + tri, 3, 0}, id[4] = {0, 0, 0, 1};
        EXPECT_EQ(r.set_root_transform(rp, id), PDL_OK);
      }
      if (f % 40 == 5) {
        const int k = f / 40;
        EXPECT_EQ(a.perturb(k % 7, 0.05, 0.03, -0.02, k % 2 ? 0.1 : 0.0), PDL_OK);
        EXPECT_EQ(r.perturb(k % 6, -0.04, 0, 0.03), PDL_OK);
      }
      if (f == 200) {
        pdl_JointParams p = a.params(2);
        p.settling_time = 0.6;
        p.target_space = PDL_SPACE_PARENT;
        EXPECT_EQ(a.set_params(2, p), PDL_OK);
        p = r.params(3);
        p.damping_ratio = 0.9;
        EXPECT_EQ(r.set_params(3, p), PDL_OK);
      }
      EXPECT_EQ(worlds[w].step(dt), PDL_OK);
    }
    for (int w = 0; w < 2; ++w)
      for (int k = 0; k < 2; ++k) {
        const pendula::Tree& t = trees[w][k];
        for (auto span : {t.output_rotations(), t.tail_positions(), t.joint_positions(), t.errors(), t.rates()})
          fnv.add(span.data, span.size);
      }
  }
  return fnv.h;
}

// The octopus of the paper with seeded pulls (issue 8's determinism scenario): a kinematic body
// and 8 tentacles of 18 pendulums, settling times tapering by 0.85 down each tentacle; an LCG
// picks when (every 20 to 79 frames) and which tentacle root is pulled toward the centre, every
// other pull spread over 0.1 s; 10,000 steps at 60 Hz, outputs hashed every 10th frame.
uint32_t run_octopus_scenario(int steps) {
  const double s = std::sqrt(0.5);
  const double dirs[8][2] = {{1, 0}, {s, s}, {0, 1}, {-s, s}, {-1, 0}, {-s, -s}, {0, -1}, {s, -s}};
  pdl_JointDef joints[145];
  pdl_DefaultJointDef(&joints[0]);
  joints[0].tail[1] = 0.3;
  joints[0].params.kinematic = 1;
  for (int a = 0; a < 8; ++a) {
    double ts = 1.2;
    for (int i = 0; i < 18; ++i) {
      pdl_JointDef& j = joints[1 + 18 * a + i];
      pdl_DefaultJointDef(&j);
      j.parent = i == 0 ? 0 : 18 * a + i;
      const double d[3] = {dirs[a][0] * 0.08, -0.02, dirs[a][1] * 0.08};
      for (int c = 0; c < 3; ++c) { j.offset[c] = d[c]; j.tail[c] = d[c]; }
      if (i == 0) j.offset[1] = 0;
      j.params.settling_time = ts;
      j.params.damping_ratio = 0.25;
      ts *= 0.85;
    }
  }
  pendula::World world;
  pendula::Tree t = world.add_tree(joints, 145);
  uint32_t lcg = 12345;
  auto next = [&lcg]() { lcg = lcg * 1664525u + 1013904223u; return lcg; };
  int next_pull = 10, pulls = 0;
  Fnv fnv;
  for (int f = 0; f < steps; ++f) {
    if (f == next_pull) {
      const int a = int(next() >> 16) % 8;
      EXPECT_EQ(t.perturb(1 + 18 * a, -0.15 * dirs[a][0], 0.0, -0.15 * dirs[a][1], pulls % 2 ? 0.1 : 0.0), PDL_OK);
      next_pull = f + 20 + int(next() >> 16) % 60;
      ++pulls;
    }
    EXPECT_EQ(world.step(1.0 / 60), PDL_OK);
    if (f % 10 == 9)
      for (auto span : {t.output_rotations(), t.tail_positions(), t.joint_positions(), t.errors(), t.rates()})
        fnv.add(span.data, span.size);
  }
  return fnv.h;
}

std::string read_file(const char* path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string hex(uint32_t h) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%08x", h);
  return buf;
}

// Checks (or, with PENDULA_UPDATE_GOLDEN set, records) the hashes of both scenarios.
TEST(Golden, ScenarioHashes) {
  const std::string singles = hex(run_scenario()), trees = hex(run_tree_scenario()),
                    octopus = hex(run_octopus_scenario(10000));
  if (std::getenv("PENDULA_UPDATE_GOLDEN")) {
    std::ofstream out(kGolden);
    out << "{\n  \"frames\": 600,\n  \"single-pendulums-v2\": \"" << singles << "\",\n  \"trees-v1\": \""
        << trees << "\",\n  \"octopus-steps\": 10000,\n  \"octopus-v1\": \"" << octopus << "\"\n}\n";
  }
  const std::string text = read_file(kGolden);
  for (const auto& [key, value] : {std::make_pair("single-pendulums-v2", singles), std::make_pair("trees-v1", trees),
                                   std::make_pair("octopus-v1", octopus)}) {
    const std::string quoted = std::string("\"") + key + "\": \"";
    const size_t at = text.find(quoted);
    ASSERT_NE(at, std::string::npos) << "no " << key << " in " << kGolden;
    EXPECT_EQ(text.substr(at + quoted.size(), 8), value) << key;
  }
}

// Running it twice gives the same hash: no state leaks from one set of worlds to the next.
TEST(Golden, ScenariosAreDeterministic) {
  EXPECT_EQ(run_scenario(), run_scenario());
  EXPECT_EQ(run_tree_scenario(), run_tree_scenario());
}

}  // namespace
