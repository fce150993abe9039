//! The film: pixel filters (`filter.rs`, the Gaussian's weights in `gauss.rs`), each pixel's running sums (`pixel.rs`), the
//! splatting of samples onto the pixels their filter reaches (`splat.rs`), the
//! accumulator of a render in tiles over a region (`tiles.rs`, `region.rs`), finished
//! images and their PNG and EXR output (`image.rs`), parts, EXR files of a region that
//! merge into one image (`part.rs`, what each is a part of in `part_info.rs`), and their
//! merge (`merge.rs`).

mod filter;
mod gauss;
mod image;
mod merge;
mod part;
mod part_info;
mod pixel;
mod region;
mod splat;
mod tiles;

pub use filter::{Filter, Reconstruction};
pub use image::{Image, OutputError, ToneMap};
pub use merge::{MergeError, merge};
pub use part::{Part, PartError};
pub use part_info::{Batch, PART_ATTRIBUTE, PartInfo};
pub use pixel::PixelAccumulator;
pub use region::Region;
pub(crate) use splat::SplatWindow;
pub use splat::{SPLAT_TILE_SIZE, splat_tile_size};
pub use tiles::Film;
pub(crate) use tiles::FilmTile;
