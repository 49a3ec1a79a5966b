import { ERROR_INFO, FIELD_NAMES, Status } from './abi.js';

/** What went wrong, as a stable string for `switch` and tests. */
export type PendulaErrorCode =
  /** A value that is not a number, a wrong type, an unknown option or enum value. */
  | 'INVALID_ARGUMENT'
  /** A finite number outside its documented range. */
  | 'OUT_OF_RANGE'
  /** A tree whose joints are not given parents first, with a cycle or an unknown parent. */
  | 'INVALID_STRUCTURE'
  /** A joint index outside the tree. */
  | 'UNKNOWN_JOINT'
  /** A world or tree used after `dispose()`. */
  | 'DISPOSED'
  /** The WASM heap could not grow; nothing was changed. */
  | 'OUT_OF_MEMORY'
  /** 65,535 live worlds, trees or cloths in this instance already; nothing was changed. */
  | 'LIMIT_REACHED'
  /** The module could not be fetched, compiled or instantiated. */
  | 'LOAD_FAILED'
  /** The module's ABI version or struct layout is not the one this package was built for. */
  | 'ABI_MISMATCH'
  /**
   * A view (a typed array) kept after its tree or cloth was disposed was written: found by the
   * stale-view guard of `loadPendula({ debug: true })`, at the next `world.step()`.
   */
  | 'STALE_VIEW'
  /** The module trapped; this instance is dead, load a new one. */
  | 'ABORTED'
  /** An invalid handle reached the core (a bug of this package: please report it). */
  | 'INVALID_HANDLE';

/**
 * The one error class of Pendula. Its message names the field and the value at fault; a call
 * that throws it has changed nothing.
 */
export class PendulaError extends Error {
  override readonly name = 'PendulaError';
  /** The kind of failure. */
  readonly code: PendulaErrorCode;
  /** The field at fault, as written in the call (`'joints[2].settlingTime'`), if any. */
  readonly field: string | undefined;
  /** The offending value, if any. */
  readonly value: unknown;

  constructor(code: PendulaErrorCode, message: string, field?: string, value?: unknown) {
    super(message);
    this.code = code;
    this.field = field;
    this.value = value;
  }
}

const CODES: Record<number, PendulaErrorCode> = {
  [Status.InvalidArgument]: 'INVALID_ARGUMENT',
  [Status.OutOfRange]: 'OUT_OF_RANGE',
  [Status.InvalidStructure]: 'INVALID_STRUCTURE',
  [Status.InvalidHandle]: 'INVALID_HANDLE',
  [Status.OutOfMemory]: 'OUT_OF_MEMORY',
  [Status.LimitReached]: 'LIMIT_REACHED',
  [Status.UnknownJoint]: 'UNKNOWN_JOINT',
};

const UNITS: Partial<Record<string, string>> = {
  offset: ' m', tail: ' m', settlingTime: ' s', maxAngle: ' rad', mass: ' kg', maxStep: ' s',
  dt: ' s', displacement: ' m', rootPosition: ' m', duration: ' s', 'wind.strength': ' m/s²', 'wind.gustFrequency': ' Hz',
  collisionRadius: ' m', radius: ' m', halfLength: ' m', limitSwing: ' rad', limitTwist: ' rad', twist: ' rad',
  twistSettlingTime: ' s', gravity: ' m/s²',
};

/** How a failure's field is written for the call it came from. */
export interface ErrorContext {
  /** Prefix of joint fields: `'joints'` for addTree (→ `joints[2].tail`), none elsewhere. */
  jointArray?: boolean;
  /** Number of joints of the tree, for unknown-joint messages. */
  jointCount?: number;
  /**
   * The array whose entry the error's joint index names, instead of a joint: `'transforms'` for
   * `world.setRootTransforms` (→ `transforms[3].rootRotation`).
   */
  entryArray?: string;
}

/** Reads `pdl_LastError()` and turns it into a PendulaError with a message for people. */
export function errorFromCore(view: DataView, ptr: number, ctx: ErrorContext = {}): PendulaError {
  const status = view.getInt32(ptr + ERROR_INFO.status, true);
  const fieldId = view.getInt32(ptr + ERROR_INFO.field, true);
  const joint = view.getInt32(ptr + ERROR_INFO.joint, true);
  const component = view.getInt32(ptr + ERROR_INFO.component, true);
  const value = view.getFloat64(ptr + ERROR_INFO.value, true);
  const min = view.getFloat64(ptr + ERROR_INFO.min, true);
  const max = view.getFloat64(ptr + ERROR_INFO.max, true);
  const code = CODES[status] ?? 'INVALID_ARGUMENT';
  const name = FIELD_NAMES[fieldId] ?? `field ${fieldId}`;
  const unit = UNITS[name] ?? '';

  if (name.startsWith('snapshot')) {
    return new PendulaError(code, snapshotMessage(status, name, value, min, component, joint), 'snapshot', value);
  }

  let path: string = name + (component >= 0 ? `[${component}]` : '');
  if (joint >= 0 && fieldId !== 3) {
    path = ctx.entryArray ? `${ctx.entryArray}[${joint}].${path}` : ctx.jointArray ? `joints[${joint}].${path}` : `${path} (joint ${joint})`;
  }

  let message: string;
  if (status === Status.UnknownJoint) {
    const n = ctx.jointCount ?? max + 1;
    message = `joint ${value} does not exist: this tree has ${n} joint${n === 1 ? '' : 's'} (0..${n - 1})`;
  } else if (status === Status.InvalidStructure && name === 'parent') {
    if (value < -1) message = `${path} must be -1 (a root) or the index of an earlier joint, got ${value}`;
    else if (value === joint) message = `${path} is ${value}: a joint cannot be its own parent (a cycle)`;
    else if (ctx.jointCount !== undefined && value >= ctx.jointCount)
      message = `${path} is ${value}, which is not a joint of this tree (give -1 for a root or an earlier joint's index)`;
    else message = `${path} is ${value}: parents must come before their children (joint ${joint} is given before joint ${value}; a cycle shows this way too)`;
  } else if (name === 'tail' && component < 0) {
    message = `${path} must have a length of at least ${min} m, got ${value}`;
  } else if (name === 'rootRotation' && component < 0) {
    message = `${path} must be a unit quaternion [x, y, z, w] (length in [${min}, ${max}]), got length ${value}`;
  } else if (name === 'joints') {
    message = `joints must hold ${min} to ${max} joints, got ${value}`;
  } else if (status === Status.InvalidHandle) {
    message = `invalid ${name} handle ${value}: it was destroyed`;
  } else if (status === Status.LimitReached) {
    message = `at most ${value} ${name}s can be alive at once in one instance (their ids hold a 16-bit index): dispose some, or load another instance (nothing was changed)`;
  } else if (status === Status.OutOfMemory) {
    message = `out of memory while creating a ${name}: the WebAssembly heap could not grow (nothing was changed)`;
  } else if (status === Status.InvalidArgument && Number.isNaN(value)) {
    message = `${path} must be a finite number, got NaN`;
  } else if (status === Status.InvalidArgument && !Number.isFinite(value)) {
    message = `${path} must be a finite number, got ${value}`;
  } else if (status === Status.InvalidArgument) {
    message = `${path} has an invalid value ${value}`;
  } else if (name === 'dt') {
    message = `dt must be in (0, ${max}] s, got ${value}`;
  } else if (min === -max) {
    message = `${path} must be within ±${max}${unit}, got ${value}`;
  } else {
    message = `${path} must be in [${min}, ${max}]${unit}, got ${value}`;
  }
  return new PendulaError(code, message, path, value);
}

/** Why `world.restore()` (or `snapshot()`) refused: `component` is the tree's index in the world. */
function snapshotMessage(status: number, name: string, value: number, min: number, component: number, joint: number): string {
  const tree = `tree ${component}`;
  const same = 'restore needs the same world structure (the same trees, in the same order, with the same joints)';
  switch (name) {
    case 'snapshot':
      if (status === Status.OutOfRange) return `this world is too large for a snapshot (${value} bytes; at most ${2 ** 31 - 1})`;
      if (Number.isNaN(value)) return 'no snapshot was given';
      return `the snapshot is truncated: it has ${value} bytes, but needs ${min}`;
    case 'snapshot.magic':
      return "these bytes are not a Pendula snapshot (they do not start with 'PDLS'): use the bytes of world.snapshot()";
    case 'snapshot.version':
      return `the snapshot was made by a Pendula core of ABI version ${value}, but this one has version ${min}: snapshots do not cross versions`;
    case 'snapshot.checksum':
      return 'the snapshot is corrupted: its checksum does not match its contents';
    case 'snapshot.trees':
      return `the snapshot holds ${value} tree${value === 1 ? '' : 's'}, but this world has ${min}: ${same}`;
    case 'snapshot.treeId':
      return `the snapshot's ${tree} (id ${value}) is no longer this world's ${tree} (id ${min}): a tree was disposed and another added since the snapshot; ${same}`;
    case 'snapshot.jointCount':
      return `the snapshot's ${tree} has ${value} joint${value === 1 ? '' : 's'}, but this world's ${tree} has ${min}: ${same}`;
    case 'snapshot.structure':
      return `the snapshot's ${tree} has other joints (parents, offsets or tails) than this world's ${tree}: ${same}`;
    case 'snapshot.colliders':
      if (component < 0) return `the snapshot holds ${value} collider${value === 1 ? '' : 's'}, but this world has ${min}: restore needs the same colliders, in the same order`;
      return `the snapshot's collider ${component} is not this world's collider ${component} (another shape, size, group or joint it rides on): restore needs the same colliders, in the same order`;
    case 'snapshot.world':
      return 'the snapshot was taken of a world with other options (integrator, settling, tolerance, maxStep, iterations, aggregate or sleep) than this one';
    default: {
      const where = component < 0 ? 'the world' : joint < 0 ? tree : `${tree}, joint ${joint}`;
      return `the snapshot holds a value that no step produces (${where}) although its checksum matches: it was not made by world.snapshot()`;
    }
  }
}

/** A TypeScript-side check failed before anything reached the core. */
export function invalidArgument(field: string, expected: string, value: unknown): PendulaError {
  return new PendulaError('INVALID_ARGUMENT', `${field} must be ${expected}, got ${describe(value)}`, field, value);
}

export function describe(value: unknown): string {
  if (typeof value === 'string') return `'${value}'`;
  if (Array.isArray(value)) return `[${value.map(describe).join(', ')}]`;
  if (value === null || typeof value !== 'object') return String(value);
  if (ArrayBuffer.isView(value)) return `${value.constructor.name}(${(value as unknown as ArrayLike<number>).length})`;
  return 'an object';
}
