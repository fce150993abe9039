//! The film: pixel filters (`filter.rs`), each pixel's running sums (`pixel.rs`), the
//! accumulator of a render in tiles over a region (`tiles.rs`, `region.rs`), finished
//! images and their PNG and EXR output (`image.rs`), and parts, EXR files of a region
//! that merge into one image (`part.rs`).

mod filter;
mod image;
mod part;
mod pixel;
mod region;
mod tiles;

pub use filter::{Filter, FilterSampler};
pub use image::{Image, OutputError, ToneMap};
pub use part::{Batch, MergeError, PART_ATTRIBUTE, Part, PartError, PartInfo, merge};
pub use pixel::PixelAccumulator;
pub use region::Region;
pub use tiles::Film;
pub(crate) use tiles::FilmTile;
