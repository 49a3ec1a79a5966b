import { CLOTH_DEF } from './abi.js';
import { describe, invalidArgument, PendulaError } from './errors.js';
import type { Quat, Vec3 } from './types.js';
import { checkOptions, checkVector, component, integerInRange } from './validate.js';
import type { Tree, World } from './world.js';

/** Options of `world.addCloth()`: the paper's cloth (section 4.2). */
export interface ClothOptions {
  /** Vertical chains, in [2, 256]. @default 16 */
  columns?: number;
  /** Pendulums per vertical chain, in [1, 256]. @default 20 */
  rows?: number;
  /**
   * Horizontal pendulums on every vertical node toward each neighbour, in [1, 8]; they split the
   * spacing between verticals into perSide + 1 vertex intervals. @default 2
   */
  perSide?: number;
  /** Width and height of the sheet at rest, m, in [1e-3, 1e3]. @default 2 and 1.5 */
  width?: number;
  height?: number;
  /** Middle of the top edge, m, world. @default [0, 0, 0] */
  position?: Vec3;
  /** Turn about +Y only (gravity stays -Y). @default [0, 0, 0, 1] */
  rotation?: Quat;
  /** Settling time, s: one value, or [top row, bottom row] graded linearly. @default [0.9, 0.6] */
  settlingTime?: number | readonly [number, number];
  /** Damping ratio: one value, or [top, bottom]. @default [0.6, 0.45] */
  dampingRatio?: number | readonly [number, number];
  /**
   * Exponent of the blend weights, in [0.25, 4]: each vertex averages the two horizontal chains
   * that reach it with weights (1 - d)^blend, d its distance to their vertical as a fraction of
   * the spacing. Higher: each vertical dominates its own neighbourhood. @default 1
   */
  blend?: number;
  /** `'edge'`: the whole top edge pinned; `'corners'`: pinned at the corners, the top sags. @default 'edge' */
  pin?: 'edge' | 'corners';
  /** Depth of the top edge's sag with `pin: 'corners'`, fraction of the width, in [0, 1]. @default 0.08 */
  sag?: number;
  /** Inertia of every pendulum, in [0, 1]: 1 makes the sheet trail a moving rod. @default 0 */
  inertia?: number;
  /**
   * `'rigid'`: the horizontal pendulums ride their vertical (kinematic in its frame), so a poked
   * chain carries its strip of cloth along; `'pendulum'`: they swing too, as world-space
   * pendulums behind their node (a 10 cm poke turns them up to 0.56 rad): livelier, more stretch.
   * @default 'rigid'
   */
  horizontals?: 'rigid' | 'pendulum';
}

const CLOTH_KEYS = [
  'columns', 'rows', 'perSide', 'width', 'height', 'position', 'rotation', 'settlingTime', 'dampingRatio', 'blend',
  'pin', 'sag', 'inertia', 'horizontals',
] as const;

const _info = new Int32Array(4);

/**
 * A cloth sheet of pendulum trees in a world (`world.addCloth()`): one tree per vertical chain
 * with its horizontals, so that only poked chains are simulated and settled ones sleep. After
 * `world.step(dt)`, call `update()`, then read `vertices` and `normals` (row-major from the top
 * left, `vertexColumns` by `vertexRows`).
 */
export class Cloth {
  readonly world: World;
  /** The vertical chains, left to right. */
  readonly trees: readonly Tree[];
  /**
   * Vertices across the sheet, in each row of `vertices` and `normals`: one per vertical chain
   * plus `perSide` between two neighbours, `(columns - 1) * (perSide + 1) + 1` (46 by default).
   */
  readonly vertexColumns: number;
  /** Rows of vertices, top to bottom: one per node of a vertical chain, `rows + 1` (21 by default). */
  readonly vertexRows: number;
  /** Pendulums in the sheet. */
  readonly pendulumCount: number;
  private id: number;
  private buffer: ArrayBuffer | null = null;
  private views: Float32Array[] = [];

  /** @internal Use `world.addCloth()`. */
  constructor(world: World, id: number, trees: Tree[]) {
    this.world = world;
    this.id = id;
    this.trees = trees;
    this.info();
    this.vertexColumns = _info[0]!;
    this.vertexRows = _info[1]!;
    this.pendulumCount = _info[2]!;
  }

  private alive(): number {
    if (this.id === 0) throw new PendulaError('DISPOSED', 'this cloth was disposed; create a new one', 'cloth');
    this.world.alive();
    return this.id;
  }

  private info(): void {
    const heap = this.world.heap;
    heap.check(heap.exports.pdl_Cloth_GetInfo(this.alive(), heap.scratch));
    _info.set(heap.i32.subarray(heap.scratch >> 2, (heap.scratch >> 2) + 4));
  }

  private view(which: 0 | 1): Float32Array {
    const id = this.alive();
    const heap = this.world.heap;
    const buffer = heap.memoryBuffer;
    if (buffer !== this.buffer) {
      const n = 3 * this.vertexColumns * this.vertexRows;
      this.views = [0, 1].map((v) => new Float32Array(buffer, heap.exports.pdl_Cloth_GetView(id, v), n));
      this.buffer = buffer;
    }
    return this.views[which]!;
  }

  /** Vertex positions, m, world, 3 per vertex, as of the last `update()`. */
  get vertices(): Float32Array { return this.view(0); }
  /** Unit vertex normals, 3 per vertex. */
  get normals(): Float32Array { return this.view(1); }

  /** Chains awake (simulated) after the last step; 0 when the sheet is settled. */
  get activeCount(): number {
    this.info();
    return _info[3]!;
  }

  /** The largest relative edge stretch at the last `update()` (0.02 = 2%). */
  get stretch(): number {
    return this.world.heap.exports.pdl_Cloth_Stretch(this.alive());
  }

  /** Recomputes vertices, normals and stretch from the trees. Allocates nothing. */
  update(): void {
    const heap = this.world.heap;
    heap.check(heap.exports.pdl_Cloth_Update(this.alive()));
  }

  /** Moves the rod the sheet hangs from (with `inertia` > 0 the sheet trails it). */
  setTransform(position: Vec3, rotation: Quat): void {
    const id = this.alive();
    checkVector(position, 3, 'position');
    checkVector(rotation, 4, 'rotation');
    const heap = this.world.heap;
    heap.writeF64(heap.scratch, position, 3);
    heap.writeF64(heap.scratch + 24, rotation, 4);
    heap.check(heap.exports.pdl_Cloth_SetTransform(id, heap.scratch, heap.scratch + 24));
  }

  /**
   * Presses the sheet at `point` (world, m) by `displacement` (m, world), as a finger would:
   * every vertical chain that passes within the poke's reach of the point is pushed at its node
   * nearest the point on the sheet at rest (so a drag keeps pressing the same material point),
   * until that node's displacement along the poke's direction reaches `displacement` times a
   * smooth falloff, (1 - (d / reach)^2)^2; a node already pressed that deep is left as it is,
   * so repeated pokes and drags do not add up. Pushes still under way (with a `duration`) do not
   * count yet. The reach is `radius`, widened for deep pokes so that the cloth does not stretch:
   * at least 3 times the depth across the sheet and 10 times the part along it (the sheet's edges
   * then stretch by 12% at most: tests/three/cloth.test.ts). Returns the number of chains pushed.
   * Allocates nothing.
   */
  poke(point: Vec3, displacement: Vec3, radius: number, duration = 0): number {
    this.alive();
    checkVector(point, 3, 'point');
    checkVector(displacement, 3, 'displacement');
    if (typeof radius !== 'number' || !(radius > 0) || !Number.isFinite(radius)) {
      throw new PendulaError(typeof radius === 'number' ? 'OUT_OF_RANGE' : 'INVALID_ARGUMENT',
        `radius must be a finite number > 0 m, got ${typeof radius === 'number' ? radius : describe(radius)}`, 'radius', radius);
    }
    // Everything the chains' perturb would refuse, checked before the first one is pushed (a poke
    // is all or nothing: a refusal half-way used to leave some chains pushed).
    for (let i = 0; i < 3; i++) {  // (numbers already: checkVector)
      const x = component(point, i), d = component(displacement, i);
      if (!Number.isFinite(x)) throw invalidArgument(`point[${i}]`, 'a finite number of m', x);
      if (!Number.isFinite(d)) throw invalidArgument(`displacement[${i}]`, 'a finite number of m', d);
      if (Math.abs(d) > 1e6) {
        throw new PendulaError('OUT_OF_RANGE', `displacement[${i}] must be in [-1000000, 1000000] m, got ${d}`, `displacement[${i}]`, d);
      }
    }
    if (typeof duration !== 'number' || !(duration >= 0 && duration <= 60)) {
      throw new PendulaError(typeof duration === 'number' && !Number.isNaN(duration) ? 'OUT_OF_RANGE' : 'INVALID_ARGUMENT',
        `duration must be in [0, 60] s, got ${typeof duration === 'number' ? duration : describe(duration)}`, 'duration', duration);
    }
    const px = component(point, 0), py = component(point, 1), pz = component(point, 2);
    const dx = component(displacement, 0), dy = component(displacement, 1), dz = component(displacement, 2);
    const depth = Math.sqrt(dx * dx + dy * dy + dz * dz);  // (Math.hypot allocates in V8)
    if (!(depth > 0)) return 0;
    const ux = dx / depth, uy = dy / depth, uz = dz / depth;
    // The sheet's normal at rest: across the rod (first chain's anchor to the last's) times down.
    const first = this.trees[0]!.jointPositions, last = this.trees[this.trees.length - 1]!.jointPositions;
    let nx = -(last[2]! - first[2]!), nz = last[0]! - first[0]!;
    const nl = Math.sqrt(nx * nx + nz * nz);
    nx /= nl; nz /= nl;
    const across = Math.abs(dx * nx + dz * nz), along = Math.sqrt(Math.max(0, depth * depth - across * across));
    const reach = Math.max(radius, 3 * across, 10 * along);
    const rows = this.vertexRows - 1;
    let poked = 0;
    for (let c = 0; c < this.trees.length; c++) {
      const tree = this.trees[c]!;
      const joints = tree.jointPositions, targets = tree.targetPositions, tails = tree.tailPositions;
      // Walk the chain at rest: from its anchor, each node's target bar (its rest bar).
      let rx = joints[0]!, ry = joints[1]!, rz = joints[2]!;
      let best = -1, bestD = reach, bx = 0, by = 0, bz = 0;
      for (let r = 0; r < rows; r++) {
        rx += targets[3 * r]! - joints[3 * r]!;
        ry += targets[3 * r + 1]! - joints[3 * r + 1]!;
        rz += targets[3 * r + 2]! - joints[3 * r + 2]!;
        const ex = rx - px, ey = ry - py, ez = rz - pz;
        const d = Math.sqrt(ex * ex + ey * ey + ez * ez);
        if (d < bestD) { bestD = d; best = r; bx = rx; by = ry; bz = rz; }
      }
      if (best < 0) continue;
      const q = bestD / reach, k = (1 - q * q) * (1 - q * q);
      const pressed = (tails[3 * best]! - bx) * ux + (tails[3 * best + 1]! - by) * uy + (tails[3 * best + 2]! - bz) * uz;
      const push = k * depth - pressed;
      if (!(push > 0)) continue;
      _push[0] = ux * push; _push[1] = uy * push; _push[2] = uz * push;
      _options.duration = duration;
      tree.perturb(best, _push, _options);
      poked++;
    }
    return poked;
  }

  /** Frees the sheet and its trees. Safe to call twice. */
  dispose(): void {
    if (this.id === 0) return;
    if (!this.world.disposed && !this.world.heap.dead) this.world.heap.exports.pdl_Cloth_Destroy(this.id);
    for (const t of this.trees) this.world.removeTree(t), t.forget();
    this.id = 0;
  }
}

const _push = [0, 0, 0];
const _options = { duration: 0 };

/** Writes ClothOptions over a pdl_ClothDef (prefilled with the defaults) at byte address def. */
export function writeClothDef(f64: Float64Array, i32: Int32Array, def: number, o: ClothOptions): void {
  checkOptions(o, CLOTH_KEYS, 'cloth');
  const num = (key: string, v: unknown, at: number): void => {
    if (v === undefined) return;
    if (typeof v !== 'number') throw invalidArgument(key, 'a number', v);
    f64[(def + at) >> 3] = v;
  };
  const int = (key: string, v: unknown, at: number, min: number, max: number): void => {
    if (v === undefined) return;
    i32[(def + at) >> 2] = integerInRange(v, key, min, max);  // before int32 could wrap it
  };
  const pair = (key: string, v: number | readonly [number, number] | undefined, at: number): void => {
    if (v === undefined) return;
    if (typeof v === 'number') { num(key, v, at); num(key, v, at + 8); return; }
    checkVector(v, 2, key);
    num(`${key}[0]`, v[0], at);
    num(`${key}[1]`, v[1], at + 8);
  };
  if (o.position !== undefined) { checkVector(o.position, 3, 'position'); for (let c = 0; c < 3; c++) f64[((def + CLOTH_DEF.position) >> 3) + c] = component(o.position, c); }
  if (o.rotation !== undefined) { checkVector(o.rotation, 4, 'rotation'); for (let c = 0; c < 4; c++) f64[((def + CLOTH_DEF.rotation) >> 3) + c] = component(o.rotation, c); }
  num('width', o.width, CLOTH_DEF.width);
  num('height', o.height, CLOTH_DEF.height);
  pair('settlingTime', o.settlingTime, CLOTH_DEF.settlingTime);
  pair('dampingRatio', o.dampingRatio, CLOTH_DEF.dampingRatio);
  num('blend', o.blend, CLOTH_DEF.blend);
  num('sag', o.sag, CLOTH_DEF.sag);
  num('inertia', o.inertia, CLOTH_DEF.inertia);
  int('columns', o.columns, CLOTH_DEF.columns, 2, 256);  // the core's ranges (cloth.cc)
  int('rows', o.rows, CLOTH_DEF.rows, 1, 256);
  int('perSide', o.perSide, CLOTH_DEF.perSide, 1, 8);
  if (o.horizontals !== undefined) {
    const code = ['pendulum', 'rigid'].indexOf(o.horizontals);
    if (code < 0) throw invalidArgument('horizontals', "'rigid' or 'pendulum'", o.horizontals);
    i32[(def + CLOTH_DEF.rigidHorizontals) >> 2] = code;
  }
  if (o.pin !== undefined) {
    const code = ['edge', 'corners'].indexOf(o.pin);
    if (code < 0) throw invalidArgument('pin', "'edge' or 'corners'", o.pin);
    i32[(def + CLOTH_DEF.pin) >> 2] = code;
  }
}
