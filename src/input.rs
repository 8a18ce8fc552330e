//! Opening the files glint reads: scenes, models, buffers, images, tiles
//! and compared images all go through [`open`], which refuses what is
//! not a regular file *before* reading a byte, and remembers every file it
//! opened so that a command can refuse to write over one of its inputs
//! ([`refuse_overwriting`]).
//!
//! - A FIFO, a device, a socket or a folder is refused: the file is opened
//!   with `O_NONBLOCK` (so that opening a FIFO does not wait for a writer)
//!   and its type is read from the open handle, so a name swapped between
//!   the check and the read cannot slip through.
//! - The size comes from the same handle and is checked against the
//!   caller's limit before anything is read; [`read_all`] reserves the
//!   memory fallibly and never reads more than the limit.
//! - Every opened file's (device, inode) and canonical path are recorded
//!   for the process ([`files_read`]).

use std::fs::{File, Metadata};
use std::io::Read;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};

/// A file glint read: its identity and the name it was opened by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileId {
    /// Device number.
    pub dev: u64,
    /// Inode number.
    pub ino: u64,
    /// The path as opened.
    pub path: PathBuf,
    /// The canonical path, where it could be found.
    pub canonical: Option<PathBuf>,
}

static READ: Mutex<Vec<FileId>> = Mutex::new(Vec::new());

/// Every file this process has opened through [`open`], in order.
pub fn files_read() -> Vec<FileId> {
    READ.lock().map(|v| v.clone()).unwrap_or_default()
}

fn remember(path: &Path, meta: &Metadata) {
    if let Ok(mut list) = READ.lock()
        && !list
            .iter()
            .any(|f| f.dev == meta.dev() && f.ino == meta.ino())
    {
        list.push(FileId {
            dev: meta.dev(),
            ino: meta.ino(),
            path: path.to_path_buf(),
            canonical: path.canonicalize().ok(),
        });
    }
}

/// An opened input: the file and its length in bytes.
#[derive(Debug)]
pub struct Opened {
    /// The open file, at offset 0.
    pub file: File,
    /// Its length in bytes when opened.
    pub len: u64,
}

/// Opens `path` for reading, refusing a folder, a device, a FIFO or a
/// socket, an empty file and a file larger than `max_bytes`, before
/// reading anything. `what` names the file in messages ("scene file",
/// "glTF file", "image", ...).
pub fn open(path: &Path, max_bytes: u64, what: &str) -> Result<Opened> {
    let io = |e| Error::io(path, format!("cannot read the {what}"), e);
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(Error::input(
            path,
            None,
            "",
            format!("is a folder, not a {what}"),
        ));
    }
    if !kind.is_file() {
        use std::os::unix::fs::FileTypeExt;
        let name = if kind.is_fifo() {
            "a FIFO (named pipe)"
        } else if kind.is_char_device() || kind.is_block_device() {
            "a device"
        } else if kind.is_socket() {
            "a socket"
        } else {
            "not a regular file"
        };
        return Err(Error::input(
            path,
            None,
            "",
            format!("is not a regular file ({name}), not a {what}"),
        ));
    }
    if meta.len() == 0 {
        return Err(Error::input(path, None, "", format!("the {what} is empty")));
    }
    if meta.len() > max_bytes {
        return Err(Error::input(
            path,
            None,
            "",
            format!(
                "the {what} is {} bytes, over the limit of {max_bytes} bytes",
                meta.len()
            ),
        ));
    }
    remember(path, &meta);
    Ok(Opened {
        len: meta.len(),
        file,
    })
}

/// Reads up to `n` bytes from the start of `opened` (fewer if the file is
/// shorter), without moving the caller's view: the file is read through
/// `pread`.
pub fn head(opened: &Opened, n: usize) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::FileExt;
    let mut buf = vec![0u8; n.min(opened.len as usize)];
    let mut done = 0;
    while done < buf.len() {
        match opened.file.read_at(&mut buf[done..], done as u64)? {
            0 => break,
            k => done += k,
        }
    }
    buf.truncate(done);
    Ok(buf)
}

/// Reads the whole of `opened` (at most `max_bytes`), reserving the memory
/// first without aborting when it cannot be had.
pub fn read_all(path: &Path, opened: Opened, max_bytes: u64, what: &str) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let want = opened.len.min(max_bytes);
    bytes.try_reserve_exact(want as usize).map_err(|_| {
        Error::input(
            path,
            None,
            "",
            format!("cannot hold the {what} in memory ({want} bytes)"),
        )
    })?;
    opened
        .file
        .take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, format!("cannot read the {what}"), e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(Error::input(
            path,
            None,
            "",
            format!("the {what} grew past the limit of {max_bytes} bytes while being read"),
        ));
    }
    Ok(bytes)
}

/// [`open`] then [`read_all`].
pub fn read_file(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>> {
    let opened = open(path, max_bytes, what)?;
    read_all(path, opened, max_bytes, what)
}

/// The input among [`files_read`] that `output` would overwrite, if any:
/// the same (device, inode) — through symbolic and hard links — or the
/// same canonical path.
pub fn input_at(output: &Path) -> Option<FileId> {
    let list = files_read();
    if let Ok(meta) = std::fs::metadata(output)
        && let Some(f) = list
            .iter()
            .find(|f| f.dev == meta.dev() && f.ino == meta.ino())
    {
        return Some(f.clone());
    }
    // The canonical path it would have, or (through folders that do not
    // exist yet: `sub/../t.exr`) its lexical absolute path.
    let lexical = std::env::current_dir()
        .ok()
        .map(|cwd| lexical_path(&cwd.join(output)));
    let canonical = canonical_output(output);
    list.into_iter().find(|f| {
        let c = f.canonical.as_deref();
        c.is_some() && (c == canonical.as_deref() || c == lexical.as_deref())
    })
}

/// `path` with `.` and `x/..` taken out, without asking the file system.
pub fn lexical_path(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out.iter().collect()
}

/// The canonical path `output` would have: its existing folder made
/// canonical, joined with its file name.
pub fn canonical_output(output: &Path) -> Option<PathBuf> {
    if let Ok(c) = output.canonicalize() {
        return Some(c);
    }
    let parent = match output.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(parent.canonicalize().ok()?.join(output.file_name()?))
}

/// Refuses to write `output` when it is one of the files this process
/// read (the scene, a model, a buffer, a tile, a compared image), by
/// whatever name or link it is reached.
pub fn refuse_overwriting(output: &Path) -> Result<()> {
    match input_at(output) {
        Some(f) if f.path == output => Err(Error::Invalid(format!(
            "{}: the output would overwrite an input of this command",
            output.display()
        ))),
        Some(f) => Err(Error::Invalid(format!(
            "{}: the output would overwrite the input {} (the same file)",
            output.display(),
            f.path.display()
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("glint-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let d = dir("fifo");
        let fifo = d.join("pipe.bin");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = open(&fifo, 100, "buffer").unwrap_err().to_string();
        assert!(e.contains("FIFO"), "{e}");
        let e = open(Path::new("/dev/zero"), 100, "image")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a device"), "{e}");
        let e = open(&d, 100, "image").unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
    }

    #[test]
    fn sizes_are_checked_before_reading() {
        let d = dir("size");
        let f = d.join("big.glb");
        std::fs::write(&f, [7u8; 64]).unwrap();
        let e = open(&f, 63, "glTF file").unwrap_err().to_string();
        assert!(e.contains("64 bytes, over the limit of 63"), "{e}");
        let o = open(&f, 64, "glTF file").unwrap();
        assert_eq!(head(&o, 4).unwrap(), [7u8; 4]);
        assert_eq!(read_all(&f, o, 64, "x").unwrap().len(), 64);
    }

    #[test]
    fn outputs_are_matched_through_links() {
        let d = dir("links");
        let a = d.join("a.exr");
        std::fs::write(&a, b"tile").unwrap();
        let hard = d.join("hard.exr");
        std::fs::hard_link(&a, &hard).unwrap();
        let soft = d.join("soft.exr");
        std::os::unix::fs::symlink(&a, &soft).unwrap();
        read_file(&a, 100, "tile").unwrap();
        for o in [&a, &hard, &soft, &d.join("./a.exr")] {
            assert!(refuse_overwriting(o).is_err(), "{}", o.display());
        }
        assert!(refuse_overwriting(&d.join("b.exr")).is_ok());
    }
}
