// Renders glTF assets with three.js's GLTFLoader in headless Chromium (a real browser, WebGL through
// SwiftShader: no GPU needed), served from a local static server on 127.0.0.1.
// Usage: node render_gltf.mjs NODE_DIR CHROMIUM INPUT.obj SHOTS_DIR FILE.glb...
//   NODE_DIR holds node_modules/three and node_modules/playwright-core; CHROMIUM is the browser
//   executable (e.g. /usr/bin/chromium); INPUT.obj is the model the assets were made from; every
//   screenshot is written into SHOTS_DIR as PNG.
// PNG, JPEG, WebP (EXT_texture_webp), KTX2 (KHR_texture_basisu, three's KTX2Loader) textures and
// meshopt-compressed geometry are read.
// Every node of every FILE (each LOD of asset.glb, the one LOD of a lod/LOD{i}.glb) is rendered alone
// with its own materials from one camera framing INPUT. The first FILE's coarsest LOD (its last
// node) is also rendered in grey with its normal map and without it, and compared with INPUT
// rendered in grey with smooth normals from the same camera and light.
// Prints one JSON line: {browser, console_errors: [...], warnings: [...], files: [{file, nodes:
// [{name, triangles, coverage, luma_stddev, colours}]}], normal_map: {node, error_with,
// error_without, pixels}} (errors: mean absolute luminance difference, 0-255, over the pixels all
// three renderings cover).
import fs from 'fs';
import http from 'http';
import path from 'path';
import { createRequire } from 'module';

const [nodeDir, chromiumPath, inputFile, shotsDir, ...files] = process.argv.slice(2);
if (!files.length) {
  console.error('usage: node render_gltf.mjs NODE_DIR CHROMIUM INPUT.obj SHOTS_DIR FILE.glb...');
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(nodeDir), 'package.json'));
const { chromium } = require('playwright-core');
const threeDir = path.join(path.resolve(nodeDir), 'node_modules', 'three');
fs.mkdirSync(shotsDir, { recursive: true });

const page_html = `<!doctype html><html><head><meta charset="utf-8"><title>quadparam render test</title>
<link rel="icon" href="data:,">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}</script>
</head><body style="margin:0;background:#000">
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { KTX2Loader } from 'three/addons/loaders/KTX2Loader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { mergeVertices } from 'three/addons/utils/BufferGeometryUtils.js';

const W = 320, H = 320;
const renderer = new THREE.WebGLRenderer({ antialias: false, alpha: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(W, H);
renderer.setClearColor(0x000000, 0);
document.body.appendChild(renderer.domElement);
const gl = renderer.getContext();

function grey(normalMap, normalScale) {
  const m = new THREE.MeshStandardMaterial({ color: 0xbbbbbb, roughness: 1, metalness: 0 });
  if (normalMap) {
    m.normalMap = normalMap;
    if (normalScale) m.normalScale.copy(normalScale);
  }
  return m;
}

function makeView(box) {
  const centre = box.getCenter(new THREE.Vector3());
  const radius = box.getSize(new THREE.Vector3()).length() / 2;
  const camera = new THREE.PerspectiveCamera(35, W / H, radius * 0.05, radius * 20);
  const dir = new THREE.Vector3(0.6, 0.35, 1.0).normalize();
  camera.position.copy(centre).addScaledVector(dir, 1.1 * radius / Math.sin(THREE.MathUtils.degToRad(17.5)));
  camera.lookAt(centre);
  return { camera, centre, radius };
}

function render(object, view) {
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.15));
  const light = new THREE.DirectionalLight(0xffffff, 2.5);
  light.position.copy(view.centre).add(new THREE.Vector3(-1, 1.2, 0.5).multiplyScalar(3 * view.radius));
  light.target.position.copy(view.centre);
  scene.add(light, light.target);
  scene.add(object);
  renderer.render(scene, view.camera);
  const pixels = new Uint8Array(W * H * 4);
  gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const png = renderer.domElement.toDataURL('image/png');
  scene.remove(object);
  return { pixels, png };
}

function luma(p, i) { return 0.2126 * p[i] + 0.7152 * p[i + 1] + 0.0722 * p[i + 2]; }

function stats(pixels) {
  let covered = 0, sum = 0, sum2 = 0;
  const colours = new Set();
  for (let i = 0; i < pixels.length; i += 4) {
    if (pixels[i + 3] === 0) continue;
    covered++;
    const y = luma(pixels, i);
    sum += y;
    sum2 += y * y;
    colours.add((pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2]);
  }
  const mean = covered ? sum / covered : 0;
  return { coverage: covered / (W * H), luma_stddev: covered ? Math.sqrt(Math.max(0, sum2 / covered - mean * mean)) : 0,
           colours: colours.size };
}

function meanError(a, b, masks) {
  let n = 0, e = 0;
  for (let i = 0; i < a.length; i += 4) {
    if (masks.some(m => m[i + 3] === 0)) continue;
    n++;
    e += Math.abs(luma(a, i) - luma(b, i));
  }
  return { error: n ? e / n : Infinity, pixels: n };
}

function triangles(object) {
  let t = 0;
  object.traverse(o => {
    if (!o.isMesh) return;
    const g = o.geometry;
    t += (g.index ? g.index.count : g.attributes.position.count) / 3;
  });
  return t;
}

window.runTests = async (config) => {
  const out = { files: [], shots: [] };
  // the input, grey, smooth normals from its welded positions
  // files fetched whole, then parsed by the loaders (three's FileLoader streams the body through a
  // reader, which Chromium sometimes reports as an aborted request after the data has arrived)
  const fetchOk = async (url, kind) => {
    const r = await fetch(url);
    if (!r.ok) throw new Error(url + ': HTTP ' + r.status);
    return kind === 'text' ? r.text() : r.arrayBuffer();
  };
  const input = new OBJLoader().parse(await fetchOk(config.input, 'text'));
  input.traverse(o => {
    if (!o.isMesh) return;
    let g = o.geometry;
    for (const name of Object.keys(g.attributes)) if (name !== 'position') g.deleteAttribute(name);
    g = mergeVertices(g);
    g.computeVertexNormals();
    o.geometry = g;
    o.material = grey(null);
  });
  const view = makeView(new THREE.Box3().setFromObject(input));
  const inputShot = render(input, view);
  out.shots.push({ name: 'input', png: inputShot.png });
  out.input = stats(inputShot.pixels);

  const loader = new GLTFLoader();
  loader.setMeshoptDecoder(MeshoptDecoder);
  // KHR_texture_basisu: three's Basis Universal transcoder (WebAssembly, in a worker)
  const ktx2 = new KTX2Loader().setTranscoderPath('/three/examples/jsm/libs/basis/');
  ktx2.detectSupport(renderer);
  loader.setKTX2Loader(ktx2);
  for (let f = 0; f < config.files.length; ++f) {
    const gltf = await loader.parseAsync(await fetchOk(config.files[f], 'arrayBuffer'), '');
    const json = gltf.parser.json;
    const entry = { file: config.names[f], nodes: [] };
    for (let j = 0; j < json.nodes.length; ++j) {
      const node = await gltf.parser.getDependency('node', j);
      node.removeFromParent();
      node.updateMatrixWorld(true);
      const shot = render(node, view);
      const name = json.nodes[j].name || ('node' + j);
      out.shots.push({ name: config.names[f].replace(/[^A-Za-z0-9_]/g, '_') + '_' + name, png: shot.png });
      entry.nodes.push({ name, triangles: triangles(node), ...stats(shot.pixels) });
      if (f === 0 && j === json.nodes.length - 1) {
        // the coarsest LOD in grey, with its normal map and without
        let map = null, scale = null;
        node.traverse(o => { if (o.isMesh && o.material.normalMap) { map = o.material.normalMap; scale = o.material.normalScale; } });
        const withMap = grey(map, scale), without = grey(null);
        node.traverse(o => { if (o.isMesh) o.material = withMap; });
        const a = render(node, view);
        node.traverse(o => { if (o.isMesh) o.material = without; });
        const b = render(node, view);
        out.shots.push({ name: 'coarsest_grey_with_normal_map', png: a.png });
        out.shots.push({ name: 'coarsest_grey_without_normal_map', png: b.png });
        const masks = [inputShot.pixels, a.pixels, b.pixels];
        const ew = meanError(inputShot.pixels, a.pixels, masks), eo = meanError(inputShot.pixels, b.pixels, masks);
        out.normal_map = { node: name, has_normal_map: !!map, error_with: ew.error, error_without: eo.error, pixels: ew.pixels };
      }
    }
    out.files.push(entry);
  }
  return out;
};
window.pageReady = true;
</script></body></html>`;

const types = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm', '.glb': 'model/gltf-binary',
                '.obj': 'text/plain', '.html': 'text/html', '.json': 'application/json' };
// Served: the page, three.js from NODE_DIR, the input and the files by index (nothing else).
function resolve(url) {
  const p = decodeURIComponent(url.split('?')[0]);
  if (p === '/' || p === '/index.html') return { body: page_html, type: 'text/html' };
  if (p === '/input.obj') return { file: inputFile, type: 'text/plain' };
  const m = /^\/asset\/(\d+)\.glb$/.exec(p);
  if (m && Number(m[1]) < files.length) return { file: files[Number(m[1])], type: 'model/gltf-binary' };
  if (p.startsWith('/three/')) {
    const file = path.resolve(threeDir, '.' + p.slice('/three'.length));
    if (file.startsWith(threeDir + path.sep)) return { file, type: types[path.extname(file)] || 'application/octet-stream' };
  }
  return null;
}
const server = http.createServer((req, res) => {
  const r = resolve(req.url);
  if (r && r.file && !fs.existsSync(r.file)) {
    res.writeHead(404).end();
    return;
  }
  if (!r) {
    res.writeHead(404).end();
    return;
  }
  const body = r.body !== undefined ? Buffer.from(r.body) : fs.readFileSync(r.file);
  res.writeHead(200, { 'Content-Type': r.type, 'Content-Length': body.length, 'Cache-Control': 'no-store' });
  res.end(body);
});
await new Promise(ok => server.listen(0, '127.0.0.1', ok));
const base = `http://127.0.0.1:${server.address().port}`;

const consoleErrors = [], warnings = [], abortedAfterResponse = [];
const t0 = Date.now();
const timings = {};
let browser;
let status = 0;
try {
  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--no-sandbox',
           '--disable-dev-shm-usage'],
  });
  timings.launch_s = (Date.now() - t0) / 1000;
  const page = await browser.newPage({ viewport: { width: 400, height: 400 } });
  page.on('console', m => {
    if (m.type() === 'error') consoleErrors.push(m.text());
    else if (m.type() === 'warning') warnings.push(m.text());
  });
  page.on('pageerror', e => consoleErrors.push('page error: ' + e.message));
  // Chromium reports some requests read through a stream reader (three's FileLoader) as aborted
  // after their whole response arrived: such a request, answered 200 with its full Content-Length,
  // is listed in aborted_after_response; any other failed request is an error.
  const answered = new Map();
  page.on('requestfailed', r => {
    const text = (r.failure() || {}).errorText || '';
    if (text === 'net::ERR_ABORTED' && answered.get(r.url()) === 200) abortedAfterResponse.push(r.url());
    else consoleErrors.push('request failed: ' + r.url() + ' ' + text);
  });
  if (process.env.RENDER_TRACE) {
    page.on('request', r => console.error('request', Date.now() - t0, r.url(), r.resourceType()));
    page.on('requestfinished', r => console.error('finished', Date.now() - t0, r.url()));
  }
  page.on('response', r => {
    answered.set(r.url(), r.status());
    if (r.status() >= 400) consoleErrors.push('HTTP ' + r.status() + ' ' + r.url());
  });
  await page.goto(base + '/index.html');
  await page.waitForFunction(() => window.pageReady === true, null, { timeout: 30000 });
  const result = await page.evaluate(config => window.runTests(config), {
    input: '/input.obj',
    files: files.map((_, i) => `/asset/${i}.glb`),
    names: files.map(f => path.relative(path.dirname(files[0]), f)),
  });
  timings.render_s = (Date.now() - t0) / 1000 - timings.launch_s;
  for (const shot of result.shots)
    fs.writeFileSync(path.join(shotsDir, shot.name + '.png'), Buffer.from(shot.png.split(',')[1], 'base64'));
  delete result.shots;
  result.files.forEach((f, i) => { f.file = files[i]; });
  console.log(JSON.stringify({ browser: browser.version(), console_errors: consoleErrors, warnings,
                               aborted_after_response: abortedAfterResponse, timings, ...result }));
} catch (e) {
  console.log(JSON.stringify({ browser: browser ? browser.version() : null, console_errors: consoleErrors.concat(['runner: ' + e.message]), warnings }));
  status = 1;
} finally {
  if (browser) await browser.close();
  server.close();
}
process.exit(status);
