// core.h: the world's storage and the internal entry points behind the C ABI.
#ifndef PENDULA_CORE_H
#define PENDULA_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "pendula/pendula.h"
#include "pmath.h"
#include "spring.h"

#if defined(__EMSCRIPTEN__)
#define PDL_EXPORT(name) __attribute__((export_name(#name)))
#else
#define PDL_EXPORT(name)
#endif

namespace pdl {

// ---- memory: every allocation of the core goes through here, so the heap in use is known ----
void* mem_alloc(size_t bytes);  // zeroed, 16-byte aligned; null when the allocator refuses
void mem_free(void* p);
size_t mem_in_use();
void set_debug(bool on);  // the stale-view guard: freed blocks poisoned and held (pdl_SetDebug)
int32_t stale_writes();   // quarantined blocks written since the last call (pdl_StaleWrites)

// ---- errors: the last failure, for pdl_LastError ----
pdl_Status fail(pdl_Status status, pdl_Field field, int32_t joint = -1, int32_t component = -1,
                double value = __builtin_nan(""), double min = __builtin_nan(""),
                double max = __builtin_nan(""));
pdl_Status ok();
const pdl_ErrorInfo* last_error();

// ---- validation of defs, shared by creation and run-time changes ----
// m: the largest coordinate the API takes for a position (root, cloth), a push or a push under way,
// and what a snapshot may hold of them.
constexpr double kLengthLimit = 1e6;
// The largest max_substeps: dt <= 1 s over max_step >= 1e-4 s never asks for more.
constexpr int32_t kMaxSubsteps = 10000;
// Values of pdl_World_GetStats.
constexpr int kStatCount = 6;
pdl_Status check_range(double v, double min, double max, pdl_Field field, int32_t joint);
pdl_Status check_world_def(const pdl_WorldDef& def);
pdl_Status check_joint_params(const pdl_JointParams& p, int32_t joint);
pdl_Status check_vector(const double* v, int n, pdl_Field field, int32_t joint, double limit);
pdl_Status check_rotation(const double* q, pdl_Field field, int32_t joint);

// What the step reads of a joint's parameters, in 16 bytes (pdl_JointParams is 160, in double):
// the same values, converted once. Kept small: the forward pass reads it for every joint.
struct JointHot {
  float max_angle;      // float(max_angle)
  float wind;           // float(wind)
  float inertia;        // float(inertia)
  uint8_t kinematic;    // kinematic != 0
  uint8_t parent_space; // target_space == PDL_SPACE_PARENT
  uint8_t holds;        // inertia > 0 and not kinematic (as the double compares)
  uint8_t windy;        // wind > 0 (as the double compares)
};

// What contacts read of a joint (collide.cc), apart from JointHot: 8 bytes.
struct JointCollide {
  float radius;         // float(collision_radius)
  uint32_t mask;        // collision_mask, 0 for a kinematic joint (it does not collide)
};

// What limits and the twist's range read of a joint, apart: 36 bytes.
struct JointLimit {
  uint32_t limited;     // a swing limit: limit_swing below pi (and not kinematic)
  float inv[2];         // 1 / limit_swing, 1/rad
  Q4 rest;              // float(limit_rest), normalised
  float twist_min, twist_max;  // float(limit_twist)
};

// Coupling 'tree': the share of a tree's deadline that the driven parts take, at most, to pass a
// motion down the tree's longest cascade, and the share from which they are faded out (so that
// every driven part is zero at the deadline). See step.cc.
constexpr double kCascadeShare = 0.25;
constexpr double kFadeFrom = 0.5;

// One tree: a block of structure-of-arrays storage, one entry per joint, parents first.
// Everything lives in a single allocation made at creation: stepping never allocates, and the
// arrays JavaScript views never move. Positions are relative to root_position (precision does
// not depend on where the tree stands); rotations are world space.
struct Tree {
  int32_t count;
  uint32_t world;             // the owning world's id
  double root_position[3];    // m, world space, this frame
  Q4 root_rotation;
  double prev_root_position[3];  // at the last step: the inertia memory is relative to it
  Q4 prev_root_rotation;
  double frame_position[3];   // m, world: the inertial frame of this frame (pdl_Tree_SetInertialFrame)
  Q4 frame_rotation;
  double prev_frame_position[3];  // at the last step: inertia holds the mass points still in it
  Q4 prev_frame_rotation;
  int32_t iterations;         // -1: the world's
  int32_t aggregate;          // -1: the world's
  int32_t awake;              // 0 while sleeping: the output is the animation
  int32_t has_inertia;        // some joint has inertia > 0: root and animation motion wake it
  int32_t integrated;         // joints integrated by the last step (work counter)
  float peak;                 // largest |e| since the tree last rested, rad
  int32_t pushing;            // some push_left may be nonzero (0: every push_left is zero)
  int32_t pose_valid;         // the last forward pass left dev_rot, dev_pos and memory consistent
                              // with err: with the same animation and root, they are the pre-pose
  int32_t fresh;              // never stepped: the first step takes its pose as the previous one
  int32_t offsets_moved;      // offset_in differs from last_offset (take_offsets, at each step)
  int32_t lerp_offsets;       // the pose reads lerp_offset (a substep between two frames' offsets)
  float share_h;              // s: the last substep, when all its pushes were full shares of
                              //     pushes spread over time (share_move holds their moves); else 0
  float quiet;                // s since the tree last had an input (a push, root or animation
                              //     motion felt through inertia, wind): the clock of the deadline
  float deadline;             // s, the largest settling time of a free joint: by quiet = deadline
                              //     the driven parts are gone (coupling 'tree')
  uint32_t collide_mask;      // the groups some free joint collides with (OR of hot[].mask)
  float min_radius;           // the smallest collision radius of a joint that collides, m
  int32_t contacts;           // joints in contact during the last step (the most at any substep)
  int32_t touched;            // contact[] holds a push (a later pass or substep found one)
  int32_t twist_pushed;       // take_pushes left twist hits for the next forward pass
  int32_t twisting;           // some twist (or its rate) may be nonzero: the forward pass reads them
  int32_t limited;            // some joint has a swing limit (limit[].limited)
  int32_t heavy;              // some free joint has gravity (params[].gravity not all zero): the
                              //     forward pass reads it, and the tree never sleeps

  // structure (fixed at creation)
  int32_t* parent;          // n, -1 for a root
  float* offset;            // 3n, m, in the parent's frame, as defined (offset_in animates it)
  float* tail;              // 3n, m, in the joint's frame
  float* tail_length;       // n, m
  float* inv_length2;       // n, 1 / tail_length^2, 1/m^2
  float* lever;             // n, |offset| / tail_length: how far, in radians of its own bar, a turn
                            //     of its parent sweeps its anchor (the fine steps' estimate)
  float* child_lever;       // n, the longest lever among its children (0: a leaf)
  float* rest;              // 4n, the rotation taking +Y onto the tail direction
  float* axes;              // 9n, rest's X, Y (the tail direction) and Z axes: the target frame G
                            //     in F's, so that the step turns vectors instead of composing rotations

  // parameters (as given, for round trips) and what the step derives from them
  pdl_JointParams* params;  // n
  JointHot* hot;            // n, of params, for the step
  JointCollide* collide;    // n, of params, for contacts
  JointLimit* limit;        // n, of params, for limits
  double* w0;               // n, rad/s
  Transition* phi;          // n, exact transition cached for phi_h
  float* phi_h;             // n, the h phi was made for; 0 = stale
  double* wf;               // n, rad/s, follow frequency of the driven part (critically damped)
  Transition* phif;         // n, its exact transition, cached for phif_h
  float* phif_h;            // n
  int32_t* verlet_n;        // n, Verlet substeps for verlet_h
  float* verlet_h;          // n

  // state
  float* err;               // 2n, swing error (a, b) in the target frame, rad
  float* rate;              // 2n, rad/s
  float* drv;               // 2n, rad: the part of err that the parent's motion drove (father
                            //     pursuit, coupling 'tree'); err - drv is the joint's own response
  float* drv_rate;          // 2n, rad/s: its part of rate
  float* twist;             // 2n, the twist about the bar's axis (rad) and its rate (rad/s)
  float* twist_left;        // n, twist still to apply, rad (spread over push_time as push_left)
  float* twist_hit;         // n, this substep's share of it (read by the next forward pass)
  double* w0t;              // n, rad/s, the twist's natural frequency
  Transition* phit;         // n, its exact transition, cached for phit_h
  float* phit_h;            // n
  float* push_left;         // 3n, displacement of the mass point still to apply, m
  float* push_time;         // n, s over which push_left is spread (0: at the next substep)
  float* memory;            // 3n, mass point at the end of the last step (inertia), m
  float* last_input;        // 4n, local rotations of the last step (a sleeping tree with inertia
                            //     wakes when they change)
  float* last_offset;       // 3n, offsets of the last step

  // per-frame input and output (the views)
  float* local_in;          // 4n, animated local rotations
  float* offset_in;         // 3n, m, animated offsets (a bone's animated translation: a hips'
                            //     bob), the defined ones at creation
  float* local_out;         // 4n, deviated local rotations
  float* tail_pos;          // 3n, m, world
  float* joint_pos;         // 3n, m, world
  float* target_pos;        // 3n, m, world: the bar's end on its target direction (on demand:
                            //     tree_targets)
  float* contact;           // 3n, m, world: the colliders' pushes of the last step, summed

  // scratch of the step
  float* lerp_in;           // 4n, animated local rotations between the last frame's and this one's
                            //     (substeps of a frame whose input moves, with inertia)
  float* lerp_offset;       // 3n, the same for the offsets
  float* anim_rot;          // 4n, animated world rotation W_i
  float* pre_rot;           // 4n, deviated rotation D_i of the pre-pose (last errors, this frame)
  float* pre_pos;           // 3n, anchor A1 of the pre-pose
  float* dev_rot;           // 4n, deviated rotation D_i as the forward pass updates it
  float* dev_pos;           // 3n, anchor A2 as the forward pass updates it
  float* mass;              // 3n, the mass point the forward pass holds (B1, B3 or inertial)
  float* spin;              // 3n, son pursuit: weighted sum of rotation vectors of the pulls, rad
  float* pull;              // 3n, son pursuit: weighted sum of anchor displacements, m
  float* pull_weight;       // n, son pursuit: sum of the children's aggregate weights
  float* hit;               // 3n, this substep's own push, m
  float* goal;              // 3n, where this substep's push puts the mass point (iterations > 1);
                            //     where a spread push's substep found it (push_drift)
  float* share_move;        // 3n, how the last substep's spread shares moved each pulled mass
                            //     point (son pursuit, from that substep's pose; 0: not pulled), m
  uint8_t* pulled;          // n, this substep: 1 a push or a child's pull reached the joint (a
                            //     jump), 2 inertia holds its mass off the pre-pose (a drift)
  uint8_t* changed;         // n, the forward pass moved the joint's frame (D or A)
  uint8_t* deviated;        // n, D_i differs from W_i (some error on the way from the root)
  uint8_t* reach;           // n, a contact pass re-poses the joint (take_contacts' scratch)
  uint8_t* fine_group;      // n, 0: the joint takes the substep whole; r + 1: in fine subtree r
                            //     (fine_steps)
};

// The world's wind, ready for the step.
struct Wind {
  float dir[3];             // unit direction
  double strength;          // m/s^2; 0: no wind
  double gustiness, gust_frequency;
  uint32_t seed;
};
// Gusts travel downwind at this speed (m/s) and vary across the wind over this distance (m).
constexpr double kGustSpeed = 3.0, kGustWidth = 1.5;
// The acceleration at time t (s), m/s^2, at the world position `where` (m; null: the origin, as
// the gusts were before they depended on the place).
V3 wind_at(const Wind& w, double t, const double* where = nullptr);

// A collider (collide.cc). Transforms are world space, positions in double (as root positions).
struct Collider {
  pdl_ColliderDef def;      // as given; SetTransform replaces position and rotation
  uint32_t id, world;
  double from_pos[3], to_pos[3];  // this step's transform: at its start and at its end
  Q4 from_rot, to_rot;
  double last_pos[3];       // at the end of the last step (this one's start)
  Q4 last_rot;
  int32_t fresh;            // never stepped: it starts where it is
};

// What a tree collides with during a step: the world's colliders that every tree meets (null,
// 0: none), and the tree's own (scope tree).
struct Contacts {
  Collider* const* colliders;
  int32_t count;
  pdl_TreeId tree;          // the tree being stepped (its riding colliders use its own pose)
  Collider* const* own = nullptr;
  int32_t own_count = 0;
  int32_t total() const { return count + own_count; }
  const Collider& at(int32_t k) const { return k < count ? *colliders[k] : *own[k - count]; }
};

struct World {
  pdl_WorldDef def;
  Wind wind;
  double time;              // s, advanced by every step
  uint32_t* trees;          // ids of the trees, in creation order
  int32_t tree_count;
  int32_t tree_capacity;
  int32_t stats[kStatCount];  // of the last step, see pdl_World_GetStats
  Collider** colliders;     // in creation order
  int32_t collider_count;
  int32_t collider_capacity;
  // The colliders as the trees meet them (colliders_order, rebuilt after a change): those of scope
  // world first (shared_count), then each tree's own (scope tree), by tree index.
  Collider** order;         // collider_capacity
  int32_t shared_count;
  int32_t* own_begin;       // tree_capacity: where tree k's own colliders start in order
  int32_t* own_count;       // tree_capacity
  uint8_t* carries;         // tree_capacity: tree k carries a collider of scope world (it steps first)
  int32_t order_stale;      // colliders or trees changed since order was built
};

// The index of a tree in its world's list (-1: none, or id 0).
inline int32_t tree_index(const World* w, pdl_TreeId id) {
  for (int32_t k = 0; k < w->tree_count; ++k)
    if (w->trees[k] == id) return k;
  return -1;
}

// Destroys the cloths of a world that is being destroyed (cloth.cc).
void cloth_destroy_world(uint32_t world);

// Look-ups: null for a null, stale or destroyed id (and the last error says so).
World* get_world(pdl_WorldId id);
Tree* get_tree(pdl_TreeId id);

// A tree sleeps when every error is below this (rad) and every rate below it times w0: far
// below what shows (0.1 mm at the end of a 1 m bar), so snapping to zero is invisible.
inline constexpr float kSleepAngle = 1e-4f;

// The broad phase of find_contacts (on; tests turn it off to check it changes no contact).
extern bool g_broad_phase;
// A contact pass re-poses only the joints a contact moved and what hangs below them (on; tests
// turn it off to check it changes no output).
extern bool g_contact_subset;
// Coupling 'tree': fine steps for joints that turn fast (on; tests turn them off to measure the
// convergence order of the whole substeps, which the adaptive fine steps blur).
extern bool g_fine_steps;

// Builds the tree's storage from validated defs (null when out of memory).
Tree* tree_create(const pdl_WorldDef& world_def, const pdl_JointDef* joints, int32_t count);
void tree_destroy(Tree* tree);
Tree* tree_clone(const Tree* tree);  // a copy of the whole state (null when out of memory)
pdl_Status tree_validate(const pdl_JointDef* joints, int32_t count);
void tree_set_params(Tree* tree, const pdl_WorldDef& world_def, int32_t joint,
                     const pdl_JointParams& params);
void tree_derive_hot(Tree* tree, int32_t joint);  // hot[joint] from params[joint]
// has_inertia, the deadline and the follow frequencies, after parameters change.
void tree_update_flags(Tree* tree, const pdl_WorldDef& world_def);
// Advances the tree by `substeps` substeps of h, from world time t0, under the wind, against the
// colliders (null: none).
void tree_step(Tree* tree, const pdl_WorldDef& world_def, float h, int32_t substeps, const Wind& wind, double t0,
               const Contacts* contacts = nullptr);
// collide.cc: the contacts of one substep s of n, after its forward pass (which left the mass points
// in memory and the frames in dev_rot, dev_pos): pushes that put every penetrating joint on its
// collider's surface, in `hits` (3n, zeroed first). start: the mass points at the substep's start
// (3n), for the swept test, or null (no sweep). Returns the joints pushed.
// deepest: the largest push as a share of its reach (collider radius plus the joint's).
int32_t find_contacts(Tree* tree, const Contacts& contacts, int32_t s, int32_t n, const float* start, float* hits,
                      float* deepest);
// The substeps a tree needs this step so that no collider moves more than half its radius per
// substep relative to it (at least n).
int32_t contact_substeps(const Tree* tree, const Contacts& contacts, int32_t n, int32_t max_substeps);
// Coupling 'tree': a joint that would turn by more than kMaxTurn in a substep takes it, with its
// descendants, in up to kMaxFineSteps finer steps (for up to kMaxFineRoots such subtrees). (16
// steps bound a forearm push at 30 Hz, 0.002 rad over the pop bound; with 64 none of the pop scenes
// or the benchmark scenes needs as many: their cost is the same.)
constexpr float kMaxTurn = 0.25f;  // rad
constexpr int32_t kMaxFineSteps = 64, kMaxFineRoots = 16;
void colliders_begin_step(World* world);  // this step's transforms: from the last step's end to now
void colliders_end_step(World* world);
// Builds world->order, shared_count, own_* and carries when stale (no allocation: the arrays
// grow with the colliders and the trees).
void colliders_order(World* world);
// What tree index k meets (colliders_order first).
inline Contacts tree_contacts(const World* w, int32_t k) {
  Contacts c{w->order, w->shared_count, w->trees[k]};
  c.own = w->order + w->own_begin[k];
  c.own_count = w->own_count[k];
  return c;
}
void colliders_follow_carriers(World* world);  // riders to their joints' pose now (after the carriers stepped)
void colliders_destroy_world(World* world);
void colliders_destroy_tree(World* world, pdl_TreeId tree);  // the colliders riding on it go too
bool tree_has_pushes(const Tree* tree);  // some push is still to be applied
void tree_targets(Tree* tree);  // fills target_pos from the current pose
void tree_pose(Tree* tree);  // outputs of the current state and animation, without advancing
void tree_teleport(Tree* tree, const double* position, Q4 rotation);
void tree_reset(Tree* tree);  // no reaction left: zero errors, rates, twists and pushes; the output is the animation
void tree_reexpress(Tree* tree, int32_t joint, const pdl_JointParams& next);
// contacts: the world's colliders (null, 0: none), taken to stay where they are now.
double tree_settle_time(const Tree* tree, const pdl_WorldDef& world_def, int32_t joint, const Contacts* contacts = nullptr);
// The checksum a snapshot of `total` >= 24 bytes stores at byte 16 (over [0, 16) and [24, total)).
uint64_t snapshot_checksum(const unsigned char* bytes, size_t total);
float* tree_view(Tree* tree, int32_t view);

}  // namespace pdl

#endif  // PENDULA_CORE_H
