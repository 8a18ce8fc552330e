//! Text edits that keep line numbers, and the map back to user offsets.
//!
//! The rewrite replaces tokens and inserts text, but never adds or removes
//! a newline, so a line of the rewritten text is the same line of the
//! user's source. Columns move where text was inserted; [`OffsetMap`]
//! undoes that: a byte of the rewritten text inside an unchanged stretch
//! maps to the same character of the user's text, a byte inside inserted
//! or replacing text maps to the start of what it replaced.

/// One edit: replace `orig[start..end]` by `text` (`start == end` inserts).
#[derive(Clone, Debug)]
pub(crate) struct Edit {
    pub start: usize,
    pub end: usize,
    pub text: String,
}

/// Where an edit landed: `new_start..new_start + new_len` in the rewritten
/// text replaced `orig_start..orig_end`.
#[derive(Clone, Debug)]
struct Seg {
    new_start: usize,
    new_len: usize,
    orig_start: usize,
    orig_end: usize,
}

/// Maps byte offsets of the rewritten text to byte offsets of the original.
#[derive(Clone, Debug, Default)]
pub(crate) struct OffsetMap {
    segs: Vec<Seg>,
}

impl OffsetMap {
    /// The original offset of rewritten byte `new`.
    pub fn to_orig(&self, new: usize) -> usize {
        let i = self.segs.partition_point(|s| s.new_start <= new);
        if i == 0 {
            return new;
        }
        let s = &self.segs[i - 1];
        if new < s.new_start + s.new_len {
            s.orig_start
        } else {
            new - (s.new_start + s.new_len) + s.orig_end
        }
    }
}

/// Applies `edits` (any order; they must not overlap) to `orig`. The
/// replacement texts must not contain newlines.
pub(crate) fn apply(orig: &str, mut edits: Vec<Edit>) -> (String, OffsetMap) {
    edits.sort_by_key(|e| (e.start, e.end));
    let mut out = String::with_capacity(orig.len() + 256);
    let mut segs = Vec::with_capacity(edits.len());
    let mut at = 0;
    for e in edits {
        debug_assert!(e.start >= at && e.end >= e.start, "overlapping edits");
        debug_assert!(!e.text.contains('\n'), "an edit must not add a line");
        debug_assert!(
            !orig[e.start..e.end].contains('\n'),
            "an edit must not remove a line"
        );
        out.push_str(&orig[at..e.start]);
        segs.push(Seg {
            new_start: out.len(),
            new_len: e.text.len(),
            orig_start: e.start,
            orig_end: e.end,
        });
        out.push_str(&e.text);
        at = e.end;
    }
    out.push_str(&orig[at..]);
    (out, OffsetMap { segs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_around_edits() {
        let orig = "attribute vec3 a;\nvarying vec3 b;";
        let edits = vec![
            Edit {
                start: 0,
                end: 9,
                text: "layout(location=0) in".into(),
            },
            Edit {
                start: 18,
                end: 25,
                text: "out".into(),
            },
        ];
        let (new, map) = apply(orig, edits);
        assert_eq!(new, "layout(location=0) in vec3 a;\nout vec3 b;");
        assert_eq!(new.lines().count(), orig.lines().count());
        let a_new = new.find(" a;").unwrap() + 1;
        assert_eq!(map.to_orig(a_new), orig.find(" a;").unwrap() + 1);
        assert_eq!(map.to_orig(5), 0); // inside the inserted layout
        let b_new = new.find("b;").unwrap();
        assert_eq!(map.to_orig(b_new), orig.find("b;").unwrap());
    }
}
