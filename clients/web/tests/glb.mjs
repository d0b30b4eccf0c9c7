// A small, valid, animated GLB written by hand, following the recording convention the dashboard
// plays (see ui/viewer3d.js): a "strokes" node whose children "stroke_<i>" step from scale 0 to 1
// at the time stroke i is painted, one animation named "session", and
// asset.extras.easel.strokes_executed. An "arm" node moves linearly over the canvas, so both
// interpolations are exercised.

const FLOAT = 5126;
const USHORT = 5123;

class BinaryBuilder {
  constructor() {
    this.chunks = [];
    this.length = 0;
    this.views = [];
    this.accessors = [];
  }

  /** Appends a typed array as one bufferView + accessor; returns the accessor index. */
  add(array, { componentType, type, count, target, min, max }) {
    const pad = (4 - (this.length % 4)) % 4;
    if (pad) this.chunks.push(new Uint8Array(pad));
    this.length += pad;
    const bytes = new Uint8Array(array.buffer, array.byteOffset, array.byteLength);
    this.views.push({ buffer: 0, byteOffset: this.length, byteLength: bytes.length, ...(target ? { target } : {}) });
    this.chunks.push(bytes);
    this.length += bytes.length;
    this.accessors.push({ bufferView: this.views.length - 1, componentType, count, type, ...(min ? { min, max } : {}) });
    return this.accessors.length - 1;
  }

  bytes() {
    const out = new Uint8Array(Math.ceil(this.length / 4) * 4);
    let offset = 0;
    for (const c of this.chunks) {
      out.set(c, offset);
      offset += c.length;
    }
    return out;
  }
}

function quad(bin, w, h) {
  const positions = new Float32Array([-w / 2, 0, -h / 2, w / 2, 0, -h / 2, w / 2, 0, h / 2, -w / 2, 0, h / 2]);
  const normals = new Float32Array([0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0]);
  const indices = new Uint16Array([0, 2, 1, 0, 3, 2]);
  return {
    POSITION: bin.add(positions, { componentType: FLOAT, type: 'VEC3', count: 4, target: 34962, min: [-w / 2, 0, -h / 2], max: [w / 2, 0, h / 2] }),
    NORMAL: bin.add(normals, { componentType: FLOAT, type: 'VEC3', count: 4, target: 34962 }),
    indices: bin.add(indices, { componentType: USHORT, type: 'SCALAR', count: 6, target: 34963 }),
  };
}

/**
 * @param {object} options
 * @param {number[]} options.strokeTimes  seconds at which stroke i is painted (increasing)
 * @param {number} options.duration  the session's length (≥ the last stroke time)
 * @returns {{ glb: Buffer, strokes: number, duration: number, strokeTimes: number[] }}
 */
export function makeRecordingGlb({ strokeTimes = [0.3, 0.6, 0.9, 1.2, 1.5, 1.8], duration = 2.0 } = {}) {
  const bin = new BinaryBuilder();
  const canvasMesh = quad(bin, 0.4, 0.3);
  const strokeMesh = quad(bin, 0.1, 0.03);
  const armMesh = quad(bin, 0.03, 0.03);
  const colours = [[0.85, 0.39, 0.23, 1], [0.18, 0.44, 0.7, 1], [0.2, 0.55, 0.34, 1], [0.9, 0.8, 0.55, 1]];
  const materials = [{ name: 'canvas', pbrMetallicRoughness: { baseColorFactor: [1, 0.98, 0.94, 1], metallicFactor: 0, roughnessFactor: 1 }, doubleSided: true },
    ...colours.map((c, i) => ({ name: `paint_${i}`, pbrMetallicRoughness: { baseColorFactor: c, metallicFactor: 0, roughnessFactor: 0.8 }, doubleSided: true })),
    { name: 'arm', pbrMetallicRoughness: { baseColorFactor: [0.23, 0.23, 0.35, 1], metallicFactor: 0.2, roughnessFactor: 0.6 }, doubleSided: true }];
  const meshes = [{ name: 'canvas', primitives: [{ attributes: { POSITION: canvasMesh.POSITION, NORMAL: canvasMesh.NORMAL }, indices: canvasMesh.indices, material: 0 }] },
    ...colours.map((_, i) => ({ name: `stroke_paint_${i}`, primitives: [{ attributes: { POSITION: strokeMesh.POSITION, NORMAL: strokeMesh.NORMAL }, indices: strokeMesh.indices, material: 1 + i }] })),
    { name: 'arm', primitives: [{ attributes: { POSITION: armMesh.POSITION, NORMAL: armMesh.NORMAL }, indices: armMesh.indices, material: 1 + colours.length }] }];

  const nodes = [{ name: 'canvas', mesh: 0 }, { name: 'strokes', translation: [0, 0.002, 0], children: [] }];
  const samplers = [];
  const channels = [];
  strokeTimes.forEach((t, i) => {
    const row = Math.floor(i / 2);
    nodes[1].children.push(nodes.length);
    nodes.push({ name: `stroke_${i}`, mesh: 1 + (i % colours.length), translation: [i % 2 === 0 ? -0.08 : 0.08, 0, -0.1 + row * 0.06], scale: [0, 0, 0] });
    const input = bin.add(new Float32Array([0, t]), { componentType: FLOAT, type: 'SCALAR', count: 2, min: [0], max: [t] });
    const output = bin.add(new Float32Array([0, 0, 0, 1, 1, 1]), { componentType: FLOAT, type: 'VEC3', count: 2 });
    samplers.push({ input, output, interpolation: 'STEP' });
    channels.push({ sampler: samplers.length - 1, target: { node: nodes.length - 1, path: 'scale' } });
  });
  const armNode = nodes.length;
  nodes.push({ name: 'arm', mesh: 1 + colours.length, translation: [-0.15, 0.05, -0.1] });
  const armIn = bin.add(new Float32Array([0, duration]), { componentType: FLOAT, type: 'SCALAR', count: 2, min: [0], max: [duration] });
  const armOut = bin.add(new Float32Array([-0.15, 0.05, -0.1, 0.15, 0.05, 0.1]), { componentType: FLOAT, type: 'VEC3', count: 2 });
  samplers.push({ input: armIn, output: armOut, interpolation: 'LINEAR' });
  channels.push({ sampler: samplers.length - 1, target: { node: armNode, path: 'translation' } });

  const body = bin.bytes();
  const json = {
    asset: { version: '2.0', generator: 'easel dashboard e2e test', extras: { easel: { strokes_executed: strokeTimes.length } } },
    scene: 0,
    scenes: [{ name: 'session', nodes: [0, 1, armNode] }],
    nodes,
    meshes,
    materials,
    accessors: bin.accessors,
    bufferViews: bin.views,
    buffers: [{ byteLength: body.length }],
    animations: [{ name: 'session', samplers, channels }],
  };
  let jsonBytes = Buffer.from(JSON.stringify(json), 'utf8');
  const pad = (4 - (jsonBytes.length % 4)) % 4;
  jsonBytes = Buffer.concat([jsonBytes, Buffer.alloc(pad, 0x20)]);
  const total = 12 + 8 + jsonBytes.length + 8 + body.length;
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(total, 8);
  const chunkHeader = (length, type) => {
    const b = Buffer.alloc(8);
    b.writeUInt32LE(length, 0);
    b.writeUInt32LE(type, 4);
    return b;
  };
  const glb = Buffer.concat([header, chunkHeader(jsonBytes.length, 0x4e4f534a), jsonBytes, chunkHeader(body.length, 0x004e4942), Buffer.from(body)]);
  return { glb, strokes: strokeTimes.length, duration, strokeTimes };
}
