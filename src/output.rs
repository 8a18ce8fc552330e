//! Writing output files so that a failed, refused or interrupted command
//! never leaves a partial file and never destroys an existing one.
//!
//! [`OutputFile::create`] is called *before* the work (a render, a merge):
//! it checks the name, creates the missing folders and a temporary file
//! beside the target, so that a bad output (a folder, a parent that is a
//! file, a read-only folder, a name too long) is refused before anything
//! is computed. [`OutputFile::commit`] fills the temporary file and renames
//! it over the target. Dropped without a commit, it removes the temporary
//! file and the folders it created.
//!
//! Temporary files are `.<name>.<pid>-<n>.tmp`, with `<name>` shortened so
//! that the whole name fits in 255 bytes (NAME_MAX) wherever the output's
//! own name fits. Every pending temporary file is listed for
//! [`remove_pending`], which the binary's signal handler calls on SIGINT,
//! SIGTERM and SIGHUP.

use std::collections::BTreeSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Longest file name (bytes) on Linux file systems.
pub const NAME_MAX: usize = 255;

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);
static PENDING: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

/// Removes every temporary file not yet committed (for a signal handler:
/// it takes one lock and calls `unlink`). Returns how many were removed.
pub fn remove_pending() -> usize {
    let Ok(mut pending) = PENDING.lock() else {
        return 0;
    };
    let n = pending
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count();
    pending.clear();
    n
}

/// The temporary files not yet committed or removed.
pub fn pending() -> Vec<PathBuf> {
    PENDING
        .lock()
        .map(|p| p.iter().cloned().collect())
        .unwrap_or_default()
}

/// `.<name>.<pid>-<n>.tmp`, `<name>` cut (at a character boundary) so
/// that the result has at most [`NAME_MAX`] bytes.
pub fn temp_name(name: &str, pid: u32, n: u64) -> String {
    let tail = format!(".{pid}-{n}.tmp");
    let room = NAME_MAX - 1 - tail.len();
    let mut cut = name.len().min(room);
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    format!(".{}{tail}", &name[..cut])
}

/// An output being made: a temporary file beside the target.
#[derive(Debug)]
pub struct OutputFile {
    target: PathBuf,
    temp: PathBuf,
    file: Option<File>,
    created_dirs: Vec<PathBuf>,
}

impl OutputFile {
    /// Checks `path` as an output and makes its temporary file: refuses a
    /// folder, a parent that is a file, a name longer than [`NAME_MAX`];
    /// creates the missing folders.
    pub fn create(path: &Path) -> Result<OutputFile> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| Error::Invalid(format!("{}: names no file to write", path.display())))?;
        if path.is_dir() {
            return Err(Error::Invalid(format!(
                "{}: is a folder, not an image file name",
                path.display()
            )));
        }
        if name.len() > NAME_MAX {
            return Err(Error::Invalid(format!(
                "{}: the file name is {} bytes, over the limit of {NAME_MAX}",
                path.display(),
                name.len()
            )));
        }
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let created_dirs = create_folders(path, &dir)?;
        let temp = dir.join(temp_name(
            &name,
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed),
        ));
        let mut out = OutputFile {
            target: path.to_path_buf(),
            temp: temp.clone(),
            file: None,
            created_dirs,
        };
        if let Ok(mut p) = PENDING.lock() {
            p.insert(temp.clone());
        }
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| Error::io(path, "cannot create the output file", e))?;
        out.file = Some(file);
        Ok(out)
    }

    /// The file this will become.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Runs `fill` on the temporary file, then moves it over the target.
    /// On any failure the temporary file is removed and the target is
    /// untouched.
    pub fn commit(
        mut self,
        fill: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), String>,
    ) -> Result<()> {
        let file = self.file.take().expect("created with a file");
        let mut w = BufWriter::new(file);
        let target = self.target.clone();
        fill(&mut w).map_err(|m| Error::Invalid(format!("{}: {m}", target.display())))?;
        w.flush()
            .map_err(|e| Error::io(&target, "cannot write the output file", e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(&target, "cannot write the output file", e.into_error()))?;
        file.sync_all()
            .map_err(|e| Error::io(&target, "cannot write the output file", e))?;
        drop(file);
        std::fs::rename(&self.temp, &target)
            .map_err(|e| Error::io(&target, "cannot move the finished file into place", e))?;
        if let Ok(mut p) = PENDING.lock() {
            p.remove(&self.temp);
        }
        self.created_dirs.clear();
        self.temp = PathBuf::new();
        Ok(())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if self.temp.as_os_str().is_empty() {
            return;
        }
        self.file.take();
        let _ = std::fs::remove_file(&self.temp);
        if let Ok(mut p) = PENDING.lock() {
            p.remove(&self.temp);
        }
        // Innermost first; only folders left empty.
        for d in self.created_dirs.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Creates the missing folders of `dir` (the parent of `path`), after
/// checking that the nearest existing one is a folder. Returns those it
/// created, outermost first.
fn create_folders(path: &Path, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut missing = Vec::new();
    let mut at = Some(dir);
    while let Some(d) = at {
        match std::fs::metadata(d) {
            Ok(m) if m.is_dir() => break,
            Ok(_) => {
                return Err(Error::Invalid(format!(
                    "{}: cannot write here: {} is a file, not a folder",
                    path.display(),
                    d.display()
                )));
            }
            Err(_) => {
                missing.push(d.to_path_buf());
                at = d.parent().filter(|p| !p.as_os_str().is_empty());
            }
        }
    }
    missing.reverse();
    let mut created = Vec::new();
    for d in missing {
        match std::fs::create_dir(&d) {
            Ok(()) => created.push(d),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => {
                for c in created.iter().rev() {
                    let _ = std::fs::remove_dir(c);
                }
                return Err(Error::io(&d, "cannot create the output folder", e));
            }
        }
    }
    Ok(created)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_fit_name_max() {
        let long = "x".repeat(244) + ".png";
        let t = temp_name(&long, 4_000_000, 12);
        assert!(t.len() <= NAME_MAX, "{}", t.len());
        assert!(t.starts_with(".xxx") && t.ends_with(".4000000-12.tmp"));
        // Multi-byte characters are cut at a boundary.
        let accents = "é".repeat(127) + ".png";
        assert!(temp_name(&accents, 1, 1).len() <= NAME_MAX);
        assert_eq!(temp_name("a.png", 7, 0), ".a.png.7-0.tmp");
    }

    #[test]
    fn a_dropped_output_leaves_nothing() {
        let root = std::env::temp_dir().join(format!("glint-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let target = root.join("a/b/c.png");
        let o = OutputFile::create(&target).unwrap();
        assert!(root.join("a/b").is_dir());
        assert_eq!(pending().len(), 1);
        drop(o);
        assert!(!root.join("a").exists(), "created folders removed");
        assert!(pending().is_empty());
        let file = root.join("f");
        std::fs::write(&file, b"").unwrap();
        let e = OutputFile::create(&file.join("x.png")).unwrap_err();
        assert!(e.to_string().contains("is a file, not a folder"), "{e}");
        let o = OutputFile::create(&root.join("ok.png")).unwrap();
        o.commit(|w| w.write_all(b"png").map_err(|e| e.to_string()))
            .unwrap();
        assert_eq!(std::fs::read(root.join("ok.png")).unwrap(), b"png");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 2);
    }
}
