//! Pooling of small cells, Pearson's statistic, and the result a test returns.

use std::fmt;

use crate::special::chi2_sf;

/// Pearson's chi-square statistic after pooling cells with small expected counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PooledStatistic {
    /// Pearson's statistic `sum (obs - exp)^2 / exp` over the cells left after pooling.
    pub statistic: f64,
    /// Degrees of freedom: the number of cells after pooling minus one (the total is fixed).
    /// Zero when everything pooled into one cell, in which case there is nothing to test.
    pub dof: usize,
    /// How many original cells went into the pooled cell (0 if none was pooled).
    pub pooled_cells: usize,
    /// Expected count of the pooled cell.
    pub pooled_expected: f64,
    /// Observed count of the pooled cell.
    pub pooled_observed: u64,
}

/// Whether an expected count says the cell can hold no samples (zero, negative or NaN).
fn no_mass(expected: f64) -> bool {
    expected.is_nan() || expected <= 0.0
}

/// Pearson's chi-square statistic of `observed` against `expected` counts, pooling cells
/// whose expected count is below `min_expected` (in the manner of Mitsuba 3 and pbrt-v4).
///
/// Cells are visited in order of increasing expected count. Cells with an expected count
/// below `min_expected` go into one pooled cell, and so do the next larger ones until the
/// pooled expectation reaches `min_expected`; every other cell is its own term. The pooled
/// cell is one more term. Cells with expected count zero and observed count zero are left
/// out altogether.
///
/// Returns `Err(index)` of the first cell (in index order) with expected count zero (or
/// negative, or not finite) but a non-zero observed count: samples where the density says
/// there can be none, which no statistic should average away.
///
/// # Panics
/// If the two slices have different lengths.
pub fn pooled_statistic(
    observed: &[u64],
    expected: &[f64],
    min_expected: f64,
) -> Result<PooledStatistic, usize> {
    pool(observed, expected, min_expected).map(|(p, _)| p)
}

/// [`pooled_statistic`], also returning which cells went into the pooled cell.
fn pool(
    observed: &[u64],
    expected: &[f64],
    min_expected: f64,
) -> Result<(PooledStatistic, Vec<bool>), usize> {
    assert_eq!(
        observed.len(),
        expected.len(),
        "pooled_statistic: length mismatch"
    );
    if let Some(i) = (0..observed.len()).find(|&i| observed[i] > 0 && no_mass(expected[i])) {
        return Err(i);
    }
    let mut order: Vec<usize> = (0..observed.len()).filter(|&i| expected[i] > 0.0).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));

    let mut statistic = 0.0;
    let mut terms = 0usize;
    let (mut pooled_expected, mut pooled_observed, mut pooled_cells) = (0.0, 0u64, 0usize);
    let mut is_pooled = vec![false; observed.len()];
    for i in order {
        let (o, e) = (observed[i] as f64, expected[i]);
        if e < min_expected || (pooled_cells > 0 && pooled_expected < min_expected) {
            pooled_expected += e;
            pooled_observed += observed[i];
            pooled_cells += 1;
            is_pooled[i] = true;
        } else {
            statistic += (o - e) * (o - e) / e;
            terms += 1;
        }
    }
    if pooled_cells > 0 {
        let d = pooled_observed as f64 - pooled_expected;
        statistic += d * d / pooled_expected;
        terms += 1;
    }
    let statistic = PooledStatistic {
        statistic,
        dof: terms.saturating_sub(1),
        pooled_cells,
        pooled_expected,
        pooled_observed,
    };
    Ok((statistic, is_pooled))
}

/// The significance level of each of `test_count` tests such that the family of tests
/// has overall significance `alpha` (Sidak correction): `1 - (1 - alpha)^(1 / test_count)`.
///
/// Computed with `ln_1p` and `exp_m1` so that it stays accurate for tiny levels.
pub fn sidak_threshold(alpha: f64, test_count: u32) -> f64 {
    let n = f64::from(test_count.max(1));
    -((-alpha).ln_1p() / n).exp_m1()
}

/// The outcome of a chi-square goodness-of-fit test.
///
/// Its [`Display`](fmt::Display) is [`report`](Self::report), so a failing test can
/// `assert!(result.passed, "{result}")`.
#[derive(Clone, Debug)]
pub struct ChiSquareResult {
    /// Pearson's statistic after pooling (0 if the test stopped early).
    pub statistic: f64,
    /// Degrees of freedom of the statistic.
    pub dof: usize,
    /// The p-value: probability of a statistic at least this large if the sampler
    /// realises the pdf (0 if the test stopped early).
    pub p_value: f64,
    /// The per-test significance level after the Sidak correction; the test fails if
    /// `p_value < threshold`.
    pub threshold: f64,
    /// Whether the test passed: no immediate failure, the pdf integral within tolerance,
    /// at least one degree of freedom, and `p_value >= threshold`.
    pub passed: bool,
    /// Why the test failed without (or besides) the p-value, if it did: samples where
    /// the pdf is zero, invalid samples or pdf values, a pdf integral above 1, too few
    /// cells. `None` if nothing of this kind happened.
    pub failure: Option<String>,
    /// The integral of the pdf over the whole domain, from the sub-cell quadrature.
    pub pdf_integral: f64,
    /// Number of times the sampler was called.
    pub sample_count: u64,
    /// Number of samples that were returned (not `None`) and binned.
    pub valid_samples: u64,
    /// Observed count per histogram cell, row-major (see the domain's run method).
    pub observed: Vec<u64>,
    /// Expected count per histogram cell, same layout: `sample_count` times the pdf's
    /// integral over the cell.
    pub expected: Vec<f64>,
    /// A human-readable summary: the verdict, the numbers compared, and the worst cells.
    pub report: String,
}

impl fmt::Display for ChiSquareResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.report)
    }
}

/// Everything a domain-specific run hands over to be turned into a result.
pub(crate) struct Tally<'a> {
    pub observed: Vec<u64>,
    pub expected: Vec<f64>,
    pub pdf_integral: f64,
    pub sample_count: u64,
    pub valid_samples: u64,
    /// First immediate failure found while sampling or integrating.
    pub failure: Option<String>,
    /// Describes cell `i` for the report, e.g. its angle ranges.
    pub describe: &'a dyn Fn(usize) -> String,
}

/// Shared settings of the statistic, copied out of the test configuration.
pub(crate) struct Settings {
    pub significance: f64,
    pub test_count: u32,
    pub min_expected: f64,
    pub integral_tolerance: f64,
    pub worst_cells: usize,
}

/// Adds the failure category, pools, computes the p-value and writes the report.
pub(crate) fn finish(settings: &Settings, tally: Tally<'_>) -> ChiSquareResult {
    let threshold = sidak_threshold(settings.significance, settings.test_count);
    let n = tally.sample_count;
    let failed = n - tally.valid_samples;
    let mut failure = tally.failure;

    if failure.is_none() && tally.pdf_integral > 1.0 + settings.integral_tolerance {
        failure = Some(format!(
            "the pdf integrates to {:.6} over the domain, more than 1 + {}",
            tally.pdf_integral, settings.integral_tolerance
        ));
    }

    // Cells, then one category for failed samples with the mass the pdf leaves out
    let cell_count = tally.observed.len();
    let mut observed = tally.observed.clone();
    let mut expected = tally.expected.clone();
    observed.push(failed);
    expected.push(n as f64 * (1.0 - tally.pdf_integral).max(0.0));
    let describe = |i: usize| {
        if i == cell_count {
            "failed samples (None)".to_string()
        } else {
            (tally.describe)(i)
        }
    };

    let (mut statistic, mut dof, mut p_value) = (0.0, 0, 0.0);
    let mut pooled = None;
    let mut is_pooled = vec![false; observed.len()];
    if failure.is_none() {
        match pool(&observed, &expected, settings.min_expected) {
            Err(i) => {
                failure = Some(format!(
                    "{} sample(s) in a cell where the pdf integrates to zero: {}",
                    observed[i],
                    describe(i)
                ));
            }
            Ok((p, _)) if p.dof == 0 => {
                failure = Some(
                    "no degrees of freedom left after pooling: too few samples or cells"
                        .to_string(),
                );
            }
            Ok((p, members)) => {
                is_pooled = members;
                statistic = p.statistic;
                dof = p.dof;
                p_value = chi2_sf(statistic, dof as f64);
                pooled = Some(p);
            }
        }
    }
    let passed = failure.is_none() && p_value >= threshold;

    // Report: verdict, numbers, worst cells
    let mut report = String::new();
    use std::fmt::Write;
    let verdict = if passed { "passed" } else { "FAILED" };
    let _ = writeln!(
        report,
        "chi-square test {verdict}: statistic {statistic:.2}, dof {dof}, p-value {p_value:.3e} \
         (threshold {threshold:.3e}: significance {} Sidak-corrected over {} test(s))",
        settings.significance, settings.test_count
    );
    if let Some(why) = &failure {
        let _ = writeln!(report, "immediate failure: {why}");
    }
    let _ = writeln!(
        report,
        "samples: {n} drawn, {} valid, {failed} failed (None); pdf integral {:.6}, so {:.1} failures expected",
        tally.valid_samples, tally.pdf_integral, expected[cell_count]
    );
    if let Some(p) = pooled.filter(|p| p.pooled_cells > 0) {
        let _ = writeln!(
            report,
            "pooled {} cell(s) with expected < {}: obs {} exp {:.1}",
            p.pooled_cells, settings.min_expected, p.pooled_observed, p.pooled_expected
        );
    }
    // Cells that are terms of their own (not pooled), and samples where none may be
    let mut worst: Vec<(usize, f64)> = (0..observed.len())
        .filter(|&i| {
            let own_term = expected[i] > 0.0 && !is_pooled[i];
            let mass_missing = observed[i] > 0 && no_mass(expected[i]);
            (own_term && (failure.is_none() || expected[i] >= settings.min_expected))
                || mass_missing
        })
        .map(|i| {
            let (o, e) = (observed[i] as f64, expected[i]);
            let c = if e > 0.0 {
                (o - e) * (o - e) / e
            } else {
                f64::INFINITY
            };
            (i, c)
        })
        .collect();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1));
    worst.truncate(settings.worst_cells);
    if !worst.is_empty() {
        let _ = writeln!(report, "worst unpooled cells by (obs - exp)^2 / exp:");
        for (i, c) in worst {
            let _ = writeln!(
                report,
                "  {}: obs {:>9} exp {:>12.2} contribution {:.2}",
                describe(i),
                observed[i],
                expected[i],
                c
            );
        }
    }

    ChiSquareResult {
        statistic,
        dof,
        p_value,
        threshold,
        passed,
        failure,
        pdf_integral: tally.pdf_integral,
        sample_count: n,
        valid_samples: tally.valid_samples,
        observed: tally.observed,
        expected: tally.expected,
        report,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooling_merges_small_cells() {
        let observed = [1, 2, 0, 100, 50];
        let expected = [1.0, 2.0, 0.0, 100.0, 50.0];
        let p = pooled_statistic(&observed, &expected, 5.0).unwrap();
        // cells 0 and 1 (3.0) pool with 50.0 to reach 5; 100 stands alone => 2 terms
        assert_eq!(p.pooled_cells, 3);
        assert_eq!(p.dof, 1);
        assert_eq!(p.statistic, 0.0);
    }

    #[test]
    fn samples_in_empty_cells_are_reported() {
        assert_eq!(pooled_statistic(&[0, 3], &[10.0, 0.0], 5.0), Err(1));
    }

    #[test]
    fn sidak_matches_closed_form() {
        assert!((sidak_threshold(0.01, 1) - 0.01).abs() < 1e-15);
        let t = sidak_threshold(0.01, 100);
        assert!((t - (1.0 - 0.99f64.powf(0.01))).abs() < 1e-15);
        assert!(t < 0.01 / 100.0 * 1.01 && t > 0.01 / 100.0);
    }
}
