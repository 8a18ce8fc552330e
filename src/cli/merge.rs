//! `glint merge TILE.exr... -o FULL.exr|FULL.png`

use glint::Result;
use glint::image_io::{self, WriteOptions};
use glint::tiles::{self, TileFile};

use crate::MergeArgs;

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
