/**
 * `@pendula/three`: the three.js adapter for `@pendula/core`.
 *
 * This is a placeholder. The adapter (a rig over `Skeleton`/`SkinnedMesh`, hits from raycasts,
 * the cloth mesh and a debug helper) lands with its own issue; until then the package only
 * exports its version so that the workspace builds and publishes end to end.
 *
 * @packageDocumentation
 */

/** Version of this package. */
export const VERSION = '0.1.0';
