import type { Tree } from './world.js';
/** An object with numeric `x`, `y`, `z`: three.js's `Vector3`, or any `{ x, y, z }`. */
export interface XYZ { readonly x: number; readonly y: number; readonly z: number }
/** An object with numeric `x`, `y`, `z`, `w`: three.js's `Quaternion`, or any `{ x, y, z, w }`. */
export interface XYZW extends XYZ { readonly w: number }
/**
 * A 3-vector: an array, a typed array or any array-like of 3 numbers [x, y, z], or an
 * `{ x, y, z }` object such as three.js's `Vector3`. Read in place: passing one allocates nothing.
 */
export type Vec3 = ArrayLike<number> | XYZ;
/** A unit quaternion [x, y, z, w] (three.js order): an array-like of 4 numbers, or an `{ x, y, z, w }` object such as `Quaternion`. */
export type Quat = ArrayLike<number> | XYZW;

/** How each swing component is integrated over a step. */
export type Integrator = 'exact' | 'verlet';
/** How settling time and damping ratio become a natural frequency. */
export type SettlingMode = 'exact' | 'paper';
/** The frame a joint's target direction is taken in. */
export type TargetSpace = 'world' | 'parent';
/**
 * How a parent combines the pulls of several perturbed children (son pursuit): `'sum'` (the
 * paper's choice: every pull counts in full), `'average'` (the mean over the children that
 * pulled), `'mass'` and `'weight'` (means weighted by the children's `mass` or `weight`).
 */
export type Aggregate = 'sum' | 'average' | 'mass' | 'weight';

/** Options of `pendula.createWorld()`. Fixed for the world's life. */
export interface WorldOptions {
  /**
   * `'exact'`: the closed-form transition of the damped oscillator over each step, exact and
   * stable at any frame rate. `'verlet'`: the paper's Verlet scheme (substepped so that
   * w0·h ≤ 0.5), kept for fidelity and comparison.
   * @default 'exact'
   */
  integrator?: Integrator;
  /**
   * `'exact'`: w0 = T1(ζ)/Ts, where T1 is the true settling time of the unit-frequency step
   * response: the error really stays inside the band after Ts, for any ζ. `'paper'`: the paper's
   * eq. (1), ζ·w0 = −ln(tolerance)/Ts, the envelope of the underdamped response (58% late at
   * ζ = 1, 32% early at ζ = 0.7). Note that T1(ζ) jumps where a lobe of the response crosses the
   * band (by 35% near ζ = 0.69, 26% near 0.43, 20% near 0.30): a live damping slider in exact mode
   * changes the frequency in steps there; paper mode is continuous.
   * @default 'exact'
   */
  settling?: SettlingMode;
  /**
   * The settling band, as a fraction of the peak error, in [1e-4, 0.5].
   * @default 0.05
   */
  tolerance?: number;
  /**
   * Longest substep, s, in [1e-4, 1]: `step(dt)` splits dt into equal substeps of at most this.
   * @default 1/30
   */
  maxStep?: number;
  /**
   * The most substeps one `step(dt)` takes, in [1, 10000]: a bound on its cost (about joints x
   * substeps). A step that `maxStep` would split into more takes this many longer substeps instead:
   * less accurate, still stable, and `world.stats()` reports it (`requestedSubsteps > substeps`).
   * The default is never reached with the default `maxStep` (dt ≤ 1 s is at most 30 substeps).
   * @default 64
   */
  maxSubsteps?: number;
  /**
   * Son-pursuit passes per substep, in [1, 16]: 1 is the paper (one backward FABRIK pass); more
   * bring a pushed mass point closer to where the push aims. Trees may override it.
   * @default 1
   */
  iterations?: number;
  /** How parents combine their children's pulls; trees may override it. @default 'sum' */
  aggregate?: Aggregate;
  /**
   * Settled trees sleep: their output is the animation and a step costs them no integration.
   * Turn off to watch every step (tests). @default true
   */
  sleep?: boolean;
  /**
   * How the joints of a tree compose. `'tree'`: the whole tree settles by its deadline, the
   * largest `settlingTime` of its free joints, counted from the last push (and from the last
   * root or animation motion felt through inertia, and the last wind): the part of each joint's
   * error that its parent's motion drives (father pursuit) follows critically damped, so a chain
   * never amplifies a push, and fades out smoothly over the second half of the deadline. A root,
   * or a joint under a kinematic parent, moves exactly as a lone pendulum. `'joint'`: ABI 7's
   * behaviour, each joint's own spring takes its father pursuit, so underdamped chains resonate
   * (a 20-joint rope at ζ = 0.3 hit at the top: 20x the push, settled after 13.7 Ts; see
   * https://github.com/pendula/pendula/blob/main/docs/model.md#trees-that-settle-on-time).
   * @default 'tree'
   */
  coupling?: Coupling;
  /**
   * Under `coupling: 'tree'`, a joint that would turn by more than 0.25 rad in a substep takes it
   * in up to 64 finer steps, with its descendants, its parent's motion over the substep
   * interpolated, so that short bars under fast parents (fingers under a hand hit hard, tentacle
   * tips, an underdamped rope under its pushed top) do not pop: at 30 and 60 Hz no frame turns a
   * joint more than 1.25x the 7,200 Hz motion's turn plus 0.05 rad. `false` takes every substep whole:
   * cheaper where trees are hit hard (the fine steps cost the character benchmark about 1.2x its
   * instructions), with pops of up to 0.3 rad at 60 Hz and 0.7 at 30 Hz (see
   * https://github.com/pendula/pendula/blob/main/docs/model.md#trees-that-settle-on-time).
   * @default true
   */
  fineSteps?: boolean;
  /**
   * The longest frame, s, in (0, 1]: `step(dt)` with a longer dt steps this instead, so the
   * first frame after a tab switch, a breakpoint or a load (a raw `THREE.Clock` gives 1.35 s)
   * does not swing every pendulum through a second of unseen motion. The simulation then runs
   * behind the wall clock by the difference, as games clamp their frame time.
   * @default 0.1
   */
  maxDelta?: number;
}

/** How the joints of a tree compose: see {@link WorldOptions.coupling}. */
export type Coupling = 'tree' | 'joint';

/**
 * The world's wind: an acceleration `direction · strength · (1 + gustiness · n(x))` on every mass
 * point (times each joint's `wind` response), with n a smooth seeded noise in [-1, 1] of
 * x = t · gustFrequency, shifted by where the tree's root is: gusts travel downwind at 3 m/s and
 * vary across the wind over 1.5 m, so the chains of a cloth or a row of ropes flutter one after
 * another instead of moving as one plate. Integrated exactly as a forcing held over each substep.
 */
export interface WindOptions {
  /** Where it blows, any non-zero vector. @default [1, 0, 0] */
  direction?: Vec3;
  /** m/s², in [0, 1e3]; 0 stops the wind. */
  strength: number;
  /** In [0, 1]: 0 steady, 1 gusts between calm and twice the strength. @default 0.5 */
  gustiness?: number;
  /** Hz, in [0, 100]: how fast gusts come and go. @default 0.5 */
  gustFrequency?: number;
  /** Picks the gusts (same seed, same gusts). @default 1 */
  seed?: number;
}

/** Options of `tree.perturb()`. */
export interface PerturbOptions {
  /**
   * Seconds over which the displacement is spread evenly (a push instead of a jump), in [0, 60].
   * @default 0
   */
  duration?: number;
  /**
   * A twist of the joint's bar about its own axis, rad, within ±π, spread like the displacement
   * (twists under way add up, saturating at ±2π). @default 0
   */
  twist?: number;
}

/** Work done by the last `world.step()`, for tests and profiling. */
export interface StepStats {
  /** Joint integrations, summed over substeps (a sleeping tree adds none). */
  integratedJoints: number;
  /** Trees awake after the step. */
  awakeTrees: number;
  /** Trees asleep after the step. */
  sleepingTrees: number;
  /** Substeps the step was split into. */
  substeps: number;
  /**
   * Substeps `maxStep` asked for. More than `substeps` when the world's `maxSubsteps` bounded the
   * step: its substeps were longer than `maxStep`.
   */
  requestedSubsteps: number;
  /** Joints in contact with a collider during the step (the most at any substep). */
  contacts: number;
}

/**
 * A collider's shape: `'sphere'` (radius about its origin), `'capsule'` (radius about the segment
 * from −halfLength to +halfLength on its local Y), `'plane'` (the half-space below its local XZ
 * plane: normal +Y), and `'insideSphere'`, `'insideCapsule'` (the joints stay inside).
 */
export type ColliderShape = 'sphere' | 'capsule' | 'plane' | 'insideSphere' | 'insideCapsule';

/** Options of `world.addCollider()`. */
export interface ColliderOptions {
  /** @default 'sphere' */
  shape?: ColliderShape;
  /** m, in [0, 1e3] (the inside shapes: > 0). @default 0.1 */
  radius?: number;
  /** The capsule's half length, m, in [0, 1e3]. @default 0 */
  halfLength?: number;
  /**
   * m: in the world (a world collider), or, riding on a joint, in the joint's output frame at its
   * anchor. @default [0, 0, 0]
   */
  position?: Vec3;
  /** Unit quaternion [x, y, z, w], the shape's frame in the same. @default [0, 0, 0, 1] */
  rotation?: Quat;
  /** The collider's group, an integer in [0, 31]: joints collide with the groups in their mask. @default 0 */
  group?: number;
  /**
   * Rides on `joint` of this tree (of the same world): it follows the joint's output, so a reacting
   * arm pushes hair. It never collides with that joint or its ancestors. Trees that carry
   * colliders step first, so other trees meet it where its joint is after the step (a carrier
   * meets another carrier's riders one step late).
   */
  tree?: Tree;
  /** With `tree`: the joint it rides on. */
  joint?: number;
  /**
   * Which trees it meets: `'world'`, every tree of the world whose `collisionMask` holds its
   * group; `'tree'` (with `tree`), only the tree it rides on: an avatar's colliders for its own
   * hair and skirt, so that avatars in one world do not meet each other's colliders, and a tree's
   * step looks only at its own instead of at every collider of the world. @default 'world'
   */
  scope?: ColliderScope;
}

/** Which trees a collider meets (`ColliderOptions.scope`). */
export type ColliderScope = 'world' | 'tree';

/** Parameters of one joint; every field may change at run time with `tree.setJointParams`. */
export interface JointParams {
  /** Settling time Ts, s, in [1e-3, 1e3]: the reaction lasts this long. @default 0.5 */
  settlingTime?: number;
  /** Damping ratio ζ in [1e-3, 1e3]: < 1 underdamped (overshoots), 1 critical. @default 0.5 */
  dampingRatio?: number;
  /**
   * λ in [0, 1]: how much the mass point keeps its world position when its anchor moves. 0 is
   * the paper's superimposed layer: only the deviation part of the parent's motion counts, so
   * pure animation induces no error. 1 keeps it in place like a spring bone (hair lags when the
   * character runs; a root reacts to the root transform's motion too). @default 0
   */
  inertia?: number;
  /** Mass, kg, in [1e-6, 1e6]: weighs this joint's pull in the parent's 'mass' aggregate. @default 1 */
  mass?: number;
  /** Branch importance in [0, 1e6]: weighs this joint's pull in the 'weight' aggregate. @default 1 */
  weight?: number;
  /** Largest swing error, rad, in [0, π − 0.01]. @default π − 0.01 */
  maxAngle?: number;
  /** Response to the world's wind, in [0, 1e3]: 0 ignores it, 1 takes its full acceleration. @default 1 */
  wind?: number;
  /**
   * `'world'` (the paper): the target is the animated world direction. `'parent'`: the animated
   * local rotation rides on the parent's deviated frame. The same for a root. @default 'world'
   */
  targetSpace?: TargetSpace;
  /** Pinned to the animation: no error; a fixed anchor that absorbs its children's pulls. @default false */
  kinematic?: boolean;
  /**
   * Collision radius, m, in [0, 1e3]: against the world's colliders the mass point is a sphere and
   * the bar a capsule of this radius. @default 0
   */
  collisionRadius?: number;
  /**
   * The collider groups (0..31) this joint collides with, as bits: bit g set collides with group g.
   * -1 (or 0xffffffff) is every group, 0 none. A kinematic joint never collides. @default -1
   */
  collisionMask?: number;
  /**
   * An anatomical limit, rad, each in [1e-3, π]: the half-angles of an elliptical cone, about the
   * rest X and Z axes (the two swing angles), that the bar stays in relative to the parent's
   * output, in both target spaces (`maxAngle` still bounds the error). A push past it is stopped
   * at its edge (the outward rate is dropped). [π, π]: none. @default [π, π]
   */
  limitSwing?: readonly [number, number];
  /**
   * The rest local rotation, in the parent's output frame, that the cone is about: the bind pose
   * (`PendulumRig` sets each bone's). Turn it to offset the cone's axis. @default [0, 0, 0, 1]
   */
  limitRest?: Quat;
  /**
   * The twist's settling time, s, in [1e-3, 1e3], or 0 for the swing's `settlingTime`. The twist is
   * a third degree of freedom about the bar's own axis, pushed by `perturb(..., { twist })` and by
   * the adapter's off-axis hits. @default 0
   */
  twistSettlingTime?: number;
  /** The twist's damping ratio, in [1e-3, 1e3], or 0 for the swing's. @default 0 */
  twistDampingRatio?: number;
  /** The twist's range [min, max], rad, within [-π, π]: an inelastic stop. @default [-π, π] */
  limitTwist?: readonly [number, number];
  /**
   * A constant acceleration of this joint's mass point, m/s², world space, each component within
   * ±1e3: a spring bone's gravity (VRM's `gravityPower` along `gravityDir`). It is integrated as
   * the wind is (a forcing term held over each substep: the same trajectory at any frame rate),
   * and the bar settles where its spring balances it, an error of about |g across the bar| /
   * (w0² · bar length) from the target. A free joint with gravity keeps its tree awake (it never
   * sleeps), and as `settleTime()` and `isSettled()` measure the error from the target, which rests
   * at that sag, such a tree may never read as settled. Kinematic joints ignore it. @default [0, 0, 0]
   */
  gravity?: Vec3;
}

/** One joint of a new tree. */
export interface JointDef extends JointParams {
  /** Index of the parent joint, given before this one; -1 for a root. */
  parent: number;
  /** Position in the parent's frame (a root: in the root transform's frame), m. @default [0, 0, 0] */
  offset?: Vec3;
  /**
   * The pendulum bar in the joint's own frame, m (direction times length, length ≥ 1e-6): for a
   * joint with children, the offset of its primary child; for a leaf, a virtual tail.
   */
  tail: Vec3;
}

/** A new tree: its joints (parents first) and its root transform. */
export interface TreeDef {
  joints: readonly JointDef[];
  /** World position of the root frame, m. @default [0, 0, 0] */
  rootPosition?: Vec3;
  /** World rotation of the root frame, unit quaternion [x, y, z, w]. @default [0, 0, 0, 1] */
  rootRotation?: Quat;
  /** Son-pursuit passes for this tree, in [1, 16]. @default the world's */
  iterations?: number;
  /** How this tree's parents combine their children's pulls. @default the world's */
  aggregate?: Aggregate;
}

/** Spring gains per unit mass (multiply k and c by the mass for forces). */
export interface Gains {
  /** Natural frequency w0, rad/s. */
  w0: number;
  /** Stiffness k = w0², 1/s². */
  k: number;
  /** Damping c = 2ζ·w0, 1/s. */
  c: number;
  /** Settling time of the unit-frequency response, T1 = w0·Ts (dimensionless). */
  unitSettlingTime: number;
}

/** Options of `pendula.gains()`. */
export interface GainsOptions {
  /** @default 'exact' */
  settling?: SettlingMode;
  /** @default 0.05 */
  tolerance?: number;
}

/**
 * Every joint parameter, as `tree.getJointParams()` returns it: `limitRest` is an array
 * `[x, y, z, w]` (a parameter may be given as a `Quaternion`; it is read back as numbers).
 */
export type ResolvedJointParams = Required<Omit<JointParams, 'limitRest'>> & { limitRest: readonly [number, number, number, number] };

/**
 * The defaults of every joint parameter (the choices where the paper is silent are explained in
 * https://github.com/pendula/pendula/blob/main/README.md#parameters).
 */
export const DEFAULT_JOINT_PARAMS: Readonly<ResolvedJointParams> = Object.freeze({
  settlingTime: 0.5,
  dampingRatio: 0.5,
  inertia: 0,
  mass: 1,
  weight: 1,
  maxAngle: Math.PI - 0.01,
  wind: 1,
  targetSpace: 'world',
  kinematic: false,
  collisionRadius: 0,
  collisionMask: -1,
  limitSwing: Object.freeze([Math.PI, Math.PI]) as readonly [number, number],
  limitRest: Object.freeze([0, 0, 0, 1]) as readonly [number, number, number, number],
  twistSettlingTime: 0,
  twistDampingRatio: 0,
  limitTwist: Object.freeze([-Math.PI, Math.PI]) as readonly [number, number],
  gravity: Object.freeze([0, 0, 0]) as Vec3,
});

/** The defaults of the world options. */
export const DEFAULT_WORLD_OPTIONS: Readonly<Required<WorldOptions>> = Object.freeze({
  integrator: 'exact',
  settling: 'exact',
  tolerance: 0.05,
  maxStep: 1 / 30,
  maxSubsteps: 64,
  iterations: 1,
  aggregate: 'sum',
  sleep: true,
  coupling: 'tree',
  fineSteps: true,
  maxDelta: 0.1,
});
