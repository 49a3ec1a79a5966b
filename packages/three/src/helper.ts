import {
  ArrowHelper, BufferAttribute, BufferGeometry, Color, LineBasicMaterial, LineSegments, Matrix4, Object3D, Points, PointsMaterial,
  Quaternion, Vector3,
} from 'three';
import type { PendulumRig, RigCollider } from './rig.js';
import { checkOptionsObject, numberOption } from './validate.js';

/** Options of {@link PendulumRigHelper}. */
export interface PendulumRigHelperOptions {
  /** Colour of the pendulum bars. @default 0xffaa00 */
  barColor?: number;
  /** Colour of the target directions. @default 0x5599ff */
  targetColor?: number;
  /** Colour of the last hit's arrow. @default 0xff3333 */
  hitColor?: number;
  /** Length of the hit arrow in world units per unit of strength, at most a quarter of `rig.size`. @default 1 */
  hitScale?: number;
  /** Colour of the rig's colliders (`rig.addCollider`), drawn as wire circles. @default 0x33cc66 */
  colliderColor?: number;
  /**
   * Colour of the contacts: a tick from each mass point that a collider pushed during the last step,
   * along the contact's normal. @default 0xff33ff
   */
  contactColor?: number;
  /** Length of the contact ticks, world units. @default 0.04 * rig.size */
  contactLength?: number;
}

/** A twist drawn, rad: smaller ones do not show. */
const TWIST_SHOWN = 0.01;

const SEGMENTS = 24;  // per circle
/** Line vertices of one collider's wire: 3 circles per sphere (2 spheres and 4 lines: a capsule; a square and its normal: a plane). */
function wireVertices(c: RigCollider): number {
  if (c.shape === 'plane') return 2 * 5;
  if (c.shape === 'capsule' || c.shape === 'insideCapsule') return 2 * (6 * SEGMENTS + 4);
  return 2 * 3 * SEGMENTS;
}
const _m = /*@__PURE__*/ new Matrix4();
const _p = /*@__PURE__*/ new Vector3();
const _q = /*@__PURE__*/ new Quaternion();
const _s = /*@__PURE__*/ new Vector3();
const _c = /*@__PURE__*/ new Vector3();
const _u = /*@__PURE__*/ new Vector3();
const _v = /*@__PURE__*/ new Vector3();
const _w = /*@__PURE__*/ new Vector3();
const _a = /*@__PURE__*/ new Vector3();
const _b = /*@__PURE__*/ new Vector3();
const _t = /*@__PURE__*/ new Quaternion();

const _origin = /*@__PURE__*/ new Vector3();
const _mid = /*@__PURE__*/ new Vector3();
const _axis = /*@__PURE__*/ new Vector3();

/** Writes x at out[k..k+3), returns k + 3. */
function put(out: Float32Array, k: number, x: Vector3): number {
  out[k] = x.x; out[k + 1] = x.y; out[k + 2] = x.z;
  return k + 3;
}

/** A circle of radius r about centre c in the plane of unit vectors u, v, as line segments. */
function circle(out: Float32Array, k: number, c: Vector3, u: Vector3, v: Vector3, r: number): number {
  for (let i = 0; i < SEGMENTS; i++) {
    const a0 = (2 * Math.PI * i) / SEGMENTS, a1 = (2 * Math.PI * (i + 1)) / SEGMENTS;
    k = put(out, k, _a.copy(c).addScaledVector(u, r * Math.cos(a0)).addScaledVector(v, r * Math.sin(a0)));
    k = put(out, k, _a.copy(c).addScaledVector(u, r * Math.cos(a1)).addScaledVector(v, r * Math.sin(a1)));
  }
  return k;
}

/** Corner e (mod 4) of the plane's square, half size 0.5 m, about _c in the plane of _u, _w. */
function corner(e: number): Vector3 {
  const x = (e & 3) === 0 || (e & 3) === 3 ? -0.5 : 0.5, z = (e & 3) < 2 ? -0.5 : 0.5;
  return _a.copy(_c).addScaledVector(_u, x).addScaledVector(_w, z);
}
const _dir = /*@__PURE__*/ new Vector3();

/**
 * Draws a rig's pendulums as the paper's figure 3b: each bar from its anchor to its mass point,
 * each target direction from the same anchor, the mass points, and the last hit as an arrow; also
 * the rig's colliders, the contacts of the last step (a tick along each contact's normal) and each
 * twisted bar's turn (two ticks across the bar at its middle: the untwisted one in the target
 * colour, the twisted one in the bar colour).
 * Positions are world space: add the helper to the scene itself (not under a moved object).
 * Like three's `SkeletonHelper` it follows the rig by itself: the render's
 * `scene.updateMatrixWorld()` redraws it from the rig's current pendulums.
 */
export class PendulumRigHelper extends Object3D {
  readonly rig: PendulumRig;
  private readonly bars: LineSegments;
  private readonly targets: LineSegments;
  private readonly masses: Points;
  private readonly arrow: ArrowHelper;
  private readonly hitScale: number;
  private readonly contactLength: number;
  private readonly colliderLines: LineSegments;
  private readonly contactLines: LineSegments;
  private readonly twistLines: LineSegments;   // the twisted ticks
  private readonly untwistLines: LineSegments; // the untwisted ones
  private wired = -1;  // colliders the wire geometry was made for

  constructor(rig: PendulumRig, options: PendulumRigHelperOptions = {}) {
    super();
    this.rig = rig;
    this.name = 'PendulumRigHelper';
    this.matrixAutoUpdate = false;
    const P = 'PendulumRigHelper: ';
    checkOptionsObject(options, ['barColor', 'targetColor', 'hitColor', 'hitScale', 'colliderColor', 'contactColor', 'contactLength'], P);
    for (const key of ['barColor', 'targetColor', 'hitColor', 'colliderColor', 'contactColor'] as const) numberOption(options[key], 0, P, key, { min: 0, max: 0xffffff, integer: true });
    this.hitScale = numberOption(options.hitScale, 1, P, 'hitScale', { min: 0, max: 1e6 });
    this.contactLength = numberOption(options.contactLength, 0.04 * rig.size, P, 'contactLength', { min: 0, max: 1e6 });
    const n = rig.bones.length;
    const line = (color: number): LineSegments => {
      const geometry = new BufferGeometry();
      geometry.setAttribute('position', new BufferAttribute(new Float32Array(6 * n), 3));
      const l = new LineSegments(geometry, new LineBasicMaterial({ color, depthTest: false, transparent: true }));
      l.frustumCulled = false;
      l.renderOrder = 999;
      return l;
    };
    this.targets = line(options.targetColor ?? 0x5599ff);
    this.bars = line(options.barColor ?? 0xffaa00);
    const pointsGeometry = new BufferGeometry();
    pointsGeometry.setAttribute('position', new BufferAttribute(new Float32Array(3 * n), 3));
    this.masses = new Points(pointsGeometry, new PointsMaterial({
      color: options.barColor ?? 0xffaa00, size: 6, sizeAttenuation: false, depthTest: false, transparent: true,
    }));
    this.masses.frustumCulled = false;
    this.masses.renderOrder = 999;
    this.arrow = new ArrowHelper(new Vector3(0, 1, 0), new Vector3(), 1, new Color(options.hitColor ?? 0xff3333).getHex());
    this.arrow.visible = false;
    this.colliderLines = line(options.colliderColor ?? 0x33cc66);
    this.contactLines = line(options.contactColor ?? 0xff33ff);
    this.twistLines = line(options.barColor ?? 0xffaa00);
    this.untwistLines = line(options.targetColor ?? 0x5599ff);
    // (Named, for users and tests that read one: helper.getObjectByName('contacts').)
    this.targets.name = 'targets';
    this.bars.name = 'bars';
    this.masses.name = 'masses';
    this.arrow.name = 'hit';
    this.colliderLines.name = 'colliders';
    this.contactLines.name = 'contacts';
    this.twistLines.name = 'twists';
    this.untwistLines.name = 'untwisted';
    this.add(this.targets, this.bars, this.masses, this.arrow, this.colliderLines, this.contactLines, this.twistLines, this.untwistLines);
    this.update();
  }

  /** Redraws from the rig's current pendulums, then updates the matrices (the render calls it). */
  override updateMatrixWorld(force?: boolean): void {
    if (this.visible) this.redraw();
    super.updateMatrixWorld(force);
  }

  /** Redraws now (the render does it anyway: for reading the geometry before the next render). */
  update(): void {
    this.redraw();
    super.updateMatrixWorld(true);
  }

  /** Copies the rig's current pendulums into the lines. */
  private redraw(): void {
    const bars = this.bars.geometry.getAttribute('position') as BufferAttribute;
    const targets = this.targets.geometry.getAttribute('position') as BufferAttribute;
    const masses = this.masses.geometry.getAttribute('position') as BufferAttribute;
    const contacts = this.contactLines.geometry.getAttribute('position') as BufferAttribute;
    const twisted = this.twistLines.geometry.getAttribute('position') as BufferAttribute;
    const untwisted = this.untwistLines.geometry.getAttribute('position') as BufferAttribute;
    const b = bars.array as Float32Array, g = targets.array as Float32Array, m = masses.array as Float32Array;
    const ct = contacts.array as Float32Array, tw = twisted.array as Float32Array, uw = untwisted.array as Float32Array;
    const tick = this.contactLength;
    let at = 0, nc = 0, nt = 0;
    const trees = this.rig.trees;
    for (let t = 0; t < trees.length; t++) {
      const tree = trees[t]!;
      const joint = tree.jointPositions, tail = tree.tailPositions, aim = tree.targetPositions;
      const pushed = tree.contacts, turns = tree.twists;
      for (let j = 0; j < tree.jointCount; j++, at++) {
        for (let c = 0; c < 3; c++) {
          b[6 * at + c] = g[6 * at + c] = joint[3 * j + c]!;
          b[6 * at + 3 + c] = m[3 * at + c] = tail[3 * j + c]!;
          g[6 * at + 3 + c] = aim[3 * j + c]!;
        }
        const px = pushed[3 * j]!, py = pushed[3 * j + 1]!, pz = pushed[3 * j + 2]!;
        const p2 = px * px + py * py + pz * pz;
        if (p2 > 0) {  // pushed out along the normal: a tick from the mass point
          _a.set(tail[3 * j]!, tail[3 * j + 1]!, tail[3 * j + 2]!);
          nc = put(ct, nc, _a);
          nc = put(ct, nc, _a.addScaledVector(_b.set(px, py, pz), tick / Math.sqrt(p2)));
        }
        const angle = turns[2 * j]!;
        if (Math.abs(angle) > TWIST_SHOWN) nt = this.drawTwist(tw, uw, nt, at, joint, tail, j, angle);
      }
    }
    this.contactLines.geometry.setDrawRange(0, nc / 3);
    this.twistLines.geometry.setDrawRange(0, nt / 3);
    this.untwistLines.geometry.setDrawRange(0, nt / 3);
    bars.needsUpdate = targets.needsUpdate = masses.needsUpdate = true;
    contacts.needsUpdate = twisted.needsUpdate = untwisted.needsUpdate = true;
    this.drawColliders();
    const hit = this.rig.lastHit;
    this.arrow.visible = hit !== null && hit.strength > 0;
    if (hit && this.arrow.visible) {
      // (At most a quarter of the rig's size: a strength of 1 drew a 1 m arrow over a 1.8 m body.)
      const length = Math.min(hit.strength * this.hitScale, 0.25 * this.rig.size);
      // The arrow ends at the hit point, coming from where the hit came from.
      _dir.copy(hit.direction);
      _origin.copy(hit.point).addScaledVector(_dir, -length);
      this.arrow.position.copy(_origin);
      this.arrow.setDirection(_dir);
      this.arrow.setLength(length, 0.25 * length, 0.12 * length);
      this.arrow.updateMatrix();
    }
  }

  /**
   * Joint j's twist: from the middle of its bar, a tick along its bone's X axis (across the bar:
   * it turns with the twist) and the same tick turned back by the twist. Writes at k of both.
   */
  private drawTwist(tw: Float32Array, uw: Float32Array, k: number, at: number, joint: Float32Array, tail: Float32Array, j: number, angle: number): number {
    _mid.set(joint[3 * j]!, joint[3 * j + 1]!, joint[3 * j + 2]!);
    _axis.set(tail[3 * j]!, tail[3 * j + 1]!, tail[3 * j + 2]!).sub(_mid);
    const length = _axis.length();
    if (!(length > 0)) return k;
    _axis.multiplyScalar(1 / length);
    _mid.addScaledVector(_axis, 0.5 * length);
    const bone = this.rig.bones[at]!;
    bone.updateWorldMatrix(true, false);
    _u.setFromMatrixColumn(bone.matrixWorld, 0);
    _u.addScaledVector(_axis, -_u.dot(_axis));  // across the bar
    if (!(_u.lengthSq() > 1e-12)) _u.setFromMatrixColumn(bone.matrixWorld, 2).addScaledVector(_axis, -_u.dot(_axis));
    if (!(_u.lengthSq() > 1e-12)) return k;
    _u.normalize().multiplyScalar(0.35 * length);
    put(tw, k, _mid);
    put(tw, k + 3, _a.copy(_mid).add(_u));
    put(uw, k, _mid);
    put(uw, k + 3, _a.copy(_mid).add(_u.applyQuaternion(_t.setFromAxisAngle(_axis, -angle))));
    return k + 6;
  }

  /** The rig's colliders as wire circles, where their bones are now (allocates only when colliders are added). */
  private drawColliders(): void {
    const list = this.rig.colliders;
    if (list.length !== this.wired) {
      let n = 0;
      for (const c of list) n += wireVertices(c);
      this.colliderLines.geometry.setAttribute('position', new BufferAttribute(new Float32Array(3 * Math.max(n, 2)), 3));
      this.colliderLines.geometry.setDrawRange(0, n);
      this.wired = list.length;
    }
    const attr = this.colliderLines.geometry.getAttribute('position') as BufferAttribute;
    const out = attr.array as Float32Array;
    let k = 0;
    for (const c of list) {
      if (c.collider.disposed) { k += 3 * wireVertices(c); continue; }
      c.bone.updateWorldMatrix(true, false);
      _m.copy(c.bone.matrixWorld);
      _m.decompose(_p, _q, _s);
      const scale = Math.abs(_s.x);
      _c.set(c.position[0]!, c.position[1]!, c.position[2]!).multiplyScalar(scale).applyQuaternion(_q).add(_p);
      _q.multiply(_t.set(c.rotation[0]!, c.rotation[1]!, c.rotation[2]!, c.rotation[3]!).normalize());
      _u.set(1, 0, 0).applyQuaternion(_q);
      _v.set(0, 1, 0).applyQuaternion(_q);
      _w.set(0, 0, 1).applyQuaternion(_q);
      const r = c.radius * scale, h = c.halfLength * scale;
      if (c.shape === 'plane') {
        // A 1 m square in the plane (u, w) and its normal v, 0.25 m long.
        for (let e = 0; e < 4; e++) {
          k = put(out, k, corner(e));
          k = put(out, k, corner(e + 1));
        }
        k = put(out, k, _c);
        k = put(out, k, _a.copy(_c).addScaledVector(_v, 0.25));
        continue;
      }
      const capsule = c.shape === 'capsule' || c.shape === 'insideCapsule';
      for (let end = 0; end < (capsule ? 2 : 1); end++) {
        _b.copy(_c).addScaledVector(_v, capsule ? (end === 0 ? -h : h) : 0);
        k = circle(out, k, _b, _u, _v, r);
        k = circle(out, k, _b, _v, _w, r);
        k = circle(out, k, _b, _u, _w, r);
      }
      if (capsule) {
        for (let side = 0; side < 4; side++) {  // four lines along the sides, at +-u and +-w
          const axis = side < 2 ? _u : _w, sign = side % 2 === 0 ? r : -r;
          k = put(out, k, _a.copy(_c).addScaledVector(_v, -h).addScaledVector(axis, sign));
          k = put(out, k, _a.copy(_c).addScaledVector(_v, h).addScaledVector(axis, sign));
        }
      }
    }
    attr.needsUpdate = true;
  }

  /** Frees the geometries and materials. */
  override dispose(): void {
    for (const o of [this.bars, this.targets, this.masses, this.colliderLines, this.contactLines, this.twistLines, this.untwistLines]) {
      o.geometry.dispose();
      (o.material as LineBasicMaterial).dispose();
    }
    this.arrow.dispose();
  }
}
