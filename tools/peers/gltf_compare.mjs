#!/usr/bin/env node
// Static-position and morph-target errors of a coded glTF asset against its input, in world space
// (tools/peers/assets.py runs it once per coded file).
//
// usage: node gltf_compare.mjs INPUT.glb CODED.glb
// prints one JSON object (see the end of main): static_rms, static_max, morph_rms, morph_max and
// what was matched.
//
// Decoding: EXT_meshopt_compression and KHR_meshopt_compression bufferViews (either vertex codec
// version, v0 or v1) by npm meshoptimizer's own MeshoptDecoder (decodeGltfBuffer, with the view's
// mode and filter); a KHR_draco_mesh_compression primitive by npm draco3d; then every accessor is
// de-quantized as a viewer does: component type, `normalized` (KHR_mesh_quantization), sparse parts.
// A file with EXT_hdmc_morph_compression must be decoded first (`hdmc decode OUT.glb plain.glb`);
// it is refused here, not guessed at.
//
// World space, rest pose (node TRS/matrix as stored, no animation applied): every (node, primitive)
// instance of the default scene; a position p goes to M p, a POSITION target delta d to the linear
// part of M times d, where M is the node's world matrix, or for a skinned primitive (node.skin and
// JOINTS_0/WEIGHTS_0; glTF ignores the skinned node's own transform) world(joint) IBM(joint) of the
// vertex's largest-weight joint. Not the weighted sum: that would count a change of the skin weights
// as position error (RobotExpressive's hand weights sum to up to 1.76; gltfpack renormalises them to
// one, which moves those vertices by up to 1.15 units (of a 7.0 bounding-box diagonal) in a weighted rest pose), and the weights are
// not what is measured here. gltfpack moves its dequantization scale and offset into the node
// transform, or for a skinned mesh into the inverse bind matrices, so this undoes it.
//
// Vertex matching: gltfpack reorders vertices and welds those whose attributes are all equal, so
// there is no index correspondence. For each INPUT vertex, the candidates are the coded vertices
// (of all coded primitive instances with the same number of morph targets as the input primitive)
// nearest to it in world space: the nearest plus all within its distance + 2 x the median nearest
// distance (over that group), at most 16. Among them the one whose target deltas are closest (sum of
// squared differences over all targets) is taken; without targets, the nearest. The errors are then
// summed over every input vertex, so welding costs nothing where the welded vertices were equal. The
// freedom of choice nearly always lowers the error (it picks the best-fitting of the close vertices),
// in the coded file's favour. "resolved_away" counts vertices for which the delta tie-break chose a
// candidate other than the nearest. When the coded file keeps the input's primitives and vertex order
// (hdmc does), "identity_order" has the errors of vertex i against vertex i, without that freedom:
// tools/peers/assets.py uses it for hdmc and the matched figures for gltfpack, so any bias of the
// matcher is in the peer's favour.
import fs from 'node:fs';
import { createRequire } from 'node:module';
import { MeshoptDecoder } from 'meshoptimizer/decoder';
import draco3d from 'draco3d';

let draco = null;

const COMPONENT = {
  5120: [1, (x) => Math.max(x / 127, -1)],
  5121: [1, (x) => x / 255],
  5122: [2, (x) => Math.max(x / 32767, -1)],
  5123: [2, (x) => x / 65535],
  5125: [4, (x) => x / 4294967295],
  5126: [4, (x) => x],
};
const WIDTH = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

function fail(msg) {
  throw new Error(msg);
}

function loadGlb(file) {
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

function bufferViewData(doc, index) {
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
function readAccessor(doc, index, inline) {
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

function decodeDracoPositions(doc, ext) {
  const src = bufferViewData(doc, ext.bufferView);
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(new Int8Array(src.buffer, src.byteOffset, src.byteLength), src.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) fail(`${doc.file}: Draco decoding failed: ${status.error_msg()}`);
    const attr = decoder.GetAttributeByUniqueId(mesh, ext.attributes.POSITION);
    const n = mesh.num_points() * attr.num_components();
    const ptr = draco._malloc(n * 4);
    decoder.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, n * 4, ptr);
    const position = Float64Array.from(new Float32Array(draco.HEAPF32.buffer, ptr, n));
    draco._free(ptr);
    return position;
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}

// Column-major 4x4, as glTF stores it.
function mat4Mul(a, b) {
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}
function nodeMatrix(n) {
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

// Every (node, primitive) instance of the default scene, in world space:
// { positions: Float64Array(3V), targets: [Float64Array(3V)], V, T, node, mesh, primitive }.
function worldInstances(doc) {
  const g = doc.gltf;
  if ((g.extensionsUsed || []).includes('EXT_hdmc_morph_compression'))
    fail(`${doc.file}: uses EXT_hdmc_morph_compression: decode it first (hdmc decode IN.glb plain.glb)`);
  const nodes = g.nodes || [];
  const world = new Array(nodes.length);
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const visit = [];
  const walk = (i, parent, depth) => {
    if (depth > nodes.length) fail(`${doc.file}: node hierarchy has a cycle`);
    world[i] = mat4Mul(parent, nodeMatrix(nodes[i]));
    visit.push(i);
    for (const c of nodes[i].children || []) walk(c, world[i], depth + 1);
  };
  let roots;
  if (g.scenes && g.scenes.length) roots = g.scenes[g.scene || 0].nodes || [];
  else { // no scene: every node that is nobody's child
    const child = new Set(nodes.flatMap((n) => n.children || []));
    roots = nodes.map((_, i) => i).filter((i) => !child.has(i));
  }
  for (const r of roots) walk(r, identity, 0);
  // Joints may sit outside the scene's hierarchy walk only in broken files; compute them anyway.
  const worldOf = (j) => world[j] || fail(`${doc.file}: joint node ${j} is not in the scene`);
  const out = [];
  for (const ni of visit) {
    const n = nodes[ni];
    if (n.mesh === undefined) continue;
    const mesh = g.meshes[n.mesh];
    mesh.primitives.forEach((prim, pi) => {
      const dracoExt = prim.extensions && prim.extensions.KHR_draco_mesh_compression;
      if (prim.attributes.POSITION === undefined && !dracoExt) return;
      const local = dracoExt ? decodeDracoPositions(doc, dracoExt) : readAccessor(doc, prim.attributes.POSITION);
      const V = local.length / 3;
      const targets = (prim.targets || []).map((t) => (t.POSITION !== undefined ? readAccessor(doc, t.POSITION) : new Float64Array(V * 3)));
      if (targets.some((t) => t.length !== local.length)) fail(`${doc.file}: mesh ${n.mesh} primitive ${pi}: a target's count differs from POSITION's`);
      let perVertex = null; // per-vertex skinning matrices, or null for the node's world matrix
      if (n.skin !== undefined && prim.attributes.JOINTS_0 !== undefined && prim.attributes.WEIGHTS_0 !== undefined) {
        const skin = g.skins[n.skin];
        const ibm = skin.inverseBindMatrices !== undefined ? readAccessor(doc, skin.inverseBindMatrices) : null;
        const jm = skin.joints.map((j, k) => mat4Mul(worldOf(j), ibm ? Array.from(ibm.subarray(16 * k, 16 * k + 16)) : identity));
        const sets = [];
        for (let s = 0; prim.attributes[`JOINTS_${s}`] !== undefined; ++s)
          sets.push([readAccessor(doc, prim.attributes[`JOINTS_${s}`]), readAccessor(doc, prim.attributes[`WEIGHTS_${s}`])]);
        perVertex = new Array(V);
        for (let v = 0; v < V; ++v) {
          let best = -1, bw = 0;
          for (const [J, W] of sets)
            for (let k = 0; k < 4; ++k) if (W[v * 4 + k] > bw) bw = W[v * 4 + k], best = J[v * 4 + k];
          perVertex[v] = best < 0 ? world[ni] : jm[best] || fail(`${doc.file}: joint index ${best} out of range`);
        }
      }
      const M = world[ni];
      const positions = new Float64Array(V * 3);
      const wt = targets.map(() => new Float64Array(V * 3));
      for (let v = 0; v < V; ++v) {
        const m = perVertex ? perVertex[v] : M;
        const x = local[v * 3], y = local[v * 3 + 1], z = local[v * 3 + 2];
        for (let r = 0; r < 3; ++r) positions[v * 3 + r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r];
        targets.forEach((t, k) => {
          const dx = t[v * 3], dy = t[v * 3 + 1], dz = t[v * 3 + 2];
          for (let r = 0; r < 3; ++r) wt[k][v * 3 + r] = m[r] * dx + m[4 + r] * dy + m[8 + r] * dz;
        });
      }
      out.push({ node: ni, mesh: n.mesh, primitive: pi, V, T: targets.length, positions, targets: wt, skinned: !!perVertex });
    });
  }
  return out;
}

// Uniform grid over a point set, about two points per cell.
class Grid {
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
  // Points within (nearest distance + slack), nearest first, at most limit.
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
      if (found.length && ring * this.cell >= best + slack) { complete = true; break; }
    }
    let all = found;
    if (!complete) {
      all = [];
      for (let i = 0; i < this.p.length / 3; ++i) all.push([i, this.dist(i, x, y, z)]);
    }
    let d0 = Infinity;
    for (const e of all) d0 = Math.min(d0, e[1]);
    return all.filter((e) => e[1] <= d0 + slack).sort((a, b) => a[1] - b[1]).slice(0, limit);
  }
}

function concat(arrays) {
  const n = arrays.reduce((s, a) => s + a.length, 0);
  const out = new Float64Array(n);
  let o = 0;
  for (const a of arrays) out.set(a, o), (o += a.length);
  return out;
}

function compare(input, coded) {
  const groups = [...new Set(input.map((x) => x.T))].sort((a, b) => a - b);
  let sSum = 0, sMax = 0, sN = 0, mSum = 0, mMax = 0, mN = 0, ambiguous = 0, away = 0;
  const report = [], instances = [];
  for (const T of groups) {
    const ins = input.filter((x) => x.T === T), outs = coded.filter((x) => x.T === T);
    if (!outs.length)
      fail(`no coded primitive has ${T} morph target(s), but ${ins.length} input primitive(s) do`);
    const pos = concat(outs.map((x) => x.positions));
    const tgt = T ? [...Array(T).keys()].map((k) => concat(outs.map((x) => x.targets[k]))) : [];
    const grid = new Grid(pos);
    const queries = concat(ins.map((x) => x.positions));
    const Q = queries.length / 3;
    const nearest = new Float64Array(Q);
    for (let i = 0; i < Q; ++i) nearest[i] = grid.near(queries[i * 3], queries[i * 3 + 1], queries[i * 3 + 2], 0, 1)[0][1];
    const sorted = Float64Array.from(nearest).sort();
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < queries.length; ++i) { lo[i % 3] = Math.min(lo[i % 3], queries[i]); hi[i % 3] = Math.max(hi[i % 3], queries[i]); }
    const slack = 2 * sorted[Math.floor(Q / 2)] + 1e-9 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let q = 0;
    for (const inst of ins) {
      let iSum = 0, iMax = 0;
      for (let v = 0; v < inst.V; ++v, ++q) {
        const x = inst.positions[v * 3], y = inst.positions[v * 3 + 1], z = inst.positions[v * 3 + 2];
        const cand = grid.near(x, y, z, slack, 16);
        let best = cand[0][0], bestErr = Infinity;
        if (T) {
          for (const [j] of cand) {
            let e = 0;
            for (let k = 0; k < T && e < bestErr; ++k) {
              const a = inst.targets[k], b = tgt[k];
              for (let r = 0; r < 3; ++r) e += (a[v * 3 + r] - b[j * 3 + r]) ** 2;
            }
            if (e < bestErr) bestErr = e, best = j;
          }
          for (let k = 0; k < T; ++k) {
            const a = inst.targets[k], b = tgt[k];
            let e = 0;
            for (let r = 0; r < 3; ++r) e += (a[v * 3 + r] - b[best * 3 + r]) ** 2;
            mSum += e, mMax = Math.max(mMax, e), ++mN;
          }
        }
        if (cand.length > 1) ++ambiguous;
        if (best !== cand[0][0]) ++away;
        const e = (x - pos[best * 3]) ** 2 + (y - pos[best * 3 + 1]) ** 2 + (z - pos[best * 3 + 2]) ** 2;
        sSum += e, sMax = Math.max(sMax, e), ++sN;
        iSum += e, iMax = Math.max(iMax, e);
      }
      instances.push({ node: inst.node, mesh: inst.mesh, primitive: inst.primitive, vertices: inst.V, targets: T,
        skinned: inst.skinned, static_rms: Math.sqrt(iSum / inst.V), static_max: Math.sqrt(iMax) });
    }
    report.push({ targets: T, input_primitives: ins.length, coded_primitives: outs.length,
      input_vertices: Q, coded_vertices: pos.length / 3, slack });
  }
  const extras = coded.filter((x) => !groups.includes(x.T));
  if (extras.length) fail(`coded file has primitive(s) with ${[...new Set(extras.map((x) => x.T))].join(', ')} morph targets that the input has not`);
  return {
    static_rms: Math.sqrt(sSum / sN), static_max: Math.sqrt(sMax), static_vertices: sN,
    morph_rms: mN ? Math.sqrt(mSum / mN) : null, morph_max: mN ? Math.sqrt(mMax) : null, morph_deltas: mN,
    ambiguous, resolved_away: away, groups: report, input_instances: instances,
  };
}

// The same errors without matching, vertex i against vertex i, when the coded file has the input's
// primitive instances in the same order with the same vertex and target counts (hdmc keeps the order;
// gltfpack does not): a check on the matcher, which can only find less.
function identityOrder(input, coded) {
  if (input.length !== coded.length || input.some((x, i) => x.V !== coded[i].V || x.T !== coded[i].T)) return null;
  let sSum = 0, sMax = 0, sN = 0, mSum = 0, mN = 0;
  input.forEach((x, i) => {
    const y = coded[i];
    for (let v = 0; v < x.V; ++v) {
      let e = 0;
      for (let r = 0; r < 3; ++r) e += (x.positions[v * 3 + r] - y.positions[v * 3 + r]) ** 2;
      sSum += e, sMax = Math.max(sMax, e), ++sN;
      for (let k = 0; k < x.T; ++k) {
        let d = 0;
        for (let r = 0; r < 3; ++r) d += (x.targets[k][v * 3 + r] - y.targets[k][v * 3 + r]) ** 2;
        mSum += d, ++mN;
      }
    }
  });
  return { static_rms: Math.sqrt(sSum / sN), static_max: Math.sqrt(sMax), morph_rms: mN ? Math.sqrt(mSum / mN) : null };
}

async function main() {
  const argv = process.argv.slice(2);
  if (argv.length !== 2 || argv[0].startsWith('-')) fail('usage: node gltf_compare.mjs INPUT.glb CODED.glb');
  const docs = argv.map(loadGlb);
  await MeshoptDecoder.ready;
  if (docs.some((d) => JSON.stringify(d.gltf.extensionsUsed || []).includes('KHR_draco_mesh_compression'))) {
    const wasm = fs.readFileSync(createRequire(import.meta.url).resolve('draco3d/draco_decoder.wasm'));
    draco = await draco3d.createDecoderModule({ wasmBinary: wasm });
  }
  const [input, coded] = docs.map(worldInstances);
  if (!input.length) fail(`${argv[0]}: no mesh primitive in the default scene`);
  const r = compare(input, coded);
  r.identity_order = identityOrder(input, coded);
  let extent = 0; // largest target delta length in the input, for scale
  for (const x of input) for (const t of x.targets) for (let v = 0; v < x.V; ++v) extent = Math.max(extent, Math.hypot(t[v * 3], t[v * 3 + 1], t[v * 3 + 2]));
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const x of input) for (let i = 0; i < x.positions.length; ++i) { lo[i % 3] = Math.min(lo[i % 3], x.positions[i]); hi[i % 3] = Math.max(hi[i % 3], x.positions[i]); }
  process.stdout.write(JSON.stringify({
    ...r,
    input_bbox_diagonal: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]),
    input_largest_delta: extent,
    input_primitives: input.length, coded_primitives: coded.length,
    input_targets: input.reduce((s, x) => s + x.T, 0), coded_targets: coded.reduce((s, x) => s + x.T, 0),
    input_skinned_primitives: input.filter((x) => x.skinned).length,
    coded_skinned_primitives: coded.filter((x) => x.skinned).length,
    coded_extensions: docs[1].gltf.extensionsUsed || [],
  }) + '\n');
}

main().catch((e) => { process.stderr.write(`gltf_compare.mjs: ${e.message || e}\n`); process.exit(1); });
