// --lighting phong: every material becomes a MeshPhongMaterial with the
// Phong terms glint derives from the glTF material (src/scene/gltf/material.rs
// and the README's "Materials" rule), so that a three.js render and glint's
// render use the same Kd, Ks and shininess. What three's MeshPhongMaterial
// then computes is three's own Blinn-Phong (see ../README.md), not glint's
// contract: the diffuse and ambient terms match glint's once the light
// intensities are scaled by π; the specular lobe does not.

import * as THREE from 'three';

/** glint's default directional light, Id = Is (DEFAULT_LIGHT). */
export const GLINT_DEFAULT_LIGHT = 0.8;
/** glint's ambient intensity for a scene made from a model (DEFAULT_AMBIENT). */
export const GLINT_AMBIENT = 0.2;
/** Largest shininess of glint's roughness mapping (MAX_SHININESS). */
const MAX_SHININESS = 1000;

/** s = clamp(2/α² − 2, 1, 1000) with α = roughness². */
export function shininessFromRoughness(roughness) {
  const a = roughness * roughness;
  const s = 2 / (a * a) - 2;
  if (Number.isNaN(s)) return MAX_SHININESS;
  return Math.min(Math.max(s, 1), MAX_SHININESS);
}

const clamp01 = (x) => Math.min(Math.max(x, 0), 1);

function extrasColour(value, what, warn) {
  if (!Array.isArray(value) || value.length !== 3 || !value.every((x) => Number.isFinite(x))) {
    warn(`${what}: expected an array of 3 finite numbers, ignored`);
    return null;
  }
  return new THREE.Color().setRGB(value[0], value[1], value[2], THREE.LinearSRGBColorSpace);
}

/** The Phong terms glint gives one three.js material from GLTFLoader. */
export function phongTerms(mat, materialIndex, warn) {
  if (materialIndex === undefined) {
    // A primitive without a material: the scene format's default.
    const kd = new THREE.Color(0.8, 0.8, 0.8);
    return { name: 'default', kd, ka: kd.clone(), ks: new THREE.Color(0, 0, 0), shininess: 32 };
  }
  const item = `materials[${materialIndex}]`;
  const base = mat.color ? mat.color.clone() : new THREE.Color(1, 1, 1);
  base.r = clamp01(base.r); base.g = clamp01(base.g); base.b = clamp01(base.b);
  const metallic = clamp01(mat.metalness ?? 1);
  const roughness = clamp01(mat.roughness ?? 1);
  const ior = mat.isMeshPhysicalMaterial ? mat.ior : 1.5;
  const f0 = ior >= 1 ? ((ior - 1) / (ior + 1)) ** 2 : 0.04;
  const specFactor = mat.isMeshPhysicalMaterial ? clamp01(mat.specularIntensity) : 1;
  const specColour = mat.isMeshPhysicalMaterial ? mat.specularColor.clone() : new THREE.Color(1, 1, 1);
  const kd = base.clone().multiplyScalar(1 - metallic);
  const dielectric = new THREE.Color(
    Math.min(f0 * Math.max(specColour.r, 0), 1),
    Math.min(f0 * Math.max(specColour.g, 0), 1),
    Math.min(f0 * Math.max(specColour.b, 0), 1),
  ).multiplyScalar(specFactor);
  const ks = dielectric.multiplyScalar(1 - metallic).add(base.clone().multiplyScalar(metallic));
  const terms = { name: mat.name || item, kd, ka: kd.clone(), ks, shininess: shininessFromRoughness(roughness) };

  // Material extras {"ka", "kd", "ks", "shininess"} set the terms exactly
  // (GLTFLoader copies extras into userData); Ka follows an extras Kd.
  const x = mat.userData || {};
  if (x.kd !== undefined) {
    const c = extrasColour(x.kd, `${item}.extras.kd`, warn);
    if (c) { terms.kd = c; terms.ka = c.clone(); }
  }
  if (x.ka !== undefined) {
    const c = extrasColour(x.ka, `${item}.extras.ka`, warn);
    if (c) terms.ka = c;
  }
  if (x.ks !== undefined) {
    const c = extrasColour(x.ks, `${item}.extras.ks`, warn);
    if (c) terms.ks = c;
  }
  if (x.shininess !== undefined) {
    if (Number.isFinite(x.shininess) && x.shininess > 0) terms.shininess = x.shininess;
    else warn(`${item}.extras.shininess: ${x.shininess} is not a positive number, ignored`);
  }
  if (!terms.ka.equals(terms.kd)) {
    warn(`${item}: Ka differs from Kd; three's ambient term uses Kd (MeshPhongMaterial has no Ka)`);
  }
  return terms;
}

/**
 * Replaces every mesh material under `root` by its Phong counterpart.
 * Textures are dropped (glint ignores them) unless `textures` is set, in
 * which case the base colour map is kept as `map`. Emission, transparency
 * and vertex colours are dropped as glint drops them. Missing normals are
 * computed (area-weighted, as glint does) instead of three's flat shading.
 * Returns the number of distinct materials made.
 */
export function toPhong(root, parser, { textures, warn }) {
  const made = new Map();
  const convert = (mat) => {
    if (made.has(mat)) return made.get(mat);
    const index = parser.associations.get(mat)?.materials;
    const t = phongTerms(mat, index, warn);
    const phong = new THREE.MeshPhongMaterial({
      name: t.name,
      color: t.kd,
      specular: t.ks,
      shininess: t.shininess,
      side: mat.side,
      map: textures ? mat.map ?? null : null,
    });
    made.set(mat, phong);
    return phong;
  };
  root.traverse((o) => {
    if (!o.isMesh) return;
    if (o.geometry && !o.geometry.attributes.normal) o.geometry.computeVertexNormals();
    o.material = Array.isArray(o.material) ? o.material.map(convert) : convert(o.material);
  });
  return made.size;
}
