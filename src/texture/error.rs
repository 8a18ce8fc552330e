//! The texture module's one error type: which image, and why it was
//! refused. The loaders wrap it into [`crate::Error::Input`] with the file
//! and glTF item (`images[3]`); its `Display` is one line.

/// An image that cannot become a [`super::Texture`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{name}: {kind}")]
pub struct TextureError {
    /// The name the caller gave (file name, `images[3]`, a URI).
    pub name: String,
    /// Why it was refused.
    pub kind: TextureErrorKind,
}

/// Why an image was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TextureErrorKind {
    /// A side is 0 or above the limit (16384, `spec/textures.md` "Images").
    #[error("{width}×{height} texels: each side must be 1 to {max}")]
    BadSize {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// The largest side accepted.
        max: u32,
    },
    /// The decoded texels would exceed the caller's byte budget.
    #[error("{width}×{height} texels need {bytes} bytes, over the budget of {budget} bytes")]
    OverBudget {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Bytes the stored texels would take.
        bytes: u64,
        /// The budget given.
        budget: u64,
    },
    /// A format glint does not decode (KTX2/Basis, GIF, unknown bytes).
    #[error("{0}")]
    Unsupported(String),
    /// The bytes are truncated or corrupt.
    #[error("corrupt or truncated {format} data: {detail}")]
    Corrupt {
        /// PNG, JPEG or WebP.
        format: &'static str,
        /// The decoder's reason.
        detail: String,
    },
    /// Texels handed to a constructor do not match the stated size.
    #[error("{got} texel values given for {width}×{height} RGBA texels (want {want})")]
    TexelCount {
        /// Stated width.
        width: u32,
        /// Stated height.
        height: u32,
        /// Values given.
        got: usize,
        /// Values wanted (4 per texel).
        want: usize,
    },
}

impl TextureError {
    pub(crate) fn new(name: &str, kind: TextureErrorKind) -> Self {
        TextureError {
            name: name.to_string(),
            kind,
        }
    }
}
