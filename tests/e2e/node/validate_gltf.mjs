// Validates .glb / .gltf files with the Khronos glTF-Validator (npm gltf-validator).
// Usage: node validate_gltf.mjs NODE_DIR FILE...   (NODE_DIR holds node_modules/gltf-validator)
// Prints one JSON line per file: {file, errors, warnings, infos, hints, messages: ["severity code pointer message"]}.
// A .gltf's external resources (buffers, images) are read from beside it.
import fs from 'fs';
import path from 'path';
import { createRequire } from 'module';

const [nodeDir, ...files] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(nodeDir), 'package.json'));
const validator = require('gltf-validator');
const severity = ['error', 'warning', 'info', 'hint'];

for (const file of files) {
  const data = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(file);
  const report = await validator.validateBytes(data, {
    uri: path.basename(file),
    maxIssues: 200,
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      try { resolve(new Uint8Array(fs.readFileSync(path.join(dir, decodeURIComponent(uri))))); }
      catch (e) { reject(e.toString()); }
    }),
  });
  const i = report.issues;
  console.log(JSON.stringify({
    file, errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, hints: i.numHints,
    messages: i.messages.map(m => `${severity[m.severity]} ${m.code} ${m.pointer || ''} ${m.message}`),
  }));
}
