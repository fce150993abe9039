//! The gallery: each fabric rendered on the same draped cloth under the same lights, as a
//! labelled contact sheet (PNG) or an unlabelled linear one (EXR).

use crate::canvas::text;
use crate::{PlotError, Size};
use glam::{Affine3A, Mat3, Vec3};
use plotters::prelude::*;
use std::f32::consts::PI;
use std::sync::Arc;
use weft_bsdf::{Cloth, Fabric};
use weft_render::{
    Camera, Emission, EnvMap, Image, Light, Material, Mesh, RenderSettings, SceneBuilder, ToneMap,
    render,
};
use weft_render::{rotation_to, sky_image};

/// How the gallery renders each tile.
#[derive(Debug, Clone)]
pub struct GallerySettings {
    /// Size of one tile in pixels.
    pub tile: (u32, u32),
    /// Samples per pixel, at least 1.
    pub spp: u32,
    /// Tiles per row, at least 1.
    pub columns: u32,
    /// Worker threads (None: every core).
    pub threads: Option<usize>,
}

impl Default for GallerySettings {
    fn default() -> GallerySettings {
        GallerySettings {
            tile: (320, 240),
            spp: 64,
            columns: 3,
            threads: None,
        }
    }
}

impl GallerySettings {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), PlotError> {
        let (w, h) = self.tile;
        if !(16..=4096).contains(&w) || !(16..=4096).contains(&h) {
            return Err(PlotError::invalid(
                "tile",
                format!("expected a tile of 16 to 4096 pixels each way, got {w}x{h}"),
            ));
        }
        if !(1..=1 << 16).contains(&self.spp) {
            return Err(PlotError::invalid(
                "spp",
                format!("expected 1 to 65536 samples per pixel, got {}", self.spp),
            ));
        }
        if self.columns == 0 {
            return Err(PlotError::invalid("columns", "expected at least 1 column"));
        }
        Ok(())
    }
}

/// Renders `fabric` as one gallery tile: a cloth draped over a ball, its warp at 30
/// degrees to the image's horizontal, under a square key light and a sky with a low sun
/// behind (the lights of the renderer's default scene), on a dark floor.
pub fn render_tile(fabric: &Fabric, settings: &GallerySettings) -> Result<Image, PlotError> {
    settings.validate()?;
    let scene_error = |e: &dyn std::fmt::Display| PlotError::Draw(format!("gallery scene: {e}"));
    let mut b = SceneBuilder::new();
    let cloth = b.material(Material::cloth(Cloth::new(fabric.clone())));
    b.object(
        Mesh::drape(1.9, 0.8, 96).transformed(Affine3A::from_rotation_z(PI / 6.0)),
        cloth,
    );
    let floor = b.material(Material::diffuse(weft_bsdf::Rgb::splat(0.08)));
    b.object(
        Mesh::rectangle(12.0, 12.0)
            .transformed(Affine3A::from_translation(Vec3::new(0.0, 0.0, -0.01))),
        floor,
    );
    let black = b.material(Material::Black);
    let key_pos = Vec3::new(-2.0, -3.0, 3.5);
    let key_xf = Affine3A::from_translation(key_pos)
        * Affine3A::from_mat3(rotation_to(Vec3::Z, (-key_pos).normalize()));
    b.emitter(
        Mesh::rectangle(1.0, 1.0).transformed(key_xf),
        black,
        Emission {
            radiance: weft_bsdf::Rgb::new(1.0, 0.95, 0.9) * 40.0,
            two_sided: false,
        },
    );
    let sun = Vec3::new(0.5, 0.8, 0.35).normalize();
    b.light(Light::EnvMap(
        EnvMap::new(Arc::new(sky_image(256, 128, sun)), Mat3::IDENTITY, 1.0)
            .expect("the built-in sky is a valid environment image"),
    ));
    b.camera(Camera::perspective(
        Vec3::new(0.0, -2.9, 2.3),
        Vec3::new(0.0, 0.0, 0.15),
        Vec3::Z,
        40.0,
    ));
    let scene = b.build().map_err(|e| scene_error(&e))?;
    let render_settings = RenderSettings {
        resolution: settings.tile,
        spp: settings.spp,
        max_depth: 6,
        rr_depth: 3,
        threads: settings.threads,
        ..Default::default()
    };
    let (image, _) = render(&scene, &render_settings, &|_, _| {}).map_err(|e| scene_error(&e))?;
    Ok(image)
}

/// Renders every fabric as a tile.
pub fn render_tiles(
    fabrics: &[(&Fabric, String)],
    settings: &GallerySettings,
) -> Result<Vec<Image>, PlotError> {
    if fabrics.is_empty() {
        return Err(PlotError::invalid(
            "fabrics",
            "expected at least one fabric",
        ));
    }
    fabrics
        .iter()
        .map(|(f, _)| render_tile(f, settings))
        .collect()
}

/// Grid layout: columns, rows and the height of the label strip under each tile.
fn layout(n: usize, settings: &GallerySettings) -> (u32, u32, u32) {
    let cols = settings.columns.min(n as u32).max(1);
    let rows = (n as u32).div_ceil(cols);
    let label = (settings.tile.1 / 7).clamp(16, 40);
    (cols, rows, label)
}

/// The unlabelled contact sheet in linear radiance (for EXR): tiles in rows, black between.
pub fn sheet_linear(tiles: &[Image], settings: &GallerySettings) -> Image {
    let (cols, rows, _) = layout(tiles.len(), settings);
    let (tw, th) = settings.tile;
    let (w, h) = (cols * tw, rows * th);
    let mut pixels = vec![weft_bsdf::Rgb::ZERO; (w * h) as usize];
    for (k, tile) in tiles.iter().enumerate() {
        let (cx, cy) = ((k as u32 % cols) * tw, (k as u32 / cols) * th);
        for y in 0..th {
            for x in 0..tw {
                pixels[((cy + y) * w + cx + x) as usize] = tile.pixels[(y * tw + x) as usize];
            }
        }
    }
    Image {
        width: w,
        height: h,
        variance: vec![weft_bsdf::Rgb::ZERO; pixels.len()],
        pixels,
    }
}

/// The labelled contact sheet as PNG bytes: each tile tone-mapped (ACES) with the
/// fabric's name under it.
pub fn sheet_png(
    tiles: &[Image],
    names: &[String],
    settings: &GallerySettings,
) -> Result<Vec<u8>, PlotError> {
    let (cols, rows, label) = layout(tiles.len(), settings);
    let (tw, th) = settings.tile;
    let (w, h) = (cols * tw, rows * (th + label));
    Size::new(w.max(Size::MIN), h.max(Size::MIN))?;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    for (k, tile) in tiles.iter().enumerate() {
        let srgb = tile.to_srgb8(0.0, ToneMap::Aces);
        let (cx, cy) = ((k as u32 % cols) * tw, (k as u32 / cols) * (th + label));
        for y in 0..th {
            let src = (y * tw * 3) as usize;
            let dst = (((cy + y) * w + cx) * 3) as usize;
            rgb[dst..dst + (tw * 3) as usize].copy_from_slice(&srgb[src..src + (tw * 3) as usize]);
        }
    }
    crate::canvas::register_font();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let px = f64::from(label) * 0.62;
        let style = text(px).color(&BLACK);
        for (k, name) in names.iter().enumerate() {
            let (cx, cy) = (
                (k as u32 % cols) * tw,
                (k as u32 / cols) * (th + label) + th,
            );
            let (lw, _) = root
                .estimate_text_size(name, &style)
                .map_err(PlotError::draw)?;
            let x = cx as i32 + (tw as i32 - lw as i32).max(0) / 2;
            root.draw_text(
                name,
                &style,
                (x, cy as i32 + (label as i32 - px as i32) / 2),
            )
            .map_err(PlotError::draw)?;
        }
        root.present().map_err(PlotError::draw)?;
    }
    crate::canvas::encode_png(&rgb, w, h)
}
