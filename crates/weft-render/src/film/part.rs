//! Parts: renders of a region of an image (a crop, a tile, a batch of samples) as OpenEXR
//! files that carry what is needed to merge them (`merge.rs` merges them).
//!
//! A part's EXR has the channels R, G, B (linear, f32), `spp` (u32, the samples each
//! pixel took) and the render's extra channels (f32, named as Mitsuba names its AOVs,
//! [`crate::ChannelGroup`]). Its display window is the whole image and its data window the region
//! rendered. One text attribute, `weft.part`, says what it is a part of ([`PartInfo`]).
//! (One attribute, because the EXR writer stores several in no fixed order, and a merge of
//! tiles must give the very bytes of the single render.)

use std::path::{Path, PathBuf};

use exr::prelude::{
    AnyChannel, AnyChannels, AttributeValue, Blocks, Compression, Encoding, FlatSamples,
    ImageAttributes, IntegerBounds, Layer, LayerAttributes, LineOrder, ReadChannels, ReadLayers,
    SmallVec, Text, Vec2, WritableImage, read,
};

use super::part_info::{PART_ATTRIBUTE, PartInfo};
use super::{Film, Image as FilmImage, Region};
use crate::Rgb;

/// A rendered region of an image with per-pixel sample counts.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The whole image's size.
    pub resolution: (u32, u32),
    /// The pixels held.
    pub region: Region,
    /// Mean radiance per pixel, row-major over the region.
    pub pixels: Vec<Rgb>,
    /// Samples per pixel, row-major over the region.
    pub spp: Vec<u32>,
    /// The extra channels (AOVs, moments), sorted by name as an EXR file holds them: each
    /// its name and its values, row-major over the region. Empty for a plain render.
    pub channels: Vec<(String, Vec<f32>)>,
    /// What it is a part of.
    pub info: PartInfo,
}

/// Why a part cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum PartError {
    /// The EXR library failed (or the file is not an EXR).
    #[error("{}: not a readable OpenEXR file: {source}", path.display())]
    Exr {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: exr::error::Error,
    },
    /// The file is not one that can be read: missing, a directory, a device, too large.
    #[error("{} {source}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// What it is instead.
        source: crate::input::InputError,
    },
    /// The file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is an EXR but not a weft part.
    #[error("{}: not a weft part: {reason}", path.display())]
    NotAPart {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
}

impl Part {
    /// The part holding a film's current image.
    pub fn from_film(film: &Film, info: PartInfo) -> Part {
        let mut channels: Vec<(String, Vec<f32>)> = film
            .channel_names()
            .iter()
            .cloned()
            .zip(film.channel_images())
            .collect();
        channels.sort_by(|a, b| a.0.cmp(&b.0));
        Part {
            resolution: film.resolution(),
            region: film.region(),
            pixels: film.image().pixels,
            spp: film.sample_counts(),
            channels,
            info,
        }
    }

    /// The region's image (for PNG output); the variance is not kept in parts.
    pub fn image(&self) -> FilmImage {
        FilmImage {
            width: self.region.width(),
            height: self.region.height(),
            pixels: self.pixels.clone(),
            variance: vec![Rgb::ZERO; self.pixels.len()],
        }
    }

    /// The EXR file's bytes. The same part always gives the same bytes.
    pub fn to_exr_bytes(&self) -> Result<Vec<u8>, exr::error::Error> {
        let size = (self.region.width() as usize, self.region.height() as usize);
        let channel = |name: &str, f: fn(&Rgb) -> f32| {
            AnyChannel::new(name, FlatSamples::F32(self.pixels.iter().map(f).collect()))
        };
        let mut list = vec![
            channel("R", |p| p.x),
            channel("G", |p| p.y),
            channel("B", |p| p.z),
            AnyChannel::new("spp", FlatSamples::U32(self.spp.clone())),
        ];
        for (name, values) in &self.channels {
            list.push(AnyChannel::new(
                name.as_str(),
                FlatSamples::F32(values.clone()),
            ));
        }
        let channels = AnyChannels::sort(SmallVec::from_vec(list));
        let mut attributes = LayerAttributes {
            layer_position: Vec2(self.region.x0 as i32, self.region.y0 as i32),
            ..Default::default()
        };
        attributes.other.insert(
            Text::from(PART_ATTRIBUTE),
            AttributeValue::Text(Text::from(self.info.to_text().as_str())),
        );
        // Scan lines written in increasing order: the same bytes whatever the threads do.
        let encoding = Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        };
        let layer = Layer::new(size, attributes, encoding, channels);
        let (w, h) = self.resolution;
        let display = IntegerBounds::new((0, 0), (w as usize, h as usize));
        let image = exr::image::Image {
            attributes: ImageAttributes::new(display),
            layer_data: layer,
        };
        let mut bytes = std::io::Cursor::new(Vec::new());
        image.write().to_buffered(&mut bytes)?;
        Ok(bytes.into_inner())
    }

    /// Write the EXR file atomically.
    pub fn write_exr(&self, path: &Path) -> Result<(), PartError> {
        let bytes = self.to_exr_bytes().map_err(|source| PartError::Exr {
            path: path.to_owned(),
            source,
        })?;
        crate::atomic::write_atomic(path, &bytes).map_err(|source| PartError::Io {
            path: path.to_owned(),
            source,
        })
    }

    /// Read a part written by [`Part::write_exr`]: a regular file of at most
    /// [`crate::input::MAX_PART_BYTES`].
    pub fn read_exr(path: &Path) -> Result<Part, PartError> {
        let bytes =
            crate::input::read_file(path, crate::input::MAX_PART_BYTES).map_err(|source| {
                PartError::Input {
                    path: path.to_owned(),
                    source,
                }
            })?;
        Part::from_exr_bytes(&bytes, path)
    }

    /// The part in the EXR file `bytes`; `path` names it in errors. Any bytes give a part
    /// or an error, never a panic (a fuzz target checks this).
    pub fn from_exr_bytes(bytes: &[u8], path: &Path) -> Result<Part, PartError> {
        let not_a_part = |reason: String| PartError::NotAPart {
            path: path.to_owned(),
            reason,
        };
        check_decoded_size(bytes).map_err(not_a_part)?;
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .map_err(|source| PartError::Exr {
                path: path.to_owned(),
                source,
            })?;
        let [layer] = image.layer_data.as_slice() else {
            return Err(not_a_part(format!(
                "it has {} layers, a part has one",
                image.layer_data.len()
            )));
        };
        let info = match layer
            .attributes
            .other
            .get(&Text::from(PART_ATTRIBUTE))
            .or_else(|| image.attributes.other.get(&Text::from(PART_ATTRIBUTE)))
        {
            Some(AttributeValue::Text(t)) => PartInfo::from_text(&t.to_string())
                .map_err(|e| not_a_part(format!("its {PART_ATTRIBUTE} attribute: {e}")))?,
            _ => {
                return Err(not_a_part(format!(
                    "it has no {PART_ATTRIBUTE} attribute (was it rendered by weft?)"
                )));
            }
        };
        let display = image.attributes.display_window;
        let pos = layer.attributes.layer_position;
        let size = layer.size;
        let fits = display.position.0 == 0
            && display.position.1 == 0
            && pos.0 >= 0
            && pos.1 >= 0
            && pos.0 as usize + size.0 <= display.size.0
            && pos.1 as usize + size.1 <= display.size.1;
        if !fits || size.0 == 0 || size.1 == 0 {
            return Err(not_a_part(format!(
                "its data window ({}, {}) + {}x{} is not inside its display window",
                pos.0, pos.1, size.0, size.1
            )));
        }
        let find = |name: &str| {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name == *name)
                .map(|c| &c.sample_data)
        };
        let f32s = |name: &str| match find(name) {
            Some(FlatSamples::F32(v)) => Ok(v.as_slice()),
            Some(_) => Err(not_a_part(format!(
                "its {name} channel is not 32-bit float"
            ))),
            None => Err(not_a_part(format!("it has no {name} channel"))),
        };
        let (r, g, b) = (f32s("R")?, f32s("G")?, f32s("B")?);
        let spp = match find("spp") {
            Some(FlatSamples::U32(v)) => v.clone(),
            Some(_) => return Err(not_a_part("its spp channel is not u32".into())),
            None => {
                return Err(not_a_part(
                    "it has no spp channel (per-pixel sample counts)".into(),
                ));
            }
        };
        let pixels = (0..r.len()).map(|i| Rgb::new(r[i], g[i], b[i])).collect();
        let mut channels = Vec::new();
        for c in &layer.channel_data.list {
            let name = c.name.to_string();
            if ["R", "G", "B", "spp"].contains(&name.as_str()) {
                continue;
            }
            let FlatSamples::F32(v) = &c.sample_data else {
                return Err(not_a_part(format!(
                    "its {name} channel is not 32-bit float"
                )));
            };
            channels.push((name, v.clone()));
        }
        channels.sort_by(|a, b| a.0.cmp(&b.0));
        let resolution = (display.size.0 as u32, display.size.1 as u32);
        let region = Region {
            x0: pos.0 as u32,
            y0: pos.1 as u32,
            x1: pos.0 as u32 + size.0 as u32,
            y1: pos.1 as u32 + size.1 as u32,
        };
        check_whole(&info, region, resolution).map_err(not_a_part)?;
        Ok(Part {
            resolution,
            region,
            pixels,
            spp,
            channels,
            info,
        })
    }
}

/// How much more the pixels of an EXR may take decoded than its file does: deflate, the
/// strongest of EXR's lossless compressions, expands at most about 1032 times.
const MAX_EXPANSION: u64 = 1100;

/// An error when the headers of the EXR `bytes` declare more pixel data than its
/// compressed bytes can hold: a few hundred forged bytes declaring a huge data window
/// made the reader allocate gigabytes (found by the `part` fuzz target).
fn check_decoded_size(bytes: &[u8]) -> Result<(), String> {
    let Ok(meta) = exr::meta::MetaData::read_from_buffered(bytes, false) else {
        return Ok(()); // the reader says what is wrong
    };
    let declared: u64 = meta
        .headers
        .iter()
        .map(|h| (h.layer_size.area() as u64).saturating_mul(h.channels.bytes_per_pixel as u64))
        .fold(0, u64::saturating_add);
    let most = (bytes.len() as u64)
        .saturating_mul(MAX_EXPANSION)
        .saturating_add(1 << 20);
    if declared > most {
        return Err(format!(
            "its headers declare {declared} bytes of pixels, more than its {} bytes can hold compressed",
            bytes.len()
        ));
    }
    Ok(())
}

/// An error unless the region `info` says the part belongs to lies in the image of
/// `resolution` and holds the part's `region`, and, for a tile, unless `region` is that
/// tile's band of it.
fn check_whole(info: &PartInfo, region: Region, resolution: (u32, u32)) -> Result<(), String> {
    let Some(whole) = info.whole else {
        return Ok(());
    };
    let (w, h) = resolution;
    if !whole.fits(resolution) || !whole.contains(&region) {
        return Err(format!(
            "its {PART_ATTRIBUTE} attribute says it is part of the region {whole}, which does not hold its data window {region} inside the {w}x{h} image"
        ));
    }
    if let Some((i, n)) = info.tile {
        if whole.band(i, n) != Some(region) {
            return Err(format!(
                "its {PART_ATTRIBUTE} attribute says it is tile {i}/{n} of {whole}, but its data window {region} is not that band"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::Batch;

    fn part(region: Region, whole: Option<Region>, tile: Option<(u32, u32)>) -> Part {
        let n = region.area() as usize;
        Part {
            resolution: (10, 6),
            region,
            pixels: (0..n).map(|i| Rgb::new(0.25, i as f32, 0.5)).collect(),
            spp: vec![3; n],
            channels: Vec::new(),
            info: PartInfo {
                version: "0.1.0".into(),
                scene_hash: "abc123".into(),
                batches: vec![Batch {
                    seed: 5,
                    seed_offset: 7,
                }],
                whole,
                tile,
            },
        }
    }

    fn r(x0: u32, y0: u32, x1: u32, y1: u32) -> Region {
        Region { x0, y0, x1, y1 }
    }

    #[test]
    fn exr_round_trip_keeps_everything() {
        let mut p = part(r(2, 1, 9, 5), None, None);
        p.spp[4] = 0;
        // Extra channels, sorted by name; an AOV value may be any float.
        let n = p.pixels.len();
        p.channels = vec![
            ("dd.y.T".into(), (0..n).map(|i| i as f32 * 0.5).collect()),
            ("image.A".into(), vec![1.0; n]),
            ("m2_image.X".into(), vec![-1e-30; n]),
        ];
        p.pixels[3] = Rgb::new(1e30, -0.0, f32::MIN_POSITIVE);
        p.info.batches.push(Batch {
            seed: u64::MAX,
            seed_offset: 0,
        });
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
        for whole in [None, Some(r(0, 0, 10, 6)), Some(r(1, 1, 9, 6))] {
            p.info.whole = whole;
            p.write_exr(&path).unwrap();
            let back = Part::read_exr(&path).unwrap();
            assert_eq!(back.region, p.region);
            assert_eq!(back.resolution, p.resolution);
            assert_eq!(back.info, p.info);
            assert_eq!(back.spp, p.spp);
            let bits = |v: &[Rgb]| -> Vec<[u32; 3]> {
                v.iter().map(|c| c.to_array().map(f32::to_bits)).collect()
            };
            assert_eq!(bits(&back.pixels), bits(&p.pixels));
            assert_eq!(back.channels, p.channels);
            // The same part gives the same bytes.
            assert_eq!(p.to_exr_bytes().unwrap(), p.to_exr_bytes().unwrap());
        }
        // Tile 1 of 3 of the 6 rows: rows 2 and 3.
        let tile = part(r(0, 2, 10, 4), Some(r(0, 0, 10, 6)), Some((1, 3)));
        let back = Part::from_exr_bytes(&tile.to_exr_bytes().unwrap(), &path).unwrap();
        assert_eq!(back, tile);
    }

    #[test]
    fn a_whole_or_tile_that_does_not_fit_the_data_window_is_refused() {
        let path = Path::new("t.exr");
        for (p, expected) in [
            (
                part(r(0, 2, 10, 4), Some(r(0, 3, 10, 6)), None),
                "part of the region 0,3,10,6, which does not hold its data window 0,2,10,4",
            ),
            (
                part(r(0, 2, 10, 4), Some(r(0, 0, 10, 7)), None),
                "part of the region 0,0,10,7, which does not hold",
            ),
            (
                part(r(0, 2, 10, 4), Some(r(0, 0, 10, 6)), Some((2, 3))),
                "tile 2/3 of 0,0,10,6, but its data window 0,2,10,4 is not that band",
            ),
            (
                part(r(0, 0, 10, 6), Some(r(0, 0, 10, 6)), Some((0, 7))),
                "tile 0/7 of 0,0,10,6",
            ),
        ] {
            let bytes = p.to_exr_bytes().unwrap();
            let e = Part::from_exr_bytes(&bytes, path).unwrap_err().to_string();
            assert!(
                e.starts_with("t.exr: not a weft part") && e.contains(expected),
                "{e}"
            );
        }
    }
}
