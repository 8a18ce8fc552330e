//! Byte identity with main at 17e43e6: every image, EXR (with AOVs), tile
//! and merge of `tools/identity/check.sh`, rendered by this build's binary,
//! must hash as `tools/identity/main-17e43e6.sha256` says.
//!
//! Ignored by default (about 10 s, needs python3):
//! `cargo test --release --test identity -- --ignored`
//! (the same as `tools/identity/compare.sh`).

use std::path::Path;
use std::process::Command;

#[test]
#[ignore]
fn outputs_are_byte_identical_to_main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("glint-identity-{}.sha256", std::process::id()));
    let status = Command::new(repo.join("tools/identity/check.sh"))
        .arg(env!("CARGO_BIN_EXE_glint"))
        .arg(&out)
        .status()
        .expect("run tools/identity/check.sh");
    assert!(status.success(), "check.sh failed");
    let new = std::fs::read_to_string(&out).unwrap();
    let old = std::fs::read_to_string(repo.join("tools/identity/main-17e43e6.sha256")).unwrap();
    let _ = std::fs::remove_file(&out);
    let differ: Vec<String> = old
        .lines()
        .zip(new.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("main {a}\nnow  {b}"))
        .collect();
    assert_eq!(
        old.lines().count(),
        new.lines().count(),
        "a different set of outputs"
    );
    assert!(
        differ.is_empty(),
        "outputs differ from main:\n{}",
        differ.join("\n")
    );
}
