// three-vrm's own types go into PendulaVRM as they are, without a cast (its collider shapes type
// `offset` as optional: @pendula/vrm took it as required, and a TypeScript user had to cast).
// `npm run typecheck` checks this file; the test runs the check at the value level too.
import type { VRM } from '@pixiv/three-vrm';
import { expectTypeOf, it } from 'vitest';
import { PendulaVRM } from '@pendula/vrm';

it("PendulaVRM takes three-vrm's VRM as three-vrm types it", () => {
  expectTypeOf<VRM>().toExtend<ConstructorParameters<typeof PendulaVRM>[1]>();
  expectTypeOf(PendulaVRM).constructorParameters.toHaveProperty('1');
});
