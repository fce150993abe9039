//! A bounded Levenberg-Marquardt least-squares solver with projected steps.
//!
//! Minimises `0.5 |r(x)|^2` over a feasible set given by a projection (a box, plus
//! whatever coupling the problem adds). Each iteration solves the damped normal equations
//! `(J^T J + lambda diag(J^T J)) dx = -J^T r` over the parameters that are not held at a
//! bound by the gradient (the active set), projects `x + dx` back onto the feasible set
//! and accepts it if the cost falls; the damping follows Nielsen's rule. Iterates are
//! feasible throughout, so every evaluation sees a valid fabric, and a parameter that the
//! data push out of range ends exactly at its bound.
//!
//! Why our own and not the `levenberg-marquardt` crate: that crate has no bounds, and the
//! usual way to add them (a smooth change of variables such as a logistic) only reaches a
//! bound asymptotically, which makes "stopped at the bound" a judgement call and flattens
//! the Jacobian there. With at most 20 parameters the dense algebra is a few dozen lines.

/// The least-squares problem the solver sees.
pub trait Problem {
    /// The residual vector at a feasible `x`.
    fn residuals(&self, x: &[f64]) -> Vec<f64>;
    /// The Jacobian at `x` (with `r` = residuals at `x`), as one column per parameter.
    fn jacobian(&self, x: &[f64], r: &[f64]) -> Vec<Vec<f64>>;
    /// Moves `x` onto the feasible set.
    fn project(&self, x: &mut [f64]);
    /// Whether parameter `k` of `x` is at its lower (`-1`), upper (`1`) or no (`0`) bound.
    fn bound_side(&self, k: usize, x: &[f64]) -> i32;
}

/// Stopping rules.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Most iterations (Jacobian evaluations).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub cost_tolerance: f64,
    /// Stop when every component of a step is below this times (|x| + this).
    pub step_tolerance: f64,
    /// Stop when the scaled projected gradient (cosine between r and each free column) is below this.
    pub gradient_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            max_iterations: 100,
            cost_tolerance: 1e-10,
            step_tolerance: 1e-9,
            gradient_tolerance: 1e-10,
        }
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// An accepted step changed the cost by less than the cost tolerance.
    Cost,
    /// The step became smaller than the step tolerance.
    Step,
    /// The projected gradient vanished.
    Gradient,
    /// No step lowers the cost even with very strong damping.
    NoProgress,
    /// The iteration limit was reached.
    Iterations,
}

/// The solver's result.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The final parameters (feasible).
    pub x: Vec<f64>,
    /// The residuals at `x`.
    pub residuals: Vec<f64>,
    /// `0.5 |r|^2` at `x`.
    pub cost: f64,
    /// Iterations (Jacobian evaluations).
    pub iterations: usize,
    /// Residual evaluations, the starting one included.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: Stop,
}

fn half_norm2(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

/// Minimises the problem from `x0` (projected first).
pub fn minimize(problem: &impl Problem, x0: &[f64], settings: &Settings) -> Solution {
    let n = x0.len();
    let mut x = x0.to_vec();
    problem.project(&mut x);
    let mut r = problem.residuals(&x);
    let mut cost = half_norm2(&r);
    let mut evaluations = 1;
    let mut lambda = 1e-3;
    let mut nu = 2.0;
    let mut iterations = 0;
    let stop = 'outer: loop {
        if iterations >= settings.max_iterations {
            break Stop::Iterations;
        }
        if cost == 0.0 {
            break Stop::Gradient;
        }
        iterations += 1;
        let jac = problem.jacobian(&x, &r);
        let (a, g) = normal_equations(&jac, &r);
        // The active set: parameters at a bound whose gradient pushes them outwards stay put.
        let free: Vec<usize> = (0..n)
            .filter(|&k| a[k][k] > 0.0)
            .filter(|&k| match problem.bound_side(k, &x) {
                -1 => g[k] < 0.0,
                1 => g[k] > 0.0,
                _ => true,
            })
            .collect();
        let scaled_gradient = free
            .iter()
            .map(|&k| g[k].abs() / a[k][k].sqrt())
            .fold(0.0, f64::max)
            / (2.0 * cost).sqrt();
        if free.is_empty() || scaled_gradient <= settings.gradient_tolerance {
            break Stop::Gradient;
        }
        loop {
            let m: Vec<Vec<f64>> = free
                .iter()
                .map(|&i| {
                    free.iter()
                        .map(|&j| a[i][j] + if i == j { lambda * a[i][i] } else { 0.0 })
                        .collect()
                })
                .collect();
            let rhs: Vec<f64> = free.iter().map(|&k| -g[k]).collect();
            let Some(step) = cholesky(&m).map(|l| cholesky_solve(&l, &rhs)) else {
                lambda *= nu;
                nu *= 2.0;
                if lambda > 1e16 {
                    break 'outer Stop::NoProgress;
                }
                continue;
            };
            let mut trial = x.clone();
            for (&k, dk) in free.iter().zip(&step) {
                trial[k] += dk;
            }
            problem.project(&mut trial);
            let dp: Vec<f64> = trial.iter().zip(&x).map(|(t, v)| t - v).collect();
            if dp.iter().zip(&x).all(|(d, v)| {
                d.abs() <= settings.step_tolerance * (v.abs() + settings.step_tolerance)
            }) {
                break 'outer Stop::Step;
            }
            let r_trial = problem.residuals(&trial);
            evaluations += 1;
            let cost_trial = half_norm2(&r_trial);
            // Predicted reduction of the linear model along the projected step.
            let mut predicted = 0.0;
            for i in 0..n {
                predicted -= g[i] * dp[i];
                for j in 0..n {
                    predicted -= 0.5 * dp[i] * a[i][j] * dp[j];
                }
            }
            if cost_trial < cost && predicted > 0.0 {
                let rho = (cost - cost_trial) / predicted;
                let reduction = (cost - cost_trial) / cost;
                x = trial;
                r = r_trial;
                cost = cost_trial;
                lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if reduction < settings.cost_tolerance {
                    break 'outer Stop::Cost;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if lambda > 1e16 {
                break 'outer Stop::NoProgress;
            }
        }
    };
    Solution {
        x,
        residuals: r,
        cost,
        iterations,
        evaluations,
        stop,
    }
}

/// `J^T J` and `J^T r` from the columns of `J`.
pub fn normal_equations(jac: &[Vec<f64>], r: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let n = jac.len();
    let mut a = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in i..n {
            let v: f64 = jac[i].iter().zip(&jac[j]).map(|(p, q)| p * q).sum();
            a[i][j] = v;
            a[j][i] = v;
        }
    }
    let g = jac
        .iter()
        .map(|col| col.iter().zip(r).map(|(p, q)| p * q).sum())
        .collect();
    (a, g)
}

/// The lower Cholesky factor of a symmetric positive definite matrix, or `None`.
pub fn cholesky(m: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = m.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `L L^T x = b`.
pub fn cholesky_solve(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (y[i] - (i + 1..n).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}

/// The inverse of a symmetric positive definite matrix, computed after scaling it to unit
/// diagonal (which keeps badly scaled parameters, degrees next to albedos, accurate).
/// `None` when the matrix is singular to working precision.
pub fn spd_inverse(m: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = m.len();
    let d: Vec<f64> = (0..n).map(|i| m[i][i].sqrt()).collect();
    if d.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return None;
    }
    let scaled: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| m[i][j] / (d[i] * d[j])).collect())
        .collect();
    let l = cholesky(&scaled)?;
    // Reject near-singular matrices: a pivot below sqrt(eps) means the scaled matrix
    // has a condition number beyond about 1e16.
    if l.iter().enumerate().any(|(i, row)| row[i] < 1e-8) {
        return None;
    }
    let mut inv = vec![vec![0.0; n]; n];
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let col = cholesky_solve(&l, &e);
        for i in 0..n {
            inv[i][j] = col[i] / (d[i] * d[j]);
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r(x) = (x0 - 3, 10 (x1 - x0^2)) within [lo, hi]^2.
    struct Rosenbrockish {
        lo: [f64; 2],
        hi: [f64; 2],
    }

    impl Problem for Rosenbrockish {
        fn residuals(&self, x: &[f64]) -> Vec<f64> {
            vec![x[0] - 3.0, 10.0 * (x[1] - x[0] * x[0])]
        }
        fn jacobian(&self, x: &[f64], _r: &[f64]) -> Vec<Vec<f64>> {
            vec![vec![1.0, -20.0 * x[0]], vec![0.0, 10.0]]
        }
        fn project(&self, x: &mut [f64]) {
            for k in 0..2 {
                x[k] = x[k].clamp(self.lo[k], self.hi[k]);
            }
        }
        fn bound_side(&self, k: usize, x: &[f64]) -> i32 {
            if x[k] <= self.lo[k] {
                -1
            } else if x[k] >= self.hi[k] {
                1
            } else {
                0
            }
        }
    }

    #[test]
    fn unconstrained_minimum_is_found() {
        let p = Rosenbrockish {
            lo: [-10.0; 2],
            hi: [10.0, 100.0],
        };
        let s = minimize(&p, &[-1.0, 1.0], &Settings::default());
        assert!(
            (s.x[0] - 3.0).abs() < 1e-8 && (s.x[1] - 9.0).abs() < 1e-7,
            "{s:?}"
        );
    }

    #[test]
    fn a_bound_holds_and_the_rest_is_optimal_given_it() {
        // x0 may not exceed 2: the optimum is x0 = 2, x1 = 4.
        let p = Rosenbrockish {
            lo: [-10.0; 2],
            hi: [2.0, 100.0],
        };
        let s = minimize(&p, &[-1.0, 1.0], &Settings::default());
        assert_eq!(s.x[0], 2.0, "{s:?}");
        assert!((s.x[1] - 4.0).abs() < 1e-7, "{s:?}");
        assert_eq!(p.bound_side(0, &s.x), 1);
    }

    #[test]
    fn inverse_of_a_known_matrix() {
        // [[4, 2], [2, 3]]^-1 = [[3, -2], [-2, 4]] / 8.
        let inv = spd_inverse(&[vec![4.0, 2.0], vec![2.0, 3.0]]).unwrap();
        let want = [[0.375, -0.25], [-0.25, 0.5]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((inv[i][j] - want[i][j]).abs() < 1e-14, "{inv:?}");
            }
        }
        assert!(spd_inverse(&[vec![1.0, 1.0], vec![1.0, 1.0]]).is_none());
    }
}
