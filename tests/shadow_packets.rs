//! Shadow-ray packets (`Bvh::occluded_packet`) against single rays
//! (`Bvh::any_hit`) and against every triangle: the same answer per lane,
//! on random segments and on the renderer's kind of packets (the hits of
//! a camera packet toward one light point), whatever the builder.

use glint::camera::Camera;
use glint::film::Region;
use glint::geometry::Geometry;
use glint::primitives::{noisy_icosphere, plane};
use glint::raytrace::wide::occlude::{LANES, OccludeScratch, ShadowPacket};
use glint::raytrace::{self, BuildQuality, Bvh, PreTri, Traversal};
use glint::sampling;
use glint::scene::{Material, Mesh, Scene};
use glint::{Mat4, Vec3};

fn scene() -> Scene {
    let mut s = Scene::default();
    let m = s.add_material(Material::lecture(Vec3::new(0.7, 0.5, 0.3)));
    s.meshes
        .push(Mesh::new("ball", noisy_icosphere(1.2, 14, 0.15, 3), m));
    let tilt = Mat4::from_rotation_x(0.6) * Mat4::from_translation(Vec3::new(0.0, -0.2, 0.0));
    s.meshes
        .push(Mesh::new("floor", plane(4.0, 9), m).with_transform(tilt));
    s.camera = Camera::default();
    s.camera.position = Vec3::new(0.3, 1.5, 4.5);
    s
}

/// Any triangle on the segment: the oracle.
fn brute(g: &Geometry, o: Vec3, d: Vec3, tmax: f32) -> bool {
    (0..g.triangle_count()).any(|t| {
        PreTri::new(g.corners(t))
            .intersect(o, d, 0.0, tmax)
            .is_some()
    })
}

/// Checks every lane of `p` three ways; returns the lanes occluded.
fn check(g: &Geometry, bvh: &Bvh, p: &ShadowPacket, scratch: &mut OccludeScratch) -> u32 {
    let got = bvh.occluded_packet(p, 0.0, scratch);
    assert_eq!(got & !p.active, 0, "an inactive lane answered");
    for l in 0..LANES {
        if p.active >> l & 1 == 0 {
            continue;
        }
        let (o, d) = (p.origin(l), p.dir(l));
        let single = bvh.any_hit(o, d, 0.0, p.tmax[l]);
        assert_eq!(got >> l & 1 == 1, single, "lane {l}: packet vs single");
        assert_eq!(
            single,
            brute(g, o, d, p.tmax[l]),
            "lane {l}: single vs brute"
        );
    }
    got.count_ones()
}

#[test]
fn random_segments_agree_with_single_rays_and_brute_force() {
    let g = Geometry::from_scene(&scene());
    let mut scratch = OccludeScratch::default();
    for q in [BuildQuality::BinnedSah, BuildQuality::Medium] {
        let bvh = Bvh::build(&g, q);
        let (mut occ, mut total) = (0, 0);
        for k in 0..60u64 {
            let mut p = ShadowPacket::default();
            // A mix: some packets share an end point, some are random;
            // some lanes left empty.
            let shared = k % 2 == 0;
            let u = |i: u64, d: u64| sampling::unit_f32(sampling::hash(5, k, i, d)) * 2.0 - 1.0;
            let end = Vec3::new(u(99, 0), 1.0 + u(99, 1).abs() * 3.0, u(99, 2)) * 2.0;
            for l in 0..LANES as u64 {
                if (k + l) % 7 == 3 {
                    continue;
                }
                let o = Vec3::new(u(l, 0), u(l, 1), u(l, 2)) * 2.5;
                let to = if shared {
                    end
                } else {
                    Vec3::new(u(l, 3), u(l, 4), u(l, 5)) * 3.0
                };
                let d = (to - o).length();
                p.set(l as usize, o, (to - o) / d, d);
                total += 1;
            }
            occ += check(&g, &bvh, &p, &mut scratch);
        }
        assert!(occ > total / 10 && occ < total * 9 / 10, "{occ} of {total}");
    }
}

#[test]
fn camera_packet_hits_toward_light_points_agree() {
    let s = scene();
    let g = Geometry::from_scene(&s);
    let bvh = Bvh::build(&g, BuildQuality::default());
    let (w, h) = (48u32, 32u32);
    let hits = raytrace::primary_hits(
        &bvh,
        &s.camera,
        w,
        h,
        Region::full(w, h),
        Traversal::default(),
    );
    let mut scratch = OccludeScratch::default();
    let lights = [
        Vec3::new(2.0, 3.0, 4.0),
        Vec3::new(-2.0, 3.0, 1.0),
        Vec3::new(0.0, 0.2, 0.0),
    ];
    let (mut occ, mut total) = (0, 0);
    for by in (0..h).step_by(8) {
        for bx in (0..w).step_by(8) {
            for &q in &lights {
                let mut p = ShadowPacket::default();
                for j in 0..8 {
                    for i in 0..8 {
                        let Some(hit) = hits[((by + j) * w + bx + i) as usize] else {
                            continue;
                        };
                        let t = hit.tri as usize;
                        let pt = g.blend(&g.positions, t, hit.b1, hit.b2);
                        let ng = g.face_normals[t];
                        // The renderer's offset ray (raytrace::BvhShadows).
                        let to = q - pt;
                        let d = to.length();
                        let l = to / d;
                        let eps = 1e-4 * (1.0 + pt.abs().max_element());
                        let side = if ng.dot(l) >= 0.0 { 1.0 } else { -1.0 };
                        let o = pt + ng * (eps * side);
                        p.set((j * 8 + i) as usize, o, l, d - 2.0 * eps);
                        total += 1;
                    }
                }
                occ += check(&g, &bvh, &p, &mut scratch);
            }
        }
    }
    assert!(
        occ > total / 20 && occ < total * 19 / 20,
        "{occ} of {total}"
    );
}

#[test]
fn empty_packets_and_empty_trees() {
    let g = Geometry::from_scene(&Scene::default());
    let bvh = Bvh::build(&g, BuildQuality::default());
    let mut p = ShadowPacket::default();
    let mut scratch = OccludeScratch::default();
    assert_eq!(bvh.occluded_packet(&p, 0.0, &mut scratch), 0);
    p.set(3, Vec3::ZERO, Vec3::X, 10.0);
    assert_eq!(bvh.occluded_packet(&p, 0.0, &mut scratch), 0);
    let g = Geometry::from_scene(&scene());
    let bvh = Bvh::build(&g, BuildQuality::default());
    p.clear();
    assert_eq!(bvh.occluded_packet(&p, 0.0, &mut scratch), 0);
}
