// The C ABI: every failure returns a status and names the field, joint and value, and leaves the
// world as it was; ids go stale when destroyed; memory returns to its baseline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "testing.h"

namespace {

const pdl_ErrorInfo& err() { return *pdl_LastError(); }

void expect_error(pdl_Status status, pdl_Field field, int joint, double value) {
  EXPECT_EQ(err().status, status);
  EXPECT_EQ(err().field, field);
  EXPECT_EQ(err().joint, joint);
  if (std::isnan(value)) EXPECT_TRUE(std::isnan(err().value));
  else EXPECT_EQ(err().value, value);
}

// Everything a step can change, to compare before and after a failed call.
std::vector<float> snapshot(const pendula::Tree& t) {
  std::vector<float> s;
  for (auto span : {t.output_rotations(), t.tail_positions(), t.joint_positions(), t.errors(), t.rates()})
    s.insert(s.end(), span.data, span.data + span.size);
  return s;
}

TEST(Api, AbiVersionAndSizes) {
  EXPECT_EQ(pdl_AbiVersion(), PDL_ABI_VERSION);
  EXPECT_EQ(pdl_SizeOf(0), int32_t(sizeof(pdl_WorldDef)));
  EXPECT_EQ(pdl_SizeOf(2), int32_t(sizeof(pdl_JointDef)));
  EXPECT_EQ(sizeof(pdl_JointDef), 240u);  // the TypeScript layer writes this layout
  EXPECT_EQ(sizeof(pdl_JointParams), 184u);
  EXPECT_EQ(sizeof(pdl_ColliderDef), 96u);
  EXPECT_EQ(pdl_SizeOf(6), int32_t(sizeof(pdl_ColliderDef)));
  EXPECT_EQ(sizeof(pdl_WorldDef), 48u);
  EXPECT_EQ(sizeof(pdl_ErrorInfo), 40u);
  EXPECT_EQ(sizeof(pdl_ClothDef), 152u);
  EXPECT_EQ(sizeof(pdl_WindDef), 48u);
  EXPECT_EQ(pdl_SizeOf(9), -1);
}

TEST(Api, WorldDefIsValidated) {
  pdl_WorldDef d = pdltest::world_def();
  d.tolerance = NAN;
  EXPECT_EQ(pdl_World_Create(&d), 0u);
  expect_error(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TOLERANCE, -1, NAN);
  d = pdltest::world_def();
  d.max_step = 0;
  EXPECT_EQ(pdl_World_Create(&d), 0u);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_MAX_STEP, -1, 0);
  EXPECT_EQ(err().min, 1e-4);
  EXPECT_EQ(err().max, 1.0);
  d = pdltest::world_def();
  d.integrator = 7;
  EXPECT_EQ(pdl_World_Create(&d), 0u);
  expect_error(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_INTEGRATOR, -1, 7);
  // null def: defaults
  const pdl_WorldId w = pdl_World_Create(nullptr);
  EXPECT_NE(w, 0u);
  pdl_WorldDef got;
  EXPECT_EQ(pdl_World_GetDef(w, &got), PDL_OK);
  EXPECT_EQ(got.tolerance, 0.05);
  EXPECT_EQ(got.max_step, 1.0 / 30);
  EXPECT_EQ(pdl_World_Destroy(w), PDL_OK);
}

TEST(Api, BadTreesAreRejectedAndNameTheJoint) {
  pendula::World world;
  const int32_t heap = pdl_HeapInUse();
  pdl_JointDef j[3];
  for (auto& d : j) d = pdltest::pendulum(0.5, 0.5);
  j[1].parent = 0;
  j[2].parent = 1;

  auto rejected = [&](pdl_Status status, pdl_Field field, int joint, double value) {
    EXPECT_EQ(pdl_World_AddTree(world.id(), j, 3, nullptr, nullptr), 0u);
    expect_error(status, field, joint, value);
    EXPECT_EQ(pdl_World_TreeCount(world.id()), 0);
    EXPECT_EQ(pdl_HeapInUse(), heap);
    for (auto& d : j) d = pdltest::pendulum(0.5, 0.5);
    j[1].parent = 0;
    j[2].parent = 1;
  };
  j[2].parent = 2;  // itself: a cycle
  rejected(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, 2, 2);
  j[1].parent = 2;  // after its child
  rejected(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, 1, 2);
  j[2].parent = 9;  // unknown
  rejected(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, 2, 9);
  j[0].parent = -2;
  rejected(PDL_ERR_INVALID_STRUCTURE, PDL_FIELD_PARENT, 0, -2);
  j[1].tail[1] = 0;  // zero length
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TAIL, 1, 0);
  j[2].offset[1] = NAN;
  rejected(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_OFFSET, 2, NAN);
  j[0].offset[2] = 2e6;
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_OFFSET, 0, 2e6);
  j[1].params.settling_time = -1;
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_SETTLING_TIME, 1, -1);
  j[0].params.damping_ratio = 0;
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_DAMPING_RATIO, 0, 0);
  j[2].params.inertia = 1.5;
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_INERTIA, 2, 1.5);
  j[2].params.max_angle = 3.2;
  rejected(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_MAX_ANGLE, 2, 3.2);
  j[0].params.target_space = 3;
  rejected(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_TARGET_SPACE, 0, 3);
  EXPECT_EQ(pdl_World_AddTree(world.id(), j, 0, nullptr, nullptr), 0u);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_JOINTS, -1, 0);
  const double zero_rot[4] = {0, 0, 0, 0};
  EXPECT_EQ(pdl_World_AddTree(world.id(), j, 3, nullptr, zero_rot), 0u);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ROOT_ROTATION, -1, 0);
  // And the valid one goes in.
  EXPECT_NE(pdl_World_AddTree(world.id(), j, 3, nullptr, nullptr), 0u);
  EXPECT_EQ(pdl_World_TreeCount(world.id()), 1);
}

TEST(Api, FailedCallsLeaveTheWorldIntact) {
  pendula::World world, twin;
  const pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  pendula::Tree tree = world.add_tree(&j, 1), twin_tree = twin.add_tree(&j, 1);
  tree.perturb(0, 0.1, 0, 0);
  twin_tree.perturb(0, 0.1, 0, 0);
  world.step(1.0 / 60);
  twin.step(1.0 / 60);
  const auto before = snapshot(tree);

  for (double dt : {0.0, -1.0, 1.5, double(NAN), double(INFINITY)}) {
    EXPECT_NE(world.step(dt), PDL_OK) << dt;
    EXPECT_EQ(err().field, PDL_FIELD_DT);
  }
  EXPECT_EQ(err().status, PDL_ERR_INVALID_ARGUMENT);  // inf is not a number of seconds
  EXPECT_EQ(tree.perturb(1, 1, 0, 0), PDL_ERR_UNKNOWN_JOINT);
  expect_error(PDL_ERR_UNKNOWN_JOINT, PDL_FIELD_JOINT, 1, 1);
  EXPECT_EQ(tree.perturb(-1, 1, 0, 0), PDL_ERR_UNKNOWN_JOINT);
  EXPECT_EQ(tree.perturb(0, 0, NAN, 0), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().component, 1);
  EXPECT_EQ(tree.perturb(0, 0, 0, -3e6), PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(err().component, 2);
  pdl_JointParams bad = tree.params(0);
  bad.damping_ratio = NAN;
  EXPECT_EQ(tree.set_params(0, bad), PDL_ERR_INVALID_ARGUMENT);
  expect_error(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_DAMPING_RATIO, 0, NAN);
  EXPECT_EQ(tree.params(0).damping_ratio, 0.3);
  const double pos[3] = {0, 0, 0}, bad_rot[4] = {0, 0, 0, 2};
  EXPECT_EQ(tree.set_root_transform(pos, bad_rot), PDL_ERR_OUT_OF_RANGE);

  EXPECT_EQ(snapshot(tree), before);
  // And the next step is the one the twin, which saw no bad call, takes.
  world.step(1.0 / 60);
  twin.step(1.0 / 60);
  EXPECT_EQ(snapshot(tree), snapshot(twin_tree));
}

// A rope of n 0.2 m pendulums (Ts 0.5 s, zeta 0.3) hanging from joint 0 with inertia: the root's
// motion (or its anchor's) drags it. joint 0's anchor is at the root (offset 0).
std::vector<pdl_JointDef> dragged_rope(int n, double inertia) {
  std::vector<pdl_JointDef> rope(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    rope[size_t(k)] = pdltest::pendulum(0.5, 0.3, 0.2);
    rope[size_t(k)].parent = k - 1;
    if (k > 0) rope[size_t(k)].offset[1] = -0.2;
    rope[size_t(k)].tail[1] = -0.2;
    rope[size_t(k)].params.inertia = inertia;
  }
  return rope;
}

// An animated offset (a hips' bob below the root): the anchor it moves moves as one moved by the
// root, felt through inertia the same way, with substeps too; bad values are the defined offset.
TEST(Api, AnimatedOffsets) {
  for (const double max_step : {1.0 / 30, 1.0 / 240}) {
    pdl_WorldDef wd;
    pdl_DefaultWorldDef(&wd);
    wd.max_step = max_step;
    pendula::World w(wd);
    // A kinematic root joint, and the rope hanging from joint 1, whose offset is animated.
    std::vector<pdl_JointDef> rope = dragged_rope(4, 0.8);
    rope[0].params.kinematic = 1;
    rope[1].offset[1] = 0.0;
    pendula::Tree by_offset = w.add_tree(rope.data(), 4), by_root = w.add_tree(rope.data(), 4);
    ASSERT_EQ(by_offset.local_offsets().size, 12);
    EXPECT_EQ(by_offset.local_offsets().data[7], -0.2f);  // the defined offsets at creation
    float most = 0.f, swing = 0.f;
    for (int f = 1; f <= 60; ++f) {
      const double t = f / 30.0, pos[3] = {0.06 * std::sin(8.2 * t), 0.02 * std::sin(16.3 * t), 0}, rot[4] = {0, 0, 0, 1};
      for (int c = 0; c < 3; ++c) by_offset.local_offsets().data[3 + c] = float(pos[c]);
      ASSERT_EQ(by_root.set_root_transform(pos, rot), PDL_OK);
      w.step(1.0 / 30);
      for (int i = 0; i < 8; ++i) {
        most = std::max(most, std::fabs(by_offset.errors().data[i] - by_root.errors().data[i]));
        swing = std::max(swing, std::fabs(by_offset.errors().data[i]));
      }
    }
    EXPECT_GT(swing, 0.05f) << max_step;   // the bob is felt
    EXPECT_LT(most, 1e-5f) << max_step;    // as the root's motion is
    // Not finite, or beyond 1e6 m: the defined offset.
    by_offset.local_offsets().data[4] = NAN;
    by_offset.local_offsets().data[7] = 3e6f;
    w.step(1.0 / 30);
    EXPECT_EQ(by_offset.local_offsets().data[4], 0.f);
    EXPECT_EQ(by_offset.local_offsets().data[7], -0.2f);
    for (int i = 0; i < 12; ++i) EXPECT_TRUE(std::isfinite(by_offset.joint_positions().data[i]));
  }
}

// pdl_World_SetRootTransforms: one call sets what pdl_Tree_SetRootTransform sets tree by tree (the
// same steps, bit for bit), and a bad entry, a tree of another world or a bad count sets none.
TEST(Api, RootTransformsInOneCall) {
  pendula::World each, batch, other;
  const std::vector<pdl_JointDef> joints = dragged_rope(3, 0.7);
  const pdl_JointDef* rope = joints.data();
  std::vector<pendula::Tree> a, b;
  for (int t = 0; t < 4; ++t) { a.push_back(each.add_tree(rope, 3)); b.push_back(batch.add_tree(rope, 3)); }
  pendula::Tree stranger = other.add_tree(rope, 3);
  std::vector<pdl_TreeId> ids;
  for (const pendula::Tree& t : b) ids.push_back(t.id());
  std::vector<double> x(7 * 4);
  for (int f = 0; f < 60; ++f) {
    for (int t = 0; t < 4; ++t) {
      const double ang = 0.4 * std::sin(0.2 * f + t), pos[3] = {0.3 * std::sin(0.3 * f + t), 0.1 * t, 0}, rot[4] = {0, std::sin(ang / 2), 0, std::cos(ang / 2)};
      ASSERT_EQ(a[t].set_root_transform(pos, rot), PDL_OK);
      std::memcpy(&x[7 * t], pos, sizeof pos);
      std::memcpy(&x[7 * t + 3], rot, sizeof rot);
    }
    ASSERT_EQ(pdl_World_SetRootTransforms(batch.id(), ids.data(), 4, x.data()), PDL_OK);
    each.step(1.0 / 60);
    batch.step(1.0 / 60);
    for (int t = 0; t < 4; ++t) ASSERT_EQ(snapshot(a[t]), snapshot(b[t])) << "frame " << f << ", tree " << t;
  }
  EXPECT_GT(std::fabs(b[3].errors().data[4]), 1e-3f);  // the roots' motion made the ropes swing

  // All or nothing: entry 2's rotation is not a unit quaternion; entries 0 and 1 are not set
  // either (the next step is the one `each`, which saw no such call, takes with the same roots).
  std::vector<double> moved = x;
  for (int t = 0; t < 4; ++t) moved[7 * t] += 1.0;
  const double saved[4] = {moved[7 * 2 + 3], moved[7 * 2 + 4], moved[7 * 2 + 5], moved[7 * 2 + 6]};
  moved[7 * 2 + 3] = moved[7 * 2 + 4] = moved[7 * 2 + 5] = 0.0;
  moved[7 * 2 + 6] = 2.0;
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), ids.data(), 4, moved.data()), PDL_ERR_OUT_OF_RANGE);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ROOT_ROTATION, 2, 2.0);
  std::memcpy(&moved[7 * 2 + 3], saved, sizeof saved);
  moved[7 * 3 + 1] = NAN;
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), ids.data(), 4, moved.data()), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().field, PDL_FIELD_ROOT_POSITION);
  EXPECT_EQ(err().joint, 3);
  EXPECT_EQ(err().component, 1);
  // A tree of another world, a destroyed one, a bad count, no arrays.
  std::vector<pdl_TreeId> mixed = ids;
  mixed[1] = stranger.id();
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), mixed.data(), 4, x.data()), PDL_ERR_INVALID_HANDLE);
  expect_error(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, 1, double(stranger.id()));
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), ids.data(), -1, x.data()), PDL_ERR_OUT_OF_RANGE);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, -1, -1);
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), nullptr, 4, x.data()), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_World_SetRootTransforms(batch.id(), ids.data(), 0, nullptr), PDL_OK);
  EXPECT_EQ(pdl_World_SetRootTransforms(0, ids.data(), 4, x.data()), PDL_ERR_INVALID_HANDLE);
  each.step(1.0 / 60);
  batch.step(1.0 / 60);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(snapshot(a[t]), snapshot(b[t])) << "after the refused calls, tree " << t;
}

// pdl_World_SetInputs / GetOutputs (a pool worker's copies): a frame's animation, offsets and root
// transforms of many trees from one block, at offsets that may leave gaps, and their outputs into
// one block; the same steps as the views and setRootTransforms give, bit for bit; all or nothing.
TEST(Api, InputsAndOutputsInOneCall) {
  pendula::World each, batch, other;
  const std::vector<pdl_JointDef> joints = dragged_rope(3, 0.7);
  std::vector<pendula::Tree> a, b;
  for (int t = 0; t < 3; ++t) { a.push_back(each.add_tree(joints.data(), 3)); b.push_back(batch.add_tree(joints.data(), 3)); }
  pendula::Tree stranger = other.add_tree(joints.data(), 3);
  std::vector<pdl_TreeId> ids;
  for (const pendula::Tree& t : b) ids.push_back(t.id());
  // Tree k's inputs at 30 k + 5 floats (gaps between), its root at 9 k + 2 doubles.
  std::vector<int32_t> at = {5, 2, 35, 11, 65, 20}, out_at = {3, 40, 80};
  std::vector<float> in(100, -7.f), outs(120, -7.f);
  std::vector<double> roots(30, -7.0);
  for (int f = 0; f < 60; ++f) {
    for (int t = 0; t < 3; ++t) {
      const double ang = 0.4 * std::sin(0.2 * f + t), pos[3] = {0.3 * std::sin(0.3 * f + t), 0.1 * t, 0}, rot[4] = {0, std::sin(ang / 2), 0, std::cos(ang / 2)};
      ASSERT_EQ(a[t].set_root_transform(pos, rot), PDL_OK);
      std::memcpy(&roots[size_t(at[2 * t + 1])], pos, sizeof pos);
      std::memcpy(&roots[size_t(at[2 * t + 1]) + 3], rot, sizeof rot);
      const float q[4] = {0.f, 0.f, float(std::sin(0.1 * std::sin(0.25 * f))), float(std::cos(0.1 * std::sin(0.25 * f)))};
      float* local = pdl_Tree_GetView(a[t].id(), PDL_VIEW_LOCAL_ROTATIONS);
      float* offsets = pdl_Tree_GetView(a[t].id(), PDL_VIEW_LOCAL_OFFSETS);
      std::memcpy(local + 4, q, sizeof q);
      offsets[4] = joints[1].offset[1] + 0.01f * float(std::sin(0.5 * f));  // joint 1's anchor bobbing
      std::memcpy(&in[size_t(at[2 * t])], local, sizeof(float) * 12);
      std::memcpy(&in[size_t(at[2 * t]) + 12], offsets, sizeof(float) * 9);
    }
    if (f % 2) {
      ASSERT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, at.data(), in.data(), roots.data()), PDL_OK);
    } else {  // (in two calls: the animation, then the roots)
      ASSERT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, at.data(), in.data(), nullptr), PDL_OK);
      ASSERT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, at.data(), nullptr, roots.data()), PDL_OK);
    }
    each.step(1.0 / 60);
    batch.step(1.0 / 60);
    ASSERT_EQ(pdl_World_GetOutputs(batch.id(), ids.data(), 3, out_at.data(), outs.data()), PDL_OK);
    for (int t = 0; t < 3; ++t) {
      ASSERT_EQ(snapshot(a[t]), snapshot(b[t])) << "frame " << f << ", tree " << t;
      const float* o = &outs[size_t(out_at[t])];
      EXPECT_EQ(std::vector<float>(o, o + 12), std::vector<float>(b[t].output_rotations().data, b[t].output_rotations().data + 12));
      EXPECT_EQ(std::vector<float>(o + 12, o + 21), std::vector<float>(b[t].tail_positions().data, b[t].tail_positions().data + 9));
      EXPECT_EQ(std::vector<float>(o + 21, o + 30), std::vector<float>(b[t].joint_positions().data, b[t].joint_positions().data + 9));
    }
  }
  EXPECT_EQ(outs[0], -7.f);  // the gaps are left as they were
  EXPECT_EQ(outs[39], -7.f);
  EXPECT_GT(std::fabs(b[2].errors().data[2]), 1e-3f);  // the roots' motion made the ropes swing

  // All or nothing: entry 1's root rotation is not a unit quaternion: no tree's inputs are set.
  std::vector<float> other_in = in;
  for (float& v : other_in) v += 0.5f;
  std::vector<double> bad = roots;
  bad[size_t(at[3]) + 3] = bad[size_t(at[3]) + 4] = bad[size_t(at[3]) + 5] = 0.0;
  bad[size_t(at[3]) + 6] = 2.0;
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, at.data(), other_in.data(), bad.data()), PDL_ERR_OUT_OF_RANGE);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ROOT_ROTATION, 1, 2.0);
  std::vector<pdl_TreeId> mixed = ids;
  mixed[2] = stranger.id();
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), mixed.data(), 3, at.data(), other_in.data(), roots.data()), PDL_ERR_INVALID_HANDLE);
  expect_error(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, 2, double(stranger.id()));
  std::vector<int32_t> negative = at;
  negative[2] = -1;
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, negative.data(), other_in.data(), roots.data()), PDL_ERR_OUT_OF_RANGE);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_TREES, 1, -1.0);
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), -1, at.data(), in.data(), roots.data()), PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, nullptr, in.data(), roots.data()), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_World_GetOutputs(batch.id(), mixed.data(), 3, out_at.data(), outs.data()), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_World_GetOutputs(0, ids.data(), 3, out_at.data(), outs.data()), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 3, at.data(), nullptr, nullptr), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(pdl_World_SetInputs(batch.id(), ids.data(), 0, nullptr, nullptr, nullptr), PDL_OK);
  each.step(1.0 / 60);
  batch.step(1.0 / 60);
  for (int t = 0; t < 3; ++t) EXPECT_EQ(snapshot(a[t]), snapshot(b[t])) << "after the refused calls, tree " << t;
}

TEST(Api, StaleHandles) {
  pendula::World world;
  const pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  const pdl_TreeId t = pdl_World_AddTree(world.id(), &j, 1, nullptr, nullptr);
  ASSERT_NE(t, 0u);
  EXPECT_EQ(pdl_Tree_Destroy(t), PDL_OK);
  EXPECT_EQ(pdl_Tree_Destroy(t), PDL_ERR_INVALID_HANDLE);
  expect_error(PDL_ERR_INVALID_HANDLE, PDL_FIELD_TREE, -1, double(t));
  const double d[3] = {1, 0, 0};
  EXPECT_EQ(pdl_Tree_Perturb(t, 0, d, 0.0), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_Tree_GetView(t, PDL_VIEW_ERRORS), nullptr);
  EXPECT_EQ(pdl_Tree_JointCount(t), -1);
  // The slot is reused with a new generation: the old id stays dead.
  const pdl_TreeId t2 = pdl_World_AddTree(world.id(), &j, 1, nullptr, nullptr);
  EXPECT_NE(t2, t);
  EXPECT_EQ(t2 & 0xffff, t & 0xffff);
  EXPECT_EQ(pdl_Tree_JointCount(t), -1);
  EXPECT_EQ(pdl_Tree_JointCount(t2), 1);
  // A destroyed world takes its trees with it.
  const pdl_WorldId w = pdl_World_Create(nullptr);
  const pdl_TreeId t3 = pdl_World_AddTree(w, &j, 1, nullptr, nullptr);
  EXPECT_EQ(pdl_World_Destroy(w), PDL_OK);
  EXPECT_EQ(pdl_Tree_JointCount(t3), -1);
  EXPECT_EQ(pdl_World_Step(w, 0.1), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_World_Destroy(w), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_World_Step(0, 0.1), PDL_ERR_INVALID_HANDLE);
  EXPECT_EQ(pdl_Tree_GetView(t2, 99), nullptr);
  expect_error(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_VIEW, -1, 99);
}

TEST(Api, HeapReturnsToBaseline) {
  const int32_t base = pdl_HeapInUse();
  const pdl_JointDef j = pdltest::pendulum(0.5, 0.3);
  for (int round = 0; round < 3; ++round) {
    const pdl_WorldId w = pdl_World_Create(nullptr);
    std::vector<pdl_TreeId> trees;
    for (int k = 0; k < 1000; ++k) trees.push_back(pdl_World_AddTree(w, &j, 1, nullptr, nullptr));
    EXPECT_GT(pdl_HeapInUse(), base);
    for (int k = 0; k < 1000; k += 2) EXPECT_EQ(pdl_Tree_Destroy(trees[k]), PDL_OK);
    EXPECT_EQ(pdl_World_TreeCount(w), 500);
    EXPECT_EQ(pdl_World_Step(w, 1.0 / 60), PDL_OK);
    EXPECT_EQ(pdl_World_Destroy(w), PDL_OK);
  }
  // The slot tables themselves stay allocated (they are reused): measure after they exist.
  const int32_t warm = pdl_HeapInUse();
  const pdl_WorldId w = pdl_World_Create(nullptr);
  for (int k = 0; k < 1000; ++k) pdl_World_AddTree(w, &j, 1, nullptr, nullptr);
  pdl_World_Destroy(w);
  EXPECT_EQ(pdl_HeapInUse(), warm);
}

TEST(Api, Gains) {
  double out[4];
  ASSERT_EQ(pdl_Gains(0.5, 0.5, PDL_SETTLING_PAPER, 0.05, out), PDL_OK);
  const double w0 = -std::log(0.05) / (0.5 * 0.5);
  EXPECT_DOUBLE_EQ(out[0], w0);
  EXPECT_DOUBLE_EQ(out[1], w0 * w0);
  EXPECT_DOUBLE_EQ(out[2], 2 * 0.5 * w0);
  ASSERT_EQ(pdl_Gains(0.5, 1.0, PDL_SETTLING_EXACT, 0.05, out), PDL_OK);
  EXPECT_NEAR(out[3], 4.74386, 1e-5);
  EXPECT_NEAR(out[0], 4.74386 / 0.5, 1e-4);
  EXPECT_EQ(pdl_Gains(0.0, 1.0, PDL_SETTLING_EXACT, 0.05, out), PDL_ERR_OUT_OF_RANGE);
  expect_error(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_SETTLING_TIME, -1, 0);
  EXPECT_EQ(pdl_Gains(0.5, 1.0, 2, 0.05, out), PDL_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(err().field, PDL_FIELD_SETTLING);
  EXPECT_EQ(pdl_Gains(0.5, 1.0, 0, 0.9, out), PDL_ERR_OUT_OF_RANGE);
  EXPECT_EQ(err().field, PDL_FIELD_TOLERANCE);
}

}  // namespace
