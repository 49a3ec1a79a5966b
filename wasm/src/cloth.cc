// cloth.cc: the paper's cloth (section 4.2): vertical pendulum chains with horizontal chains on
// every node, and the vertex blend between the horizontals that reach each vertex.
#include "core.h"
#include "slots.h"

namespace pdl {
namespace {

struct Cloth {
  uint32_t world;
  int32_t columns, rows, per_side;  // C, R, m
  int32_t vcols, vrows;             // vertex grid: (C - 1) (m + 1) + 1 by R + 1
  double position[3];
  Q4 rotation;
  double width, height, sag;
  float rest_h, rest_v;             // rest edge lengths, m
  uint32_t* trees;                  // C tree ids
  // Per vertex, two sources (tree column, joint, weight); joint -1: a pinned vertex.
  int32_t* src_col;                 // 2V
  int32_t* src_joint;               // 2V
  float* src_w;                     // 2V
  float* anchor;                    // 3 per column: the pinned top of each vertex column, in the cloth frame
  float* vertices;                  // 3V, world
  float* normals;                   // 3V
  float stretch;
};

SlotTable g_cloths;

// Joint index, in the tree of vertical c, of horizontal pendulum k (0 at the vertical) of node r
// (1-based: node r is the mass point of vertical joint r - 1) toward the left or the right.
int32_t horizontal_joint(const Cloth& cl, int32_t c, int32_t r, bool right, int32_t k) {
  const int32_t nl = c > 0 ? 1 : 0, nr = c < cl.columns - 1 ? 1 : 0;
  const int32_t base = cl.rows + (r - 1) * (nl + nr) * cl.per_side;
  return base + (right ? nl * cl.per_side : 0) + k;
}

// The x (across) and y (sag) of the top of vertical c, in the cloth frame.
void anchor_of(const Cloth& cl, double u, double* x, double* y) {
  *x = (u - 0.5) * cl.width;
  const double s = 2.0 * u - 1.0;
  *y = cl.sag > 0.0 ? -cl.sag * cl.width * (1.0 - s * s) : 0.0;
}

pdl_Status check_cloth_def(const pdl_ClothDef& d) {
  pdl_Status s;
  if ((s = check_vector(d.position, 3, PDL_FIELD_POSITION, -1, kLengthLimit))) return s;
  if ((s = check_rotation(d.rotation, PDL_FIELD_ROTATION, -1))) return s;
  if ((s = check_range(d.width, 1e-3, 1e3, PDL_FIELD_WIDTH, -1))) return s;
  if ((s = check_range(d.height, 1e-3, 1e3, PDL_FIELD_HEIGHT, -1))) return s;
  for (int k = 0; k < 2; ++k) {
    if ((s = check_range(d.settling_time[k], 1e-3, 1e3, PDL_FIELD_SETTLING_TIME, -1))) return s;
    if ((s = check_range(d.damping_ratio[k], 1e-3, 1e3, PDL_FIELD_DAMPING_RATIO, -1))) return s;
  }
  if ((s = check_range(d.blend, 0.25, 4.0, PDL_FIELD_BLEND, -1))) return s;
  if ((s = check_range(d.sag, 0.0, 1.0, PDL_FIELD_SAG, -1))) return s;
  if ((s = check_range(d.inertia, 0.0, 1.0, PDL_FIELD_INERTIA, -1))) return s;
  if (d.columns < 2 || d.columns > 256) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_COLUMNS, -1, -1, d.columns, 2, 256);
  if (d.rows < 1 || d.rows > 256) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_ROWS, -1, -1, d.rows, 1, 256);
  if (d.per_side < 1 || d.per_side > 8) return fail(PDL_ERR_OUT_OF_RANGE, PDL_FIELD_PER_SIDE, -1, -1, d.per_side, 1, 8);
  if (d.pin < 0 || d.pin > PDL_PIN_CORNERS) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_PIN, -1, -1, d.pin, 0, 1);
  if (d.rigid_horizontals < 0 || d.rigid_horizontals > 1)
    return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_RIGID_HORIZONTALS, -1, -1, d.rigid_horizontals, 0, 1);
  return PDL_OK;
}

void cloth_free(Cloth* cl) {
  mem_free(cl->trees);
  mem_free(cl->src_col);
  mem_free(cl->src_joint);
  mem_free(cl->src_w);
  mem_free(cl->anchor);
  mem_free(cl->vertices);
  mem_free(cl->normals);
  mem_free(cl);
}

Cloth* get_cloth(pdl_ClothId id) {
  Cloth* cl = static_cast<Cloth*>(g_cloths.find(id));
  if (!cl || !get_world(cl->world)) {
    fail(PDL_ERR_INVALID_HANDLE, PDL_FIELD_CLOTH, -1, -1, double(id));
    return nullptr;
  }
  return cl;
}

// Root position of vertical c: the cloth's position plus its rotated anchor.
void root_of(const Cloth& cl, int32_t c, double* out) {
  double x, y;
  anchor_of(cl, double(c) / double(cl.columns - 1), &x, &y);
  const V3 p = qrot(cl.rotation, V3{float(x), float(y), 0.f});
  out[0] = cl.position[0] + p.x; out[1] = cl.position[1] + p.y; out[2] = cl.position[2] + p.z;
}

}  // namespace

// Called by pdl_World_Destroy: the world's trees go with it, the cloths' own memory here.
void cloth_destroy_world(uint32_t world) {
  for (int32_t k = 0; k < g_cloths.count; ++k) {
    Cloth* cl = static_cast<Cloth*>(g_cloths.slots[k].ptr);
    if (!cl || cl->world != world) continue;
    g_cloths.release((uint32_t(g_cloths.slots[k].generation) << 16) | uint32_t(k + 1));
    cloth_free(cl);
  }
}

}  // namespace pdl

using namespace pdl;

extern "C" {

PDL_EXPORT(pdl_DefaultClothDef) void pdl_DefaultClothDef(pdl_ClothDef* d) {
  if (!d) return;
  for (int c = 0; c < 3; ++c) d->position[c] = 0.0;
  d->rotation[0] = d->rotation[1] = d->rotation[2] = 0.0;
  d->rotation[3] = 1.0;
  d->width = 2.0;
  d->height = 1.5;
  d->settling_time[0] = 0.9; d->settling_time[1] = 0.6;
  d->damping_ratio[0] = 0.6; d->damping_ratio[1] = 0.45;
  d->blend = 1.0;
  d->sag = 0.08;
  d->inertia = 0.0;
  d->columns = 16;
  d->rows = 20;
  d->per_side = 2;
  d->pin = PDL_PIN_EDGE;
  d->rigid_horizontals = 1;
  d->reserved_ = 0;
}

PDL_EXPORT(pdl_World_AddCloth)
pdl_ClothId pdl_World_AddCloth(pdl_WorldId world, const pdl_ClothDef* def, pdl_TreeId* tree_ids) {
  if (!get_world(world)) return 0;
  if (!def) { fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_CLOTH); return 0; }
  if (check_cloth_def(*def)) return 0;
  if (g_cloths.full()) { fail(PDL_ERR_LIMIT_REACHED, PDL_FIELD_CLOTH, -1, -1, SlotTable::kLimit); return 0; }
  const int32_t C = def->columns, R = def->rows, m = def->per_side;
  Cloth* cl = static_cast<Cloth*>(mem_alloc(sizeof(Cloth)));
  if (!cl) { fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_CLOTH); return 0; }
  cl->world = world;
  cl->columns = C; cl->rows = R; cl->per_side = m;
  cl->vcols = (C - 1) * (m + 1) + 1;
  cl->vrows = R + 1;
  for (int c = 0; c < 3; ++c) cl->position[c] = def->position[c];
  cl->rotation = qnormalize(Q4{float(def->rotation[0]), float(def->rotation[1]), float(def->rotation[2]), float(def->rotation[3])});
  cl->width = def->width;
  cl->height = def->height;
  cl->sag = def->pin == PDL_PIN_CORNERS ? def->sag : 0.0;
  const double dx = def->width / double(C - 1), dy = def->height / double(R);
  cl->rest_h = float(dx / double(m + 1));
  cl->rest_v = float(dy);
  const size_t V = size_t(cl->vcols) * size_t(cl->vrows);
  cl->trees = static_cast<uint32_t*>(mem_alloc(sizeof(uint32_t) * size_t(C)));
  cl->src_col = static_cast<int32_t*>(mem_alloc(sizeof(int32_t) * 2 * V));
  cl->src_joint = static_cast<int32_t*>(mem_alloc(sizeof(int32_t) * 2 * V));
  cl->src_w = static_cast<float*>(mem_alloc(sizeof(float) * 2 * V));
  cl->anchor = static_cast<float*>(mem_alloc(sizeof(float) * 3 * size_t(cl->vcols)));
  cl->vertices = static_cast<float*>(mem_alloc(sizeof(float) * 3 * V));
  cl->normals = static_cast<float*>(mem_alloc(sizeof(float) * 3 * V));
  const int32_t per_tree = R + 2 * R * m;  // at most: verticals plus both sides
  pdl_JointDef* joints = static_cast<pdl_JointDef*>(mem_alloc(sizeof(pdl_JointDef) * size_t(per_tree)));
  if (!cl->trees || !cl->src_col || !cl->src_joint || !cl->src_w || !cl->anchor || !cl->vertices || !cl->normals || !joints) {
    mem_free(joints);
    cloth_free(cl);
    fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_CLOTH);
    return 0;
  }
  // One tree per vertical: its chain, then per node its horizontals (left, then right).
  int32_t made = 0;
  for (int32_t c = 0; c < C; ++c) {
    int32_t n = 0;
    auto joint = [&](int32_t parent, double ox, double oy, double tx, int32_t row, bool vertical) {
      pdl_JointDef& d = joints[n++];
      pdl_DefaultJointDef(&d);
      d.parent = parent;
      d.offset[0] = ox; d.offset[1] = oy;
      d.tail[0] = tx; d.tail[1] = vertical ? -dy : 0.0;
      const double f = R > 1 ? double(row) / double(R - 1) : 0.0;
      d.params.settling_time = def->settling_time[0] + (def->settling_time[1] - def->settling_time[0]) * f;
      d.params.damping_ratio = def->damping_ratio[0] + (def->damping_ratio[1] - def->damping_ratio[0]) * f;
      d.params.inertia = def->inertia;
      // Rigid horizontals ride their vertical ('parent' space, kinematic); swinging ones are world
      // space pendulums (in 'parent' space they would keep their world direction as their node
      // moves, not swing).
      d.params.target_space = vertical || !def->rigid_horizontals ? PDL_SPACE_WORLD : PDL_SPACE_PARENT;
      d.params.kinematic = !vertical && def->rigid_horizontals ? 1 : 0;
    };
    for (int32_t r = 0; r < R; ++r) joint(r - 1, 0.0, r > 0 ? -dy : 0.0, 0.0, r, true);
    const double seg = dx / double(m + 1);
    for (int32_t r = 0; r < R; ++r) {
      for (int side = 0; side < 2; ++side) {
        if ((side == 0 && c == 0) || (side == 1 && c == C - 1)) continue;
        const double sx = side == 0 ? -seg : seg;
        for (int32_t k = 0; k < m; ++k) joint(k == 0 ? r : n - 1, k == 0 ? 0.0 : sx, k == 0 ? -dy : 0.0, sx, r, false);
      }
    }
    double root[3];
    root_of(*cl, c, root);
    const double rot[4] = {cl->rotation.x, cl->rotation.y, cl->rotation.z, cl->rotation.w};
    const pdl_TreeId id = pdl_World_AddTree(world, joints, n, root, rot);
    if (!id) break;
    cl->trees[made++] = id;
  }
  mem_free(joints);
  const uint32_t cid = made == C ? g_cloths.insert(cl) : 0;
  if (!cid) {
    const pdl_ErrorInfo e = *last_error();
    for (int32_t k = 0; k < made; ++k) pdl_Tree_Destroy(cl->trees[k]);
    cloth_free(cl);
    if (e.status != PDL_OK) fail(pdl_Status(e.status), pdl_Field(e.field), e.joint, e.component, e.value, e.min, e.max);
    else fail(PDL_ERR_OUT_OF_MEMORY, PDL_FIELD_CLOTH);
    return 0;
  }
  // The blend: vertex (row r, column u = c (m + 1) + k) between verticals c and c + 1, at the
  // k-th of the m horizontal pendulums' mass points on each side.
  for (int32_t u = 0; u < cl->vcols; ++u) {
    double x, y;
    anchor_of(*cl, double(u) / double(cl->vcols - 1), &x, &y);
    cl->anchor[3 * u] = float(x); cl->anchor[3 * u + 1] = float(y); cl->anchor[3 * u + 2] = 0.f;
  }
  for (int32_t r = 0; r <= R; ++r) {
    for (int32_t u = 0; u < cl->vcols; ++u) {
      const size_t v = size_t(r) * size_t(cl->vcols) + size_t(u);
      const int32_t c = u / (m + 1) < C - 1 ? u / (m + 1) : C - 1;
      const int32_t k = u - c * (m + 1);
      int32_t* col = cl->src_col + 2 * v;
      int32_t* jt = cl->src_joint + 2 * v;
      float* w = cl->src_w + 2 * v;
      col[0] = col[1] = c; jt[0] = jt[1] = -1; w[0] = 1.f; w[1] = 0.f;
      if (r == 0) continue;  // pinned
      if (k == 0) { jt[0] = r - 1; continue; }  // a vertical node
      // d: the distance to each father as a fraction of the spacing; weight (1 - d)^blend.
      const double d = double(k) / double(m + 1);
      const double wl = exp_d(def->blend * log_d(1.0 - d));
      const double wr = exp_d(def->blend * log_d(d));
      const double sum = wl + wr;
      col[0] = c; jt[0] = horizontal_joint(*cl, c, r, true, k - 1); w[0] = float(wl / sum);
      col[1] = c + 1; jt[1] = horizontal_joint(*cl, c + 1, r, false, m - k); w[1] = float(wr / sum);
    }
  }
  if (tree_ids) for (int32_t c = 0; c < C; ++c) tree_ids[c] = cl->trees[c];
  pdl_Cloth_Update(cid);
  ok();
  return cid;
}

PDL_EXPORT(pdl_Cloth_Destroy) pdl_Status pdl_Cloth_Destroy(pdl_ClothId id) {
  Cloth* cl = get_cloth(id);
  if (!cl) return PDL_ERR_INVALID_HANDLE;
  for (int32_t c = 0; c < cl->columns; ++c) pdl_Tree_Destroy(cl->trees[c]);
  g_cloths.release(id);
  cloth_free(cl);
  return ok();
}

PDL_EXPORT(pdl_Cloth_SetTransform)
pdl_Status pdl_Cloth_SetTransform(pdl_ClothId id, const double* position, const double* rotation) {
  Cloth* cl = get_cloth(id);
  if (!cl) return PDL_ERR_INVALID_HANDLE;
  pdl_Status s;
  if ((s = check_vector(position, 3, PDL_FIELD_POSITION, -1, kLengthLimit))) return s;
  if ((s = check_rotation(rotation, PDL_FIELD_ROTATION, -1))) return s;
  for (int c = 0; c < 3; ++c) cl->position[c] = position[c];
  cl->rotation = qnormalize(Q4{float(rotation[0]), float(rotation[1]), float(rotation[2]), float(rotation[3])});
  for (int32_t c = 0; c < cl->columns; ++c) {
    double root[3];
    root_of(*cl, c, root);
    pdl_Tree_SetRootTransform(cl->trees[c], root, rotation);
  }
  return ok();
}

PDL_EXPORT(pdl_Cloth_Update) pdl_Status pdl_Cloth_Update(pdl_ClothId id) {
  Cloth* cl = get_cloth(id);
  if (!cl) return PDL_ERR_INVALID_HANDLE;
  const int32_t W = cl->vcols, H = cl->vrows;
  float* tails[256];
  for (int32_t c = 0; c < cl->columns; ++c) tails[c] = get_tree(cl->trees[c])->tail_pos;
  for (int32_t v = 0; v < W * H; ++v) {
    float* out = cl->vertices + 3 * v;
    const int32_t* jt = cl->src_joint + 2 * v;
    if (jt[0] < 0) {  // pinned: the anchor in world space
      const V3 p = qrot(cl->rotation, vload(cl->anchor + 3 * (v % W)));
      out[0] = float(cl->position[0] + p.x); out[1] = float(cl->position[1] + p.y); out[2] = float(cl->position[2] + p.z);
      continue;
    }
    const int32_t* col = cl->src_col + 2 * v;
    const float* w = cl->src_w + 2 * v;
    const float* a = tails[col[0]] + 3 * jt[0];
    if (jt[1] < 0) { out[0] = a[0]; out[1] = a[1]; out[2] = a[2]; continue; }
    const float* b = tails[col[1]] + 3 * jt[1];
    for (int c = 0; c < 3; ++c) out[c] = w[0] * a[c] + w[1] * b[c];
  }
  // Normals by central differences over the grid; the stretch over every grid edge.
  float worst = 0.f;
  for (int32_t r = 0; r < H; ++r) {
    for (int32_t u = 0; u < W; ++u) {
      const float* p = cl->vertices + 3 * (r * W + u);
      const V3 left = vload(cl->vertices + 3 * (r * W + (u > 0 ? u - 1 : u)));
      const V3 right = vload(cl->vertices + 3 * (r * W + (u < W - 1 ? u + 1 : u)));
      const V3 up = vload(cl->vertices + 3 * ((r > 0 ? r - 1 : r) * W + u));
      const V3 down = vload(cl->vertices + 3 * ((r < H - 1 ? r + 1 : r) * W + u));
      V3 n = cross(sub(right, left), sub(up, down));
      const float len = length(n);
      n = len > 0.f ? mul(n, 1.f / len) : V3{0.f, 0.f, 1.f};
      vstore(cl->normals + 3 * (r * W + u), n);
      if (u < W - 1) {
        const float e = length(sub(vload(p + 3), vload(p))) / cl->rest_h - 1.f;
        if (abs_d(e) > worst) worst = float(abs_d(e));
      }
      if (r < H - 1 && r > 0) {  // the pinned top row to the first node is a bar: exact
        const float e = length(sub(vload(p + 3 * W), vload(p))) / cl->rest_v - 1.f;
        if (abs_d(e) > worst) worst = float(abs_d(e));
      }
    }
  }
  cl->stretch = worst;
  return ok();
}

PDL_EXPORT(pdl_Cloth_GetInfo) pdl_Status pdl_Cloth_GetInfo(pdl_ClothId id, int32_t* out) {
  Cloth* cl = get_cloth(id);
  if (!cl) return PDL_ERR_INVALID_HANDLE;
  if (!out) return fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_NONE);
  int32_t pendulums = 0, active = 0;
  for (int32_t c = 0; c < cl->columns; ++c) {
    const Tree* t = get_tree(cl->trees[c]);
    pendulums += t->count;
    active += t->awake;
  }
  out[0] = cl->vcols; out[1] = cl->vrows; out[2] = pendulums; out[3] = active;
  return ok();
}

PDL_EXPORT(pdl_Cloth_Stretch) double pdl_Cloth_Stretch(pdl_ClothId id) {
  Cloth* cl = get_cloth(id);
  return cl ? double(cl->stretch) : -1.0;
}

PDL_EXPORT(pdl_Cloth_GetView) float* pdl_Cloth_GetView(pdl_ClothId id, int32_t view) {
  Cloth* cl = get_cloth(id);
  if (!cl) return nullptr;
  if (view == 0) return cl->vertices;
  if (view == 1) return cl->normals;
  fail(PDL_ERR_INVALID_ARGUMENT, PDL_FIELD_VIEW, -1, -1, view, 0, 1);
  return nullptr;
}

}  // extern "C"
