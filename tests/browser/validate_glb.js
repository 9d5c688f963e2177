// validate_glb.js NODE_MODULES FILE_OR_DIR...: runs the Khronos glTF validator (npm
// gltf-validator) on every .glb given or found under the directories; prints each
// file's counts and every error, exits 1 if any file has an error (or none was found).
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require(path.join(process.argv[2], 'gltf-validator'));

function collect(p, out) {
  if (fs.statSync(p).isDirectory()) {
    for (const e of fs.readdirSync(p).sort()) collect(path.join(p, e), out);
  } else if (p.endsWith('.glb')) {
    out.push(p);
  }
  return out;
}

(async () => {
  const files = [];
  for (const a of process.argv.slice(3)) collect(a, files);
  if (files.length === 0) {
    console.error('validate_glb: no .glb file found');
    process.exit(1);
  }
  let bad = 0;
  for (const f of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), {
      uri: f,
      maxIssues: 100,
    });
    const i = report.issues;
    console.log(`${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
    for (const m of i.messages)
      if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors > 0) ++bad;
  }
  console.log(`validate_glb: ${files.length} files, ${bad} with errors`);
  process.exit(bad ? 1 : 0);
})().catch((e) => {
  console.error('validate_glb:', e);
  process.exit(1);
});
