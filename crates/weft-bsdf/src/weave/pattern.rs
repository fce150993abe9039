//! Weave patterns (weave spec section 2): the binary warp-over matrix W of one repeat,
//! and the built-in patterns that generate it (section 2.1).

use crate::error::FabricError;

/// The largest repeat along either axis (weave spec section 2.1).
pub const MAX_REPEAT: usize = 2048;

/// One weave repeat: `rows` = N_1 warp threads by `cols` = N_2 weft threads;
/// `get(i, j)` is true where warp thread `i` is over weft thread `j` (weave spec 1.2).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WeaveMatrix {
    rows: usize,
    cols: usize,
    /// Row-major, `rows * cols` entries, 1 = warp over.
    bits: Vec<bool>,
}

/// The twill direction of weave spec section 2.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TwillDirection {
    /// Warp floats along rising lines ("/") in the uv picture.
    #[default]
    Z,
    /// The z twill with the warp order reversed ("\").
    S,
}

/// Which thread set a satin shows on the front (weave spec section 2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SatinFace {
    /// Warp-faced: the warp interlaces once per repeat.
    #[default]
    Warp,
    /// Weft-faced: the complement.
    Weft,
}

impl WeaveMatrix {
    /// A matrix from its rows, row 0 first; `field` names the source in errors.
    ///
    /// Every row must have the same length; 1 <= N_1, N_2 <= [`MAX_REPEAT`].
    pub fn from_rows(rows: &[Vec<bool>], field: &str) -> Result<WeaveMatrix, FabricError> {
        let n1 = rows.len();
        let n2 = rows.first().map_or(0, Vec::len);
        if n1 == 0 || n2 == 0 {
            return Err(FabricError::invalid(
                field,
                "expected at least one row of at least one thread",
            ));
        }
        if n1 > MAX_REPEAT || n2 > MAX_REPEAT {
            return Err(FabricError::invalid(
                field,
                format!("a repeat is at most {MAX_REPEAT} x {MAX_REPEAT} threads, got {n1} x {n2}"),
            ));
        }
        if let Some(i) = rows.iter().position(|r| r.len() != n2) {
            return Err(FabricError::invalid(
                format!("{field}[{i}]"),
                format!(
                    "every row must have the length of row 0 ({n2}), row {i} has {}",
                    rows[i].len()
                ),
            ));
        }
        Ok(WeaveMatrix {
            rows: n1,
            cols: n2,
            bits: rows.iter().flatten().copied().collect(),
        })
    }

    /// A matrix from strings of `0` and `1`, row 0 first (the `matrix` pattern).
    pub fn from_strings<S: AsRef<str>>(
        rows: &[S],
        field: &str,
    ) -> Result<WeaveMatrix, FabricError> {
        let mut parsed = Vec::with_capacity(rows.len());
        for (i, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            let bits: Option<Vec<bool>> = row
                .chars()
                .map(|c| match c {
                    '0' => Some(false),
                    '1' => Some(true),
                    _ => None,
                })
                .collect();
            match bits {
                Some(bits) => parsed.push(bits),
                None => {
                    return Err(FabricError::invalid(
                        format!("{field}[{i}]"),
                        format!("expected a string of 0 and 1, got \"{row}\""),
                    ));
                }
            }
        }
        WeaveMatrix::from_rows(&parsed, field)
    }

    fn build(n1: usize, n2: usize, f: impl Fn(usize, usize) -> bool) -> WeaveMatrix {
        let mut bits = Vec::with_capacity(n1 * n2);
        for i in 0..n1 {
            for j in 0..n2 {
                bits.push(f(i, j));
            }
        }
        WeaveMatrix {
            rows: n1,
            cols: n2,
            bits,
        }
    }

    /// Plain weave: `10 / 01`.
    pub fn plain() -> WeaveMatrix {
        WeaveMatrix::build(2, 2, |i, j| (i + j) % 2 == 0)
    }

    /// A twill with the warp over `over` wefts and under `under` (weave spec 2.1).
    pub fn twill(
        over: u32,
        under: u32,
        direction: TwillDirection,
    ) -> Result<WeaveMatrix, FabricError> {
        for (name, value) in [("over", over), ("under", under)] {
            if value < 1 {
                return Err(FabricError::invalid(
                    format!("weave.{name}"),
                    format!("expected an integer >= 1, got {value}"),
                ));
            }
        }
        if over + under > 64 {
            return Err(FabricError::invalid(
                "weave.under",
                format!("over + under must be at most 64, got {}", over + under),
            ));
        }
        let n = (over + under) as usize;
        let m = over as usize;
        let z = move |i: usize, j: usize| (i + n - j) % n < m;
        Ok(match direction {
            TwillDirection::Z => WeaveMatrix::build(n, n, z),
            TwillDirection::S => WeaveMatrix::build(n, n, |i, j| z(n - 1 - i, j)),
        })
    }

    /// The default satin move of weave spec 2.1: the smallest k in [2, n - 2] coprime
    /// to n, or `None` (n = 3, 4, 6).
    pub fn default_satin_move(harness: u32) -> Option<u32> {
        (2..harness.saturating_sub(1)).find(|&k| gcd(harness, k) == 1)
    }

    /// A satin on `harness` shafts with move `step` (`None`: the default move).
    pub fn satin(
        harness: u32,
        step: Option<u32>,
        face: SatinFace,
    ) -> Result<WeaveMatrix, FabricError> {
        if !(3..=64).contains(&harness) {
            return Err(FabricError::invalid(
                "weave.harness",
                format!("expected an integer from 3 to 64, got {harness}"),
            ));
        }
        let k = match step {
            Some(k) => {
                if !(1..harness).contains(&k) || gcd(harness, k) != 1 {
                    return Err(FabricError::invalid(
                        "weave.move",
                        format!(
                            "expected an integer from 1 to {} coprime to harness = {harness}, got {k}",
                            harness - 1
                        ),
                    ));
                }
                k
            }
            None => WeaveMatrix::default_satin_move(harness).ok_or_else(|| {
                FabricError::invalid(
                    "weave.move",
                    format!(
                        "no regular satin on {harness} harnesses; give `move` (1 or {} make a twill)",
                        harness - 1
                    ),
                )
            })?,
        };
        let (n, k) = (harness as usize, k as usize);
        let warp = face == SatinFace::Warp;
        Ok(WeaveMatrix::build(n, n, |i, j| (j == (k * i) % n) != warp))
    }

    /// A basket weave of `size` threads: `size = 2` is `1100 / 1100 / 0011 / 0011`.
    pub fn basket(size: u32) -> Result<WeaveMatrix, FabricError> {
        if !(1..=32).contains(&size) {
            return Err(FabricError::invalid(
                "weave.size",
                format!("expected an integer from 1 to 32, got {size}"),
            ));
        }
        let m = size as usize;
        Ok(WeaveMatrix::build(2 * m, 2 * m, |i, j| {
            (i / m + j / m) % 2 == 0
        }))
    }

    /// N_1: the number of warp threads (rows).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// N_2: the number of weft threads (columns).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// W[i][j]: warp thread `i` over weft thread `j`. Indices must be in range.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> bool {
        self.bits[i * self.cols + j]
    }

    /// The complement 1 - W: the pattern seen from the back face (weave spec 1.4).
    pub fn complement(&self) -> WeaveMatrix {
        WeaveMatrix {
            rows: self.rows,
            cols: self.cols,
            bits: self.bits.iter().map(|b| !b).collect(),
        }
    }

    /// The warp-over share c (weave spec 1.2).
    pub fn warp_share(&self) -> f64 {
        self.bits.iter().filter(|&&b| b).count() as f64 / self.bits.len() as f64
    }

    /// The rows as strings of 0 and 1, row 0 first.
    pub fn row_strings(&self) -> Vec<String> {
        (0..self.rows)
            .map(|i| {
                (0..self.cols)
                    .map(|j| if self.get(i, j) { '1' } else { '0' })
                    .collect()
            })
            .collect()
    }

    /// The matrix printed as in the weave spec: rows joined by " / ".
    pub fn to_spec_string(&self) -> String {
        self.row_strings().join(" / ")
    }
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(m: &WeaveMatrix) -> String {
        m.to_spec_string()
    }

    /// Check 1: the matrices written out in weave spec section 2.1.
    #[test]
    fn built_ins_equal_the_written_matrices() {
        use TwillDirection::{S, Z};
        let cases = [
            (WeaveMatrix::plain(), "10 / 01"),
            (WeaveMatrix::twill(2, 1, Z).unwrap(), "101 / 110 / 011"),
            (WeaveMatrix::twill(2, 1, S).unwrap(), "011 / 110 / 101"),
            (
                WeaveMatrix::twill(2, 2, Z).unwrap(),
                "1001 / 1100 / 0110 / 0011",
            ),
            (
                WeaveMatrix::twill(2, 2, S).unwrap(),
                "0011 / 0110 / 1100 / 1001",
            ),
            (
                WeaveMatrix::twill(3, 1, Z).unwrap(),
                "1011 / 1101 / 1110 / 0111",
            ),
            (
                WeaveMatrix::twill(1, 3, Z).unwrap(),
                "1000 / 0100 / 0010 / 0001",
            ),
            (
                WeaveMatrix::satin(5, Some(2), SatinFace::Warp).unwrap(),
                "01111 / 11011 / 11110 / 10111 / 11101",
            ),
            (
                WeaveMatrix::satin(5, Some(2), SatinFace::Weft).unwrap(),
                "10000 / 00100 / 00001 / 01000 / 00010",
            ),
            (
                WeaveMatrix::satin(8, Some(3), SatinFace::Warp).unwrap(),
                "01111111 / 11101111 / 11111101 / 10111111 / 11110111 / 11111110 / 11011111 / 11111011",
            ),
            (WeaveMatrix::basket(2).unwrap(), "1100 / 1100 / 0011 / 0011"),
        ];
        for (m, want) in &cases {
            assert_eq!(&s(m), want);
        }
        assert_eq!(WeaveMatrix::basket(1).unwrap(), WeaveMatrix::plain());
    }

    #[test]
    fn default_satin_moves_and_errors_name_the_key() {
        for (n, k) in [(5, 2), (7, 2), (8, 3), (9, 2), (10, 3), (12, 5)] {
            assert_eq!(WeaveMatrix::default_satin_move(n), Some(k), "satin {n}");
            assert_eq!(
                WeaveMatrix::satin(n, None, SatinFace::Warp).unwrap(),
                WeaveMatrix::satin(n, Some(k), SatinFace::Warp).unwrap()
            );
        }
        for n in [4, 6] {
            let e = WeaveMatrix::satin(n, None, SatinFace::Warp).unwrap_err();
            assert_eq!(e.field(), Some("weave.move"), "{e}");
            assert!(e.to_string().contains("no regular satin"), "{e}");
        }
        let e = WeaveMatrix::satin(5, Some(5), SatinFace::Warp).unwrap_err();
        assert_eq!(e.field(), Some("weave.move"), "{e}");
        let e = WeaveMatrix::twill(0, 1, TwillDirection::Z).unwrap_err();
        assert_eq!(e.field(), Some("weave.over"), "{e}");
        let e = WeaveMatrix::from_strings(&["10", "0"], "weave.matrix").unwrap_err();
        assert_eq!(e.field(), Some("weave.matrix[1]"), "{e}");
        let e = WeaveMatrix::from_strings(&["1x"], "weave.matrix").unwrap_err();
        assert_eq!(e.field(), Some("weave.matrix[0]"), "{e}");
    }

    #[test]
    fn complement_and_share() {
        let t = WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap();
        assert_eq!(s(&t.complement()), "010 / 001 / 100");
        assert!((t.warp_share() - 2.0 / 3.0).abs() < 1e-15);
    }
}
