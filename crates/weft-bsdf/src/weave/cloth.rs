//! A two-sided cloth with a weave and see-through gaps (weave spec 1.4, 6, 7.4), as a
//! renderer uses it: directions in the shading frame `(u, v, n)`, the side `wo` is on
//! picking the face, exactly as [`Cloth`] picks the fabric. Without a footprint, or with
//! one covering a repeat, and with a black transmission, every value is [`Cloth`]'s bit
//! for bit.

use super::filter::Footprint;
use super::{ShadowMode, WeaveParams, WeaveSampler, WovenFace};
use crate::{BsdfSample, Cloth, ClothSampler, FabricError, FabricParams, Rgb, Vec2, Vec3};

/// Luminance weights of weave spec 7.4.
fn lum(c: Rgb) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// A cloth whose fabric file has a `[weave]` or a `transmission` (weave spec 8.1).
#[derive(Debug, Clone)]
pub struct WovenCloth {
    /// The far field: front and back fabrics (with the averaged thread colours of weave
    /// spec 3.6) and the rotation rho.
    pub cloth: Cloth,
    /// The front and back faces, when there is a weave.
    faces: Option<Box<[WovenFace; 2]>>,
    /// The colour T of light passing straight through the gaps.
    pub transmission: Rgb,
    /// How shadow rays cross the gaps.
    pub shadows: ShadowMode,
}

impl WovenCloth {
    /// The cloth of front and back parameters, woven with `weave` (the back with the
    /// complement pattern), its gaps transmitting `transmission`, its thread frame turned
    /// by `rotation` radians.
    ///
    /// With a transmission the faces share their holes (weave spec 6.2): a back equal to
    /// the front gets the coverages the front's widths give on the complement pattern,
    /// and a different back must already have them (within 1e-4, error otherwise);
    /// without a weave the faces' gap shares must agree.
    pub fn new(
        front: &FabricParams,
        back: &FabricParams,
        weave: Option<&WeaveParams>,
        transmission: Rgb,
        rotation: f32,
    ) -> Result<WovenCloth, FabricError> {
        let see_through = transmission != Rgb::ZERO;
        let gap_share = |p: &FabricParams| {
            1.0 - f64::from(p.threads[0].coverage) - f64::from(p.threads[1].coverage)
        };
        let (cloth, faces) = match weave {
            Some(w) => {
                let f = WovenFace::new(front, w, false, None)?;
                let b = if see_through && gap_share(front) > 0.0 {
                    // The holes are shared (weave spec 6.2): the back keeps the front's
                    // widths, and its coverages are those they give on 1 - W.
                    let [l1, l2] = f.layout().lambda;
                    let c = w.matrix.warp_share();
                    let expected = [l1 * (1.0 - c * l2), l2 * (1.0 - (1.0 - c) * l1)];
                    let mut back = back.clone();
                    if back == *front {
                        for (t, a) in back.threads.iter_mut().zip(expected) {
                            t.coverage = a as f32;
                        }
                    } else {
                        for (j, name) in ["warp", "weft"].into_iter().enumerate() {
                            let a = f64::from(back.threads[j].coverage);
                            if (a - expected[j]).abs() > 1e-4 {
                                return Err(FabricError::invalid(
                                    format!("back.{name}.coverage"),
                                    format!(
                                        "a see-through cloth's back must share the front's holes: expected coverages {:.6}, {:.6} (the front's widths on the complement pattern), got {a}",
                                        expected[0], expected[1]
                                    ),
                                ));
                            }
                        }
                    }
                    WovenFace::new(&back, w, true, Some([l1, l2]))?
                } else {
                    WovenFace::new(back, w, true, None)?
                };
                let cloth = Cloth {
                    front: f.far().clone(),
                    back: b.far().clone(),
                    rotation,
                };
                (cloth, Some(Box::new([f, b])))
            }
            None => {
                if see_through && (gap_share(front) - gap_share(back)).abs() > 1e-4 {
                    return Err(FabricError::invalid(
                        "back",
                        format!(
                            "a see-through cloth's faces must have the same gap share 1 - a_1 - a_2: front {:.6}, back {:.6}",
                            gap_share(front),
                            gap_share(back)
                        ),
                    ));
                }
                let mut cloth = Cloth::new(crate::Fabric::new(front.clone())?);
                cloth.back = crate::Fabric::new(back.clone())?;
                cloth.rotation = rotation;
                (cloth, None)
            }
        };
        Ok(WovenCloth {
            cloth,
            faces,
            transmission,
            shadows: weave.map_or(ShadowMode::Averaged, |w| w.shadows),
        })
    }

    /// Whether light passes through the gaps (T not black).
    pub fn is_see_through(&self) -> bool {
        self.transmission != Rgb::ZERO
    }

    /// The woven face seen from `wo` (shading frame) and `fp` as that face sees it: the
    /// back face's v axis is flipped (cloth section 1), so its sigma_Y is negated.
    fn face(&self, wo: Vec3, fp: &Footprint) -> Option<(&WovenFace, Footprint)> {
        let faces = self.faces.as_deref()?;
        let back = wo.z < 0.0;
        let mut fp = *fp;
        fp.rotation = self.cloth.rotation;
        if back {
            fp.sigma[1] = -fp.sigma[1];
        }
        Some((&faces[usize::from(back)], fp))
    }

    /// The filtered BSDF F_R (weave spec 5.4) of the side facing `wo`, reflection only.
    pub fn eval(&self, fp: &Footprint, wi: Vec3, wo: Vec3) -> Rgb {
        let Some((face, fp)) = self.face(wo, fp) else {
            return self.cloth.eval(wi, wo);
        };
        match self.cloth.side(wi, wo) {
            Some((_, to_local)) => face.eval(&fp, to_local(wi), to_local(wo)),
            None => Rgb::ZERO,
        }
    }

    /// The see-through weight tau (weave spec 6.1, before the colour T) for the line
    /// through `w` (shading frame, either side), evaluated on the front face in the front
    /// frame: filtered at `fp`, or the far field's without differentials.
    pub fn transmittance(&self, fp: &Footprint, w: Vec3) -> f32 {
        let w = if w.z < 0.0 { -w } else { w };
        let Some((_, to_local)) = self.cloth.side(w, w) else {
            return 0.0;
        };
        let wl = to_local(w);
        match self.faces.as_deref() {
            Some([front, _]) => {
                let mut fp = *fp;
                fp.rotation = self.cloth.rotation;
                front.transmittance(&fp, wl)
            }
            None => {
                let far = &self.cloth.front;
                let q = far.visible_area(wl);
                if wl.z.is_nan() || q.is_nan() || q < 1e-6 {
                    return 0.0;
                }
                let [a1, a2] = far.params().threads.each_ref().map(|t| t.coverage);
                (1.0 - a1 - a2).max(0.0) * wl.z / q
            }
        }
    }

    /// What a shadow ray in direction `w` (shading frame) crossing the cloth at texture
    /// coordinates `uv` keeps: T tau_far(w) with `shadows = "averaged"` (or without a
    /// weave), T tau_pt at the crossing with `"resolved"` (weave spec 6.3).
    pub fn shadow_transmittance(&self, u: f64, v: f64, w: Vec3) -> Rgb {
        if !self.is_see_through() {
            return Rgb::ZERO;
        }
        let fp = match self.shadows {
            ShadowMode::Averaged => Footprint {
                duv: None,
                ..Footprint::point(u, v)
            },
            ShadowMode::Resolved => Footprint::point(u, v),
        };
        self.transmission * self.transmittance(&fp, w)
    }

    /// A rough reflection energy for choosing transmission (weave spec 7.4): the
    /// coverage-weighted albedo of the facing fabric. The spec asks for the reflection
    /// sampler's own estimate, which the far-field sampler does not expose; any positive
    /// value keeps the densities exact.
    fn reflection_energy(&self, wo: Vec3) -> f32 {
        let f = if wo.z < 0.0 {
            &self.cloth.back
        } else {
            &self.cloth.front
        };
        let p = f.params();
        let [a1, a2] = [p.threads[0].coverage, p.threads[1].coverage];
        lum(p.threads[0].albedo * a1 + p.threads[1].albedo * a2 + p.gap * (1.0 - a1 - a2).max(0.0))
    }

    /// The sampler for one `wo` (shading frame) at footprint `fp`.
    pub fn sampler(&self, fp: &Footprint, wo: Vec3) -> WovenClothSampler<'_> {
        let reflection = match self.face(wo, fp) {
            Some((face, fp)) => {
                let (_, to_local) = self.cloth.side(wo, wo).expect("wo is on its own side");
                Reflection::Woven(face.sampler(&fp, to_local(wo)))
            }
            None => Reflection::Far(self.cloth.sampler(wo)),
        };
        let mut s = WovenClothSampler {
            cloth: self,
            footprint: *fp,
            wo,
            reflection,
            tau: Rgb::ZERO,
            p_transmit: 0.0,
        };
        if self.is_see_through() && wo.z != 0.0 {
            let tau = self.transmission * self.transmittance(fp, wo);
            let t = lum(tau);
            if t > 0.0 && tau.is_finite() {
                let e = self.reflection_energy(wo);
                s.tau = tau;
                s.p_transmit = if e > 0.0 { t / (t + e) } else { 1.0 };
            }
        }
        s
    }
}

// The woven variant is large (a table of up to 64 nodes); boxing it would allocate at
// every hit, whereas the renderer keeps the whole sampler boxed from hit to hit.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Reflection<'a> {
    /// No weave: the far field's sampler.
    Far(ClothSampler<'a>),
    /// The filtered sampler of the facing face, in its local frame.
    Woven(WeaveSampler<'a>),
}

/// The sampler of a [`WovenCloth`] for one `wo`: transmission through the gaps with
/// probability P_T, else the reflection mixture (weave spec 7.3, 7.4).
#[derive(Debug)]
pub struct WovenClothSampler<'a> {
    cloth: &'a WovenCloth,
    footprint: Footprint,
    wo: Vec3,
    reflection: Reflection<'a>,
    /// tau_R T for this `wo`.
    tau: Rgb,
    /// P_T.
    p_transmit: f32,
}

impl WovenClothSampler<'_> {
    /// The probability P_T of a transmission sample.
    pub fn transmission_probability(&self) -> f32 {
        self.p_transmit
    }

    /// The reflection part's density in solid angle, times 1 - P_T.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        let p = match &self.reflection {
            Reflection::Far(s) => s.pdf(wi),
            Reflection::Woven(s) => match self.cloth.cloth.side(wi, self.wo) {
                Some((_, to_local)) => s.pdf(to_local(wi)),
                None => 0.0,
            },
        };
        if self.p_transmit > 0.0 {
            p * (1.0 - self.p_transmit)
        } else {
            p
        }
    }

    /// A sample: the straight-through delta lobe (`specular`, pdf P_T) or a reflection.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let mut u = u_lobe;
        let pt = self.p_transmit;
        if pt > 0.0 {
            if u < pt {
                return Some(BsdfSample {
                    wi: -self.wo,
                    weight: self.tau / pt,
                    pdf: pt,
                    specular: true,
                });
            }
            u = ((u - pt) / (1.0 - pt)).min(1.0 - f32::EPSILON / 2.0);
        }
        let s = match &self.reflection {
            Reflection::Far(s) => s.sample(u, u_dir)?,
            Reflection::Woven(s) => {
                let back = self.wo.z < 0.0;
                let s = s.sample(u, u_dir)?;
                BsdfSample {
                    wi: self.cloth.cloth.from_local(back, s.wi),
                    ..s
                }
            }
        };
        if pt > 0.0 {
            Some(BsdfSample {
                weight: s.weight / (1.0 - pt),
                pdf: s.pdf * (1.0 - pt),
                ..s
            })
        } else {
            Some(s)
        }
    }

    /// F_R at `wi` for this sampler's `wo` and footprint.
    pub fn eval(&self, wi: Vec3) -> Rgb {
        self.cloth.eval(&self.footprint, wi, self.wo)
    }
}
