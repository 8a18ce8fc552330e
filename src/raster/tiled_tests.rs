//! Tests of the tiled rasterizer (src/raster/tiled.rs).

use super::*;
use crate::pass::ShadingPass;
use crate::progress::NoProgress;
use crate::scene::primitives;
use crate::scene::{Light, Material, Mesh, Scene};
use crate::settings::{AreaSampling, ShadingModel};
use crate::shading::{Lighting, Shader};
use glam::Vec3;

/// `scene` at `w` × `h`, `spp` samples, in at most `max` tiles.
fn render_in_tiles(scene: &Scene, w: u32, h: u32, spp: u32, max: u32) -> Image {
    let g = Geometry::from_scene(scene);
    let region = Region::full(w, h);
    let film = scene.camera.film(w, h);
    let verts = Vertices::transform(&g, &film);
    let binned = Binned::new(&g, &verts, &film, region, spp, max);
    let lighting = Lighting {
        lights: &scene.lights,
        ambient: scene.ambient,
        viewer: scene.camera.viewer(),
        sampling: AreaSampling::Grid,
        seed: 0,
    };
    let shader = Shader::new(&g, &scene.materials, lighting, ShadingModel::Phong, false);
    let pattern = crate::camera::SamplePattern::new(spp, 0);
    let pass = ShadingPass::new(shader, film, pattern, Vec3::ZERO, false);
    let mut image = Image::new(w, h, region, Vec3::ZERO, false);
    render(
        &binned,
        &verts,
        &Job::new(&pass, region, &NoProgress),
        &mut image,
    );
    image
}

#[test]
fn large_tiles_give_the_same_image() {
    let mut scene = Scene::default();
    let m = scene.add_material(Material::lecture(Vec3::new(0.8, 0.5, 0.2)));
    scene
        .meshes
        .push(Mesh::new("ball", primitives::icosphere(1.2, 3), m));
    scene
        .lights
        .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
    let region = Region::full(300, 200);
    let grid = |max| Grid::new(Target::new(region, 1), max).tile;
    assert_eq!(
        (grid(MAX_TILES), grid(6), grid(2), grid(1)),
        (64, 128, 256, 256)
    );
    for spp in [1, 2] {
        let r = |max| render_in_tiles(&scene, 300, 200, spp, max);
        let small = r(MAX_TILES);
        assert_eq!(small, r(6));
        assert_eq!(small, r(1));
    }
}
