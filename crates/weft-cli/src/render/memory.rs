//! The memory a render needs, estimated from its region before the film is allocated, so
//! that a resolution the machine cannot hold is refused with the figure instead of being
//! found by running out of memory.

use anyhow::{Result, bail};
use weft_render::{PixelAccumulator, Rgb};

/// Bytes each pixel of the region needs while a render writes its images: the film's
/// running sums, plus what exists beside it while the PNG and the EXR are written: the
/// finished image (mean and variance), its sample counts, its 8-bit sRGB bytes and the
/// EXR's channels (three f32 and the count). A render of the default scene at 2048x2048
/// peaked 135 bytes a pixel above one at 256x256 (`/usr/bin/time -f %M`), as this said
/// before the film's sums gained `Σw²` for splatting (8 bytes more: 143).
/// Each extra channel (`aov`, `moment`) adds its f64 sum, its f32 image (which the part
/// takes over) and the EXR's f32 copy of it: `channels` of them.
pub fn bytes_per_pixel(channels: usize) -> u64 {
    let film = size_of::<PixelAccumulator>();
    let image = 2 * size_of::<Rgb>();
    let spp = size_of::<u32>();
    let srgb8 = 3;
    let exr = 3 * size_of::<f32>() + size_of::<u32>();
    let extra = channels * (size_of::<f64>() + 2 * size_of::<f32>());
    (film + image + spp + srgb8 + exr + extra) as u64
}

/// The estimate for a region of `area` pixels with `channels` extra channels.
pub fn estimate(area: u64, channels: usize) -> u64 {
    area.saturating_mul(bytes_per_pixel(channels))
}

/// Refuse a region of `area` pixels with `channels` extra channels when its estimate
/// exceeds `available` bytes. `what` names the size and where it came from, e.g.
/// "16384x16384 (from --resolution)".
pub fn check(what: &str, area: u64, channels: usize, available: u64) -> Result<()> {
    let need = estimate(area, channels);
    if need > available {
        bail!(
            "a render of {what} needs about {} ({area} pixels at {} bytes each), more than the {} of memory available to weft; use a smaller resolution, or render part of it at a time (--tile)",
            gib(need),
            bytes_per_pixel(channels),
            gib(available)
        );
    }
    Ok(())
}

/// What the process may allocate: the least of MemAvailable (else MemTotal) in
/// /proc/meminfo and the soft address-space limit in /proc/self/limits. None where /proc
/// does not say (the check is then skipped).
pub fn available() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| {
        meminfo.lines().find_map(|l| {
            let kib = l.strip_prefix(name)?.trim().strip_suffix("kB")?;
            kib.trim()
                .parse::<u64>()
                .ok()
                .map(|k| k.saturating_mul(1024))
        })
    };
    let memory = field("MemAvailable:").or_else(|| field("MemTotal:"))?;
    let limit = std::fs::read_to_string("/proc/self/limits")
        .ok()
        .and_then(|limits| {
            let line = limits
                .lines()
                .find(|l| l.starts_with("Max address space"))?;
            line.split_whitespace().nth(3)?.parse::<u64>().ok()
        });
    Some(limit.map_or(memory, |l| l.min(memory)))
}

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GIB: u64 = 1 << 30;

    #[test]
    fn the_estimate_adds_the_film_and_the_images_it_writes() {
        // 11 f64 sums and 2 u32 counts; 2 RGB f32 images; a u32 count; 3 sRGB bytes;
        // 3 f32 and a u32 count in the EXR.
        assert_eq!(bytes_per_pixel(0), 88 + 8 + 24 + 4 + 3 + 16);
        // With 22 extra channels: 8 + 4 + 4 bytes each.
        assert_eq!(bytes_per_pixel(22), 143 + 22 * 16);
    }

    #[test]
    fn a_resolution_beyond_the_memory_is_refused_with_the_figures() {
        let area = 16384 * 16384;
        let e = check("16384x16384 (from --resolution)", area, 0, 24 * GIB)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("16384x16384 (from --resolution)")
                && e.contains("35.8 GiB") // 268,435,456 px × 143 B = 35.75 GiB
                && e.contains("24.0 GiB"),
            "{e}"
        );
        assert!(check("960x540", 960 * 540, 0, 24 * GIB).is_ok());
        assert!(check("960x540", 960 * 540, 0, 10_000_000).is_err());
        // 960x540 at 143 bytes is 74 MB; with 100 channels, 904 MB.
        assert!(check("960x540", 960 * 540, 0, 100_000_000).is_ok());
        assert!(check("960x540", 960 * 540, 100, 100_000_000).is_err());
    }
}
