//! `glint merge TILE.exr... -o FULL.exr|FULL.png`

use std::path::PathBuf;

use clap::Args;

use glint::Result;
use glint::image_io::{self, WriteOptions};
use glint::tiles::{self, TileFile};

/// Options of `glint merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The tile EXRs (any order).
    #[arg(required = true)]
    pub tiles: Vec<PathBuf>,
    /// The whole image (.exr keeps every channel; .png the colour).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Encode a PNG output with the sRGB curve.
    #[arg(long)]
    pub srgb: bool,
}

/// Reads every tile, checks they make one image, writes it.
pub fn run(args: &MergeArgs) -> Result<()> {
    let mut files = Vec::with_capacity(args.tiles.len());
    for path in &args.tiles {
        let read = image_io::read(path)?;
        files.push(TileFile {
            path: path.clone(),
            read,
        });
    }
    let (image, metadata, channels) = tiles::merge(&files)?;
    let png = image_io::Format::of(&args.output)? == image_io::Format::Png;
    let options = WriteOptions {
        srgb: args.srgb,
        aovs: if png { Default::default() } else { channels },
        metadata,
    };
    image_io::write(&args.output, &image, &options)?;
    eprintln!(
        "glint: merged {} tiles into {} ({}×{})",
        files.len(),
        args.output.display(),
        image.width,
        image.height
    );
    Ok(())
}
