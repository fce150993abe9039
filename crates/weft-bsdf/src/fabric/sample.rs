//! Importance sampling of the projected BSDF F, with the exact density of what is drawn.
//!
//! # The mixture
//!
//! For a fixed `wo` the sampling density is a mixture (`mixture`) of
//!
//! - per quadrature node of each thread set, three lobes in the node's own frame
//!   (`lobes`): the *surface* lobe (`theta_i` from the Gaussian of width `gamma_s`
//!   in `theta_h`, narrowed by the foreshortening, the azimuth shaped like the masking
//!   `M_i = cos(phi_i)`), the *volume* lobe (`gamma_v`, the same azimuth), and the
//!   *diffuse* lobe for the isotropic `k_d` share (cosine-weighted about the thread
//!   normal `n_t`);
//! - a cosine-weighted lobe about `n` for the gap term, when the fabric has a gap colour;
//! - cosine-weighted hemisphere sampling, with a share from [`DEFENSIVE_SHARE`] (always)
//!   to [`DEFENSIVE_SHARE`] + [`BROAD_COSINE_SHARE`] (when all of the energy is in broad
//!   lobes).
//!
//! [`DEFENSIVE_SHARE`]: crate::DEFENSIVE_SHARE
//! [`BROAD_COSINE_SHARE`]: crate::BROAD_COSINE_SHARE
//!
//! The components other than the cosine one are chosen in proportion to an estimate
//! of their contribution to the albedo seen from `wo`: coverage, node weight, visible
//! length `P_o`, masking `M_o`, and the Fresnel-weighted energy of the lobe at its centre
//! (`F_r` for the surface, `(1 - F_r) F_t_out` times the mean albedo for the others).
//! The estimate only steers where samples go; `pdf` is the density of what is drawn.
//!
//! Every node that `wo` sees has a positive energy in every lobe whose parameters allow
//! it, and the node lobes together cover every direction where the node's F can be
//! positive (`wi.n_t > 0`, `theta_i` in [-pi/2, pi/2], above the surface), so the density
//! is positive wherever F is even without the defensive share; that share bounds the
//! weights where the estimates are poor, and the broad share follows the fabrics whose
//! F is nearly a cosine (linen). (F does not vanish at the horizon, where the
//! cosine density does; the node lobes' density does not.)
//!
//! # Failed samples and the pdf
//!
//! [`Fabric::pdf`] is the density of the mixture in solid angle over the upper
//! hemisphere. A draw that leaves it fails and [`Fabric::sample`] returns `None`: a
//! direction with `wi.z < 0`, or a Gaussian draw thinned near the thread tangent. So
//! `pdf` integrates to `1 - P(failure) <= 1` and is, per call, the density of the
//! directions `sample` returns; an estimator `F / pdf` over the returned
//! samples (counting failures as zero) is unbiased, and multiple importance sampling can
//! use `pdf` as it is. A returned sample can have a zero weight where F is zero.
//!
//! The Gaussian lobes thin their draws within 10 degrees of the thread tangent (see
//! `lobes`) so that the density stays bounded; that uses the rest of `u_lobe`
//! once the component is chosen.
//!
//! Both functions are deterministic functions of their arguments and allocate nothing:
//! they compute the nodes' lobes for `wo` once (on the stack, for fabrics of up to
//! 64 nodes; in each of their passes for larger ones), and `sample` calls `eval` once.
//! [`Fabric::sampler`] keeps the per-node table for one `wo` when many directions are
//! drawn for it ([`FabricSampler`]); it returns exactly the same samples and densities,
//! since all of them go through the one `mixture::Mixture`.

use super::Fabric;
use super::mixture::{Lobes, Mixture, Outgoing};
use super::sampler::FabricSampler;
use super::table::{INLINE_NODES, LobeBlock};
use crate::{BsdfSample, Vec2, Vec3};

impl Fabric {
    /// Samples an incident direction for `wo` (local frame, unit, `wo.z >= 0`).
    ///
    /// `u_lobe` in [0, 1) picks the component of the mixture (see the module docs of
    /// `fabric::sample`), `u_dir` in [0, 1)^2 the direction within it. `None` when `wo` is
    /// below the surface or not finite, or the draw fails (below the horizon); the
    /// returned samples have the density [`Fabric::pdf`], and `weight = F(wi, wo) / pdf`.
    ///
    /// ```
    /// use weft_bsdf::{Fabric, Vec2, Vec3};
    ///
    /// let satin = Fabric::preset("polyester-satin-charmeuse")?;
    /// let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
    /// if let Some(s) = satin.sample(wo, 0.3, Vec2::new(0.6, 0.2)) {
    ///     assert_eq!(s.pdf, satin.pdf(s.wi, wo));
    ///     let f = satin.eval(s.wi, wo);
    ///     assert!((s.weight * s.pdf - f).abs().max_element() <= 1e-5 * f.max_element());
    /// }
    /// # Ok::<(), weft_bsdf::FabricError>(())
    /// ```
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let out = Outgoing::new(self, wo)?;
        if self.node_count() <= INLINE_NODES {
            // One pass computes the nodes' lobes; the later passes read them from the stack.
            let mut table = LobeBlock::new();
            out.fill(self, &mut table);
            let blocks = std::slice::from_ref(&table);
            Mixture::new(self, &out, Lobes::Table(blocks)).sample(u_lobe, u_dir)
        } else {
            Mixture::new(self, &out, Lobes::Fresh).sample(u_lobe, u_dir)
        }
    }

    /// The density in solid angle (1/sr) with which [`Fabric::sample`] returns `wi` for
    /// `wo`: 0 when either is below the surface or not finite.
    pub fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        let Some(out) = Outgoing::new(self, wo) else {
            return 0.0;
        };
        if self.node_count() <= INLINE_NODES {
            let mut table = LobeBlock::new();
            out.fill(self, &mut table);
            let blocks = std::slice::from_ref(&table);
            Mixture::new(self, &out, Lobes::Table(blocks)).pdf(wi)
        } else {
            Mixture::new(self, &out, Lobes::Fresh).pdf(wi)
        }
    }

    /// The sampler of this fabric for one fixed `wo`, with the per-node table built
    /// once: for drawing many directions for the same `wo` (tests, tabulation, tools).
    /// It returns bit for bit what [`Fabric::sample`] and [`Fabric::pdf`] return.
    ///
    /// Fabrics of up to 64 nodes keep the table inline (no allocation), so a renderer can
    /// build one per shading point and share it between light sampling's
    /// [`FabricSampler::pdf`] and the path's [`FabricSampler::sample`].
    pub fn sampler(&self, wo: Vec3) -> FabricSampler<'_> {
        FabricSampler::new(self, wo)
    }
}
