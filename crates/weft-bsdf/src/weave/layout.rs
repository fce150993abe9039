//! The layout of one face's threads and gaps on the surface (weave spec section 3):
//! band widths solved from the coverages, regions, and the visible stretches of every
//! thread with per-cell lookup tables, so that locating a point is O(1).

use super::pattern::WeaveMatrix;

/// The band widths `(lambda_1, lambda_2)` that give coverages `a_1`, `a_2` on a pattern of
/// warp-over share `c` (weave spec section 3.1), in f64, clamped and snapped.
pub fn solve_widths(a1: f64, a2: f64, c: f64) -> (f64, f64) {
    let (l1, l2) = if a2 <= 0.0 {
        (a1, 0.0)
    } else if c >= 1.0 {
        if a1 >= 1.0 {
            (1.0, 0.0)
        } else {
            (a1, a2 / (1.0 - a1))
        }
    } else {
        let a = 1.0 - c;
        let b = 1.0 - c * a1 + a * a2;
        let l2 = 2.0 * a2 / (b + (b * b - 4.0 * a * a2).max(0.0).sqrt());
        (a1 / (1.0 - a * l2), l2)
    };
    (snap(l1), snap(l2))
}

fn snap(x: f64) -> f64 {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    if x > 1.0 - 1e-6 {
        1.0
    } else if x < 1e-6 {
        0.0
    } else {
        x
    }
}

/// The kind of a visible stretch (weave spec section 3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StretchKind {
    /// A float over one or more crossing threads, with the uncovered halves at its ends.
    Over,
    /// The short visible piece between two covering threads.
    Under,
    /// A thread never covered: one stretch, the whole period, no ends.
    Closed,
}

/// One visible stretch of a thread: its interval along the thread, in cell units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// Start, in [0, period): X for a warp stretch, Y for a weft stretch.
    pub start: f64,
    /// Length, > 0.
    pub length: f64,
    /// Over, under or closed.
    pub kind: StretchKind,
    /// The thread: warp row i, or weft column j.
    pub thread: u32,
}

/// The region a point of the surface lies in (weave spec section 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// On a thread of set 0 (warp) or 1 (weft), in the stretch of that index.
    Thread {
        /// 0 = warp, 1 = weft.
        set: usize,
        /// Index into [`Layout::stretches`] of that set.
        stretch: u32,
    },
    /// In a gap between the threads.
    Gap,
}

/// The layout of one face: widths, stretches and the per-cell lookups.
#[derive(Debug, Clone)]
pub struct Layout {
    /// N_1 (rows, warp threads) and N_2 (columns, weft threads).
    pub n: [usize; 2],
    /// The band widths lambda_1 (warp), lambda_2 (weft), in [0, 1].
    pub lambda: [f64; 2],
    /// The warp-over share c of this face's matrix.
    pub c: f64,
    /// The face's matrix.
    pub matrix: WeaveMatrix,
    /// The stretches of each set.
    pub stretches: [Vec<Stretch>; 2],
    /// Per cell (row-major, i * N_2 + j) and set: the stretch of the lower half (x < 1/2
    /// for the warp, y < 1/2 for the weft) and of the upper half; `u32::MAX` = none.
    cells: Vec<[[u32; 2]; 2]>,
}

const NONE: u32 = u32::MAX;

impl Layout {
    /// The layout of `matrix` with band widths `lambda`.
    pub fn new(matrix: WeaveMatrix, lambda: [f64; 2]) -> Layout {
        let (n1, n2) = (matrix.rows(), matrix.cols());
        let mut cells = vec![[[NONE; 2]; 2]; n1 * n2];
        let mut stretches = [Vec::new(), Vec::new()];
        // Warp: row i along X, period N_2, hidden where W = 0.
        for i in 0..n1 {
            let hidden: Vec<usize> = (0..n2).filter(|&j| !matrix.get(i, j)).collect();
            let set = lay_thread(&hidden, n2, lambda[1], i as u32, &mut stretches[0]);
            for (j, halves) in set.into_iter().enumerate() {
                cells[i * n2 + j][0] = halves;
            }
        }
        // Weft: column j along Y, period N_1, hidden where W = 1.
        for j in 0..n2 {
            let hidden: Vec<usize> = (0..n1).filter(|&i| matrix.get(i, j)).collect();
            let set = lay_thread(&hidden, n1, lambda[0], j as u32, &mut stretches[1]);
            for (i, halves) in set.into_iter().enumerate() {
                cells[i * n2 + j][1] = halves;
            }
        }
        Layout {
            n: [n1, n2],
            lambda,
            c: matrix.warp_share(),
            matrix,
            stretches,
            cells,
        }
    }

    /// The region of the point at cell `(i, j)`, position `(x, y)` in [0, 1)^2 of the cell.
    #[inline]
    pub fn region(&self, i: usize, j: usize, x: f64, y: f64) -> Region {
        let [l1, l2] = self.lambda;
        let in_warp = l1 > 0.0 && 2.0 * (y - 0.5).abs() <= l1;
        let in_weft = l2 > 0.0 && 2.0 * (x - 0.5).abs() <= l2;
        let set = match (in_warp, in_weft) {
            (true, true) => {
                if self.matrix.get(i, j) {
                    0
                } else {
                    1
                }
            }
            (true, false) => 0,
            (false, true) => 1,
            (false, false) => return Region::Gap,
        };
        let along = if set == 0 { x } else { y };
        let half = usize::from(along >= 0.5);
        let stretch = self.cells[i * self.n[1] + j][set][half];
        if stretch == NONE {
            // Only reachable at the exact edge of a hidden interval of zero visible
            // length; the point belongs to the covering thread.
            return Region::Thread {
                set: 1 - set,
                stretch: self.cells[i * self.n[1] + j][1 - set][half],
            };
        }
        Region::Thread { set, stretch }
    }

    /// The total visible length of each thread of set `j` in one repeat (for colours).
    pub fn thread_lengths(&self, set: usize) -> Vec<f64> {
        let mut lengths = vec![0.0; self.n[set]];
        for s in &self.stretches[set] {
            lengths[s.thread as usize] += s.length;
        }
        lengths
    }
}

/// Lays out one thread whose hidden intervals are centred at the cells `hidden` (sorted)
/// of a period of `period` cells, the covering threads' width being `width`. Pushes its
/// stretches and returns per cell the stretch indices of the lower and upper half.
fn lay_thread(
    hidden: &[usize],
    period: usize,
    width: f64,
    thread: u32,
    out: &mut Vec<Stretch>,
) -> Vec<[u32; 2]> {
    let mut cells = vec![[NONE; 2]; period];
    if hidden.is_empty() {
        let index = out.len() as u32;
        out.push(Stretch {
            start: 0.0,
            length: period as f64,
            kind: StretchKind::Closed,
            thread,
        });
        cells.fill([index; 2]);
        return cells;
    }
    let p = period as f64;
    let h = hidden.len();
    for k in 0..h {
        let from = hidden[k];
        let to_raw = if k + 1 < h {
            hidden[k + 1]
        } else {
            hidden[0] + period
        };
        let gap = to_raw - from;
        let length = gap as f64 - width;
        if length <= 0.0 {
            continue;
        }
        let start = (from as f64 + 0.5 * (1.0 + width)) % p;
        let index = out.len() as u32;
        out.push(Stretch {
            start,
            length,
            kind: if gap >= 2 {
                StretchKind::Over
            } else {
                StretchKind::Under
            },
            thread,
        });
        // The upper half of the hidden cell `from`, the whole of every cell between, the
        // lower half of the hidden cell `to`.
        cells[from][1] = index;
        for c in from + 1..to_raw {
            cells[c % period] = [index; 2];
        }
        cells[to_raw % period][0] = index;
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weave::pattern::{SatinFace, TwillDirection};

    #[test]
    fn widths_reproduce_the_examples() {
        let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
        let satin = WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap();
        let cases = [
            ((0.33, 0.33, 0.5), (0.416905, 0.416905)),
            ((0.33, 0.33, twill.warp_share()), (0.387465, 0.444930)),
            ((0.9, 0.1, satin.warp_share()), (1.0, 0.5)),
            ((0.75, 0.25, 0.5), (1.0, 0.5)),
            ((0.86, 0.14, 0.5), (1.0, 0.28)),
            ((0.5, 0.5, 0.5), (1.0, 1.0)),
        ];
        for ((a1, a2, c), (w1, w2)) in cases {
            let (l1, l2) = solve_widths(a1, a2, c);
            assert!(
                (l1 - w1).abs() < 1e-6 && (l2 - w2).abs() < 1e-6,
                "{a1} {a2} {c}: {l1} {l2}"
            );
        }
        // The back of satin charmeuse on the complement: a = 0.67, 0.33.
        let (l1, l2) = solve_widths(0.67, 0.33, 1.0 - satin.warp_share());
        assert!(
            (l1 - 1.0).abs() < 1e-6 && (l2 - 0.4125).abs() < 1e-6,
            "{l1} {l2}"
        );
    }

    /// Check 4: both equations of 3.1 hold over a grid.
    #[test]
    fn widths_solve_both_equations() {
        for c in [0.0, 0.2, 1.0 / 3.0, 0.5, 2.0 / 3.0, 0.8, 1.0] {
            for p in 0..=20 {
                for q in 0..=(20 - p) {
                    let (a1, a2) = (p as f64 * 0.05, q as f64 * 0.05);
                    let (l1, l2) = solve_widths(a1, a2, c);
                    assert!((0.0..=1.0).contains(&l1) && (0.0..=1.0).contains(&l2));
                    let e1 = l1 * (1.0 - (1.0 - c) * l2) - a1;
                    let e2 = l2 * (1.0 - c * l1) - a2;
                    // Snapping to 0 or 1 within 1e-6 may move the equations by that much.
                    let snapped = [l1, l2].iter().any(|&l| l == 0.0 || l == 1.0);
                    let tol = if snapped { 2e-6 } else { 1e-12 };
                    assert!(
                        e1.abs() <= tol && e2.abs() <= tol,
                        "c {c} a {a1} {a2}: l {l1} {l2}, residuals {e1} {e2}"
                    );
                }
            }
        }
    }

    #[test]
    fn twill_stretch_lengths() {
        let twill = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
        let (l1, l2) = solve_widths(0.33, 0.33, twill.warp_share());
        let layout = Layout::new(twill, [l1, l2]);
        for i in 0..3 {
            let row: Vec<_> = layout.stretches[0]
                .iter()
                .filter(|s| s.thread == i)
                .collect();
            assert_eq!(row.len(), 1);
            assert!((row[0].length - 2.555070).abs() < 1e-6, "{row:?}");
            assert_eq!(row[0].kind, StretchKind::Over);
            let col: Vec<_> = layout.stretches[1]
                .iter()
                .filter(|s| s.thread == i)
                .collect();
            let mut lengths: Vec<f64> = col.iter().map(|s| s.length).collect();
            lengths.sort_by(f64::total_cmp);
            assert!((lengths[0] - 0.612535).abs() < 1e-6, "{lengths:?}");
            assert!((lengths[1] - 1.612535).abs() < 1e-6, "{lengths:?}");
        }
    }
}
