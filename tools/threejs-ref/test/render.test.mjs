// Tests of threejs-ref: `node --test tools/threejs-ref/test/` (after `npm ci`
// in tools/threejs-ref). The end-to-end cases need Chromium (/usr/bin/chromium
// or $CHROMIUM) and are skipped without it. Expected pixels are computed here
// by hand from the camera, the light and three's MeshPhongMaterial formulas,
// not taken from an earlier run.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import * as THREE from 'three';
import { parseArgs } from '../lib/args.mjs';
import { startServer } from '../lib/server.mjs';
import { phongTerms, shininessFromRoughness } from '../page/phong.js';
import { writeCube } from './cube.mjs';
import { readPng } from './png.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const RENDER = path.join(HERE, '..', 'render.mjs');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const noBrowser = !fs.existsSync(CHROMIUM) && `no Chromium at ${CHROMIUM}`;
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'threejs-ref-test-'));

// ---- small vector helpers (independent of three) ----
const sub = (a, b) => a.map((x, i) => x - b[i]);
const add = (a, b) => a.map((x, i) => x + b[i]);
const mul = (a, s) => a.map((x) => x * s);
const dot = (a, b) => a.reduce((s, x, i) => s + x * b[i], 0);
const norm = (a) => mul(a, 1 / Math.hypot(...a));
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Camera frame from eye and target, +Y up, and a projector to pixel centres. */
function view(eye, target, fovDeg, w, h) {
  const f = norm(sub(target, eye));
  const r = norm(cross(f, [0, 1, 0]));
  const u = cross(r, f);
  const t = Math.tan((fovDeg * Math.PI) / 360);
  const pixel = (p) => {
    const d = sub(p, eye);
    const z = dot(d, f);
    const nx = dot(d, r) / (z * t * (w / h));
    const ny = dot(d, u) / (z * t);
    return [Math.round(((nx + 1) / 2) * w - 0.5), Math.round(((1 - ny) / 2) * h - 0.5)];
  };
  // glint's default light: toward it = normalize(right + up − 2·forward).
  return { eye, f, r, u, pixel, light: norm(add(add(r, u), mul(f, -2))) };
}

/**
 * --lighting phong on the white dielectric cube (Kd = 1, Ks = 0.04, s = 1):
 * ambient 0.2 + 0.8·N·L, plus three's Blinn-Phong lobe
 * F_Schlick(Ks, V·H)·(1/4)·(s/2 + 1)/π·(N·H)^s · N·L · 0.8π.
 */
function phongByte(n, point, v) {
  const L = v.light;
  const V = norm(sub(v.eye, point));
  const nl = Math.max(dot(n, L), 0);
  const H = norm(add(L, V));
  const nh = Math.max(dot(n, H), 0);
  const vh = Math.max(dot(V, H), 0);
  const s = 1;
  const F = 0.04 + (1 - 0.04) * (1 - vh) ** 5;
  const spec = F * 0.25 * ((s * 0.5 + 1) / Math.PI) * nh ** s * nl * 0.8 * Math.PI;
  return 255 * Math.min(0.2 + 0.8 * nl + spec, 1);
}

function render(args) {
  const r = spawnSync(process.execPath, [RENDER, ...args], { encoding: 'utf8', timeout: 300_000 });
  return { code: r.status, stderr: r.stderr };
}

function near(actual, expected, what) {
  for (let k = 0; k < 3; k++) {
    assert.ok(Math.abs(actual[k] - expected) <= 1, `${what}: channel ${k} is ${actual[k]}, expected ${expected.toFixed(2)} ± 1`);
  }
}

// ---- pure parts ----

test('shininess from roughness: glint known answers', () => {
  assert.equal(shininessFromRoughness(0.5), 30); // glint's README: r = 0.5 gives 30
  assert.equal(shininessFromRoughness(1), 1);
  assert.equal(shininessFromRoughness(0), 1000);
  assert.equal(shininessFromRoughness(0.1), 1000); // 2/1e-4 − 2 clamped
});

test('phong terms: metallic blend, f0 from ior, default material, extras', () => {
  const warn = () => {};
  const mat = { color: new THREE.Color(0.8, 0.4, 0.2), metalness: 0.5, roughness: 0.5, userData: {} };
  const t = phongTerms(mat, 0, warn);
  const close = (c, e) => [c.r, c.g, c.b].forEach((x, i) => assert.ok(Math.abs(x - e[i]) < 1e-6, `${x} vs ${e[i]}`));
  close(t.kd, [0.4, 0.2, 0.1]);
  close(t.ks, [0.02 + 0.4, 0.02 + 0.2, 0.02 + 0.1]); // f0 0.04 at ior 1.5, ·(1 − m), + base·m
  assert.equal(t.shininess, 30);
  const d = phongTerms(null, undefined, warn);
  close(d.kd, [0.8, 0.8, 0.8]);
  close(d.ks, [0, 0, 0]);
  assert.equal(d.shininess, 32);
  const x = phongTerms({ ...mat, userData: { kd: [0.1, 0.2, 0.3], shininess: 7 } }, 1, warn);
  close(x.kd, [0.1, 0.2, 0.3]);
  close(x.ka, [0.1, 0.2, 0.3]);
  assert.equal(x.shininess, 7);
});

test('arguments: defaults per lighting mode and one-line errors', () => {
  const v = parseArgs(['m.glb', '-o', 'o.png']);
  assert.deepEqual([v.width, v.height, v.env, v.toneMapping, v.output, v.exposure], [640, 480, 'neutral', 'aces', 'srgb', 0]);
  const p = parseArgs(['m.gltf', '-o', 'o.png', '--lighting', 'phong', '--env', 'neutral']);
  assert.deepEqual([p.env, p.toneMapping, p.output], ['neutral', 'linear', 'linear']);
  const c = parseArgs(['m.glb', '-o', 'o.png', '--camera', '1,2,3:0,0,0:50']);
  assert.deepEqual(c.camera, { eye: [1, 2, 3], target: [0, 0, 0], fov: 50 });
  assert.deepEqual(parseArgs(['m.glb', '-o', 'o.png', '--background', '#ff8000']).background, [1, 128 / 255, 0]);
  for (const [argv, re] of [
    [['m.obj', '-o', 'o.png'], /not a \.glb or \.gltf/],
    [['m.glb'], /no output/],
    [['m.glb', '-o', 'o.png', '--width', '0'], /--width/],
    [['m.glb', '-o', 'o.png', '--camera', '0,1,0:0,0,0:45'], /parallel to \+Y/],
    [['m.glb', '-o', 'o.png', '--camera', '1,1,1:1,1,1:45'], /same point/],
    [['m.glb', '-o', 'o.png', '--env', 'studio'], /--env/],
    [['m.glb', '-o', 'o.png', '--exposure'], /needs a value/],
    [['m.glb', '-o', 'o.png', '--frobnicate'], /unknown option/],
  ]) assert.throws(() => parseArgs(argv), re);
});

test('server: serves the model folder and nothing outside it', async () => {
  const dir = fs.mkdtempSync(path.join(tmp, 'srv-'));
  fs.writeFileSync(path.join(dir, 'a.bin'), 'abc');
  fs.symlinkSync('/etc/hostname', path.join(dir, 'link.bin'));
  const missing = [];
  const s = await startServer({ modelDir: dir, pageDir: path.join(HERE, '..', 'page'), onMissing: (u) => missing.push(u) });
  const get = (p) => new Promise((ok, bad) => {
    http.get(`${s.url}${p}`, (res) => {
      let body = '';
      res.on('data', (c) => { body += c; });
      res.on('end', () => ok({ status: res.statusCode, body }));
    }).on('error', bad);
  });
  try {
    assert.deepEqual(await get('/model/a.bin'), { status: 200, body: 'abc' });
    assert.equal((await get('/model/%2e%2e/%2e%2e/%2e%2e/etc/passwd')).status, 404);
    assert.equal((await get('/model/..%2f..%2fetc%2fpasswd')).status, 404);
    assert.equal((await get('/model/link.bin')).status, 404);
    assert.equal((await get('/other/a.bin')).status, 404);
    assert.equal((await get('/three/build/three.module.js')).status, 200);
    assert.equal(missing.length, 4);
  } finally {
    await s.close();
  }
});

// ---- end to end, in Chromium ----

test('phong, framing camera: face values are the hand-computed ones', { skip: noBrowser }, () => {
  const glb = path.join(tmp, 'cube.glb');
  writeCube(glb);
  const out = path.join(tmp, 'cube-phong.png');
  const r = render([glb, '--lighting', 'phong', '--no-antialias', '--width', '160', '--height', '120', '-o', out]);
  assert.equal(r.code, 0, r.stderr);
  const img = readPng(out);
  assert.deepEqual([img.width, img.height], [160, 120]);
  // glint's framing camera: sphere centre 0, radius √3, direction (1,1,2), 45°, 10 %.
  const d = (1.1 * Math.sqrt(3)) / Math.sin(Math.PI / 8);
  const v = view(mul(norm([1, 1, 2]), d), [0, 0, 0], 45, 160, 120);
  for (const n of [[1, 0, 0], [0, 1, 0], [0, 0, 1]]) {
    const [x, y] = v.pixel(n);
    near(img.rgb(x, y), phongByte(n, n, v), `face ${n} at pixel (${x}, ${y})`);
  }
  assert.deepEqual(img.rgb(0, 0), [0, 0, 0]); // background
  assert.deepEqual(img.rgb(159, 119), [0, 0, 0]);
  // The silhouette's top: the corner (−1, 1, −1) projects to the highest row.
  const [, top] = v.pixel([-1, 1, -1]);
  assert.deepEqual(img.rgb(v.pixel([-1, 1, -1])[0], top - 2), [0, 0, 0]);
});

test('phong, the file camera, then the same view from --camera', { skip: noBrowser }, () => {
  const glb = path.join(tmp, 'cube-cam.glb');
  writeCube(glb, { camera: { translation: [0, 0, 5], yfovDeg: 40, znear: 0.1, zfar: 100 } });
  const outFile = path.join(tmp, 'cam-file.png');
  const outCli = path.join(tmp, 'cam-cli.png');
  const common = ['--lighting', 'phong', '--no-antialias', '--width', '100', '--height', '100'];
  const a = render([glb, ...common, '-o', outFile]);
  assert.equal(a.code, 0, a.stderr);
  assert.match(a.stderr, /camera: file camera/);
  const b = render([glb, ...common, '--camera', '0,0,5:0,0,0:40', '-o', outCli]);
  assert.equal(b.code, 0, b.stderr);
  const fi = readPng(outFile);
  const ci = readPng(outCli);
  const v = view([0, 0, 5], [0, 0, 0], 40, 100, 100);
  near(fi.rgb(50, 50), phongByte([0, 0, 1], [0, 0, 1], v), 'file camera, +Z face centre');
  // Face z = 1 at distance 4: it spans ndc ±1/(4·tan 20°) = ±0.687.
  assert.deepEqual(fi.rgb(50, 8), [0, 0, 0]); // ndc y ≈ 0.83: above the face
  assert.notDeepEqual(fi.rgb(50, 20), [0, 0, 0]); // ndc y ≈ 0.59: on it
  for (let y = 0; y < 100; y += 7) for (let x = 0; x < 100; x += 7) assert.deepEqual(ci.rgb(x, y), fi.rgb(x, y), `pixel (${x}, ${y})`);
});

test('exposure −1 EV halves a linear phong render', { skip: noBrowser }, () => {
  const glb = path.join(tmp, 'cube-cam2.glb');
  writeCube(glb, { camera: { translation: [0, 0, 5], yfovDeg: 40, znear: 0.1, zfar: 100 } });
  const out = path.join(tmp, 'half.png');
  const r = render([glb, '--lighting', 'phong', '--exposure', '-1', '--width', '64', '--height', '64', '-o', out]);
  assert.equal(r.code, 0, r.stderr);
  const v = view([0, 0, 5], [0, 0, 0], 40, 64, 64);
  near(readPng(out).rgb(32, 32), phongByte([0, 0, 1], [0, 0, 1], v) / 2, '+Z face at −1 EV');
});

test('a missing buffer: exit 1, the request named, no output written', { skip: noBrowser }, () => {
  const dir = fs.mkdtempSync(path.join(tmp, 'bad-'));
  const gltf = path.join(dir, 'm.gltf');
  fs.writeFileSync(gltf, JSON.stringify({
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 } }] }],
    buffers: [{ uri: 'gone.bin', byteLength: 36 }], bufferViews: [{ buffer: 0, byteLength: 36 }],
    accessors: [{ bufferView: 0, componentType: 5126, count: 3, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] }],
  }));
  const out = path.join(dir, 'never.png');
  const r = render([gltf, '-o', out]);
  assert.equal(r.code, 1);
  assert.match(r.stderr, /gone\.bin/);
  assert.ok(!fs.existsSync(out));
});
