#!/usr/bin/env node
// Runs the Khronos glTF-Validator on each file given; prints one line per file and exits 1 when
// any file has an error (warnings and infos are printed with --verbose only).
// usage: node validate.js [--verbose] [--json] [--baseline INPUT] FILE.glb|FILE.gltf ...
// --baseline INPUT: errors that INPUT itself already has (same code, pointer and message) are
// reported but not counted: a converter must add no error, it cannot fix its input's.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  return validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 1000,
    // EXT_hdmc_morph_compression is not known to the validator: reported as an info, not an error.
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
}

async function main() {
  const args = process.argv.slice(2);
  const verbose = args.includes('--verbose');
  const asJson = args.includes('--json');
  let baseline = null;
  const b = args.indexOf('--baseline');
  if (b >= 0) {
    baseline = args[b + 1];
    args.splice(b, 2);
  }
  const files = args.filter((a) => !a.startsWith('--'));
  const known = new Set();
  if (baseline) {
    const r = await validate(baseline);
    for (const m of r.issues.messages) if (m.severity === 0) known.add(`${m.code} ${m.pointer} ${m.message}`);
  }
  if (!files.length) {
    console.error('usage: node validate.js [--verbose] [--json] FILE...');
    process.exit(2);
  }
  let failed = 0;
  const reports = [];
  for (const file of files) {
    let report;
    try {
      report = await validate(file);
    } catch (e) {
      console.error(`${file}: cannot validate: ${e}`);
      failed++;
      continue;
    }
    const i = report.issues;
    const inherited = i.messages.filter((m) => m.severity === 0 && known.has(`${m.code} ${m.pointer} ${m.message}`)).length;
    const errors = i.numErrors - inherited;
    reports.push({ file, errors, inherited_errors: inherited, warnings: i.numWarnings, infos: i.numInfos,
                   messages: i.messages });
    if (!asJson)
      console.log(`${file}: ${errors} errors${inherited ? ` (+${inherited} already in ${baseline})` : ''}, ${i.numWarnings} warnings, ${i.numInfos} infos`);
    for (const m of i.messages)
      if ((m.severity === 0 && !known.has(`${m.code} ${m.pointer} ${m.message}`)) || verbose)
        if (!asJson) console.log(`  [${['error', 'warning', 'info', 'hint'][m.severity]}] ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (errors > 0) failed++;
  }
  if (asJson) console.log(JSON.stringify(reports, null, 2));
  process.exit(failed ? 1 : 0);
}

main();
