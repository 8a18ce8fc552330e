// Writes a small GLB for the tests: the cube [-1, 1]³ with one flat normal per
// face (24 vertices, 12 triangles, counter-clockwise from outside), one white
// dielectric material (metallic 0, roughness 1), and optionally a camera node.

import fs from 'node:fs';

const FACES = [
  // normal, u axis, v axis (u × v = normal)
  [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
  [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
  [[0, 1, 0], [1, 0, 0], [0, 0, -1]],
  [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
  [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
  [[0, 0, -1], [-1, 0, 0], [0, 1, 0]],
];

function pad4(buf, byte) {
  const n = (4 - (buf.length % 4)) % 4;
  return Buffer.concat([buf, Buffer.alloc(n, byte)]);
}

/** camera: optional { translation: [x,y,z], yfovDeg, znear, zfar } looking down −Z. */
export function writeCube(file, { camera = null, material = {} } = {}) {
  const pos = [];
  const nor = [];
  const idx = [];
  for (const [n, u, v] of FACES) {
    const base = pos.length / 3;
    for (const [su, sv] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
      for (let k = 0; k < 3; k++) pos.push(n[k] + su * u[k] + sv * v[k]);
      nor.push(...n);
    }
    idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
  }
  const p = Buffer.from(new Float32Array(pos).buffer);
  const nn = Buffer.from(new Float32Array(nor).buffer);
  const ii = Buffer.from(new Uint16Array(idx).buffer);
  const bin = Buffer.concat([p, nn, pad4(ii, 0)]);
  const nodes = [{ mesh: 0 }];
  const gltf = {
    asset: { version: '2.0', generator: 'threejs-ref test' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes,
    meshes: [{ primitives: [{ attributes: { POSITION: 0, NORMAL: 1 }, indices: 2, material: 0 }] }],
    materials: [{ pbrMetallicRoughness: { baseColorFactor: [1, 1, 1, 1], metallicFactor: 0, roughnessFactor: 1 }, ...material }],
    buffers: [{ byteLength: bin.length }],
    bufferViews: [
      { buffer: 0, byteOffset: 0, byteLength: p.length },
      { buffer: 0, byteOffset: p.length, byteLength: nn.length },
      { buffer: 0, byteOffset: p.length + nn.length, byteLength: ii.length },
    ],
    accessors: [
      { bufferView: 0, componentType: 5126, count: 24, type: 'VEC3', min: [-1, -1, -1], max: [1, 1, 1] },
      { bufferView: 1, componentType: 5126, count: 24, type: 'VEC3' },
      { bufferView: 2, componentType: 5123, count: 36, type: 'SCALAR' },
    ],
  };
  if (camera) {
    gltf.cameras = [{ type: 'perspective', perspective: { yfov: camera.yfovDeg * Math.PI / 180, znear: camera.znear, zfar: camera.zfar } }];
    nodes.push({ camera: 0, translation: camera.translation });
    gltf.scenes[0].nodes.push(1);
  }
  const json = pad4(Buffer.from(JSON.stringify(gltf)), 0x20);
  const total = 12 + 8 + json.length + 8 + bin.length;
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(total, 8);
  const chunk = (len, type) => {
    const c = Buffer.alloc(8);
    c.writeUInt32LE(len, 0);
    c.writeUInt32LE(type, 4);
    return c;
  };
  fs.writeFileSync(file, Buffer.concat([header, chunk(json.length, 0x4e4f534a), json, chunk(bin.length, 0x004e4942), bin]));
}
