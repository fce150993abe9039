//! Parts: renders of a region of an image (a crop, a tile, a batch of samples) as OpenEXR
//! files that carry what is needed to merge them, and the merge itself.
//!
//! A part's EXR has the channels R, G, B (linear, f32) and `spp` (u32, the samples each
//! pixel took). Its display window is the whole image and its data window the region
//! rendered. One text attribute, `weft.part`, holds `version=..;sceneHash=..;batches=..`: the
//! weft version, the hash of the scene and settings it was rendered with, and the batches
//! of samples it holds as `seed:offset` pairs. (One attribute, because the EXR writer
//! stores several in no fixed order, and a merge of tiles must give the very bytes of the
//! single render.)
//!
//! [`merge`] assembles disjoint parts and combines overlapping parts of different batches
//! per pixel, weighted by their sample counts.

use std::path::{Path, PathBuf};

use exr::prelude::{
    AnyChannel, AnyChannels, AttributeValue, Blocks, Compression, Encoding, FlatSamples,
    ImageAttributes, IntegerBounds, Layer, LayerAttributes, LineOrder, ReadChannels, ReadLayers,
    SmallVec, Text, Vec2, WritableImage, read,
};

use super::{Film, Image as FilmImage, Region};
use crate::Rgb;

/// The name of the EXR attribute that holds a part's description.
pub const PART_ATTRIBUTE: &str = "weft.part";

/// A batch of samples: the scene seed and the seed offset it was rendered with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Batch {
    /// The scene seed.
    pub seed: u64,
    /// The seed offset.
    pub seed_offset: u64,
}

/// What a part is a part of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    /// The weft version that rendered it.
    pub version: String,
    /// The hash of the scene and the settings that change pixels, as hex.
    pub scene_hash: String,
    /// The batches of samples in it, without repeats.
    pub batches: Vec<Batch>,
}

impl PartInfo {
    fn to_text(&self) -> String {
        let batches: Vec<String> = self
            .batches
            .iter()
            .map(|b| format!("{}:{}", b.seed, b.seed_offset))
            .collect();
        format!(
            "version={};sceneHash={};batches={}",
            self.version,
            self.scene_hash,
            batches.join(",")
        )
    }

    fn from_text(text: &str) -> Result<PartInfo, String> {
        let (mut version, mut hash, mut batches) = (None, None, None);
        for field in text.split(';') {
            let (key, value) = field
                .split_once('=')
                .ok_or_else(|| format!("'{field}' is not key=value"))?;
            match key {
                "version" => version = Some(value.to_owned()),
                "sceneHash" => hash = Some(value.to_owned()),
                "batches" => {
                    let mut list = Vec::new();
                    for b in value.split(',') {
                        let parsed = b.split_once(':').and_then(|(s, o)| {
                            Some(Batch {
                                seed: s.parse().ok()?,
                                seed_offset: o.parse().ok()?,
                            })
                        });
                        list.push(parsed.ok_or_else(|| format!("bad batch '{b}'"))?);
                    }
                    batches = Some(list);
                }
                _ => {}
            }
        }
        Ok(PartInfo {
            version: version.ok_or("no version")?,
            scene_hash: hash.ok_or("no sceneHash")?,
            batches: batches.ok_or("no batches")?,
        })
    }
}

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
        Part {
            resolution: film.resolution(),
            region: film.region(),
            pixels: film.image().pixels,
            spp: film.sample_counts(),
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
        let channels = AnyChannels::sort(SmallVec::from_vec(vec![
            channel("R", |p| p.x),
            channel("G", |p| p.y),
            channel("B", |p| p.z),
            AnyChannel::new("spp", FlatSamples::U32(self.spp.clone())),
        ]));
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
        Ok(Part {
            resolution: (display.size.0 as u32, display.size.1 as u32),
            region: Region {
                x0: pos.0 as u32,
                y0: pos.1 as u32,
                x1: pos.0 as u32 + size.0 as u32,
                y1: pos.1 as u32 + size.1 as u32,
            },
            pixels,
            spp,
            info,
        })
    }
}

/// Why parts cannot be merged. Each names the part at fault by the name it was given.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// Nothing to merge.
    #[error("no parts to merge")]
    Empty,
    /// Parts of images of different sizes.
    #[error(
        "{part} is a {w}x{h} image, but {first} is {w0}x{h0}: parts of different image sizes cannot be merged"
    )]
    Size {
        /// The part.
        part: String,
        /// Its size.
        w: u32,
        /// Its size.
        h: u32,
        /// The first part.
        first: String,
        /// The first part's size.
        w0: u32,
        /// The first part's size.
        h0: u32,
    },
    /// Parts of different scenes, settings or weft versions.
    #[error(
        "{part} is from a different scene or settings than {first} (scene hash {}, weft {}, against {}, weft {})",
        info.scene_hash, info.version, first_info.scene_hash, first_info.version
    )]
    Scene {
        /// The part.
        part: String,
        /// What it is a part of.
        info: Box<PartInfo>,
        /// The first part.
        first: String,
        /// What the first part is a part of.
        first_info: Box<PartInfo>,
    },
    /// Two parts hold the same samples of the same pixels.
    #[error(
        "{a} and {b} overlap (pixels {overlap}) with the same samples (seed {seed}, seed offset {offset}): they cannot be combined; render one of them with another --seed-offset"
    )]
    Overlap {
        /// One part.
        a: String,
        /// The other.
        b: String,
        /// The shared pixels.
        overlap: Region,
        /// The shared batch's seed.
        seed: u64,
        /// The shared batch's offset.
        offset: u64,
    },
    /// Pixels no part covers.
    #[error(
        "{count} pixels of the region {region} are not covered by any part, the first at ({x}, {y}); pass --allow-gaps to merge anyway"
    )]
    Gaps {
        /// How many.
        count: u64,
        /// The merged region.
        region: Region,
        /// The first uncovered pixel.
        x: u32,
        /// The first uncovered pixel.
        y: u32,
    },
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

/// Merge named parts into one covering the bounding box of their regions. Disjoint parts
/// are copied; where parts overlap, each pixel is the mean of theirs weighted by their
/// sample counts and its count is their sum. Pixels no part covers are an error unless
/// `allow_gaps` (they get 0 samples and value 0).
pub fn merge(parts: &[(String, Part)], allow_gaps: bool) -> Result<Part, MergeError> {
    let Some((first, p0)) = parts.first() else {
        return Err(MergeError::Empty);
    };
    for (name, p) in parts {
        if p.resolution != p0.resolution {
            return Err(MergeError::Size {
                part: name.clone(),
                w: p.resolution.0,
                h: p.resolution.1,
                first: first.clone(),
                w0: p0.resolution.0,
                h0: p0.resolution.1,
            });
        }
        if p.info.scene_hash != p0.info.scene_hash || p.info.version != p0.info.version {
            return Err(MergeError::Scene {
                part: name.clone(),
                info: Box::new(p.info.clone()),
                first: first.clone(),
                first_info: Box::new(p0.info.clone()),
            });
        }
    }
    for (i, (a, pa)) in parts.iter().enumerate() {
        for (b, pb) in &parts[i + 1..] {
            if !pa.region.overlaps(&pb.region) {
                continue;
            }
            if let Some(shared) = pa.info.batches.iter().find(|x| pb.info.batches.contains(x)) {
                let overlap = Region {
                    x0: pa.region.x0.max(pb.region.x0),
                    y0: pa.region.y0.max(pb.region.y0),
                    x1: pa.region.x1.min(pb.region.x1),
                    y1: pa.region.y1.min(pb.region.y1),
                };
                return Err(MergeError::Overlap {
                    a: a.clone(),
                    b: b.clone(),
                    overlap,
                    seed: shared.seed,
                    offset: shared.seed_offset,
                });
            }
        }
    }

    let mut region = parts.iter().skip(1).fold(p0.region, |r, (_, p)| Region {
        x0: r.x0.min(p.region.x0),
        y0: r.y0.min(p.region.y0),
        x1: r.x1.max(p.region.x1),
        y1: r.y1.max(p.region.y1),
    });
    // Tiles are bands of whole rows, and together they are the whole image: a missing
    // first or last tile is a gap like a missing middle one, not a smaller image.
    let (w, h) = p0.resolution;
    if parts
        .iter()
        .all(|(_, p)| p.region.x0 == 0 && p.region.x1 == w)
    {
        region.y0 = 0;
        region.y1 = h;
    }
    let rw = region.width() as usize;
    let n = region.area() as usize;
    // Per pixel: the weighted sums, the count, and the one part seen so far (a pixel
    // that only one part holds is copied as it is, bit for bit).
    let mut sums = vec![[0.0f64; 3]; n];
    let mut counts = vec![0u64; n];
    let mut single: Vec<Option<Rgb>> = vec![None; n];
    let mut contributors = vec![0u32; n];
    for (_, p) in parts {
        let pw = p.region.width() as usize;
        for (i, (&m, &k)) in p.pixels.iter().zip(&p.spp).enumerate() {
            let x = p.region.x0 as usize + i % pw - region.x0 as usize;
            let y = p.region.y0 as usize + i / pw - region.y0 as usize;
            let j = y * rw + x;
            if k == 0 {
                continue;
            }
            contributors[j] += 1;
            single[j] = Some(m);
            counts[j] += k as u64;
            for (s, v) in sums[j].iter_mut().zip(m.to_array()) {
                *s += k as f64 * v as f64;
            }
        }
    }
    let mut pixels = vec![Rgb::ZERO; n];
    let mut spp = vec![0u32; n];
    let mut gaps = 0u64;
    let mut first_gap = None;
    for j in 0..n {
        if counts[j] == 0 {
            gaps += 1;
            first_gap.get_or_insert(j);
            continue;
        }
        spp[j] = u32::try_from(counts[j]).unwrap_or(u32::MAX);
        pixels[j] = if contributors[j] == 1 {
            single[j].expect("one contributor")
        } else {
            let c = counts[j] as f64;
            Rgb::new(
                (sums[j][0] / c) as f32,
                (sums[j][1] / c) as f32,
                (sums[j][2] / c) as f32,
            )
        };
    }
    if let Some(j) = first_gap.filter(|_| !allow_gaps) {
        return Err(MergeError::Gaps {
            count: gaps,
            region,
            x: region.x0 + (j % rw) as u32,
            y: region.y0 + (j / rw) as u32,
        });
    }
    let mut batches: Vec<Batch> = Vec::new();
    for (_, p) in parts {
        for b in &p.info.batches {
            if !batches.contains(b) {
                batches.push(*b);
            }
        }
    }
    Ok(Part {
        resolution: p0.resolution,
        region,
        pixels,
        spp,
        info: PartInfo {
            batches,
            ..p0.info.clone()
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(offset: u64) -> PartInfo {
        PartInfo {
            version: "0.1.0".into(),
            scene_hash: "abc123".into(),
            batches: vec![Batch {
                seed: 5,
                seed_offset: offset,
            }],
        }
    }

    fn part(region: Region, value: f32, spp: u32, offset: u64) -> Part {
        let n = region.area() as usize;
        Part {
            resolution: (10, 6),
            region,
            pixels: (0..n).map(|i| Rgb::new(value, i as f32, 0.5)).collect(),
            spp: vec![spp; n],
            info: info(offset),
        }
    }

    fn r(x0: u32, y0: u32, x1: u32, y1: u32) -> Region {
        Region { x0, y0, x1, y1 }
    }

    #[test]
    fn exr_round_trip_keeps_everything() {
        let mut p = part(r(2, 1, 9, 5), 0.25, 3, 7);
        p.spp[4] = 0;
        p.pixels[3] = Rgb::new(1e30, -0.0, f32::MIN_POSITIVE);
        p.info.batches.push(Batch {
            seed: u64::MAX,
            seed_offset: 0,
        });
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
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
        // The same part gives the same bytes.
        assert_eq!(p.to_exr_bytes().unwrap(), p.to_exr_bytes().unwrap());
    }

    #[test]
    fn disjoint_tiles_assemble_bit_for_bit() {
        let full = part(r(0, 0, 10, 6), 0.3, 4, 0);
        let split = |y0: u32, y1: u32| {
            let w = 10usize;
            Part {
                region: r(0, y0, 10, y1),
                pixels: full.pixels[y0 as usize * w..y1 as usize * w].to_vec(),
                spp: full.spp[y0 as usize * w..y1 as usize * w].to_vec(),
                ..full.clone()
            }
        };
        let parts = vec![("b".into(), split(2, 6)), ("a".into(), split(0, 2))];
        let merged = merge(&parts, false).unwrap();
        assert_eq!(merged, full);
        assert_eq!(merged.to_exr_bytes().unwrap(), full.to_exr_bytes().unwrap());
    }

    #[test]
    fn batches_combine_weighted_by_sample_counts() {
        let a = part(r(0, 0, 10, 6), 1.0, 1, 0);
        let b = part(r(0, 0, 10, 6), 4.0, 3, 1);
        let merged = merge(&[("a".into(), a), ("b".into(), b)], false).unwrap();
        assert!(merged.spp.iter().all(|&k| k == 4));
        // (1 * 1 + 3 * 4) / 4 = 3.25.
        assert!(merged.pixels.iter().all(|p| p.x == 3.25));
        assert_eq!(merged.info.batches.len(), 2);
    }

    #[test]
    fn incompatible_parts_are_refused_by_name() {
        let a = part(r(0, 0, 10, 3), 1.0, 2, 0);
        let same_batch = part(r(0, 2, 10, 6), 1.0, 2, 0);
        let e = merge(
            &[("a.exr".into(), a.clone()), ("b.exr".into(), same_batch)],
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("a.exr and b.exr overlap") && e.contains("0,2,10,3"),
            "{e}"
        );

        let mut other = part(r(0, 3, 10, 6), 1.0, 2, 0);
        other.info.scene_hash = "def456".into();
        let e = merge(
            &[("a.exr".into(), a.clone()), ("c.exr".into(), other)],
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("c.exr is from a different scene"), "{e}");

        let mut bigger = part(r(0, 3, 10, 6), 1.0, 2, 0);
        bigger.resolution = (12, 6);
        let e = merge(
            &[("a.exr".into(), a.clone()), ("d.exr".into(), bigger)],
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("d.exr is a 12x6 image"), "{e}");

        let gap = part(r(0, 4, 10, 6), 1.0, 2, 0);
        let parts = [("a.exr".into(), a), ("e.exr".into(), gap)];
        let e = merge(&parts, false).unwrap_err().to_string();
        assert!(e.contains("10 pixels") && e.contains("(0, 3)"), "{e}");
        let merged = merge(&parts, true).unwrap();
        assert_eq!(merged.spp[30..40], [0; 10]);
    }

    #[test]
    fn a_missing_edge_tile_is_a_gap() {
        let top = part(r(0, 0, 10, 2), 1.0, 2, 0);
        let middle = part(r(0, 2, 10, 4), 1.0, 2, 0);
        let bottom = part(r(0, 4, 10, 6), 1.0, 2, 0);
        for parts in [[&top, &middle], [&middle, &bottom]] {
            let named: Vec<(String, Part)> = parts
                .iter()
                .map(|p| ("t.exr".into(), (*p).clone()))
                .collect();
            let e = merge(&named, false).unwrap_err().to_string();
            assert!(e.contains("20 pixels") && e.contains("0,0,10,6"), "{e}");
            let merged = merge(&named, true).unwrap();
            assert_eq!(merged.region, r(0, 0, 10, 6));
        }
    }
}
