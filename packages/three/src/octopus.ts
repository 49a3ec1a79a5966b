import { Bone, BufferAttribute, BufferGeometry, MeshStandardMaterial, Skeleton, SkinnedMesh, SphereGeometry, type Material, type Object3D } from 'three';
import { PendulaError, type PerturbOptions, type World } from '@pendula/core';
import { PendulumRig } from './rig.js';
import { checkNumbers, checkOptionsObject, checkWorld, describe, numberOption, optionError } from './validate.js';

const DEFAULT_PULL_EVERY: readonly [number, number] = [0.6, 2];
const OCTOPUS_KEYS = [
  'world', 'seed', 'settlingTime', 'settlingTaper', 'dampingRatio', 'pullEvery', 'pullStrength', 'pullDuration', 'scale', 'material',
] as const;

/** Options of {@link createOctopus}. */
export interface OctopusOptions {
  /** The world the octopus's pendulums live in (required). */
  world: World;
  /** Seed of the pull schedule (any number; its integer part is used). @default 1 */
  seed?: number;
  /** Settling time of each tentacle's root bone, s (bone i: `settlingTime · settlingTaper^i`). @default 1.2 */
  settlingTime?: number;
  /**
   * Ratio of a tentacle bone's settling time to its parent's. Identical underdamped pendulums in
   * a chain resonate (each child is driven by its father at its own frequency): with 1, a 1 mm
   * pull swings the tip by 2 rad and it rings for 17 s. 0.85 keeps the tip within about 2.5 times
   * the root's swing and the tentacle back in about 2 settling times. @default 0.85
   */
  settlingTaper?: number;
  /** Damping ratio of every tentacle bone: underdamped, so tips overshoot and come back. @default 0.25 */
  dampingRatio?: number;
  /**
   * Range [min, max] of the random interval between two pulls, s (0 < min <= max). `[Infinity,
   * Infinity]` never pulls (then call {@link Octopus.pull} yourself). @default [0.6, 2.0]
   */
  pullEvery?: readonly [number, number];
  /** Displacement of a pulled tentacle root's mass point, world units (not multiplied by `scale`). @default 0.15 */
  pullStrength?: number;
  /** Seconds over which a pull is spread (0: at once). @default 0 */
  pullDuration?: number;
  /** Size of the model: 1 is a body 1 m wide with tentacles 2 m long. @default 1 */
  scale?: number;
  /** @default a reddish MeshStandardMaterial (disposed with the octopus; yours is not) */
  material?: Material;
}

const TENTACLES = 8, BONES = 18;  // 145 bones with the body
// Shape at scale 1, in metres. Bone i of a tentacle is RATIO times as long as bone i - 1, so that
// the first bone (0.235 m) is longer than a pull and the tip bones (4 cm) still curl.
const BODY_RADIUS = 0.5, BODY_SQUASH = 0.76, RIM_RADIUS = 0.4, RIM_Y = -0.18;
const LENGTH = 2, RATIO = 0.9, ANGLE_ROOT = (-30 * Math.PI) / 180, ANGLE_TIP = (-105 * Math.PI) / 180;
const RADIUS_ROOT = 0.1, RADIUS_TIP = 0.012, RINGS_PER_BONE = 4, RADIAL = 10;

const _displacement = [0, 0, 0];  // per-pull temporary

/** A tentacle's rest shape, a circular arc: [radial, y, tangent angle] at arc length s (scale 1). */
function curve(s: number, out: number[]): number[] {
  const k = (ANGLE_TIP - ANGLE_ROOT) / LENGTH, theta = ANGLE_ROOT + k * s;
  out[0] = RIM_RADIUS + (Math.sin(theta) - Math.sin(ANGLE_ROOT)) / k;
  out[1] = RIM_Y - (Math.cos(theta) - Math.cos(ANGLE_ROOT)) / k; out[2] = theta;
  return out;
}

/**
 * A procedural octopus from the paper's section 4.1: a body bone and 8 tentacles of 18 bones,
 * lifeless (its rest pose is its animation), brought to life by pulling the root of a random
 * tentacle toward the body's centre at random intervals; the rest of the body reacts through
 * the pendulums. Made by {@link createOctopus}.
 */
export class Octopus {
  /** The skinned model: add it to your scene. Its root bone is the body, at the mesh origin. */
  readonly mesh: SkinnedMesh;
  /** The rig driving the 145 bones (the body bone is kinematic). */
  readonly rig: PendulumRig;
  /** The bones of each tentacle, root first: 8 arrays of 18. */
  readonly tentacles: Bone[][];
  /** Random pulls in {@link update}: set false to let the octopus come to rest. @default true */
  pulling = true;
  /** Displacement of a pull, world units. */
  pullStrength: number;
  private readonly pullEvery: readonly [number, number];
  private readonly pullOptions: PerturbOptions | undefined;  // a pull's duration, if any
  private readonly joints: Int32Array;  // joint index of each tentacle's root bone
  private readonly ownsMaterial: boolean;
  // Numbers from the start: a field that starts undefined boxes every double stored in it.
  private state = 0;     // of the PRNG
  private time = 0;      // s spent pulling
  private nextPull = 0;  // when the next pull is due, s

  constructor(options: OctopusOptions) {
    const P = 'createOctopus: ';
    checkOptionsObject(options, OCTOPUS_KEYS, P);
    checkWorld(options.world, P);
    const scale = numberOption(options.scale, 1, P, 'scale', { min: 0, max: 1e6, above: true });
    const settlingTime = numberOption(options.settlingTime, 1.2, P, 'settlingTime');  // ranges: the core's
    const taper = numberOption(options.settlingTaper, 0.85, P, 'settlingTaper', { min: 0, max: 1e3, above: true });
    const zeta = numberOption(options.dampingRatio, 0.25, P, 'dampingRatio');
    const every = options.pullEvery === undefined ? DEFAULT_PULL_EVERY : options.pullEvery;
    const d = numberOption(options.pullDuration, 0, P, 'pullDuration', { min: 0, max: 60 });
    const strength = numberOption(options.pullStrength, 0.15, P, 'pullStrength', { min: 0, max: 1e6 });
    const seed = numberOption(options.seed, 1, P, 'seed', { min: -Number.MAX_VALUE, max: Number.MAX_VALUE });
    if (options.material !== undefined && !(options.material as { isMaterial?: boolean } | null)?.isMaterial) {
      throw optionError(P, 'material', 'a three.js Material', options.material);
    }
    checkNumbers(every, 2, P, 'pullEvery');
    if (!(every[0] > 0 && every[1] >= every[0])) {
      throw new PendulaError('OUT_OF_RANGE', `${P}pullEvery must be [min, max] with 0 < min <= max, got [${every[0]}, ${every[1]}]`, 'pullEvery', every);
    }
    this.pullEvery = [every[0], every[1]];
    this.pullStrength = strength;
    this.pullOptions = d > 0 ? { duration: d } : undefined;
    this.state = Math.trunc(seed) | 0;
    this.ownsMaterial = options.material === undefined;
    const { geometry, bones, tentacles, tails } = buildOctopus(scale);
    this.tentacles = tentacles;
    this.mesh = new SkinnedMesh(geometry, options.material ?? new MeshStandardMaterial({ color: 0xc8553d, roughness: 0.55 }));
    this.mesh.name = 'Octopus';
    this.mesh.add(bones[0]!);  // the body bone, at the mesh origin
    this.mesh.updateMatrixWorld(true);
    this.mesh.bind(new Skeleton(bones));
    this.rig = new PendulumRig(options.world, this.mesh, {
      defaults: { settlingTime, dampingRatio: zeta },
      bones: (_bone, depth) => (depth > 1 ? { settlingTime: settlingTime * taper ** (depth - 1) } : undefined),
      pinShorterThan: 0,                        // tip bones are short, but they are what swings
      leafTail: (bone) => tails.get(bone)!,     // the tip bone ends on the tentacle's curve
    });
    this.joints = Int32Array.from(tentacles, (t) => this.rig.jointOf(t[0]!));
    this.nextPull = this.interval();
  }

  /** A uniform number in [0, 1) (mulberry32: the same seed gives the same sequence). */
  private random(): number {
    let t = (this.state = (this.state + 0x6d2b79f5) | 0);
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  }

  private interval(): number {
    const lo = this.pullEvery[0]!, hi = this.pullEvery[1]!;
    return hi > lo ? lo + (hi - lo) * this.random() : lo;  // [Infinity, Infinity]: never
  }

  /**
   * Pulls the root bone of tentacle `index` (0..7) toward the body's centre: its mass point moves
   * by `strength` world units toward the body bone's world position. Allocates nothing.
   */
  pull(index: number, strength = this.pullStrength): void {
    const j = typeof index === 'number' && Number.isInteger(index) ? this.joints[index] : undefined;
    if (j === undefined) throw octopusError(`tentacle must be an integer in [0, ${TENTACLES - 1}], got ${describe(index)}`, 'index', index);
    if (typeof strength !== 'number' || !Number.isFinite(strength)) throw optionError('', 'strength', 'a finite number (world units)', strength);
    const centre = this.rig.trees[0]!.jointPositions, tail = this.rig.trees[0]!.tailPositions;  // body: joint 0
    const dx = centre[0]! - tail[3 * j]!, dy = centre[1]! - tail[3 * j + 1]!, dz = centre[2]! - tail[3 * j + 2]!;
    const d = Math.sqrt(dx * dx + dy * dy + dz * dz), k = d > 0 ? strength / d : 0;  // (Math.hypot allocates)
    _displacement[0] = dx * k; _displacement[1] = dy * k; _displacement[2] = dz * k;
    this.rig.hitBone(this.tentacles[index]![0]!, _displacement, this.pullOptions);
  }

  /**
   * Advances by dt s: pulls a random tentacle when the schedule says so (while `pulling`), then
   * `rig.update(dt)`. Deterministic for a given seed and sequence of dt; allocates nothing.
   */
  update(dt: number): void {
    if (this.pulling) {
      this.time += dt;
      while (this.time >= this.nextPull) {
        this.pull(Math.floor(this.random() * TENTACLES));
        this.nextPull += this.interval();
      }
    }
    this.rig.update(dt);
  }

  /** Frees the rig's trees, the geometry, the skeleton and the default material (not a material you gave). */
  dispose(): void {
    this.rig.dispose();
    this.mesh.geometry.dispose(); this.mesh.skeleton.dispose();
    if (this.ownsMaterial) (this.mesh.material as Material).dispose();
  }
}

/**
 * Makes the paper's octopus (section 4.1): a squashed-sphere body skinned to a root bone and 8
 * tapered tentacles of 18 bones each (145 bones), each tentacle vertex blended linearly between
 * the two bones nearest to it along the chain, so the tentacles bend smoothly. They leave the
 * body's underside rim and curve outward and down.
 * ```ts
 * const octopus = createOctopus({ world, seed: 7 });
 * scene.add(octopus.mesh);
 * // each frame: octopus.update(dt);
 * ```
 */
export function createOctopus(options: OctopusOptions): Octopus {
  return new Octopus(options);
}

function octopusError(message: string, field: string, value: unknown): PendulaError {
  return new PendulaError('INVALID_ARGUMENT', `createOctopus: ${message}`, field, value);
}

/** The skeleton (the body, then each tentacle from root to tip) and the skinned geometry. */
function buildOctopus(scale: number): { geometry: BufferGeometry; bones: Bone[]; tentacles: Bone[][]; tails: Map<Object3D, number[]> } {
  const S = [0];  // arc length where each bone starts; S[BONES] = LENGTH
  for (let i = 0; i < BONES; i++) S.push(S[i]! + (LENGTH * (1 - RATIO) * RATIO ** i) / (1 - RATIO ** BONES));
  const centre = (i: number): number => (S[i]! + S[i + 1]!) / 2;
  const body = new SphereGeometry(BODY_RADIUS * scale, 32, 20).scale(1, BODY_SQUASH, 1);
  const rings = BONES * RINGS_PER_BONE + 1, bodyCount = body.getAttribute('position').count;
  const count = bodyCount + TENTACLES * (rings * RADIAL + 1);
  const position = new Float32Array(3 * count), normal = new Float32Array(3 * count);
  const skinIndex = new Uint16Array(4 * count), skinWeight = new Float32Array(4 * count);
  position.set(body.getAttribute('position').array);
  normal.set(body.getAttribute('normal').array);
  for (let v = 0; v < bodyCount; v++) skinWeight[4 * v] = 1;  // bone 0, the body
  const index: number[] = Array.from(body.getIndex()!.array);
  body.dispose();
  const root = Object.assign(new Bone(), { name: 'body' });
  const bones = [root], tentacles: Bone[][] = [], tails = new Map<Object3D, number[]>(), p = [0, 0, 0];
  let v = bodyCount;
  for (let t = 0; t < TENTACLES; t++) {
    const a = (2 * Math.PI * (t + 0.5)) / TENTACLES, ca = Math.cos(a), sa = Math.sin(a);
    // Joints on the curve, in the model's frame. Bones keep identity rotations, so a bone's
    // position is the difference of two joints, and the tip bone's bar ends on the curve.
    const joints = S.map((s) => (curve(s, p), [p[0]! * ca * scale, p[1]! * scale, p[0]! * sa * scale]));
    const chain: Bone[] = [];
    for (let i = 0; i < BONES; i++) {
      const b = Object.assign(new Bone(), { name: `tentacle${t}_${i}` });
      const from = i === 0 ? [0, 0, 0] : joints[i - 1]!;
      b.position.set(joints[i]![0]! - from[0]!, joints[i]![1]! - from[1]!, joints[i]![2]! - from[2]!);
      (i === 0 ? root : chain[i - 1]!).add(b);
      chain.push(b);
    }
    tails.set(chain[BONES - 1]!, joints[BONES]!.map((x, k) => x - joints[BONES - 1]![k]!));
    tentacles.push(chain);
    bones.push(...chain);

    // The tube: RINGS_PER_BONE rings per bone and one at the end, tapering, closed by a tip
    // vertex one radius beyond the last ring.
    const first = v, base = 1 + t * BONES;
    for (let k = 0; k <= rings; k++) {
      const tip = k === rings, bone = Math.floor(k / RINGS_PER_BONE);
      const s = k >= rings - 1 ? LENGTH : S[bone]! + ((k % RINGS_PER_BONE) / RINGS_PER_BONE) * (S[bone + 1]! - S[bone]!);
      curve(s, p);
      const r = (RADIUS_ROOT + (RADIUS_TIP - RADIUS_ROOT) * (s / LENGTH)) * scale;
      const ct = Math.cos(p[2]!), st = Math.sin(p[2]!), cx = p[0]! * ca * scale, cy = p[1]! * scale, cz = p[0]! * sa * scale;
      // Skin: linear between the centres of the two nearest bones (clamped at both ends).
      let i0 = 0;
      while (i0 + 2 < BONES && s >= centre(i0 + 1)) i0++;
      const f = Math.min(1, Math.max(0, (s - centre(i0)) / (centre(i0 + 1) - centre(i0))));
      for (let j = 0; j < (tip ? 1 : RADIAL); j++) {
        const phi = (2 * Math.PI * j) / RADIAL, cp = Math.cos(phi), sp = Math.sin(phi);
        // Outward normal cos(phi) N + sin(phi) (R x Y), with R the tentacle's radial direction
        // and N = -sin(theta) R + cos(theta) Y in its plane; the tip's is the tangent.
        const nr = tip ? ct : -st * cp, ny = tip ? st : ct * cp, nb = tip ? 0 : sp;
        const nx = nr * ca - nb * sa, nz = nr * sa + nb * ca;
        position[3 * v] = cx + nx * r; position[3 * v + 1] = cy + ny * r; position[3 * v + 2] = cz + nz * r;
        normal[3 * v] = nx; normal[3 * v + 1] = ny; normal[3 * v + 2] = nz;
        skinIndex[4 * v] = base + i0; skinWeight[4 * v] = 1 - f;
        skinIndex[4 * v + 1] = base + i0 + 1; skinWeight[4 * v + 1] = f;
        v++;
      }
    }
    for (let k = 0; k + 1 < rings; k++) for (let j = 0; j < RADIAL; j++) {
      const a0 = first + k * RADIAL + j, a1 = first + k * RADIAL + ((j + 1) % RADIAL);
      index.push(a0, a1, a0 + RADIAL, a1, a1 + RADIAL, a0 + RADIAL);
    }
    const last = first + (rings - 1) * RADIAL;
    for (let j = 0; j < RADIAL; j++) index.push(last + j, last + ((j + 1) % RADIAL), last + RADIAL);
  }
  const geometry = new BufferGeometry().setIndex(index);
  geometry.setAttribute('position', new BufferAttribute(position, 3)).setAttribute('normal', new BufferAttribute(normal, 3));
  geometry.setAttribute('skinIndex', new BufferAttribute(skinIndex, 4)).setAttribute('skinWeight', new BufferAttribute(skinWeight, 4));
  return { geometry, bones, tentacles, tails };
}
