// scene.h: the benchmark scene text file of tests/bench/SCENES.md ("Text file"), parsed into pdl_*
// defs. The option names and enum strings map onto the C structs exactly as @pendula/core does it
// (packages/core/src/pendula.ts createWorld, validate.ts writeJointParams, cloth.ts
// writeClothDef); range checks are left to the core, as in TypeScript. Any error prints
// "<file>:<line>: <message>" on stderr and exits with code 2.
#ifndef PENDULA_BENCH_SCENE_H
#define PENDULA_BENCH_SCENE_H

#include <errno.h>
#include <stdint.h>

#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "pendula/pendula.h"

namespace bench {

struct Clip {
  int32_t joints = 0;
  std::vector<float> rotations;  // F*n*4, float32 as in the JS Float32Array
  std::vector<double> root;      // F*7: position offset (3), rotation (4)
};

struct SceneTree {
  std::vector<pdl_JointDef> joints;
  double root_position[3] = {0, 0, 0};
  int32_t clip = -1;   // index into Scene::clips, -1: no animation
  int32_t phase = 0;
  int32_t line = 0;    // of the `tree` record, for messages
};

struct Event {
  int32_t frame, tree, joint;
  double delta[3];
  double duration;
};

struct Poke {
  int32_t frame;
  double point[3], delta[3];
  double radius;
};

struct SceneCloth {
  pdl_ClothDef def;
  std::vector<Poke> pokes;
  int32_t line = 0;
};

struct SceneCollider {
  pdl_ColliderDef def;  // def.tree: the scene's tree index (-1: a world collider), made an id by the bench
  int32_t tree = -1;
  int32_t line = 0;
};

struct Scene {
  std::string name;
  double dt = 0;
  int32_t frames = 0;  // F
  pdl_WorldDef world;
  double max_delta = 0.1;  // s: the longest step (WorldOptions.maxDelta, which TypeScript's world.step applies)
  int32_t world_line = 0;
  std::vector<Clip> clips;
  std::vector<SceneTree> trees;
  std::vector<Event> events;
  std::vector<SceneCloth> cloths;
  std::vector<SceneCollider> colliders;
};

// ---- The parser ----------------------------------------------------------------------------

// Splits the file into lines of whitespace-separated tokens, in place (no copies of the numbers).
class Reader {
 public:
  Reader(const char* path, std::string text) : path_(path), text_(std::move(text)) {}

  // The next non-blank line into tok(); false at the end of the file.
  bool Next() {
    tok_.clear();
    while (tok_.empty()) {
      if (pos_ >= text_.size()) return false;
      size_t end = text_.find('\n', pos_);
      if (end == std::string::npos) end = text_.size();
      ++line_;
      char* p = &text_[pos_];
      char* stop = &text_[0] + end;
      *stop = '\0';  // the '\n', or the string's own terminator
      while (p < stop) {
        while (p < stop && std::isspace(static_cast<unsigned char>(*p))) *p++ = '\0';
        if (p < stop) tok_.push_back(p);
        while (p < stop && !std::isspace(static_cast<unsigned char>(*p))) ++p;
      }
      pos_ = end + 1;
    }
    return true;
  }
  // Reads the next line, which must be a `keyword` record of `count` tokens (0: any count);
  // keyword "" is a line of `count` numbers (clip data).
  void Expect(const char* keyword, size_t count) {
    const bool data = !keyword[0];
    if (!Next()) Fail("unexpected end of file: expected %s%s%s", data ? "a line of numbers" : "'", keyword, data ? "" : "'");
    if (!data && std::strcmp(tok_[0], keyword) != 0) Fail("expected '%s', got '%s'", keyword, tok_[0]);
    if (data && tok_.size() != count) Fail("expected a line of %zu numbers, got %zu tokens", count, tok_.size());
    if (count && tok_.size() != count) Fail("'%s' takes %zu tokens, got %zu", keyword, count, tok_.size());
  }
  [[noreturn]] void Fail(const char* format, ...) const __attribute__((format(printf, 2, 3))) {
    std::fprintf(stderr, "pendula_bench: %s:%d: ", path_, line_);
    va_list args;
    va_start(args, format);
    std::vfprintf(stderr, format, args);
    va_end(args);
    std::fputc('\n', stderr);
    std::exit(2);
  }
  // Numbers as JavaScript's String(x) prints them: strtod, the whole token.
  double Num(const char* s, const char* what) const {
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end == s || *end != '\0') Fail("%s: '%s' is not a number", what, s);
    return v;
  }
  int32_t Int(const char* s, const char* what, int64_t lo, int64_t hi) const {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s, &end, 10);
    if (end == s || *end != '\0' || errno) Fail("%s: '%s' is not an integer", what, s);
    if (v < lo || v > hi) Fail("%s: %lld is outside [%lld, %lld]", what, v, (long long)lo, (long long)hi);
    return static_cast<int32_t>(v);
  }
  double Num(size_t i, const char* what) const { return Num(tok_[i], what); }
  int32_t Int(size_t i, const char* what, int64_t lo, int64_t hi) const { return Int(tok_[i], what, lo, hi); }
  // The index of value in names (an enum string of the TS API), or a failure naming key.
  int32_t Enum(const char* key, const char* value, std::initializer_list<const char*> names) const {
    int32_t i = 0;
    for (const char* n : names) {
      if (std::strcmp(n, value) == 0) return i;
      ++i;
    }
    std::string known;
    for (const char* n : names) known += (known.empty() ? "'" : ", '") + std::string(n) + "'";
    Fail("%s=%s: expected one of %s", key, value, known.c_str());
  }
  // Splits every token from `first` on into key and value (the token is changed in place) and
  // calls apply(key, value); apply returns false for an unknown key.
  template <typename Apply>
  void KeyValues(size_t first, const char* what, const char* known, Apply apply) {
    for (size_t i = first; i < tok_.size(); ++i) {
      char* eq = std::strchr(tok_[i], '=');
      if (!eq || eq == tok_[i]) Fail("%s option '%s' is not key=value", what, tok_[i]);
      *eq = '\0';
      if (!apply(tok_[i], eq + 1)) Fail("unknown %s key '%s' (known: %s)", what, tok_[i], known);
    }
  }
  // Comma-separated numbers of an array value (cloth options), exactly n of them.
  void Numbers(const char* key, char* value, double* out, int n) const {
    int k = 0;
    for (char* s = value; ; ++k) {
      char* comma = std::strchr(s, ',');
      if (comma) *comma = '\0';
      if (k < n) out[k] = Num(s, key);
      if (!comma) break;
      s = comma + 1;
    }
    if (k + 1 != n) Fail("%s takes %d comma-separated numbers, got %d", key, n, k + 1);
  }

  const std::vector<char*>& tok() const { return tok_; }
  int32_t line() const { return line_; }

 private:
  const char* path_;
  std::string text_;
  size_t pos_ = 0;
  int32_t line_ = 0;
  std::vector<char*> tok_;
};

inline bool Bool(const Reader& r, const char* key, const char* value) {
  return r.Enum(key, value, {"false", "true"}) == 1;
}

// WorldOptions (packages/core/src/pendula.ts createWorld).
inline void ParseWorld(Reader& r, pdl_WorldDef* w, double* max_delta) {
  r.KeyValues(1, "world", "integrator, settling, tolerance, maxStep, maxSubsteps, iterations, aggregate, sleep, coupling, fineSteps, maxDelta",
              [&](const char* k, char* v) {
    if (!std::strcmp(k, "integrator")) w->integrator = r.Enum(k, v, {"exact", "verlet"});
    else if (!std::strcmp(k, "settling")) w->settling = r.Enum(k, v, {"exact", "paper"});
    else if (!std::strcmp(k, "tolerance")) w->tolerance = r.Num(v, k);
    else if (!std::strcmp(k, "maxStep")) w->max_step = r.Num(v, k);
    else if (!std::strcmp(k, "maxSubsteps")) w->max_substeps = r.Int(v, k, INT32_MIN, INT32_MAX);
    else if (!std::strcmp(k, "iterations")) w->iterations = r.Int(v, k, INT32_MIN, INT32_MAX);
    else if (!std::strcmp(k, "aggregate")) w->aggregate = r.Enum(k, v, {"sum", "average", "mass", "weight"});
    else if (!std::strcmp(k, "sleep")) w->sleep = Bool(r, k, v) ? 1 : 0;
    else if (!std::strcmp(k, "coupling")) w->coupling = r.Enum(k, v, {"tree", "joint"});
    else if (!std::strcmp(k, "fineSteps")) w->whole_substeps = Bool(r, k, v) ? 0 : 1;
    else if (!std::strcmp(k, "maxDelta")) *max_delta = r.Num(v, k);
    else return false;
    return true;
  });
}

// `j` record: JointDef (world.ts addTree, validate.ts writeJointParams).
inline void ParseJoint(Reader& r, pdl_JointDef* j) {
  const auto& t = r.tok();
  if (t.size() < 8) r.Fail("'j' takes parent, offset (3), tail (3) and key=value options: %zu tokens", t.size());
  pdl_DefaultJointDef(j);
  j->parent = r.Int(1, "parent", INT32_MIN, INT32_MAX);
  for (int c = 0; c < 3; ++c) j->offset[c] = r.Num(2 + c, "offset");
  for (int c = 0; c < 3; ++c) j->tail[c] = r.Num(5 + c, "tail");
  pdl_JointParams& p = j->params;
  r.KeyValues(8, "joint", "settlingTime, dampingRatio, inertia, mass, weight, maxAngle, wind, targetSpace, kinematic, "
              "collisionRadius, collisionMask, limitSwing, limitRest, twistSettlingTime, twistDampingRatio, limitTwist, gravity",
              [&](const char* k, char* v) {
    if (!std::strcmp(k, "settlingTime")) p.settling_time = r.Num(v, k);
    else if (!std::strcmp(k, "dampingRatio")) p.damping_ratio = r.Num(v, k);
    else if (!std::strcmp(k, "inertia")) p.inertia = r.Num(v, k);
    else if (!std::strcmp(k, "mass")) p.mass = r.Num(v, k);
    else if (!std::strcmp(k, "weight")) p.weight = r.Num(v, k);
    else if (!std::strcmp(k, "maxAngle")) p.max_angle = r.Num(v, k);
    else if (!std::strcmp(k, "wind")) p.wind = r.Num(v, k);
    else if (!std::strcmp(k, "targetSpace")) p.target_space = r.Enum(k, v, {"world", "parent"});
    else if (!std::strcmp(k, "kinematic")) p.kinematic = Bool(r, k, v) ? 1 : 0;
    else if (!std::strcmp(k, "collisionRadius")) p.collision_radius = r.Num(v, k);
    else if (!std::strcmp(k, "collisionMask")) p.collision_mask = int32_t(uint32_t(int64_t(r.Int(v, k, INT32_MIN, UINT32_MAX))));
    else if (!std::strcmp(k, "limitSwing")) r.Numbers(k, v, p.limit_swing, 2);
    else if (!std::strcmp(k, "limitRest")) r.Numbers(k, v, p.limit_rest, 4);
    else if (!std::strcmp(k, "twistSettlingTime")) p.twist_settling_time = r.Num(v, k);
    else if (!std::strcmp(k, "twistDampingRatio")) p.twist_damping_ratio = r.Num(v, k);
    else if (!std::strcmp(k, "limitTwist")) r.Numbers(k, v, p.limit_twist, 2);
    else if (!std::strcmp(k, "gravity")) r.Numbers(k, v, p.gravity, 3);
    else return false;
    return true;
  });
}

// `collider` record: tree joint, then ColliderOptions (collider.ts writeColliderDef).
inline void ParseCollider(Reader& r, SceneCollider* c, int32_t trees) {
  pdl_ColliderDef* d = &c->def;
  pdl_DefaultColliderDef(d);
  c->tree = r.Int(1, "collider tree", -1, int64_t(trees) - 1);
  d->joint = r.Int(2, "collider joint", -1, INT32_MAX);
  r.KeyValues(3, "collider", "shape, radius, halfLength, position, rotation, group", [&](const char* k, char* v) {
    if (!std::strcmp(k, "shape")) d->shape = r.Enum(k, v, {"sphere", "capsule", "plane", "insideSphere", "insideCapsule"});
    else if (!std::strcmp(k, "radius")) d->radius = r.Num(v, k);
    else if (!std::strcmp(k, "halfLength")) d->half_length = r.Num(v, k);
    else if (!std::strcmp(k, "position")) r.Numbers(k, v, d->position, 3);
    else if (!std::strcmp(k, "rotation")) r.Numbers(k, v, d->rotation, 4);
    else if (!std::strcmp(k, "group")) d->group = r.Int(v, k, INT32_MIN, INT32_MAX);
    else return false;
    return true;
  });
}

// `cloth` record: ClothOptions (cloth.ts writeClothDef). settlingTime and dampingRatio take one
// number (top = bottom) or two (top, bottom).
inline void ParseCloth(Reader& r, pdl_ClothDef* d) {
  pdl_DefaultClothDef(d);
  r.KeyValues(1, "cloth", "columns, rows, perSide, width, height, position, rotation, settlingTime, "
              "dampingRatio, blend, pin, sag, inertia, horizontals", [&](const char* k, char* v) {
    auto pair = [&](double* out) {
      if (std::strchr(v, ',')) r.Numbers(k, v, out, 2);
      else out[0] = out[1] = r.Num(v, k);
    };
    if (!std::strcmp(k, "columns")) d->columns = r.Int(v, k, INT32_MIN, INT32_MAX);
    else if (!std::strcmp(k, "rows")) d->rows = r.Int(v, k, INT32_MIN, INT32_MAX);
    else if (!std::strcmp(k, "perSide")) d->per_side = r.Int(v, k, INT32_MIN, INT32_MAX);
    else if (!std::strcmp(k, "width")) d->width = r.Num(v, k);
    else if (!std::strcmp(k, "height")) d->height = r.Num(v, k);
    else if (!std::strcmp(k, "position")) r.Numbers(k, v, d->position, 3);
    else if (!std::strcmp(k, "rotation")) r.Numbers(k, v, d->rotation, 4);
    else if (!std::strcmp(k, "settlingTime")) pair(d->settling_time);
    else if (!std::strcmp(k, "dampingRatio")) pair(d->damping_ratio);
    else if (!std::strcmp(k, "blend")) d->blend = r.Num(v, k);
    else if (!std::strcmp(k, "sag")) d->sag = r.Num(v, k);
    else if (!std::strcmp(k, "inertia")) d->inertia = r.Num(v, k);
    else if (!std::strcmp(k, "pin")) d->pin = r.Enum(k, v, {"edge", "corners"});
    else if (!std::strcmp(k, "horizontals")) d->rigid_horizontals = r.Enum(k, v, {"pendulum", "rigid"});
    else return false;
    return true;
  });
}

// Reads and parses the file at path; exits with code 2 on any error.
inline Scene LoadScene(const char* path) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) {
    std::fprintf(stderr, "pendula_bench: cannot open scene file '%s'\n", path);
    std::exit(2);
  }
  std::string text;
  char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);

  Reader r(path, std::move(text));
  Scene s;
  const auto& t = r.tok();
  r.Expect("pendula-scene", 2);
  if (std::strcmp(t[1], "1") != 0) r.Fail("unsupported scene format version '%s' (this reader: 1)", t[1]);
  r.Expect("name", 2);
  s.name = t[1];
  for (char ch : s.name) {
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-')) r.Fail("name '%s' is not [a-z0-9-]", t[1]);
  }
  r.Expect("dt", 2);
  s.dt = r.Num(1, "dt");
  r.Expect("frames", 2);
  const int32_t F = s.frames = r.Int(1, "frames", 1, 1 << 24);
  r.Expect("world", 0);
  s.world_line = r.line();
  pdl_DefaultWorldDef(&s.world);
  ParseWorld(r, &s.world, &s.max_delta);

  r.Expect("clips", 2);
  s.clips.resize(r.Int(1, "clips", 0, 1 << 16));
  for (Clip& c : s.clips) {
    r.Expect("clip", 2);
    c.joints = r.Int(1, "clip joints", 1, (1 << 24) / F);
    const size_t nr = size_t(F) * c.joints * 4;
    r.Expect("", nr);
    c.rotations.resize(nr);
    for (size_t i = 0; i < nr; ++i) c.rotations[i] = static_cast<float>(r.Num(i, "clip rotation"));
    r.Expect("", size_t(F) * 7);
    c.root.resize(size_t(F) * 7);
    for (size_t i = 0; i < c.root.size(); ++i) c.root[i] = r.Num(i, "clip root");
  }

  r.Expect("trees", 2);
  s.trees.resize(r.Int(1, "trees", 0, 1 << 20));
  for (SceneTree& tr : s.trees) {
    r.Expect("tree", 7);
    tr.line = r.line();
    tr.joints.resize(r.Int(1, "tree jointCount", 0, 1 << 20));
    for (int c = 0; c < 3; ++c) tr.root_position[c] = r.Num(2 + c, "tree rootPosition");
    tr.clip = r.Int(5, "tree clip", -1, int64_t(s.clips.size()) - 1);
    tr.phase = r.Int(6, "tree phase", 0, INT32_MAX - F);
    if (tr.clip >= 0 && s.clips[tr.clip].joints != int32_t(tr.joints.size())) {
      r.Fail("tree of %zu joints plays clip %d of %d joints", tr.joints.size(), tr.clip, s.clips[tr.clip].joints);
    }
    for (pdl_JointDef& j : tr.joints) {
      r.Expect("j", 0);
      ParseJoint(r, &j);
    }
  }

  r.Expect("events", 2);
  s.events.resize(r.Int(1, "events", 0, INT32_MAX));
  for (Event& e : s.events) {
    r.Expect("e", 8);
    e.frame = r.Int(1, "event frame", 0, F - 1);
    e.tree = r.Int(2, "event tree", 0, int64_t(s.trees.size()) - 1);
    e.joint = r.Int(3, "event joint", 0, int64_t(s.trees[e.tree].joints.size()) - 1);
    for (int c = 0; c < 3; ++c) e.delta[c] = r.Num(4 + c, "event delta");
    e.duration = r.Num(7, "event duration");
  }

  r.Expect("cloths", 2);
  s.cloths.resize(r.Int(1, "cloths", 0, 1 << 16));
  for (SceneCloth& c : s.cloths) {
    r.Expect("cloth", 0);
    c.line = r.line();
    ParseCloth(r, &c.def);
    r.Expect("pokes", 2);
    c.pokes.resize(r.Int(1, "pokes", 0, INT32_MAX));
    for (Poke& p : c.pokes) {
      r.Expect("p", 9);
      p.frame = r.Int(1, "poke frame", 0, F - 1);
      for (int k = 0; k < 3; ++k) p.point[k] = r.Num(2 + k, "poke point");
      for (int k = 0; k < 3; ++k) p.delta[k] = r.Num(5 + k, "poke delta");
      p.radius = r.Num(8, "poke radius");
      // cloth.poke() throws OUT_OF_RANGE for these.
      if (!(p.radius > 0) || !std::isfinite(p.radius)) r.Fail("poke radius must be a finite number > 0 m, got %s", t[8]);
    }
  }
  // Optional (files without colliders, as older revisions write them, have none).
  if (!r.Next()) r.Fail("unexpected end of file: expected 'colliders' or 'end'");
  if (!std::strcmp(t[0], "colliders")) {
    if (t.size() != 2) r.Fail("'colliders' takes 2 tokens, got %zu", t.size());
    s.colliders.resize(r.Int(1, "colliders", 0, 1 << 16));
    for (SceneCollider& c : s.colliders) {
      r.Expect("collider", 0);
      c.line = r.line();
      ParseCollider(r, &c, int32_t(s.trees.size()));
    }
    r.Expect("end", 1);
  } else if (std::strcmp(t[0], "end") != 0 || t.size() != 1) {
    r.Fail("expected 'colliders' or 'end', got '%s'", t[0]);
  }
  if (r.Next()) r.Fail("unexpected '%s' after 'end'", t[0]);
  return s;
}

}  // namespace bench

#endif  // PENDULA_BENCH_SCENE_H
