//! Importance sampling of the projected BSDF F, with the exact density of the sampler.
//!
//! # The mixture
//!
//! For a fixed `wo` the sampler is a mixture of
//!
//! - per quadrature node of each thread set, three lobes in the node's own frame
//!   (`sample_lobes`): the *surface* lobe (`theta_i` from the Gaussian of width `gamma_s`
//!   in `theta_h`, narrowed by the foreshortening, the azimuth shaped like the masking
//!   `M_i = cos(phi_i)`), the *volume* lobe (`gamma_v`, the same azimuth), and the
//!   *diffuse* lobe for the isotropic `k_d` share (cosine-weighted about the thread
//!   normal `n_t`);
//! - a cosine-weighted lobe about `n` for the gap term, when the fabric has a gap colour;
//! - cosine-weighted hemisphere sampling, with a share from [`DEFENSIVE_SHARE`] (always)
//!   to [`DEFENSIVE_SHARE`] + [`BROAD_COSINE_SHARE`] (when all of the energy is in broad
//!   lobes).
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
//! `sample_lobes`) so that the density stays bounded; that uses the rest of `u_lobe`
//! once the component is chosen.
//!
//! Both functions are deterministic functions of their arguments and allocate nothing:
//! `sample` computes the nodes' lobes for `wo` once (on the stack, for fabrics of up to
//! 64 nodes; in each of its three passes for larger ones), and calls `eval` once.
//! [`Fabric::sampler`] precomputes the per-node table for one `wo` when many directions
//! are drawn for it; it returns exactly the same samples.

use crate::frame::SetDir;
use crate::sample_lobes::{NodeLobes, SetConsts};
use crate::sample_math::cosine_hemisphere;
use crate::{Fabric, Rgb, Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// The least share of samples drawn cosine-weighted over the hemisphere, whatever the
/// lobe estimates say: it bounds the weights where the estimates are poor.
pub const DEFENSIVE_SHARE: f32 = 0.05;

/// The further cosine-weighted share when all of the estimated energy is in broad lobes
/// (see [`cosine_share`]).
pub const BROAD_COSINE_SHARE: f32 = 0.55;

/// The share of cosine-weighted hemisphere sampling in the mixture, from the estimated
/// energies: [`DEFENSIVE_SHARE`] plus [`BROAD_COSINE_SHARE`] times the share of the energy
/// in broad lobes. A broad lobe (the diffuse ones, the gap, a Gaussian lobe as wide as
/// linen's volume lobe) spreads F over the hemisphere much like the cosine does, and
/// sums of such lobes over tilted nodes are matched better by the cosine than by the
/// mixture of their shapes (which over-weights grazing directions, where F also has
/// the visible-length factor `P_i`); a sharp lobe is not. 1 when nothing has energy.
#[inline]
fn cosine_share(total: f32, broad: f32) -> f32 {
    if total > 0.0 && total.is_finite() {
        DEFENSIVE_SHARE + BROAD_COSINE_SHARE * (broad / total).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// A sampled incident direction (pbrt-v4's `BSDFSample`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// The incident direction, a unit vector in the frame the BSDF was called in.
    pub wi: Vec3,
    /// `F(wi, wo) / pdf`: the projected BSDF (cosine included) over the density; finite,
    /// >= 0, zero where F is zero.
    pub weight: Rgb,
    /// The density of `wi` in solid angle (1/sr), the value [`Fabric::pdf`] returns; > 0.
    pub pdf: f32,
}

/// Fabrics with at most this many nodes (both sets) are sampled with the nodes' lobes
/// computed once, on the stack; larger ones compute them in each of the three passes.
const CACHED_NODES: usize = 64;

/// What every pass needs about `wo`.
#[derive(Debug, Clone, Copy)]
struct Outgoing {
    wo: Vec3,
    /// `wo` in each set's frame.
    dirs: [SetDir; 2],
    consts: [SetConsts; 2],
    /// The gap lobe's estimated energy, `(1 - a_1 - a_2) mean(gap) wo.z`.
    gap: f32,
}

/// Which component of the mixture a draw comes from.
enum Choice {
    /// A node's lobe, with the rest of `u_lobe` rescaled to [0, 1): a uniform number
    /// independent of the choice, for the thinning near the thread tangent.
    Node(NodeLobes, usize, f32),
    Gap,
    Defensive,
}

impl Fabric {
    /// Samples an incident direction for `wo` (local frame, unit, `wo.z >= 0`).
    ///
    /// `u_lobe` in [0, 1) picks the component of the mixture (see the module docs of
    /// `sample`), `u_dir` in [0, 1)^2 the direction within it. `None` when `wo` is below
    /// the surface or not finite, or the draw fails (below the horizon); the returned
    /// samples have the density [`Fabric::pdf`], and `weight = F(wi, wo) / pdf`.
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
        let out = self.outgoing(wo)?;
        let sets = self.sets();
        if sets[0].nodes.len() + sets[1].nodes.len() <= CACHED_NODES {
            // One pass computes the nodes' lobes; choice and pdf read them from the stack.
            let mut cache = [NodeLobes::EMPTY; CACHED_NODES];
            let mut len = 0;
            for l in self.node_lobes(&out).filter(|l| l.total() > 0.0) {
                cache[len] = l;
                len += 1;
            }
            let lobes = &cache[..len];
            let totals = mixture_total(lobes.iter().copied(), out.gap);
            let choice = choose(lobes.iter().copied(), out.gap, totals, u_lobe);
            let wi = self.draw(choice, u_dir)?;
            let pdf = self.mixture_pdf(&out, lobes.iter().copied(), Some(totals), wi);
            return Some(self.finish(wo, wi, pdf));
        }
        let totals = mixture_total(self.node_lobes(&out), out.gap);
        let choice = choose(self.node_lobes(&out), out.gap, totals, u_lobe);
        let wi = self.draw(choice, u_dir)?;
        let pdf = self.mixture_pdf(&out, self.node_lobes(&out), Some(totals), wi);
        Some(self.finish(wo, wi, pdf))
    }

    /// The density in solid angle (1/sr) with which [`Fabric::sample`] returns `wi` for
    /// `wo`: 0 when either is below the surface or not finite.
    pub fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        match self.outgoing(wo) {
            Some(out) => self.mixture_pdf(&out, self.node_lobes(&out), None, wi),
            None => 0.0,
        }
    }

    /// The sampler of this fabric for one fixed `wo`, with the per-node table built
    /// once: for drawing many directions for the same `wo` (tests, tabulation, tools).
    /// It returns bit for bit what [`Fabric::sample`] and [`Fabric::pdf`] return.
    ///
    /// Fabrics of up to 64 nodes keep the table inline (no allocation), so a renderer can
    /// build one per shading point and share it between light sampling's [`FabricSampler::pdf`]
    /// and the path's [`FabricSampler::sample`].
    pub fn sampler(&self, wo: Vec3) -> FabricSampler<'_> {
        let mut sampler = FabricSampler {
            fabric: self,
            out: None,
            table: Table::Inline([NodeLobes::EMPTY; CACHED_NODES], 0),
            totals: Totals {
                total: 0.0,
                broad: 0.0,
            },
        };
        sampler.reset(self, wo);
        sampler
    }

    fn outgoing(&self, wo: Vec3) -> Option<Outgoing> {
        if !(wo.z >= 0.0 && wo.is_finite()) {
            return None;
        }
        let params = self.params();
        let consts = [0, 1].map(|j| SetConsts::new(&params.threads[j]));
        let gap_share = (1.0 - consts[0].coverage - consts[1].coverage).max(0.0);
        Some(Outgoing {
            wo,
            dirs: [SetDir::new(0, wo), SetDir::new(1, wo)],
            consts,
            gap: gap_share * (params.gap.element_sum() / 3.0) * wo.z,
        })
    }

    /// Every node of both sets seen from `wo`, warp first, in node order.
    fn node_lobes<'a>(&'a self, out: &'a Outgoing) -> impl Iterator<Item = NodeLobes> + 'a {
        let fresnel = self.params().fresnel;
        self.sets().iter().enumerate().flat_map(move |(j, set)| {
            set.nodes
                .iter()
                .map(move |node| NodeLobes::new(j, &out.consts[j], fresnel, node, out.dirs[j]))
        })
    }

    fn draw(&self, choice: Choice, u: Vec2) -> Option<Vec3> {
        let wi = match choice {
            Choice::Node(lobes, lobe, accept) => lobes.draw(lobe, u, accept)?.to_local(lobes.set),
            Choice::Gap => cosine_hemisphere(u),
            Choice::Defensive => cosine_hemisphere(u),
        };
        (wi.z >= 0.0 && wi.is_finite()).then_some(wi)
    }

    /// The mixture density at `wi`, summing `lobes` (every node with a non-zero energy,
    /// in node order). `totals`, when known, must be [`mixture_total`] of the same
    /// `lobes`; otherwise they are summed here, in the same order, to the same values.
    fn mixture_pdf(
        &self,
        out: &Outgoing,
        lobes: impl Iterator<Item = NodeLobes>,
        totals: Option<Totals>,
        wi: Vec3,
    ) -> f32 {
        if !(wi.z >= 0.0 && wi.is_finite()) {
            return 0.0;
        }
        let wi_sets = [SetDir::new(0, wi), SetDir::new(1, wi)];
        let mut density = 0.0f32;
        let Totals { total, broad } = match totals {
            Some(totals) => {
                for l in lobes {
                    density += l.density(wi_sets[l.set]);
                }
                totals
            }
            None => {
                let (mut total, mut broad) = (0.0f32, 0.0f32);
                for l in lobes {
                    density += l.density(wi_sets[l.set]);
                    total += l.total();
                    broad += l.broad;
                }
                Totals {
                    total: total + out.gap,
                    broad: broad + out.gap,
                }
            }
        };
        density += out.gap * wi.z * FRAC_1_PI;
        let cosine = wi.z * FRAC_1_PI;
        let share = cosine_share(total, broad);
        if share >= 1.0 {
            return cosine;
        }
        (1.0 - share) * (density / total) + share * cosine
    }

    fn finish(&self, wo: Vec3, wi: Vec3, pdf: f32) -> BsdfSample {
        let f = self.eval(wi, wo);
        let weight = if pdf > 0.0 { f / pdf } else { Rgb::ZERO };
        BsdfSample {
            wi,
            weight: if weight.is_finite() {
                weight
            } else {
                Rgb::ZERO
            },
            pdf,
        }
    }
}

/// The sum of every component's energy except the defensive one's.
/// Also the broad lobes' energy: the two numbers [`cosine_share`] takes.
fn mixture_total(lobes: impl Iterator<Item = NodeLobes>, gap: f32) -> Totals {
    let (mut total, mut broad) = (0.0f32, 0.0f32);
    for l in lobes {
        total += l.total();
        broad += l.broad;
    }
    Totals {
        total: total + gap,
        broad: broad + gap,
    }
}

/// The sums of the energies over the mixture.
#[derive(Debug, Clone, Copy)]
struct Totals {
    total: f32,
    broad: f32,
}

/// Picks the component for `u` in [0, 1): the defensive one with probability
/// [`cosine_share`], the others in proportion to their energy.
fn choose(lobes: impl Iterator<Item = NodeLobes>, gap: f32, totals: Totals, u: f32) -> Choice {
    let share = cosine_share(totals.total, totals.broad);
    if share >= 1.0 {
        return Choice::Defensive;
    }
    let total = totals.total;
    let target = u * (total / (1.0 - share));
    if target >= total {
        return Choice::Defensive;
    }
    let mut cum = 0.0f32;
    for l in lobes {
        for lobe in 0..3 {
            let last = cum;
            cum += l.energy[lobe];
            if target < cum {
                let rest = ((target - last) / (cum - last)).clamp(0.0, 1.0);
                return Choice::Node(l, lobe, rest);
            }
        }
    }
    cum += gap;
    if target < cum && gap > 0.0 {
        Choice::Gap
    } else {
        // Rounding left `target` between the last cumulative sum and `total`.
        Choice::Defensive
    }
}

/// A sampler's per-node table: inline for fabrics of up to [`CACHED_NODES`] nodes.
// The inline variant is large on purpose: a renderer keeps one sampler per thread and
// rebuilds it in place at every hit, without allocating.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Table {
    Inline([NodeLobes; CACHED_NODES], usize),
    Heap(Vec<NodeLobes>),
}

impl Table {
    #[inline]
    fn as_slice(&self) -> &[NodeLobes] {
        match self {
            Table::Inline(cache, len) => &cache[..*len],
            Table::Heap(v) => v,
        }
    }
}

/// The sampler of one fabric for one fixed `wo` ([`Fabric::sampler`]).
#[derive(Debug, Clone)]
pub struct FabricSampler<'a> {
    fabric: &'a Fabric,
    out: Option<Outgoing>,
    /// The nodes with a non-zero energy, in node order.
    table: Table,
    totals: Totals,
}

impl<'a> FabricSampler<'a> {
    /// Makes this the sampler of `fabric` for `wo` in place: the same as
    /// `*self = fabric.sampler(wo)`, without building (and copying) a new inline table,
    /// for a renderer that keeps one sampler and moves it from hit to hit.
    pub fn reset(&mut self, fabric: &'a Fabric, wo: Vec3) {
        self.fabric = fabric;
        self.out = fabric.outgoing(wo);
        let sets = fabric.sets();
        let small = sets[0].nodes.len() + sets[1].nodes.len() <= CACHED_NODES;
        match (&mut self.table, small) {
            (Table::Inline(_, len), true) => *len = 0,
            (table, true) => *table = Table::Inline([NodeLobes::EMPTY; CACHED_NODES], 0),
            (table, false) => *table = Table::Heap(Vec::new()),
        }
        if let Some(out) = &self.out {
            let lobes = fabric.node_lobes(out).filter(|l| l.total() > 0.0);
            match &mut self.table {
                Table::Inline(cache, len) => {
                    for l in lobes {
                        cache[*len] = l;
                        *len += 1;
                    }
                }
                Table::Heap(v) => v.extend(lobes),
            }
        }
        self.totals = mixture_total(
            self.table.as_slice().iter().copied(),
            self.out.map_or(0.0, |out| out.gap),
        );
    }
}

impl FabricSampler<'_> {
    /// [`Fabric::sample`] for this sampler's `wo`.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let wi = self.sample_wi(u_lobe, u_dir)?;
        let out = self.out.as_ref()?;
        Some(self.fabric.finish(out.wo, wi, self.pdf(wi)))
    }

    /// The direction [`FabricSampler::sample`] returns, without its pdf and weight.
    pub fn sample_wi(&self, u_lobe: f32, u_dir: Vec2) -> Option<Vec3> {
        let out = self.out.as_ref()?;
        let choice = choose(
            self.table.as_slice().iter().copied(),
            out.gap,
            self.totals,
            u_lobe,
        );
        self.fabric.draw(choice, u_dir)
    }

    /// [`Fabric::pdf`] for this sampler's `wo`.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        match &self.out {
            Some(out) => self.fabric.mixture_pdf(
                out,
                self.table.as_slice().iter().copied(),
                Some(self.totals),
                wi,
            ),
            None => 0.0,
        }
    }
}
