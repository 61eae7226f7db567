// Reading a .glb as a viewer does, for the peers measurements (measure.mjs, gltf_compare.mjs):
// EXT_ and KHR_meshopt_compression views by npm meshoptimizer's own MeshoptDecoder, accessors
// de-quantized (component type, `normalized`, sparse parts), Draco by npm draco3d, node
// transforms; and a uniform grid for nearest-point queries.
import fs from 'node:fs';
import { MeshoptDecoder } from 'meshoptimizer/decoder';

export { MeshoptDecoder };

export const COMPONENT = { // bytes, normalized value
  5120: [1, (x) => Math.max(x / 127, -1)],
  5121: [1, (x) => x / 255],
  5122: [2, (x) => Math.max(x / 32767, -1)],
  5123: [2, (x) => x / 65535],
  5125: [4, (x) => x / 4294967295],
  5126: [4, (x) => x],
};
export const WIDTH = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

function fail(msg) {
  throw new Error(msg);
}

// { file, gltf, bin, cache } (cache: decoded bufferViews).
export function loadGlb(file) {
  const buf = fs.readFileSync(file);
  if (buf.length < 20 || buf.readUInt32LE(0) !== 0x46546c67) fail(`${file}: not a .glb file`);
  let off = 12, json = null, bin = null;
  while (off + 8 <= buf.length) {
    const len = buf.readUInt32LE(off), type = buf.readUInt32LE(off + 4);
    const chunk = buf.subarray(off + 8, off + 8 + len);
    if (type === 0x4e4f534a) json = JSON.parse(chunk.toString('utf8'));
    else if (type === 0x004e4942) bin = chunk;
    off += 8 + len;
  }
  if (!json) fail(`${file}: no JSON chunk`);
  return { file, gltf: json, bin, cache: new Map() };
}

function bufferData(doc, index) {
  const b = doc.gltf.buffers[index];
  if (b.uri === undefined) {
    if (!doc.bin) fail(`${doc.file}: buffer ${index} has no BIN chunk`);
    return doc.bin;
  }
  if (b.uri.startsWith('data:')) return Buffer.from(b.uri.split(',')[1], 'base64');
  fail(`${doc.file}: external buffer ${b.uri} is not supported`);
}

export function bufferViewData(doc, index) {
  if (doc.cache.has(index)) return doc.cache.get(index);
  const bv = doc.gltf.bufferViews[index];
  const ext = bv.extensions && (bv.extensions.KHR_meshopt_compression || bv.extensions.EXT_meshopt_compression);
  let data;
  if (ext) {
    const src = bufferData(doc, ext.buffer).subarray(ext.byteOffset || 0, (ext.byteOffset || 0) + ext.byteLength);
    data = new Uint8Array(ext.count * ext.byteStride);
    MeshoptDecoder.decodeGltfBuffer(data, ext.count, ext.byteStride, new Uint8Array(src), ext.mode, ext.filter || 'NONE');
  } else {
    const b = bufferData(doc, bv.buffer);
    data = new Uint8Array(b.buffer, b.byteOffset + (bv.byteOffset || 0), bv.byteLength);
  }
  doc.cache.set(index, data);
  return data;
}

// Float64Array of count * width de-quantized values; `inline` describes a sparse part.
export function readAccessor(doc, index, inline) {
  const a = inline || doc.gltf.accessors[index];
  const [size, norm] = COMPONENT[a.componentType] || fail(`${doc.file}: accessor component type ${a.componentType}`);
  const width = WIDTH[a.type];
  const out = new Float64Array(a.count * width);
  const conv = a.normalized ? norm : (x) => x;
  if (a.bufferView !== undefined) {
    const data = bufferViewData(doc, a.bufferView);
    const bv = doc.gltf.bufferViews[a.bufferView];
    const stride = bv.byteStride || size * width;
    const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
    const get = {
      5120: (o) => dv.getInt8(o), 5121: (o) => dv.getUint8(o), 5122: (o) => dv.getInt16(o, true),
      5123: (o) => dv.getUint16(o, true), 5125: (o) => dv.getUint32(o, true), 5126: (o) => dv.getFloat32(o, true),
    }[a.componentType];
    for (let i = 0; i < a.count; ++i)
      for (let k = 0; k < width; ++k) out[i * width + k] = conv(get((a.byteOffset || 0) + i * stride + k * size));
  }
  if (a.sparse) {
    const s = a.sparse;
    const idx = readAccessor(doc, null, {
      bufferView: s.indices.bufferView, byteOffset: s.indices.byteOffset, componentType: s.indices.componentType,
      count: s.count, type: 'SCALAR',
    });
    const val = readAccessor(doc, null, {
      bufferView: s.values.bufferView, byteOffset: s.values.byteOffset, componentType: a.componentType,
      normalized: a.normalized, count: s.count, type: a.type,
    });
    for (let i = 0; i < s.count; ++i) for (let k = 0; k < width; ++k) out[idx[i] * width + k] = val[i * width + k];
  }
  return out;
}

// The POSITION values (as float, in Draco's point order, which the glTF accessors follow) and the
// triangles of a KHR_draco_mesh_compression primitive, decoded as three.js' DRACOLoader does;
// draco: the npm draco3d decoder module.
export function decodeDraco(draco, doc, ext) {
  const src = bufferViewData(doc, ext.bufferView);
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(new Int8Array(src.buffer, src.byteOffset, src.byteLength), src.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) fail(`${doc.file}: Draco decoding failed: ${status.error_msg()}`);
    const attr = decoder.GetAttributeByUniqueId(mesh, ext.attributes.POSITION);
    const n = mesh.num_points() * attr.num_components();
    let ptr = draco._malloc(n * 4);
    decoder.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, n * 4, ptr);
    const position = Float64Array.from(new Float32Array(draco.HEAPF32.buffer, ptr, n));
    draco._free(ptr);
    const ni = mesh.num_faces() * 3;
    ptr = draco._malloc(ni * 4);
    decoder.GetTrianglesUInt32Array(mesh, ni * 4, ptr);
    const faces = Array.from(new Uint32Array(draco.HEAPU32.buffer, ptr, ni));
    draco._free(ptr);
    return { position, faces };
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}

// Column-major 4x4, as glTF stores it.
export function mat4Mul(a, b) {
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}

export function nodeMatrix(n) {
  if (n.matrix) return n.matrix.slice();
  const [tx, ty, tz] = n.translation || [0, 0, 0];
  const [x, y, z, w] = n.rotation || [0, 0, 0, 1];
  const [sx, sy, sz] = n.scale || [1, 1, 1];
  return [
    (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
    2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
    2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
    tx, ty, tz, 1];
}

// Uniform grid over a point set (xyz, flat), about two points per cell.
export class Grid {
  constructor(p) {
    this.p = p;
    const n = p.length / 3;
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < p.length; ++i) { lo[i % 3] = Math.min(lo[i % 3], p[i]); hi[i % 3] = Math.max(hi[i % 3], p[i]); }
    const ext = [0, 1, 2].map((a) => Math.max(hi[a] - lo[a], 1e-12));
    this.cell = Math.max(Math.cbrt((ext[0] * ext[1] * ext[2]) / Math.max(1, n / 2)), Math.max(...ext) / 256);
    this.lo = lo;
    this.map = new Map();
    for (let i = 0; i < n; ++i) {
      const k = this.key(...this.coords(p[i * 3], p[i * 3 + 1], p[i * 3 + 2]));
      let a = this.map.get(k);
      if (!a) this.map.set(k, (a = []));
      a.push(i);
    }
  }
  coords(x, y, z) {
    return [Math.floor((x - this.lo[0]) / this.cell), Math.floor((y - this.lo[1]) / this.cell), Math.floor((z - this.lo[2]) / this.cell)];
  }
  key(x, y, z) { return ((x + 1024) * 4096 + (y + 1024)) * 4096 + (z + 1024); }
  dist(i, x, y, z) { return Math.hypot(this.p[i * 3] - x, this.p[i * 3 + 1] - y, this.p[i * 3 + 2] - z); }
  // Points within (nearest distance + slack) of (x, y, z), nearest first, at most limit.
  near(x, y, z, slack, limit) {
    const [cx, cy, cz] = this.coords(x, y, z);
    const found = [];
    let best = Infinity, complete = false;
    for (let ring = 0; ring <= 3; ++ring) {
      for (let dx = -ring; dx <= ring; ++dx) for (let dy = -ring; dy <= ring; ++dy) for (let dz = -ring; dz <= ring; ++dz) {
        if (Math.max(Math.abs(dx), Math.abs(dy), Math.abs(dz)) !== ring) continue;
        const a = this.map.get(this.key(cx + dx, cy + dy, cz + dz));
        if (!a) continue;
        for (const i of a) {
          const d = this.dist(i, x, y, z);
          found.push([i, d]);
          if (d < best) best = d;
        }
      }
      // Every point outside rings 0..ring is farther than ring * cell.
      if (found.length && ring * this.cell >= best + slack) { complete = true; break; }
    }
    let all = found;
    if (!complete) { // far from the grid's points (e.g. a dropped vertex): look at all of them
      all = [];
      for (let i = 0; i < this.p.length / 3; ++i) all.push([i, this.dist(i, x, y, z)]);
    }
    let d0 = Infinity;
    for (const e of all) d0 = Math.min(d0, e[1]);
    return all.filter((e) => e[1] <= d0 + slack).sort((a, b) => a[1] - b[1]).slice(0, limit);
  }
}
