//! The budget of a model's buffer files in total: checked from their
//! declared lengths, before any is read (each on its own is checked by
//! [`super::container::load_buffer`]).

use super::Cx;
use super::container::Parsed;
use crate::error::Result;
use crate::limits::MAX_MODEL_BYTES;

/// The buffers a model reads from files total at most [`MAX_MODEL_BYTES`]
/// (as a .glb's own buffer does), checked by their declared lengths
/// before any is read. `needed[i]` says whether buffer `i` is read.
/// Called between the validation and the first
/// [`load_buffer`](super::container::load_buffer).
pub(super) fn check(cx: &Cx, parsed: &Parsed, needed: &[bool]) -> Result<()> {
    let buffers = &parsed.doc.as_json().buffers;
    let mut total = 0u64;
    for (i, b) in buffers.iter().enumerate() {
        let external = b.uri.as_deref().is_some_and(|u| !u.starts_with("data:"));
        // One buffer over the limit on its own gets its own message (its
        // file's size, the limit) from `load_buffer`.
        let alone_over = b.byte_length.0 > MAX_MODEL_BYTES;
        if needed.get(i) == Some(&true) && external && !alone_over {
            total = total.saturating_add(b.byte_length.0);
            if total > MAX_MODEL_BYTES {
                return Err(cx.err(
                    format!("buffers[{i}]"),
                    format!(
                        "the buffer files of the model declare {total} bytes up to here, over glint's limit of {MAX_MODEL_BYTES} bytes"
                    ),
                ));
            }
        }
    }
    Ok(())
}
