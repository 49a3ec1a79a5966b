import { BufferAttribute, BufferGeometry, Line, LineBasicMaterial, type Material } from 'three';
import { PendulaError, type JointDef, type Tree, type Vec3, type World } from '@pendula/core';
import { checkOptionsObject, checkWorld, numberOption, readVector } from './validate.js';

/** Options of {@link createRope}. */
export interface RopeOptions {
  /** The world the rope's pendulums live in (required). */
  world: World;
  /** Number of segments (pendulums), an integer in [1, 4096]. @default 12 */
  segments?: number;
  /** Total length, world units (m), > 0. Each segment is `length / segments`. @default 1.2 */
  length?: number;
  /** World position of the anchor (the rope's top), m. @default [0, 0, 0] */
  anchor?: Vec3;
  /** Settling time of the bottom segment, s (see `stiffenTop`). @default 1.0 */
  settlingTime?: number;
  /** Damping ratio of every segment (< 1 swings past the vertical). @default 0.3 */
  dampingRatio?: number;
  /**
   * How much each segment's mass point keeps its world position when the anchor moves, in the
   * range [0, 1]. 1 trails a moving anchor like a real rope; 0 hangs rigidly from it and only
   * reacts to pushes. @default 1
   */
  inertia?: number;
  /**
   * Grade the settling times, quicker near the anchor: segment i (0 at the anchor) gets
   * `settlingTime · top^(1 − i / (segments − 1))`, from `top · settlingTime` at the anchor to
   * `settlingTime` at the tip. `true` is top = 0.25, a number in (0, 1] is top, `false` gives
   * every segment `settlingTime`. Identical underdamped segments resonate down the chain (each
   * is driven by its parent at its own frequency): a 12-segment rope stopped after 1 m/s is
   * within 1 mm of vertical 9.8 s later with `false`, 3.4 s later with `true` (Ts = 1 s).
   * @default true
   */
  stiffenTop?: boolean | number;
  /** Largest swing of a segment from the vertical, rad, in [0, π − 0.01]. @default π − 0.01 */
  maxAngle?: number;
}

const IDENTITY: readonly number[] = [0, 0, 0, 1];
const ROPE_KEYS = ['world', 'segments', 'length', 'anchor', 'settlingTime', 'dampingRatio', 'inertia', 'stiffenTop', 'maxAngle'] as const;

function ropeError(message: string, field: string, value: unknown): PendulaError {
  return new PendulaError('INVALID_ARGUMENT', `createRope: ${message}`, field, value);
}

/**
 * A rope or a strand of hair: a chain of pendulums whose target is gravity, world −Y (the
 * paper's remark in section 3.1), hanging from an anchor you move each frame. Every joint's
 * target space is `'world'` with identity rotations, so every segment is pulled toward straight
 * down; the anchor only translates (a rotation would not turn the rope). Made by
 * {@link createRope}; draw it with {@link RopeLine} or from {@link Rope.points}.
 */
export class Rope {
  /** The pendulum tree: joint 0 hangs from the anchor, joint `segments - 1` holds the tip. */
  readonly tree: Tree;
  /** Number of segments. */
  readonly segments: number;
  /** Total length, world units. */
  readonly length: number;

  constructor(options: RopeOptions) {
    const P = 'createRope: ';
    checkOptionsObject(options, ROPE_KEYS, P);
    checkWorld(options.world, P);
    const segments = numberOption(options.segments, 12, P, 'segments', { min: 1, max: 4096, integer: true });
    const length = numberOption(options.length, 1.2, P, 'length', { min: 0, max: 1e6, above: true });
    const ts = numberOption(options.settlingTime, 1, P, 'settlingTime');  // ranges: the core's
    const zeta = numberOption(options.dampingRatio, 0.3, P, 'dampingRatio');
    const inertia = numberOption(options.inertia, 1, P, 'inertia');
    const stiffen = options.stiffenTop === undefined ? true : options.stiffenTop;
    const top = typeof stiffen === 'boolean' ? (stiffen ? 0.25 : 1)
      : numberOption(stiffen, 0.25, P, 'stiffenTop', { min: 0, max: 1, above: true });
    if (options.anchor !== undefined) readVector(options.anchor, 3, [0, 0, 0], P, 'anchor');
    if (options.maxAngle !== undefined) numberOption(options.maxAngle, 0, P, 'maxAngle');
    const step = length / segments;
    const joints: JointDef[] = [];
    for (let i = 0; i < segments; i++) {
      const settlingTime = segments > 1 ? ts * top ** (1 - i / (segments - 1)) : ts;
      joints.push({
        parent: i - 1,
        offset: [0, i === 0 ? 0 : -step, 0],  // at the parent's mass point
        tail: [0, -step, 0],                  // hanging straight down: the target is world -Y
        settlingTime,
        // A steady wind tilts a real rope evenly: each link carries the wind on the links below
        // it as well as their weight. Here the wind acts on each mass point alone, against that
        // joint's own spring (stiffer toward the anchor), so each joint takes it in proportion to
        // its stiffness, (Ts / Ts_i)^2: the whole rope leans as the tip would, with no hook.
        wind: (ts / settlingTime) ** 2,
        dampingRatio: zeta,
        inertia,
        targetSpace: 'world',
        ...(options.maxAngle !== undefined ? { maxAngle: options.maxAngle } : {}),
      });
    }
    this.tree = options.world.addTree({ joints, rootPosition: options.anchor ?? [0, 0, 0], rootRotation: IDENTITY });
    this.segments = segments;
    this.length = length;
  }

  /**
   * Moves the anchor to `position` (world, m) for the next step: with inertia the rope trails
   * and swings. Call it each frame before `world.step(dt)`. Allocates nothing.
   */
  setAnchor(position: Vec3): void {
    this.tree.setRootTransform(position, IDENTITY);
  }

  /** Moves the anchor to `position` (world, m) with no reaction (a respawn or a cut). */
  teleport(position: Vec3): void {
    this.tree.teleport(position, IDENTITY);
  }

  /**
   * The rope's `segments + 1` points, world space, m, from the anchor to the tip (x, y, z each):
   * every joint's anchor, then the last mass point. Writes into `target` when given (at least
   * `3 · (segments + 1)` floats; no allocation), else into a new array.
   */
  points(target?: Float32Array): Float32Array {
    const n = 3 * this.segments;
    const out = target ?? new Float32Array(n + 3);
    if (out.length < n + 3) throw ropeError(`points() needs a target of at least ${n + 3} floats, got ${out.length}`, 'target', out.length);
    out.set(this.tree.jointPositions);
    const tails = this.tree.tailPositions;
    out[n] = tails[n - 3]!; out[n + 1] = tails[n - 2]!; out[n + 2] = tails[n - 1]!;
    return out;
  }

  /** Frees the rope's tree (the world stays). Safe to call twice. */
  dispose(): void {
    this.tree.dispose();
  }
}

/**
 * Makes a rope of `segments` pendulums hanging straight down from `anchor`.
 * ```ts
 * const rope = createRope({ world, segments: 12, length: 1.2, anchor: [0, 2, 0] });
 * const line = new RopeLine(rope);
 * scene.add(line);
 * // each frame: rope.setAnchor(hand.position); world.step(dt); line.update();
 * ```
 */
export function createRope(options: RopeOptions): Rope {
  return new Rope(options);
}

/**
 * Draws a {@link Rope} as a `THREE.Line` through its points, in world space: add it to the
 * scene itself (not under a moved object) and call `update()` after each `world.step(dt)`.
 */
export class RopeLine extends Line<BufferGeometry, Material> {
  /** The rope drawn. */
  readonly rope: Rope;
  private readonly positions: Float32Array;
  private readonly ownsMaterial: boolean;

  /** @param material @default a white `LineBasicMaterial` (disposed with the line; yours is not) */
  constructor(rope: Rope, material?: Material) {
    const positions = new Float32Array(3 * (rope.segments + 1));
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(positions, 3));
    super(geometry, material ?? new LineBasicMaterial({ color: 0xffffff }));
    this.name = 'RopeLine';
    this.rope = rope;
    this.positions = positions;
    this.ownsMaterial = material === undefined;
    this.matrixAutoUpdate = false;
    this.update();
  }

  /** Copies the rope's points into the line and its bounding sphere. Allocates nothing. */
  update(): void {
    this.rope.points(this.positions);
    this.geometry.getAttribute('position').needsUpdate = true;
    this.geometry.computeBoundingSphere();
  }

  /** Frees the geometry and the default material (not the rope, nor a material you gave). */
  override dispose(): void {
    this.geometry.dispose();
    if (this.ownsMaterial) this.material.dispose();
    super.dispose();
  }
}
