// fuzz_api.cc: libFuzzer target over the whole C ABI. The input is a program: each byte picks an
// operation (create, destroy, add tree or cloth, perturb, set params, root transforms, wind,
// step, snapshot, restore (also damaged)...) whose arguments come from the following bytes,
// valid or not (NaN, infinities, huge and stale ids included). Every call must return a status
// instead of crashing (ASan and UBSan watch memory and undefined behaviour), and after every step
// and every restore every live tree's outputs must be finite and its errors within maxAngle:
// otherwise the target traps.
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <vector>

#include "core.h"  // (pdl::snapshot_checksum)
#include "pendula/pendula.h"

namespace {

struct Input {
  const uint8_t* data;
  size_t size, at = 0;
  uint8_t byte() { return at < size ? data[at++] : 0; }
  int32_t small(int32_t n) { return n > 0 ? int32_t(byte() % uint32_t(n)) : 0; }
  // Mostly interesting values, sometimes raw bits.
  double number() {
    // (with the edges of the parameter ranges and the stiff Verlet cases of issue 16: zeta 300 or
    // 1000 with settling times of 5-20 ms, maxStep 0.8)
    static const double table[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-7, 1e-3, 0.05, 0.3, 3.2, 1e3, 1e6, 2e6,
                                   1e300, NAN, INFINITY, -INFINITY, 1.0 / 60, 0.7, 2.0, 300.0, 0.005, 0.02, 0.8};
    const uint8_t k = byte();
    if (k < 200) return table[k % (sizeof(table) / sizeof(table[0]))] * (k & 0x40 ? -1.0 : 1.0);
    uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits = (bits << 8) | byte();
    float f;
    memcpy(&f, &bits, 4);
    return double(f);
  }
};

constexpr int kWorlds = 3, kTrees = 12, kCloths = 3, kColliders = 4;
unsigned char snap[1 << 20];  // the program's last snapshot
int32_t snap_bytes = 0;
pdl_WorldId worlds[kWorlds];
pdl_TreeId trees[kTrees];
pdl_ClothId cloths[kCloths];
pdl_ColliderId colliders[kColliders];
pdl_TreeId cloth_trees[kCloths][8];  // each cloth's chains (columns < 8 here)

// Recomputes a snapshot's checksum, so that a mutated buffer reaches the checks of its values.
void reseal(unsigned char* b, int32_t n) {
  if (n < 24) return;  // no checksum to write
  const uint64_t h = pdl::snapshot_checksum(b, size_t(n));
  memcpy(b + 16, &h, 8);
}

void check_tree(pdl_TreeId t) {
  const int32_t n = pdl_Tree_JointCount(t);
  if (n < 0) return;  // destroyed (by its world, say): fine
  if (pdl_Tree_UpdateTargets(t) != PDL_OK) __builtin_trap();  // (on demand)
  const float* views[] = {pdl_Tree_GetView(t, PDL_VIEW_OUTPUT_ROTATIONS), pdl_Tree_GetView(t, PDL_VIEW_TAIL_POSITIONS),
                          pdl_Tree_GetView(t, PDL_VIEW_JOINT_POSITIONS), pdl_Tree_GetView(t, PDL_VIEW_ERRORS),
                          pdl_Tree_GetView(t, PDL_VIEW_RATES), pdl_Tree_GetView(t, PDL_VIEW_TARGET_POSITIONS),
                          pdl_Tree_GetView(t, PDL_VIEW_TWISTS), pdl_Tree_GetView(t, PDL_VIEW_CONTACTS)};
  const int per[] = {4, 3, 3, 2, 2, 3, 2, 3};
  for (int v = 0; v < 8; ++v) {
    if (!views[v]) __builtin_trap();
    for (int32_t i = 0; i < per[v] * n; ++i)
      if (!isfinite(views[v][i])) __builtin_trap();
  }
  for (int32_t j = 0; j < n; ++j) {
    pdl_JointParams p;
    if (pdl_Tree_GetJointParams(t, j, &p) != PDL_OK) __builtin_trap();
    const float a = views[3][2 * j], b = views[3][2 * j + 1];
    if (sqrt(double(a) * a + double(b) * b) > p.max_angle + 1e-4) __builtin_trap();
  }
}

void run(Input& in) {
  for (auto& w : worlds) w = 0;
  for (auto& t : trees) t = 0;
  for (auto& c : cloths) c = 0;
  for (auto& c : colliders) c = 0;
  memset(cloth_trees, 0, sizeof cloth_trees);
  snap_bytes = 0;
  double v[8];
  pdl_JointDef joints[24];
  while (in.at < in.size) {
    switch (in.small(18)) {
      case 0: {  // create a world
        pdl_WorldDef d;
        pdl_DefaultWorldDef(&d);
        if (in.byte() & 1) d.tolerance = in.number();
        if (in.byte() & 1) d.max_step = in.number();
        if (in.byte() & 1) d.integrator = in.small(3);
        if (in.byte() & 1) d.iterations = in.small(18);
        d.aggregate = in.small(5);
        d.sleep = in.small(2);
        if (in.byte() & 1) d.coupling = in.small(3);  // 2: refused
        if (in.byte() & 1) d.max_substeps = in.small(80);  // 0: refused
        if (in.byte() & 1) d.whole_substeps = in.small(3);  // 2: refused
        pdl_WorldId& slot = worlds[in.small(kWorlds)];
        pdl_World_Destroy(slot);  // the program keeps 3 worlds: the one it replaces goes
        slot = pdl_World_Create(&d);
        break;
      }
      case 1: pdl_World_Destroy(worlds[in.small(kWorlds)]); break;
      case 2: {  // add a tree
        const int32_t n = 1 + in.small(24);
        for (int32_t j = 0; j < n; ++j) {
          pdl_DefaultJointDef(&joints[j]);
          joints[j].parent = in.byte() < 240 ? j - 1 - in.small(j + 1) : in.small(40) - 2;
          for (int c = 0; c < 3; ++c) joints[j].offset[c] = in.byte() & 1 ? in.number() * 0.1 : 0.0;
          for (int c = 0; c < 3; ++c) joints[j].tail[c] = in.byte() & 1 ? in.number() * 0.2 : (c == 1 ? -0.3 : 0.0);
          if (in.byte() & 1) joints[j].params.settling_time = in.number();
          if (in.byte() & 1) joints[j].params.damping_ratio = in.number();
          if (in.byte() & 1) joints[j].params.inertia = in.number();
          if (in.byte() & 1) joints[j].params.max_angle = in.number();
          joints[j].params.target_space = in.small(2);
          joints[j].params.kinematic = in.small(2);
        }
        for (int c = 0; c < 7; ++c) v[c] = in.number();
        trees[in.small(kTrees)] = pdl_World_AddTree(worlds[in.small(kWorlds)], joints, n, in.byte() & 1 ? v : nullptr,
                                                    in.byte() & 1 ? v + 3 : nullptr);
        break;
      }
      case 3: pdl_Tree_Destroy(trees[in.small(kTrees)]); break;
      case 4: {
        for (int c = 0; c < 3; ++c) v[c] = in.number();
        const pdl_TreeId pt = trees[in.small(kTrees)];
        const int32_t pj = in.small(30) - 2;
        const double pd = in.byte() & 1 ? in.number() : 0.0;
        pdl_Tree_Perturb(pt, pj, v, pd);
        if (in.byte() & 1) pdl_Tree_PerturbTwist(pt, pj, in.number(), pd);
        break;
      }
      case 5: {
        const pdl_TreeId t = trees[in.small(kTrees)];
        const int32_t j = in.small(26) - 1;
        pdl_JointParams p;
        pdl_DefaultJointParams(&p);
        pdl_Tree_GetJointParams(t, j, &p);
        switch (in.small(10)) {
          case 9: p.gravity[in.small(3)] = in.number(); break;
          case 5: p.limit_swing[in.small(2)] = in.number(); break;
          case 6: for (double& q : p.limit_rest) q = in.number(); break;
          case 7: p.limit_twist[in.small(2)] = in.number(); break;
          case 8: p.twist_settling_time = in.number(); break;
          case 0: p.settling_time = in.number(); break;
          case 1: p.damping_ratio = in.number(); break;
          case 2: p.target_space = in.small(3); break;
          case 3: p.kinematic = in.small(3); break;
          default: p.max_angle = in.number(); break;
        }
        pdl_Tree_SetJointParams(t, j, &p);
        break;
      }
      case 6:
      case 7: {
        for (int c = 0; c < 7; ++c) v[c] = in.number();
        if (in.byte() & 1) { v[3] = v[4] = v[5] = 0.0; v[6] = 1.0; }
        // Move the root, teleport it, end every reaction, move the inertial frame, or move the
        // roots of several trees (of any world) at once.
        const uint8_t how = in.byte() % 5;
        if (how == 0) pdl_Tree_SetRootTransform(trees[in.small(kTrees)], v, v + 3);
        else if (how == 1) pdl_Tree_Teleport(trees[in.small(kTrees)], v, v + 3);
        else if (how == 2) pdl_Tree_Reset(trees[in.small(kTrees)]);
        else if (how == 3) pdl_Tree_SetInertialFrame(trees[in.small(kTrees)], v, v + 3, in.byte() & 1);
        else {
          const int32_t count = int32_t(in.small(kTrees + 1));
          pdl_TreeId ids[kTrees];
          double many[7 * kTrees];
          for (int32_t k = 0; k < count; ++k) {
            ids[k] = trees[in.small(kTrees)];
            for (int c = 0; c < 7; ++c) many[7 * k + c] = (in.byte() & 3) ? v[c] : in.number();
          }
          pdl_World_SetRootTransforms(worlds[in.small(kWorlds)], ids, count, many);
        }
        break;
      }
      case 8: {  // write animated rotations, anything at all (the core must cope)
        const pdl_TreeId t = trees[in.small(kTrees)];
        float* q = pdl_Tree_GetView(t, PDL_VIEW_LOCAL_ROTATIONS);
        const int32_t n = pdl_Tree_JointCount(t);
        if (q && n > 0) for (int k = 0; k < 4; ++k) q[4 * in.small(n) + k] = float(in.number());
        // and, on odd bytes, animated offsets: anything too
        float* o = pdl_Tree_GetView(t, PDL_VIEW_LOCAL_OFFSETS);
        if (o && n > 0 && (in.byte() & 1)) for (int k = 0; k < 3; ++k) o[3 * in.small(n) + k] = float(in.number());
        // and, on some bytes, the inputs (and roots) of several trees (of any world) from one block,
        // or their outputs into one: anything in the block, the offsets in bounds (the caller's part)
        if ((in.byte() & 3) == 0) {
          const int32_t count = int32_t(in.small(kTrees + 1));
          pdl_TreeId ids[kTrees];
          int32_t at[2 * kTrees], out_at[kTrees];
          size_t floats = 0, outs = 0;
          for (int32_t k = 0; k < count; ++k) {
            ids[k] = trees[in.small(kTrees)];
            const int32_t jn = pdl_Tree_JointCount(ids[k]);
            at[2 * k] = int32_t(floats);
            at[2 * k + 1] = 7 * k;
            out_at[k] = int32_t(outs);
            floats += 7 * size_t(jn > 0 ? jn : 0) + in.small(3);
            outs += 10 * size_t(jn > 0 ? jn : 0);
          }
          std::vector<float> block(floats + 1, 0.f);  // zero (a zero rotation is the identity), and a few entries anything
          for (int e = in.small(8); e > 0; --e) block[in.small(int(block.size()))] = float(in.number());
          std::vector<double> roots(7 * size_t(count) + 1);
          for (int32_t k = 0; k < count; ++k)
            for (int c = 0; c < 7; ++c) roots[7 * size_t(k) + c] = (in.byte() & 3) ? (c == 6 ? 1.0 : 0.0) : in.number();
          const pdl_WorldId w = worlds[in.small(kWorlds)];
          const uint8_t what = in.byte() % 4;
          if (what == 3) {
            std::vector<float> out(outs + 1);
            pdl_World_GetOutputs(w, ids, count, out_at, out.data());
          } else {
            pdl_World_SetInputs(w, ids, count, at, what == 1 ? nullptr : block.data(), what == 2 ? nullptr : roots.data());
          }
        }
        break;
      }
      case 9:
      case 10: {  // step, then check every live tree
        const pdl_WorldId w = worlds[in.small(kWorlds)];
        const double dt = in.byte() & 1 ? in.number() : 1.0 / (1 + in.small(200));
        if (pdl_World_Step(w, dt) == PDL_OK) {
          for (int k = 0; k < kTrees; ++k) check_tree(trees[k]);
          for (auto& chains : cloth_trees) for (pdl_TreeId t : chains) check_tree(t);
        }
        break;
      }
      case 11: {
        pdl_WindDef d = {{in.number(), in.number(), in.number()}, in.number(), in.number(), in.number()};
        pdl_World_SetWind(worlds[in.small(kWorlds)], &d, in.byte());
        break;
      }
      case 12: {  // a small cloth
        pdl_ClothDef d;
        pdl_DefaultClothDef(&d);
        d.columns = in.small(6);
        d.rows = in.small(6);
        d.per_side = in.small(4);
        d.pin = in.small(3);
        if (in.byte() & 1) d.width = in.number();
        if (in.byte() & 1) d.sag = in.number();
        d.rigid_horizontals = in.small(3);
        pdl_TreeId ids[8] = {};
        const pdl_WorldId w = worlds[in.small(kWorlds)];
        const int32_t slot = in.small(kCloths);
        cloths[slot] = pdl_World_AddCloth(w, &d, ids);
        memcpy(cloth_trees[slot], ids, sizeof ids);
        break;
      }
      case 13: {  // snapshot a world
        const pdl_WorldId w = worlds[in.small(kWorlds)];
        const int32_t n = pdl_World_SnapshotSize(w);
        if (n > 0 && n <= int32_t(sizeof snap) && pdl_World_Snapshot(w, snap, n) == PDL_OK) snap_bytes = n;
        break;
      }
      case 14: {  // restore it into any world, at times with a bit flipped or cut short (and its
                  // checksum recomputed, so that the field checks are reached): refused, or every
                  // tree finite and within its limits
        int32_t n = snap_bytes;
        const uint8_t how = in.byte();
        if ((how & 1) && n > 0) snap[(in.byte() * 97) % n] ^= uint8_t(1u << (in.byte() & 7));
        if ((how & 4) && n >= 24) {  // a word set to an interesting value, anywhere
          const float f = float(in.number());
          memcpy(snap + 4 * ((size_t(in.byte()) * 251 + in.byte()) % size_t(n / 4)), &f, 4);
        }
        if (how & 12) reseal(snap, n);
        if (how & 2) n = in.small(n + 1);
        pdl_World_Restore(worlds[in.small(kWorlds)], snap, n);
        for (auto t : trees) check_tree(t);
        for (auto& chains : cloth_trees) for (pdl_TreeId t : chains) check_tree(t);
        break;
      }
      case 16: {  // a collider of any shape, in the world or riding on a tree's joint
        pdl_ColliderDef d;
        pdl_DefaultColliderDef(&d);
        for (int c = 0; c < 3; ++c) d.position[c] = in.byte() & 1 ? in.number() * 0.3 : 0.0;
        if (in.byte() & 1) for (int c = 0; c < 4; ++c) d.rotation[c] = in.number();
        if (in.byte() & 1) d.radius = in.number() * 0.2;
        if (in.byte() & 1) d.half_length = in.number() * 0.2;
        d.shape = in.small(6);  // 5: refused
        d.group = in.small(34) - 1;
        if (in.byte() & 1) { d.tree = trees[in.small(kTrees)]; d.joint = in.small(26) - 1; }
        d.scope = in.small(4) - 1;  // -1 and 2: refused; tree scope without a tree: refused
        const pdl_WorldId w = worlds[in.small(kWorlds)];
        colliders[in.small(kColliders)] = pdl_World_AddCollider(w, &d);
        break;
      }
      case 17: {  // move a collider (anywhere, at any speed), destroy it, or change a joint's collision
        const pdl_ColliderId c = colliders[in.small(kColliders)];
        switch (in.small(3)) {
          case 0: for (int k = 0; k < 7; ++k) v[k] = in.number(); if (in.byte() & 1) { v[3] = v[4] = v[5] = 0.0; v[6] = 1.0; }
                  pdl_Collider_SetTransform(c, v, v + 3); break;
          case 1: pdl_Collider_Destroy(c); break;
          default: {
            const pdl_TreeId t = trees[in.small(kTrees)];
            const int32_t j = in.small(26) - 1;
            pdl_JointParams p;
            pdl_DefaultJointParams(&p);
            pdl_Tree_GetJointParams(t, j, &p);
            p.collision_radius = in.number() * 0.05;
            p.collision_mask = in.byte() & 1 ? -1 : int32_t(in.byte());
            pdl_Tree_SetJointParams(t, j, &p);
          }
        }
        break;
      }
      default: {
        const pdl_ClothId c = cloths[in.small(kCloths)];
        switch (in.small(3)) {
          case 0: pdl_Cloth_Update(c); {
            const float* vert = pdl_Cloth_GetView(c, 0);
            int32_t info[4];
            if (vert && pdl_Cloth_GetInfo(c, info) == PDL_OK)
              for (int32_t i = 0; i < 3 * info[0] * info[1]; ++i) if (!isfinite(vert[i])) __builtin_trap();
          } break;
          case 1: pdl_Cloth_Destroy(c); break;
          default: for (int k = 0; k < 7; ++k) v[k] = in.number(); pdl_Cloth_SetTransform(c, v, v + 3); break;
        }
      }
    }
  }
  for (auto w : worlds) pdl_World_Destroy(w);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Run the program twice: the first run may grow the id tables (they are kept for reuse), so
  // the second must end with exactly the heap the first ended with; anything more is a leak.
  Input first{data, size};
  run(first);
  const int32_t after_first = pdl_HeapInUse();
  Input second{data, size};
  run(second);
  if (pdl_HeapInUse() != after_first) __builtin_trap();
  return 0;
}
