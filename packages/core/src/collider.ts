import { COLLIDER_DEF } from './abi.js';
import { invalidArgument, PendulaError } from './errors.js';
import type { ColliderOptions, ColliderScope, ColliderShape, Quat, Vec3 } from './types.js';
import { checkOptions, checkVector, component, integerInRange } from './validate.js';
import type { Tree, World } from './world.js';

const COLLIDER_KEYS = ['shape', 'radius', 'halfLength', 'position', 'rotation', 'group', 'tree', 'joint', 'scope'] as const;
const SHAPES: readonly ColliderShape[] = ['sphere', 'capsule', 'plane', 'insideSphere', 'insideCapsule'];

/**
 * A collider of a world (from `world.addCollider()`): joints whose collision mask holds its group
 * are kept out of it (inside it, for the inside shapes). See
 * https://github.com/pendula/pendula/blob/main/docs/model.md#colliders
 */
export class Collider {
  /** The world it belongs to. */
  readonly world: World;
  /** Its shape. */
  readonly shape: ColliderShape;
  /** The tree it rides on, if any. */
  readonly tree: Tree | null;
  /** Which trees it meets: every tree of the world (`'world'`) or only its own (`'tree'`). */
  readonly scope: ColliderScope;
  private id: number;

  /** @internal Use `world.addCollider()`. */
  constructor(world: World, id: number, shape: ColliderShape, tree: Tree | null, scope: ColliderScope = 'world') {
    this.world = world;
    this.id = id;
    this.shape = shape;
    this.tree = tree;
    this.scope = scope;
  }

  /** True after `dispose()`, or once its world or the tree it rides on was disposed. */
  get disposed(): boolean {
    return this.id === 0;
  }

  private alive(): number {
    if (this.id === 0) throw new PendulaError('DISPOSED', 'this collider was disposed (or its world, or the tree it rode on); create a new one', 'collider');
    this.world.alive();
    return this.id;
  }

  /**
   * This frame's transform: a world collider's in the world, a riding one's in its joint's frame.
   * The next step moves it there from where it was, sweeping what it passes. Allocates nothing.
   */
  setTransform(position: Vec3, rotation: Quat): void {
    this.send(position, rotation, false);
  }

  /** The same as `setTransform`, with no sweep: the next step starts it there (a respawn). */
  teleport(position: Vec3, rotation: Quat): void {
    this.send(position, rotation, true);
  }

  private send(position: Vec3, rotation: Quat, teleport: boolean): void {
    const id = this.alive();
    checkVector(position, 3, 'position');
    checkVector(rotation, 4, 'rotation');
    const heap = this.world.heap;
    heap.writeF64(heap.scratch, position, 3);
    heap.writeF64(heap.scratch + 24, rotation, 4);
    const set = teleport ? heap.exports.pdl_Collider_Teleport : heap.exports.pdl_Collider_SetTransform;
    heap.check(set(id, heap.scratch, heap.scratch + 24));
  }

  /** Removes it from its world. Safe to call twice. */
  dispose(): void {
    if (this.id === 0) return;
    if (!this.world.heap.dead) this.world.heap.exports.pdl_Collider_Destroy(this.id);
    this.world.removeCollider(this);
    this.forget();
  }

  /** @internal Its world (or its tree) freed it. */
  forget(): void {
    this.id = 0;
  }

  declare [Symbol.dispose]: () => void;
}

/** @internal Writes a pdl_ColliderDef at byte address def from validated options; returns its shape. */
export function writeColliderDef(f64: Float64Array, i32: Int32Array, def: number, o: ColliderOptions, treeId: number): ColliderShape {
  const shape = o.shape ?? 'sphere';
  const code = SHAPES.indexOf(shape);
  if (code < 0) throw invalidArgument('shape', "'sphere', 'capsule', 'plane', 'insideSphere' or 'insideCapsule'", shape);
  for (const key of ['radius', 'halfLength'] as const) {
    const v = o[key];
    if (v !== undefined && typeof v !== 'number') throw invalidArgument(key, 'a number of m', v);
  }
  if (o.position !== undefined) { checkVector(o.position, 3, 'position'); for (let c = 0; c < 3; c++) f64[((def + COLLIDER_DEF.position) >> 3) + c] = component(o.position, c); }
  if (o.rotation !== undefined) { checkVector(o.rotation, 4, 'rotation'); for (let c = 0; c < 4; c++) f64[((def + COLLIDER_DEF.rotation) >> 3) + c] = component(o.rotation, c); }
  if (o.radius !== undefined) f64[(def + COLLIDER_DEF.radius) >> 3] = o.radius;
  if (o.halfLength !== undefined) f64[(def + COLLIDER_DEF.halfLength) >> 3] = o.halfLength;
  i32[(def + COLLIDER_DEF.shape) >> 2] = code;
  if (o.group !== undefined) i32[(def + COLLIDER_DEF.group) >> 2] = integerInRange(o.group, 'group', 0, 31);
  i32[(def + COLLIDER_DEF.tree) >> 2] = treeId;
  if (treeId !== 0) i32[(def + COLLIDER_DEF.joint) >> 2] = o.joint as number;  // checked by the caller
  if (o.scope !== undefined) {
    if (o.scope !== 'world' && o.scope !== 'tree') throw invalidArgument('scope', "'world' or 'tree'", o.scope);
    if (o.scope === 'tree' && treeId === 0) throw invalidArgument('scope', "'tree' only for a collider riding on a tree (give tree and joint)", o.scope);
    i32[(def + COLLIDER_DEF.scope) >> 2] = o.scope === 'tree' ? 1 : 0;
  }
  return shape;
}

/** @internal */
export function checkColliderOptions(o: unknown): asserts o is ColliderOptions {
  if (o === null || typeof o !== 'object') throw invalidArgument('collider', 'an object of collider options', o);
  checkOptions(o, COLLIDER_KEYS, 'collider');
}

const disposeSymbol = (Symbol as { dispose?: symbol }).dispose;
if (typeof disposeSymbol === 'symbol') Object.defineProperty(Collider.prototype, disposeSymbol, { value: Collider.prototype.dispose });
