// The three-vrm swap of the READMEs (the repository's "VRM avatars" and @pendula/vrm's "With
// three-vrm") type-checks as written, against three-vrm's own types: the block is a fragment, so
// it is compiled after a prelude that declares what a three-vrm page has (its VRM, a mixer, a
// clock, a renderer, a scene, a camera), with the repository's strict options.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import ts from 'typescript';
import { describe, expect, it } from 'vitest';

const root = fileURLToPath(new URL('../..', import.meta.url));
const PRELUDE = `import type { AnimationMixer, Camera, Clock, Scene, WebGLRenderer } from 'three';
import type { VRM } from '@pixiv/three-vrm';
import { loadPendula } from '@pendula/core';
import { PendulaVRM } from '@pendula/vrm';
declare const vrm: VRM, mixer: AnimationMixer, clock: Clock, renderer: WebGLRenderer, scene: Scene, camera: Camera;
`;

/** The TypeScript block of a README that holds `new PendulaVRM(world, vrm)`. */
function swapBlock(readme: string): string {
  const blocks = [...readFileSync(join(root, readme), 'utf8').matchAll(/```ts\n([\s\S]*?)```/g)].map((m) => m[1]!);
  const block = blocks.find((b) => b.includes('new PendulaVRM(world, vrm)'));
  expect(block, `${readme}: the three-vrm swap`).toBeDefined();
  return block!;
}

/** Compiles each of `codes` (after the prelude) as a module of tests/, in one program with tests/tsconfig.json: the diagnostics of each. */
function compile(codes: string[]): string[][] {
  const config = ts.getParsedCommandLineOfConfigFile(join(root, 'tests/tsconfig.json'), {}, {
    ...ts.sys, onUnRecoverableConfigFileDiagnostic: (d) => { throw new Error(ts.flattenDiagnosticMessageText(d.messageText, '\n')); },
  })!;
  const files = new Map(codes.map((code, i) => [join(root, `tests/vrm/readme-snippet-${i}.generated.ts`), `${PRELUDE}${code}\nexport {};\n`]));
  const host = ts.createCompilerHost(config.options);
  const getSourceFile = host.getSourceFile.bind(host);
  host.getSourceFile = (name, version, ...rest) => {
    const text = files.get(name);
    return text !== undefined ? ts.createSourceFile(name, text, version) : getSourceFile(name, version, ...rest);
  };
  const fileExists = host.fileExists.bind(host);
  host.fileExists = (name) => files.has(name) || fileExists(name);
  const program = ts.createProgram([...files.keys()], { ...config.options, noEmit: true }, host);
  const all = ts.getPreEmitDiagnostics(program);
  return [...files.keys()].map((name) => all.filter((d) => !d.file || d.file.fileName === name).map((d) => {
    const line = d.file && d.start !== undefined ? d.file.getLineAndCharacterOfPosition(d.start).line + 1 : 0;
    return `line ${line}: ${ts.flattenDiagnosticMessageText(d.messageText, '\n')}`;
  }));
}

describe("the READMEs' three-vrm swap", () => {
  it('type-checks as written, with three-vrm', () => {
    const ours = swapBlock('README.md'), npm = swapBlock('packages/vrm/README.md');
    // (The last one shows the check can fail: a wrong call is reported.)
    const [a, b, wrong] = compile([ours, npm, ours.replace('springs.update(dt)', 'springs.update(String(dt))')]);
    expect(a).toEqual([]);
    expect(b).toEqual([]);
    expect(wrong!.join('\n')).toMatch(/not assignable to parameter of type 'number'/);
  }, 60_000);
});
