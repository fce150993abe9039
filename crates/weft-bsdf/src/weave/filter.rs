//! The footprint filter of weave spec section 5: the point model averaged over the
//! nodes of the pixel's footprint box, blended into the far field F as the box grows
//! to a repeat, and F itself (the same code, the same bits) once it covers one.

use super::face::{PatternPoint, WovenFace};
use crate::{Rgb, Vec3};

/// What the host knows of a shading point: its texture coordinates, their screen
/// derivatives, the thread-direction rotation and the orientation signs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Texture coordinate u.
    pub u: f64,
    /// Texture coordinate v.
    pub v: f64,
    /// `(du/dx, dv/dx, du/dy, dv/dy)`, or `None` for a host without ray differentials
    /// (then the far field, weave spec 5.1 item 5). All zero gives the point model.
    pub duv: Option<[f32; 4]>,
    /// The material's thread-direction rotation rho, radians (cloth section 6).
    pub rotation: f32,
    /// sigma_X, sigma_Y of weave spec 1.3.
    pub sigma: [f32; 2],
}

impl Footprint {
    /// A point without a footprint (the point model), unrotated, unmirrored.
    pub fn point(u: f64, v: f64) -> Footprint {
        Footprint {
            u,
            v,
            duv: Some([0.0; 4]),
            rotation: 0.0,
            sigma: [1.0, 1.0],
        }
    }
}

/// The footprint box of one hit in cell units (weave spec 5.2, 5.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootprintBox {
    /// The centre (X, Y).
    pub centre: PatternPoint,
    /// Delta_X, Delta_Y.
    pub size: [f64; 2],
    /// K_X, K_Y.
    pub nodes: [u32; 2],
    /// The far field's share beta.
    pub beta: f32,
}

impl FootprintBox {
    /// The position of node (k, l) (weave spec 5.3); one node sits at the centre.
    #[inline]
    pub fn node(&self, k: u32, l: u32) -> PatternPoint {
        let along = |c: f64, size: f64, count: u32, index: u32| {
            if count == 1 {
                c
            } else {
                c - 0.5 * size + (f64::from(index) + 0.5) * size / f64::from(count)
            }
        };
        PatternPoint {
            x: along(self.centre.x, self.size[0], self.nodes[0], k),
            y: along(self.centre.y, self.size[1], self.nodes[1], l),
            sigma: self.centre.sigma,
        }
    }
}

fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl WovenFace {
    /// The footprint box of `fp`, or `None` when the host has no differentials (the far
    /// field).
    pub fn footprint_box(&self, fp: &Footprint) -> Option<FootprintBox> {
        let duv = fp.duv?;
        let [nu1, nu2] = self.density();
        let [n1, n2] = self.layout().n.map(|n| n as f64);
        let (sin, cos) = f64::from(fp.rotation).sin_cos();
        let rot_x = |du: f64, dv: f64| nu2 * (cos * du + sin * dv);
        let rot_y = |du: f64, dv: f64| nu1 * (-sin * du + cos * dv);
        let [dudx, dvdx, dudy, dvdy] = duv.map(f64::from);
        let centre = PatternPoint {
            x: rot_x(fp.u, fp.v),
            y: rot_y(fp.u, fp.v),
            sigma: fp.sigma,
        };
        let finite = |d: f64| {
            if d.is_finite() {
                d.abs()
            } else {
                f64::INFINITY
            }
        };
        let dx = (finite(rot_x(dudx, dvdx)) + finite(rot_x(dudy, dvdy))).min(n2);
        let dy = (finite(rot_y(dudx, dvdx)) + finite(rot_y(dudy, dvdy))).min(n1);
        let mu = (dx / n2).min(dy / n1);
        let k_max = self.footprint_nodes();
        let count = |d: f64| ((8.0 * d).ceil().max(1.0) as u32).min(k_max);
        Some(FootprintBox {
            centre,
            size: [dx, dy],
            nodes: [count(dx), count(dy)],
            beta: smoothstep((mu - 0.5) / 0.5) as f32,
        })
    }

    /// The sum of the nodes' numerators times their weight, `sum omega N(y_kl)`.
    fn node_average(&self, b: &FootprintBox, wi: Vec3, wo: Vec3) -> Rgb {
        let omega = 1.0 / (b.nodes[0] * b.nodes[1]) as f32;
        let mut sum = Rgb::ZERO;
        for l in 0..b.nodes[1] {
            for k in 0..b.nodes[0] {
                sum += self.numerator(b.node(k, l), wi, wo) * omega;
            }
        }
        sum
    }

    /// The filtered BSDF F_R of weave spec 5.4 (projected). Without differentials, or
    /// when the footprint covers a repeat (beta = 1), this is the far field's
    /// [`crate::Fabric::eval`] itself.
    pub fn eval(&self, fp: &Footprint, wi: Vec3, wo: Vec3) -> Rgb {
        let Some(b) = self.footprint_box(fp) else {
            return self.far().eval(wi, wo);
        };
        if b.beta >= 1.0 {
            return self.far().eval(wi, wo);
        }
        if !(wi.z >= 0.0 && wo.z >= 0.0 && wi.is_finite() && wo.is_finite()) {
            return Rgb::ZERO;
        }
        let q = self.visible_area(wo);
        if q.is_nan() || q < 1e-6 {
            return Rgb::ZERO;
        }
        let nodes = self.node_average(&b, wi, wo) * (1.0 - b.beta) / q;
        if b.beta > 0.0 {
            nodes + self.far().eval(wi, wo) * b.beta
        } else {
            nodes
        }
    }
}

impl WovenFace {
    /// The far field's see-through weight tau_far(wo) = g max(wo.n, 0) / Q(wo), g the gap
    /// share 1 - a_1 - a_2 (weave spec 6.1), before the colour T; `wo` in the front frame.
    pub fn transmittance_far(&self, wo: Vec3) -> f32 {
        let q = self.visible_area(wo);
        if wo.z.is_nan() || wo.z < 0.0 || q.is_nan() || q < 1e-6 {
            return 0.0;
        }
        let [a1, a2] = self.far().params().threads.each_ref().map(|t| t.coverage);
        (1.0 - a1 - a2).max(0.0) * wo.z / q
    }

    /// The point's see-through weight tau_pt(x; wo): max(wo.n, 0) / Q in a gap, else 0.
    pub fn transmittance_point(&self, p: PatternPoint, wo: Vec3) -> f32 {
        let q = self.visible_area(wo);
        if wo.z.is_nan()
            || wo.z < 0.0
            || q.is_nan()
            || q < 1e-6
            || self.region(p) != super::Region::Gap
        {
            return 0.0;
        }
        wo.z / q
    }

    /// The filtered see-through weight tau_R(wo) of weave spec 6.1: the nodes' share of
    /// gap, blended into the far field's.
    pub fn transmittance(&self, fp: &Footprint, wo: Vec3) -> f32 {
        let Some(b) = self.footprint_box(fp) else {
            return self.transmittance_far(wo);
        };
        if b.beta >= 1.0 {
            return self.transmittance_far(wo);
        }
        let q = self.visible_area(wo);
        if wo.z.is_nan() || wo.z < 0.0 || q.is_nan() || q < 1e-6 {
            return 0.0;
        }
        let omega = 1.0 / (b.nodes[0] * b.nodes[1]) as f32;
        let mut gaps = 0.0;
        for l in 0..b.nodes[1] {
            for k in 0..b.nodes[0] {
                if self.region(b.node(k, l)) == super::Region::Gap {
                    gaps += omega;
                }
            }
        }
        let [a1, a2] = self.far().params().threads.each_ref().map(|t| t.coverage);
        let g = (1.0 - a1 - a2).max(0.0);
        ((1.0 - b.beta) * gaps + b.beta * g) * wo.z / q
    }
}
