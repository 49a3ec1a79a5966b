// world.h: a thin C++17 layer over pendula.h for native users and the tests: RAII ownership of
// worlds and trees, spans over the per-tree arrays. It adds no behaviour of its own.
#ifndef PENDULA_WORLD_H
#define PENDULA_WORLD_H

#include <stdint.h>

#include "pendula/pendula.h"

namespace pendula {

// A view of n floats owned by the core.
struct FloatSpan {
  float* data = nullptr;
  int32_t size = 0;
  float& operator[](int32_t i) const { return data[i]; }
};

class Tree {
 public:
  Tree() = default;
  explicit Tree(pdl_TreeId id) : id_(id) {}
  Tree(Tree&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  Tree& operator=(Tree&& o) noexcept { reset(); id_ = o.id_; o.id_ = 0; return *this; }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  ~Tree() { reset(); }

  pdl_TreeId id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  int32_t joint_count() const { return pdl_Tree_JointCount(id_); }

  FloatSpan view(pdl_View v, int32_t per_joint) const {
    return FloatSpan{pdl_Tree_GetView(id_, v), per_joint * joint_count()};
  }
  FloatSpan local_rotations() const { return view(PDL_VIEW_LOCAL_ROTATIONS, 4); }
  FloatSpan local_offsets() const { return view(PDL_VIEW_LOCAL_OFFSETS, 3); }
  FloatSpan output_rotations() const { return view(PDL_VIEW_OUTPUT_ROTATIONS, 4); }
  FloatSpan tail_positions() const { return view(PDL_VIEW_TAIL_POSITIONS, 3); }
  FloatSpan joint_positions() const { return view(PDL_VIEW_JOINT_POSITIONS, 3); }
  FloatSpan errors() const { return view(PDL_VIEW_ERRORS, 2); }
  FloatSpan rates() const { return view(PDL_VIEW_RATES, 2); }

  pdl_Status perturb(int32_t joint, double dx, double dy, double dz, double duration = 0.0) const {
    const double d[3] = {dx, dy, dz};
    return pdl_Tree_Perturb(id_, joint, d, duration);
  }
  pdl_Status teleport(const double position[3], const double rotation[4]) const {
    return pdl_Tree_Teleport(id_, position, rotation);
  }
  pdl_Status reset() const { return pdl_Tree_Reset(id_); }
  double settle_time(int32_t joint = -1) const { return pdl_Tree_SettleTime(id_, joint); }
  bool sleeping() const { return pdl_Tree_IsSleeping(id_) == 1; }
  pdl_Status set_root_transform(const double position[3], const double rotation[4]) const {
    return pdl_Tree_SetRootTransform(id_, position, rotation);
  }
  pdl_Status set_params(int32_t joint, const pdl_JointParams& p) const {
    return pdl_Tree_SetJointParams(id_, joint, &p);
  }
  pdl_JointParams params(int32_t joint) const {
    pdl_JointParams p;
    pdl_DefaultJointParams(&p);
    pdl_Tree_GetJointParams(id_, joint, &p);
    return p;
  }
  void reset() {
    if (id_) pdl_Tree_Destroy(id_);
    id_ = 0;
  }

 private:
  pdl_TreeId id_ = 0;
};

class World {
 public:
  World() : World(default_def()) {}
  explicit World(const pdl_WorldDef& def) : id_(pdl_World_Create(&def)) {}
  World(World&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World() { if (id_) pdl_World_Destroy(id_); }

  static pdl_WorldDef default_def() {
    pdl_WorldDef d;
    pdl_DefaultWorldDef(&d);
    return d;
  }
  pdl_WorldId id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

  // The trees are owned by the world too: destroying the world destroys them, after which a
  // Tree object's destructor finds a stale id and does nothing.
  Tree add_tree(const pdl_JointDef* joints, int32_t count, const double* root_position = nullptr,
                const double* root_rotation = nullptr) const {
    return Tree(pdl_World_AddTree(id_, joints, count, root_position, root_rotation));
  }
  pdl_Status step(double dt) const { return pdl_World_Step(id_, dt); }
  // Joints integrated by the last step (summed over substeps), trees awake, asleep, substeps.
  void stats(int32_t out[4]) const { pdl_World_GetStats(id_, out); }

 private:
  pdl_WorldId id_ = 0;
};

}  // namespace pendula

#endif  // PENDULA_WORLD_H
