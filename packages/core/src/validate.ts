import { JOINT_PARAMS } from './abi.js';
import type { Quat, Vec3 } from './types.js';
import { describe, invalidArgument, PendulaError } from './errors.js';
import type { JointParams, ResolvedJointParams, XYZW } from './types.js';

/**
 * The checks only TypeScript can make (types, option names, enum strings) before the core checks
 * every value and range. Internal to the package.
 * @internal
 */

/** Rejects keys that are not options (a typo would otherwise be silently ignored). */
export function checkOptions(obj: unknown, keys: readonly string[], path: string): void {
  if (obj === null || typeof obj !== 'object') throw invalidArgument(path, 'an object', obj);
  for (const key of Object.keys(obj)) {
    if (keys.includes(key)) continue;
    const near = keys.find((k) => k.toLowerCase() === key.toLowerCase());
    const hint = near ? ` (did you mean '${near}'?)` : ` (known: ${keys.join(', ')})`;
    throw new PendulaError('INVALID_ARGUMENT', `${path} has an unknown field '${key}'${hint}`, `${path}.${key}`, key);
  }
}

/** A step's dt: a number of seconds >= 0 and finite (World.step, WorldPool.step). */
export function checkTimeStep(dt: unknown): asserts dt is number {
  if (typeof dt !== 'number') throw invalidArgument('dt', 'a number of seconds >= 0', dt);
  if (!(dt >= 0 && dt < Infinity)) {
    throw new PendulaError(dt < 0 ? 'OUT_OF_RANGE' : 'INVALID_ARGUMENT', `dt must be a finite number of seconds >= 0, got ${dt}`, 'dt', dt);
  }
}

export function settlingCode(value: unknown, path: string): number {
  const code = ['exact', 'paper'].indexOf(value as string);
  if (code < 0) throw invalidArgument(path, "'exact' or 'paper'", value);
  return code;
}

export const AGGREGATES = ['sum', 'average', 'mass', 'weight'] as const;

export function aggregateCode(value: unknown, path: string): number {
  const code = AGGREGATES.indexOf(value as (typeof AGGREGATES)[number]);
  if (code < 0) throw invalidArgument(path, "'sum', 'average', 'mass' or 'weight'", value);
  return code;
}

/**
 * An integer option in [min, max], checked here because it is written as an int32 (which would
 * wrap 2^32 + 1 to 1): the message is the core's.
 */
export function integerInRange(value: unknown, path: string, min: number, max: number): number {
  if (typeof value !== 'number' || !Number.isInteger(value)) throw invalidArgument(path, `an integer in [${min}, ${max}]`, value);
  if (value < min || value > max) throw new PendulaError('OUT_OF_RANGE', `${path} must be in [${min}, ${max}], got ${value}`, path, value);
  return value;
}

/** Son-pursuit passes, in [1, 16]. */
export function iterationsValue(value: unknown, path: string): number {
  return integerInRange(value, path, 1, 16);
}

const XYZW = ['x', 'y', 'z', 'w'] as const;

/**
 * Throws unless v is an array-like of n numbers or, for n = 3 and 4, an object with numeric
 * x, y, z (and w) (three.js's Vector3 and Quaternion). NaN is left for the core to name.
 */
export function checkVector(v: unknown, n: number, path: string): asserts v is Vec3 & Quat {
  if (v === null || typeof v !== 'object') throw vectorError(v, n, path);
  // A Vector3 has a length() method: only a numeric length makes an array-like.
  const length = typeof (v as ArrayLike<unknown>).length === 'number' ? (v as ArrayLike<unknown>).length : undefined;
  // A typed array of numbers holds nothing else: no element check (reading a Float64Array's
  // elements for typeof boxed each one, 48 bytes per call: found by check-scenes.mjs).
  if (length === n && (v instanceof Float64Array || v instanceof Float32Array)) return;
  if (length === n) {
    for (let i = 0; i < n; i++) {
      if (typeof (v as ArrayLike<unknown>)[i] !== 'number') throw invalidArgument(`${path}[${i}]`, 'a number', (v as ArrayLike<unknown>)[i]);
    }
    return;
  }
  if (length !== undefined || n < 3 || (n === 3 && (v as { isQuaternion?: boolean }).isQuaternion === true)) throw vectorError(v, n, path);
  // One named load per component (a keyed load by a variable name goes megamorphic across
  // Vector3, Quaternion and literals, and boxes every double it reads).
  const o = v as XYZW;
  if (typeof o.x !== 'number' || typeof o.y !== 'number' || typeof o.z !== 'number' || (n === 4 && typeof o.w !== 'number')) {
    throw fieldError(o, n, path);
  }
}

/** The error of an object with a missing or non-numeric component (the cold path of checkVector). */
function fieldError(o: XYZW, n: number, path: string): PendulaError {
  if (typeof o.x !== 'number') return vectorError(o, n, path);
  const names = XYZW.slice(1, n);
  const bad = names.find((name) => typeof o[name] !== 'number')!;
  return invalidArgument(`${path}.${bad}`, 'a number', o[bad]);
}

function vectorError(v: unknown, n: number, path: string): PendulaError {
  const object = n === 3 ? ' or an { x, y, z } object (a Vector3)' : n === 4 ? ' or an { x, y, z, w } object (a Quaternion)' : '';
  return new PendulaError('INVALID_ARGUMENT', `${path} must be an array of ${n} numbers${object}, got ${describe(v)}`, path, v);
}

/** Component i of a vector that passed `checkVector`: an array-like's element, or its x, y, z, w. */
export function component(v: Vec3 | Quat, i: number): number {
  if (typeof (v as ArrayLike<number>).length === 'number') return (v as ArrayLike<number>)[i]!;
  const o = v as XYZW;
  return i === 0 ? o.x : i === 1 ? o.y : i === 2 ? o.z : o.w;
}

export function checkJointIndex(joint: unknown, count: number): asserts joint is number {
  if (typeof joint !== 'number' || !Number.isInteger(joint)) throw invalidArgument('joint', 'an integer joint index', joint);
  if (joint < 0 || joint >= count) {
    throw new PendulaError('UNKNOWN_JOINT', `joint ${joint} does not exist: this tree has ${count} joint${count === 1 ? '' : 's'} (0..${count - 1})`, 'joint', joint);
  }
}

export const PARAM_KEYS = [
  'settlingTime', 'dampingRatio', 'inertia', 'mass', 'weight', 'maxAngle', 'wind', 'targetSpace', 'kinematic',
  'collisionRadius', 'collisionMask', 'limitSwing', 'limitRest', 'twistSettlingTime', 'twistDampingRatio', 'limitTwist',
  'gravity',
] as const;

const NUMERIC = [
  'settlingTime', 'dampingRatio', 'inertia', 'mass', 'weight', 'maxAngle', 'wind', 'collisionRadius', 'twistSettlingTime',
  'twistDampingRatio',
] as const;

/**
 * Writes the given fields of p over a pdl_JointParams at byte address base (prefilled with the
 * defaults or the current values). prefix names the fields in errors ('joints[2].').
 */
export function writeJointParams(f64: Float64Array, i32: Int32Array, base: number, p: JointParams, prefix: string): void {
  for (const key of NUMERIC) {
    const v = p[key];
    if (v === undefined) continue;
    if (typeof v !== 'number') throw invalidArgument(prefix + key, 'a number', v);
    f64[(base + JOINT_PARAMS[key]) >> 3] = v;
  }
  if (p.targetSpace !== undefined) {
    const code = ['world', 'parent'].indexOf(p.targetSpace);
    if (code < 0) throw invalidArgument(prefix + 'targetSpace', "'world' or 'parent'", p.targetSpace);
    i32[(base + JOINT_PARAMS.targetSpace) >> 2] = code;
  }
  if (p.kinematic !== undefined) {
    if (typeof p.kinematic !== 'boolean') throw invalidArgument(prefix + 'kinematic', 'a boolean', p.kinematic);
    i32[(base + JOINT_PARAMS.kinematic) >> 2] = p.kinematic ? 1 : 0;
  }
  if (p.limitSwing !== undefined) {
    checkVector(p.limitSwing, 2, prefix + 'limitSwing');
    for (let c = 0; c < 2; c++) f64[((base + JOINT_PARAMS.limitSwing) >> 3) + c] = p.limitSwing[c]!;
  }
  if (p.limitTwist !== undefined) {
    checkVector(p.limitTwist, 2, prefix + 'limitTwist');
    for (let c = 0; c < 2; c++) f64[((base + JOINT_PARAMS.limitTwist) >> 3) + c] = p.limitTwist[c]!;
  }
  if (p.gravity !== undefined) {
    checkVector(p.gravity, 3, prefix + 'gravity');
    for (let c = 0; c < 3; c++) f64[((base + JOINT_PARAMS.gravity) >> 3) + c] = component(p.gravity, c);
  }
  if (p.limitRest !== undefined) {
    checkVector(p.limitRest, 4, prefix + 'limitRest');
    for (let c = 0; c < 4; c++) f64[((base + JOINT_PARAMS.limitRest) >> 3) + c] = component(p.limitRest, c);
  }
  if (p.collisionMask !== undefined) {
    // 32 bits: -1 or 0xffffffff for every group (a signed or an unsigned reading of the same bits).
    i32[(base + JOINT_PARAMS.collisionMask) >> 2] = integerInRange(p.collisionMask, prefix + 'collisionMask', -(2 ** 31), 2 ** 32 - 1) | 0;
  }
}

/** Reads a pdl_JointParams at byte address base. */
export function readJointParams(f64: Float64Array, i32: Int32Array, base: number): ResolvedJointParams {
  return {
    settlingTime: f64[(base + JOINT_PARAMS.settlingTime) >> 3]!,
    dampingRatio: f64[(base + JOINT_PARAMS.dampingRatio) >> 3]!,
    inertia: f64[(base + JOINT_PARAMS.inertia) >> 3]!,
    mass: f64[(base + JOINT_PARAMS.mass) >> 3]!,
    weight: f64[(base + JOINT_PARAMS.weight) >> 3]!,
    maxAngle: f64[(base + JOINT_PARAMS.maxAngle) >> 3]!,
    wind: f64[(base + JOINT_PARAMS.wind) >> 3]!,
    targetSpace: i32[(base + JOINT_PARAMS.targetSpace) >> 2] === 1 ? 'parent' : 'world',
    kinematic: i32[(base + JOINT_PARAMS.kinematic) >> 2] === 1,
    collisionRadius: f64[(base + JOINT_PARAMS.collisionRadius) >> 3]!,
    collisionMask: i32[(base + JOINT_PARAMS.collisionMask) >> 2]!,
    limitSwing: [f64[(base + JOINT_PARAMS.limitSwing) >> 3]!, f64[((base + JOINT_PARAMS.limitSwing) >> 3) + 1]!],
    limitRest: [0, 1, 2, 3].map((c) => f64[((base + JOINT_PARAMS.limitRest) >> 3) + c]!) as unknown as [number, number, number, number],
    twistSettlingTime: f64[(base + JOINT_PARAMS.twistSettlingTime) >> 3]!,
    twistDampingRatio: f64[(base + JOINT_PARAMS.twistDampingRatio) >> 3]!,
    limitTwist: [f64[(base + JOINT_PARAMS.limitTwist) >> 3]!, f64[((base + JOINT_PARAMS.limitTwist) >> 3) + 1]!],
    gravity: [0, 1, 2].map((c) => f64[((base + JOINT_PARAMS.gravity) >> 3) + c]!) as unknown as Vec3,
  };
}
