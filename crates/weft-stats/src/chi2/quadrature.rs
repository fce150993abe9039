//! Sub-cell quadrature rules used to integrate a density over one histogram cell.

/// The quadrature rule applied per histogram cell and per dimension to integrate the pdf.
///
/// A 2D cell is integrated with the tensor product of the 1D rule, so a cell costs `n^2`
/// pdf evaluations for `GaussLegendre(n)` and `(m + 1)^2` for `Simpson(m)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quadrature {
    /// Gauss-Legendre with this many nodes per dimension (at least 1). Exact for
    /// polynomials of degree `2n - 1`; its nodes are strictly inside the cell, so a pdf
    /// that is discontinuous on a cell edge is never evaluated on that edge.
    GaussLegendre(usize),
    /// Composite Simpson's rule with this many intervals per dimension (even, at least 2).
    /// Its nodes include the cell edges.
    Simpson(usize),
}

impl Default for Quadrature {
    /// `GaussLegendre(8)`: 64 pdf evaluations per cell.
    fn default() -> Self {
        Quadrature::GaussLegendre(8)
    }
}

impl Quadrature {
    /// Nodes per dimension.
    pub fn nodes_per_dimension(self) -> usize {
        match self {
            Quadrature::GaussLegendre(n) => n,
            Quadrature::Simpson(m) => m + 1,
        }
    }

    /// The rule on `[0, 1]`: `(node, weight)` pairs with weights summing to 1.
    ///
    /// # Panics
    /// If the rule is invalid (`GaussLegendre(0)`, or `Simpson(m)` with `m` odd or 0).
    pub(crate) fn unit_rule(self) -> Vec<(f64, f64)> {
        match self {
            Quadrature::GaussLegendre(n) => {
                assert!(n >= 1, "Quadrature::GaussLegendre needs at least one node");
                gauss_legendre(n)
                    .into_iter()
                    .map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
                    .collect()
            }
            Quadrature::Simpson(m) => {
                assert!(
                    m >= 2 && m % 2 == 0,
                    "Quadrature::Simpson needs an even number of intervals >= 2, got {m}"
                );
                let h = 1.0 / m as f64;
                (0..=m)
                    .map(|i| {
                        let w = if i == 0 || i == m {
                            1.0
                        } else if i % 2 == 1 {
                            4.0
                        } else {
                            2.0
                        };
                        (i as f64 * h, w * h / 3.0)
                    })
                    .collect()
            }
        }
    }
}

/// Gauss-Legendre nodes and weights on `[-1, 1]`, by Newton's method on the Legendre
/// polynomial from the Chebyshev initial guesses. Accurate to ~1e-15 for any `n`.
pub(crate) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Initial guess of the i-th root (descending)
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // Three-term recurrence for P_n(x) and its derivative
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { x } else { p1 };
            let pn_1 = if n == 1 { 1.0 } else { p0 };
            dp = nf * (x * pn - pn_1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        if n == 1 {
            x = 0.0;
            dp = 1.0;
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out[i] = (-x, w);
        out[n - 1 - i] = (x, w);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in 1..=20 {
            let rule = Quadrature::GaussLegendre(n).unit_rule();
            assert_eq!(rule.len(), n);
            let total: f64 = rule.iter().map(|&(_, w)| w).sum();
            assert!((total - 1.0).abs() < 1e-14, "n={n}");
            // ∫_0^1 x^d dx = 1 / (d + 1) for d <= 2n - 1
            for d in 0..2 * n {
                let q: f64 = rule.iter().map(|&(x, w)| w * x.powi(d as i32)).sum();
                assert!((q - 1.0 / (d as f64 + 1.0)).abs() < 1e-13, "n={n} d={d}");
            }
            assert!(rule.iter().all(|&(x, _)| x > 0.0 && x < 1.0));
        }
    }

    #[test]
    fn simpson_integrates_cubics_exactly() {
        let rule = Quadrature::Simpson(4).unit_rule();
        assert_eq!(rule.len(), 5);
        for d in 0..4 {
            let q: f64 = rule.iter().map(|&(x, w)| w * x.powi(d)).sum();
            assert!((q - 1.0 / (d as f64 + 1.0)).abs() < 1e-14);
        }
    }

    #[test]
    #[should_panic]
    fn simpson_rejects_odd_intervals() {
        Quadrature::Simpson(3).unit_rule();
    }
}
