//! The texture-coordinate rules of the built-in primitives that take more
//! than a formula per vertex: the spherical mapping of the icosphere with
//! its seam and pole copies, and the image axes of each cube face (the
//! rules are listed in [`super::primitives`]).

use std::collections::HashMap;

use crate::scene::MeshData;
use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

/// The spherical mapping of a unit vector: u = atan2(x, z)/2π in [0, 1),
/// v = acos(y)/π.
fn spherical_uv(p: Vec3) -> Vec2 {
    let u = (p.x.atan2(p.z) / TAU).rem_euclid(1.0);
    let u = if u >= 1.0 { 0.0 } else { u };
    Vec2::new(u, p.y.clamp(-1.0, 1.0).acos() / PI)
}

/// The icosphere's coordinates (see the module docs): the spherical
/// mapping per vertex, then for each triangle across the seam copies of
/// its corners with u < 1/2 at u + 1, and for each corner on a pole a copy
/// at the mean u of the other two. Copies are appended to `unit` (shared
/// between triangles where they are equal) and `triangles` re-pointed.
pub(super) fn spherical_uvs(unit: &mut Vec<Vec3>, triangles: &mut [[u32; 3]]) -> Vec<Vec2> {
    let mut uvs: Vec<Vec2> = unit.iter().map(|&p| spherical_uv(p)).collect();
    let is_pole = |p: Vec3| p.x == 0.0 && p.z == 0.0;
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    let mut copy = |v: u32, u: f32, unit: &mut Vec<Vec3>, uvs: &mut Vec<Vec2>| -> u32 {
        *copies.entry((v, u.to_bits())).or_insert_with(|| {
            unit.push(unit[v as usize]);
            uvs.push(Vec2::new(u, uvs[v as usize].y));
            unit.len() as u32 - 1
        })
    };
    for tri in triangles.iter_mut() {
        let poles = tri.map(|v| is_pole(unit[v as usize]));
        let us: Vec<f32> = (0..3)
            .filter(|&k| !poles[k])
            .map(|k| uvs[tri[k] as usize].x)
            .collect();
        let (lo, hi) = us
            .iter()
            .fold((f32::MAX, f32::MIN), |(l, h), &u| (l.min(u), h.max(u)));
        if hi - lo > 0.5 {
            for k in (0..3).filter(|&k| !poles[k]) {
                let u = uvs[tri[k] as usize].x;
                if u < 0.5 {
                    tri[k] = copy(tri[k], u + 1.0, unit, &mut uvs);
                }
            }
        }
        for k in (0..3).filter(|&k| poles[k]) {
            let others: Vec<f32> = (0..3)
                .filter(|&o| o != k && !poles[o])
                .map(|o| uvs[tri[o] as usize].x)
                .collect();
            let u = others.iter().sum::<f32>() / others.len().max(1) as f32;
            tri[k] = copy(tri[k], u, unit, &mut uvs);
        }
    }
    uvs
}

/// The directions of a cube face's image: u toward `right`, v toward
/// `down` (so `right × down = −n`: unmirrored from outside).
pub(super) fn cube_face_axes(n: Vec3) -> (Vec3, Vec3) {
    match (n.x, n.y, n.z) {
        (x, _, _) if x > 0.0 => (Vec3::NEG_Z, Vec3::NEG_Y),
        (x, _, _) if x < 0.0 => (Vec3::Z, Vec3::NEG_Y),
        (_, y, _) if y > 0.0 => (Vec3::X, Vec3::Z),
        (_, y, _) if y < 0.0 => (Vec3::X, Vec3::NEG_Z),
        (_, _, z) if z > 0.0 => (Vec3::X, Vec3::NEG_Y),
        _ => (Vec3::NEG_X, Vec3::NEG_Y),
    }
}

/// `m` without texture coordinates, as the primitive was before it had
/// them: every exact copy of a vertex (same position and normal) welded to
/// its first occurrence and the copies, appended after the originals,
/// dropped. The vertex order of the originals is kept, so what is keyed by
/// vertex index (the Gouraud area-light jitter) is as it was: an
/// untextured object renders byte-identically to one from before UVs.
pub(crate) fn without_uvs(mut m: MeshData) -> MeshData {
    let normals = m.normals.clone().unwrap_or_default();
    let key = |k: usize| {
        let n = normals.get(k).copied().unwrap_or(Vec3::ZERO);
        (
            m.positions[k].to_array().map(f32::to_bits),
            n.to_array().map(f32::to_bits),
        )
    };
    let mut first: HashMap<_, u32> = HashMap::new();
    let remap: Vec<u32> = (0..m.positions.len())
        .map(|k| *first.entry(key(k)).or_insert(k as u32))
        .collect();
    for tri in &mut m.triangles {
        *tri = tri.map(|v| remap[v as usize]);
    }
    let used = m.triangles.iter().flatten().map(|&v| v as usize + 1).max();
    let keep = used.unwrap_or(0);
    m.positions.truncate(keep);
    if let Some(n) = &mut m.normals {
        n.truncate(keep);
    }
    m.uvs.clear();
    m
}
