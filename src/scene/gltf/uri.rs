//! Buffer URIs: `data:` URIs (base64 or percent-encoded), relative file
//! names kept inside the model's folder, and — only when the caller allows
//! it — `../` escapes, absolute paths and `file:` URIs.

use std::path::{Path, PathBuf};

/// Where a buffer's bytes come from.
#[derive(Debug, PartialEq)]
pub(super) enum Source {
    /// Bytes decoded from a `data:` URI.
    Data(Vec<u8>),
    /// A file to read.
    File(PathBuf),
}

/// How a file URI relates to the model's folder.
#[derive(Debug, PartialEq)]
pub(super) enum Reach {
    /// A relative name that stays inside the folder.
    Inside,
    /// Needs `allow_outside_files`; the text says why (for messages).
    Outside(&'static str),
}

/// Resolves `uri` against the folder `dir` of the model. Errors are plain
/// sentences (the caller adds the file and the buffer).
pub(super) fn resolve(uri: &str, dir: &Path) -> Result<(Source, Reach), String> {
    if let Some(rest) = strip_prefix_ignore_case(uri, "data:") {
        return Ok((Source::Data(data_uri(rest)?), Reach::Inside));
    }
    if let Some(scheme) = scheme_of(uri) {
        if scheme.eq_ignore_ascii_case("file") {
            let path = file_uri_path(&uri[scheme.len() + 1..])?;
            return Ok((
                Source::File(PathBuf::from(path)),
                Reach::Outside("a file: URI"),
            ));
        }
        return Err(format!(
            "the URI scheme \"{scheme}:\" is not supported: glint reads only data: URIs and file names"
        ));
    }
    // A relative reference: drop a query or fragment, then percent-decode.
    let end = uri.find(['?', '#']).unwrap_or(uri.len());
    let name = percent_decode(&uri[..end])?.replace('\\', "/");
    if name.is_empty() {
        return Err("the URI is empty".into());
    }
    if name.starts_with('/') || is_drive_path(&name) {
        return Ok((
            Source::File(PathBuf::from(name)),
            Reach::Outside("an absolute path"),
        ));
    }
    let mut depth = 0i64;
    let mut escapes = false;
    for part in name.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                depth -= 1;
                escapes |= depth < 0;
            }
            _ => depth += 1,
        }
    }
    let path = dir.join(&name);
    if escapes {
        Ok((
            Source::File(path),
            Reach::Outside("a path that leaves the model's folder"),
        ))
    } else {
        Ok((Source::File(path), Reach::Inside))
    }
}

fn strip_prefix_ignore_case<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let head = s.get(..prefix.len())?;
    head.eq_ignore_ascii_case(prefix)
        .then(|| &s[prefix.len()..])
}

/// The scheme of an absolute URI (RFC 3986: a letter, then letters,
/// digits, `+`, `-`, `.`, before the first `:`), or `None` for a relative
/// reference. A single letter followed by `:/` or `:\` is a Windows drive,
/// not a scheme.
fn scheme_of(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let scheme = &uri[..colon];
    let mut chars = scheme.chars();
    let first = chars.next()?;
    if !first.is_ascii_alphabetic()
        || !chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
    {
        return None;
    }
    if scheme.len() == 1 && is_drive_path(uri) {
        return None;
    }
    Some(scheme)
}

fn is_drive_path(s: &str) -> bool {
    let b = s.as_bytes();
    b.len() >= 3 && b[0].is_ascii_alphabetic() && b[1] == b':' && (b[2] == b'/' || b[2] == b'\\')
}

/// The path of a `file:` URI (after the colon): `///p`, `//localhost/p`
/// and `/p` give `/p`; a bare `name` is taken as written.
fn file_uri_path(rest: &str) -> Result<String, String> {
    let rest = match rest.strip_prefix("//") {
        Some(after) => {
            let slash = after.find('/').unwrap_or(after.len());
            let host = &after[..slash];
            if !host.is_empty() && !host.eq_ignore_ascii_case("localhost") {
                return Err(format!(
                    "the file: URI names the host \"{host}\": only local files are read"
                ));
            }
            &after[slash..]
        }
        None => rest,
    };
    let end = rest.find(['?', '#']).unwrap_or(rest.len());
    let path = percent_decode(&rest[..end])?;
    if path.is_empty() {
        return Err("the file: URI has no path".into());
    }
    Ok(path)
}

/// Decodes `%XX` escapes; the result must be UTF-8 without NUL.
pub(super) fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = percent_decode_bytes(s)?;
    let text =
        String::from_utf8(bytes).map_err(|_| "the percent-decoded URI is not UTF-8".to_string())?;
    if text.contains('\0') {
        return Err("the URI holds a NUL character".into());
    }
    Ok(text)
}

fn percent_decode_bytes(s: &str) -> Result<Vec<u8>, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = |c: u8| (c as char).to_digit(16);
            match (
                b.get(i + 1).and_then(|&c| hex(c)),
                b.get(i + 2).and_then(|&c| hex(c)),
            ) {
                (Some(h), Some(l)) => out.push((h * 16 + l) as u8),
                _ => return Err(format!("bad percent-escape at character {i} of the URI")),
            }
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// Decodes what follows `data:`: `[mediatype][;base64],payload`.
fn data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some(comma) = rest.find(',') else {
        return Err("the data: URI has no ',' before its payload".into());
    };
    let (header, payload) = (&rest[..comma], &rest[comma + 1..]);
    if header.to_ascii_lowercase().ends_with(";base64") {
        base64_decode(payload)
            .map_err(|e| format!("the data: URI's base64 payload is invalid: {e}"))
    } else {
        percent_decode_bytes(payload)
    }
}

/// Standard base64 (RFC 4648 §4), with or without `=` padding.
pub(super) fn base64_decode(s: &str) -> Result<Vec<u8>, String> {
    let body = s.trim_end_matches('=');
    let padding = s.len() - body.len();
    if padding > 2 || (padding > 0 && !s.len().is_multiple_of(4)) {
        return Err("bad '=' padding".into());
    }
    if body.len() % 4 == 1 {
        return Err(format!("{} characters cannot be base64", body.len()));
    }
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let mut out = Vec::with_capacity(body.len() / 4 * 3 + 2);
    for (n, chunk) in body.as_bytes().chunks(4).enumerate() {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            let v = value(c).ok_or_else(|| {
                format!(
                    "character {:?} at position {} is not base64",
                    c as char,
                    n * 4 + k
                )
            })?;
            acc |= v << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_known_answers() {
        // RFC 4648 §10 test vectors.
        for (text, code) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64_decode(code).unwrap(), text.as_bytes(), "{code}");
            assert_eq!(
                base64_decode(code.trim_end_matches('=')).unwrap(),
                text.as_bytes()
            );
        }
        assert_eq!(base64_decode("//7/").unwrap(), [0xff, 0xfe, 0xff]);
        assert_eq!(base64_decode("AACAPw==").unwrap(), 1.0f32.to_le_bytes());
    }

    #[test]
    fn base64_rejects_garbage() {
        assert!(base64_decode("Zm9v!A").unwrap_err().contains("'!'"));
        assert!(base64_decode("Z").is_err());
        assert!(base64_decode("Zg===").is_err());
        assert!(base64_decode("Zg=").is_err());
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b%2Fc").unwrap(), "a b/c");
        assert_eq!(percent_decode("%C3%A9").unwrap(), "é");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%zz").is_err());
        assert!(percent_decode("%FF").is_err());
        assert!(percent_decode("a%00").is_err());
    }

    #[test]
    fn resolution() {
        let dir = Path::new("/models/m");
        let file = |p: &str| Source::File(PathBuf::from(p));
        assert_eq!(
            resolve("a.bin", dir).unwrap(),
            (file("/models/m/a.bin"), Reach::Inside)
        );
        assert_eq!(
            resolve("sub/../a%20b.bin", dir).unwrap(),
            (file("/models/m/sub/../a b.bin"), Reach::Inside)
        );
        assert!(matches!(
            resolve("../a.bin", dir).unwrap().1,
            Reach::Outside(_)
        ));
        assert!(matches!(
            resolve("sub/../../a.bin", dir).unwrap().1,
            Reach::Outside(_)
        ));
        assert!(matches!(
            resolve("sub\\..\\..\\a.bin", dir).unwrap().1,
            Reach::Outside(_)
        ));
        assert!(matches!(
            resolve("%2E%2E/a.bin", dir).unwrap().1,
            Reach::Outside(_)
        ));
        assert_eq!(
            resolve("/etc/passwd", dir).unwrap(),
            (file("/etc/passwd"), Reach::Outside("an absolute path"))
        );
        assert!(matches!(
            resolve("C:/x.bin", dir).unwrap().1,
            Reach::Outside(_)
        ));
        assert_eq!(
            resolve("file:///etc/passwd", dir).unwrap(),
            (file("/etc/passwd"), Reach::Outside("a file: URI"))
        );
        assert_eq!(
            resolve("FILE://localhost/tmp/a%20b", dir).unwrap().0,
            file("/tmp/a b")
        );
        assert!(resolve("file://server/x", dir).is_err());
        assert!(
            resolve("https://example.com/a.bin", dir)
                .unwrap_err()
                .contains("https:")
        );
        assert_eq!(
            resolve("data:application/octet-stream;base64,Zm9v", dir)
                .unwrap()
                .0,
            Source::Data(b"foo".to_vec())
        );
        assert_eq!(
            resolve("data:,a%20b", dir).unwrap().0,
            Source::Data(b"a b".to_vec())
        );
        assert!(resolve("data:;base64", dir).is_err());
        assert!(resolve("a.bin?x=1", dir).is_ok_and(|(s, _)| s == file("/models/m/a.bin")));
    }
}
