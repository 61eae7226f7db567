#!/usr/bin/env node
// Position and normal error of a decoded mesh-cache glb against the file it was made from
// (issue #16, NORMAL morph targets).
//
//   node tools/normals/measure.mjs REFERENCE.glb DECODED.glb [--recompute-normals]
//
// REFERENCE is the encoder's input (a Blender export or `hdmc convert --with-normals
// --no-compress`); DECODED is what a player shows: `hdmc decode` output (plain targets, a
// KHR_draco_mesh_compression base decoded by npm `draco3d`) or gltfpack output (decoded by npm
// `meshoptimizer`'s MeshoptDecoder, de-quantized through `normalized` and the node transform, as
// KHR_mesh_quantization has it). Both files are evaluated at the key times of REFERENCE's weights
// animation: morphed position base + sum w_i target_i in world space, and morphed normal
// normalize(N^-T (n + sum w_i dn_i)), N the node's world matrix. A target without NORMAL (e.g.
// `--normals drop`) leaves the base normal, which is what a player then shades with.
//
// Prints one JSON object: position rms / max / psnr over all frames and vertices (the bounding box
// diagonal of REFERENCE's frames), and the angle between the reference and decoded normals
// (mean, median, 99th percentile and max degrees over all vertices and frames).
//
// Vertex correspondence: the same order when both files have as many vertices and frame 0
// agrees to within 1e-3 of the diagonal everywhere (hdmc keeps the order); otherwise (gltfpack
// reorders) every reference vertex takes, among the decoded vertices near it in frame 0, the one
// with the smallest position error summed over all frames. Coarse quantization leaves several
// decoded vertices within noise of one another (e.g. the two sides of an ear), and a wrong pick
// there shows as a flipped normal; so the normal error takes, among the candidates whose summed
// position error is within 4x the smallest (RMS within 2x), the one with the smallest normal
// error. That can only lower the normal error reported, for either codec.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath, pathToFileURL } from 'node:url';

// The decoders are the peers harness's npm packages (tools/peers/node_modules).
const peers = path.join(path.dirname(fileURLToPath(import.meta.url)), '..', 'peers');
const { MeshoptDecoder } = await import(pathToFileURL(path.join(peers, 'node_modules/meshoptimizer/meshopt_decoder.mjs')));
const draco3d = createRequire(path.join(peers, 'package.json'))('draco3d');
let draco = null;

const COMPONENT = {
  5120: { size: 1, get: (dv, o) => dv.getInt8(o), norm: (x) => Math.max(x / 127, -1) },
  5121: { size: 1, get: (dv, o) => dv.getUint8(o), norm: (x) => x / 255 },
  5122: { size: 2, get: (dv, o) => dv.getInt16(o, true), norm: (x) => Math.max(x / 32767, -1) },
  5123: { size: 2, get: (dv, o) => dv.getUint16(o, true), norm: (x) => x / 65535 },
  5125: { size: 4, get: (dv, o) => dv.getUint32(o, true), norm: (x) => x / 4294967295 },
  5126: { size: 4, get: (dv, o) => dv.getFloat32(o, true), norm: (x) => x },
};
const WIDTH = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };

function loadGlb(file) {
  const buf = fs.readFileSync(file);
  if (buf.length < 12 || buf.readUInt32LE(0) !== 0x46546c67) throw new Error(`${file}: not a glb`);
  let off = 12, gltf = null, bin = null;
  while (off + 8 <= buf.length) {
    const len = buf.readUInt32LE(off), type = buf.readUInt32LE(off + 4);
    const chunk = buf.subarray(off + 8, off + 8 + len);
    if (type === 0x4e4f534a) gltf = JSON.parse(chunk.toString('utf8'));
    else if (type === 0x004e4942) bin = chunk;
    off += 8 + len;
  }
  return { file, gltf, bin, views: new Map() };
}

function bufferBytes(doc, index) {
  const b = doc.gltf.buffers[index];
  if (b.uri === undefined) return doc.bin;
  if (b.uri.startsWith('data:')) return Buffer.from(b.uri.split(',')[1], 'base64');
  return fs.readFileSync(path.join(path.dirname(doc.file), decodeURIComponent(b.uri)));
}

function viewBytes(doc, index) {
  if (doc.views.has(index)) return doc.views.get(index);
  const bv = doc.gltf.bufferViews[index];
  const mo = bv.extensions && (bv.extensions.EXT_meshopt_compression || bv.extensions.KHR_meshopt_compression);
  let data;
  if (mo) {
    const src = bufferBytes(doc, mo.buffer).subarray(mo.byteOffset || 0, (mo.byteOffset || 0) + mo.byteLength);
    data = new Uint8Array(mo.count * mo.byteStride);
    MeshoptDecoder.decodeGltfBuffer(data, mo.count, mo.byteStride, new Uint8Array(src), mo.mode, mo.filter || 'NONE');
  } else {
    const b = bufferBytes(doc, bv.buffer);
    data = new Uint8Array(b.buffer, b.byteOffset + (bv.byteOffset || 0), bv.byteLength);
  }
  doc.views.set(index, data);
  return data;
}

// count * width doubles; `a` may be an inline description (a sparse accessor's parts).
function readAccessor(doc, a) {
  if (typeof a === 'number') a = doc.gltf.accessors[a];
  const c = COMPONENT[a.componentType], width = WIDTH[a.type];
  const out = new Float64Array(a.count * width);
  const conv = a.normalized ? c.norm : (x) => x;
  if (a.bufferView !== undefined) {
    const data = viewBytes(doc, a.bufferView);
    const stride = doc.gltf.bufferViews[a.bufferView].byteStride || c.size * width;
    const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
    for (let i = 0; i < a.count; ++i)
      for (let k = 0; k < width; ++k) out[i * width + k] = conv(c.get(dv, (a.byteOffset || 0) + i * stride + k * c.size));
  }
  if (a.sparse) {
    const s = a.sparse;
    const idx = readAccessor(doc, { bufferView: s.indices.bufferView, byteOffset: s.indices.byteOffset,
      componentType: s.indices.componentType, count: s.count, type: 'SCALAR' });
    const val = readAccessor(doc, { bufferView: s.values.bufferView, byteOffset: s.values.byteOffset,
      componentType: a.componentType, normalized: a.normalized, count: s.count, type: a.type });
    for (let i = 0; i < s.count; ++i) for (let k = 0; k < width; ++k) out[idx[i] * width + k] = val[i * width + k];
  }
  return out;
}

// The base attributes of a KHR_draco_mesh_compression primitive as float, in Draco's point order
// (which the primitive's target accessors follow).
function decodeDraco(doc, ext) {
  const src = viewBytes(doc, ext.bufferView);
  const decoder = new draco.Decoder(), mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(new Int8Array(src.buffer, src.byteOffset, src.byteLength), src.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error(`${doc.file}: Draco decoding failed: ${status.error_msg()}`);
    const out = {};
    for (const [name, id] of Object.entries(ext.attributes)) {
      const attr = decoder.GetAttributeByUniqueId(mesh, id);
      const n = mesh.num_points() * attr.num_components();
      const ptr = draco._malloc(n * 4);
      decoder.GetAttributeDataArrayForAllPoints(mesh, attr, draco.DT_FLOAT32, n * 4, ptr);
      out[name] = Float64Array.from(new Float32Array(draco.HEAPF32.buffer, ptr, n));
      draco._free(ptr);
    }
    const ni = mesh.num_faces() * 3, ptr = draco._malloc(ni * 4);
    decoder.GetTrianglesUInt32Array(mesh, ni * 4, ptr);
    out.indices = Array.from(new Uint32Array(draco.HEAPU32.buffer, ptr, ni));
    draco._free(ptr);
    return out;
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}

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

// Column-major 3x3 inverse transpose of the upper-left of a column-major 4x4.
function normalMatrix(m) {
  const a = [m[0], m[1], m[2]], b = [m[4], m[5], m[6]], c = [m[8], m[9], m[10]];
  const cross = (u, v) => [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
  const bc = cross(b, c), ca = cross(c, a), ab = cross(a, b);
  const det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  // Rows of the inverse are bc, ca, ab / det, so its transpose has them as columns.
  return [...bc, ...ca, ...ab].map((x) => x / det);
}

// The one mesh node's primitive: base, targets, animation.
function openMeshCache(doc) {
  const g = doc.gltf;
  const found = [];
  const walk = (i, parent) => {
    const m = mat4Mul(parent, nodeMatrix(g.nodes[i]));
    if (g.nodes[i].mesh !== undefined) found.push({ node: i, matrix: m });
    for (const c of g.nodes[i].children || []) walk(c, m);
  };
  for (const r of g.scenes[g.scene || 0].nodes) walk(r, [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
  if (found.length !== 1) throw new Error(`${doc.file}: expected one mesh node, found ${found.length}`);
  const { node, matrix } = found[0];
  const mesh = g.meshes[g.nodes[node].mesh];
  if (mesh.primitives.length !== 1) throw new Error(`${doc.file}: expected one primitive, found ${mesh.primitives.length}`);
  const prim = mesh.primitives[0];
  const dracoExt = prim.extensions && prim.extensions.KHR_draco_mesh_compression;
  const dracoBase = dracoExt ? decodeDraco(doc, dracoExt) : {};
  const attr = (name) => dracoBase[name] || (prim.attributes[name] !== undefined ? readAccessor(doc, prim.attributes[name]) : null);
  const position = attr('POSITION'), normal = attr('NORMAL');
  const targets = (prim.targets || []).map((t) => ({
    position: t.POSITION !== undefined ? readAccessor(doc, t.POSITION) : null,
    normal: t.NORMAL !== undefined ? readAccessor(doc, t.NORMAL) : null,
  }));
  let input = null, output = null, interpolation = 'LINEAR';
  for (const an of g.animations || [])
    for (const ch of an.channels)
      if (ch.target.node === node && ch.target.path === 'weights') {
        const s = an.samplers[ch.sampler];
        input = readAccessor(doc, s.input);
        output = readAccessor(doc, s.output);
        interpolation = s.interpolation || 'LINEAR';
      }
  const T = targets.length;
  const weightsAt = (t) => {
    const w = new Float64Array(T);
    if (!input) { (mesh.weights || []).forEach((x, i) => (w[i] = x)); return w; }
    const cubic = interpolation === 'CUBICSPLINE', stride = cubic ? 3 * T : T, off = cubic ? T : 0;
    let k = 0;
    while (k + 1 < input.length && input[k + 1] <= t + 1e-6) ++k;
    if (k + 1 >= input.length || interpolation === 'STEP' || Math.abs(input[k] - t) < 1e-6 || t < input[0]) {
      for (let i = 0; i < T; ++i) w[i] = output[k * stride + off + i];
    } else {
      const u = (t - input[k]) / (input[k + 1] - input[k]);
      for (let i = 0; i < T; ++i) w[i] = (1 - u) * output[k * stride + off + i] + u * output[(k + 1) * stride + off + i];
    }
    return w;
  };
  const indices = dracoBase.indices || (prim.indices !== undefined ? Array.from(readAccessor(doc, prim.indices)) : null);
  return { V: position.length / 3, position, normal, indices, targets, times: input ? Array.from(input) : [0], weightsAt, matrix };
}

// World-space morphed positions and unit normals (null without a NORMAL attribute) at time t.
// With `recompute`, the normals are those a runtime recomputes from the morphed positions instead:
// the sum of the unnormalised face normals around each vertex (area-weighted, as three.js'
// computeVertexNormals).
function evaluate(mc, t, recompute) {
  const w = mc.weightsAt(t);
  const p = Float64Array.from(mc.position);
  let n = mc.normal && !recompute ? Float64Array.from(mc.normal) : null;
  mc.targets.forEach((tg, i) => {
    if (w[i] === 0) return;
    if (tg.position) for (let j = 0; j < p.length; ++j) p[j] += w[i] * tg.position[j];
    if (n && tg.normal) for (let j = 0; j < n.length; ++j) n[j] += w[i] * tg.normal[j];
  });
  if (recompute) {
    if (!mc.indices) throw new Error('--recompute-normals needs triangles');
    n = new Float64Array(p.length);
    const ix = mc.indices;
    for (let k = 0; k + 2 < ix.length; k += 3) {
      const [a, b, c] = [ix[k], ix[k + 1], ix[k + 2]];
      const u = [0, 1, 2].map((r) => p[b * 3 + r] - p[a * 3 + r]), v = [0, 1, 2].map((r) => p[c * 3 + r] - p[a * 3 + r]);
      const f = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
      for (const x of [a, b, c]) for (let r = 0; r < 3; ++r) n[x * 3 + r] += f[r];
    }
  }
  const m = mc.matrix, nm = normalMatrix(m);
  const wp = new Float64Array(p.length), wn = n ? new Float64Array(n.length) : null;
  for (let v = 0; v < mc.V; ++v) {
    const x = p[v * 3], y = p[v * 3 + 1], z = p[v * 3 + 2];
    for (let r = 0; r < 3; ++r) wp[v * 3 + r] = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r];
    if (!n) continue;
    const a = n[v * 3], b = n[v * 3 + 1], c = n[v * 3 + 2];
    let len = 0;
    for (let r = 0; r < 3; ++r) len += (wn[v * 3 + r] = nm[r] * a + nm[3 + r] * b + nm[6 + r] * c) ** 2;
    len = Math.sqrt(len);
    for (let r = 0; r < 3; ++r) wn[v * 3 + r] = len > 0 ? wn[v * 3 + r] / len : 0;
  }
  return { p: wp, n: wn };
}

function sq(a, i, b, j) {
  const x = a[i * 3] - b[j * 3], y = a[i * 3 + 1] - b[j * 3 + 1], z = a[i * 3 + 2] - b[j * 3 + 2];
  return x * x + y * y + z * z;
}

// Angle in degrees between unit vectors a[i] and b[j]; NaN when either is zero.
function angle(a, i, b, j) {
  const ax = a[i * 3], ay = a[i * 3 + 1], az = a[i * 3 + 2], bx = b[j * 3], by = b[j * 3 + 1], bz = b[j * 3 + 2];
  if ((ax === 0 && ay === 0 && az === 0) || (bx === 0 && by === 0 && bz === 0)) return NaN;
  const cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return (Math.atan2(Math.hypot(cx, cy, cz), ax * bx + ay * by + az * bz) * 180) / Math.PI;
}

// Reference vertex i -> decoded vertex match[i] (see the header).
function correspond(ref, dec, diag) {
  const V = ref[0].p.length / 3, Vd = dec[0].p.length / 3;
  if (V === Vd) {
    let worst = 0;
    for (let i = 0; i < V; ++i) worst = Math.max(worst, sq(ref[0].p, i, dec[0].p, i));
    if (Math.sqrt(worst) <= 1e-3 * diag) {
      const match = Int32Array.from({ length: V }, (_, i) => i);
      return { match, normalMatch: match, method: 'identity' };
    }
  }
  const q = dec[0].p;
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < q.length; ++i) lo[i % 3] = Math.min(lo[i % 3], q[i]), hi[i % 3] = Math.max(hi[i % 3], q[i]);
  const cell = Math.max(Math.cbrt(((hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])) / Math.max(1, Vd)), diag / 4096, 1e-12);
  const key = (x, y, z) => `${x},${y},${z}`;
  const cellOf = (p, i) => [0, 1, 2].map((k) => Math.floor((p[i * 3 + k] - lo[k]) / cell));
  const grid = new Map();
  for (let j = 0; j < Vd; ++j) {
    const k = key(...cellOf(q, j));
    if (!grid.has(k)) grid.set(k, []);
    grid.get(k).push(j);
  }
  // Decoded vertices within `slack` of the nearest one to reference vertex i (frame 0).
  const near = (i, slack) => {
    const c = cellOf(ref[0].p, i);
    const found = [];
    let best = Infinity;
    for (let ring = 0; ; ++ring) {
      for (let dx = -ring; dx <= ring; ++dx) for (let dy = -ring; dy <= ring; ++dy) for (let dz = -ring; dz <= ring; ++dz) {
        if (Math.max(Math.abs(dx), Math.abs(dy), Math.abs(dz)) !== ring) continue;
        for (const j of grid.get(key(c[0] + dx, c[1] + dy, c[2] + dz)) || []) {
          const d = Math.sqrt(sq(ref[0].p, i, q, j));
          found.push([j, d]);
          best = Math.min(best, d);
        }
      }
      if ((found.length && ring * cell >= best + slack) || ring > 64) break;
    }
    if (!found.length) for (let j = 0; j < Vd; ++j) found.push([j, Math.sqrt(sq(ref[0].p, i, q, j))]), (best = Math.min(best, found[j][1]));
    return found.filter((e) => e[1] <= best + slack).map((e) => e[0]);
  };
  const nearest = Float64Array.from({ length: V }, (_, i) => {
    const j = near(i, 0)[0];
    return Math.sqrt(sq(ref[0].p, i, q, j));
  }).sort();
  const slack = 2 * nearest[Math.floor(V / 2)] + diag * 1e-9;
  const match = new Int32Array(V), normalMatch = new Int32Array(V);
  let ambiguous = 0;
  for (let i = 0; i < V; ++i) {
    const cand = near(i, slack);
    if (cand.length > 1) ++ambiguous;
    const scored = cand.map((j) => {
      let e = 0, a = 0;
      for (let f = 0; f < ref.length; ++f) {
        e += sq(ref[f].p, i, dec[f].p, j);
        if (ref[f].n && dec[f].n) a += angle(ref[f].n, i, dec[f].n, j) || 0;
      }
      return { j, e, a };
    });
    let best = scored[0];
    for (const c of scored) if (c.e < best.e) best = c;
    match[i] = best.j;
    let bestN = best;
    for (const c of scored) if (c.e <= 4 * best.e + diag * diag * 1e-18 && c.a < bestN.a) bestN = c;
    normalMatch[i] = bestN.j;
  }
  return { match, normalMatch, method: 'nearest', ambiguous };
}

async function main() {
  const args = process.argv.slice(2);
  const recompute = args.includes('--recompute-normals');
  const [refFile, decFile] = args.filter((a) => a !== '--recompute-normals');
  if (!refFile || !decFile) throw new Error('usage: node tools/normals/measure.mjs REFERENCE.glb DECODED.glb [--recompute-normals]');
  await MeshoptDecoder.ready;
  draco = await draco3d.createDecoderModule({});
  const refMc = openMeshCache(loadGlb(refFile)), decMc = openMeshCache(loadGlb(decFile));
  const times = refMc.times;
  const ref = times.map((t) => evaluate(refMc, t)), dec = times.map((t) => evaluate(decMc, t, recompute));
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const f of ref) for (let i = 0; i < f.p.length; ++i) lo[i % 3] = Math.min(lo[i % 3], f.p[i]), hi[i % 3] = Math.max(hi[i % 3], f.p[i]);
  const diag = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const { match, normalMatch, method, ambiguous } = correspond(ref, dec, diag);
  const V = refMc.V, F = times.length;
  let e2 = 0, emax = 0;
  const angles = [];
  let zeroNormals = 0;
  for (let f = 0; f < F; ++f)
    for (let i = 0; i < V; ++i) {
      const e = sq(ref[f].p, i, dec[f].p, match[i]);
      e2 += e;
      emax = Math.max(emax, e);
      if (ref[f].n && dec[f].n) {
        const a = angle(ref[f].n, i, dec[f].n, normalMatch[i]);
        if (Number.isNaN(a)) ++zeroNormals;
        else angles.push(a);
      }
    }
  const rms = Math.sqrt(e2 / (F * V));
  const out = {
    reference: refFile, decoded: decFile, frames: F, vertices: V, decoded_vertices: decMc.V,
    ...(recompute ? { decoded_normals: 'recomputed from the decoded positions (area-weighted)' } : {}),
    correspondence: method, ...(ambiguous !== undefined ? { ambiguous_in_frame0: ambiguous } : {}),
    bounding_box_diagonal: diag, rms, psnr: 20 * Math.log10(diag / rms), max_error: Math.sqrt(emax),
    reference_vertices_sharing_a_decoded_vertex: V - new Set(match).size,
    decoded_normal_targets: decMc.targets.filter((t) => t.normal).length,
  };
  if (angles.length) {
    const sorted = Float64Array.from(angles).sort();
    out.normal_mean_deg = sorted.reduce((s, x) => s + x, 0) / sorted.length;
    out.normal_p50_deg = sorted[Math.floor(0.5 * sorted.length)];
    out.normal_p99_deg = sorted[Math.min(sorted.length - 1, Math.floor(0.99 * sorted.length))];
    out.normal_max_deg = sorted[sorted.length - 1];
    out.zero_normals = zeroNormals;
  }
  process.stdout.write(JSON.stringify(out) + '\n');
}

main().catch((e) => { process.stderr.write(`measure.mjs: ${e.message}\n`); process.exit(1); });
