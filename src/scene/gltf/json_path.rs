//! The JSON spelling of a path the gltf crate reports (its field names
//! are camelCase Rust names; the file's keys are glTF's).

/// The crate names extension fields in camelCase (`khrLightsPunctual`);
/// the JSON key is `KHR_lights_punctual`.
pub(super) fn json_path(path: &str) -> String {
    let segment = |s: &str| -> String {
        let Some(rest) = s
            .strip_prefix("khr")
            .filter(|r| r.starts_with(|c: char| c.is_ascii_uppercase()))
        else {
            return s.to_string();
        };
        let mut out = String::from("KHR");
        for c in rest.chars() {
            if c.is_ascii_uppercase() {
                out.push('_');
                out.push(c.to_ascii_lowercase());
            } else {
                out.push(c);
            }
        }
        out
    };
    path.split('.').map(segment).collect::<Vec<_>>().join(".")
}

#[cfg(test)]
mod tests {
    #[test]
    fn extension_paths_use_json_names() {
        assert_eq!(
            super::json_path("nodes[0].extensions.khrLightsPunctual.light"),
            "nodes[0].extensions.KHR_lights_punctual.light"
        );
        assert_eq!(
            super::json_path("materials[1].khrMaterialsIor"),
            "materials[1].KHR_materials_ior"
        );
        assert_eq!(
            super::json_path("meshes[0].primitives[0].indices"),
            "meshes[0].primitives[0].indices"
        );
    }
}
