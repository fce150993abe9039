//! A fabric as a vector of free parameters with bounds, and back (docs/fitting.md).
//!
//! Parameter names are `SET.NAME` with `SET` = `warp` or `weft` and `NAME` one of
//! `eta`, `albedo.r`, `albedo.g`, `albedo.b`, `kd`, `gamma_s`, `gamma_v`, `coverage`,
//! `offset_scale`. In `--free` and `--fix` lists a name may also be a group:
//! `warp.albedo` (its three channels), `gamma_s` (both sets), `albedo` (both sets, all
//! channels), `warp` (every parameter of the set).

use crate::FitError;
use weft_bsdf::{FabricParams, SET_NAMES};

/// What a parameter of one thread set is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Index of refraction, bounds [1.01, 3].
    Eta,
    /// One albedo channel (0 = r, 1 = g, 2 = b), bounds [0, 1].
    Albedo(usize),
    /// Isotropic share of volume scattering, bounds [0, 1].
    Kd,
    /// Surface lobe width in degrees, bounds [0.1, 90].
    GammaS,
    /// Volume lobe width in degrees, bounds [0.1, 90].
    GammaV,
    /// Coverage share, bounds [0, 1], with warp + weft <= 1.
    Coverage,
    /// Factor on every tangent offset of the set (1 = the starting curve), bounds
    /// [0, 90 / max |offset|] so that every offset stays in [-90, 90].
    OffsetScale,
}

impl Kind {
    /// Every kind, in the order names are listed.
    pub const ALL: [Kind; 9] = [
        Kind::Eta,
        Kind::Albedo(0),
        Kind::Albedo(1),
        Kind::Albedo(2),
        Kind::Kd,
        Kind::GammaS,
        Kind::GammaV,
        Kind::Coverage,
        Kind::OffsetScale,
    ];

    /// The name after the set prefix, e.g. `albedo.g`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Eta => "eta",
            Kind::Albedo(0) => "albedo.r",
            Kind::Albedo(1) => "albedo.g",
            Kind::Albedo(_) => "albedo.b",
            Kind::Kd => "kd",
            Kind::GammaS => "gamma_s",
            Kind::GammaV => "gamma_v",
            Kind::Coverage => "coverage",
            Kind::OffsetScale => "offset_scale",
        }
    }

    /// Whether the model is linear in this parameter (its Jacobian column is exact).
    pub fn is_albedo(self) -> bool {
        matches!(self, Kind::Albedo(_))
    }
}

/// One fittable parameter: a thread set (0 = warp, 1 = weft) and what.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Param {
    /// 0 = warp, 1 = weft.
    pub set: usize,
    /// Which parameter of the set.
    pub kind: Kind,
}

impl Param {
    /// Every parameter of both sets, warp first.
    pub fn all() -> Vec<Param> {
        (0..2)
            .flat_map(|set| Kind::ALL.map(|kind| Param { set, kind }))
            .collect()
    }

    /// The dotted name, e.g. `weft.gamma_v`.
    pub fn name(&self) -> String {
        format!("{}.{}", SET_NAMES[self.set], self.kind.name())
    }

    /// The parameter's value in `params`; offset scales are 1 by definition.
    pub fn value(&self, params: &FabricParams) -> f64 {
        let t = &params.threads[self.set];
        f64::from(match self.kind {
            Kind::Eta => t.eta,
            Kind::Albedo(c) => t.albedo[c],
            Kind::Kd => t.kd,
            Kind::GammaS => t.gamma_s,
            Kind::GammaV => t.gamma_v,
            Kind::Coverage => t.coverage,
            Kind::OffsetScale => 1.0,
        })
    }
}

/// The valid names and groups, for error messages and `--help`.
pub fn valid_names() -> String {
    let mut names: Vec<String> = Param::all().iter().map(Param::name).collect();
    names.extend(["warp.albedo", "weft.albedo", "warp", "weft"].map(String::from));
    names.extend(
        [
            "eta",
            "albedo",
            "kd",
            "gamma_s",
            "gamma_v",
            "coverage",
            "offset_scale",
        ]
        .map(String::from),
    );
    names.join(", ")
}

/// The parameters a list item names (a single parameter or a group).
pub fn resolve(item: &str) -> Result<Vec<Param>, FitError> {
    let item = item.trim();
    let all = Param::all();
    let exact: Vec<Param> = all.iter().copied().filter(|p| p.name() == item).collect();
    if !exact.is_empty() {
        return Ok(exact);
    }
    // Groups: SET (all of a set), SET.albedo, NAME (both sets), albedo (both sets).
    if let Some(set) = SET_NAMES.iter().position(|s| *s == item) {
        return Ok(all.into_iter().filter(|p| p.set == set).collect());
    }
    let (sets, rest): (Vec<usize>, &str) = match item.split_once('.') {
        Some((set, rest)) if SET_NAMES.contains(&set) => (
            vec![SET_NAMES.iter().position(|s| *s == set).unwrap_or(0)],
            rest,
        ),
        _ => (vec![0, 1], item),
    };
    let matched: Vec<Param> = all
        .into_iter()
        .filter(|p| sets.contains(&p.set))
        .filter(|p| p.kind.name() == rest || (rest == "albedo" && p.kind.is_albedo()))
        .collect();
    if matched.is_empty() {
        return Err(FitError::Parameter {
            problem: format!(
                "unknown parameter '{item}'; valid names are: {}",
                valid_names()
            ),
        });
    }
    Ok(matched)
}

/// The parameters a comma-separated list names, in list order without repeats.
pub fn parse_list(list: &str) -> Result<Vec<Param>, FitError> {
    let mut out: Vec<Param> = Vec::new();
    for item in list.split(',').filter(|s| !s.trim().is_empty()) {
        for p in resolve(item)? {
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// The default free parameters: albedo, kd, gamma_s and gamma_v of each set with
/// coverage > 0 (12 for a fabric whose two sets are both visible).
pub fn default_free(init: &FabricParams) -> Vec<Param> {
    Param::all()
        .into_iter()
        .filter(|p| init.threads[p.set].coverage > 0.0)
        .filter(|p| {
            matches!(
                p.kind,
                Kind::Albedo(_) | Kind::Kd | Kind::GammaS | Kind::GammaV
            )
        })
        .collect()
}

/// The free parameters of a fit with their bounds, over a starting fabric.
#[derive(Debug, Clone)]
pub struct ParamSpace {
    /// The starting fabric; fixed parameters keep its values.
    pub init: FabricParams,
    /// The free parameters, in vector order.
    pub free: Vec<Param>,
    /// Lower bounds, one per free parameter.
    pub lower: Vec<f64>,
    /// Upper bounds, one per free parameter.
    pub upper: Vec<f64>,
}

/// Which bound a parameter ended at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AtBound {
    /// Inside its range.
    No,
    /// At its lower bound.
    Lower,
    /// At its upper bound.
    Upper,
    /// At warp.coverage + weft.coverage = 1.
    CoverageSum,
}

impl ParamSpace {
    /// The space of `free` over `init`. Errors if a parameter cannot be fitted (its set
    /// has coverage 0, or an offset scale of a curve whose offsets are all 0) or if its
    /// starting value is outside its bounds.
    pub fn new(init: FabricParams, free: Vec<Param>) -> Result<ParamSpace, FitError> {
        init.validate()?;
        if free.is_empty() {
            return Err(FitError::Parameter {
                problem: "no free parameters: --fix removed all of them".to_owned(),
            });
        }
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for p in &free {
            let t = &init.threads[p.set];
            let other = &init.threads[1 - p.set];
            if t.coverage == 0.0 && p.kind != Kind::Coverage {
                return Err(FitError::Parameter {
                    problem: format!(
                        "{} cannot be fitted: {}.coverage is 0, so the set is not seen",
                        p.name(),
                        SET_NAMES[p.set]
                    ),
                });
            }
            let (lo, hi) = match p.kind {
                Kind::Eta => (1.01, 3.0),
                Kind::Albedo(_) | Kind::Kd => (0.0, 1.0),
                Kind::GammaS | Kind::GammaV => (0.1, 90.0),
                Kind::Coverage => {
                    let other_free = free.contains(&Param {
                        set: 1 - p.set,
                        kind: Kind::Coverage,
                    });
                    let room = if other_free {
                        1.0
                    } else {
                        1.0 - f64::from(other.coverage)
                    };
                    (0.0, room.max(0.0))
                }
                Kind::OffsetScale => {
                    let max = t.offsets.iter().fold(0.0f32, |m, a| m.max(a.abs()));
                    if max == 0.0 {
                        return Err(FitError::Parameter {
                            problem: format!(
                                "{} cannot be fitted: every tangent offset of {} is 0",
                                p.name(),
                                SET_NAMES[p.set]
                            ),
                        });
                    }
                    (0.0, 90.0 / f64::from(max))
                }
            };
            let v = p.value(&init);
            if !(lo..=hi).contains(&v) {
                return Err(FitError::Parameter {
                    problem: format!(
                        "{} starts at {v}, outside its fit range [{lo}, {hi}]",
                        p.name()
                    ),
                });
            }
            lower.push(lo);
            upper.push(hi);
        }
        Ok(ParamSpace {
            init,
            free,
            lower,
            upper,
        })
    }

    /// Number of free parameters.
    pub fn len(&self) -> usize {
        self.free.len()
    }

    /// Whether there are no free parameters (never true for a constructed space).
    pub fn is_empty(&self) -> bool {
        self.free.is_empty()
    }

    /// The starting vector.
    pub fn start(&self) -> Vec<f64> {
        self.free.iter().map(|p| p.value(&self.init)).collect()
    }

    /// Index of both coverages when both are free.
    fn coverage_pair(&self) -> Option<(usize, usize)> {
        let find = |set| {
            self.free.iter().position(|p| {
                *p == Param {
                    set,
                    kind: Kind::Coverage,
                }
            })
        };
        Some((find(0)?, find(1)?))
    }

    /// Projects `x` onto the feasible set: the box, then warp + weft coverage <= 1.
    pub fn project(&self, x: &mut [f64]) {
        for (k, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lower[k], self.upper[k]);
        }
        if let Some((a, b)) = self.coverage_pair() {
            let excess = x[a] + x[b] - 1.0;
            if excess > 0.0 {
                // Euclidean projection onto a + b = 1 within [0, 1]^2.
                x[a] -= 0.5 * excess;
                x[b] -= 0.5 * excess;
                if x[a] < 0.0 {
                    x[a] = 0.0;
                    x[b] = 1.0;
                } else if x[b] < 0.0 {
                    x[b] = 0.0;
                    x[a] = 1.0;
                }
            }
        }
    }

    /// The largest value parameter `k` may take with the others of `x` held.
    pub fn upper_at(&self, k: usize, x: &[f64]) -> f64 {
        match self.coverage_pair() {
            Some((a, b)) if k == a => self.upper[k].min(1.0 - x[b]),
            Some((a, b)) if k == b => self.upper[k].min(1.0 - x[a]),
            _ => self.upper[k],
        }
    }

    /// Which bound parameter `k` of `x` sits at, if any (within 1e-9 of the range).
    pub fn at_bound(&self, k: usize, x: &[f64]) -> AtBound {
        let tol = 1e-9 * (self.upper[k] - self.lower[k]).max(1e-300);
        if x[k] <= self.lower[k] + tol {
            AtBound::Lower
        } else if x[k] >= self.upper[k] - tol {
            AtBound::Upper
        } else if x[k] >= self.upper_at(k, x) - tol {
            AtBound::CoverageSum
        } else {
            AtBound::No
        }
    }

    /// The fabric at `x` over `base` (the starting fabric, or a version of it with frozen
    /// quadrature nodes). Offset scales multiply `base`'s offsets.
    pub fn apply(&self, base: &FabricParams, x: &[f64]) -> FabricParams {
        let mut params = base.clone();
        for (p, &v) in self.free.iter().zip(x) {
            let t = &mut params.threads[p.set];
            let v32 = v as f32;
            match p.kind {
                Kind::Eta => t.eta = v32,
                Kind::Albedo(c) => t.albedo[c] = v32,
                Kind::Kd => t.kd = v32,
                Kind::GammaS => t.gamma_s = v32,
                Kind::GammaV => t.gamma_v = v32,
                Kind::Coverage => t.coverage = v32,
                Kind::OffsetScale => {
                    for a in &mut t.offsets {
                        *a = (f64::from(*a) * v).clamp(-90.0, 90.0) as f32;
                    }
                }
            }
        }
        params
    }

    /// The fitted fabric at `x` over the starting fabric.
    pub fn fabric_params(&self, x: &[f64]) -> FabricParams {
        self.apply(&self.init, x)
    }
}
