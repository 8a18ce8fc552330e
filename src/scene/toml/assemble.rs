//! The whole scene from the root table: each section read in turn, then
//! the objects with their materials, built-in primitives and glTF meshes.

use glam::Vec3;

use super::objects::{TRANSFORM_KEYS, read_primitive, read_transform};
use super::reader::{Tbl, resolve};
use super::sections::{read_camera, read_gallery, read_light, read_material, read_render};
use super::shader::read_shader;
use crate::error::Result;
use crate::scene::gltf;
use crate::scene::{Material, Mesh, Scene};

pub(super) fn read_scene(root: &Tbl) -> Result<Scene> {
    root.only(&[
        "render",
        "camera",
        "ambient",
        "lights",
        "materials",
        "objects",
        "gallery",
        "shader",
    ])?;
    let mut scene = Scene::default();
    if let Some(t) = root.sub("render")? {
        scene.render = read_render(&t)?;
    }
    if let Some(t) = root.sub("gallery")? {
        scene.info = read_gallery(&t)?;
    }
    if let Some(t) = root.sub("camera")? {
        scene.camera = read_camera(&t)?;
    }
    if let Some(t) = root.sub("ambient")? {
        t.only(&["intensity"])?;
        scene.ambient = t.intensity("intensity")?.unwrap_or(Vec3::ZERO);
    }
    for t in root.tables("lights")? {
        scene.lights.push(read_light(&t)?);
    }
    if let Some(t) = root.sub("shader")? {
        scene.program = Some(read_shader(&t, scene.lights.len())?);
    }
    let mut names: Vec<String> = Vec::new();
    if let Some(mats) = root.sub("materials")? {
        for (name, _) in mats.table.iter() {
            let t = mats.sub(name)?.expect("iterated keys are present");
            scene.materials.push(read_material(&t, name)?);
            names.push(name.to_string());
        }
    }
    let mut default_material = None;
    for t in root.tables("objects")? {
        let material = match t.string("material")? {
            Some(name) => match names.iter().position(|n| n == name) {
                Some(i) => Some(i),
                None => {
                    let known = if names.is_empty() {
                        "no materials are defined".to_string()
                    } else {
                        format!("defined: {}", names.join(", "))
                    };
                    return Err(t.err(
                        "material",
                        format!("no material named \"{name}\" ({known})"),
                    ));
                }
            },
            None => None,
        };
        let label = t.string("name")?.map(str::to_string);
        match (t.string("mesh")?, t.string("primitive")?) {
            (Some(_), Some(_)) => {
                return Err(t.err(
                    "primitive",
                    "an object has either mesh or primitive, not both",
                ));
            }
            (None, None) => {
                return Err(t.table_err(
                    "an object needs mesh = \"file.glb\" or primitive = \"sphere\" (or icosphere, plane, cube, torus)",
                ));
            }
            (None, Some(kind)) => {
                let data = read_primitive(&t, kind)?;
                let transform = read_transform(&t)?;
                let material = material.unwrap_or_else(|| {
                    *default_material.get_or_insert_with(|| scene.add_material(Material::default()))
                });
                scene.meshes.push(Mesh {
                    name: label.unwrap_or_else(|| t.name.clone()),
                    data,
                    transform,
                    material,
                });
            }
            (Some(file), None) => {
                let mut allowed = vec!["mesh", "material", "name"];
                allowed.extend_from_slice(TRANSFORM_KEYS);
                t.only(&allowed)?;
                let transform = read_transform(&t)?;
                let path = resolve(root.cx.file, file);
                let model = gltf::load(&path, &root.cx.options.gltf)
                    .map_err(|e| t.err("mesh", e.to_string()))?;
                for w in &model.warnings {
                    root.cx.warnings.borrow_mut().push(w.clone());
                }
                if model.meshes.is_empty() {
                    t.warn("mesh", format!("{} holds no triangles", path.display()));
                }
                let base = scene.materials.len();
                if material.is_none() {
                    scene.materials.extend(model.materials.iter().cloned());
                }
                for m in model.meshes {
                    let mat = match material {
                        Some(i) => i,
                        None => base + m.material,
                    };
                    scene.meshes.push(Mesh {
                        name: match &label {
                            Some(l) => format!("{l}/{}", m.name),
                            None => m.name,
                        },
                        data: m.data,
                        transform: transform * m.transform,
                        material: mat,
                    });
                }
            }
        }
    }
    if scene.meshes.is_empty() {
        root.cx.warnings.borrow_mut().push(format!(
            "{}: the scene has no objects: only the background will be rendered",
            root.cx.file.display()
        ));
    }
    if scene.lights.is_empty() {
        root.cx.warnings.borrow_mut().push(format!(
            "{}: the scene has no lights: only the ambient term will light it",
            root.cx.file.display()
        ));
    }
    Ok(scene)
}
