#!/usr/bin/env node
// Markdown tables from tools/normals/run.sh's results.jsonl.
//
//   node tools/normals/summarize.mjs WORK_DIR/results.jsonl
//
// "At equal RMS": hdmc's whole .glb size at the position RMS of a gltfpack output, interpolated
// linearly in (log RMS, log bytes) between the two hdmc points (default normal step, varied
// position step) that bracket it; "n/a" when no two points bracket it. The normal errors quoted
// there are those of the bracketing point with the larger angle error (they depend on the normal
// step, not on the position step). The coarser and finer normal steps were measured at one
// position step only; their equal-RMS size is the interpolated one plus the difference of NORMAL
// stream bytes, which holds because the NORMAL stream's bytes are the same at every position
// step (checked here; "(checked)" in the table, otherwise the row is left out).
import fs from 'node:fs';

const rows = fs.readFileSync(process.argv[2], 'utf8').trim().split('\n').map((l) => JSON.parse(l));
const kb = (b) => (b / 1000).toFixed(1);
const deg = (x) => (x === undefined ? '–' : x.toFixed(3));
const groups = [];
for (const r of rows) {
  let g = groups.find((x) => x.seq === r.seq && x.input === r.input);
  if (!g) groups.push((g = { seq: r.seq, input: r.input, rows: [] }));
  g.rows.push(r);
}

const label = { blender: 'Blender 3.4 export', generator: 'hdmc convert --with-normals --no-compress' };
const summary = [];
for (const g of groups) {
  const input = g.rows.find((r) => r.codec === 'input');
  const gp = g.rows.find((r) => r.codec === 'gltfpack' && r.variant === '-cc');
  console.log(`#### ${g.seq}, ${label[g.input] || g.input}\n`);
  console.log(`Input ${kb(input.bytes)} KB (${kb(input.gzip_bytes)} KB gzipped); glTF-Validator: ${input.validator.replace(/^.*: /, '')}` +
    ` ${g.rows[1] ? `${g.rows[1].frames} frames × ${g.rows[1].vertices} vertices.` : ''}\n`);
  console.log('| output | .glb KB | gzip -9 KB | .glb / gltfpack -cc gzip | position RMS | PSNR dB | POSITION stream KB | NORMAL stream KB | normal mean° | median° | p99° | max° |');
  console.log('|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|');
  for (const r of g.rows) {
    if (r.codec === 'input') continue;
    const ns = r.encoder && r.encoder.primitives[0].attributes.find((a) => a.attribute === 'NORMAL');
    const nstream = ns ? (ns.dropped ? 'dropped' : kb(ns.bytes)) : '–';
    const pstream = r.encoder ? kb(r.encoder.primitives[0].bytes) : '–';
    console.log(`| ${r.codec} ${r.variant} | ${kb(r.bytes)} | ${kb(r.gzip_bytes)} | ${(r.bytes / gp.gzip_bytes).toFixed(3)} | ` +
      `${r.rms.toPrecision(4)} | ${r.psnr.toFixed(2)} | ${pstream} | ${nstream} | ${deg(r.normal_mean_deg)} | ${deg(r.normal_p50_deg)} | ${deg(r.normal_p99_deg)} | ${deg(r.normal_max_deg)} |`);
  }
  console.log('');
  // The position-step curve at the default normal step.
  const curve = g.rows.filter((r) => r.codec === 'hdmc' && (r.variant === 'default' || /^diag\/\d+$/.test(r.variant)))
    .sort((a, b) => a.rms - b.rms);
  for (const peer of g.rows.filter((r) => r.codec === 'gltfpack')) {
    let at = null;
    for (let i = 0; i + 1 < curve.length; ++i) {
      const a = curve[i], b = curve[i + 1];
      if (a.rms <= peer.rms && peer.rms <= b.rms) {
        const u = Math.log(peer.rms / a.rms) / Math.log(b.rms / a.rms);
        const worse = (a.normal_max_deg || 0) >= (b.normal_max_deg || 0) ? a : b;
        at = { bytes: Math.exp((1 - u) * Math.log(a.bytes) + u * Math.log(b.bytes)), from: [a.variant, b.variant], n: worse };
      }
    }
    summary.push({ g, peer, at, label: 'hdmc (default normal step 1/128)' }); // hdmc encode's --normal-step default
    const nbytes = (r) => r.encoder.primitives[0].attributes.find((x) => x.attribute === 'NORMAL').bytes;
    const constant = curve.every((r) => nbytes(r) === nbytes(curve[0]));
    if (!at || !constant) continue;
    for (const r of g.rows.filter((x) => x.codec === 'hdmc' && / normal-step /.test(x.variant))) {
      const ns = +r.variant.split(' normal-step ')[1];
      summary.push({ g, peer, label: `hdmc --normal-step 1/${Math.round(1 / ns)} (checked)`,
        at: { bytes: at.bytes + nbytes(r) - nbytes(curve[0]), from: at.from, n: r } });
    }
  }
}

console.log('#### At equal position RMS\n');
console.log('| sequence | input | gltfpack | its RMS | its gzip KB | hdmc | .glb KB at that RMS (between) | hdmc / gltfpack gzip | normal mean° / median° / max°, gltfpack | hdmc |');
console.log('|---|---|---|---:|---:|---|---:|---:|---:|---:|');
for (const { g, peer, at, label } of summary) {
  console.log(`| ${g.seq} | ${g.input} | ${peer.variant} | ${peer.rms.toPrecision(4)} | ${kb(peer.gzip_bytes)} | ${label} | ` +
    (at ? `${kb(at.bytes)} (${at.from.join(', ')}) | ${(at.bytes / peer.gzip_bytes).toFixed(3)} | ` : 'n/a | n/a | ') +
    `${deg(peer.normal_mean_deg)} / ${deg(peer.normal_p50_deg)} / ${deg(peer.normal_max_deg)} | ` +
    (at ? `${deg(at.n.normal_mean_deg)} / ${deg(at.n.normal_p50_deg)} / ${deg(at.n.normal_max_deg)} |` : '– |'));
}

// The same, one row per sequence, input and gltfpack output: hdmc / gltfpack gzip per normal step.
const steps = ['1/64', 'default normal step 1/128', '1/512'];
console.log('\n#### hdmc .glb / gltfpack .glb gzipped at equal position RMS, by hdmc normal step\n');
console.log(`| sequence | input | gltfpack | gltfpack gzip KB | ${steps.map((s) => s.replace('default normal step ', '') + (s.startsWith('default') ? ' (default)' : '')).join(' | ')} |`);
console.log(`|---|---|---|---:|${steps.map(() => '---:').join('|')}|`);
for (const key of [...new Set(summary.map((s) => `${s.g.seq}|${s.g.input}|${s.peer.variant}`))]) {
  const part = summary.filter((s) => `${s.g.seq}|${s.g.input}|${s.peer.variant}` === key);
  const cell = (st) => {
    const s = part.find((p) => p.label.includes(st));
    return s && s.at ? (s.at.bytes / s.peer.gzip_bytes).toFixed(3) : 'n/a';
  };
  console.log(`| ${part[0].g.seq} | ${part[0].g.input} | ${part[0].peer.variant} | ${kb(part[0].peer.gzip_bytes)} | ${steps.map(cell).join(' | ')} |`);
}
