//! Output formats, sizes, the font, and rendering a [`Plot`] to PNG or SVG bytes.

use crate::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The font family every plot uses; registered once with DejaVu Sans.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the shipped font with plotters (once per process).
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a valid TrueType file compiled into the binary, so this cannot fail
        // at run time; if it did, text would be missing and plotters would report it.
        let _ = plotters::style::register_font(
            FONT,
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Something that draws itself onto a plotters drawing area of any backend.
pub trait Plot {
    /// Draws the plot filling `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// The output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A PNG image (8-bit RGB).
    Png,
    /// An SVG document.
    Svg,
}

impl Format {
    /// The format a file name asks for by its extension (`.png` or `.svg`, any case).
    pub fn from_path(path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::invalid(
                "output",
                format!(
                    "cannot tell the format of '{}': expected a file name ending in .png or .svg",
                    path.display()
                ),
            )),
        }
    }
}

/// The size of a plot in pixels (SVG user units for SVG).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width, in [`Size::MIN`, `Size::MAX`].
    pub width: u32,
    /// Height, in [`Size::MIN`, `Size::MAX`].
    pub height: u32,
}

impl Size {
    /// The smallest width or height a plot's layout fits in.
    pub const MIN: u32 = 64;
    /// The largest width or height accepted.
    pub const MAX: u32 = 8192;

    /// A checked size.
    pub fn new(width: u32, height: u32) -> Result<Size, PlotError> {
        for (name, v) in [("width", width), ("height", height)] {
            if !(Size::MIN..=Size::MAX).contains(&v) {
                return Err(PlotError::invalid(
                    "size",
                    format!(
                        "{name} must be between {} and {} pixels, got {v}",
                        Size::MIN,
                        Size::MAX
                    ),
                ));
            }
        }
        Ok(Size { width, height })
    }

    /// Parses `WxH`, e.g. `800x600`.
    pub fn parse(text: &str) -> Result<Size, PlotError> {
        let bad = || {
            PlotError::invalid(
                "size",
                format!("expected WIDTHxHEIGHT in pixels, e.g. 800x600, got '{text}'"),
            )
        };
        let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
        let w: u32 = w.trim().parse().map_err(|_| bad())?;
        let h: u32 = h.trim().parse().map_err(|_| bad())?;
        Size::new(w, h)
    }
}

impl std::str::FromStr for Size {
    type Err = PlotError;
    fn from_str(s: &str) -> Result<Size, PlotError> {
        Size::parse(s)
    }
}

/// Renders `plot` to the bytes of a PNG file or an SVG document.
pub fn render(plot: &impl Plot, format: Format, size: Size) -> Result<Vec<u8>, PlotError> {
    register_font();
    let dims = (size.width, size.height);
    match format {
        Format::Png => {
            let mut pixels = vec![0u8; size.width as usize * size.height as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, dims).into_drawing_area();
                root.fill(&WHITE).map_err(PlotError::draw)?;
                plot.draw(&root)?;
                root.present().map_err(PlotError::draw)?;
            }
            encode_png(&pixels, size.width, size.height)
        }
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, dims).into_drawing_area();
                root.fill(&WHITE).map_err(PlotError::draw)?;
                plot.draw(&root)?;
                root.present().map_err(PlotError::draw)?;
            }
            Ok(svg.into_bytes())
        }
    }
}

/// Encodes 8-bit RGB pixels as a PNG, compressed hard (plots are mostly flat colour).
pub(crate) fn encode_png(pixels: &[u8], width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut png,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(pixels, width, height, image::ExtendedColorType::Rgb8)?;
    Ok(png)
}

/// Renders `plot` into the file at `path`, in the format its extension names. The file is
/// written atomically, as the renderer writes its images ([`weft_render::write_atomic`]):
/// an earlier file stays whole if the write fails, and a device is written through, never
/// replaced.
pub fn save(plot: &impl Plot, path: &Path, size: Size) -> Result<(), PlotError> {
    let format = Format::from_path(path)?;
    let bytes = render(plot, format, size)?;
    weft_render::write_atomic(path, &bytes).map_err(|source| PlotError::Io {
        path: path.display().to_string(),
        source,
    })
}

use image::ImageEncoder as _;

/// The text style of captions and labels at `px` pixels.
pub(crate) fn text(px: f64) -> TextStyle<'static> {
    (FONT, px).into_font().into()
}

/// A font size that scales with the panel, within readable limits.
pub(crate) fn font_px(width: u32, height: u32, share: f64) -> f64 {
    (f64::from(width.min(height)) * share).clamp(9.0, 28.0)
}

/// `lo..hi` widened so that it is never empty or inverted.
pub(crate) fn safe_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + lo.abs().max(1.0) * 1e-3 + 1e-12)
    }
}
