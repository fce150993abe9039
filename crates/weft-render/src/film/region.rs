//! Rectangles of pixels: crops, tiles and the regions a film holds.

use std::fmt;
use std::str::FromStr;

/// A rectangle of pixels, half-open: x0 <= x < x1, y0 <= y < y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole image.
    pub fn full((w, h): (u32, u32)) -> Region {
        Region {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Number of pixels.
    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    /// Whether it is non-empty and lies inside an image of `resolution`.
    pub fn fits(&self, (w, h): (u32, u32)) -> bool {
        self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= w && self.y1 <= h
    }

    /// Whether the two regions share a pixel.
    pub fn overlaps(&self, other: &Region) -> bool {
        self.x0 < other.x1 && other.x0 < self.x1 && self.y0 < other.y1 && other.y0 < self.y1
    }

    /// Band `index` of `count` horizontal bands of the region (a tile, `--tile I/N`): all
    /// its columns, rows `[y0 + floor(I h / N), y0 + floor((I + 1) h / N))` for its height
    /// `h`. The bands of `I = 0..N` cover the region once, each at least one row high; none
    /// if `index >= count` or `count` exceeds the height.
    pub fn band(&self, index: u32, count: u32) -> Option<Region> {
        let h = self.height();
        if index >= count || count > h {
            return None;
        }
        let edge = |i: u32| self.y0 + (u64::from(i) * u64::from(h) / u64::from(count)) as u32;
        Some(Region {
            y0: edge(index),
            y1: edge(index + 1),
            ..*self
        })
    }

    /// The smallest region holding both.
    pub fn union(&self, other: &Region) -> Region {
        Region {
            x0: self.x0.min(other.x0),
            y0: self.y0.min(other.y0),
            x1: self.x1.max(other.x1),
            y1: self.y1.max(other.y1),
        }
    }

    /// Whether every pixel of `other` is in this region.
    pub fn contains(&self, other: &Region) -> bool {
        self.x0 <= other.x0 && self.y0 <= other.y0 && other.x1 <= self.x1 && other.y1 <= self.y1
    }
}

impl fmt::Display for Region {
    /// As [`Region::from_str`] reads it: `x0,y0,x1,y1`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

impl FromStr for Region {
    type Err = String;

    /// `x0,y0,x1,y1`: four whole numbers (spaces around them allowed) with `x0 < x1` and
    /// `y0 < y1`. Whether the region lies within the image is for the caller, which knows
    /// the image size ([`Region::fits`]).
    fn from_str(s: &str) -> Result<Region, String> {
        let form = "expected x0,y0,x1,y1: four whole numbers, the pixels x0 <= x < x1, y0 <= y < y1 (e.g. 0,0,256,128)";
        let values: Vec<u32> = s
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("'{s}': {form}"))?;
        let [x0, y0, x1, y1] = values[..] else {
            return Err(format!("'{s}': {form}"));
        };
        for (axis, lo, hi) in [("x", x0, x1), ("y", y0, y1)] {
            if lo >= hi {
                return Err(format!(
                    "'{s}': {axis}0 ({lo}) must be less than {axis}1 ({hi}): the crop covers {axis}0 <= {axis} < {axis}1"
                ));
            }
        }
        Ok(Region { x0, y0, x1, y1 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cover_the_region_once() {
        let r = Region {
            x0: 3,
            y0: 5,
            x1: 9,
            y1: 12,
        };
        // Height 7 in 3 bands: floor(7 i / 3) = 0, 2, 4, 7, offset by y0 = 5.
        let bands: Vec<(u32, u32)> = (0..3)
            .map(|i| r.band(i, 3).map(|b| (b.y0, b.y1)).unwrap())
            .collect();
        assert_eq!(bands, [(5, 7), (7, 9), (9, 12)]);
        assert!((0..3).all(|i| r.band(i, 3).is_some_and(|b| b.x0 == 3 && b.x1 == 9)));
        assert_eq!(r.band(0, 1), Some(r));
        assert_eq!(r.band(3, 3), None);
        assert_eq!(r.band(0, 8), None);
        assert_eq!(r.band(0, 0), None);
        let tall = Region::full((1, u32::MAX));
        assert_eq!(tall.band(6, 7).unwrap().y1, u32::MAX);
    }

    #[test]
    fn regions_parse_as_the_command_line_writes_them() {
        let r = Region {
            x0: 10,
            y0: 20,
            x1: 30,
            y1: 40,
        };
        assert_eq!("10,20,30,40".parse::<Region>().unwrap(), r);
        assert_eq!(
            " 0 , 0,1 ,1 ".parse::<Region>().unwrap().to_string(),
            "0,0,1,1"
        );
        assert_eq!(r.to_string().parse::<Region>().unwrap(), r);
        let form = "expected x0,y0,x1,y1: four whole numbers, the pixels x0 <= x < x1, y0 <= y < y1 (e.g. 0,0,256,128)";
        for bad in ["", "1,2,3", "1,2,3,4,5", "a,0,1,1", "-1,0,1,1"] {
            assert_eq!(
                bad.parse::<Region>().unwrap_err(),
                format!("'{bad}': {form}")
            );
        }
        assert_eq!(
            "5,0,5,1".parse::<Region>().unwrap_err(),
            "'5,0,5,1': x0 (5) must be less than x1 (5): the crop covers x0 <= x < x1"
        );
        assert_eq!(
            "0,7,1,3".parse::<Region>().unwrap_err(),
            "'0,7,1,3': y0 (7) must be less than y1 (3): the crop covers y0 <= y < y1"
        );
    }
}
