// Browser side of threejs-ref: loads one glTF asset with three.js's
// GLTFLoader (Draco, meshopt and KTX2 decoders wired in), places a camera
// and lights, renders one frame and hands the canvas back as a PNG data URL.
// render.mjs (Node) drives this page through Playwright; the options it
// passes are documented in ../README.md.

import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { KTX2Loader } from 'three/addons/loaders/KTX2Loader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { RoomEnvironment } from 'three/addons/environments/RoomEnvironment.js';
import { toPhong, GLINT_DEFAULT_LIGHT, GLINT_AMBIENT } from './phong.js';

// glint's framing camera (src/scene/gltf/view.rs): direction, fov, margin.
const FRAMING_DIRECTION = new THREE.Vector3(1, 1, 2).normalize();
const FRAMING_FOV_Y = 45;
const FRAMING_MARGIN = 1.1;

const TONE_MAPPINGS = {
  linear: THREE.LinearToneMapping, // exposure only, no curve
  aces: THREE.ACESFilmicToneMapping,
  agx: THREE.AgXToneMapping,
  neutral: THREE.NeutralToneMapping,
  reinhard: THREE.ReinhardToneMapping,
  cineon: THREE.CineonToneMapping,
};

// Bounding sphere as glint computes it: centred on the world-space box of
// every mesh vertex, radius = distance to the farthest vertex.
function boundingSphere(root) {
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  const each = (fn) => root.traverse((o) => {
    if (!o.isMesh && !o.isPoints && !o.isLine) return;
    const pos = o.geometry?.attributes?.position;
    if (!pos) return;
    for (let i = 0; i < pos.count; i++) fn(v.fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld));
  });
  each((p) => box.expandByPoint(p));
  if (box.isEmpty()) return null;
  const centre = box.getCenter(new THREE.Vector3());
  let r2 = 0;
  each((p) => { r2 = Math.max(r2, p.distanceToSquared(centre)); });
  return { centre, radius: Math.sqrt(r2) };
}

function framingCamera(sphere, aspect) {
  let centre = new THREE.Vector3();
  let radius = 1;
  if (sphere && Number.isFinite(sphere.centre.x + sphere.centre.y + sphere.centre.z)) {
    centre = sphere.centre;
    if (sphere.radius > 0 && Number.isFinite(sphere.radius)) radius = sphere.radius;
  }
  const d = FRAMING_MARGIN * radius / Math.sin(THREE.MathUtils.degToRad(FRAMING_FOV_Y) / 2);
  const cam = new THREE.PerspectiveCamera(FRAMING_FOV_Y, aspect, 0.5 * (d - radius), 2 * (d + radius));
  cam.position.copy(centre).addScaledVector(FRAMING_DIRECTION, d);
  cam.up.set(0, 1, 0);
  cam.lookAt(centre);
  return cam;
}

// The first perspective camera reached depth first, in node order (as glint
// picks it), placed by its node's world matrix.
function fileCamera(root) {
  let found = null;
  root.traverse((o) => { if (!found && o.isPerspectiveCamera) found = o; });
  return found;
}

function cliCamera(spec, aspect, sphere) {
  const eye = new THREE.Vector3(...spec.eye);
  const target = new THREE.Vector3(...spec.target);
  const d = eye.distanceTo(target);
  const r = sphere ? sphere.radius : 1;
  const reach = sphere ? eye.distanceTo(sphere.centre) + r : d + 1;
  const cam = new THREE.PerspectiveCamera(spec.fov, aspect, Math.max(reach * 1e-4, (reach - 2 * r) * 0.5, 1e-4), 2 * reach);
  cam.position.copy(eye);
  cam.up.set(0, 1, 0);
  cam.lookAt(target);
  return cam;
}

// glint's default light: toward the light = normalize(right + up - 2 forward)
// in the camera's frame (over the camera's right shoulder).
function defaultLightDirection(cam) {
  cam.updateMatrixWorld(true);
  const e = cam.matrixWorld.elements;
  const right = new THREE.Vector3(e[0], e[1], e[2]).normalize();
  const up = new THREE.Vector3(e[4], e[5], e[6]).normalize();
  const forward = new THREE.Vector3(-e[8], -e[9], -e[10]).normalize();
  return right.add(up).addScaledVector(forward, -2).normalize();
}

function hasFileLights(root) {
  let n = 0;
  root.traverse((o) => { if (o.isLight) n++; });
  return n;
}

function debugRenderer(gl) {
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

async function render(opts) {
  const warnings = [];
  const canvas = document.createElement('canvas');
  document.body.appendChild(canvas);
  const renderer = new THREE.WebGLRenderer({
    canvas, antialias: opts.antialias, alpha: false, preserveDrawingBuffer: true,
  });
  renderer.setPixelRatio(1);
  renderer.setSize(opts.width, opts.height, false);
  renderer.setClearColor(new THREE.Color().setRGB(...opts.background, THREE.SRGBColorSpace), 1);
  renderer.outputColorSpace = opts.output === 'linear' ? THREE.LinearSRGBColorSpace : THREE.SRGBColorSpace;
  renderer.toneMapping = TONE_MAPPINGS[opts.toneMapping];
  renderer.toneMappingExposure = Math.pow(2, opts.exposure);

  const draco = new DRACOLoader().setDecoderPath('/three/examples/jsm/libs/draco/');
  const ktx2 = new KTX2Loader().setTranscoderPath('/three/examples/jsm/libs/basis/').detectSupport(renderer);
  const loader = new GLTFLoader().setDRACOLoader(draco).setKTX2Loader(ktx2).setMeshoptDecoder(MeshoptDecoder);
  const gltf = await loader.loadAsync(opts.model);
  const scene = new THREE.Scene();
  const root = gltf.scene || gltf.scenes[0];
  if (!root) throw new Error('the file has no scene');
  scene.add(root);
  scene.updateMatrixWorld(true);

  const aspect = opts.width / opts.height;
  const sphere = boundingSphere(root);
  let camera;
  let cameraSource;
  const fromFile = opts.camera ? null : fileCamera(root);
  if (opts.camera) {
    camera = cliCamera(opts.camera, aspect, sphere);
    cameraSource = 'command line';
  } else if (fromFile) {
    camera = fromFile;
    camera.aspect = aspect; // the image's aspect, as glint renders at W×H
    camera.updateProjectionMatrix();
    cameraSource = `file camera "${camera.name || '(unnamed)'}"`;
  } else {
    camera = framingCamera(sphere, aspect);
    cameraSource = 'framing (bounding sphere, direction (1,1,2), fov 45°, 10 % margin)';
  }
  camera.updateMatrixWorld(true);

  const fileLights = hasFileLights(root);
  const phong = opts.lighting === 'phong';
  if (phong) {
    const n = toPhong(root, gltf.parser, { textures: opts.textures, warn: (w) => warnings.push(w) });
    warnings.push(`phong: ${n} material(s) replaced by MeshPhongMaterial`);
    root.traverse((o) => { if (o.isLight) o.intensity *= Math.PI; });
  }
  // Intensities in glint's units times π: three's Lambert term is Kd/π·E·N·L,
  // so a white surface facing the light shows 0.8 as in glint.
  const directIntensity = opts.light ?? (fileLights ? 0 : GLINT_DEFAULT_LIGHT * Math.PI);
  if (directIntensity > 0) {
    const light = new THREE.DirectionalLight(0xffffff, directIntensity);
    light.position.copy(defaultLightDirection(camera));
    light.target.position.set(0, 0, 0);
    scene.add(light, light.target);
  }
  // glint's ambient 0.2 wherever no environment lights the materials.
  const ambientIntensity = opts.ambient ?? (phong || opts.env === 'none' ? GLINT_AMBIENT * Math.PI : 0);
  if (ambientIntensity > 0) scene.add(new THREE.AmbientLight(0xffffff, ambientIntensity));
  if (phong && opts.env === 'neutral') {
    warnings.push('phong: --env neutral has no effect (scene.environment lights only MeshStandardMaterial and MeshPhysicalMaterial)');
  }
  if (opts.env === 'neutral') {
    const pmrem = new THREE.PMREMGenerator(renderer);
    scene.environment = pmrem.fromScene(new RoomEnvironment(), 0.04).texture;
    pmrem.dispose();
  }

  renderer.render(scene, camera);
  const gl = renderer.getContext();
  const glError = gl.getError();
  if (glError !== gl.NO_ERROR) throw new Error(`WebGL error 0x${glError.toString(16)} after rendering`);
  const dataURL = canvas.toDataURL('image/png');
  const info = {
    three: THREE.REVISION,
    camera: cameraSource,
    eye: camera.getWorldPosition(new THREE.Vector3()).toArray(),
    fovY: camera.fov,
    near: camera.near,
    far: camera.far,
    sphere: sphere ? { centre: sphere.centre.toArray(), radius: sphere.radius } : null,
    fileLights,
    directIntensity,
    ambientIntensity,
    renderer: `${gl.getParameter(gl.VERSION)}, ${debugRenderer(gl)}`,
    warnings,
  };
  renderer.dispose();
  draco.dispose();
  ktx2.dispose();
  return { dataURL, info };
}

window.threejsRef = { render };
window.threejsRefReady = true;
