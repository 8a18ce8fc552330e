#!/usr/bin/env node
// threejs-ref: renders a glTF asset the way three.js shows it, in headless
// Chromium, and writes the canvas to a PNG. See README.md beside this file.
//
//   node tools/threejs-ref/render.mjs MODEL.glb|.gltf --width W --height H \
//     [--camera px,py,pz:tx,ty,tz:fov] [--exposure EV] [--env none|neutral] \
//     [--lighting viewer|phong] [...] -o out.png

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from './lib/args.mjs';
import { startServer } from './lib/server.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));

function fail(message) {
  process.stderr.write(`threejs-ref: ${message}\n`);
  process.exit(1);
}

function pngFromDataURL(dataURL) {
  const prefix = 'data:image/png;base64,';
  if (typeof dataURL !== 'string' || !dataURL.startsWith(prefix)) throw new Error('the canvas did not give a PNG');
  const bytes = Buffer.from(dataURL.slice(prefix.length), 'base64');
  const signature = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  if (bytes.length < 8 || !bytes.subarray(0, 8).equals(signature)) throw new Error('the canvas PNG has no PNG signature');
  return bytes;
}

// Written next to the target and renamed, so a failure leaves no half file.
function writeAtomically(file, bytes) {
  const tmp = path.join(path.dirname(file), `.${path.basename(file)}.${process.pid}.tmp`);
  fs.writeFileSync(tmp, bytes);
  fs.renameSync(tmp, file);
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2));
  } catch (e) {
    fail(`${e.message} (try --help)`);
  }
  if (args.help) {
    process.stdout.write(fs.readFileSync(path.join(HERE, 'lib', 'usage.txt'), 'utf8'));
    return;
  }
  const modelPath = path.resolve(args.model);
  let stat;
  try {
    stat = fs.statSync(modelPath);
  } catch (e) {
    fail(`${args.model}: cannot read the model: ${e.code || e.message}`);
  }
  if (!stat.isFile()) fail(`${args.model}: not a file`);
  const outDir = path.dirname(path.resolve(args.out));
  if (!fs.existsSync(outDir)) fail(`${args.out}: the folder ${outDir} does not exist`);

  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch {
    fail(`playwright-core is not installed: run 'npm ci' in ${HERE}`);
  }
  if (!fs.existsSync(args.chromium)) fail(`${args.chromium}: no Chromium there (apt-get install -y chromium, or --chromium PATH)`);

  const problems = [];
  const server = await startServer({
    modelDir: path.dirname(modelPath),
    pageDir: path.join(HERE, 'page'),
    onMissing: (url, why) => problems.push(`request ${url}: ${why}`),
  });
  let browser;
  try {
    browser = await chromium.launch({
      executablePath: args.chromium,
      headless: true,
      // Playwright starts Chromium with a new empty temporary profile.
      args: [
        '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync',
        // WebGL on the CPU (SwiftShader through ANGLE): there is no GPU here.
        '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      ],
      timeout: args.timeout * 1000,
    });
    const page = await browser.newPage({ viewport: { width: args.width, height: args.height }, deviceScaleFactor: 1 });
    page.setDefaultTimeout(args.timeout * 1000);
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('console', (m) => {
      const t = m.type();
      if (t === 'error') problems.push(`console error: ${m.text()}`);
      // SwiftShader's note on every readback is noise, not a problem of the asset.
      else if (t === 'warning' && !/GPU stall due to ReadPixels/.test(m.text())) process.stderr.write(`threejs-ref: page warning: ${m.text()}\n`);
    });
    // Chromium reports ERR_ABORTED for fetches whose body a loader read as a
    // stream, though the file arrived whole; a file the server did not have
    // is reported by the server itself (onMissing), so only other failures
    // count here.
    page.on('requestfailed', (r) => {
      const why = r.failure()?.errorText;
      if (why !== 'net::ERR_ABORTED') problems.push(`request ${r.url()} failed: ${why}`);
    });
    await page.goto(`${server.url}/page/index.html`);
    // The page's modules are ready, or a request or script failed (a module
    // that fails to load raises no page error: its request does).
    const deadline = Date.now() + args.timeout * 1000;
    while (!(await page.evaluate(() => window.threejsRefReady === true))) {
      if (problems.length > 0) throw new Error('the render page did not load');
      if (Date.now() > deadline) throw new Error(`the render page did not load in ${args.timeout} s`);
      await new Promise((r) => setTimeout(r, 100));
    }
    const opts = {
      model: `/model/${encodeURIComponent(path.basename(modelPath))}`,
      width: args.width,
      height: args.height,
      camera: args.camera,
      exposure: args.exposure,
      env: args.env,
      lighting: args.lighting,
      toneMapping: args.toneMapping,
      output: args.output,
      background: args.background,
      light: args.light,
      ambient: args.ambient,
      textures: args.textures,
      antialias: args.antialias,
    };
    let result;
    try {
      // page.evaluate has no timeout of its own: a load that never settles
      // must not hang the run.
      let timer;
      const left = Math.max(deadline - Date.now(), 1000);
      const late = new Promise((_, bad) => {
        timer = setTimeout(() => bad(new Error(`no image after ${args.timeout} s (load and render)`)), left);
      });
      try {
        result = await Promise.race([page.evaluate((o) => window.threejsRef.render(o), opts), late]);
      } finally {
        clearTimeout(timer);
      }
    } catch (e) {
      problems.push(`render failed: ${e.message.split('\n')[0].replace(/^page\.evaluate: /, '')}`);
    }
    if (problems.length > 0) {
      throw new Error(`not rendered (${problems.length} problem${problems.length > 1 ? 's' : ''} above); ${args.out} not written`);
    }
    for (const w of result.info.warnings) process.stderr.write(`threejs-ref: ${w}\n`);
    writeAtomically(args.out, pngFromDataURL(result.dataURL));
    const i = result.info;
    const fmt = (v) => v.map((x) => +x.toFixed(4)).join(',');
    process.stderr.write(
      `threejs-ref: three r${i.three} (${i.renderer}); camera: ${i.camera}, eye ${fmt(i.eye)}, fov ${+i.fovY.toFixed(3)}°, ` +
      `near ${+i.near.toPrecision(4)}, far ${+i.far.toPrecision(4)}; ` +
      `bounding sphere ${i.sphere ? `${fmt(i.sphere.centre)} r ${+i.sphere.radius.toPrecision(5)}` : 'none'}; lights: ${i.fileLights} from the file, ` +
      `directional ${+i.directIntensity.toFixed(4)}, ambient ${+i.ambientIntensity.toFixed(4)}; ` +
      `${args.lighting}, env ${args.env}, tone mapping ${args.toneMapping}, exposure ${args.exposure} EV, output ${args.output}\n`,
    );
    process.stderr.write(`threejs-ref: wrote ${args.out} (${args.width}×${args.height})\n`);
  } catch (e) {
    for (const p of problems) process.stderr.write(`threejs-ref: ${args.model}: ${p}\n`);
    process.stderr.write(`threejs-ref: ${args.model}: ${e.message.split('\n')[0]}\n`);
    process.exitCode = 1;
  } finally {
    if (browser) await browser.close().catch(() => {});
    await server.close();
  }
}

main();
