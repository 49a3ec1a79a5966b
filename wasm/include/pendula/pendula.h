/*
 * pendula.h: the C ABI of the Pendula core, the whole boundary exported to WebAssembly.
 *
 * Only ids, scalars and pointers into the module's memory cross it: no exceptions, no C++ types.
 * Every entry point that can fail returns a pdl_Status (or a null id) and leaves the world as it
 * was; pdl_LastError() then says which field, joint and value were at fault. Bulk data moves
 * through flat float arrays owned by a tree (pdl_Tree_GetView), which JavaScript views as
 * Float32Array: one call per frame, never one per joint.
 *
 * Conventions: metres, seconds, radians; quaternions are (x, y, z, w), Hamilton, unit length;
 * positions are world space. Ids are 32-bit: low 16 bits index + 1, high 16 bits generation;
 * 0 is the null id.
 */
#ifndef PENDULA_PENDULA_H
#define PENDULA_PENDULA_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever a struct layout, an enum value or a signature below changes, or the snapshot's
 * layout (16: a tree's spread-push moves, and pdl_World_SetInputs / GetOutputs). The TypeScript
 * loader refuses a module whose version it does not know. */
#define PDL_ABI_VERSION 16

typedef uint32_t pdl_WorldId;
typedef uint32_t pdl_TreeId;
typedef uint32_t pdl_ClothId;
typedef uint32_t pdl_ColliderId;

typedef enum pdl_Status {
  PDL_OK = 0,
  PDL_ERR_INVALID_ARGUMENT = 1, /* not a number, wrong enum value, null pointer */
  PDL_ERR_OUT_OF_RANGE = 2,     /* a finite value outside its documented range */
  PDL_ERR_INVALID_STRUCTURE = 3,/* a tree whose parents are not given first, a cycle, no joints */
  PDL_ERR_INVALID_HANDLE = 4,   /* a null, disposed or stale world or tree id */
  PDL_ERR_OUT_OF_MEMORY = 5,    /* the allocator refused; nothing was changed */
  PDL_ERR_UNKNOWN_JOINT = 6,    /* a joint index outside [0, jointCount) */
  PDL_ERR_LIMIT_REACHED = 7     /* 65,535 live worlds, trees or cloths already (ids hold a 16-bit
                                   index): the value is the limit; nothing was changed */
} pdl_Status;

/* Which input a failure is about (pdl_ErrorInfo.field). The TypeScript layer names them. */
typedef enum pdl_Field {
  PDL_FIELD_NONE = 0,
  PDL_FIELD_WORLD = 1,
  PDL_FIELD_TREE = 2,
  PDL_FIELD_JOINT = 3,
  PDL_FIELD_JOINTS = 4,          /* the joint array as a whole (count) */
  PDL_FIELD_PARENT = 5,
  PDL_FIELD_OFFSET = 6,
  PDL_FIELD_TAIL = 7,
  PDL_FIELD_SETTLING_TIME = 8,
  PDL_FIELD_DAMPING_RATIO = 9,
  PDL_FIELD_INERTIA = 10,
  PDL_FIELD_MASS = 11,
  PDL_FIELD_WEIGHT = 12,
  PDL_FIELD_MAX_ANGLE = 13,
  PDL_FIELD_TARGET_SPACE = 14,
  PDL_FIELD_KINEMATIC = 15,
  PDL_FIELD_INTEGRATOR = 16,
  PDL_FIELD_SETTLING = 17,
  PDL_FIELD_TOLERANCE = 18,
  PDL_FIELD_MAX_STEP = 19,
  PDL_FIELD_DT = 20,
  PDL_FIELD_DISPLACEMENT = 21,
  PDL_FIELD_ROOT_POSITION = 22,
  PDL_FIELD_ROOT_ROTATION = 23,
  PDL_FIELD_VIEW = 24,
  PDL_FIELD_ITERATIONS = 25,
  PDL_FIELD_AGGREGATE = 26,
  PDL_FIELD_SLEEP = 27,
  PDL_FIELD_DURATION = 28,
  PDL_FIELD_WIND = 29,           /* a joint's wind response */
  PDL_FIELD_WIND_DIRECTION = 30,
  PDL_FIELD_WIND_STRENGTH = 31,
  PDL_FIELD_GUSTINESS = 32,
  PDL_FIELD_GUST_FREQUENCY = 33,
  PDL_FIELD_CLOTH = 34,
  PDL_FIELD_COLUMNS = 35,
  PDL_FIELD_ROWS = 36,
  PDL_FIELD_PER_SIDE = 37,
  PDL_FIELD_WIDTH = 38,
  PDL_FIELD_HEIGHT = 39,
  PDL_FIELD_BLEND = 40,
  PDL_FIELD_SAG = 41,
  PDL_FIELD_PIN = 42,
  PDL_FIELD_POSITION = 43,
  PDL_FIELD_ROTATION = 44,
  PDL_FIELD_RIGID_HORIZONTALS = 45,
  /* pdl_World_Snapshot / pdl_World_Restore (status PDL_ERR_INVALID_ARGUMENT). For the per-tree
   * ones, `component` is the tree's index in the world (creation order). */
  PDL_FIELD_SNAPSHOT = 46,             /* the buffer: null or too small (value: its bytes, min = max: the bytes needed) */
  PDL_FIELD_SNAPSHOT_MAGIC = 47,       /* not a Pendula snapshot (value: the first 4 bytes as a little-endian u32) */
  PDL_FIELD_SNAPSHOT_VERSION = 48,     /* made by another ABI version (value: its version, min = max: this one) */
  PDL_FIELD_SNAPSHOT_CHECKSUM = 49,    /* damaged: the checksum does not match the contents */
  PDL_FIELD_SNAPSHOT_TREES = 50,       /* another tree count (value: the snapshot's, min = max: the world's) */
  PDL_FIELD_SNAPSHOT_TREE_ID = 51,     /* restoring into the world it was taken of, whose tree `component`
                                          is another tree now (value: its id then, min = max: the id now) */
  PDL_FIELD_SNAPSHOT_JOINT_COUNT = 52, /* tree `component` has another joint count (value: the snapshot's, min = max: the tree's) */
  PDL_FIELD_SNAPSHOT_STRUCTURE = 53,   /* tree `component` has other joints (parents, offsets or tails) */
  PDL_FIELD_SNAPSHOT_WORLD = 54,       /* other world settings (pdl_WorldDef) */
  PDL_FIELD_SNAPSHOT_STATE = 55,       /* a value no step produces (tree `component`, `joint`; -1: the world),
                                          in a buffer whose checksum matches: it was not made by pdl_World_Snapshot */
  PDL_FIELD_COUPLING = 56,
  PDL_FIELD_MAX_SUBSTEPS = 57,
  PDL_FIELD_COLLISION_RADIUS = 58,
  PDL_FIELD_COLLISION_MASK = 59,
  PDL_FIELD_COLLIDER = 60,
  PDL_FIELD_SHAPE = 61,
  PDL_FIELD_RADIUS = 62,
  PDL_FIELD_HALF_LENGTH = 63,
  PDL_FIELD_GROUP = 64,
  PDL_FIELD_SNAPSHOT_COLLIDERS = 65,  /* another collider count (component -1; value: the snapshot's, min = max:
                                         the world's), or collider `component` is another (shape, size,
                                         group or the joint it rides on) */
  PDL_FIELD_LIMIT_SWING = 66,
  PDL_FIELD_LIMIT_REST = 67,
  PDL_FIELD_TWIST_SETTLING_TIME = 68,
  PDL_FIELD_TWIST_DAMPING_RATIO = 69,
  PDL_FIELD_LIMIT_TWIST = 70,
  PDL_FIELD_TWIST = 71,  /* pdl_Tree_PerturbTwist's angle */
  PDL_FIELD_GRAVITY = 72,
  PDL_FIELD_FINE_STEPS = 73,
  PDL_FIELD_TREES = 74,          /* pdl_World_SetRootTransforms's tree array as a whole (count) */
  PDL_FIELD_SCOPE = 75,          /* pdl_ColliderDef.scope */
  PDL_FIELD_COUNT_
} pdl_Field;

/* The last failure of any entry point (the module is single-threaded). 40 bytes. */
typedef struct pdl_ErrorInfo {
  int32_t status;  /* pdl_Status */
  int32_t field;   /* pdl_Field */
  int32_t joint;   /* the joint at fault, -1 if none */
  int32_t component; /* the vector component at fault (0..3), -1 if none */
  double value;    /* the offending value (NaN when it was not a number) */
  double min;      /* the valid range, when the failure is a range: [min, max] */
  double max;
} pdl_ErrorInfo;

typedef enum pdl_Integrator {
  PDL_INTEGRATOR_EXACT = 0,  /* closed-form transition of the damped oscillator: exact at any h */
  PDL_INTEGRATOR_VERLET = 1  /* the paper's Verlet scheme, substepped so that w0 * h <= 0.5 */
} pdl_Integrator;

typedef enum pdl_Settling {
  PDL_SETTLING_EXACT = 0, /* w0 = T1(zeta) / Ts: the response really settles at Ts */
  PDL_SETTLING_PAPER = 1  /* the paper's eq. (1): zeta * w0 = -ln(tolerance) / Ts */
} pdl_Settling;

typedef enum pdl_TargetSpace {
  PDL_SPACE_WORLD = 0,  /* the target is the animated world direction (the paper) */
  PDL_SPACE_PARENT = 1  /* the animated local rotation rides on the parent's deviated frame */
} pdl_TargetSpace;

/* How a parent combines the pulls of several perturbed children in son pursuit. */
typedef enum pdl_Aggregate {
  PDL_AGGREGATE_SUM = 0,     /* the paper's default: every pull counts in full */
  PDL_AGGREGATE_AVERAGE = 1, /* the mean over the children that pulled this step */
  PDL_AGGREGATE_MASS = 2,    /* the mean weighted by the children's mass */
  PDL_AGGREGATE_WEIGHT = 3   /* the mean weighted by the children's weight (branch importance) */
} pdl_Aggregate;

/* How the joints of a tree compose (see the README, "Trees that settle on time"). */
typedef enum pdl_Coupling {
  PDL_COUPLING_TREE = 0, /* the whole tree settles by its largest settling time: the part of a joint's
                            error that its parent's motion drives follows critically damped (it cannot
                            resonate) and is faded out by that deadline */
  PDL_COUPLING_JOINT = 1 /* ABI 7's behaviour: father pursuit feeds each joint's own oscillator, so
                            underdamped chains resonate and settle many settling times late */
} pdl_Coupling;

/* World settings. Fill with pdl_DefaultWorldDef() and change what you need. 48 bytes. */
typedef struct pdl_WorldDef {
  double tolerance;   /* settling band as a fraction of the peak error, in [1e-4, 0.5]. Default 0.05. */
  double max_step;    /* s, in [1e-4, 1]: dt is split into equal substeps of at most this. Default 1/30. */
  int32_t integrator; /* pdl_Integrator. Default PDL_INTEGRATOR_EXACT. */
  int32_t settling;   /* pdl_Settling. Default PDL_SETTLING_EXACT. */
  int32_t iterations; /* son-pursuit passes per substep, in [1, 16]; 1 = the paper. Default 1. */
  int32_t aggregate;  /* pdl_Aggregate. Default PDL_AGGREGATE_SUM. */
  int32_t sleep;      /* 0 or 1: settled trees sleep (their output is the animation). Default 1. */
  int32_t coupling;   /* pdl_Coupling. Default PDL_COUPLING_TREE. */
  int32_t max_substeps; /* in [1, 10000]: the most substeps one pdl_World_Step takes, which bounds its
                           cost. A step that max_step would split into more takes this many longer
                           substeps instead (less accurate, still stable) and reports it in the
                           stats. Default 64 (never reached with the default max_step). */
  int32_t whole_substeps; /* 0 or 1: 1 turns off the fine steps of PDL_COUPLING_TREE (a joint that
                             would turn by more than 0.25 rad in a substep takes it in up to 64
                             finer steps, with its descendants, so that short bars under fast
                             parents do not pop): cheaper, and the trajectories of before them.
                             Default 0. */
} pdl_WorldDef;

/* Parameters of one joint, changeable at run time. Fill with pdl_DefaultJointParams(). 184 bytes. */
typedef struct pdl_JointParams {
  double settling_time; /* Ts, s, in [1e-3, 1e3]. Default 0.5. */
  double damping_ratio; /* zeta, in [1e-3, 1e3]; < 1 underdamped, 1 critical. Default 0.5. */
  double inertia;       /* lambda in [0, 1]; 0 = the paper's superimposed layer. Default 0. */
  double mass;          /* kg, in [1e-6, 1e6]. Default 1. */
  double weight;        /* branch importance for the 'weight' aggregate, in [0, 1e6]. Default 1. */
  double max_angle;     /* rad, in [0, pi - 0.01]: the swing error is clamped to it. Default pi - 0.01. */
  double wind;          /* response to the world's wind, in [0, 1e3]: 0 none, 1 the full acceleration. Default 1. */
  int32_t target_space; /* pdl_TargetSpace. Default PDL_SPACE_WORLD. */
  int32_t kinematic;    /* 0 or 1: pinned to the animation. Default 0. */
  double collision_radius; /* m, in [0, 1e3]: the mass point is a sphere and the bar a capsule of
                              this radius against the colliders. Default 0. */
  int32_t collision_mask;  /* bit g set: collides with the colliders of group g (0..31). Default -1
                              (every group); 0 collides with nothing. */
  int32_t reserved_;       /* 0; set by pdl_DefaultJointParams */
  double limit_swing[2];   /* rad, each in [1e-3, pi]: an anatomical limit, the half-angles of an
                              elliptical cone about the rest X and Z axes (the two swing angles)
                              that the bar stays in relative to the parent's output (in both target
                              spaces; maxAngle still bounds the error). pi, pi: none. Default pi, pi. */
  double limit_rest[4];    /* unit quaternion: the rest local rotation in the parent's output frame
                              that the cone is about (the bind pose; rotate it to offset the cone's
                              axis). Default identity. */
  double twist_settling_time; /* s, in [1e-3, 1e3], or 0: the swing's. The twist is a third degree of
                                 freedom about the bar's axis, driven by pdl_Tree_PerturbTwist (and
                                 by the adapter's off-axis hits). Default 0. */
  double twist_damping_ratio; /* in [1e-3, 1e3], or 0: the swing's. Default 0. */
  double limit_twist[2];      /* rad, min <= max in [-pi, pi]: the twist's range. Default -pi, pi. */
  double gravity[3];          /* m/s^2, world space, each within +-1e3: a constant acceleration of this
                                 joint's mass point (a spring bone's gravity), integrated as the wind
                                 is (a forcing term held over each substep, exact at any frame rate).
                                 The bar settles where the spring balances it: an error of about
                                 |g across the bar| / (w0^2 * tail length). A joint with gravity keeps
                                 its tree awake. Default 0, 0, 0 (none). */
} pdl_JointParams;

/* One joint of a new tree. Fill with pdl_DefaultJointDef(). 240 bytes. */
typedef struct pdl_JointDef {
  double offset[3];     /* m, position in the parent's frame (a root: in the root transform's frame) */
  double tail[3];       /* m, the pendulum bar in the joint's own frame; length >= 1e-6 */
  pdl_JointParams params;
  int32_t parent;       /* index of the parent joint, < this joint's index; -1 for a root */
  int32_t reserved_;    /* keeps the struct 8-byte aligned; set by pdl_DefaultJointDef */
} pdl_JointDef;

/* Version of this ABI (PDL_ABI_VERSION) and sizes of the def structs, checked by the loader. */
int32_t pdl_AbiVersion(void);
int32_t pdl_SizeOf(int32_t which); /* 0 WorldDef, 1 JointParams, 2 JointDef, 3 ErrorInfo, 4 ClothDef, 5 WindDef,
                                      6 ColliderDef */

/* The last failure; its status is PDL_OK after a successful call that clears it. */
const pdl_ErrorInfo* pdl_LastError(void);

/* Scratch memory for staging defs and vectors from JavaScript. */
void* pdl_Alloc(int32_t bytes);
void pdl_Free(void* ptr);
/* Bytes in use by the allocator (for leak checks). */
int32_t pdl_HeapInUse(void);
/* The stale-view guard, for development (off by default). On: a freed block (a destroyed tree's
 * arrays, say) is filled with NaN and held back from reuse, up to 16 MB and 1,024 blocks, oldest
 * released first, so a view kept past pdl_Tree_Destroy reads NaN and its writes never reach a
 * newer object. Off: releases what is held. pdl_HeapInUse does not count held blocks. */
void pdl_SetDebug(int32_t on);
/* With the guard on: how many held blocks were written since the last call (each write reported
 * once; a block released since counts too). Scans what is held: up to 16 MB. */
int32_t pdl_StaleWrites(void);

void pdl_DefaultWorldDef(pdl_WorldDef* def);
void pdl_DefaultJointParams(pdl_JointParams* params);
void pdl_DefaultJointDef(pdl_JointDef* def);

/* Spring gains per unit mass for settling time ts and damping ratio zeta: out[0] = w0 (rad/s),
 * out[1] = k = w0^2, out[2] = c = 2 zeta w0, out[3] = T1(zeta) (the unit-frequency settling time;
 * -ln(tolerance)/zeta in paper mode). settling is a pdl_Settling. */
pdl_Status pdl_Gains(double ts, double zeta, int32_t settling, double tolerance, double* out);

pdl_WorldId pdl_World_Create(const pdl_WorldDef* def);
pdl_Status pdl_World_Destroy(pdl_WorldId world); /* also destroys its trees */
pdl_Status pdl_World_Step(pdl_WorldId world, double dt); /* dt in (0, 1] s */
pdl_Status pdl_World_GetDef(pdl_WorldId world, pdl_WorldDef* out);
int32_t pdl_World_TreeCount(pdl_WorldId world); /* -1 for an invalid id */
/* Wind: an acceleration field acting on every mass point (times the joint's `wind` response),
 * integrated in the exact integrator as a forcing term held over each substep. The acceleration
 * is direction * strength * (1 + gustiness * n(x)), with n a smooth seeded noise in [-1, 1] of
 * x = t * gust_frequency shifted by the tree's root position: gusts travel downwind at 3 m/s and
 * vary across it over 1.5 m (so a cloth's chains flutter one after another). 48 bytes. */
typedef struct pdl_WindDef {
  double direction[3];   /* any non-zero vector (normalised), or all zero with strength 0 */
  double strength;       /* m/s^2, in [0, 1e3]. 0: no wind. */
  double gustiness;      /* in [0, 1]: 0 steady, 1 gusts from 0 to twice the strength */
  double gust_frequency; /* Hz, in [0, 100]: how fast gusts come and go */
} pdl_WindDef;
/* Sets (or, with strength 0, stops) the world's wind; wakes its trees. seed picks the gusts. */
pdl_Status pdl_World_SetWind(pdl_WorldId world, const pdl_WindDef* wind, uint32_t seed);
/* The wind acceleration at the world's current time (3, m/s^2), for drawing and tests. */
pdl_Status pdl_World_GetWindAcceleration(pdl_WorldId world, double* out);

/* A cloth sheet made of pendulum trees (the paper's section 4.2): `columns` vertical chains of
 * `rows` pendulums hang from the top edge; every vertical node carries a horizontal chain of
 * `per_side` pendulums toward each neighbouring vertical, splitting the spacing in per_side + 1;
 * each cloth vertex between two verticals is the weighted average of the mass points of the two
 * horizontal chains that reach it, weighted by closeness to their vertical father (weight
 * (1 - d)^blend, d the distance as a fraction of the spacing).
 * Each vertical chain with its horizontals is one tree, so a poked chain is simulated alone and
 * a settled one sleeps. Fill with pdl_DefaultClothDef(). 152 bytes. */
typedef enum pdl_Pin {
  PDL_PIN_EDGE = 0,    /* the whole top edge is pinned, straight */
  PDL_PIN_CORNERS = 1  /* pinned at the two top corners: the top edge hangs in a sag between them */
} pdl_Pin;
typedef struct pdl_ClothDef {
  double position[3];      /* m, world: the middle of the top edge. Default origin. */
  double rotation[4];      /* unit quaternion; turn it about +Y only (gravity stays -Y). Default identity. */
  double width, height;    /* m, in [1e-3, 1e3]. Default 2 x 1.5. */
  double settling_time[2]; /* s, at the top and at the bottom row (graded linearly). Default 0.9, 0.6. */
  double damping_ratio[2]; /* at the top and at the bottom row. Default 0.6, 0.45 (less whip down the chains). */
  double blend;            /* in [0.25, 4]: exponent of the blend weights. Default 1. */
  double sag;              /* in [0, 1]: depth of the sag of the top edge (corners), fraction of the width. Default 0.08. */
  double inertia;          /* in [0, 1]: of every pendulum (1: the sheet trails a moving rod). Default 0. */
  int32_t columns;         /* vertical chains, in [2, 256]. Default 16. */
  int32_t rows;            /* pendulums per vertical chain, in [1, 256]. Default 20. */
  int32_t per_side;        /* horizontal pendulums toward each neighbour, in [1, 8]. Default 2. */
  int32_t pin;             /* pdl_Pin. Default PDL_PIN_EDGE. */
  int32_t rigid_horizontals; /* 1: the horizontals ride their vertical rigidly (kinematic, 'parent'
                              * space); 0: they swing as world-space pendulums. Default 1. */
  int32_t reserved_;       /* set by pdl_DefaultClothDef */
} pdl_ClothDef;
void pdl_DefaultClothDef(pdl_ClothDef* def);
/* Builds the sheet's trees in the world; tree_ids receives the `columns` tree ids (may be null).
 * Returns 0 on failure. */
pdl_ClothId pdl_World_AddCloth(pdl_WorldId world, const pdl_ClothDef* def, pdl_TreeId* tree_ids);
pdl_Status pdl_Cloth_Destroy(pdl_ClothId cloth); /* also destroys its trees */
/* Moves the rod the sheet hangs from: every tree's root transform. */
pdl_Status pdl_Cloth_SetTransform(pdl_ClothId cloth, const double* position, const double* rotation);
/* Recomputes vertices, normals and the stretch from the trees (after pdl_World_Step). */
pdl_Status pdl_Cloth_Update(pdl_ClothId cloth);
/* out[0] vertex columns, out[1] vertex rows, out[2] pendulums, out[3] active (awake) chains. */
pdl_Status pdl_Cloth_GetInfo(pdl_ClothId cloth, int32_t* out);
/* The largest relative edge stretch of the last update (0.02 = 2%), or -1 for an invalid id. */
double pdl_Cloth_Stretch(pdl_ClothId cloth);
/* 0: vertices (3 per vertex, m, world), 1: normals (3 per vertex), row-major from the top-left. */
float* pdl_Cloth_GetView(pdl_ClothId cloth, int32_t view);

/* Work of the last step, 6 values: out[0] joints integrated (summed over substeps), out[1] trees
 * awake, out[2] trees asleep, out[3] substeps taken, out[4] substeps max_step asked for (more than
 * out[3] when max_substeps bounded the step), out[5] joints in contact with a collider during the
 * step (the most at any substep). For tests and profiling. */
pdl_Status pdl_World_GetStats(pdl_WorldId world, int32_t* out);

/* Colliders keep the joints out of (or, the inside shapes, within) a volume. A joint collides with
 * the colliders whose group is set in its collision_mask: its mass point as a sphere and its bar
 * as a capsule of its collision_radius. Penetration is a push, as pdl_Tree_Perturb's, applied at
 * the end of the substep it is found in: son pursuit carries it to the ancestors, father pursuit to
 * the children, the joint is held on the surface while the contact lasts (the rate into the
 * surface is dropped: contacts add no energy), and a tree whose collider left returns and settles
 * as after a push. A collider moving fast relative to a tree makes that tree take more substeps
 * (at most max_substeps), so that it moves at most half its radius per substep, and a mass point
 * that would cross a sphere or capsule within a substep stops where it enters it. */
typedef enum pdl_Shape {
  PDL_SHAPE_SPHERE = 0,         /* radius about the origin */
  PDL_SHAPE_CAPSULE = 1,        /* radius about the segment from -half_length to +half_length on local Y */
  PDL_SHAPE_PLANE = 2,          /* the half-space below the plane through the origin, normal +Y */
  PDL_SHAPE_INSIDE_SPHERE = 3,  /* the joints stay inside the sphere */
  PDL_SHAPE_INSIDE_CAPSULE = 4  /* the joints' mass points stay inside the capsule */
} pdl_Shape;
/* Which trees a collider meets (pdl_ColliderDef.scope). */
typedef enum pdl_Scope {
  PDL_SCOPE_WORLD = 0,  /* every tree of its world whose collision mask holds its group */
  PDL_SCOPE_TREE = 1    /* only the tree it rides on (an avatar's colliders, for its own hair and
                           skirt: avatars in one world do not meet each other's, and a tree's step
                           looks at its own colliders only, not at every collider of the world) */
} pdl_Scope;
/* A collider. Fill with pdl_DefaultColliderDef(). 96 bytes. */
typedef struct pdl_ColliderDef {
  double position[3];  /* m: in the world, or (tree != 0) in the joint's output frame at its anchor. Default 0. */
  double rotation[4];  /* unit quaternion, the shape's frame in the same. Default identity. */
  double radius;       /* m, in [0, 1e3] (sphere, capsule; inside shapes: > 0). Default 0.1. */
  double half_length;  /* m, in [0, 1e3], the capsule's. Default 0. */
  int32_t shape;       /* pdl_Shape. Default PDL_SHAPE_SPHERE. */
  int32_t group;       /* in [0, 31]. Default 0. */
  pdl_TreeId tree;     /* 0: a world collider, moved by pdl_Collider_SetTransform; else it rides on `joint`
                          of this tree (of the same world): on the joint's output, so a reacting arm
                          pushes hair. It never collides with that joint or its ancestors. Trees that
                          carry colliders step first, so other trees meet a rider where its joint is
                          after the step; a carrier meets another carrier's riders one step late. */
  int32_t joint;       /* with tree: the joint. Default -1. */
  int32_t scope;       /* pdl_Scope; PDL_SCOPE_TREE needs a tree. Default PDL_SCOPE_WORLD. */
  int32_t reserved;    /* 0 */
} pdl_ColliderDef;
void pdl_DefaultColliderDef(pdl_ColliderDef* def);
/* Returns 0 on failure. A collider goes with its world, and with the tree it rides on. */
pdl_ColliderId pdl_World_AddCollider(pdl_WorldId world, const pdl_ColliderDef* def);
pdl_Status pdl_Collider_Destroy(pdl_ColliderId collider);
/* This frame's transform: of a world collider in the world, of a riding one in its joint's frame.
 * The next step moves it there from where it was, sweeping the trees it passes. */
pdl_Status pdl_Collider_SetTransform(pdl_ColliderId collider, const double* position, const double* rotation);
/* The same, with no sweep: the next step starts it there (a respawn, a ball picked up again). */
pdl_Status pdl_Collider_Teleport(pdl_ColliderId collider, const double* position, const double* rotation);

/* A tree of count joints, parents first. root_position (3) and root_rotation (4) may be null
 * (origin, identity). Returns 0 on failure. */
pdl_TreeId pdl_World_AddTree(pdl_WorldId world, const pdl_JointDef* joints, int32_t count,
                             const double* root_position, const double* root_rotation);
pdl_Status pdl_Tree_Destroy(pdl_TreeId tree);
int32_t pdl_Tree_JointCount(pdl_TreeId tree); /* -1 for an invalid id */

/* The root transform of this frame: position (3, m) and rotation (4, unit quaternion). */
pdl_Status pdl_Tree_SetRootTransform(pdl_TreeId tree, const double* position, const double* rotation);
/* The root transforms of count trees of world in one call (a crowd pays one crossing, not one
 * per tree): transforms holds 7 doubles per tree, its position (3, m) then its rotation (4, unit
 * quaternion), as pdl_Tree_SetRootTransform takes them. All or nothing: a tree that is unknown or
 * of another world (PDL_ERR_INVALID_HANDLE, field tree), or a transform that pdl_Tree_SetRootTransform
 * would refuse, sets none; the error's joint is the entry's index. count 0 sets nothing; count
 * must be in [0, 1e6] (field trees). */
pdl_Status pdl_World_SetRootTransforms(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const double* transforms);
/* A frame's inputs of count trees of world from one block (a worker of a pool copies its trees'
 * buffers in at once): tree k's animated local rotations (4n floats) then offsets (3n) at
 * inputs + at[2k], its root transform (7 doubles, as pdl_World_SetRootTransforms takes them) at
 * roots + at[2k + 1]; either array may be null (that part is not set, not both). The same checks as
 * pdl_World_SetRootTransforms (all or nothing; a negative offset: field trees); the rotations and
 * offsets are taken as their views' are. */
pdl_Status pdl_World_SetInputs(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const int32_t* at,
                               const float* inputs, const double* roots);
/* The outputs of count trees of world into one block: tree k's output rotations (4n floats), tail
 * positions (3n) and joint positions (3n) at outputs + at[k]. All or nothing, as above. */
pdl_Status pdl_World_GetOutputs(pdl_WorldId world, const pdl_TreeId* trees, int32_t count, const int32_t* at, float* outputs);
/* The inertial frame of this frame (world; default: the world itself, the origin and identity):
 * inertia holds each mass point still in this frame instead of in the world, so its motion drags
 * nothing (a VRM spring's `center`). Its motion is spread over the step's substeps as the root's
 * is. teleport != 0: the frame is put there with no motion (choosing another frame). Validated as
 * the root transform is (fields position and rotation). */
pdl_Status pdl_Tree_SetInertialFrame(pdl_TreeId tree, const double* position, const double* rotation, int32_t teleport);
/* Displaces the mass point of joint by displacement (3, m, world space), from the next step on,
 * spread evenly over duration seconds of steps (0: all at the next step). A push given while
 * another is under way on the same joint adds its displacement (the sum saturating at 1e6 m per
 * component) and takes the longer time left. */
pdl_Status pdl_Tree_Perturb(pdl_TreeId tree, int32_t joint, const double* displacement, double duration);
/* Twists joint's bar about its own axis by angle (rad, within +-pi), from the next step on, spread
 * over duration seconds as pdl_Tree_Perturb's displacement (twists under way add up, saturating at
 * +-2 pi); the twist then springs back with the joint's twist settling time and damping. */
pdl_Status pdl_Tree_PerturbTwist(pdl_TreeId tree, int32_t joint, double angle, double duration);
/* Moves the root to a new transform, carrying the inertia memory along rigidly: no reaction.
 * Errors, rates and pushes under way are kept. */
pdl_Status pdl_Tree_Teleport(pdl_TreeId tree, const double* position, const double* rotation);
/* Ends every reaction at once (a cut, a respawn, a new animation): errors, rates, twists and
 * pushes under way become zero and the output is the animation; the next step takes its pose as
 * the previous one, so inertia does not react to the jump. Parameters and colliders are kept. */
pdl_Status pdl_Tree_Reset(pdl_TreeId tree);
/* Per-tree overrides of the world's son-pursuit settings: iterations in [1, 16] and a
 * pdl_Aggregate, or -1 for the world's. */
pdl_Status pdl_Tree_SetOptions(pdl_TreeId tree, int32_t iterations, int32_t aggregate);
/* Seconds until every error of joint (-1: of the whole tree) stays within the band (tolerance
 * times the tree's peak error since it last rested), from the closed-form response if nothing
 * else happens: 0 when settled. Negative on failure (see pdl_LastError). */
double pdl_Tree_SettleTime(pdl_TreeId tree, int32_t joint);
/* 1 while the tree sleeps, 0 awake, -1 for an invalid id. */
int32_t pdl_Tree_IsSleeping(pdl_TreeId tree);
pdl_Status pdl_Tree_GetJointParams(pdl_TreeId tree, int32_t joint, pdl_JointParams* out);
/* Takes effect at the next step; the error and its rate are kept. */
pdl_Status pdl_Tree_SetJointParams(pdl_TreeId tree, int32_t joint, const pdl_JointParams* params);

/* Flat per-tree arrays, valid until the tree is destroyed (their address never changes; only the
 * JavaScript views over them need re-creating after memory growth). */
typedef enum pdl_View {
  PDL_VIEW_LOCAL_ROTATIONS = 0,  /* in,  4 per joint: the animated local rotation (x, y, z, w) */
  PDL_VIEW_OUTPUT_ROTATIONS = 1, /* out, 4 per joint: the deviated local rotation */
  PDL_VIEW_TAIL_POSITIONS = 2,   /* out, 3 per joint: world position of the mass point, m */
  PDL_VIEW_JOINT_POSITIONS = 3,  /* out, 3 per joint: world position of the joint (the anchor), m */
  PDL_VIEW_ERRORS = 4,           /* out, 2 per joint: swing error (a, b) in the target frame, rad */
  PDL_VIEW_RATES = 5,            /* out, 2 per joint: its rate, rad/s */
  PDL_VIEW_TARGET_POSITIONS = 6, /* out, 3 per joint: where the mass point would be on its target
                                    direction (zero error), from the deviated anchor, m, world;
                                    filled on demand by pdl_Tree_UpdateTargets (debug drawing) */
  PDL_VIEW_TWISTS = 7,           /* out, 2 per joint: the twist about the bar's axis, rad, and its rate, rad/s */
  PDL_VIEW_CONTACTS = 8,         /* out, 3 per joint: how far the colliders pushed its mass point or bar
                                    out during the last step (summed over its substeps), m, world;
                                    zero where it touched none (a restored tree: until it steps) */
  PDL_VIEW_LOCAL_OFFSETS = 9,    /* in,  3 per joint: the animated offset, m, in the parent's frame
                                    (the root's: in the root frame), the defined offset at creation;
                                    write it for an animated translation (a hips' bob): it moves the
                                    joint's anchor as local rotations turn it, felt through inertia
                                    and spread over the substeps as they are. A non-finite value or
                                    one beyond 1e6 m is taken as the defined offset. */
  PDL_VIEW_COUNT_
} pdl_View;
float* pdl_Tree_GetView(pdl_TreeId tree, int32_t view); /* null for an invalid id or view */
/* Fills the PDL_VIEW_TARGET_POSITIONS view from the current pose (the step does not: only debug
 * drawing reads it). Its values are those of the joint positions plus each bar's length along its
 * target direction (the tail positions where the error is zero). */
pdl_Status pdl_Tree_UpdateTargets(pdl_TreeId tree);

/* Snapshot and restore: the whole simulation state of a world as bytes (per tree: errors, rates,
 * pushes under way, inertia memory, the last and current animation inputs, root and previous root
 * transforms, sleep, peak, son-pursuit overrides, joint parameters and the outputs; per world:
 * time, wind and stats), with a header (magic, ABI version, size, tree ids and joint counts, a
 * checksum). Stepping after a restore gives bit-identical results to stepping the world the
 * snapshot was taken of from that point. Cloths are covered: their chains are trees of the world
 * (call pdl_Cloth_Update after a restore, as after a step, to recompute their vertices; the rod
 * transform of pdl_Cloth_SetTransform is not part of the snapshot, its trees' roots are).
 * Restore needs the same world structure: the same world settings and the same trees in the same
 * order with the same joints (parents, offsets, tails); restoring into the world the snapshot
 * was taken of also needs the same tree ids (a tree destroyed and re-added is another tree);
 * another world built the same way (another instance, a copy) takes it in creation order.
 * Nothing is created or destroyed: every id and every view stays valid. A snapshot of another
 * structure or version, truncated or damaged, fails with PDL_ERR_INVALID_ARGUMENT and a
 * PDL_FIELD_SNAPSHOT_* field, and leaves the world unchanged. The bytes are little-endian and
 * the same natively and in WASM. */
int32_t pdl_World_SnapshotSize(pdl_WorldId world); /* bytes, or -1 for an invalid id */
/* Writes the snapshot into out (at least pdl_World_SnapshotSize bytes, any alignment). */
pdl_Status pdl_World_Snapshot(pdl_WorldId world, void* out, int32_t bytes);
/* bytes may exceed the snapshot's size (the rest is ignored). */
pdl_Status pdl_World_Restore(pdl_WorldId world, const void* in, int32_t bytes);

#ifdef __cplusplus
}
#endif

#endif /* PENDULA_PENDULA_H */
