//! Debug outputs: properties of the first hit (albedo, normal, thread direction, uv).

use glam::Vec3;
use weft_core::Ray;

use super::PathTracer;
use crate::Rgb;
use crate::accel::Leaving;
use crate::settings::Output;

impl PathTracer<'_> {
    /// The first hit's property that `settings.output` names (black on a miss, and for
    /// [`Output::Radiance`], which [`PathTracer::li`] computes).
    pub(crate) fn debug(&mut self, ray: Ray) -> Rgb {
        self.rays += 1;
        let scene = self.scene;
        let Some(hit) = scene.intersect(&ray, Leaving::NONE) else {
            return Rgb::ZERO;
        };
        let it = scene.interaction(&hit);
        match self.settings.output {
            Output::Albedo => it.albedo(scene.material(&it), -ray.d.normalize()),
            Output::Normal => it.frame.z * 0.5 + Vec3::splat(0.5),
            Output::ThreadDirection => it.frame.x * 0.5 + Vec3::splat(0.5),
            Output::Uv => Vec3::new(it.uv.x.rem_euclid(1.0), it.uv.y.rem_euclid(1.0), 0.0),
            Output::Radiance => Rgb::ZERO,
        }
    }
}
