// A small static file server on 127.0.0.1 (a free port) for render.mjs:
//   /page/...   the render page (../page)
//   /three/...  the installed `three` npm package (build/, examples/jsm/)
//   /model/...  the model's own folder (and nothing above it)
// Paths are resolved with symbolic links followed and must stay inside their
// root; anything else is a 404, reported through onMissing.

import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { createRequire } from 'node:module';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.gltf': 'model/gltf+json',
  '.glb': 'model/gltf-binary',
  '.bin': 'application/octet-stream',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.jpeg': 'image/jpeg',
  '.webp': 'image/webp',
  '.ktx2': 'image/ktx2',
};

/** The folder of the installed `three` package. */
export function threeRoot() {
  const require = createRequire(import.meta.url);
  // build/three.cjs -> the package folder
  return path.dirname(path.dirname(require.resolve('three')));
}

function inside(root, file) {
  const rel = path.relative(root, file);
  return rel === '' || (!rel.startsWith('..') && !path.isAbsolute(rel));
}

function resolve(roots, urlPath) {
  let decoded;
  try {
    decoded = decodeURIComponent(urlPath);
  } catch {
    return { why: 'bad URL encoding' };
  }
  const m = /^\/(page|three|model)\/(.*)$/.exec(decoded);
  if (!m) return { why: 'not under /page, /three or /model' };
  const root = fs.realpathSync(roots[m[1]]);
  const file = path.resolve(root, m[2]);
  if (!inside(root, file)) return { why: 'outside its folder' };
  let real;
  try {
    real = fs.realpathSync(file);
  } catch {
    return { why: 'no such file' };
  }
  if (!inside(root, real)) return { why: 'a link out of its folder' };
  if (!fs.statSync(real).isFile()) return { why: 'not a file' };
  return { file: real };
}

export function startServer({ modelDir, pageDir, onMissing }) {
  const roots = { page: pageDir, three: threeRoot(), model: modelDir };
  const server = http.createServer((req, res) => {
    const urlPath = new URL(req.url, 'http://localhost').pathname;
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      res.writeHead(405).end();
      return;
    }
    if (urlPath === '/favicon.ico') {
      res.writeHead(204).end();
      return;
    }
    const { file, why } = resolve(roots, urlPath);
    if (!file) {
      onMissing(urlPath, why);
      res.writeHead(404, { 'Content-Type': 'text/plain' }).end(`${why}\n`);
      return;
    }
    const type = TYPES[path.extname(file).toLowerCase()] || 'application/octet-stream';
    res.writeHead(200, { 'Content-Type': type, 'Content-Length': fs.statSync(file).size, 'Cache-Control': 'no-store' });
    if (req.method === 'HEAD') {
      res.end();
      return;
    }
    fs.createReadStream(file).pipe(res);
  });
  return new Promise((ok, bad) => {
    server.once('error', bad);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      ok({
        url: `http://127.0.0.1:${port}`,
        close: () => new Promise((done) => {
          server.closeAllConnections?.();
          server.close(() => done());
        }),
      });
    });
  });
}
