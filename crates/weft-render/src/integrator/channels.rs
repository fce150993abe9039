//! The extra channels of one camera sample (Mitsuba's AOVs and moments,
//! [`crate::channels`]): first-hit quantities of the camera ray, and the radiance the
//! sample found, as RGBA or as XYZ, or their squares.

use glam::Vec3;
use weft_core::Ray;

use super::PathTracer;
use crate::Rgb;
use crate::accel::Leaving;
use crate::channels::{AovKind, ChannelSource, SRGB_TO_XYZ};

impl PathTracer<'_> {
    /// Append to `out` the values of the settings' channel groups for the camera `ray`
    /// whose sample found radiance `l`, in the order of their names.
    pub(crate) fn channel_values(&mut self, ray: &Ray, l: Rgb, out: &mut Vec<f32>) {
        let scene = self.scene;
        let groups = &self.settings.channels;
        let hit = if groups.iter().any(|g| g.needs_hit()) {
            self.rays += 1;
            scene
                .intersect(ray, Leaving::NONE)
                .map(|h| (h, scene.interaction(&h)))
        } else {
            None
        };
        for g in groups {
            let start = out.len();
            match g.source {
                ChannelSource::Rgba => {
                    // Mitsuba's path tracer: a sample is valid where its camera ray hits a
                    // surface, or everywhere when an environment is visible.
                    let env = !self.settings.hide_emitters && !scene.infinite_lights.is_empty();
                    let a = if env || hit.is_some() { 1.0 } else { 0.0 };
                    out.extend_from_slice(&[l.x, l.y, l.z, a]);
                }
                ChannelSource::Xyz => {
                    let c = l.to_array();
                    out.extend(
                        SRGB_TO_XYZ.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2]),
                    );
                }
                ChannelSource::Aov(kind) => match &hit {
                    None => out.extend(std::iter::repeat_n(0.0, g.components().len())),
                    Some((h, it)) => match kind {
                        AovKind::Albedo => {
                            let a = it.albedo(scene.material(it), -ray.d.normalize());
                            out.extend(a.to_array());
                        }
                        AovKind::Depth => {
                            out.push(scene.camera.depth(ray, h.t));
                        }
                        AovKind::Position => out.extend(it.p.to_array()),
                        // weft's v runs up the image, Mitsuba's down.
                        AovKind::Uv => out.extend([it.uv.x, 1.0 - it.uv.y]),
                        AovKind::GeoNormal => out.extend(it.ng.to_array()),
                        AovKind::ShNormal => out.extend(Vec3::to_array(&it.frame.z)),
                    },
                },
            }
            if g.squared {
                for v in &mut out[start..] {
                    *v *= *v;
                }
            }
        }
    }
}
