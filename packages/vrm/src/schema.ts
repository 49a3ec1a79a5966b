import { PendulaError } from '@pendula/core';

/**
 * The spring-bone settings of one VRM joint, as the file gives them (the defaults filled in).
 * Lengths and speeds are world units, as VRM's update rule reads them.
 */
export interface VRMJointSettings {
  /** How fast the bone returns to its rest direction, world units/s of the tail. */
  stiffness: number;
  /** The share of the tail's velocity lost per frame, in [0, 1]. */
  dragForce: number;
  /** The tail's pull along `gravityDir`, world units/s. */
  gravityPower: number;
  /** World space, unit length. */
  gravityDir: [number, number, number];
  /** The radius of the tail against colliders, world units. */
  hitRadius: number;
}

/** One simulated VRM joint: a node and where its bar points. */
export interface VRMJointData extends VRMJointSettings {
  /** glTF node index of the bone. */
  node: number;
  /**
   * glTF node index of its tail (VRM 1.0: the next joint of the spring; 0.x: the node's first
   * child), or null for a virtual tail (`virtualTail`).
   */
  tail: number | null;
  /** With `tail` null: the tail in the node's own frame and units (0.x: 7 cm along the node's offset). */
  virtualTail: [number, number, number] | null;
}

/** A collider shape, in its node's frame and units. */
export type VRMColliderShape = 'sphere' | 'capsule' | 'plane' | 'insideSphere' | 'insideCapsule';

/** A VRM collider on a node. */
export interface VRMColliderData {
  /** glTF node index. */
  node: number;
  shape: VRMColliderShape;
  /** The shape's centre (sphere), one end (capsule) or a point on it (plane), in the node's frame. */
  offset: [number, number, number];
  /** Node units; 0 for a plane. */
  radius: number;
  /** The capsule's other end, in the node's frame (= offset for the other shapes). */
  tail: [number, number, number];
  /** The plane's normal, in the node's frame (the free side); [0, 0, 1] otherwise. */
  normal: [number, number, number];
}

/** A named set of colliders. */
export interface VRMColliderGroupData {
  name: string;
  /** Indices into `colliders`. */
  colliders: number[];
}

/** A chain (1.0 spring, or one root of a 0.x bone group) of joints with the colliders it meets. */
export interface VRMSpringData {
  name: string;
  /** Simulated joints, parents first. */
  joints: VRMJointData[];
  /** Indices into `colliderGroups`. */
  colliderGroups: number[];
  /** glTF node index of the spring's `center` (its tails move in that node's space), or null. */
  center: number | null;
}

/** Everything a VRM file says about its spring bones, by glTF node index. */
export interface VRMSpringBoneData {
  /** `'1.0'`: VRMC_springBone; `'0.x'`: VRM's secondaryAnimation; `'none'`: neither was found. */
  version: '1.0' | '0.x' | 'none';
  colliders: VRMColliderData[];
  colliderGroups: VRMColliderGroupData[];
  springs: VRMSpringData[];
  /**
   * What was skipped or replaced by a fallback, one line each, naming the JSON path and the value
   * (empty for a well-formed file). With `strict: true` the first of these is thrown instead.
   */
  warnings: string[];
}

/** Options of {@link readVRMSpringBones}. */
export interface ReadVRMOptions {
  /**
   * Throw a `PendulaError` (code `INVALID_ARGUMENT`, the JSON path as `field`) at the first
   * malformed part instead of skipping it with a warning. @default false
   */
  strict?: boolean;
  /**
   * Read `VRMC_springBone_extended_collider` (planes, inside spheres and capsules); false takes
   * every collider's `VRMC_springBone` shape, as a reader without the extension does. @default true
   */
  extendedColliders?: boolean;
}

/** The glTF JSON as far as this module reads it. */
interface GLTFJson {
  nodes?: { children?: number[]; translation?: number[]; name?: string }[];
  extensionsUsed?: string[];
  extensions?: Record<string, unknown>;
}

export const SPRING_BONE = 'VRMC_springBone';
export const EXTENDED_COLLIDER = 'VRMC_springBone_extended_collider';
const SPEC_VERSIONS = new Set(['1.0', '1.0-beta']);
const EXTENDED_SPEC_VERSIONS = new Set(['1.0']);

type Obj = Record<string, unknown>;
const isObject = (v: unknown): v is Obj => v !== null && typeof v === 'object' && !Array.isArray(v);
const show = (v: unknown): string => {
  try {
    const s = JSON.stringify(v);
    return s === undefined ? String(v) : s.length > 80 ? s.slice(0, 77) + '...' : s;
  } catch {
    return String(v);
  }
};

class Reader {
  readonly warnings: string[] = [];
  constructor(readonly strict: boolean, readonly nodeCount: number) {}

  /** A malformed part: thrown (strict) or recorded, and the caller skips or falls back. */
  bad(path: string, value: unknown, what: string): void {
    const message = `${path} ${what}, got ${show(value)}`;
    if (this.strict) throw new PendulaError('INVALID_ARGUMENT', `VRM: ${message}`, path, value);
    this.warnings.push(message);
  }

  number(o: Obj, key: string, path: string, fallback: number, min = -Infinity, max = Infinity): number {
    const v = o[key];
    if (v === undefined) return fallback;
    if (typeof v !== 'number' || !Number.isFinite(v) || v < min || v > max) {
      this.bad(`${path}.${key}`, v, `must be a finite number${min > -Infinity ? ` in [${min}, ${max}]` : ''}: ${fallback} taken`);
      return typeof v === 'number' && Number.isFinite(v) ? Math.min(max, Math.max(min, v)) : fallback;
    }
    return v;
  }

  vec(v: unknown, path: string, fallback: [number, number, number]): [number, number, number] {
    if (v === undefined) return [...fallback];
    if (Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && Number.isFinite(x))) return [v[0], v[1], v[2]];
    if (isObject(v) && ['x', 'y', 'z'].every((k) => v[k] === undefined || (typeof v[k] === 'number' && Number.isFinite(v[k] as number)))) {
      return [(v.x as number | undefined) ?? 0, (v.y as number | undefined) ?? 0, (v.z as number | undefined) ?? 0];
    }
    this.bad(path, v, `must be 3 finite numbers: [${fallback.join(', ')}] taken`);
    return [...fallback];
  }

  node(v: unknown, path: string): number | null {
    if (typeof v === 'number' && Number.isInteger(v) && v >= 0 && v < this.nodeCount) return v;
    this.bad(path, v, `must be a node index in [0, ${this.nodeCount - 1}]: skipped`);
    return null;
  }

  array(v: unknown, path: string): unknown[] {
    if (v === undefined) return [];
    if (Array.isArray(v)) return v;
    this.bad(path, v, 'must be an array: skipped');
    return [];
  }
}

function unit(v: [number, number, number]): [number, number, number] | null {
  const l = Math.hypot(v[0], v[1], v[2]);
  return l > 0 ? [v[0] / l, v[1] / l, v[2] / l] : null;
}

/**
 * Reads the spring bones of a VRM from its glTF JSON (`gltf.parser.json`, or the JSON chunk of a
 * `.vrm` file): VRM 1.0's `VRMC_springBone` with `VRMC_springBone_extended_collider`, or else VRM
 * 0.x's `secondaryAnimation`. Needs neither three.js nor three-vrm.
 *
 * Malformed or partial parts fall back as three-vrm does and are listed in `warnings` (or throw
 * with `strict`): an unknown `specVersion` of VRMC_springBone skips the extension (then 0.x is
 * tried); an unknown extended-collider `specVersion`, or an extended shape that is not a sphere,
 * capsule or plane, takes the collider's VRMC_springBone shape; a collider with no valid shape, a
 * node, collider or collider-group index out of range, and a joint whose next joint is not one of
 * its descendants (the spring is not a chain) are skipped (the spring is cut there: the joint
 * before the break keeps a bar to that next joint only if it is a descendant); settings out of
 * range are clamped (dragForce to [0, 1], stiffness, gravityPower, hitRadius to >= 0), a zero
 * gravityDir takes [0, -1, 0]. Missing values take the spec's defaults: stiffness 1, dragForce
 * 0.5 (1.0) or 0.4 (0.x), gravityPower 0, gravityDir [0, -1, 0], hitRadius 0.
 * @throws PendulaError `INVALID_ARGUMENT` when `json` is not an object, and with `strict` at the
 *   first malformed part (`field`: its JSON path, `value`: what it held).
 */
export function readVRMSpringBones(json: unknown, options: ReadVRMOptions = {}): VRMSpringBoneData {
  if (!isObject(json)) throw new PendulaError('INVALID_ARGUMENT', `VRM: the glTF JSON must be an object, got ${show(json)}`, 'json', json);
  if (options === null || typeof options !== 'object') throw new PendulaError('INVALID_ARGUMENT', `VRM: options must be an object, got ${show(options)}`, 'options', options);
  const g = json as GLTFJson;
  const nodes = Array.isArray(g.nodes) ? g.nodes : [];
  const r = new Reader(options.strict === true, nodes.length);
  const ext = isObject(g.extensions) ? g.extensions : {};
  const out: VRMSpringBoneData = { version: 'none', colliders: [], colliderGroups: [], springs: [], warnings: r.warnings };
  if (ext[SPRING_BONE] !== undefined) {
    if (read1(ext[SPRING_BONE], r, nodes, out, options.extendedColliders !== false)) return out;
  }
  const vrm0 = ext.VRM;
  if (isObject(vrm0) && vrm0.secondaryAnimation !== undefined) read0(vrm0.secondaryAnimation, r, nodes, out);
  return out;
}

function read1(e: unknown, r: Reader, nodes: NonNullable<GLTFJson['nodes']>, out: VRMSpringBoneData, extended: boolean): boolean {
  const P = `extensions.${SPRING_BONE}`;
  if (!isObject(e)) { r.bad(P, e, 'must be an object: the extension is skipped'); return false; }
  if (!SPEC_VERSIONS.has(e.specVersion as string)) {
    r.bad(`${P}.specVersion`, e.specVersion, `must be one of ${[...SPEC_VERSIONS].join(', ')}: the extension is skipped`);
    return false;
  }
  out.version = '1.0';
  // Colliders, by their index in the file (a skipped one leaves a hole that groups do not take).
  const index = new Map<number, number>();
  r.array(e.colliders, `${P}.colliders`).forEach((c, i) => {
    const path = `${P}.colliders[${i}]`;
    if (!isObject(c)) { r.bad(path, c, 'must be an object: skipped'); return; }
    const node = r.node(c.node, `${path}.node`);
    if (node === null) return;
    let shape: VRMColliderData | null = null;
    const x = isObject(c.extensions) ? c.extensions[EXTENDED_COLLIDER] : undefined;
    if (extended && x !== undefined) {
      const xp = `${path}.extensions.${EXTENDED_COLLIDER}`;
      if (!isObject(x) || !EXTENDED_SPEC_VERSIONS.has(x.specVersion as string)) {
        r.bad(`${xp}.specVersion`, isObject(x) ? x.specVersion : x, `must be ${[...EXTENDED_SPEC_VERSIONS].join(', ')}: the ${SPRING_BONE} shape taken`);
      } else {
        shape = readShape(x.shape, `${xp}.shape`, node, r, true);
        if (!shape) r.bad(`${xp}.shape`, x.shape, `must hold a sphere, capsule or plane: the ${SPRING_BONE} shape taken`);
      }
    }
    if (!shape) shape = readShape(c.shape, `${path}.shape`, node, r, false);
    if (!shape) { r.bad(`${path}.shape`, c.shape, 'must hold a sphere or a capsule: the collider is skipped'); return; }
    index.set(i, out.colliders.length);
    out.colliders.push(shape);
  });
  const groupIndex = new Map<number, number>();
  r.array(e.colliderGroups, `${P}.colliderGroups`).forEach((gr, i) => {
    const path = `${P}.colliderGroups[${i}]`;
    if (!isObject(gr)) { r.bad(path, gr, 'must be an object: skipped'); return; }
    const cs: number[] = [];
    r.array(gr.colliders, `${path}.colliders`).forEach((k, j) => {
      const at = typeof k === 'number' ? index.get(k) : undefined;
      if (at === undefined) r.bad(`${path}.colliders[${j}]`, k, 'must be the index of a valid collider: skipped');
      else cs.push(at);
    });
    groupIndex.set(i, out.colliderGroups.length);
    out.colliderGroups.push({ name: typeof gr.name === 'string' ? gr.name : `colliderGroup${i}`, colliders: cs });
  });
  r.array(e.springs, `${P}.springs`).forEach((s, i) => {
    const path = `${P}.springs[${i}]`;
    if (!isObject(s)) { r.bad(path, s, 'must be an object: skipped'); return; }
    const groups: number[] = [];
    r.array(s.colliderGroups, `${path}.colliderGroups`).forEach((k, j) => {
      const at = typeof k === 'number' ? groupIndex.get(k) : undefined;
      if (at === undefined) r.bad(`${path}.colliderGroups[${j}]`, k, 'must be the index of a collider group: skipped');
      else groups.push(at);
    });
    const center = s.center === undefined ? null : r.node(s.center, `${path}.center`);
    const list = r.array(s.joints, `${path}.joints`);
    const joints: VRMJointData[] = [];
    let prev: { node: number; o: Obj; path: string } | null = null;
    list.forEach((j, k) => {
      const jp = `${path}.joints[${k}]`;
      if (!isObject(j)) { r.bad(jp, j, 'must be an object: skipped'); return; }
      const node = r.node(j.node, `${jp}.node`);
      if (node === null) return;
      if (prev) {
        if (isDescendant(nodes, prev.node, node)) {
          joints.push({ node: prev.node, tail: node, virtualTail: null, ...settings(prev.o, prev.path, r, 0.5) });
        } else {
          r.bad(`${jp}.node`, node, `must be a descendant of the joint before it (node ${prev.node}): the spring is cut there, node ${prev.node} is not simulated`);
        }
      }
      prev = { node, o: j, path: jp };
    });
    if (list.length > 0 && joints.length === 0 && list.length < 2) r.bad(`${path}.joints`, list.length, 'must list at least 2 joints (the last is the tail): nothing simulated');
    out.springs.push({ name: typeof s.name === 'string' ? s.name : `spring${i}`, joints, colliderGroups: groups, center });
  });
  return true;
}

function read0(sa: unknown, r: Reader, nodes: NonNullable<GLTFJson['nodes']>, out: VRMSpringBoneData): void {
  const P = 'extensions.VRM.secondaryAnimation';
  if (!isObject(sa)) { r.bad(P, sa, 'must be an object: skipped'); return; }
  out.version = '0.x';
  // 0.x collider groups: one node each, spheres whose offsets are in Unity's axes (z flipped).
  r.array(sa.colliderGroups, `${P}.colliderGroups`).forEach((gr, i) => {
    const path = `${P}.colliderGroups[${i}]`;
    const cs: number[] = [];
    const node = isObject(gr) ? r.node(gr.node, `${path}.node`) : (r.bad(path, gr, 'must be an object: skipped'), null);
    if (node !== null && isObject(gr)) {
      r.array(gr.colliders, `${path}.colliders`).forEach((c, j) => {
        const cp = `${path}.colliders[${j}]`;
        if (!isObject(c)) { r.bad(cp, c, 'must be an object: skipped'); return; }
        const o = r.vec(c.offset, `${cp}.offset`, [0, 0, 0]);
        const offset: [number, number, number] = [o[0], o[1], -o[2]];
        cs.push(out.colliders.length);
        out.colliders.push({ node, shape: 'sphere', offset, radius: r.number(c, 'radius', cp, 0, 0), tail: offset, normal: [0, 0, 1] });
      });
    }
    out.colliderGroups.push({ name: `colliderGroup${i}`, colliders: cs });
  });
  r.array(sa.boneGroups, `${P}.boneGroups`).forEach((bg, i) => {
    const path = `${P}.boneGroups[${i}]`;
    if (!isObject(bg)) { r.bad(path, bg, 'must be an object: skipped'); return; }
    // 0.x spells it "stiffiness".
    const s = settings({ ...bg, stiffness: bg.stiffiness ?? bg.stiffness }, path, r, 0.4);
    const groups: number[] = [];
    r.array(bg.colliderGroups, `${path}.colliderGroups`).forEach((k, j) => {
      if (typeof k === 'number' && Number.isInteger(k) && k >= 0 && k < out.colliderGroups.length) groups.push(k);
      else r.bad(`${path}.colliderGroups[${j}]`, k, 'must be the index of a collider group: skipped');
    });
    // center -1 (what exporters write for none) or absent: none.
    const center = bg.center === undefined || bg.center === -1 ? null : r.node(bg.center, `${path}.center`);
    r.array(bg.bones, `${path}.bones`).forEach((b, k) => {
      const root = r.node(b, `${path}.bones[${k}]`);
      if (root === null) return;
      // Every node under the root is a joint; its tail is its first child, or 7 cm along its
      // own offset (in its own frame) at a chain's end.
      const joints: VRMJointData[] = [];
      const stack = [root];
      const seen = new Set<number>();
      while (stack.length) {
        const n = stack.pop()!;
        if (seen.has(n)) continue;  // (a cyclic node graph: each node once)
        seen.add(n);
        const children = (nodes[n]?.children ?? []).filter((c) => Number.isInteger(c) && c >= 0 && c < nodes.length);
        let virtualTail: [number, number, number] | null = null;
        if (children.length === 0) {
          const t = nodes[n]?.translation;
          const d = unit(Array.isArray(t) && t.length === 3 ? [t[0]!, t[1]!, t[2]!] : [0, 0, 0]) ?? [0, 1, 0];
          virtualTail = [d[0] * 0.07, d[1] * 0.07, d[2] * 0.07];
        }
        joints.push({ node: n, tail: children.length ? children[0]! : null, virtualTail, ...s });
        for (let c = children.length - 1; c >= 0; c--) stack.push(children[c]!);
      }
      out.springs.push({ name: `${typeof bg.comment === 'string' && bg.comment ? bg.comment : `boneGroup${i}`}/${nodes[root]?.name ?? root}`, joints, colliderGroups: groups, center });
    });
  });
}

function settings(o: Obj, path: string, r: Reader, drag: number): VRMJointSettings {
  const dir = r.vec(o.gravityDir, `${path}.gravityDir`, [0, -1, 0]);
  let gravityDir = unit(dir);
  if (!gravityDir) {
    r.bad(`${path}.gravityDir`, o.gravityDir, 'must be a non-zero vector: [0, -1, 0] taken');
    gravityDir = [0, -1, 0];
  }
  return {
    stiffness: r.number(o, 'stiffness', path, 1, 0),
    dragForce: r.number(o, 'dragForce', path, drag, 0, 1),
    gravityPower: r.number(o, 'gravityPower', path, 0, 0),
    gravityDir,
    hitRadius: r.number(o, 'hitRadius', path, 0, 0),
  };
}

function readShape(s: unknown, path: string, node: number, r: Reader, extended: boolean): VRMColliderData | null {
  if (!isObject(s)) return null;
  const inside = (o: Obj, p: string): boolean => {
    if (!extended || o.inside === undefined) return false;
    if (typeof o.inside !== 'boolean') { r.bad(`${p}.inside`, o.inside, 'must be a boolean: false taken'); return false; }
    return o.inside;
  };
  if (isObject(s.sphere)) {
    const p = `${path}.sphere`;
    const offset = r.vec(s.sphere.offset, `${p}.offset`, [0, 0, 0]);
    const radius = r.number(s.sphere, 'radius', p, 0, 0);
    const inner = inside(s.sphere, p);
    if (inner && !(radius > 0)) { r.bad(`${p}.radius`, radius, 'must be > 0 for an inside sphere: skipped'); return null; }
    return { node, shape: inner ? 'insideSphere' : 'sphere', offset, radius, tail: offset, normal: [0, 0, 1] };
  }
  if (isObject(s.capsule)) {
    const p = `${path}.capsule`;
    const offset = r.vec(s.capsule.offset, `${p}.offset`, [0, 0, 0]);
    const radius = r.number(s.capsule, 'radius', p, 0, 0);
    const tail = r.vec(s.capsule.tail, `${p}.tail`, [0, 0, 0]);
    const inner = inside(s.capsule, p);
    if (inner && !(radius > 0)) { r.bad(`${p}.radius`, radius, 'must be > 0 for an inside capsule: skipped'); return null; }
    return { node, shape: inner ? 'insideCapsule' : 'capsule', offset, radius, tail, normal: [0, 0, 1] };
  }
  if (extended && isObject(s.plane)) {
    const p = `${path}.plane`;
    const offset = r.vec(s.plane.offset, `${p}.offset`, [0, 0, 0]);
    let normal = unit(r.vec(s.plane.normal, `${p}.normal`, [0, 0, 1]));
    if (!normal) { r.bad(`${p}.normal`, s.plane.normal, 'must be a non-zero vector: [0, 0, 1] taken'); normal = [0, 0, 1]; }
    return { node, shape: 'plane', offset, radius: 0, tail: offset, normal };
  }
  return null;
}

function isDescendant(nodes: NonNullable<GLTFJson['nodes']>, ancestor: number, node: number): boolean {
  const stack = [...(nodes[ancestor]?.children ?? [])];
  const seen = new Set<number>();
  while (stack.length) {
    const n = stack.pop()!;
    if (n === node) return true;
    if (seen.has(n)) continue;
    seen.add(n);
    stack.push(...(nodes[n]?.children ?? []));
  }
  return false;
}
