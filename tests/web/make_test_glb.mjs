// A small talking head for the viewer's tests, written by hand as glTF 2.0 (no DOM in node, so no
// GLTFExporter): an ellipsoid head with dark lips (vertex colours) and two eyes, two morph targets
// ("jaw_open" drops the lower lip and chin, "lips_spread" widens the mouth), and one animation at
// 25 fps: the morph weights of four syllables and a small nod of the head node. Beside it a WAV
// of a buzz whose loudness follows the jaw, half a frame longer than the animation (as a movie's
// audio often is: the viewer must hold the last frame, and scrub back from there).
//   node make_test_glb.mjs OUT_DIR    -> OUT_DIR/test.glb, OUT_DIR/test.wav
// Rest frame: t = 0.2 s (weights 0); open vowel: t = 1.0 s (jaw_open = 1).
import fs from 'node:fs';
import path from 'node:path';

export const kFps = 25;
export const kDuration = 2.4;          // s; the last key frame
export const kRestTime = 0.2;
export const kOpenTime = 1.0;
const kSyllables = [[0.6, 0.6], [1.0, 1.0], [1.4, 0.5], [1.8, 0.8]];  // centre s, height
const kHalfWidth = 0.18;               // s

/** jaw_open weight at time t: raised-cosine bumps, one per syllable. */
export function jawAt(t) {
  let w = 0;
  for (const [centre, height] of kSyllables) {
    const x = (t - centre) / kHalfWidth;
    if (Math.abs(x) < 1) w = Math.max(w, height * 0.5 * (1 + Math.cos(Math.PI * x)));
  }
  return w;
}

/** Vertices of a UV ellipsoid (radii rx, ry, rz, metres; +y up, face towards +z). */
function ellipsoid(rx, ry, rz, rings, segments, centre = [0, 0, 0]) {
  const positions = [], normals = [], indices = [];
  for (let r = 0; r <= rings; ++r) {
    const theta = Math.PI * r / rings;           // 0 at the top
    for (let s = 0; s <= segments; ++s) {
      const phi = 2 * Math.PI * s / segments;     // 0 at the front (+z)
      const n = [Math.sin(theta) * Math.sin(phi), Math.cos(theta), Math.sin(theta) * Math.cos(phi)];
      positions.push(centre[0] + rx * n[0], centre[1] + ry * n[1], centre[2] + rz * n[2]);
      const g = [n[0] / rx, n[1] / ry, n[2] / rz];
      const len = Math.hypot(...g);
      normals.push(g[0] / len, g[1] / len, g[2] / len);
    }
  }
  for (let r = 0; r < rings; ++r) {
    for (let s = 0; s < segments; ++s) {
      const a = r * (segments + 1) + s, b = a + segments + 1;
      indices.push(a, b, a + 1, a + 1, b, b + 1);
    }
  }
  return { positions, normals, indices };
}

/** The head: positions, normals, colours, and the two morph targets' position deltas. */
function head() {
  const mesh = ellipsoid(0.075, 0.1, 0.085, 40, 48);
  const n = mesh.positions.length / 3;
  const colours = [], jaw = [], spread = [];
  const mouthY = -0.045;
  for (let i = 0; i < n; ++i) {
    const [x, y, z] = mesh.positions.slice(3 * i, 3 * i + 3);
    const front = Math.max(0, z / 0.085);                     // 1 at the front, 0 at the sides
    const mouth = Math.exp(-((x / 0.028) ** 2) - ((y - mouthY) / 0.009) ** 2) * front ** 4;
    const skin = [0.80, 0.60, 0.50], lips = [0.35, 0.06, 0.08];
    colours.push(...skin.map((c, k) => c + (lips[k] - c) * Math.min(1, 1.6 * mouth)));
    // jaw_open: below the mouth line, the front drops (most at the lips, fading to the chin).
    const below = y < mouthY ? Math.exp(-(((y - mouthY) / 0.035) ** 2)) : 0;
    const drop = below * front ** 2 * Math.exp(-((x / 0.05) ** 2));
    jaw.push(0, -0.022 * drop, -0.006 * drop);
    // lips_spread: the mouth corners move outwards.
    spread.push(0.012 * Math.sign(x) * mouth * Math.min(1, Math.abs(x) / 0.01), 0, -0.002 * mouth);
  }
  return { ...mesh, colours, jaw, spread };
}

/** Packs typed arrays into one binary chunk; returns buffer views and accessors. */
export class BinaryBuilder {
  constructor() { this.parts = []; this.length = 0; this.bufferViews = []; this.accessors = []; }

  add(array, { type, componentType, target, minMax = false }) {
    const bytes = Buffer.from(array.buffer, array.byteOffset, array.byteLength);
    const view = { buffer: 0, byteOffset: this.length, byteLength: bytes.length };
    if (target) view.target = target;
    this.parts.push(bytes);
    this.length += bytes.length;
    const pad = (4 - (this.length % 4)) % 4;
    if (pad) { this.parts.push(Buffer.alloc(pad)); this.length += pad; }
    this.bufferViews.push(view);
    const width = { SCALAR: 1, VEC3: 3, VEC4: 4 }[type];
    const accessor = { bufferView: this.bufferViews.length - 1, componentType, count: array.length / width, type };
    if (minMax) {
      accessor.min = Array.from({ length: width }, (_, k) => Infinity);
      accessor.max = Array.from({ length: width }, (_, k) => -Infinity);
      for (let i = 0; i < array.length; ++i) {
        accessor.min[i % width] = Math.min(accessor.min[i % width], array[i]);
        accessor.max[i % width] = Math.max(accessor.max[i % width], array[i]);
      }
      // glTF's min/max are compared with the float32 values: round through Float32Array.
      accessor.min = Array.from(Float32Array.from(accessor.min));
      accessor.max = Array.from(Float32Array.from(accessor.max));
    }
    this.accessors.push(accessor);
    return this.accessors.length - 1;
  }

  buffer() { return Buffer.concat(this.parts); }
}

export const FLOAT = 5126, UNSIGNED_SHORT = 5123, ARRAY_BUFFER = 34962, ELEMENT_ARRAY_BUFFER = 34963;

export function makeGlb() {
  const bin = new BinaryBuilder();
  const vec3 = (values, minMax = false) =>
    bin.add(Float32Array.from(values), { type: 'VEC3', componentType: FLOAT, target: ARRAY_BUFFER, minMax });
  const faceData = head();
  const eyeData = ellipsoid(0.011, 0.011, 0.008, 12, 16);
  const face = {
    attributes: {
      POSITION: vec3(faceData.positions, true),
      NORMAL: vec3(faceData.normals),
      COLOR_0: vec3(faceData.colours),
    },
    indices: bin.add(Uint16Array.from(faceData.indices),
                     { type: 'SCALAR', componentType: UNSIGNED_SHORT, target: ELEMENT_ARRAY_BUFFER }),
    targets: [{ POSITION: vec3(faceData.jaw, true) }, { POSITION: vec3(faceData.spread, true) }],
    material: 0,
  };
  const eye = {
    attributes: { POSITION: vec3(eyeData.positions, true), NORMAL: vec3(eyeData.normals) },
    indices: bin.add(Uint16Array.from(eyeData.indices),
                     { type: 'SCALAR', componentType: UNSIGNED_SHORT, target: ELEMENT_ARRAY_BUFFER }),
    material: 1,
  };

  const frames = Math.round(kDuration * kFps) + 1;
  const times = Float32Array.from({ length: frames }, (_, f) => f / kFps);
  const weights = new Float32Array(2 * frames), rotations = new Float32Array(4 * frames);
  const translations = new Float32Array(3 * frames);
  for (let f = 0; f < frames; ++f) {
    const t = times[f], jaw = jawAt(t);
    weights[2 * f] = jaw;
    weights[2 * f + 1] = 0.6 * jawAt(t - 0.05) * (f % 2 ? 1 : 0.9);
    const nod = 0.03 * Math.sin(2 * Math.PI * t / kDuration);   // radians about x
    rotations.set([Math.sin(nod / 2), 0, 0, Math.cos(nod / 2)], 4 * f);
    translations.set([0, 0.002 * Math.sin(2 * Math.PI * t / 1.2), 0], 3 * f);
  }
  const input = bin.add(times, { type: 'SCALAR', componentType: FLOAT, minMax: true });
  const weightOutput = bin.add(weights, { type: 'SCALAR', componentType: FLOAT });
  const rotationOutput = bin.add(rotations, { type: 'VEC4', componentType: FLOAT });
  const translationOutput = bin.add(translations, { type: 'VEC3', componentType: FLOAT });
  const binary = bin.buffer();

  const json = {
    asset: { version: '2.0', generator: 'viaface tests/web/make_test_glb.mjs' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes: [
      { name: 'head', children: [1, 2, 3] },
      { name: 'face', mesh: 0 },
      { name: 'eye_left', mesh: 1, translation: [-0.028, 0.012, 0.074] },
      { name: 'eye_right', mesh: 1, translation: [0.028, 0.012, 0.074] },
    ],
    meshes: [
      { name: 'face', primitives: [face], weights: [0, 0], extras: { targetNames: ['jaw_open', 'lips_spread'] } },
      { name: 'eye', primitives: [eye] },
    ],
    materials: [
      { name: 'skin', pbrMetallicRoughness: { baseColorFactor: [1, 1, 1, 1], metallicFactor: 0, roughnessFactor: 0.65 } },
      { name: 'eye', pbrMetallicRoughness: { baseColorFactor: [0.05, 0.05, 0.06, 1], metallicFactor: 0, roughnessFactor: 0.2 } },
    ],
    animations: [{
      name: 'speech',
      samplers: [
        { input, output: weightOutput, interpolation: 'LINEAR' },
        { input, output: rotationOutput, interpolation: 'LINEAR' },
        { input, output: translationOutput, interpolation: 'LINEAR' },
      ],
      channels: [
        { sampler: 0, target: { node: 1, path: 'weights' } },
        { sampler: 1, target: { node: 0, path: 'rotation' } },
        { sampler: 2, target: { node: 0, path: 'translation' } },
      ],
    }],
    accessors: bin.accessors,
    bufferViews: bin.bufferViews,
    buffers: [{ byteLength: binary.length }],
  };
  return packGlb(json, binary);
}

/** The GLB container: 12-byte header, a JSON chunk padded with spaces, a BIN chunk with zeros. */
export function packGlb(json, binary) {
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const header = Buffer.alloc(12), jsonHeader = Buffer.alloc(8), binHeader = Buffer.alloc(8);
  const total = 12 + 8 + text.length + 8 + binary.length;
  header.writeUInt32LE(0x46546c67, 0); header.writeUInt32LE(2, 4); header.writeUInt32LE(total, 8);
  jsonHeader.writeUInt32LE(text.length, 0); jsonHeader.writeUInt32LE(0x4e4f534a, 4);
  binHeader.writeUInt32LE(binary.length, 0); binHeader.writeUInt32LE(0x004e4942, 4);
  return Buffer.concat([header, jsonHeader, text, binHeader, binary]);
}

/** 16-bit mono WAV: a 120 Hz buzz (five harmonics) whose amplitude follows the jaw. */
export function makeWav(rate = 16000) {
  const n = Math.round((kDuration + 0.5 / kFps) * rate);
  const samples = new Int16Array(n);
  for (let i = 0; i < n; ++i) {
    const t = i / rate;
    let s = 0;
    for (let h = 1; h <= 5; ++h) s += Math.sin(2 * Math.PI * 120 * h * t) / h;
    samples[i] = Math.round(9000 * jawAt(t) * s / 2.3);
  }
  const header = Buffer.alloc(44);
  header.write('RIFF', 0); header.writeUInt32LE(36 + 2 * n, 4); header.write('WAVE', 8);
  header.write('fmt ', 12); header.writeUInt32LE(16, 16); header.writeUInt16LE(1, 20);
  header.writeUInt16LE(1, 22); header.writeUInt32LE(rate, 24); header.writeUInt32LE(2 * rate, 28);
  header.writeUInt16LE(2, 32); header.writeUInt16LE(16, 34);
  header.write('data', 36); header.writeUInt32LE(2 * n, 40);
  return Buffer.concat([header, Buffer.from(samples.buffer)]);
}

if (process.argv[1] && path.resolve(process.argv[1]) === path.resolve(new URL(import.meta.url).pathname)) {
  const out = process.argv[2];
  if (!out) {
    console.error('usage: node make_test_glb.mjs OUT_DIR');
    process.exit(2);
  }
  fs.mkdirSync(out, { recursive: true });
  fs.writeFileSync(path.join(out, 'test.glb'), makeGlb());
  fs.writeFileSync(path.join(out, 'test.wav'), makeWav());
  console.log(`wrote ${path.join(out, 'test.glb')} and test.wav (${kDuration} s at ${kFps} fps)`);
}
