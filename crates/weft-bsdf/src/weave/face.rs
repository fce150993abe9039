//! The point model of one face (weave spec section 4): the single thread, or the gap,
//! at a point of the pattern, with the across-thread highlight, normalised by the far
//! field's visible area Q so that its average over a repeat is exactly F (4.4).

use super::WeaveParams;
use super::curve::{OffsetCurve, erf64};
use super::layout::{Layout, Region, StretchKind, solve_widths};
use crate::frame::{NodeFrame, SetDir};
use crate::params::{FabricParams, FresnelMode};
use crate::thread::{ThreadSet, node_terms};
use crate::{Fabric, FabricError, Rgb, Vec3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Q below this gives 0 (weave spec 4.3, as cloth section 4).
const MIN_Q: f32 = 1e-6;

/// A point of the pattern: cell coordinates X (along the warp, in weft pitches) and Y
/// (along the weft, in warp pitches), and the orientation signs sigma_X, sigma_Y of
/// weave spec 1.3 (each +1 or -1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternPoint {
    /// X = nu_2 u'.
    pub x: f64,
    /// Y = nu_1 v'.
    pub y: f64,
    /// sigma_X, sigma_Y.
    pub sigma: [f32; 2],
}

/// One face of a woven fabric: its layout, its per-thread albedos and the far field it
/// averages to.
#[derive(Debug, Clone)]
pub struct WovenFace {
    /// The far field: cloth section 4's F, with the visible-area average albedos of
    /// weave spec 3.6 when the threads have colours.
    far: Fabric,
    fresnel: FresnelMode,
    /// The thread sets' constants for one node's scattering (no quadrature nodes).
    sets: [ThreadSet; 2],
    curves: [OffsetCurve; 2],
    layout: Layout,
    gap: Rgb,
    /// Albedo of every warp (0) and weft (1) thread.
    thread_albedo: [Vec<Rgb>; 2],
    /// sigma_h in radians, or `None` without the highlight.
    highlight: Option<f64>,
    /// nu_1, nu_2.
    density: [f64; 2],
    /// K_max.
    footprint_nodes: u32,
    /// The curve parameter s and weight of every far-field node of each set.
    along_nodes: [Vec<(f64, f64)>; 2],
}

impl WovenFace {
    /// The face of `params` woven with `weave`; `back` uses the complement 1 - W
    /// (weave spec 1.4). The widths are solved from `params`' coverages unless `widths`
    /// gives them (a see-through back face keeps the front's, 6.2).
    pub fn new(
        params: &FabricParams,
        weave: &WeaveParams,
        back: bool,
        widths: Option<[f64; 2]>,
    ) -> Result<WovenFace, FabricError> {
        params.validate()?;
        weave.validate()?;
        let matrix = if back {
            weave.matrix.complement()
        } else {
            weave.matrix.clone()
        };
        let lambda = widths.unwrap_or_else(|| {
            let (l1, l2) = solve_widths(
                f64::from(params.threads[0].coverage),
                f64::from(params.threads[1].coverage),
                matrix.warp_share(),
            );
            [l1, l2]
        });
        let layout = Layout::new(matrix, lambda);
        let base = [params.threads[0].albedo, params.threads[1].albedo];
        let mut thread_albedo = [vec![base[0]; layout.n[0]], vec![base[1]; layout.n[1]]];
        let mut far_params = params.clone();
        if let Some(colors) = &weave.colors {
            for (j, list) in [&colors.warp, &colors.weft].into_iter().enumerate() {
                let m = base[j].x.max(base[j].y).max(base[j].z);
                for (t, c) in list.iter().enumerate() {
                    if let Some(c) = c {
                        thread_albedo[j][t] = *c * m;
                    }
                }
                // The visible-area average of weave spec 3.6, in f64.
                let lengths = layout.thread_lengths(j);
                let total: f64 = lengths.iter().sum();
                if total > 0.0 {
                    let mut sum = [0.0f64; 3];
                    for (l, a) in lengths.iter().zip(&thread_albedo[j]) {
                        for (s, v) in sum.iter_mut().zip(a.to_array()) {
                            *s += l * f64::from(v);
                        }
                    }
                    far_params.threads[j].albedo = Rgb::from_array(sum.map(|s| (s / total) as f32));
                }
            }
        }
        let far = Fabric::new(far_params)?;
        let sets = [0, 1].map(|j| ThreadSet::new(&params.threads[j], Vec::new()));
        let curves = [0, 1].map(|j| OffsetCurve::new(&params.threads[j], params.quadrature));
        let along_nodes =
            [0, 1].map(|j| curves[j].node_positions(params.tangent_samples, &params.threads[j]));
        Ok(WovenFace {
            along_nodes,
            far,
            fresnel: params.fresnel,
            sets,
            curves,
            layout,
            gap: params.gap,
            thread_albedo,
            highlight: weave
                .highlight
                .then(|| f64::from(weave.highlight_width).to_radians()),
            density: [weave.warp_density, weave.weft_density],
            footprint_nodes: weave.footprint_nodes,
        })
    }

    /// The far-field fabric this face averages to.
    pub fn far(&self) -> &Fabric {
        &self.far
    }

    /// The curve parameter s and the weight of each far-field quadrature node of thread
    /// set `set`, in the far field's order: the along-nodes of the matched quadrature of
    /// weave spec 4.4.
    pub fn along_nodes(&self, set: usize) -> &[(f64, f64)] {
        &self.along_nodes[set]
    }

    /// The albedo of thread `thread` of set `set` (weave spec 3.6).
    pub fn thread_albedo(&self, set: usize, thread: usize) -> Rgb {
        self.thread_albedo[set][thread]
    }

    pub(crate) fn gap_colour(&self) -> Rgb {
        self.gap
    }

    pub(crate) fn highlight_sigma(&self) -> Option<f64> {
        self.highlight
    }

    pub(crate) fn fresnel_mode(&self) -> FresnelMode {
        self.fresnel
    }

    pub(crate) fn thread_albedo_at(&self, set: usize, stretch: u32) -> Rgb {
        let thread = self.layout.stretches[set][stretch as usize].thread as usize;
        self.thread_albedo[set][thread]
    }

    /// The face's layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// nu_1 (warp threads per unit of v') and nu_2 (weft threads per unit of u').
    pub fn density(&self) -> [f64; 2] {
        self.density
    }

    /// K_max of weave spec 5.3.
    pub fn footprint_nodes(&self) -> u32 {
        self.footprint_nodes
    }

    /// The visible area Q(wo) of the far field (cloth section 4).
    pub fn visible_area(&self, wo: Vec3) -> f32 {
        self.far.visible_area(wo)
    }

    /// The region of a point (weave spec 3.2).
    pub fn region(&self, p: PatternPoint) -> Region {
        let [n1, n2] = self.layout.n;
        let (fx, fy) = (p.x.floor(), p.y.floor());
        let j = (fx as i64).rem_euclid(n2 as i64) as usize;
        let i = (fy as i64).rem_euclid(n1 as i64) as usize;
        self.layout.region(i, j, p.x - fx, p.y - fy)
    }

    /// The curve parameter s and the across offset h of a thread point in stretch
    /// `stretch` of set `set` (weave spec 3.4, 3.5).
    pub fn thread_coordinates(&self, p: PatternPoint, set: usize, stretch: u32) -> (f64, f64) {
        let st = &self.layout.stretches[set][stretch as usize];
        let [n1, n2] = self.layout.n;
        let (along, across, period, width, sigma_along, sigma_across) = if set == 0 {
            (p.x, p.y, n2, self.layout.lambda[0], p.sigma[0], p.sigma[1])
        } else {
            (p.y, p.x, n1, self.layout.lambda[1], p.sigma[1], p.sigma[0])
        };
        let l_tex = ((along - st.start).rem_euclid(period as f64) / st.length).clamp(0.0, 1.0);
        let l = if sigma_along > 0.0 {
            l_tex
        } else {
            1.0 - l_tex
        };
        let rising = self.curves[set].delta > 0.0;
        let s = match (st.kind, rising) {
            (StretchKind::Under, true) | (StretchKind::Over | StretchKind::Closed, false) => l,
            _ => 1.0 - l,
        };
        let frac = across - across.floor();
        let h = if width > 0.0 {
            (f64::from(sigma_across) * (2.0 * frac - 1.0) / width).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        (s, h)
    }

    /// The tangent offset a(s) of thread set `set`, in degrees (weave spec 3.4).
    pub fn offset(&self, set: usize, s: f64) -> f64 {
        self.curves[set].offset(s)
    }

    /// The point's numerator N(x; wi, wo) of weave spec 4.1 and 4.2: F_pt times Q.
    /// 0 when either direction is below the surface or not finite.
    pub fn numerator(&self, p: PatternPoint, wi: Vec3, wo: Vec3) -> Rgb {
        if !(wi.z >= 0.0 && wo.z >= 0.0 && wi.is_finite() && wo.is_finite()) {
            return Rgb::ZERO;
        }
        match self.region(p) {
            Region::Gap => self.gap * (std::f32::consts::FRAC_1_PI * wi.z * wo.z),
            Region::Thread { set, stretch } => {
                let (s, h) = self.thread_coordinates(p, set, stretch);
                let thread = self.layout.stretches[set][stretch as usize].thread as usize;
                let albedo = self.thread_albedo[set][thread];
                self.thread_numerator(set, s, h, albedo, wi, wo)
            }
        }
    }

    /// N of a thread point of set `set` at curve parameter `s` and across offset `h`.
    pub fn thread_numerator(
        &self,
        set: usize,
        s: f64,
        h: f64,
        albedo: Rgb,
        wi: Vec3,
        wo: Vec3,
    ) -> Rgb {
        let a = self.curves[set].offset(s).to_radians();
        let frame = NodeFrame {
            cos_a: a.cos() as f32,
            sin_a: a.sin() as f32,
        };
        let (wi_s, wo_s) = (SetDir::new(set, wi), SetDir::new(set, wo));
        let [surface, volume, _] = match self.fresnel {
            FresnelMode::Exact => node_terms::<false>(&self.sets[set], frame, wi_s, wo_s),
            FresnelMode::Schlick => node_terms::<true>(&self.sets[set], frame, wi_s, wo_s),
        };
        let k = match self.highlight {
            Some(sigma) if surface > 0.0 => {
                let (i, o) = (frame.to_node(wi_s), frame.to_node(wo_s));
                let phi_i = f64::from(i.b).atan2(f64::from(i.n));
                let phi_o = f64::from(o.b).atan2(f64::from(o.n));
                across_kernel(h, 0.5 * (phi_i + phi_o), sigma) as f32
            }
            _ => 1.0,
        };
        Rgb::splat(surface * k) + albedo * volume
    }

    /// The point model F_pt(x; wi, wo) = N / Q(wo) of weave spec 4.3 (projected: no
    /// further cosine).
    pub fn eval_point(&self, p: PatternPoint, wi: Vec3, wo: Vec3) -> Rgb {
        let n = self.numerator(p, wi, wo);
        let q = self.visible_area(wo);
        if q.is_nan() || q < MIN_Q {
            return Rgb::ZERO;
        }
        n / q
    }
}

/// The across kernel K_s(h) of weave spec 4.1 for highlight centre `gamma_star` and
/// width `sigma` (radians): a Gaussian in gamma(h) = (pi/2) h normalised so that its
/// mean over h in [-1, 1] is 1 (4.1a).
pub(crate) fn across_kernel(h: f64, gamma_star: f64, sigma: f64) -> f64 {
    let d = FRAC_PI_2 * h - gamma_star;
    let r = sigma * std::f64::consts::SQRT_2;
    let z = sigma / PI
        * (PI / 2.0).sqrt()
        * (erf64((FRAC_PI_2 - gamma_star) / r) + erf64((FRAC_PI_2 + gamma_star) / r));
    (-d * d / (2.0 * sigma * sigma)).exp() / z
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Check 8: the kernel's mean over h is 1 for every highlight centre and width.
    #[test]
    fn across_kernel_has_mean_one() {
        for sigma_deg in [1.0f64, 2.0, 5.0, 10.0, 20.0, 45.0, 90.0] {
            let sigma = sigma_deg.to_radians();
            for k in 0..41 {
                let g = -FRAC_PI_2 + PI * f64::from(k) / 40.0;
                let n = 4096;
                let mean: f64 = (0..n)
                    .map(|m| across_kernel(-1.0 + 2.0 * (m as f64 + 0.5) / n as f64, g, sigma))
                    .sum::<f64>()
                    / n as f64;
                assert!((mean - 1.0).abs() < 1e-5, "sigma {sigma_deg} g {g}: {mean}");
            }
        }
    }
}
