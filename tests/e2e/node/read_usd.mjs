// Reads .usda / .usdz files with three.js's USDLoader (written apart from quadparam) and prints one
// JSON line per file: {file, meshes: [{name, positions, indices, triangles, attributes, material,
// textures}]} (positions 0 for a mesh without points). Node has no DOM, so image decoding is stubbed: textures are counted, not decoded.
// Usage: node read_usd.mjs NODE_DIR FILE...   (NODE_DIR holds node_modules/three)
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';

class StubImage {
  constructor() { this.listeners = {}; this.width = 1; this.height = 1; }
  addEventListener(type, f) { this.listeners[type] = f; }
  removeEventListener() {}
  set src(v) { this._src = v; setTimeout(() => this.listeners.load && this.listeners.load({}), 0); }
  get src() { return this._src; }
}
globalThis.document = { createElementNS: () => new StubImage(), createElement: () => new StubImage() };
globalThis.self = globalThis;

const [nodeDir, ...files] = process.argv.slice(2);
const loaderUrl = pathToFileURL(path.join(path.resolve(nodeDir),
  'node_modules/three/examples/jsm/loaders/USDLoader.js'));
const { USDLoader } = await import(loaderUrl.href);

for (const file of files) {
  const buf = fs.readFileSync(file);
  const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  const group = new USDLoader().parse(ab, path.dirname(path.resolve(file)) + '/');
  const meshes = [];
  group.traverse(o => {
    if (!o.isMesh) return;
    const g = o.geometry;
    const positions = g.attributes.position ? g.attributes.position.count : 0;
    const indices = g.index ? g.index.count : 0;
    const material = Array.isArray(o.material) ? o.material[0] : o.material;
    meshes.push({ name: o.name, positions, indices, triangles: (indices || positions) / 3,
      attributes: Object.keys(g.attributes).sort(), material: material ? material.type : null,
      textures: material ? ['map', 'normalMap'].filter(k => material[k]) : [] });
  });
  console.log(JSON.stringify({ file, meshes }));
}
process.exit(0);
