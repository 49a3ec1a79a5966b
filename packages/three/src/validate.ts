// The adapter's option checks: numbers must be numbers, booleans booleans, objects objects, and an
// unknown option is named. Each builder prefixes its messages ('createRope: ...'). Internal.
import { PendulaError, type PendulaErrorCode } from '@pendula/core';

/** A value as a message shows it (never throws: a Symbol or a BigInt is written out too). */
export function describe(value: unknown): string {
  if (typeof value === 'string') return `'${value}'`;
  if (typeof value === 'bigint') return `${value}n`;
  if (typeof value === 'function') return 'a function';
  if (Array.isArray(value)) return `[${value.map(describe).join(', ')}]`;
  if (value === null || typeof value !== 'object') return String(value);
  return 'an object';
}

/** The error of an option: `${prefix}${field} must be ${what}, got ${value}`. */
export function optionError(prefix: string, field: string, what: string, value: unknown, code: PendulaErrorCode = 'INVALID_ARGUMENT'): PendulaError {
  return new PendulaError(code, `${prefix}${field} must be ${what}, got ${describe(value)}`, field, value);
}

/** Throws unless `options` is a plain object (not null, an array or a function) with only `keys`. */
export function checkOptionsObject(options: unknown, keys: readonly string[], prefix: string, field = 'options'): void {
  if (options === null || typeof options !== 'object' || Array.isArray(options)) {
    throw optionError(prefix, field, 'an object of options', options);
  }
  for (const key of Object.keys(options)) {
    if (!keys.includes(key)) {
      throw new PendulaError('INVALID_ARGUMENT', `${prefix}${field} has an unknown field '${key}' (known: ${keys.join(', ')})`, `${field}.${key}`, key);
    }
  }
}

/**
 * An optional number option: `fallback` when undefined, else a number in [min, max] (with
 * `integer`, an integer; with `above`, min excluded). NaN and non-numbers are INVALID_ARGUMENT,
 * numbers out of range OUT_OF_RANGE.
 */
export function numberOption(
  value: unknown, fallback: number, prefix: string, field: string,
  range: { min?: number; max?: number; above?: boolean; integer?: boolean } = {},
): number {
  if (value === undefined) return fallback;
  const { min = -Infinity, max = Infinity, above = false, integer = false } = range;
  const what = `${integer ? 'an integer' : 'a number'}${rangeText(min, max, above)}`;
  if (typeof value !== 'number' || Number.isNaN(value) || (integer && !Number.isInteger(value))) throw optionError(prefix, field, what, value);
  if (value > max || (above ? !(value > min) : value < min)) throw optionError(prefix, field, what, value, 'OUT_OF_RANGE');
  return value;
}

/** The world a builder puts its trees in (duck-typed: two copies of the core may be bundled). */
export function checkWorld(world: unknown, prefix: string): void {
  const ok = world !== null && typeof world === 'object' && typeof (world as { addTree?: unknown }).addTree === 'function';
  if (!ok) throw optionError(prefix, 'world', 'a World (pendula.createWorld())', world);
}

/** An optional boolean option. */
export function booleanOption(value: unknown, fallback: boolean, prefix: string, field: string): boolean {
  if (value === undefined) return fallback;
  if (typeof value !== 'boolean') throw optionError(prefix, field, 'a boolean', value);
  return value;
}

/** An optional function option (or undefined). */
export function checkFunction(value: unknown, prefix: string, field: string, what: string): void {
  if (value !== undefined && typeof value !== 'function') throw optionError(prefix, field, what, value);
}

/** An array of n numbers (finite when `finite`). */
export function checkNumbers(value: unknown, n: number, prefix: string, field: string, finite = false): asserts value is ArrayLike<number> {
  const ok = value !== null && typeof value === 'object' && (value as ArrayLike<unknown>).length === n;
  if (!ok) throw optionError(prefix, field, `an array of ${n} ${finite ? 'finite ' : ''}numbers`, value);
  for (let i = 0; i < n; i++) {
    const x = (value as ArrayLike<unknown>)[i];
    if (typeof x !== 'number' || (finite && !Number.isFinite(x))) throw optionError(prefix, `${field}[${i}]`, finite ? 'a finite number' : 'a number', x);
  }
}

const XYZW = ['x', 'y', 'z', 'w'] as const;

/**
 * Copies a vector (n = 3) or a quaternion (n = 4), given as an array-like of n numbers or an
 * `{ x, y, z[, w] }` object (a `Vector3`, a `Quaternion`), into `out`: each component a number.
 */
export function readVector(value: unknown, n: 3 | 4, out: number[], prefix: string, field: string): number[] {
  const object = value !== null && typeof value === 'object';
  // A Vector3 has a length() method: only a numeric length makes an array-like.
  const array = object && typeof (value as ArrayLike<unknown>).length === 'number';
  if (!object || (array && (value as ArrayLike<unknown>).length !== n)) {
    throw optionError(prefix, field, `an array of ${n} numbers or ${n === 3 ? 'an { x, y, z } object (a Vector3)' : 'an { x, y, z, w } object (a Quaternion)'}`, value);
  }
  for (let i = 0; i < n; i++) {
    const x = array ? (value as ArrayLike<unknown>)[i] : (value as Record<string, unknown>)[XYZW[i]!];
    if (typeof x !== 'number') throw optionError(prefix, array ? `${field}[${i}]` : `${field}.${XYZW[i]!}`, 'a number', x);
    out[i] = x;
  }
  return out;
}

function rangeText(min: number, max: number, above: boolean): string {
  if (min === -Infinity && max === Infinity) return '';
  if (max === Infinity) return ` ${above ? '>' : '>='} ${min}`;
  if (min === -Infinity) return ` <= ${max}`;
  return ` in ${above ? '(' : '['}${min}, ${max}]`;
}
