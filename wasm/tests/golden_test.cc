// One recorded scenario, hashed: the same constant natively and in WASM (tests/core/golden.test.ts
// runs the same scenario through the TypeScript API). Any change of the core's arithmetic shows.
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

const char* kGolden = PENDULA_GOLDEN_DIR "/single-pendulums.json";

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

std::string read_file(const char* path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Golden, SinglePendulumsScenarioHash) {
  char hex[16];
  std::snprintf(hex, sizeof(hex), "%08x", run_scenario());
  if (std::getenv("PENDULA_UPDATE_GOLDEN")) {
    std::ofstream out(kGolden);
    out << "{\n  \"scenario\": \"single-pendulums-v1\",\n  \"frames\": 600,\n  \"fnv1a32\": \"" << hex
        << "\"\n}\n";
  }
  const std::string text = read_file(kGolden);
  const std::string key = "\"fnv1a32\": \"";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos) << "no hash in " << kGolden;
  EXPECT_EQ(text.substr(at + key.size(), 8), std::string(hex));
}

// Running it twice gives the same hash: no state leaks from one set of worlds to the next.
TEST(Golden, ScenarioIsDeterministic) { EXPECT_EQ(run_scenario(), run_scenario()); }

}  // namespace
