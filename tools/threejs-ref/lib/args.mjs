// Command-line parsing for render.mjs: every option checked, with a one-line
// error naming the option and why. Defaults depend on --lighting (viewer or
// phong); README.md has the table.

const MAX_SIDE = 8192;
const LIGHTINGS = ['viewer', 'phong'];
const ENVS = ['none', 'neutral'];
const TONE_MAPPINGS = ['linear', 'aces', 'agx', 'neutral', 'reinhard', 'cineon'];
const OUTPUTS = ['srgb', 'linear'];

/** Defaults per --lighting. */
export const MODE_DEFAULTS = {
  viewer: { env: 'neutral', toneMapping: 'aces', output: 'srgb' },
  phong: { env: 'none', toneMapping: 'linear', output: 'linear' },
};

function number(option, text) {
  const v = Number(text);
  if (text === undefined || text === '' || !Number.isFinite(v)) throw new Error(`${option}: '${text}' is not a finite number`);
  return v;
}

function side(option, text) {
  const v = number(option, text);
  if (!Number.isInteger(v) || v < 1 || v > MAX_SIDE) throw new Error(`${option}: ${text} is not an integer in [1, ${MAX_SIDE}]`);
  return v;
}

function choice(option, text, allowed) {
  if (!allowed.includes(text)) throw new Error(`${option}: '${text}' is not one of ${allowed.join(', ')}`);
  return text;
}

function triple(option, text) {
  const parts = (text ?? '').split(',');
  if (parts.length !== 3) throw new Error(`${option}: '${text}' is not three comma-separated numbers`);
  return parts.map((p) => number(option, p));
}

/** px,py,pz:tx,ty,tz:fov — eye, target, vertical fov in degrees; +Y up. */
function camera(text) {
  const parts = (text ?? '').split(':');
  if (parts.length !== 3) throw new Error(`--camera: '${text}' is not px,py,pz:tx,ty,tz:fov`);
  const eye = triple('--camera eye', parts[0]);
  const target = triple('--camera target', parts[1]);
  const fov = number('--camera fov', parts[2]);
  if (!(fov > 0 && fov < 180)) throw new Error(`--camera: fov ${fov}° is not in (0, 180)`);
  const d = Math.hypot(eye[0] - target[0], eye[1] - target[1], eye[2] - target[2]);
  if (!(d > 0)) throw new Error('--camera: the eye and the target are the same point');
  const h = Math.hypot(eye[0] - target[0], eye[2] - target[2]);
  if (h < 1e-6 * d) throw new Error('--camera: the view direction is parallel to +Y (the up vector)');
  return { eye, target, fov };
}

/** r,g,b in [0, 1] (sRGB-encoded, as a CSS colour) or #rrggbb. */
function colour(text) {
  const hex = /^#([0-9a-fA-F]{6})$/.exec(text ?? '');
  if (hex) {
    const n = parseInt(hex[1], 16);
    return [(n >> 16) / 255, ((n >> 8) & 255) / 255, (n & 255) / 255];
  }
  const c = triple('--background', text);
  if (c.some((x) => x < 0 || x > 1)) throw new Error(`--background: '${text}' has a channel outside [0, 1]`);
  return c;
}

function intensity(option, text) {
  const v = number(option, text);
  if (v < 0) throw new Error(`${option}: ${v} is negative`);
  return v;
}

export function parseArgs(argv) {
  const a = {
    model: null, out: null, width: 640, height: 480, camera: null, exposure: 0,
    env: null, lighting: 'viewer', toneMapping: null, output: null,
    background: [0, 0, 0], light: null, ambient: null, textures: false, antialias: true,
    timeout: 120, chromium: process.env.CHROMIUM || '/usr/bin/chromium', help: false,
  };
  const takes = (i, option) => {
    if (i + 1 >= argv.length) throw new Error(`${option}: needs a value`);
    return argv[i + 1];
  };
  for (let i = 0; i < argv.length; i++) {
    const arg = argv[i];
    let [option, inline] = arg.startsWith('--') && arg.includes('=') ? [arg.slice(0, arg.indexOf('=')), arg.slice(arg.indexOf('=') + 1)] : [arg, undefined];
    const value = () => {
      if (inline !== undefined) return inline;
      const v = takes(i, option);
      i++;
      return v;
    };
    switch (option) {
      case '-h': case '--help': a.help = true; break;
      case '-o': case '--output-file': a.out = value(); break;
      case '--width': a.width = side(option, value()); break;
      case '--height': a.height = side(option, value()); break;
      case '--camera': a.camera = camera(value()); break;
      case '--exposure': a.exposure = number(option, value()); break;
      case '--env': a.env = choice(option, value(), ENVS); break;
      case '--lighting': a.lighting = choice(option, value(), LIGHTINGS); break;
      case '--tone-mapping': a.toneMapping = choice(option, value(), TONE_MAPPINGS); break;
      case '--output': a.output = choice(option, value(), OUTPUTS); break;
      case '--background': a.background = colour(value()); break;
      case '--light': a.light = intensity(option, value()); break;
      case '--ambient': a.ambient = intensity(option, value()); break;
      case '--textures': a.textures = true; break;
      case '--antialias': a.antialias = true; break;
      case '--no-antialias': a.antialias = false; break;
      case '--timeout': {
        a.timeout = number(option, value());
        if (!(a.timeout > 0)) throw new Error(`--timeout: ${a.timeout} is not positive`);
        break;
      }
      case '--chromium': a.chromium = value(); break;
      default:
        if (arg.startsWith('-')) throw new Error(`unknown option ${arg}`);
        if (a.model !== null) throw new Error(`a second model '${arg}' (one model per run)`);
        a.model = arg;
    }
  }
  if (a.help) return a;
  if (a.model === null) throw new Error('no model given');
  if (!/\.(glb|gltf)$/i.test(a.model)) throw new Error(`${a.model}: not a .glb or .gltf file name`);
  if (a.out === null) throw new Error('no output given (-o out.png)');
  if (!/\.png$/i.test(a.out)) throw new Error(`-o ${a.out}: the output must be a .png`);
  const d = MODE_DEFAULTS[a.lighting];
  a.env ??= d.env;
  a.toneMapping ??= d.toneMapping;
  a.output ??= d.output;
  return a;
}
