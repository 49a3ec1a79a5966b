import {
  ArrowHelper, BufferAttribute, BufferGeometry, Color, LineBasicMaterial, LineSegments, Object3D, Points, PointsMaterial, Vector3,
} from 'three';
import type { PendulumRig } from './rig.js';
import { checkOptionsObject, numberOption } from './validate.js';

/** Options of {@link PendulumRigHelper}. */
export interface PendulumRigHelperOptions {
  /** Colour of the pendulum bars. @default 0xffaa00 */
  barColor?: number;
  /** Colour of the target directions. @default 0x5599ff */
  targetColor?: number;
  /** Colour of the last hit's arrow. @default 0xff3333 */
  hitColor?: number;
  /** Length of the hit arrow in world units per unit of strength. @default 1 */
  hitScale?: number;
}

const _origin = /*@__PURE__*/ new Vector3();
const _dir = /*@__PURE__*/ new Vector3();

/**
 * Draws a rig's pendulums as the paper's figure 3b: each bar from its anchor to its mass point,
 * each target direction from the same anchor, the mass points, and the last hit as an arrow.
 * Positions are world space: add the helper to the scene itself (not under a moved object),
 * and call `update()` after `rig.update()`.
 */
export class PendulumRigHelper extends Object3D {
  readonly rig: PendulumRig;
  private readonly bars: LineSegments;
  private readonly targets: LineSegments;
  private readonly masses: Points;
  private readonly arrow: ArrowHelper;
  private readonly hitScale: number;

  constructor(rig: PendulumRig, options: PendulumRigHelperOptions = {}) {
    super();
    this.rig = rig;
    this.name = 'PendulumRigHelper';
    this.matrixAutoUpdate = false;
    const P = 'PendulumRigHelper: ';
    checkOptionsObject(options, ['barColor', 'targetColor', 'hitColor', 'hitScale'], P);
    for (const key of ['barColor', 'targetColor', 'hitColor'] as const) numberOption(options[key], 0, P, key, { min: 0, max: 0xffffff, integer: true });
    this.hitScale = numberOption(options.hitScale, 1, P, 'hitScale', { min: 0, max: 1e6 });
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
    this.add(this.targets, this.bars, this.masses, this.arrow);
    this.update();
  }

  /** Copies the rig's current pendulums into the lines. Allocates nothing. */
  update(): void {
    const bars = this.bars.geometry.getAttribute('position') as BufferAttribute;
    const targets = this.targets.geometry.getAttribute('position') as BufferAttribute;
    const masses = this.masses.geometry.getAttribute('position') as BufferAttribute;
    const b = bars.array as Float32Array, g = targets.array as Float32Array, m = masses.array as Float32Array;
    let at = 0;
    const trees = this.rig.trees;
    for (let t = 0; t < trees.length; t++) {
      const tree = trees[t]!;
      const joint = tree.jointPositions, tail = tree.tailPositions, aim = tree.targetPositions;
      for (let j = 0; j < tree.jointCount; j++, at++) {
        for (let c = 0; c < 3; c++) {
          b[6 * at + c] = g[6 * at + c] = joint[3 * j + c]!;
          b[6 * at + 3 + c] = m[3 * at + c] = tail[3 * j + c]!;
          g[6 * at + 3 + c] = aim[3 * j + c]!;
        }
      }
    }
    bars.needsUpdate = targets.needsUpdate = masses.needsUpdate = true;
    const hit = this.rig.lastHit;
    this.arrow.visible = hit !== null && hit.strength > 0;
    if (hit && this.arrow.visible) {
      const length = hit.strength * this.hitScale;
      // The arrow ends at the hit point, coming from where the hit came from.
      _dir.copy(hit.direction);
      _origin.copy(hit.point).addScaledVector(_dir, -length);
      this.arrow.position.copy(_origin);
      this.arrow.setDirection(_dir);
      this.arrow.setLength(length, 0.25 * length, 0.12 * length);
      this.arrow.updateMatrix();
    }
    this.updateMatrixWorld(true);
  }

  /** Frees the geometries and materials. */
  override dispose(): void {
    for (const o of [this.bars, this.targets, this.masses]) {
      o.geometry.dispose();
      (o.material as LineBasicMaterial).dispose();
    }
    this.arrow.dispose();
  }
}
