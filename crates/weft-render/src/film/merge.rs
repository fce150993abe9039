//! The merge of parts: tiles and crops assembled, batches of samples combined.
//!
//! The merged region is what the parts' renders cover together: the bounding box of the
//! regions each part says it belongs to ([`PartInfo::whole`]: the whole image for a tile,
//! the crop for a crop). So a tile missing at an edge of the image leaves a gap like a
//! missing middle one, and batches of a crop merge into that crop. Parts of an older weft
//! do not say; for them the part's own region stands in, and when every part spans the
//! image's width (bands, as tiles are) all rows are taken to be wanted.

use super::Region;
use super::part::Part;
use super::part_info::{Batch, PartInfo};
use crate::Rgb;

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
    /// Parts with different extra channels (AOVs).
    #[error(
        "{part} has the channels [{names}], but {first} has [{first_names}]: parts with different channels cannot be merged"
    )]
    Channels {
        /// The part.
        part: String,
        /// Its extra channels.
        names: String,
        /// The first part.
        first: String,
        /// The first part's extra channels.
        first_names: String,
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
        "{count} pixels of the region {region} are not covered by any part, the first at ({x}, {y}){why}; pass --allow-gaps to merge anyway"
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
        /// What the parts say is missing (the tiles not given), or why the region is what
        /// it is, after a colon; or nothing.
        why: String,
    },
}

/// Merge named parts into one covering the region their renders cover together (see the
/// module doc). Disjoint parts are copied; where parts overlap, each pixel is the mean of
/// theirs weighted by their sample counts and its count is their sum. Pixels no part
/// covers are an error unless `allow_gaps` (they get 0 samples and value 0).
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
        let names = |p: &Part| -> Vec<String> { p.channels.iter().map(|c| c.0.clone()).collect() };
        if names(p) != names(p0) {
            return Err(MergeError::Channels {
                part: name.clone(),
                names: names(p).join(", "),
                first: first.clone(),
                first_names: names(p0).join(", "),
            });
        }
    }
    refuse_shared_samples(parts)?;
    let (region, assumed) = merged_region(parts);
    let rw = region.width() as usize;
    let n = region.area() as usize;
    // Per pixel: the weighted sums, the count, and the one part seen so far (a pixel
    // that only one part holds is copied as it is, bit for bit).
    let mut sums = vec![[0.0f64; 3]; n];
    let mut counts = vec![0u64; n];
    let mut single: Vec<Option<Rgb>> = vec![None; n];
    let mut contributors = vec![0u32; n];
    // The same for the extra channels, `kc` per pixel.
    let kc = p0.channels.len();
    let mut extra_sums = vec![0.0f64; n * kc];
    let mut extra_single = vec![0.0f32; n * kc];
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
            for (c, (_, values)) in p.channels.iter().enumerate() {
                extra_single[j * kc + c] = values[i];
                extra_sums[j * kc + c] += k as f64 * values[i] as f64;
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
        for c in j * kc..(j + 1) * kc {
            if contributors[j] != 1 {
                extra_single[c] = (extra_sums[c] / counts[j] as f64) as f32;
            }
        }
    }
    // A pixel no part covers keeps 0 in every channel.
    let channels = p0
        .channels
        .iter()
        .enumerate()
        .map(|(c, (name, _))| {
            let values = (0..n).map(|j| extra_single[j * kc + c]).collect();
            (name.clone(), values)
        })
        .collect();
    if let Some(j) = first_gap.filter(|_| !allow_gaps) {
        let uncovered = |band: &Region| {
            (band.y0..band.y1).any(|y| {
                (band.x0..band.x1).any(|x| {
                    let j = (y - region.y0) as usize * rw + (x - region.x0) as usize;
                    counts[j] == 0
                })
            })
        };
        let missing = missing_tiles(parts, &uncovered);
        let why = if !missing.is_empty() {
            format!(": {missing}")
        } else if let Some(older) = assumed {
            format!(
                ": {older} does not record the region its render covers (an older weft wrote it), and as every part spans the image's width, every row is taken to be wanted"
            )
        } else {
            String::new()
        };
        return Err(MergeError::Gaps {
            count: gaps,
            region,
            x: region.x0 + (j % rw) as u32,
            y: region.y0 + (j / rw) as u32,
            why,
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
        channels,
        info: PartInfo {
            batches,
            whole: Some(region),
            tile: None,
            ..p0.info.clone()
        },
    })
}

/// An error if two parts share pixels and a batch: the same samples twice.
fn refuse_shared_samples(parts: &[(String, Part)]) -> Result<(), MergeError> {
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
    Ok(())
}

/// The region the parts must cover: the bounding box of the regions their renders cover,
/// each part's own region for a part that does not say. When such a part is there and
/// every part spans the image's width, all rows (older weft's tiles are such bands); the
/// name of the first such part is returned then, for the message.
fn merged_region(parts: &[(String, Part)]) -> (Region, Option<String>) {
    let (_, p0) = &parts[0];
    let wanted = |p: &Part| p.info.whole.unwrap_or(p.region);
    let mut region = parts
        .iter()
        .fold(wanted(p0), |r, (_, p)| r.union(&wanted(p)));
    let older = parts.iter().find(|(_, p)| p.info.whole.is_none());
    let (w, h) = p0.resolution;
    let bands = parts
        .iter()
        .all(|(_, p)| p.region.x0 == 0 && p.region.x1 == w);
    match older {
        Some((name, _)) if bands => {
            region.y0 = 0;
            region.y1 = h;
            (region, Some(name.clone()))
        }
        _ => (region, None),
    }
}

/// The tiles not given of which other tiles are, and whose band holds `uncovered` pixels,
/// as "tile 2/3 of 0,0,40,32 (rows 21 to 31) is missing, ..."; empty if none.
fn missing_tiles(parts: &[(String, Part)], uncovered: &dyn Fn(&Region) -> bool) -> String {
    let mut sets: Vec<(Region, u32)> = Vec::new();
    for (_, p) in parts {
        if let (Some(whole), Some((_, n))) = (p.info.whole, p.info.tile) {
            if !sets.contains(&(whole, n)) {
                sets.push((whole, n));
            }
        }
    }
    let mut missing = Vec::new();
    for (whole, n) in sets {
        let given = |i: u32| {
            parts
                .iter()
                .any(|(_, p)| p.info.whole == Some(whole) && p.info.tile == Some((i, n)))
        };
        for i in (0..n).filter(|&i| !given(i)) {
            if let Some(band) = whole.band(i, n).filter(|b| uncovered(b)) {
                missing.push(format!(
                    "tile {i}/{n} of {whole} (rows {} to {}) is missing",
                    band.y0,
                    band.y1 - 1
                ));
            }
        }
    }
    const SHOWN: usize = 8;
    if missing.len() > SHOWN {
        let more = missing.len() - SHOWN;
        missing.truncate(SHOWN);
        missing.push(format!("and {more} more tiles"));
    }
    missing.join(", ")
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
            whole: Some(Region::full((10, 6))),
            tile: None,
        }
    }

    fn part(region: Region, value: f32, spp: u32, offset: u64) -> Part {
        let n = region.area() as usize;
        Part {
            resolution: (10, 6),
            region,
            pixels: (0..n).map(|i| Rgb::new(value, i as f32, 0.5)).collect(),
            spp: vec![spp; n],
            channels: Vec::new(),
            info: info(offset),
        }
    }

    fn r(x0: u32, y0: u32, x1: u32, y1: u32) -> Region {
        Region { x0, y0, x1, y1 }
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

    /// Extra channels (AOVs) merge as the radiance does: tiles copied bit for bit, batches
    /// weighted by their sample counts; parts with other channels are refused.
    #[test]
    fn extra_channels_merge_as_the_radiance() {
        let with = |mut p: Part, scale: f32| {
            let n = p.pixels.len();
            p.channels = vec![
                (
                    "dd.T".into(),
                    (0..n).map(|i| scale * i as f32 + 0.1).collect(),
                ),
                ("nn.X".into(), vec![-scale; n]),
            ];
            p
        };
        let full = with(part(r(0, 0, 10, 6), 0.3, 4, 0), 1.0);
        let split = |y0: usize, y1: usize| Part {
            region: r(0, y0 as u32, 10, y1 as u32),
            pixels: full.pixels[y0 * 10..y1 * 10].to_vec(),
            spp: full.spp[y0 * 10..y1 * 10].to_vec(),
            channels: full
                .channels
                .iter()
                .map(|(n, v)| (n.clone(), v[y0 * 10..y1 * 10].to_vec()))
                .collect(),
            ..full.clone()
        };
        let merged = merge(
            &[("b".into(), split(3, 6)), ("a".into(), split(0, 3))],
            false,
        );
        let merged = merged.unwrap();
        assert_eq!(merged, full);
        assert_eq!(merged.to_exr_bytes().unwrap(), full.to_exr_bytes().unwrap());

        // Batches of 4 and 12 samples: the mean weighted 1:3.
        let mut b = with(part(r(0, 0, 10, 6), 0.3, 12, 1), 2.0);
        b.spp = vec![12; 60];
        let merged = merge(&[("a".into(), full.clone()), ("b".into(), b)], false).unwrap();
        assert_eq!(merged.spp[7], 16);
        let dd = &merged.channels[0].1;
        assert!((dd[7] - (7.1 + 3.0 * 14.1) / 4.0).abs() < 1e-5, "{}", dd[7]);
        assert!((merged.channels[1].1[0] - (-1.0 - 6.0) / 4.0).abs() < 1e-6);

        let mut other = with(part(r(0, 0, 10, 6), 0.3, 4, 2), 1.0);
        other.channels.pop();
        let e = merge(&[("a".into(), full), ("c".into(), other)], false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "c has the channels [dd.T], but a has [dd.T, nn.X]: parts with different channels cannot be merged"
        );
    }

    /// Tile `i` of `n` of the 10x6 image, as `--tile i/n` writes it.
    fn tile(i: u32, n: u32) -> Part {
        let band = Region::full((10, 6)).band(i, n).unwrap();
        let mut p = part(band, 1.0, 2, 0);
        p.info.tile = Some((i, n));
        p
    }

    fn named(parts: &[Part]) -> Vec<(String, Part)> {
        parts
            .iter()
            .enumerate()
            .map(|(i, p)| (format!("t{i}.exr"), p.clone()))
            .collect()
    }

    #[test]
    fn a_missing_tile_is_refused_wherever_it_is() {
        // Three tiles of 6 rows: rows 0-1, 2-3, 4-5.
        let t: Vec<Part> = (0..3).map(|i| tile(i, 3)).collect();
        let merged = merge(&named(&t), false).unwrap();
        assert_eq!(merged.region, r(0, 0, 10, 6));
        assert_eq!(merged.info.whole, Some(r(0, 0, 10, 6)));
        assert_eq!(merged.info.tile, None);
        for (missing, first, rows) in [
            (0, (0, 0), "rows 0 to 1"),
            (1, (0, 2), "rows 2 to 3"),
            (2, (0, 4), "rows 4 to 5"),
        ] {
            let given: Vec<Part> = (0..3)
                .filter(|&i| i != missing)
                .map(|i| t[i].clone())
                .collect();
            let e = merge(&named(&given), false).unwrap_err().to_string();
            let expected = format!(
                "20 pixels of the region 0,0,10,6 are not covered by any part, the first at ({}, {}): tile {missing}/3 of 0,0,10,6 ({rows}) is missing; pass --allow-gaps",
                first.0, first.1
            );
            assert!(e.starts_with(&expected), "{e}");
            let merged = merge(&named(&given), true).unwrap();
            assert_eq!(merged.region, r(0, 0, 10, 6));
            assert_eq!(merged.spp.iter().filter(|&&k| k == 0).count(), 20);
        }
        // Only the middle tile: both edges are named.
        let e = merge(&named(&t[1..2]), false).unwrap_err().to_string();
        assert!(
            e.contains("40 pixels")
                && e.contains("tile 0/3 of 0,0,10,6 (rows 0 to 1) is missing, tile 2/3"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_piece_at_any_edge_or_corner_is_refused() {
        // A 2x2 grid of pieces of the whole 10x6 image: columns 0-4 and 5-9, rows 0-2
        // and 3-5.
        let pieces = [
            ("top left", r(0, 0, 5, 3)),
            ("top right", r(5, 0, 10, 3)),
            ("bottom left", r(0, 3, 5, 6)),
            ("bottom right", r(5, 3, 10, 6)),
        ];
        let all: Vec<Part> = pieces.iter().map(|&(_, p)| part(p, 1.0, 2, 0)).collect();
        assert_eq!(merge(&named(&all), false).unwrap().region, r(0, 0, 10, 6));
        for (k, (name, piece)) in pieces.iter().enumerate() {
            let given: Vec<Part> = (0..4).filter(|&i| i != k).map(|i| all[i].clone()).collect();
            let e = merge(&named(&given), false).unwrap_err().to_string();
            let expected = format!(
                "15 pixels of the region 0,0,10,6 are not covered by any part, the first at ({}, {}); pass --allow-gaps",
                piece.x0, piece.y0
            );
            assert!(e.starts_with(&expected), "{name}: {e}");
        }
        // The left and the right halves, and the top and the bottom halves, each alone.
        for (name, half) in [
            ("left", r(0, 0, 5, 6)),
            ("right", r(5, 0, 10, 6)),
            ("top", r(0, 0, 10, 3)),
            ("bottom", r(0, 3, 10, 6)),
        ] {
            let e = merge(&named(&[part(half, 1.0, 2, 0)]), false)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("30 pixels of the region 0,0,10,6"),
                "{name}: {e}"
            );
        }
    }

    #[test]
    fn batches_of_a_crop_merge_into_the_crop() {
        // A full-width crop: its whole is the crop, so no rows outside it are wanted.
        let crop = r(0, 2, 10, 4);
        let mut a = part(crop, 1.0, 1, 0);
        let mut b = part(crop, 4.0, 3, 1);
        a.info.whole = Some(crop);
        b.info.whole = Some(crop);
        let merged = merge(&named(&[a, b]), false).unwrap();
        assert_eq!(merged.region, crop);
        assert_eq!(merged.info.whole, Some(crop));
        assert!(merged.spp.iter().all(|&k| k == 4));
    }

    #[test]
    fn parts_of_an_older_weft_fall_back_to_bands_of_whole_rows() {
        let older = |region: Region, offset: u64| {
            let mut p = part(region, 1.0, 2, offset);
            p.info.whole = None;
            p
        };
        // Full-width bands: every row is wanted, and the message says why.
        for given in [
            vec![older(r(0, 0, 10, 2), 0), older(r(0, 2, 10, 4), 0)],
            vec![older(r(0, 2, 10, 4), 0), older(r(0, 4, 10, 6), 0)],
        ] {
            let e = merge(&named(&given), false).unwrap_err().to_string();
            assert!(
                e.contains("20 pixels of the region 0,0,10,6")
                    && e.contains(": t0.exr does not record the region its render covers (an older weft wrote it)"),
                "{e}"
            );
            assert_eq!(merge(&named(&given), true).unwrap().region, r(0, 0, 10, 6));
        }
        // One older part among new tiles: the tiles say what is wanted.
        let given = vec![older(r(0, 0, 10, 2), 0), tile(1, 3)];
        let e = merge(&named(&given), false).unwrap_err().to_string();
        assert!(
            e.contains("tile 2/3 of 0,0,10,6 (rows 4 to 5) is missing"),
            "{e}"
        );
        // Older crops that are not full width: their bounding box, as before.
        let given = vec![older(r(0, 0, 5, 3), 0), older(r(5, 0, 10, 3), 0)];
        assert_eq!(merge(&named(&given), false).unwrap().region, r(0, 0, 10, 3));
    }
}
