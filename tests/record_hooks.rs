//! What later work derives from a visibility record instead of storing it:
//! the screen-space derivatives of its barycentrics (texture LOD, GLSL
//! `dFdx`/`dFdy`) from the camera's film map and the triangle's plane, and
//! the side of the surface the viewer is on. Checked against a hand
//! computation, against the ray tracer's own hits and against the
//! rasterizer's independent (window-space, f64) interpolation.

use glint::camera::{Camera, FilmSample};
use glint::geometry::Geometry;
use glint::prelude::*;
use glint::raster::vertex::{Vertices, hit_at, triangle_corners};
use glint::raytrace::{BuildQuality, Bvh};
use glint::scene::MeshData;
use glint::shading::{BaryDerivatives, SurfacePoint, plane_barycentrics};

fn one_triangle(corners: [Vec3; 3]) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(Material::default());
    let data = MeshData {
        positions: corners.to_vec(),
        normals: None,
        triangles: vec![[0, 1, 2]],
    };
    scene.meshes.push(Mesh::new("tri", data, m));
    scene
}

#[test]
fn a_plane_facing_the_camera_has_the_hand_computed_derivatives() {
    // Eye at z = 4 looking at the z = 0 plane, fov 90° over 100 pixels: a
    // pixel spans 2·4·tan(45°)/100 = 0.08 world units there. b1 grows along
    // corner 1 - corner 0 = (2, 0, 0), b2 along (0, 2, 0) (up, while film y
    // runs down).
    let camera = Camera {
        fov_y: 90.0,
        ..Camera::default()
    };
    let film = camera.film(100, 100);
    let corners = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ];
    for (sx, sy) in [(50.5, 50.5), (10.25, 80.75), (99.0, 3.0)] {
        let d = BaryDerivatives::at(&film, corners, sx, sy).unwrap();
        let close = |a: f32, b: f32| (a - b).abs() < 2e-6;
        assert!(
            close(d.dx.x, 0.04) && close(d.dx.y, 0.0),
            "{sx},{sy}: {d:?}"
        );
        assert!(
            close(d.dy.x, 0.0) && close(d.dy.y, -0.04),
            "{sx},{sy}: {d:?}"
        );
    }
    // Edge-on: no derivative.
    let edge_on = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 0.0, 1.0)];
    let top = Camera {
        position: Vec3::new(0.0, 0.0, 4.0),
        ..Camera::default()
    };
    assert!(BaryDerivatives::at(&top.film(10, 10), edge_on, 5.0, 5.0).is_none());
}

#[test]
fn derivatives_match_the_ray_tracer_and_the_rasterizer() {
    // A tilted triangle seen at an angle.
    let corners = [
        Vec3::new(-1.2, -0.8, -0.5),
        Vec3::new(1.4, -0.6, 0.4),
        Vec3::new(-0.3, 1.1, -1.2),
    ];
    let mut scene = one_triangle(corners);
    scene.camera = Camera {
        position: Vec3::new(0.7, 0.4, 3.5),
        target: Vec3::new(0.0, 0.1, -0.2),
        fov_y: 50.0,
        ..Camera::default()
    };
    let (w, h) = (160, 120);
    let film = scene.camera.film(w, h);
    let g = Geometry::from_scene(&scene);
    let bvh = Bvh::build(&g, BuildQuality::Medium);
    let verts = Vertices::transform(&g, &film);
    let raster_corners = triangle_corners(0, &g, &verts);
    let raster = |sx: f32, sy: f32| {
        let at = FilmSample {
            x: sx as u32,
            y: sy as u32,
            index: 0,
            sx,
            sy,
        };
        let r = hit_at(&raster_corners, 0, at);
        glam::Vec2::new(r.b1, r.b2)
    };
    let mut checked = 0;
    for j in (0..h).step_by(7) {
        for i in (0..w).step_by(7) {
            let (sx, sy) = (i as f32 + 0.5, j as f32 + 0.25);
            let ray = film.ray(sx, sy);
            let Some(hit) = bvh.closest(ray.origin, ray.dir, film.near(), film.far()) else {
                continue;
            };
            checked += 1;
            // At the record's own film position the plane gives the ray
            // tracer's very barycentrics (the same arithmetic).
            let here = plane_barycentrics(&film, corners, sx, sy).unwrap();
            assert_eq!((here.x, here.y), (hit.b1, hit.b2), "({sx}, {sy})");
            // The derivatives are the rasterizer's forward differences.
            let d = BaryDerivatives::at(&film, corners, sx, sy).unwrap();
            let dx = raster(sx + 1.0, sy) - raster(sx, sy);
            let dy = raster(sx, sy + 1.0) - raster(sx, sy);
            assert!(
                (d.dx - dx).abs().max_element() < 2e-5,
                "({sx}, {sy}): {d:?} vs {dx} {dy}"
            );
            assert!(
                (d.dy - dy).abs().max_element() < 2e-5,
                "({sx}, {sy}): {d:?} vs {dx} {dy}"
            );
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn faces_viewer_is_the_side_of_the_geometric_normal() {
    let point = |ng: Vec3, v: Vec3| SurfacePoint {
        p: Vec3::ZERO,
        n: ng,
        ng,
        v,
    };
    assert!(point(Vec3::Z, Vec3::new(0.0, 0.6, 0.8)).faces_viewer());
    assert!(!point(Vec3::Z, Vec3::new(0.0, 0.6, -0.8)).faces_viewer());
    // Grazing counts as facing (ng·V = 0).
    assert!(point(Vec3::Z, Vec3::X).faces_viewer());
}
