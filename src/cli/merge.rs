//! `glint merge TILE... -o FULL.exr|FULL.png`: the headers of every tile
//! read and the merge planned first (same render, placed, covering the
//! image once), the output checked (not a tile, a place to write it,
//! memory), then the tiles read one at a time.

use std::path::PathBuf;

use clap::Args;

use glint::image_io::{self, Format, WriteOptions};
use glint::limits::{self, check_memory};
use glint::output::OutputFile;
use glint::tiles::{self, TileFile, TileHeader};
use glint::{Error, Result, input};

use super::out;

/// Options of `glint merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The tiles (any order): EXRs, or PNGs that carry glint's region
    /// chunk (written by `glint render --tile ... -o x.png`).
    #[arg(required = true)]
    pub tiles: Vec<PathBuf>,
    /// The whole image (.exr keeps every channel; .png the colour). PNG
    /// tiles merge into a PNG only.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Encode a PNG output with the sRGB curve (EXR tiles only: PNG tiles
    /// hold their encoded bytes already).
    #[arg(long)]
    pub srgb: bool,
}

/// Reads every tile's header, checks they make one image, then reads the
/// tiles into it and writes it.
pub fn run(args: &MergeArgs) -> Result<()> {
    let format = image_io::Format::of(&args.output)?;
    let headers = args
        .tiles
        .iter()
        .map(|p| {
            Ok(TileHeader {
                path: p.clone(),
                header: image_io::read_header(p)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let plan = tiles::plan(&headers)?;
    input::refuse_overwriting(&args.output)?;
    let png_tiles = plan.format == Format::Png;
    if png_tiles && format != Format::Png {
        return Err(Error::Invalid(format!(
            "{}: PNG tiles hold 8-bit colour only: merge them into a .png (render EXR tiles for an EXR)",
            args.output.display()
        )));
    }
    if png_tiles && args.srgb {
        return Err(Error::Invalid(
            "--srgb: PNG tiles hold their encoded bytes already; they are merged as they are"
                .into(),
        ));
    }
    let channels = if format == Format::Png {
        Default::default()
    } else {
        plan.channels
    };
    let pixels = plan.width as u64 * plan.height as u64;
    let largest = headers
        .iter()
        .map(|t| t.header.read_bytes())
        .max()
        .unwrap_or(0);
    let need = pixels * limits::film_bytes_per_pixel(plan.channels.needs_aovs())
        + largest
        + pixels
            * limits::output_bytes_per_pixel(
                format == Format::Exr,
                channels.needs_aovs(),
                channels.triangle,
            );
    check_memory(
        need,
        &format!("merging into a {}×{} image", plan.width, plan.height),
    )
    .map_err(Error::Invalid)?;
    let mut metadata = plan.settings.clone();
    metadata.retain(|(k, _)| k != "srgb");
    let options = WriteOptions {
        srgb: args.srgb,
        aovs: channels,
        metadata,
    };
    image_io::check_output(&args.output, &options)?;
    let reserved = OutputFile::create(&args.output)?;
    let image = tiles::assemble(
        &plan,
        args.tiles.iter().map(|p| {
            Ok(TileFile {
                path: p.clone(),
                read: image_io::read(p)?,
            })
        }),
    )?;
    image_io::write_to(reserved, &image, &options)?;
    out::err_line(&format!(
        "glint: merged {} tiles into {} ({}×{})",
        args.tiles.len(),
        args.output.display(),
        image.width,
        image.height
    ))
}
