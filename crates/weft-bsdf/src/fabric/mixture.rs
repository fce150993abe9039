//! The sampling mixture of one fabric for one `wo` (its design is in the docs of
//! `sample`): the components' energies, the choice of a component, the draw, and the
//! density of what is drawn. [`Fabric::sample`], [`Fabric::pdf`] and the
//! [`FabricSampler`](super::FabricSampler) all go through [`Mixture`].

use super::Fabric;
use super::density::density_sum;
use super::fill::fill_table;
use super::lobes::{NodeLobes, SetConsts};
use super::table::{BROAD, LobeBlock, LobeSink, TOTAL};
use crate::frame::SetDir;
use crate::warp::cosine_hemisphere;
use crate::{BsdfSample, Rgb, Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// The least share of samples drawn cosine-weighted over the hemisphere, whatever the
/// lobe estimates say: it bounds the weights where the estimates are poor.
pub const DEFENSIVE_SHARE: f32 = 0.05;

/// The further cosine-weighted share when all of the estimated energy is in broad lobes:
/// the cosine-weighted share of the mixture grows from [`DEFENSIVE_SHARE`] by this times
/// the share of the estimated energy in broad lobes (the diffuse lobes, the gap, wide
/// Gaussian lobes).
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

/// What the mixture needs about `wo`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Outgoing {
    pub wo: Vec3,
    /// `wo` in each set's frame.
    dirs: [SetDir; 2],
    consts: [SetConsts; 2],
    /// The gap lobe's estimated energy, `(1 - a_1 - a_2) mean(gap) wo.z`.
    pub gap: f32,
}

impl Outgoing {
    /// `wo` seen by `fabric`; `None` when `wo` is below the surface or not finite.
    pub fn new(fabric: &Fabric, wo: Vec3) -> Option<Outgoing> {
        if !(wo.z >= 0.0 && wo.is_finite()) {
            return None;
        }
        // The same products as `(1 - a_1 - a_2) * mean(gap) * wo.z` evaluated left to
        // right, the first two once per fabric.
        Some(Outgoing {
            wo,
            dirs: [SetDir::new(0, wo), SetDir::new(1, wo)],
            consts: fabric.set_consts,
            gap: fabric.gap_per_cos * wo.z,
        })
    }

    /// Every node of both sets of `fabric` seen from `wo`, warp first, in node order.
    pub fn node_lobes<'a>(&'a self, fabric: &'a Fabric) -> impl Iterator<Item = NodeLobes> + 'a {
        let fresnel = fabric.params().fresnel;
        fabric.sets.iter().enumerate().flat_map(move |(j, set)| {
            set.nodes
                .iter()
                .map(move |node| NodeLobes::new(j, &self.consts[j], fresnel, node, self.dirs[j]))
        })
    }

    /// Appends the nodes of [`Outgoing::lobes_with_energy`] to `table`, computed on the
    /// fabric's lanes (`fill`), with the same bits.
    #[inline]
    pub fn fill<T: LobeSink>(&self, fabric: &Fabric, table: &mut T) {
        fill_table(fabric, &self.consts, self.dirs, table);
    }

    /// The nodes of [`Outgoing::node_lobes`] with a non-zero energy: what a table keeps
    /// (and [`Outgoing::fill`] appends).
    #[cfg(test)]
    pub fn lobes_with_energy<'a>(
        &'a self,
        fabric: &'a Fabric,
    ) -> impl Iterator<Item = NodeLobes> + 'a {
        self.node_lobes(fabric).filter(|l| l.total() > 0.0)
    }
}

/// The sums of the energies over the mixture.
#[derive(Debug, Clone, Copy)]
pub(super) struct Totals {
    total: f32,
    broad: f32,
}

impl Totals {
    /// The totals of a mixture without components.
    pub const ZERO: Totals = Totals {
        total: 0.0,
        broad: 0.0,
    };

    /// The sum of every component's energy except the defensive one's, and the part of
    /// it in broad lobes: the two numbers [`cosine_share`] takes. `lobes` are the node
    /// lobes, `gap` the gap lobe's energy.
    #[inline]
    pub fn sum(lobes: impl Iterator<Item = NodeLobes>, gap: f32) -> Totals {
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

    /// [`Totals::sum`] of the lobes of a table's `blocks`: the same sums in the same
    /// order, read from the columns (the nodes without energy add +0).
    #[inline]
    pub fn of_blocks(blocks: &[LobeBlock], gap: f32) -> Totals {
        let (mut total, mut broad) = (0.0f32, 0.0f32);
        for block in blocks {
            let len = block.len();
            let totals = &block.column(TOTAL)[..len];
            let broads = &block.column(BROAD)[..len];
            for k in 0..len {
                total += totals[k];
                broad += broads[k];
            }
        }
        Totals {
            total: total + gap,
            broad: broad + gap,
        }
    }
}

/// The node lobes of a mixture, in node order: a table's blocks, or computed afresh at
/// every pass (for fabrics too large for a table on the stack). Lobes without energy
/// may be among them; they add nothing.
#[derive(Clone, Copy)]
pub(super) enum Lobes<'a> {
    Table(&'a [LobeBlock]),
    Fresh,
}

/// Which component of the mixture a draw comes from.
enum Choice {
    /// A node's lobe, with the rest of `u_lobe` rescaled to [0, 1): a uniform number
    /// independent of the choice, for the thinning near the thread tangent.
    Node(NodeLobes, usize, f32),
    Gap,
    Defensive,
}

/// The mixture of one fabric for one `wo` over `lobes`, whose energies sum to `totals`
/// ([`Totals::sum`]).
pub(super) struct Mixture<'a> {
    fabric: &'a Fabric,
    out: &'a Outgoing,
    lobes: Lobes<'a>,
    totals: Totals,
}

impl<'a> Mixture<'a> {
    /// The mixture of `fabric` for `out` over `lobes`, summing their totals.
    #[inline]
    pub fn new(fabric: &'a Fabric, out: &'a Outgoing, lobes: Lobes<'a>) -> Self {
        let totals = match lobes {
            Lobes::Table(blocks) => Totals::of_blocks(blocks, out.gap),
            Lobes::Fresh => Totals::sum(out.node_lobes(fabric), out.gap),
        };
        Mixture::with_totals(fabric, out, lobes, totals)
    }

    /// [`Mixture::new`] with the totals of `lobes` already summed.
    #[inline]
    pub fn with_totals(
        fabric: &'a Fabric,
        out: &'a Outgoing,
        lobes: Lobes<'a>,
        totals: Totals,
    ) -> Self {
        Mixture {
            fabric,
            out,
            lobes,
            totals,
        }
    }

    /// A direction, its density and its weight `F / pdf`; `None` when the draw fails.
    #[inline]
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let wi = self.sample_wi(u_lobe, u_dir)?;
        let pdf = self.pdf(wi);
        let f = self.fabric.eval(wi, self.out.wo);
        let weight = if pdf > 0.0 { f / pdf } else { Rgb::ZERO };
        Some(BsdfSample {
            wi,
            weight: if weight.is_finite() {
                weight
            } else {
                Rgb::ZERO
            },
            pdf,
            specular: false,
        })
    }

    /// The direction [`Mixture::sample`] returns: `u_lobe` picks the component, `u_dir`
    /// the direction within it.
    #[inline]
    pub fn sample_wi(&self, u_lobe: f32, u_dir: Vec2) -> Option<Vec3> {
        let wi = match self.choose(u_lobe) {
            Choice::Node(lobes, lobe, accept) => {
                lobes.draw(lobe, u_dir, accept)?.to_local(lobes.set)
            }
            Choice::Gap => cosine_hemisphere(u_dir),
            Choice::Defensive => cosine_hemisphere(u_dir),
        };
        (wi.z >= 0.0 && wi.is_finite()).then_some(wi)
    }

    /// The density of the mixture at `wi` in solid angle; 0 below the surface.
    #[inline]
    pub fn pdf(&self, wi: Vec3) -> f32 {
        if !(wi.z >= 0.0 && wi.is_finite()) {
            return 0.0;
        }
        let wi_sets = [SetDir::new(0, wi), SetDir::new(1, wi)];
        let mut density = match self.lobes {
            Lobes::Table(blocks) => density_sum(self.fabric.dispatch, blocks, wi_sets),
            Lobes::Fresh => {
                let mut density = 0.0f32;
                for l in self.out.node_lobes(self.fabric) {
                    density += l.density(wi_sets[l.set]);
                }
                density
            }
        };
        density += self.out.gap * wi.z * FRAC_1_PI;
        let cosine = wi.z * FRAC_1_PI;
        let Totals { total, broad } = self.totals;
        let share = cosine_share(total, broad);
        if share >= 1.0 {
            return cosine;
        }
        (1.0 - share) * (density / total) + share * cosine
    }

    /// Picks the component for `u` in [0, 1): the defensive one with probability
    /// [`cosine_share`], the others in proportion to their energy.
    fn choose(&self, u: f32) -> Choice {
        let Totals { total, broad } = self.totals;
        let share = cosine_share(total, broad);
        if share >= 1.0 {
            return Choice::Defensive;
        }
        let target = u * (total / (1.0 - share));
        if target >= total {
            return Choice::Defensive;
        }
        let mut cum = 0.0f32;
        let node = match self.lobes {
            Lobes::Table(blocks) => choose_in_blocks(blocks, target, &mut cum),
            Lobes::Fresh => choose_in(self.out.node_lobes(self.fabric), target, &mut cum),
        };
        if let Some(node) = node {
            return node;
        }
        let gap = self.out.gap;
        cum += gap;
        if target < cum && gap > 0.0 {
            Choice::Gap
        } else {
            // Rounding left `target` between the last cumulative sum and `total`.
            Choice::Defensive
        }
    }
}

/// The energy `target` falls in among the lobes of `lobes`, summed onto `cum` in node
/// order; `None` (and `cum` their sum) when it lies past them. The node is found on the
/// running sum of the nodes' totals (one dependent addition per node, the same sums as
/// [`Totals::sum`]), then the lobe within it ([`lobe_in`]).
#[inline]
fn choose_in(lobes: impl Iterator<Item = NodeLobes>, target: f32, cum: &mut f32) -> Option<Choice> {
    for l in lobes {
        let last = *cum;
        *cum += l.total();
        if target < *cum {
            return Some(lobe_in(l, (target - last) / (*cum - last)));
        }
    }
    None
}

/// [`choose_in`] over the lobes of a table's `blocks`, read from the sum column: the same
/// sums and comparisons. (A node without energy adds +0, so `target`, at least the sum
/// before it, never falls in it.)
#[inline]
fn choose_in_blocks(blocks: &[LobeBlock], target: f32, cum: &mut f32) -> Option<Choice> {
    for block in blocks {
        let len = block.len();
        let totals = &block.column(TOTAL)[..len];
        for (k, &total) in totals.iter().enumerate() {
            let last = *cum;
            *cum += total;
            if target < *cum {
                return Some(lobe_in(block.get(k), (target - last) / (*cum - last)));
            }
        }
    }
    None
}

/// The lobe of node `l` at the fraction `f` of its total energy (in [0, 1] up to
/// rounding), the lobes in order, with the rest of `f` within the lobe rescaled to [0, 1]:
/// lobe `j` for `f` in `[E_j, E_(j+1)) / total`, `E_j` the sum of the energies before it,
/// so each lobe with probability `energy_j / total`. Rounding that leaves `f` at or past
/// the last boundary picks the last lobe with energy.
#[inline]
fn lobe_in(l: NodeLobes, f: f32) -> Choice {
    let x = f.clamp(0.0, 1.0) * l.total();
    let (mut cum, mut last_lobe) = (0.0f32, 0);
    for (lobe, &e) in l.energy.iter().enumerate() {
        let before = cum;
        cum += e;
        if e > 0.0 {
            last_lobe = lobe;
            if x < cum {
                return Choice::Node(l, lobe, ((x - before) / e).clamp(0.0, 1.0));
            }
        }
    }
    Choice::Node(l, last_lobe, 1.0)
}
