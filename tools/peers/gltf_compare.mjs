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
import draco3d from 'draco3d';
import { MeshoptDecoder, Grid, decodeDraco, loadGlb, mat4Mul, nodeMatrix, readAccessor } from './gltf_io.mjs';

let draco = null;

function fail(msg) {
  throw new Error(msg);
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
      const local = dracoExt ? decodeDraco(draco, doc, dracoExt).position : readAccessor(doc, prim.attributes.POSITION);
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
