//! The fit: deterministic restarts, node-count rounds, uncertainties and the report.

use crate::FitError;
use crate::data::Dataset;
use crate::lm::{self, Problem, Settings, Stop};
use crate::model::{self, Loss, Model};
use crate::space::{AtBound, Kind, ParamSpace};
use std::fmt;
use weft_bsdf::FabricParams;
use weft_stats::Pcg32;

/// Correlations whose magnitude exceeds this are reported.
pub const CORRELATION_THRESHOLD: f64 = 0.9;

/// How to fit.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// The residual measure.
    pub loss: Loss,
    /// Number of starts: the given start, then `starts - 1` deterministic perturbations of it.
    pub starts: usize,
    /// Seed of the perturbations (the same seed gives the same fit).
    pub seed: u64,
    /// The solver's stopping rules.
    pub settings: Settings,
    /// Most rounds (see [`fit`]), the first included.
    pub max_rounds: usize,
}

/// The most starts of one fit ([`FitOptions::starts`]).
pub const MAX_STARTS: usize = 256;
/// The most solver iterations per start and round ([`Settings::max_iterations`]).
pub const MAX_ITERATIONS: usize = 10_000;

impl FitOptions {
    /// An error unless the starts are in 1..=[`MAX_STARTS`] and the iterations in
    /// 1..=[`MAX_ITERATIONS`]: the work of a fit grows with both, and without a bound a
    /// mistyped number runs for days.
    pub fn check(&self) -> Result<(), FitError> {
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return Err(FitError::Setup(format!(
                "--starts: expected 1 to {MAX_STARTS} starts, got {}",
                self.starts
            )));
        }
        let it = self.settings.max_iterations;
        if !(1..=MAX_ITERATIONS).contains(&it) {
            return Err(FitError::Setup(format!(
                "--max-iterations: expected 1 to {MAX_ITERATIONS} iterations, got {it}"
            )));
        }
        Ok(())
    }
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            loss: Loss::Relative,
            starts: 4,
            seed: 1,
            settings: Settings::default(),
            max_rounds: 4,
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParam {
    /// Dotted name, e.g. `warp.gamma_s`.
    pub name: String,
    /// The value the fit started from (the given start).
    pub start: f64,
    /// The fitted value.
    pub value: f64,
    /// One standard deviation from `s^2 (J^T J)^-1`; `None` for a parameter at a bound
    /// (held fixed there) or when `J^T J` is singular (the data do not determine it).
    pub sigma: Option<f64>,
    /// Whether it ended at a bound.
    pub bound: AtBound,
    /// Its bounds.
    pub range: (f64, f64),
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct FitReport {
    /// The fitted fabric (written with the starting fabric's quadrature settings).
    pub params: FabricParams,
    /// Each free parameter.
    pub fitted: Vec<FittedParam>,
    /// Pairs of free parameters with |correlation| > 0.9, largest first.
    pub correlations: Vec<(String, String, f64)>,
    /// Number of measurements.
    pub points: usize,
    /// The loss used.
    pub loss: Loss,
    /// RMS of `model - measured` over all channels (weighted), in the data's units.
    pub rms: f64,
    /// RMS of `(model - measured) / max(|measured|, floor)` (weighted).
    pub relative_rms: f64,
    /// Solver iterations of the chosen start, all its rounds.
    pub iterations: usize,
    /// Solver iterations over all starts and rounds.
    pub total_iterations: usize,
    /// Starts tried, and the index of the best one (0 = the given start).
    pub starts: (usize, usize),
    /// Rounds (node freezing and reweighting) of the chosen start.
    pub rounds: usize,
    /// Why the solver stopped in the last round.
    pub stop: Stop,
    /// `0.5 sum r^2` of the loss at the optimum.
    pub cost: f64,
    /// Residual variance `sum r^2 / (m - n)` used to scale the covariance.
    pub residual_variance: f64,
    /// `m - n`: residuals (3 per row of weight > 0) less the parameters not at a bound
    /// and not undetermined.
    pub degrees_of_freedom: usize,
}

impl FitReport {
    /// The fitted value of the named parameter.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.fitted.iter().find(|p| p.name == name).map(|p| p.value)
    }

    /// The named fitted parameter.
    pub fn param(&self, name: &str) -> Option<&FittedParam> {
        self.fitted.iter().find(|p| p.name == name)
    }

    /// The parameters the data do not determine: inside their bounds, but without an
    /// uncertainty because `J^T J` is singular (or they do not change the model at the
    /// data). Their fitted values are arbitrary, whatever the residual.
    pub fn undetermined(&self) -> Vec<&str> {
        self.fitted
            .iter()
            .filter(|p| p.bound == AtBound::No && p.sigma.is_none())
            .map(|p| p.name.as_str())
            .collect()
    }
}

struct Run {
    x: Vec<f64>,
    cost: f64,
    iterations: usize,
    rounds: usize,
    stop: Stop,
}

/// Fits the free parameters of `space` to `data`.
///
/// Each start is refined by the bounded Levenberg-Marquardt solver ([`crate::lm`]) with the
/// fabric's quadrature nodes frozen at the start's node counts ([`model::freeze_nodes`]);
/// starts are compared by the cost of the fabric as it will be written (default node
/// rule) with relative denominators taken from the measured values. From the best start,
/// further rounds re-freeze the nodes at the current estimate and, for the relative and
/// Huber losses, take the denominators from the current model (iterative reweighting,
/// see [`Loss::Relative`]), until neither the node counts nor the parameters change (at
/// most `max_rounds` rounds in all). The last round is the result.
pub fn fit(
    data: &Dataset,
    space: &ParamSpace,
    options: &FitOptions,
) -> Result<FitReport, FitError> {
    data.validate()?;
    options.check()?;
    let n = space.len();
    let weights = data.relative_weights();
    let m = 3 * weights.iter().filter(|&&w| w > 0.0).count();
    // Repeated rows are more data about the noise, not about the parameters: what can
    // be determined is at most 3 numbers per distinct direction pair.
    let pairs = distinct_pairs(data, &weights);
    if 3 * pairs <= n {
        return Err(FitError::Setup(format!(
            "{pairs} distinct direction pair{s} with weight > 0 {give} {r} residuals, which cannot \
             determine {n} free parameters; give more measurements or fewer free parameters",
            s = if pairs == 1 { "" } else { "s" },
            give = if pairs == 1 { "gives" } else { "give" },
            r = 3 * pairs,
        )));
    }
    let truth = Model::new(data, space, space.init.clone(), options.loss, None);
    let true_cost = |x: &[f64]| 0.5 * truth.residuals(x).iter().map(|r| r * r).sum::<f64>();
    let unscaled = |x: &[f64]| {
        let mut y = x.to_vec();
        for (k, p) in space.free.iter().enumerate() {
            if p.kind == Kind::OffsetScale {
                y[k] = 1.0;
            }
        }
        space.apply(&space.init, &y)
    };
    let refine = |x0: &[f64], reference: Option<&[model::Values]>| {
        let at = unscaled(x0);
        let frozen = Model::new(
            data,
            space,
            model::freeze_nodes(&at)?,
            options.loss,
            reference,
        );
        Ok::<_, FitError>((
            lm::minimize(&frozen, x0, &options.settings),
            model::node_counts(&at)?,
        ))
    };

    // Round 1 from every start, compared by the cost of the fabric as written.
    let mut total_iterations = 0;
    let mut runs: Vec<(lm::Solution, [usize; 2], f64)> = Vec::new();
    for start in starts(space, options) {
        let (sol, counts) = refine(&start, None)?;
        total_iterations += sol.iterations;
        let cost = true_cost(&sol.x);
        runs.push((sol, counts, cost));
    }
    let best_index = (0..runs.len())
        .min_by(|&a, &b| runs[a].2.total_cmp(&runs[b].2))
        .unwrap_or(0);
    let (first, mut used, _) = runs.swap_remove(best_index);
    let mut best = Run {
        cost: first.cost,
        iterations: first.iterations,
        x: first.x,
        rounds: 1,
        stop: first.stop,
    };
    // Further rounds: nodes re-frozen at the estimate's counts and, for the relative
    // losses, denominators re-taken from the estimate's model values.
    let reweight = options.loss != Loss::Absolute;
    for round in 2..=options.max_rounds {
        let counts = model::node_counts(&unscaled(&best.x))?;
        if counts == used && !reweight {
            break;
        }
        let reference = reweight.then(|| truth.values(&best.x));
        let (sol, counts) = refine(&best.x, reference.as_deref())?;
        total_iterations += sol.iterations;
        let change = sol
            .x
            .iter()
            .zip(&best.x)
            .enumerate()
            .map(|(k, (a, b))| (a - b).abs() / (space.upper[k] - space.lower[k]))
            .fold(0.0, f64::max);
        let settled = counts == used && change < 1e-7;
        used = counts;
        best = Run {
            cost: sol.cost,
            iterations: best.iterations + sol.iterations,
            x: sol.x,
            rounds: round,
            stop: sol.stop,
        };
        if settled {
            break;
        }
    }
    let x = best.x;

    // Uncertainties from the Jacobian at the optimum, nodes frozen at its counts (the
    // model as written, locally smooth).
    let reference = (options.loss != Loss::Absolute).then(|| truth.values(&x));
    let frozen = Model::new(
        data,
        space,
        model::freeze_nodes(&unscaled(&x))?,
        options.loss,
        reference.as_deref(),
    );
    let r = frozen.residuals(&x);
    let jac = frozen.jacobian(&x, &r);
    let inside: Vec<usize> = (0..n)
        .filter(|&k| space.at_bound(k, &x) == AtBound::No)
        .filter(|&k| jac[k].iter().any(|v| *v != 0.0))
        .collect();
    let dof = (m - inside.len()).max(1);
    let residual_variance = r.iter().map(|v| v * v).sum::<f64>() / dof as f64;
    let sub: Vec<Vec<f64>> = inside.iter().map(|&k| jac[k].clone()).collect();
    let (a, _) = lm::normal_equations(&sub, &r);
    let cov = lm::spd_inverse(&a);
    let mut sigma = vec![None; n];
    let mut correlations = Vec::new();
    if let Some(cov) = &cov {
        for (i, &k) in inside.iter().enumerate() {
            sigma[k] = Some((residual_variance * cov[i][i]).sqrt()).filter(|s| s.is_finite());
            for (j, &l) in inside.iter().enumerate().skip(i + 1) {
                let rho = cov[i][j] / (cov[i][i] * cov[j][j]).sqrt();
                if rho.is_finite() && rho.abs() > CORRELATION_THRESHOLD {
                    correlations.push((space.free[k].name(), space.free[l].name(), rho));
                }
            }
        }
    }
    correlations.sort_by(|a, b| b.2.abs().total_cmp(&a.2.abs()));

    let start = space.start();
    let fitted = space
        .free
        .iter()
        .enumerate()
        .map(|(k, p)| FittedParam {
            name: p.name(),
            start: start[k],
            value: x[k],
            sigma: sigma[k],
            bound: space.at_bound(k, &x),
            range: (space.lower[k], space.upper_at(k, &x)),
        })
        .collect();
    let (rms, relative_rms) = rms(data, &weights, &truth, &x);
    Ok(FitReport {
        params: space.fabric_params(&x),
        fitted,
        correlations,
        points: data.points.len(),
        loss: options.loss,
        rms,
        relative_rms,
        iterations: best.iterations,
        total_iterations,
        starts: (options.starts.max(1), best_index),
        rounds: best.rounds,
        stop: best.stop,
        cost: best.cost,
        residual_variance,
        degrees_of_freedom: m - inside.len(),
    })
}

/// The weighted RMS of absolute and relative errors of the model at `x` (`weights`
/// relative, in [0, 1], so the sums cannot overflow).
fn rms(data: &Dataset, weights: &[f64], model: &Model, x: &[f64]) -> (f64, f64) {
    let floor = model::relative_floor(data);
    let values = model.values(x);
    let (mut abs2, mut rel2, mut total) = (0.0, 0.0, 0.0);
    for ((v, p), &w) in values.iter().zip(&data.points).zip(weights) {
        for c in 0..3 {
            let e = v.rgb[c] - p.value[c];
            abs2 += w * e * e;
            rel2 += w * (e / p.value[c].abs().max(floor)).powi(2);
        }
        total += 3.0 * w;
    }
    ((abs2 / total).sqrt(), (rel2 / total).sqrt())
}

/// The number of distinct direction pairs among rows of weight > 0 (azimuths taken
/// modulo 360, and ignored at theta = 0 where they do not change the direction).
fn distinct_pairs(data: &Dataset, weights: &[f64]) -> usize {
    let key = |theta: f64, phi: f64| {
        let phi = if theta == 0.0 {
            0.0
        } else {
            phi.rem_euclid(360.0)
        };
        // + 0.0 turns -0 into +0.
        [(theta + 0.0).to_bits(), (phi + 0.0).to_bits()]
    };
    let mut pairs: Vec<[[u64; 2]; 2]> = data
        .points
        .iter()
        .zip(weights)
        .filter(|(_, w)| **w > 0.0)
        .map(|(p, _)| {
            let a = p.angles;
            [key(a[0], a[1]), key(a[2], a[3])]
        })
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    pairs.len()
}

/// The starts: the given one, then deterministic perturbations of it (lobe widths,
/// albedos, eta - 1 and offset scales by a factor 2^u, kd and coverage by +-u/4, with u
/// uniform in [-1, 1] from PCG32 seeded by `options.seed`, one stream per start).
fn starts(space: &ParamSpace, options: &FitOptions) -> Vec<Vec<f64>> {
    let x0 = space.start();
    let mut out = vec![x0.clone()];
    for s in 1..options.starts.max(1) {
        let mut rng = Pcg32::with_stream(options.seed, s as u64);
        let mut x: Vec<f64> = space
            .free
            .iter()
            .zip(&x0)
            .map(|(p, &v)| {
                let u = 2.0 * rng.next_f64() - 1.0;
                match p.kind {
                    Kind::Kd | Kind::Coverage => v + 0.25 * u,
                    Kind::Eta => 1.0 + (v - 1.0) * 2f64.powf(u),
                    Kind::Albedo(_) if v == 0.0 => 0.05 * (u + 1.0),
                    _ => v * 2f64.powf(u),
                }
            })
            .collect();
        space.project(&mut x);
        out.push(x);
    }
    out
}

impl fmt::Display for Loss {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Loss::Relative => "relative",
            Loss::Absolute => "absolute",
            Loss::Huber => "huber",
        })
    }
}

impl fmt::Display for FitReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "fit: {} measurements, {} free parameters, {} loss",
            self.points,
            self.fitted.len(),
            self.loss
        )?;
        writeln!(
            f,
            "residual: RMS {:.4e} (data units), relative RMS {:.4e}; {} degrees of freedom",
            self.rms, self.relative_rms, self.degrees_of_freedom
        )?;
        let undetermined = self.undetermined();
        if !undetermined.is_empty() {
            writeln!(
                f,
                "warning: not determined by the data (J^T J is singular): {}; their fitted \
                 values are arbitrary and the residual says nothing about them: fix them or \
                 add measurements that depend on them",
                undetermined.join(", ")
            )?;
        }
        writeln!(
            f,
            "iterations: {} (best of {} starts: start {}; {} round{}; stopped: {:?}); {} over all starts",
            self.iterations,
            self.starts.0,
            self.starts.1,
            self.rounds,
            if self.rounds == 1 { "" } else { "s" },
            self.stop,
            self.total_iterations
        )?;
        writeln!(
            f,
            "{:<20} {:>12} {:>12} {:>12}  note",
            "parameter", "start", "fitted", "+- 1 sigma"
        )?;
        for p in &self.fitted {
            let sigma = match p.sigma {
                Some(s) => format!("{s:.3e}"),
                None => "-".to_owned(),
            };
            let note = match p.bound {
                AtBound::No if p.sigma.is_none() => "not determined by the data".to_owned(),
                AtBound::No => String::new(),
                AtBound::Lower => format!("stopped at its lower bound {}", p.range.0),
                AtBound::Upper => format!("stopped at its upper bound {}", p.range.1),
                AtBound::CoverageSum => "stopped at warp.coverage + weft.coverage = 1".to_owned(),
            };
            writeln!(
                f,
                "{:<20} {:>12.6} {:>12.6} {:>12}  {note}",
                p.name, p.start, p.value, sigma
            )?;
        }
        if self.correlations.is_empty() {
            writeln!(f, "no correlations above {CORRELATION_THRESHOLD}")?;
        } else {
            writeln!(
                f,
                "correlations above {CORRELATION_THRESHOLD} (these parameters are poorly determined apart):"
            )?;
            for (a, b, rho) in &self.correlations {
                writeln!(f, "  {a} ~ {b}: {rho:+.3}")?;
            }
        }
        Ok(())
    }
}
