#!/usr/bin/env node
// Measures a peer codec's output, decoded by that peer's own decoder, against the original OBJ
// frames, with vertex correspondence.
//
// usage:
//   node measure.mjs ORIGINAL_DIR --glb PACKED.glb [--fps 30]   gltfpack output (meshopt + KHR_mesh_quantization)
//   node measure.mjs ORIGINAL_DIR --frames DECODED_DIR            one decoded PLY/OBJ per frame (draco_decoder)
//   node measure.mjs ORIGINAL_DIR --hdmc-frames DECODED_DIR       same, for cross-checking against `hdmc eval`
//   node measure.mjs ORIGINAL_DIR --glb PLAIN.glb                 also an hdmc .glb after `hdmc decode` (plain
//                                                                 float targets; a KHR_draco_mesh_compression base
//                                                                 is decoded by Draco's own decoder, npm `draco3d`)
// prints one JSON object: rms, psnr, bounding_box_diagonal, max_error, and the correspondence report.
//
// The glb is decoded by meshoptimizer's own MeshoptDecoder (npm package `meshoptimizer`, the
// decoder three.js and Babylon use), then de-quantized as a glTF viewer would: accessor
// component types with `normalized`, morph targets added with the animation's weights, and the
// node's world transform applied (KHR_mesh_quantization moves the de-quantization scale and
// offset into the node transform).
//
// Correspondence (both peers may reorder, merge, split or drop vertices): for every ORIGINAL
// vertex i, the decoded vertices nearest to it in frame 0 are candidates (the nearest one plus
// all within its distance + 2 x the median nearest distance, at most 16); the candidate with the
// smallest squared error summed over all frames is taken. The error is then summed over every
// original vertex and frame, so a vertex a peer dropped costs the distance to the nearest one it
// kept. Reported: how many vertices had more than one candidate, how many of those resolved to a
// vertex other than the frame-0 nearest, and the largest per-vertex RMS over frames relative to
// the overall RMS ("outliers" > 8 x overall RMS), which flags a wrong match.
// Per-frame decoders (Draco) give each frame its own vertex order; it depends on the
// connectivity only, except that Draco merges vertices that coincide in that frame. So the frames
// are grouped by decoded vertex count and faces, and each group gets its own correspondence as
// above (a group of one frame is plain per-frame nearest matching); "vertex_order_groups" says
// how many there were.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import draco3d from 'draco3d';
import { MeshoptDecoder, Grid, decodeDraco, loadGlb, mat4Mul, nodeMatrix, readAccessor } from './gltf_io.mjs';

let draco = null; // Google's Draco decoder module (npm `draco3d`, what three.js' DRACOLoader runs)

function naturalLess(a, b) {
  return a.localeCompare(b, undefined, { numeric: true }) < 0;
}

function listFrames(dir, exts) {
  return fs.readdirSync(dir).filter((f) => exts.includes(path.extname(f).toLowerCase()))
    .sort((a, b) => (naturalLess(a, b) ? -1 : naturalLess(b, a) ? 1 : 0))
    .map((f) => path.join(dir, f));
}

function parseObj(file) {
  const text = fs.readFileSync(file, 'latin1');
  const v = [], faces = [];
  let pos = 0;
  while (pos < text.length) {
    let end = text.indexOf('\n', pos);
    if (end < 0) end = text.length;
    if (text.charCodeAt(pos) === 118 && text.charCodeAt(pos + 1) === 32) { // "v "
      const p = text.slice(pos + 2, end).trim().split(/\s+/);
      v.push(+p[0], +p[1], +p[2]);
    } else if (text.charCodeAt(pos) === 102 && text.charCodeAt(pos + 1) === 32) { // "f "
      const p = text.slice(pos + 2, end).trim().split(/\s+/).map((s) => parseInt(s, 10));
      for (let k = 1; k + 1 < p.length; ++k) faces.push(p[0] - 1, p[k] - 1, p[k + 1] - 1);
    }
    pos = end + 1;
  }
  return { positions: Float64Array.from(v), faces };
}

// Binary little-endian or ASCII PLY with float/double x y z and a face list (draco_decoder's output).
function parsePly(file) {
  const buf = fs.readFileSync(file);
  const headerEnd = buf.indexOf('end_header');
  if (headerEnd < 0) throw new Error(`${file}: not a PLY file`);
  let dataStart = buf.indexOf('\n', headerEnd) + 1;
  const header = buf.slice(0, headerEnd).toString('latin1').split(/\r?\n/);
  const elements = [];
  let format = 'ascii';
  for (const line of header) {
    const p = line.trim().split(/\s+/);
    if (p[0] === 'format') format = p[1];
    else if (p[0] === 'element') elements.push({ name: p[1], count: +p[2], props: [] });
    else if (p[0] === 'property') {
      const e = elements[elements.length - 1];
      if (p[1] === 'list') e.props.push({ list: true, countType: p[2], type: p[3], name: p[4] });
      else e.props.push({ list: false, type: p[1], name: p[2] });
    }
  }
  const sizes = { char: 1, uchar: 1, int8: 1, uint8: 1, short: 2, ushort: 2, int16: 2, uint16: 2,
    int: 4, uint: 4, int32: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8 };
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let off = dataStart;
  const read = (t) => {
    let x;
    switch (t) {
      case 'char': case 'int8': x = dv.getInt8(off); break;
      case 'uchar': case 'uint8': x = dv.getUint8(off); break;
      case 'short': case 'int16': x = dv.getInt16(off, true); break;
      case 'ushort': case 'uint16': x = dv.getUint16(off, true); break;
      case 'int': case 'int32': x = dv.getInt32(off, true); break;
      case 'uint': case 'uint32': x = dv.getUint32(off, true); break;
      case 'float': case 'float32': x = dv.getFloat32(off, true); break;
      case 'double': case 'float64': x = dv.getFloat64(off, true); break;
      default: throw new Error(`${file}: PLY type ${t}`);
    }
    off += sizes[t];
    return x;
  };
  let tokens = null, ti = 0;
  if (format === 'ascii') tokens = buf.slice(dataStart).toString('latin1').trim().split(/\s+/).map(Number);
  else if (format !== 'binary_little_endian') throw new Error(`${file}: PLY format ${format}`);
  const next = (t) => (tokens ? tokens[ti++] : read(t));
  let positions = null;
  const faces = [];
  for (const e of elements) {
    if (e.name === 'vertex') positions = new Float64Array(e.count * 3);
    const ix = e.props.findIndex((p) => p.name === 'x');
    for (let i = 0; i < e.count; ++i) {
      for (let k = 0; k < e.props.length; ++k) {
        const p = e.props[k];
        if (p.list) {
          const n = next(p.countType), idx = [];
          for (let j = 0; j < n; ++j) idx.push(next(p.type));
          if (e.name === 'face') for (let j = 1; j + 1 < n; ++j) faces.push(idx[0], idx[j], idx[j + 1]);
        } else {
          const x = next(p.type);
          if (e.name === 'vertex' && k >= ix && k < ix + 3) positions[i * 3 + k - ix] = x;
        }
      }
    }
  }
  return { positions, faces };
}

function parseMeshFile(file) {
  return path.extname(file).toLowerCase() === '.ply' ? parsePly(file) : parseObj(file);
}

// ---------------------------------------------------------------------------------------------
// glb: container, meshopt decompression, accessors, transforms, animation.

// Returns { frames: [Float64Array], faces, report } of the one mesh node, sampled at k / fps.
function decodeGlb(file, frameCount, fps) {
  const doc = loadGlb(file);
  const g = doc.gltf;
  const meshNodes = [];
  const walk = (i, parent) => {
    const n = g.nodes[i];
    const m = mat4Mul(parent, nodeMatrix(n));
    if (n.mesh !== undefined) meshNodes.push({ node: i, matrix: m });
    for (const c of n.children || []) walk(c, m);
  };
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  for (const r of g.scenes[g.scene || 0].nodes) walk(r, identity);
  if (meshNodes.length !== 1) throw new Error(`${file}: expected one mesh node, found ${meshNodes.length}`);
  const { node, matrix } = meshNodes[0];
  const mesh = g.meshes[g.nodes[node].mesh];
  if (mesh.primitives.length !== 1) throw new Error(`${file}: expected one primitive, found ${mesh.primitives.length}`);
  const prim = mesh.primitives[0];
  const dracoExt = prim.extensions && prim.extensions.KHR_draco_mesh_compression;
  const dracoBase = dracoExt ? decodeDraco(draco, doc, dracoExt) : null;
  const base = dracoBase ? dracoBase.position : readAccessor(doc, prim.attributes.POSITION);
  const V = base.length / 3;
  const targets = (prim.targets || []).map((t) => readAccessor(doc, t.POSITION));
  const T = targets.length;
  if (targets.some((t) => t.length !== base.length)) throw new Error(`${file}: a target's vertex count differs from the base's`);
  const faces = dracoBase ? dracoBase.faces : prim.indices !== undefined ? Array.from(readAccessor(doc, prim.indices)) : [];
  // The weights animation of that node, sampled at the original frame times.
  let input = null, output = null, interpolation = 'LINEAR';
  for (const an of g.animations || [])
    for (const ch of an.channels)
      if (ch.target.node === node && ch.target.path === 'weights') {
        const s = an.samplers[ch.sampler];
        input = readAccessor(doc, s.input);
        output = readAccessor(doc, s.output);
        interpolation = s.interpolation || 'LINEAR';
      }
  const weightsAt = (t) => {
    const w = new Float64Array(T);
    if (!input) { (mesh.weights || []).forEach((x, i) => (w[i] = x)); return w; }
    const stride = interpolation === 'CUBICSPLINE' ? 3 * T : T, off = interpolation === 'CUBICSPLINE' ? T : 0;
    let k = 0;
    while (k + 1 < input.length && input[k + 1] <= t + 1e-6) ++k;
    if (k + 1 >= input.length || interpolation === 'STEP' || Math.abs(input[k] - t) < 1e-6) {
      for (let i = 0; i < T; ++i) w[i] = output[k * stride + off + i];
    } else {
      const u = (t - input[k]) / (input[k + 1] - input[k]);
      for (let i = 0; i < T; ++i) w[i] = (1 - u) * output[k * stride + off + i] + u * output[(k + 1) * stride + off + i];
    }
    return w;
  };
  const frames = [];
  for (let f = 0; f < frameCount; ++f) {
    const w = weightsAt(f / fps);
    const local = Float64Array.from(base);
    for (let i = 0; i < T; ++i) {
      if (w[i] === 0) continue;
      const d = targets[i];
      for (let j = 0; j < local.length; ++j) local[j] += w[i] * d[j];
    }
    const world = new Float64Array(V * 3);
    for (let v = 0; v < V; ++v) {
      const x = local[v * 3], y = local[v * 3 + 1], z = local[v * 3 + 2];
      for (let r = 0; r < 3; ++r) world[v * 3 + r] = matrix[r] * x + matrix[4 + r] * y + matrix[8 + r] * z + matrix[12 + r];
    }
    frames.push(world);
  }
  const positionAccessor = g.accessors[prim.attributes.POSITION];
  return {
    frames, faces,
    report: {
      decoder: 'meshoptimizer MeshoptDecoder' + (dracoBase ? ' + draco3d Decoder (base)' : ''),
      extensions: g.extensionsUsed || [],
      decoded_vertices: V,
      morph_targets: T,
      animation_keys: input ? input.length : 0,
      position_component_type: positionAccessor.componentType,
      position_normalized: !!positionAccessor.normalized,
    },
  };
}

// ---------------------------------------------------------------------------------------------
// Correspondence and error.

function bbox(frames) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const f of frames) for (let i = 0; i < f.length; ++i) { lo[i % 3] = Math.min(lo[i % 3], f[i]); hi[i % 3] = Math.max(hi[i % 3], f[i]); }
  return { lo, hi, diag: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
}

function sq(a, i, b, j) {
  const x = a[i * 3] - b[j * 3], y = a[i * 3 + 1] - b[j * 3 + 1], z = a[i * 3 + 2] - b[j * 3 + 2];
  return x * x + y * y + z * z;
}

// One correspondence for all frames: original vertex i -> decoded vertex match[i].
function matchSequence(orig, dec, diag) {
  const V = orig[0].length / 3, Vd = dec[0].length / 3, F = orig.length;
  const grid = new Grid(dec[0]);
  // Median nearest distance in frame 0 sets the candidate slack.
  const nearest = new Float64Array(V);
  for (let i = 0; i < V; ++i) nearest[i] = grid.near(orig[0][i * 3], orig[0][i * 3 + 1], orig[0][i * 3 + 2], 0, 1)[0][1];
  const sorted = Float64Array.from(nearest).sort();
  const slack = 2 * sorted[Math.floor(V / 2)] + diag * 1e-9;
  const match = new Int32Array(V);
  const perVertex = new Float64Array(V);
  let ambiguous = 0, changed = 0;
  for (let i = 0; i < V; ++i) {
    const cand = grid.near(orig[0][i * 3], orig[0][i * 3 + 1], orig[0][i * 3 + 2], slack, 16);
    let best = -1, bestErr = Infinity;
    for (const [j] of cand) {
      let e = 0;
      for (let f = 0; f < F && e < bestErr; ++f) e += sq(orig[f], i, dec[f], j);
      if (e < bestErr) bestErr = e, best = j;
    }
    if (cand.length > 1) ++ambiguous;
    if (best !== cand[0][0]) ++changed;
    match[i] = best;
    perVertex[i] = bestErr;
  }
  return { match, perVertex, ambiguous, changed, slack };
}

// groups: lists of frame indices that share one decoded vertex order (one for a glb; for
// per-frame decoders, the frames whose decoded vertex count and faces are identical).
function measure(orig, dec, groups) {
  const F = orig.length, V = orig[0].length / 3;
  const { diag } = bbox(orig);
  let total = 0, maxErr = 0, ambiguous = 0, changed = 0, shared = 0;
  const perVertex = new Float64Array(V);
  for (const g of groups) {
    const o = g.map((f) => orig[f]), d = g.map((f) => dec[f]);
    const m = matchSequence(o, d, diag);
    for (let k = 0; k < g.length; ++k)
      for (let i = 0; i < V; ++i) maxErr = Math.max(maxErr, sq(o[k], i, d[k], m.match[i]));
    for (let i = 0; i < V; ++i) total += m.perVertex[i], perVertex[i] += m.perVertex[i];
    ambiguous = Math.max(ambiguous, m.ambiguous);
    changed = Math.max(changed, m.changed);
    shared = Math.max(shared, V - new Set(m.match).size);
  }
  const rms = Math.sqrt(total / (F * V));
  let worst = 0, outliers = 0;
  for (let i = 0; i < V; ++i) {
    const r = Math.sqrt(perVertex[i] / F);
    worst = Math.max(worst, r);
    if (r > 8 * rms) ++outliers;
  }
  return {
    rms, psnr: 20 * Math.log10(diag / rms), bounding_box_diagonal: diag, max_error: Math.sqrt(maxErr),
    frames: F, vertices: V, decoded_vertices: [...new Set(dec.map((x) => x.length / 3))].sort((a, b) => a - b),
    vertex_order_groups: groups.length,
    ambiguous_in_frame0: ambiguous, resolved_away_from_frame0_nearest: changed,
    original_vertices_sharing_a_decoded_vertex: shared,
    worst_vertex_rms_over_rms: worst / rms, outlier_vertices: outliers,
  };
}

// ---------------------------------------------------------------------------------------------

async function main() {
  const argv = process.argv.slice(2);
  const origDir = argv[0];
  const opt = (name) => { const i = argv.indexOf(name); return i >= 0 ? argv[i + 1] : undefined; };
  const fps = +(opt('--fps') || 30);
  const orig = listFrames(origDir, ['.obj']).map((f) => parseObj(f).positions);
  if (!orig.length) throw new Error(`${origDir}: no OBJ frames`);
  let dec, report = {}, groups;
  if (opt('--glb')) {
    await MeshoptDecoder.ready;
    // Only files with a Draco base need it. The wasm is handed over as bytes: the module's own
    // loader went through a failing fetch/readAsync path under load (seen once in ~150 runs).
    if (/KHR_draco_mesh_compression/.test(JSON.stringify(loadGlb(opt('--glb')).gltf.extensionsUsed || []))) {
      const wasm = fs.readFileSync(createRequire(import.meta.url).resolve('draco3d/draco_decoder.wasm'));
      draco = await draco3d.createDecoderModule({ wasmBinary: wasm });
    }
    const r = decodeGlb(opt('--glb'), orig.length, fps);
    dec = r.frames; report = r.report;
    groups = [dec.map((_, f) => f)];
    if (r.report.animation_keys !== orig.length) report.warning = `animation has ${r.report.animation_keys} keys for ${orig.length} frames (sampled at k/fps)`;
  } else {
    const dir = opt('--frames') || opt('--hdmc-frames');
    const files = listFrames(dir, ['.ply', '.obj']);
    if (files.length !== orig.length) throw new Error(`${dir}: ${files.length} decoded frames for ${orig.length} original frames`);
    const meshes = files.map(parseMeshFile);
    dec = meshes.map((m) => m.positions);
    const bySignature = new Map();
    meshes.forEach((m, f) => {
      const key = `${m.positions.length}:${m.faces.join(',')}`;
      if (!bySignature.has(key)) bySignature.set(key, []);
      bySignature.get(key).push(f);
    });
    groups = [...bySignature.values()];
    report = { decoder: 'per-frame files' };
  }
  const result = measure(orig, dec, groups);
  // Our own outputs keep the original vertex order; the RMS in that order bounds how much the
  // matcher's freedom lowered the figure (it can only lower it).
  if (dec.every((d, f) => d.length === orig[f].length)) {
    let e = 0;
    for (let f = 0; f < orig.length; ++f) for (let i = 0; i < orig[f].length / 3; ++i) e += sq(orig[f], i, dec[f], i);
    result.identity_order_rms = Math.sqrt(e / (orig.length * (orig[0].length / 3)));
  }
  process.stdout.write(JSON.stringify({ ...result, ...report }) + '\n');
}

main().catch((e) => { process.stderr.write(`measure.mjs: ${e.stack || e}\n`); process.exit(1); });
