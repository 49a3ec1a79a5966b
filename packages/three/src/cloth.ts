import { BufferAttribute, BufferGeometry, DoubleSide, Mesh, MeshStandardMaterial } from 'three';
import type { Material } from 'three';
import type { Cloth, ClothOptions, Vec3, World } from '@pendula/core';
import { optionError } from './validate.js';

/** Options of {@link PendulumCloth}: the sheet's (see `ClothOptions` of `@pendula/core`) and its look. */
export interface PendulumClothOptions extends ClothOptions {
  /** @default a two-sided MeshStandardMaterial */
  material?: Material;
}

/**
 * The paper's cloth as a `THREE.Mesh`: about 1,500 pendulums in vertical chains with horizontal
 * ones on every node (`@pendula/core`'s `Cloth`), their blended vertices and normals copied
 * into the geometry each frame. Poke it where a ray hits it; only the poked chains move.
 *
 * ```ts
 * const cloth = new PendulumCloth(world, { width: 2, height: 1.5, position: [0, 2, 0] });
 * scene.add(cloth);
 * cloth.poke(hit.point, ray.direction.clone().multiplyScalar(0.3), 0.3);
 * // each frame: cloth.update(dt) (or world.step(dt) then cloth.apply() in a shared world)
 * ```
 */
export class PendulumCloth extends Mesh<BufferGeometry, Material> {
  /** The sheet in the core. */
  readonly cloth: Cloth;
  readonly world: World;

  constructor(world: World, options: PendulumClothOptions = {}) {
    if (options === null || typeof options !== 'object' || Array.isArray(options)) {
      throw optionError('PendulumCloth: ', 'options', 'an object of cloth options', options);
    }
    if (world === null || typeof world !== 'object' || typeof (world as { addCloth?: unknown }).addCloth !== 'function') {
      throw optionError('PendulumCloth: ', 'world', 'a World (pendula.createWorld())', world);
    }
    const { material, ...sheet } = options;
    if (material !== undefined && !(material as { isMaterial?: boolean } | null)?.isMaterial) {
      throw optionError('PendulumCloth: ', 'material', 'a three.js Material', material);
    }
    const cloth = world.addCloth(sheet);
    const W = cloth.vertexColumns, H = cloth.vertexRows;
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(new Float32Array(3 * W * H), 3));
    geometry.setAttribute('normal', new BufferAttribute(new Float32Array(3 * W * H), 3));
    const uv = new Float32Array(2 * W * H);
    for (let r = 0; r < H; r++) for (let u = 0; u < W; u++) { uv[2 * (r * W + u)] = u / (W - 1); uv[2 * (r * W + u) + 1] = 1 - r / (H - 1); }
    geometry.setAttribute('uv', new BufferAttribute(uv, 2));
    const index: number[] = [];
    for (let r = 0; r < H - 1; r++) {
      for (let u = 0; u < W - 1; u++) {
        const a = r * W + u, b = a + 1, c = a + W, d = c + 1;
        index.push(a, c, b, b, c, d);
      }
    }
    geometry.setIndex(index);
    super(geometry, material ?? new MeshStandardMaterial({ color: 0xb83a3a, side: DoubleSide, roughness: 0.8 }));
    this.name = 'PendulumCloth';
    this.cloth = cloth;
    this.world = world;
    this.apply();
  }

  /** Pendulums in the sheet (about 1,500 by default). */
  get pendulumCount(): number { return this.cloth.pendulumCount; }
  /** Chains simulated by the last step: the poked ones until they settle, then 0. */
  get activeCount(): number { return this.cloth.activeCount; }
  /** The largest relative edge stretch of the current frame (0.02 = 2%). */
  get stretch(): number { return this.cloth.stretch; }

  /**
   * Pokes the sheet at `point` (world) by `displacement` (world units), with a smooth falloff over
   * `radius`: the vertical chains near the point are pushed. Returns the chains poked.
   */
  poke(point: Vec3, displacement: Vec3, radius: number, duration = 0): number {
    return this.cloth.poke(point, displacement, radius, duration);
  }

  /** Steps its world by dt and updates the geometry (a world of its own). */
  update(dt: number): void {
    this.world.step(dt);
    this.apply();
  }

  /** Updates the geometry from the sheet after `world.step()` (a shared world). Allocates nothing. */
  apply(): void {
    this.cloth.update();
    const position = this.geometry.getAttribute('position') as BufferAttribute;
    const normal = this.geometry.getAttribute('normal') as BufferAttribute;
    (position.array as Float32Array).set(this.cloth.vertices);
    (normal.array as Float32Array).set(this.cloth.normals);
    position.needsUpdate = true;
    normal.needsUpdate = true;
    // Bounds follow the sheet, so raycasts and frustum culling see where it is now.
    this.geometry.computeBoundingSphere();
  }

  /** Frees the sheet, its geometry and its material. */
  override dispose(): void {
    this.cloth.dispose();
    this.geometry.dispose();
    this.material.dispose();
  }
}
