//! Checkpoints: a progressive render's film and totals on disk, so it can be resumed
//! exactly.
//!
//! The format (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `WEFTCKPT` |
//! | 4 | format version ([`CHECKPOINT_VERSION`]) |
//! | 16 | scene hash (the caller's; see [`Checkpoint::scene_hash`]) |
//! | 8 + n | the job description: its length, then UTF-8 text |
//! | 8 | image width, height (u32 each) |
//! | 16 | region x0, y0, x1, y1 (u32 each) |
//! | 4 | tile size |
//! | 32 | render time in nanoseconds, samples, rays, dropped samples (u64 each) |
//! | 88 per pixel | taken, finite samples (u32 each); sum of weights, weighted sums (3), sums (3), sums of squares (3) (f64 each), row-major over the region |
//! | 8 | xxh3-64 checksum of every byte before it |
//!
//! That is version 1, which a film without extra channels is written in (its bytes are
//! what they were before channels existed). A film with `k` extra channels (AOVs) is
//! written in version 2: after the 32 bytes of figures come `k` (u32) and each channel's
//! name (its length as u32, then UTF-8), and each pixel record is followed by the `k`
//! channels' weighted sums (f64 each).
//!
//! Versions 1 and 2 hold films that give each sample to its own pixel (box filters; the
//! sums of squares are then plain, every weight being 1). A splatting film (a Gaussian
//! filter, [`Reconstruction::Splat`]) is written in version 3: as version 2, its channel
//! count possibly 0, and each pixel record's ten sums, which are `Σw`, `ΣwL`, `Σw²L` and
//! `Σw²L²`, followed by `Σw²` (f64) before the channels' sums. The film read says which
//! it is, and a render refuses to continue a film of the other kind (an older weft's
//! Gaussian renders were not splatted, so their checkpoints cannot be resumed by this one).
//!
//! A file that is shorter or longer than its header says, has another magic or version,
//! or fails its checksum is refused as a whole; nothing is half-loaded.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::film::{Film, PixelAccumulator, Reconstruction, Region};
use crate::renderer::PassStats;

/// The first bytes of every checkpoint.
pub const CHECKPOINT_MAGIC: [u8; 8] = *b"WEFTCKPT";

/// The newest version of the format, which this build writes for splatting films; it
/// reads and writes the two before it too.
pub const CHECKPOINT_VERSION: u32 = 3;

/// The version of a checkpoint of a film without extra channels, one pixel per sample.
const PLAIN_VERSION: u32 = 1;

/// The version of a checkpoint of a film with extra channels, one pixel per sample.
const CHANNELS_VERSION: u32 = 2;

/// The most extra channels, and the longest channel name, a checkpoint may declare.
const MAX_CHANNELS: u32 = 4096;
const MAX_NAME_BYTES: u32 = 4096;

/// Bytes per pixel record.
const PIXEL_BYTES: usize = 8 + 10 * 8;

/// A progressive render's state.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    /// A hash of everything the pixels depend on (scene content and settings), computed by
    /// the caller; a resume compares it with the scene at hand.
    pub scene_hash: [u8; 16],
    /// The caller's description of the job (how to continue it), kept verbatim.
    pub job: String,
    /// The film: each pixel's sums and sample count.
    pub film: Film,
    /// Totals of the passes so far.
    pub stats: PassStats,
}

/// Why a checkpoint cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("checkpoint {}: {kind}", path.display())]
pub struct CheckpointError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub kind: CheckpointErrorKind,
}

/// What is wrong with a checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointErrorKind {
    /// It cannot be read or written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// It is not a file that can be read: missing, a directory, a device, too large.
    #[error("{0}")]
    Input(#[from] crate::input::InputError),
    /// It does not start with the magic bytes.
    #[error("not a weft checkpoint (it does not start with WEFTCKPT)")]
    NotACheckpoint,
    /// It is shorter than its header says.
    #[error("truncated: {len} bytes, but its header needs {needed}; it was cut short")]
    Truncated {
        /// Bytes in the file.
        len: usize,
        /// Bytes needed.
        needed: usize,
    },
    /// It has bytes past its end.
    #[error("{len} bytes, but its header describes {expected}: extra bytes at the end")]
    TooLong {
        /// Bytes in the file.
        len: usize,
        /// Bytes expected.
        expected: usize,
    },
    /// It was written in another format version.
    #[error(
        "format version {found}, but this weft reads versions {PLAIN_VERSION} to {CHECKPOINT_VERSION}"
    )]
    Version {
        /// The file's version.
        found: u32,
    },
    /// The checksum does not match the content.
    #[error(
        "checksum mismatch (stored {stored:016x}, computed {computed:016x}): the file is corrupted"
    )]
    Checksum {
        /// Stored.
        stored: u64,
        /// Computed.
        computed: u64,
    },
    /// A field is out of range.
    #[error("{0}")]
    Invalid(String),
}

/// A checkpoint to write, borrowing the film of a render in progress.
#[derive(Clone, Copy, Debug)]
pub struct CheckpointRef<'a> {
    /// See [`Checkpoint::scene_hash`].
    pub scene_hash: [u8; 16],
    /// See [`Checkpoint::job`].
    pub job: &'a str,
    /// See [`Checkpoint::film`].
    pub film: &'a Film,
    /// See [`Checkpoint::stats`].
    pub stats: PassStats,
}

impl CheckpointRef<'_> {
    /// The checkpoint as bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let film = self.film;
        let region = film.region();
        let pixels = film.accumulators();
        let names = film.channel_names();
        let k = names.len();
        let channel_sums = film.channel_sums();
        let splat = film.reconstruction() == Reconstruction::Splat;
        let record = PIXEL_BYTES + 8 * (k + usize::from(splat));
        let mut b = Vec::with_capacity(128 + self.job.len() + pixels.len() * record);
        b.extend_from_slice(&CHECKPOINT_MAGIC);
        let version = match (splat, k) {
            (true, _) => CHECKPOINT_VERSION,
            (false, 0) => PLAIN_VERSION,
            (false, _) => CHANNELS_VERSION,
        };
        b.extend_from_slice(&version.to_le_bytes());
        b.extend_from_slice(&self.scene_hash);
        b.extend_from_slice(&(self.job.len() as u64).to_le_bytes());
        b.extend_from_slice(self.job.as_bytes());
        let (w, h) = film.resolution();
        for v in [
            w,
            h,
            region.x0,
            region.y0,
            region.x1,
            region.y1,
            film.tile_size(),
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let s = &self.stats;
        let nanos = u64::try_from(s.time.as_nanos()).unwrap_or(u64::MAX);
        for v in [nanos, s.samples, s.rays, s.dropped] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        if version != PLAIN_VERSION {
            b.extend_from_slice(&(k as u32).to_le_bytes());
            for name in names {
                b.extend_from_slice(&(name.len() as u32).to_le_bytes());
                b.extend_from_slice(name.as_bytes());
            }
        }
        for (j, p) in pixels.iter().enumerate() {
            b.extend_from_slice(&p.taken.to_le_bytes());
            b.extend_from_slice(&p.n.to_le_bytes());
            let sums = [p.sum_w]
                .into_iter()
                .chain(p.sum_wl)
                .chain(p.sum_w2l)
                .chain(p.sum_w2l2)
                .chain(splat.then_some(p.sum_w2));
            for v in sums {
                b.extend_from_slice(&v.to_le_bytes());
            }
            for v in &channel_sums[j * k..(j + 1) * k] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        let sum = xxhash_rust::xxh3::xxh3_64(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Write the checkpoint to `path` atomically (temporary file, fsync, rename).
    pub fn write(&self, path: &Path) -> Result<(), CheckpointError> {
        crate::atomic::write_atomic(path, &self.to_bytes()).map_err(|e| CheckpointError {
            path: path.to_owned(),
            kind: e.into(),
        })
    }
}

impl Checkpoint {
    /// A borrowed view, for writing.
    pub fn borrowed(&self) -> CheckpointRef<'_> {
        CheckpointRef {
            scene_hash: self.scene_hash,
            job: &self.job,
            film: &self.film,
            stats: self.stats,
        }
    }

    /// The checkpoint as bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.borrowed().to_bytes()
    }

    /// Read a checkpoint from bytes; every check passes or nothing is returned.
    pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, CheckpointErrorKind> {
        let mut r = Reader { bytes, at: 0 };
        let magic = r.take(8).map_err(|e| {
            // A short prefix of the magic is a cut-short checkpoint, anything else is not one.
            if CHECKPOINT_MAGIC.starts_with(bytes) {
                e
            } else {
                CheckpointErrorKind::NotACheckpoint
            }
        })?;
        if magic != CHECKPOINT_MAGIC {
            return Err(CheckpointErrorKind::NotACheckpoint);
        }
        let version = r.u32()?;
        if !(PLAIN_VERSION..=CHECKPOINT_VERSION).contains(&version) {
            return Err(CheckpointErrorKind::Version { found: version });
        }
        let splat = version == CHECKPOINT_VERSION;
        let scene_hash: [u8; 16] = r.take(16)?.try_into().expect("16 bytes");
        let job_len = r.u64()?;
        let job_len = usize::try_from(job_len)
            .ok()
            .filter(|&n| n <= bytes.len())
            .ok_or(CheckpointErrorKind::Truncated {
                len: bytes.len(),
                needed: job_len.try_into().unwrap_or(usize::MAX),
            })?;
        let job = std::str::from_utf8(r.take(job_len)?)
            .map_err(|_| CheckpointErrorKind::Invalid("the job description is not UTF-8".into()))?
            .to_owned();
        let (w, h) = (r.u32()?, r.u32()?);
        let region = Region {
            x0: r.u32()?,
            y0: r.u32()?,
            x1: r.u32()?,
            y1: r.u32()?,
        };
        let tile_size = r.u32()?;
        let (nanos, samples, rays, dropped) = (r.u64()?, r.u64()?, r.u64()?, r.u64()?);
        let mut names = Vec::new();
        if version != PLAIN_VERSION {
            let k = r.u32()?;
            // Version 2 is only written for a film with channels.
            let least = u32::from(version == CHANNELS_VERSION);
            if k < least || k > MAX_CHANNELS {
                return Err(CheckpointErrorKind::Invalid(format!(
                    "{k} extra channels, expected {least} to {MAX_CHANNELS}"
                )));
            }
            for _ in 0..k {
                let len = r.u32()?;
                if len == 0 || len > MAX_NAME_BYTES {
                    return Err(CheckpointErrorKind::Invalid(format!(
                        "a channel name of {len} bytes, expected 1 to {MAX_NAME_BYTES}"
                    )));
                }
                let name = std::str::from_utf8(r.take(len as usize)?).map_err(|_| {
                    CheckpointErrorKind::Invalid("a channel name is not UTF-8".into())
                })?;
                names.push(name.to_owned());
            }
        }
        let k = names.len();
        if !region.fits((w, h)) || tile_size == 0 {
            return Err(CheckpointErrorKind::Invalid(format!(
                "region {region} of a {w}x{h} image with tiles of {tile_size} is not valid"
            )));
        }
        // The whole length is known now: report a short file as cut short, not as corrupt.
        let needed = (region.area() as usize)
            .checked_mul(PIXEL_BYTES + 8 * (k + usize::from(splat)))
            .and_then(|n| n.checked_add(r.at + 8))
            .unwrap_or(usize::MAX);
        if bytes.len() < needed {
            return Err(CheckpointErrorKind::Truncated {
                len: bytes.len(),
                needed,
            });
        }
        if bytes.len() > needed {
            return Err(CheckpointErrorKind::TooLong {
                len: bytes.len(),
                expected: needed,
            });
        }
        let body = &bytes[..needed - 8];
        let stored = u64::from_le_bytes(bytes[needed - 8..].try_into().expect("8 bytes"));
        let computed = xxhash_rust::xxh3::xxh3_64(body);
        if stored != computed {
            return Err(CheckpointErrorKind::Checksum { stored, computed });
        }
        let mut pixels = Vec::with_capacity(region.area() as usize);
        let mut channel_sums = Vec::with_capacity(region.area() as usize * k);
        for _ in 0..region.area() {
            let taken = r.u32()?;
            let n = r.u32()?;
            let mut f = [0.0f64; 11];
            for v in &mut f[..10 + usize::from(splat)] {
                *v = r.f64()?;
            }
            if n > taken || f.iter().any(|v| !v.is_finite()) {
                return Err(CheckpointErrorKind::Invalid(format!(
                    "pixel record {} is not valid",
                    pixels.len()
                )));
            }
            pixels.push(PixelAccumulator {
                sum_w: f[0],
                sum_wl: [f[1], f[2], f[3]],
                sum_w2l: [f[4], f[5], f[6]],
                sum_w2l2: [f[7], f[8], f[9]],
                sum_w2: f[10],
                n,
                taken,
            });
            for _ in 0..k {
                let v = r.f64()?;
                if !v.is_finite() {
                    return Err(CheckpointErrorKind::Invalid(format!(
                        "pixel record {} has a channel sum that is not finite",
                        pixels.len() - 1
                    )));
                }
                channel_sums.push(v);
            }
        }
        let reconstruction = if splat {
            Reconstruction::Splat
        } else {
            Reconstruction::Pixel
        };
        let mut film = Film::with_channels((w, h), region, tile_size, names, reconstruction)
            .map_err(|e| CheckpointErrorKind::Invalid(e.to_string()))?;
        film.set_accumulators(&pixels)
            .map_err(|e| CheckpointErrorKind::Invalid(e.to_string()))?;
        film.set_channel_sums(&channel_sums)
            .map_err(|e| CheckpointErrorKind::Invalid(e.to_string()))?;
        Ok(Checkpoint {
            scene_hash,
            job,
            film,
            stats: PassStats {
                time: Duration::from_nanos(nanos),
                samples,
                rays,
                dropped,
                aborted: false,
            },
        })
    }

    /// Write the checkpoint to `path` atomically (temporary file, fsync, rename).
    pub fn write(&self, path: &Path) -> Result<(), CheckpointError> {
        self.borrowed().write(path)
    }

    /// Read and check the checkpoint at `path`.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let error = |kind| CheckpointError {
            path: path.to_owned(),
            kind,
        };
        let bytes = crate::input::read_file(path, crate::input::MAX_CHECKPOINT_BYTES)
            .map_err(|e| error(e.into()))?;
        Checkpoint::from_bytes(&bytes).map_err(error)
    }
}

/// Little-endian reads that report running out of bytes as truncation.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointErrorKind> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(CheckpointErrorKind::Truncated {
                len: self.bytes.len(),
                needed: self.at.saturating_add(n),
            });
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u32(&mut self) -> Result<u32, CheckpointErrorKind> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }

    fn u64(&mut self) -> Result<u64, CheckpointErrorKind> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }

    fn f64(&mut self) -> Result<f64, CheckpointErrorKind> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;

    fn example() -> Checkpoint {
        let region = Region {
            x0: 2,
            y0: 1,
            x1: 9,
            y1: 6,
        };
        let mut film = Film::new((12, 8), region, 4).unwrap();
        let mut pixels = vec![PixelAccumulator::default(); region.area() as usize];
        for (i, p) in pixels.iter_mut().enumerate() {
            for k in 0..(i % 5) {
                p.add(Rgb::new(i as f32, k as f32 * 0.25, 1.0 / (1.0 + i as f32)));
            }
            if i % 7 == 0 {
                p.drop_sample();
            }
        }
        film.set_accumulators(&pixels).unwrap();
        Checkpoint {
            scene_hash: *b"0123456789abcdef",
            job: "scene = \"a.xml\"\nspp = 64\n".into(),
            film,
            stats: PassStats {
                time: Duration::from_millis(1234),
                samples: 99,
                rays: 1000,
                dropped: 7,
                aborted: false,
            },
        }
    }

    /// The example's film with two extra channels (AOVs) whose sums are set.
    fn example_with_channels() -> Checkpoint {
        example_of(2, Reconstruction::Pixel)
    }

    /// The example's film with `k` extra channels whose sums are set, of the given
    /// reconstruction; a splatting film's pixels get their sums of squared weights.
    fn example_of(k: usize, reconstruction: Reconstruction) -> Checkpoint {
        let c = example();
        let names = ["dd.T", "nn.X"][..k]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let film = &c.film;
        let mut f = Film::with_channels(film.resolution(), film.region(), 4, names, reconstruction)
            .unwrap();
        let mut pixels = film.accumulators();
        if reconstruction == Reconstruction::Splat {
            for (i, p) in pixels.iter_mut().enumerate() {
                p.sum_w2 = 0.81 * p.n as f64 + i as f64 * 0.125;
            }
        }
        f.set_accumulators(&pixels).unwrap();
        let sums: Vec<f64> = (0..film.region().area() * k as u64)
            .map(|i| i as f64 * 0.37 - 3.0)
            .collect();
        f.set_channel_sums(&sums).unwrap();
        Checkpoint { film: f, ..c }
    }

    #[test]
    fn round_trip_is_exact() {
        for (c, version) in [
            (example(), 1u32),
            (example_with_channels(), 2),
            (example_of(0, Reconstruction::Splat), 3),
            (example_of(2, Reconstruction::Splat), 3),
        ] {
            let bytes = c.to_bytes();
            assert_eq!(bytes[8..12], version.to_le_bytes());
            let back = Checkpoint::from_bytes(&bytes).unwrap();
            assert_eq!(back.scene_hash, c.scene_hash);
            assert_eq!(back.job, c.job);
            assert_eq!(back.film.region(), c.film.region());
            assert_eq!(back.film.resolution(), c.film.resolution());
            assert_eq!(back.film.accumulators(), c.film.accumulators());
            assert_eq!(back.film.channel_names(), c.film.channel_names());
            assert_eq!(back.film.channel_sums(), c.film.channel_sums());
            assert_eq!(back.film.reconstruction(), c.film.reconstruction());
            assert_eq!(back.stats, c.stats);
            assert_eq!(back.to_bytes(), bytes);
        }
        // The channel sums are what was set, in row-major order of the region.
        let c = example_with_channels();
        assert_eq!(c.film.channel_sums()[3], 3.0 * 0.37 - 3.0);
    }

    #[test]
    fn every_truncation_is_refused_as_truncated() {
        for c in [
            example(),
            example_with_channels(),
            example_of(1, Reconstruction::Splat),
        ] {
            let bytes = c.to_bytes();
            for len in 0..bytes.len() {
                match Checkpoint::from_bytes(&bytes[..len]) {
                    Err(CheckpointErrorKind::Truncated { .. }) => {}
                    other => panic!("{len} of {} bytes: {other:?}", bytes.len()),
                }
            }
        }
    }

    #[test]
    fn every_flipped_byte_is_refused() {
        for c in [
            example_with_channels(),
            example_of(0, Reconstruction::Splat),
        ] {
            let bytes = c.to_bytes();
            for i in 0..bytes.len() {
                let mut b = bytes.clone();
                b[i] ^= 0x10;
                let r = Checkpoint::from_bytes(&b);
                assert!(r.is_err(), "flipping byte {i} of a file was not detected");
            }
        }
        let bytes = example().to_bytes();
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x10;
            let r = Checkpoint::from_bytes(&b);
            assert!(r.is_err(), "flipping byte {i} was not detected");
        }
        let mut b = bytes.clone();
        b[0] = b'X';
        assert!(matches!(
            Checkpoint::from_bytes(&b),
            Err(CheckpointErrorKind::NotACheckpoint)
        ));
        let mut b = bytes.clone();
        b[8] = 4;
        assert!(matches!(
            Checkpoint::from_bytes(&b),
            Err(CheckpointErrorKind::Version { found: 4 })
        ));
        let mut b = bytes.clone();
        let mid = b.len() / 2;
        b[mid] ^= 1;
        assert!(matches!(
            Checkpoint::from_bytes(&b),
            Err(CheckpointErrorKind::Checksum { .. })
        ));
        let mut b = bytes;
        b.push(0);
        assert!(matches!(
            Checkpoint::from_bytes(&b),
            Err(CheckpointErrorKind::TooLong { .. })
        ));
    }

    #[test]
    fn other_files_are_not_checkpoints() {
        for text in [
            &b"PK\x03\x04 a zip file, say"[..],
            b"v/1\x01",
            b"WEFTCKPX0000",
        ] {
            assert!(matches!(
                Checkpoint::from_bytes(text),
                Err(CheckpointErrorKind::NotACheckpoint)
            ));
        }
    }

    #[test]
    fn errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("render.ckpt");
        let c = example();
        c.write(&path).unwrap();
        assert_eq!(Checkpoint::read(&path).unwrap().job, c.job);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let e = Checkpoint::read(&path).unwrap_err().to_string();
        assert!(e.contains("render.ckpt") && e.contains("truncated"), "{e}");
    }
}
