//! The TOML scene loader, strict: an unknown key, a wrong type or a bad
//! value is an error naming the file, the line and the key.
//!
//! The keys are those of the scene-format spec plus a few extensions, all
//! documented in the README ("Scene format"). Paths inside a scene are
//! relative to the scene file.

use std::cell::RefCell;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec3};
use toml_edit::{ImDocument, Item, Key, TableLike, Value};

use super::gltf::{self, GltfOptions};
use super::{Light, LightKind, Material, Mesh, Scene, SceneInfo};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::limits::{
    MAX_LIGHT_SAMPLES, MAX_PIXELS, MAX_SCENE_BYTES, MAX_SCENE_TRIANGLES, MAX_SIDE, MAX_SPP,
};
use crate::primitives;
use crate::settings::{AreaSampling, RenderSettings, SceneRender, ShadingModel};

/// A loaded scene and the warnings its loading raised (each naming its
/// file, line and key).
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Problems that did not stop loading.
    pub warnings: Vec<String>,
}

/// Options of scene loading.
#[derive(Debug, Clone, Copy)]
pub struct LoadOptions {
    /// Let glTF models read buffers outside their own folder.
    pub gltf: GltfOptions,
    /// Most triangles a built-in primitive may have (checked before it is
    /// generated); [`MAX_SCENE_TRIANGLES`] by default.
    pub max_primitive_triangles: usize,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            gltf: GltfOptions::default(),
            max_primitive_triangles: MAX_SCENE_TRIANGLES,
        }
    }
}

/// Reads and parses the scene file at `path`.
pub fn load(path: &Path, options: LoadOptions) -> Result<Loaded> {
    let bytes = super::read_input_file(path, MAX_SCENE_BYTES, "scene file")?;
    let text = String::from_utf8(bytes).map_err(|e| {
        Error::input(
            path,
            None,
            "",
            format!(
                "not a text file: invalid UTF-8 at byte {}",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    parse(&text, path, options)
}

/// Parses scene text; `path` names it in messages and anchors relative paths.
pub fn parse(text: &str, path: &Path, options: LoadOptions) -> Result<Loaded> {
    let doc = ImDocument::parse(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        let msg = e
            .message()
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ");
        Error::input(path, line, "", format!("TOML syntax error: {msg}"))
    })?;
    let cx = Cx {
        file: path,
        text,
        warnings: RefCell::new(Vec::new()),
        options,
    };
    let root = Tbl {
        cx: &cx,
        name: String::new(),
        table: doc.as_table(),
        span: None,
    };
    let scene = read_scene(&root)?;
    Ok(Loaded {
        scene,
        warnings: cx.warnings.into_inner(),
    })
}

fn line_of(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

struct Cx<'a> {
    file: &'a Path,
    text: &'a str,
    warnings: RefCell<Vec<String>>,
    options: LoadOptions,
}

/// A table being read, with its dotted name for messages.
struct Tbl<'a> {
    cx: &'a Cx<'a>,
    name: String,
    table: &'a dyn TableLike,
    span: Option<Range<usize>>,
}

fn describe(item: &Item) -> String {
    match item {
        Item::None => "nothing".into(),
        Item::Table(_) => "a table".into(),
        Item::ArrayOfTables(_) => "an array of tables".into(),
        Item::Value(v) => match v {
            Value::String(s) => format!("the string {:?}", s.value()),
            Value::Integer(i) => format!("the integer {}", i.value()),
            Value::Float(f) => format!("the float {}", f.value()),
            Value::Boolean(b) => format!("the boolean {}", b.value()),
            Value::Datetime(_) => "a date-time".into(),
            Value::Array(a) => format!("an array of {} items", a.len()),
            Value::InlineTable(_) => "an inline table".into(),
        },
    }
}

impl<'a> Tbl<'a> {
    fn key_path(&self, key: &str) -> String {
        if self.name.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.name)
        }
    }

    fn line_of_key(&self, key: &str) -> Option<usize> {
        let span = self
            .table
            .key(key)
            .and_then(Key::span)
            .or_else(|| self.table.get(key).and_then(Item::span))
            .or_else(|| self.span.clone());
        span.map(|s| line_of(self.cx.text, s.start))
    }

    fn err(&self, key: &str, msg: impl Into<String>) -> Error {
        Error::input(self.cx.file, self.line_of_key(key), self.key_path(key), msg)
    }

    fn table_err(&self, msg: impl Into<String>) -> Error {
        let line = self.span.clone().map(|s| line_of(self.cx.text, s.start));
        Error::input(self.cx.file, line, self.name.clone(), msg)
    }

    fn warn(&self, key: &str, msg: impl AsRef<str>) {
        let at = match self.line_of_key(key) {
            Some(l) => format!("{}:{l}", self.cx.file.display()),
            None => self.cx.file.display().to_string(),
        };
        self.cx.warnings.borrow_mut().push(format!(
            "{at}: {}: {}",
            self.key_path(key),
            msg.as_ref()
        ));
    }

    /// Refuses every key not in `allowed`.
    fn only(&self, allowed: &[&str]) -> Result<()> {
        for (key, _) in self.table.iter() {
            if !allowed.contains(&key) {
                let mut list = allowed.to_vec();
                list.sort_unstable();
                return Err(self.err(
                    key,
                    format!("unknown key (allowed here: {})", list.join(", ")),
                ));
            }
        }
        Ok(())
    }

    fn get(&self, key: &str) -> Option<&'a Item> {
        self.table.get(key).filter(|i| !i.is_none())
    }

    fn number(&self, key: &str) -> Result<Option<f32>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let v = match item.as_value() {
            Some(Value::Float(f)) => *f.value(),
            Some(Value::Integer(i)) => *i.value() as f64,
            _ => {
                return Err(self.err(key, format!("expected a number, found {}", describe(item))));
            }
        };
        if !v.is_finite() {
            return Err(self.err(key, format!("must be a finite number, found {v}")));
        }
        if v.abs() > f32::MAX as f64 {
            return Err(self.err(key, format!("{v} is too large for a 32-bit float")));
        }
        Ok(Some(v as f32))
    }

    fn positive(&self, key: &str) -> Result<Option<f32>> {
        match self.number(key)? {
            Some(v) if v <= 0.0 => Err(self.err(key, format!("must be greater than 0, found {v}"))),
            v => Ok(v),
        }
    }

    fn integer(&self, key: &str, range: Range<i64>) -> Result<Option<u32>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let Some(v) = item.as_integer() else {
            return Err(self.err(
                key,
                format!("expected an integer, found {}", describe(item)),
            ));
        };
        if !range.contains(&v) {
            return Err(self.err(
                key,
                format!(
                    "{v} is out of range: it must be in {}..={}",
                    range.start,
                    range.end - 1
                ),
            ));
        }
        Ok(Some(v as u32))
    }

    fn boolean(&self, key: &str) -> Result<Option<bool>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        item.as_bool().map(Some).ok_or_else(|| {
            self.err(
                key,
                format!("expected true or false, found {}", describe(item)),
            )
        })
    }

    fn string(&self, key: &str) -> Result<Option<&'a str>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        item.as_str()
            .map(Some)
            .ok_or_else(|| self.err(key, format!("expected a string, found {}", describe(item))))
    }

    fn vec3(&self, key: &str) -> Result<Option<Vec3>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let bad = || {
            self.err(
                key,
                format!("expected an array of 3 numbers, found {}", describe(item)),
            )
        };
        let Some(arr) = item.as_array() else {
            return Err(bad());
        };
        if arr.len() != 3 {
            return Err(bad());
        }
        let mut out = [0.0f32; 3];
        for (k, v) in arr.iter().enumerate() {
            let x = match v {
                Value::Float(f) => *f.value(),
                Value::Integer(i) => *i.value() as f64,
                other => {
                    return Err(self.err(
                        key,
                        format!(
                            "element {k} must be a number, found {}",
                            describe(&Item::Value(other.clone()))
                        ),
                    ));
                }
            };
            if !x.is_finite() || x.abs() > f32::MAX as f64 {
                return Err(self.err(
                    key,
                    format!("element {k} must be a finite number, found {x}"),
                ));
            }
            out[k] = x as f32;
        }
        Ok(Some(Vec3::from(out)))
    }

    /// A direction: non-zero; returned normalized.
    fn direction(&self, key: &str) -> Result<Option<Vec3>> {
        match self.vec3(key)? {
            Some(v) if v.length_squared() == 0.0 || !v.length_squared().is_normal() => {
                Err(self.err(key, "must be a non-zero vector"))
            }
            Some(v) => Ok(Some(v.normalize())),
            None => Ok(None),
        }
    }

    /// A reflectivity: warns when a channel is outside [0, 1].
    fn coefficient(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3(key)?;
        if let Some(c) = v.filter(|c| c.min_element() < 0.0 || c.max_element() > 1.0) {
            self.warn(
                key,
                format!("[{}, {}, {}] has a channel outside [0, 1]", c.x, c.y, c.z),
            );
        }
        Ok(v)
    }

    /// An intensity: warns when a channel is negative.
    fn intensity(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3(key)?;
        if v.is_some_and(|c| c.min_element() < 0.0) {
            self.warn(key, "has a negative channel");
        }
        Ok(v)
    }

    fn sub(&self, key: &str) -> Result<Option<Tbl<'a>>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        match item.as_table_like() {
            Some(table) => Ok(Some(Tbl {
                cx: self.cx,
                name: self.key_path(key),
                table,
                span: item
                    .span()
                    .or_else(|| self.table.key(key).and_then(Key::span)),
            })),
            None => Err(self.err(key, format!("expected a table, found {}", describe(item)))),
        }
    }

    /// An array of tables (`[[key]]` or `key = [{..}, ..]`).
    fn tables(&self, key: &str) -> Result<Vec<Tbl<'a>>> {
        let Some(item) = self.get(key) else {
            return Ok(Vec::new());
        };
        let name = |k: usize| format!("{}[{k}]", self.key_path(key));
        match item {
            Item::ArrayOfTables(arr) => Ok(arr
                .iter()
                .enumerate()
                .map(|(k, t)| Tbl {
                    cx: self.cx,
                    name: name(k),
                    table: t,
                    span: t.span(),
                })
                .collect()),
            Item::Value(Value::Array(arr)) => arr
                .iter()
                .enumerate()
                .map(|(k, v)| match v {
                    Value::InlineTable(t) => Ok(Tbl {
                        cx: self.cx,
                        name: name(k),
                        table: t,
                        span: t.span(),
                    }),
                    _ => Err(self.err(key, format!("element {k} must be a table"))),
                })
                .collect(),
            _ => Err(self.err(
                key,
                format!(
                    "expected an array of tables ([[{key}]]), found {}",
                    describe(item)
                ),
            )),
        }
    }
}

const RENDER_KEYS: &[&str] = &[
    "area_sampling",
    "width",
    "height",
    "shading",
    "spp",
    "background",
    "shadows",
    "seed",
];

fn read_render(t: &Tbl) -> Result<SceneRender> {
    t.only(RENDER_KEYS)?;
    let mut s = SceneRender {
        width: t.integer("width", 1..MAX_SIDE as i64 + 1)?,
        height: t.integer("height", 1..MAX_SIDE as i64 + 1)?,
        ..SceneRender::default()
    };
    let d = RenderSettings::default();
    let (w, h) = (s.width.unwrap_or(d.width), s.height.unwrap_or(d.height));
    if w as u64 * h as u64 > MAX_PIXELS {
        return Err(t.err(
            "height",
            format!("{w}×{h} is over the limit of {MAX_PIXELS} pixels (2^28)"),
        ));
    }
    if let Some(name) = t.string("shading")? {
        s.shading = Some(
            name.parse::<ShadingModel>()
                .map_err(|e| t.err("shading", e))?,
        );
    }
    s.spp = t.integer("spp", 1..MAX_SPP as i64 + 1)?;
    s.background = t.vec3("background")?;
    s.shadows = t.boolean("shadows")?;
    if let Some(name) = t.string("area_sampling")? {
        s.area_sampling = Some(
            name.parse::<AreaSampling>()
                .map_err(|e| t.err("area_sampling", e))?,
        );
    }
    if let Some(item) = t.get("seed") {
        match item.as_integer() {
            Some(v) if v >= 0 => s.seed = Some(v as u64),
            _ => {
                return Err(t.err(
                    "seed",
                    format!("expected a non-negative integer, found {}", describe(item)),
                ));
            }
        }
    }
    Ok(s)
}

fn read_gallery(t: &Tbl) -> Result<SceneInfo> {
    t.only(&["title", "slide", "caption", "models", "readme"])?;
    let mut models = Vec::new();
    if let Some(item) = t.get("models") {
        let arr = item.as_array().ok_or_else(|| {
            t.err(
                "models",
                format!(
                    "expected an array of shading model names, found {}",
                    describe(item)
                ),
            )
        })?;
        for v in arr.iter() {
            let name = v
                .as_str()
                .ok_or_else(|| t.err("models", "every element must be a shading model name"))?;
            models.push(
                name.parse::<ShadingModel>()
                    .map_err(|e| t.err("models", e))?,
            );
        }
    }
    Ok(SceneInfo {
        title: t.string("title")?.map(str::to_string),
        slide: t.string("slide")?.map(str::to_string),
        caption: t.string("caption")?.map(str::to_string),
        models,
        readme: t.boolean("readme")?.unwrap_or(false),
    })
}

fn read_camera(t: &Tbl) -> Result<Camera> {
    t.only(&["position", "target", "up", "fov_y", "near", "far"])?;
    let d = Camera::default();
    let cam = Camera {
        position: t.vec3("position")?.unwrap_or(d.position),
        target: t.vec3("target")?.unwrap_or(d.target),
        up: t.direction("up")?.unwrap_or(d.up),
        fov_y: t.number("fov_y")?.unwrap_or(d.fov_y),
        near: t.number("near")?.unwrap_or(d.near),
        far: t.number("far")?.unwrap_or(d.far),
    };
    let view = cam.target - cam.position;
    if view.length_squared() == 0.0 || !view.length_squared().is_normal() {
        return Err(t.err(
            "target",
            "equals the camera position: there is no view direction",
        ));
    }
    if view.normalize().cross(cam.up).length() < 1e-6 {
        return Err(t.err(
            "up",
            "is parallel to the view direction (target - position)",
        ));
    }
    if !(cam.fov_y > 0.0 && cam.fov_y < 180.0) {
        return Err(t.err(
            "fov_y",
            format!(
                "must lie strictly between 0 and 180 degrees, found {}",
                cam.fov_y
            ),
        ));
    }
    if cam.near <= 0.0 {
        return Err(t.err(
            "near",
            format!("must be greater than 0, found {}", cam.near),
        ));
    }
    if cam.near >= cam.far {
        return Err(t.err(
            "far",
            format!(
                "must be greater than near ({}), found {}",
                cam.near, cam.far
            ),
        ));
    }
    Ok(cam)
}

fn read_light(t: &Tbl) -> Result<Light> {
    let Some(kind) = t.string("type")? else {
        return Err(t.table_err("a light needs a type: \"directional\", \"point\" or \"area\""));
    };
    let common = ["type", "diffuse", "specular"];
    let kind = match kind {
        "directional" => {
            t.only(&[&common[..], &["direction"]].concat())?;
            let direction = t
                .direction("direction")?
                .ok_or_else(|| t.table_err("a directional light needs a direction"))?;
            LightKind::Directional { direction }
        }
        "point" => {
            t.only(&[&common[..], &["position", "attenuation"]].concat())?;
            let position = t
                .vec3("position")?
                .ok_or_else(|| t.table_err("a point light needs a position"))?;
            LightKind::Point { position }
        }
        "area" => {
            t.only(
                &[
                    &common[..],
                    &["center", "edge_u", "edge_v", "samples", "attenuation"],
                ]
                .concat(),
            )?;
            let need = |k: &str| {
                t.vec3(k)?
                    .ok_or_else(|| t.table_err(format!("an area light needs {k}")))
            };
            let center = need("center")?;
            let edge_u = need("edge_u")?;
            let edge_v = need("edge_v")?;
            let area = edge_u.cross(edge_v).length();
            if !area.is_normal() {
                return Err(t.err(
                    "edge_v",
                    "the rectangle has zero area: edge_u and edge_v must be non-zero and not parallel",
                ));
            }
            let samples = t
                .integer("samples", 1..MAX_LIGHT_SAMPLES as i64 + 1)?
                .unwrap_or(16);
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            }
        }
        other => {
            return Err(t.err(
                "type",
                format!("unknown light type \"{other}\" (expected \"directional\", \"point\" or \"area\")"),
            ));
        }
    };
    let diffuse = t.intensity("diffuse")?.unwrap_or(Vec3::ONE);
    let specular = t.intensity("specular")?.unwrap_or(diffuse);
    let attenuation = match t.vec3("attenuation")? {
        Some(a) if a.min_element() < 0.0 || a.max_element() <= 0.0 => {
            return Err(t.err(
                "attenuation",
                "must be [constant, linear, quadratic], none negative and not all zero",
            ));
        }
        Some(a) => Some(a.to_array()),
        None => None,
    };
    Ok(Light {
        kind,
        diffuse,
        specular,
        attenuation,
    })
}

fn read_material(t: &Tbl, name: &str) -> Result<Material> {
    t.only(&["ka", "kd", "ks", "shininess"])?;
    let d = Material::default();
    let kd = t.coefficient("kd")?.unwrap_or(d.kd);
    Ok(Material {
        name: name.to_string(),
        ka: t.coefficient("ka")?.unwrap_or(kd),
        kd,
        ks: t.coefficient("ks")?.unwrap_or(d.ks),
        shininess: t.positive("shininess")?.unwrap_or(d.shininess),
    })
}

const TRANSFORM_KEYS: &[&str] = &["translation", "rotation_axis", "rotation_degrees", "scale"];

fn read_transform(t: &Tbl) -> Result<Mat4> {
    let translation = t.vec3("translation")?.unwrap_or(Vec3::ZERO);
    let axis = t.direction("rotation_axis")?.unwrap_or(Vec3::Y);
    let degrees = t.number("rotation_degrees")?.unwrap_or(0.0);
    let scale = t.vec3("scale")?.unwrap_or(Vec3::ONE);
    if scale.x * scale.y * scale.z == 0.0 {
        return Err(t.err(
            "scale",
            "must not have a zero component (the mesh would be flat)",
        ));
    }
    Ok(Mat4::from_scale_rotation_translation(
        scale,
        Quat::from_axis_angle(axis, degrees.to_radians()),
        translation,
    ))
}

/// Primitive names and the size keys each takes.
const PRIMITIVES: &[(&str, &[&str])] = &[
    ("sphere", &["radius", "segments", "rings"]),
    ("icosphere", &["radius", "subdivisions"]),
    ("plane", &["size", "subdivisions"]),
    ("cube", &["size"]),
    ("torus", &["radius", "tube_radius", "segments", "sides"]),
];

fn read_primitive(t: &Tbl, name: &str) -> Result<super::MeshData> {
    let Some((_, keys)) = PRIMITIVES.iter().find(|(n, _)| *n == name) else {
        let names: Vec<_> = PRIMITIVES.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        return Err(t.err(
            "primitive",
            format!(
                "unknown primitive \"{name}\" (expected one of {})",
                names.join(", ")
            ),
        ));
    };
    let mut allowed = vec!["primitive", "material", "name"];
    allowed.extend_from_slice(TRANSFORM_KEYS);
    allowed.extend_from_slice(keys);
    t.only(&allowed)?;
    let radius = t.positive("radius")?.unwrap_or(1.0);
    let size = t.positive("size")?.unwrap_or(2.0);
    let count = |k: &str, default: u32, max: u32| -> Result<u32> {
        Ok(t.integer(k, 0..max as i64 + 1)?.unwrap_or(default))
    };
    // Count the triangles before generating any, against the budget.
    let budget = |key: &str, tris: u64| -> Result<()> {
        let limit = t.cx.options.max_primitive_triangles;
        if tris > limit as u64 {
            return Err(t.err(
                key,
                format!("would make {tris} triangles, over the limit of {limit}"),
            ));
        }
        Ok(())
    };
    Ok(match name {
        "sphere" => {
            let segments = count("segments", 32, 1 << 16)?.max(3);
            let rings = count("rings", 16, 1 << 16)?.max(2);
            budget("rings", 2 * segments as u64 * (rings as u64 - 1))?;
            primitives::uv_sphere(radius, segments, rings)
        }
        "icosphere" => {
            let n = count("subdivisions", 3, 12)?;
            budget("subdivisions", 20 * 4u64.pow(n))?;
            primitives::icosphere(radius, n)
        }
        "plane" => {
            let n = count("subdivisions", 1, 1 << 16)?.max(1);
            budget("subdivisions", 2 * n as u64 * n as u64)?;
            primitives::plane(size, n)
        }
        "cube" => primitives::cube(size),
        "torus" => {
            let tube = t.positive("tube_radius")?.unwrap_or(0.25);
            let segments = count("segments", 48, 1 << 16)?.max(3);
            let sides = count("sides", 24, 1 << 16)?.max(3);
            budget("sides", 2 * segments as u64 * sides as u64)?;
            primitives::torus(radius, tube, segments, sides)
        }
        _ => unreachable!("checked above"),
    })
}

fn read_scene(root: &Tbl) -> Result<Scene> {
    root.only(&[
        "render",
        "camera",
        "ambient",
        "lights",
        "materials",
        "objects",
        "gallery",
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

fn resolve(scene_file: &Path, relative: &str) -> PathBuf {
    let p = Path::new(relative);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        scene_file
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(p)
    }
}
