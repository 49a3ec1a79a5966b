// Shared by the core suites: one loaded module, single pendulums, measured settling times.
import { expect } from 'vitest';
import { loadPendula, PendulaError, type Pendula, type WorldOptions } from '@pendula/core';

let shared: Promise<Pendula> | undefined;
/** One instance for the whole file (loading is ~ms, but worlds of one test share nothing). */
export function pendula(): Promise<Pendula> {
  shared ??= loadPendula();
  return shared;
}

export interface Trajectory {
  /** |e| after each step: angle[k] at t = (k + 1) dt. */
  angle: number[];
  dt: number;
  /** The push's angle, atan(push / length): the error at t = 0. */
  e0: number;
}

/** A hanging pendulum (bar [0, -length, 0]) pushed sideways, then stepped at dt. */
export async function pushAndRecord(
  options: WorldOptions, settlingTime: number, dampingRatio: number, dt: number, duration: number,
  push = 0.1, length = 0.5,
): Promise<Trajectory> {
  const world = (await pendula()).createWorld(options);
  try {
    const tree = world.addTree({ joints: [{ parent: -1, tail: [0, -length, 0], settlingTime, dampingRatio }] });
    tree.perturb(0, [push, 0, 0]);
    const angle: number[] = [];
    const steps = Math.round(duration / dt);
    for (let k = 0; k < steps; k++) {
      world.step(dt);
      const e = tree.errors;
      angle.push(Math.hypot(e[0]!, e[1]!));
    }
    return { angle, dt, e0: Math.atan2(push, length) };
  } finally {
    world.dispose();
  }
}

/** The last time |e| is above tol·e0, interpolated between the samples around the crossing. */
export function measuredSettling(tr: Trajectory, tol: number): number {
  const band = tol * tr.e0;
  let prevT = 0, prev = tr.e0, last = 0;
  tr.angle.forEach((a, k) => {
    if (prev > band && a <= band) last = prevT + (tr.dt * (prev - band)) / (prev - a);
    prevT = (k + 1) * tr.dt;
    prev = a;
  });
  return last;
}

/** The PendulaError that fn throws (fails the test if it throws nothing or something else). */
export function thrown(fn: () => unknown): PendulaError {
  try {
    fn();
  } catch (e) {
    expect(e).toBeInstanceOf(PendulaError);
    return e as PendulaError;
  }
  throw new Error('expected a PendulaError, nothing was thrown');
}

/** Minimal stand-ins for three's Vector3 and Quaternion (the core takes them without depending on three): x, y, z (, w) fields and methods such as length(). */
export class Vector3 {
  readonly isVector3 = true;
  constructor(public x = 0, public y = 0, public z = 0) {}
  length(): number { return Math.hypot(this.x, this.y, this.z); }
}
export class Quaternion {
  readonly isQuaternion = true;
  constructor(public x = 0, public y = 0, public z = 0, public w = 1) {}
  length(): number { return Math.hypot(this.x, this.y, this.z, this.w); }
}
