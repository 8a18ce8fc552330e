//! The whole scene from the root table: each section read in turn, then
//! the objects with their materials, built-in primitives and glTF meshes.

use std::collections::HashMap;
use std::path::PathBuf;

use glam::Vec3;

use super::objects::{Primitive, TRANSFORM_KEYS, read_primitive, read_transform};
use super::reader::{Tbl, resolve};
use super::sections::{read_camera, read_gallery, read_light, read_material, read_render};
use super::shader::{read_shader, shader_key_err};
use super::textured::read_textures;
use crate::error::Result;
use crate::limits::{
    MAX_LIGHTS, MAX_MESHES, MAX_OBJECTS, PEAK_BYTES_PER_TRIANGLE, available_memory,
};
use crate::scene::AttributeNeeds;
use crate::scene::gltf;
use crate::scene::primitive_uvs::without_uvs;
use crate::scene::tangent_frames::ensure_tangents;
use crate::scene::texture_table::{TextureTable, default_budget};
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
    let lights = root.tables("lights")?;
    if lights.len() > MAX_LIGHTS {
        return Err(root.err(
            "lights",
            format!(
                "the scene has {} lights, over the limit of {MAX_LIGHTS}",
                lights.len()
            ),
        ));
    }
    for t in lights {
        scene.lights.push(read_light(&t)?);
    }
    let mut textures = TextureTable::new(default_budget(root.cx.options.max_texture_bytes));
    if let Some(t) = root.sub("shader")? {
        scene.program = Some(read_shader(&t, scene.lights.len(), &mut textures)?);
    }
    let mut names: HashMap<String, usize> = HashMap::new();
    let mut listed: Vec<String> = Vec::new();
    if let Some(mats) = root.sub("materials")? {
        for (name, _) in mats.table.iter() {
            let t = mats.sub(name)?.expect("iterated keys are present");
            let mut material = read_material(&t, name)?;
            let inputs = read_textures(&t, &mut material, t.get("ks").is_some(), &mut textures)?;
            names.insert(name.to_string(), scene.materials.len());
            scene.add_material_with(material, inputs);
            listed.push(name.to_string());
        }
    }
    let tables = root.tables("objects")?;
    if tables.len() > MAX_OBJECTS {
        return Err(root.err(
            "objects",
            format!(
                "the scene has {} objects, over the limit of {MAX_OBJECTS}",
                tables.len()
            ),
        ));
    }
    // Pass 1: every object read, every primitive's triangles counted
    // (none generated) against the scene's budget.
    let limit = root.cx.options.max_primitive_triangles as u64;
    let mut objects = Vec::with_capacity(tables.len());
    for t in &tables {
        let material = match t.string("material")? {
            Some(name) => match names.get(name) {
                Some(&i) => Some(i),
                None => {
                    let known = if listed.is_empty() {
                        "no materials are defined".to_string()
                    } else {
                        format!("defined: {}", listed.join(", "))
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
        let shape = match (t.string("mesh")?, t.string("primitive")?) {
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
                let primitive = read_primitive(t, kind)?;
                let (tris, key) = primitive.triangles();
                let total = root.cx.triangles.get() + tris;
                if total > limit {
                    let what = if total == tris {
                        format!("would make {tris} triangles")
                    } else {
                        format!("would bring the scene's primitives to {total} triangles")
                    };
                    return Err(t.err(key, format!("{what}, over the limit of {limit}")));
                }
                root.cx.triangles.set(total);
                Shape::Primitive(primitive)
            }
            (Some(file), None) => {
                let mut allowed = vec!["mesh", "material", "name"];
                allowed.extend_from_slice(TRANSFORM_KEYS);
                t.only(&allowed)?;
                Shape::Mesh(resolve(root.cx.file, file))
            }
        };
        let transform = read_transform(t)?;
        objects.push((material, label, shape, transform));
    }
    check_memory_for(root, root.cx.triangles.get())?;
    // Pass 2: the glTF models, each within what the budget has left.
    // What the scene's program reads from every mesh (TEXCOORD sets,
    // COLOR_0), loaded beside what the meshes' materials read.
    let program_needs = scene
        .program
        .as_ref()
        .map_or_else(AttributeNeeds::default, |p| p.attribute_needs());
    let mut models = Vec::new();
    for (t, (material, _, shape, _)) in tables.iter().zip(&objects) {
        let Shape::Mesh(path) = shape else {
            models.push(None);
            continue;
        };
        let options = &root.cx.options.gltf;
        // The scene's material, when the object names one, replaces the
        // model's own (whose textures are then not loaded).
        let scene_material = material.map(|i| scene.inputs(i).clone());
        let over = scene_material.as_ref();
        let model = match crate::scene::embedded_file(root.cx.options.embedded, path) {
            Some(bytes) => {
                gltf::load_bytes_with(bytes, path, options, &mut textures, over, program_needs)
            }
            None => gltf::load_with(path, options, &mut textures, over, program_needs),
        }
        .map_err(|e| t.err("mesh", e.to_string()))?;
        let tris: u64 = model
            .meshes
            .iter()
            .map(|m| m.data.triangle_count() as u64)
            .sum();
        let total = root.cx.triangles.get() + tris;
        if total > limit {
            return Err(t.err(
                "mesh",
                format!(
                    "{}: its {tris} triangles bring the scene to {total}, over the limit of {limit}",
                    path.display()
                ),
            ));
        }
        root.cx.triangles.set(total);
        check_memory_for(root, total)?;
        for w in &model.warnings {
            root.cx.warnings.borrow_mut().push(w.clone());
        }
        if model.meshes.is_empty() {
            t.warn("mesh", format!("{} holds no triangles", path.display()));
        }
        models.push(Some(model));
        let meshes: usize = models.iter().flatten().map(|m| m.meshes.len()).sum();
        if meshes > MAX_MESHES {
            return Err(t.err(
                "mesh",
                format!(
                    "the scene's glTF models hold {meshes} meshes, over the limit of {MAX_MESHES}"
                ),
            ));
        }
    }
    // Pass 3: the meshes, in the objects' order.
    let mut default_material = None;
    for ((t, (material, label, shape, transform)), model) in tables.iter().zip(objects).zip(models)
    {
        match (shape, model) {
            (Shape::Primitive(primitive), _) => {
                let material = material.unwrap_or_else(|| {
                    *default_material.get_or_insert_with(|| scene.add_material(Material::default()))
                });
                let mut data = primitive.generate();
                let needs = scene
                    .inputs(material)
                    .attribute_needs()
                    .union(program_needs);
                if needs.tangents {
                    ensure_tangents(&mut data).map_err(|e| t.err("primitive", e))?;
                } else if needs.uv_sets == 0 {
                    data = without_uvs(data);
                }
                scene.meshes.push(Mesh {
                    name: label.unwrap_or_else(|| t.name.clone()),
                    data,
                    transform,
                    material,
                });
            }
            (Shape::Mesh(_), Some(model)) => {
                let base = scene.materials.len();
                if material.is_none() {
                    for (m, inputs) in model.materials.iter().zip(&model.material_inputs) {
                        scene.add_material_with(m.clone(), inputs.clone());
                    }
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
            (Shape::Mesh(_), None) => unreachable!("every mesh was loaded"),
        }
    }
    scene.textures = textures.into_textures();
    if let Some((key, why)) = scene
        .program
        .as_ref()
        .and_then(|p| p.first_unfed(&scene.meshes))
    {
        let shader = root
            .sub("shader")?
            .expect("a scene with a program has [shader]");
        return Err(shader_key_err(&shader, &key, why));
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

/// What an object is made of.
enum Shape {
    Primitive(Primitive),
    Mesh(PathBuf),
}

/// Refuses a scene whose triangles alone would not fit the memory
/// available, before they are made.
fn check_memory_for(root: &Tbl, triangles: u64) -> Result<()> {
    let need = triangles.saturating_mul(PEAK_BYTES_PER_TRIANGLE);
    if let Some(free) = available_memory().filter(|&free| need > free) {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        return Err(root.err(
            "objects",
            format!(
                "the scene has {triangles} triangles: rendering them needs about {:.1} GiB at peak \
                 ({PEAK_BYTES_PER_TRIANGLE} bytes per triangle), but only {:.1} GiB of memory is available",
                gib(need),
                gib(free)
            ),
        ));
    }
    Ok(())
}
