/**
 * A helper for plain trees (cloth chains, ropes), like PendulumRigHelper for rigs: each bar from
 * its anchor to its mass point and, optionally, its target direction (the paper's figure 3b).
 */
import { BufferAttribute, BufferGeometry, Group, LineBasicMaterial, LineSegments } from 'three';
import type { Tree } from '@pendula/core';

/** Lines in world space: add them to the scene itself and call `update()` after each step. */
export class TreeLines extends Group {
  private readonly bars: LineSegments;
  private readonly aims: LineSegments | null;

  constructor(private readonly trees: readonly Tree[], colors: { bar: number; target?: number }) {
    super();
    const n = trees.reduce((sum, t) => sum + t.jointCount, 0);
    const lines = (color: number): LineSegments => {
      const geometry = new BufferGeometry();
      geometry.setAttribute('position', new BufferAttribute(new Float32Array(6 * n), 3));
      const l = new LineSegments(geometry, new LineBasicMaterial({ color, depthTest: false, transparent: true, opacity: 0.8 }));
      l.frustumCulled = false;
      l.renderOrder = 999;
      return l;
    };
    this.aims = colors.target === undefined ? null : lines(colors.target);
    this.bars = lines(colors.bar);
    this.add(...(this.aims ? [this.aims] : []), this.bars);
    this.update();
  }

  /** Copies the trees' current bars (and targets) into the lines. Allocates nothing. */
  update(): void {
    const bars = this.bars.geometry.getAttribute('position') as BufferAttribute;
    const aims = this.aims?.geometry.getAttribute('position') as BufferAttribute | undefined;
    const b = bars.array as Float32Array, g = aims?.array as Float32Array | undefined;
    let at = 0;
    for (const tree of this.trees) {
      const joint = tree.jointPositions, tail = tree.tailPositions, aim = g ? tree.targetPositions : null;
      for (let j = 0; j < tree.jointCount; j++, at++) {
        for (let c = 0; c < 3; c++) {
          b[6 * at + c] = joint[3 * j + c]!;
          b[6 * at + 3 + c] = tail[3 * j + c]!;
          if (g && aim) { g[6 * at + c] = joint[3 * j + c]!; g[6 * at + 3 + c] = aim[3 * j + c]!; }
        }
      }
    }
    bars.needsUpdate = true;
    if (aims) aims.needsUpdate = true;
  }

  /** Frees the geometries and materials. */
  override dispose(): void {
    for (const l of [this.bars, this.aims]) {
      if (!l) continue;
      l.geometry.dispose();
      (l.material as LineBasicMaterial).dispose();
    }
  }
}
