// The text file of a benchmark scene (tests/bench/SCENES.md, "Text file"), which the native bench
// (wasm/bench/bench.cc) reads: writeScene(scene) -> string, readScene(string) -> scene.
// Numbers are printed with String(x) (shortest round trip); float32 clip data is printed as the
// double it converts to exactly, so strtod + a cast to float gives back the same bits.
//
// CLI: node tests/bench/scene-file.mjs <scene-name> [out-file]   (stdout without out-file)
import { writeFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

// Defaults of @pendula/core (packages/core/src/types.ts DEFAULT_WORLD_OPTIONS and
// DEFAULT_JOINT_PARAMS, and the ClothOptions @defaults of cloth.ts). Spelled out here so that
// this module has no dependency; check-scenes.mjs compares the first two with the package's.
export const WORLD_DEFAULTS = Object.freeze({
  integrator: 'exact', settling: 'exact', tolerance: 0.05, maxStep: 1 / 30, maxSubsteps: 64, iterations: 1, aggregate: 'sum', sleep: true, coupling: 'tree',
  fineSteps: true, maxDelta: 0.1,
});
export const JOINT_DEFAULTS = Object.freeze({
  settlingTime: 0.5, dampingRatio: 0.5, inertia: 0, mass: 1, weight: 1, maxAngle: Math.PI - 0.01, wind: 1,
  targetSpace: 'world', kinematic: false, collisionRadius: 0, collisionMask: -1, limitSwing: [Math.PI, Math.PI],
  limitRest: [0, 0, 0, 1], twistSettlingTime: 0, twistDampingRatio: 0, limitTwist: [-Math.PI, Math.PI], gravity: [0, 0, 0],
});
export const COLLIDER_DEFAULTS = Object.freeze({
  shape: 'sphere', radius: 0.1, halfLength: 0, position: [0, 0, 0], rotation: [0, 0, 0, 1], group: 0,
});
export const CLOTH_DEFAULTS = Object.freeze({
  columns: 16, rows: 20, perSide: 2, width: 2, height: 1.5, position: [0, 0, 0], rotation: [0, 0, 0, 1],
  settlingTime: [0.9, 0.6], dampingRatio: [0.6, 0.45], blend: 1, pin: 'edge', sag: 0.08, inertia: 0, horizontals: 'rigid',
});

const WORLD_STRINGS = new Set(['integrator', 'settling', 'aggregate', 'coupling']);
const JOINT_STRINGS = new Set(['targetSpace']);
const CLOTH_STRINGS = new Set(['pin', 'horizontals']);
const COLLIDER_STRINGS = new Set(['shape']);
const BOOLEANS = new Set(['sleep', 'kinematic', 'fineSteps']);

const num = (x) => {
  if (typeof x !== 'number' || !Number.isFinite(x)) throw new Error(`scene file: not a finite number: ${x}`);
  return Object.is(x, -0) ? '-0' : String(x);  // (String(-0) is '0'; strtod reads '-0' back)
};

function sameValue(a, b) {
  if (typeof a === 'object' && a !== null && typeof b === 'object' && b !== null) {
    return a.length === b.length && Array.from(a).every((v, i) => v === b[i]);
  }
  return a === b;
}

/** `key=value` tokens of the options that differ from the defaults, in the defaults' key order. */
function options(obj, defaults, strings, what) {
  const out = [];
  for (const key of Object.keys(obj ?? {})) {
    if (!(key in defaults)) throw new Error(`scene file: unknown ${what} option '${key}'`);
  }
  for (const key of Object.keys(defaults)) {
    const v = obj?.[key];
    if (v === undefined || sameValue(v, defaults[key])) continue;
    let text;
    if (BOOLEANS.has(key)) {
      if (typeof v !== 'boolean') throw new Error(`scene file: ${what} option ${key} must be a boolean, got ${v}`);
      text = String(v);
    } else if (strings.has(key)) {
      if (typeof v !== 'string' || /[\s=]/.test(v)) throw new Error(`scene file: ${what} option ${key} must be a word, got ${v}`);
      text = v;
    } else if (typeof v === 'number') text = num(v);
    else text = Array.from(v, num).join(',');
    out.push(`${key}=${text}`);
  }
  return out;
}

function parseOptions(tokens, defaults, strings, what) {
  const out = {};
  for (const token of tokens) {
    const eq = token.indexOf('=');
    if (eq <= 0) throw new Error(`scene file: bad ${what} option '${token}'`);
    const key = token.slice(0, eq), text = token.slice(eq + 1);
    if (!(key in defaults)) throw new Error(`scene file: unknown ${what} option '${key}'`);
    if (BOOLEANS.has(key)) {
      if (text !== 'true' && text !== 'false') throw new Error(`scene file: ${what} option ${key} must be true or false, got ${text}`);
      out[key] = text === 'true';
    } else if (strings.has(key)) out[key] = text;
    else if (text.includes(',')) out[key] = text.split(',').map(parseNumber);
    else out[key] = parseNumber(text);
  }
  return out;
}

function parseNumber(text) {
  const v = Number(text);
  if (text === '' || !Number.isFinite(v)) throw new Error(`scene file: not a number: '${text}'`);
  return v;
}

/** The scene as the text of the spec (ends with a newline). */
export function writeScene(scene) {
  const lines = ['pendula-scene 1', `name ${scene.name}`, `dt ${num(scene.dt)}`, `frames ${num(scene.frames)}`];
  if (!/^[a-z0-9-]+$/.test(scene.name)) throw new Error(`scene file: bad scene name '${scene.name}'`);
  const F = scene.frames;
  lines.push(['world', ...options(scene.world, WORLD_DEFAULTS, WORLD_STRINGS, 'world')].join(' '));
  lines.push(`clips ${scene.clips.length}`);
  for (const clip of scene.clips) {
    if (clip.rotations.length !== F * clip.joints * 4 || clip.root.length !== F * 7) {
      throw new Error(`scene file: a clip of ${clip.joints} joints over ${F} frames needs ${F * clip.joints * 4} rotations and ${F * 7} root numbers`);
    }
    lines.push(`clip ${clip.joints}`);
    lines.push(Array.from(clip.rotations, num).join(' '));
    lines.push(Array.from(clip.root, num).join(' '));
  }
  lines.push(`trees ${scene.trees.length}`);
  const jointLines = new Map();  // trees that share a joints array share its lines
  for (const tree of scene.trees) {
    const p = tree.rootPosition;
    lines.push(`tree ${tree.joints.length} ${num(p[0])} ${num(p[1])} ${num(p[2])} ${tree.clip} ${tree.phase}`);
    let text = jointLines.get(tree.joints);
    if (text === undefined) {
      text = tree.joints.map((j) => {
        const o = j.offset ?? [0, 0, 0], t = j.tail;
        const params = {};
        for (const [k, v] of Object.entries(j)) if (k !== 'parent' && k !== 'offset' && k !== 'tail') params[k] = v;
        return ['j', j.parent, num(o[0]), num(o[1]), num(o[2]), num(t[0]), num(t[1]), num(t[2]),
          ...options(params, JOINT_DEFAULTS, JOINT_STRINGS, 'joint')].join(' ');
      }).join('\n');
      jointLines.set(tree.joints, text);
    }
    if (tree.joints.length) lines.push(text);
  }
  lines.push(`events ${scene.events.length}`);
  for (const e of scene.events) {
    lines.push(`e ${e.frame} ${e.tree} ${e.joint} ${num(e.delta[0])} ${num(e.delta[1])} ${num(e.delta[2])} ${num(e.duration)}`);
  }
  lines.push(`cloths ${scene.cloths.length}`);
  for (const cloth of scene.cloths) {
    lines.push(['cloth', ...options(cloth.options, CLOTH_DEFAULTS, CLOTH_STRINGS, 'cloth')].join(' '));
    lines.push(`pokes ${cloth.pokes.length}`);
    for (const p of cloth.pokes) {
      lines.push(`p ${p.frame} ${num(p.point[0])} ${num(p.point[1])} ${num(p.point[2])} ${num(p.delta[0])} ${num(p.delta[1])} ${num(p.delta[2])} ${num(p.radius)}`);
    }
  }
  // Optional: a scene without colliders writes what older readers read.
  if ((scene.colliders?.length ?? 0) > 0) {
    lines.push(`colliders ${scene.colliders.length}`);
    for (const c of scene.colliders) {
      lines.push(['collider', c.tree ?? -1, c.joint ?? -1, ...options(c.options, COLLIDER_DEFAULTS, COLLIDER_STRINGS, 'collider')].join(' '));
    }
  }
  lines.push('end');
  return `${lines.join('\n')}\n`;
}

/**
 * Parses the text of writeScene back into a scene object (no `note`: the file has none; joint
 * defs and options carry only their non-default fields; every tree gets its own joints array).
 */
export function readScene(text) {
  const lines = text.split('\n');
  let at = 0;
  const next = (keyword) => {
    while (at < lines.length && lines[at].trim() === '') at++;
    if (at >= lines.length) throw new Error(`scene file: ended before '${keyword}'`);
    const tokens = lines[at++].trim().split(/\s+/);
    if (keyword !== null && tokens[0] !== keyword) throw new Error(`scene file line ${at}: expected '${keyword}', got '${tokens[0]}'`);
    return tokens;
  };
  const int = (t) => {
    const v = parseNumber(t);
    if (!Number.isInteger(v)) throw new Error(`scene file line ${at}: not an integer: '${t}'`);
    return v;
  };
  const header = next('pendula-scene');
  if (header[1] !== '1') throw new Error(`scene file: version ${header[1]}, expected 1`);
  const scene = { name: next('name')[1], dt: parseNumber(next('dt')[1]), frames: int(next('frames')[1]) };
  const F = scene.frames;
  scene.world = parseOptions(next('world').slice(1), WORLD_DEFAULTS, WORLD_STRINGS, 'world');
  const clipCount = int(next('clips')[1]);
  scene.clips = [];
  for (let k = 0; k < clipCount; k++) {
    const n = int(next('clip')[1]);
    const rot = next(null), root = next(null);
    if (rot.length !== F * n * 4 || root.length !== F * 7) throw new Error(`scene file: clip ${k} has ${rot.length} rotation and ${root.length} root numbers, expected ${F * n * 4} and ${F * 7}`);
    scene.clips.push({ joints: n, rotations: Float32Array.from(rot, parseNumber), root: Float64Array.from(root, parseNumber) });
  }
  const treeCount = int(next('trees')[1]);
  scene.trees = [];
  for (let t = 0; t < treeCount; t++) {
    const [, count, rx, ry, rz, clip, phase] = next('tree');
    const joints = [];
    for (let i = 0, n = int(count); i < n; i++) {
      const [, parent, ox, oy, oz, tx, ty, tz, ...rest] = next('j');
      joints.push({
        parent: int(parent), offset: [ox, oy, oz].map(parseNumber), tail: [tx, ty, tz].map(parseNumber),
        ...parseOptions(rest, JOINT_DEFAULTS, JOINT_STRINGS, 'joint'),
      });
    }
    scene.trees.push({ joints, rootPosition: [rx, ry, rz].map(parseNumber), clip: int(clip), phase: int(phase) });
  }
  const eventCount = int(next('events')[1]);
  scene.events = [];
  for (let k = 0; k < eventCount; k++) {
    const [, frame, tree, joint, dx, dy, dz, duration] = next('e');
    scene.events.push({ frame: int(frame), tree: int(tree), joint: int(joint), delta: [dx, dy, dz].map(parseNumber), duration: parseNumber(duration) });
  }
  const clothCount = int(next('cloths')[1]);
  scene.cloths = [];
  for (let k = 0; k < clothCount; k++) {
    const opts = parseOptions(next('cloth').slice(1), CLOTH_DEFAULTS, CLOTH_STRINGS, 'cloth');
    const pokes = [];
    for (let i = 0, n = int(next('pokes')[1]); i < n; i++) {
      const [, frame, px, py, pz, dx, dy, dz, radius] = next('p');
      pokes.push({ frame: int(frame), point: [px, py, pz].map(parseNumber), delta: [dx, dy, dz].map(parseNumber), radius: parseNumber(radius) });
    }
    scene.cloths.push({ options: opts, pokes });
  }
  const tail = next(null);
  if (tail[0] === 'colliders') {
    scene.colliders = [];
    for (let k = 0, n = int(tail[1]); k < n; k++) {
      const [, tree, joint, ...rest] = next('collider');
      scene.colliders.push({ tree: int(tree), joint: int(joint), options: parseOptions(rest, COLLIDER_DEFAULTS, COLLIDER_STRINGS, 'collider') });
    }
    next('end');
  } else if (tail[0] !== 'end') {
    throw new Error(`scene file line ${at}: expected 'colliders' or 'end', got '${tail[0]}'`);
  }
  return scene;
}

if (process.argv[1] && import.meta.url === pathToFileURL(process.argv[1]).href) {
  const [name, out] = process.argv.slice(2);
  if (!name) {
    console.error('usage: node tests/bench/scene-file.mjs <scene-name> [out-file]');
    process.exit(2);
  }
  const { buildScene } = await import('./scenes.mjs');
  const text = writeScene(buildScene(name));
  if (out) writeFileSync(out, text);
  else {
    process.stdout.on('error', (e) => { if (e.code !== 'EPIPE') throw e; });  // | head
    process.stdout.write(text);
  }
}
