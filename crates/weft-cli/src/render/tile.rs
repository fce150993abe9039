//! `--tile I/N`: one of N horizontal bands of the image. [`parse_tile`] is a clap
//! `value_parser`: an error is a message that clap prints after its "invalid value" line,
//! so it names the input and says what is accepted.

use std::fmt;

use weft_render::Region;

/// Tile `index` of `count` horizontal bands of the image (`--tile I/N`), 0-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileSpec {
    /// Which band, `0 <= index < count`.
    pub index: u32,
    /// How many bands the image is cut into, at least 1.
    pub count: u32,
}

impl fmt::Display for TileSpec {
    /// As `--tile` takes it: `I/N`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Parse `--tile I/N`: tile `I` of `N`, whole numbers (spaces around them allowed) with
/// `N >= 1` and `I < N` (indices are 0-based).
pub fn parse_tile(s: &str) -> Result<TileSpec, String> {
    let form = "expected I/N, tile I of N counted from 0 (e.g. 0/4 to 3/4)";
    let (index, count) = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<u32>().ok()?, n.trim().parse::<u32>().ok()?)))
        .ok_or_else(|| format!("'{s}': {form}"))?;
    if count == 0 {
        return Err(format!("'{s}': the tile count N must be at least 1"));
    }
    if index >= count {
        return Err(format!(
            "'{s}': the tile index must be less than {count}: indices are 0-based, from 0 to {}",
            count - 1
        ));
    }
    Ok(TileSpec { index, count })
}

impl TileSpec {
    /// This tile of an image of `resolution` ([`Region::band`] of the whole image): all
    /// columns, the rows `[floor(I h / N), floor((I + 1) h / N))` for the height `h`. The
    /// bands of `I = 0..N` cover the image once, each at least one row (their heights
    /// differ by at most one), so `N` must not exceed `h`.
    pub fn band(&self, resolution: (u32, u32)) -> Result<Region, String> {
        if self.count == 0 || self.index >= self.count {
            return Err(format!(
                "tile {self} does not exist: indices are 0-based and below the tile count"
            ));
        }
        Region::full(resolution)
            .band(self.index, self.count)
            .ok_or_else(|| {
                let height = resolution.1;
                format!(
                    "cannot cut an image {height} rows high into {} tiles: each tile needs a row, so use at most {height}",
                    self.count
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    impl TileSpec {
        /// The rows `[y0, y1)` of this tile in an image `height` rows high.
        fn rows(&self, height: u32) -> Result<(u32, u32), String> {
            let band = self.band((1, height))?;
            Ok((band.y0, band.y1))
        }
    }

    #[test]
    fn tiles_are_counted_from_zero() {
        assert_eq!(parse_tile("0/4").unwrap(), TileSpec { index: 0, count: 4 });
        assert_eq!(
            parse_tile(" 3 / 4 ").unwrap(),
            TileSpec { index: 3, count: 4 }
        );
        assert_eq!(parse_tile("0/1").unwrap().to_string(), "0/1");
        assert_eq!(
            parse_tile("4/4").unwrap_err(),
            "'4/4': the tile index must be less than 4: indices are 0-based, from 0 to 3"
        );
        assert_eq!(
            parse_tile("0/0").unwrap_err(),
            "'0/0': the tile count N must be at least 1"
        );
        for s in ["", "1", "1/", "/4", "1/2/3", "-1/4", "a/4", "1.5/4", "1-4"] {
            assert_eq!(
                parse_tile(s).unwrap_err(),
                format!("'{s}': expected I/N, tile I of N counted from 0 (e.g. 0/4 to 3/4)")
            );
        }
    }

    #[test]
    fn tile_bands_cover_every_row_once() {
        for (height, count) in [
            (1, 1),
            (10, 1),
            (10, 3),
            (10, 10),
            (7, 4),
            (576, 7),
            (1000, 999),
            (4321, 64),
        ] {
            let mut hits = vec![0u32; height as usize];
            for index in 0..count {
                let (y0, y1) = TileSpec { index, count }.rows(height).unwrap();
                // floor(I h / N), independently in floating point (exact at these sizes).
                assert_eq!(
                    y0,
                    (index as f64 * height as f64 / count as f64).floor() as u32
                );
                assert!(y1 > y0, "{index}/{count} of {height}: empty band");
                for y in y0..y1 {
                    hits[y as usize] += 1;
                }
            }
            assert!(
                hits.iter().all(|&h| h == 1),
                "{height} rows, {count} tiles: {hits:?}"
            );
        }
        // I h overflows u32 for tall images: the bands still tile exactly.
        let (height, count) = (u32::MAX, 7);
        let mut next = 0;
        for index in 0..count {
            let (y0, y1) = TileSpec { index, count }.rows(height).unwrap();
            assert_eq!(y0, next);
            assert!(y1 - y0 == height / count || y1 - y0 == height / count + 1);
            next = y1;
        }
        assert_eq!(next, height);
    }

    #[test]
    fn more_tiles_than_rows_is_an_error() {
        assert_eq!(
            TileSpec { index: 0, count: 5 }.rows(4).unwrap_err(),
            "cannot cut an image 4 rows high into 5 tiles: each tile needs a row, so use at most 4"
        );
        assert_eq!(TileSpec { index: 3, count: 4 }.rows(4), Ok((3, 4)));
        assert!(
            TileSpec { index: 4, count: 4 }
                .rows(100)
                .unwrap_err()
                .contains("0-based")
        );
        assert!(TileSpec { index: 0, count: 0 }.rows(100).is_err());
    }
}
