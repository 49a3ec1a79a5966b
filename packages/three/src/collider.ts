import { Matrix4, Quaternion, Vector3, type Object3D } from 'three';
import type { Collider, ColliderShape, World } from '@pendula/core';
import type { BoneColliderOptions } from './rig.js';
import { checkOptionsObject, checkWorld, describe, numberOption, optionError, readVector } from './validate.js';

const _p = /*@__PURE__*/ new Vector3();
const _q = /*@__PURE__*/ new Quaternion();
const _s = /*@__PURE__*/ new Vector3();
const _o = /*@__PURE__*/ new Vector3();
const _r = /*@__PURE__*/ new Quaternion();
const _m = /*@__PURE__*/ new Matrix4();
const _position = [0, 0, 0];
const _rotation = [0, 0, 0, 1];

/**
 * A world collider that follows a three.js object (a thrown ball, a sword, a moving platform):
 * call `update()` each frame before `world.step(dt)` and the next step sweeps it from where it was
 * to where the object is, pushing every rig, rope, octopus or cloth it meets as a hit would.
 * Shape, size and offset are in the object's frame and units, scaled by the object's world scale
 * when it is made (a uniform scale; rebuild it if the scale changes).
 *
 * ```ts
 * const ball = new ObjectCollider(world, ballMesh, { shape: 'sphere', radius: 0.2 });
 * // each frame: ball.update(); world.step(dt);
 * ```
 */
export class ObjectCollider {
  readonly object: Object3D;
  readonly collider: Collider;
  /** In the object's frame and units, as given. */
  readonly shape: ColliderShape;
  readonly radius: number;
  readonly halfLength: number;
  private readonly offset: Vector3;
  private readonly turn: Quaternion;

  constructor(world: World, object: Object3D, options: BoneColliderOptions = {}) {
    const P = 'ObjectCollider: ';
    checkWorld(world, P);
    if (object === null || typeof object !== 'object' || !(object as Object3D).isObject3D) {
      throw optionError(P, 'object', 'a three.js Object3D', object);
    }
    checkOptionsObject(options, ['shape', 'radius', 'halfLength', 'position', 'rotation', 'group'], P);
    this.radius = numberOption(options.radius, 0.1, P, 'radius');
    this.halfLength = numberOption(options.halfLength, 0, P, 'halfLength');
    const position = readVector(options.position ?? [0, 0, 0], 3, [0, 0, 0], P, 'position');
    const rotation = readVector(options.rotation ?? [0, 0, 0, 1], 4, [0, 0, 0, 1], P, 'rotation');
    object.updateWorldMatrix(true, false);
    object.matrixWorld.decompose(_p, _q, _s);
    const scale = Math.abs(_s.x);
    if (Math.abs(_s.y - _s.x) > 1e-4 * scale || Math.abs(_s.z - _s.x) > 1e-4 * scale) {
      throw optionError(P, 'object', 'an object of uniform world scale', describe([_s.x, _s.y, _s.z]));
    }
    this.object = object;
    this.offset = new Vector3(position[0]!, position[1]!, position[2]!).multiplyScalar(scale);
    this.turn = new Quaternion(rotation[0]!, rotation[1]!, rotation[2]!, rotation[3]!).normalize();
    this.place();
    this.collider = world.addCollider({
      ...(options.shape !== undefined ? { shape: options.shape } : {}),
      ...(options.group !== undefined ? { group: options.group } : {}),
      radius: this.radius * scale,
      halfLength: this.halfLength * scale,
      position: _position,
      rotation: _rotation,
    });
    this.shape = this.collider.shape;
  }

  /** Reads the object's world transform into the collider (allocates nothing). */
  update(): void {
    this.place();
    this.collider.setTransform(_position, _rotation);
  }

  /** Reads the object's world transform with no sweep (it was moved there, not thrown there). */
  teleport(): void {
    this.place();
    this.collider.teleport(_position, _rotation);
  }

  /** The collider's world transform now, into `position` and `quaternion` (for drawing it). */
  worldTransform(position: Vector3, quaternion: Quaternion): void {
    this.place();
    position.fromArray(_position);
    quaternion.fromArray(_rotation);
  }

  /** Removes the collider from its world. Safe to call twice. */
  dispose(): void {
    this.collider.dispose();
  }

  private place(): void {
    this.object.updateWorldMatrix(true, false);
    _m.copy(this.object.matrixWorld);
    _m.decompose(_p, _q, _s);
    _o.copy(this.offset).applyQuaternion(_q).add(_p);
    _r.copy(_q).multiply(this.turn);
    _position[0] = _o.x; _position[1] = _o.y; _position[2] = _o.z;
    _rotation[0] = _r.x; _rotation[1] = _r.y; _rotation[2] = _r.z; _rotation[3] = _r.w;
  }
}
