//! What a part is a part of: the render it comes from (weft version, scene hash, batches
//! of samples) and the region that render covers, as one line of text in the EXR
//! attribute [`PART_ATTRIBUTE`].
//!
//! The text is `version=..;sceneHash=..;batches=seed:offset,..;whole=x0,y0,x1,y1` and,
//! for a tile, `;tile=I/N`. `whole` is the region of the render the part belongs to (the
//! whole image for a tile or a full render, the crop for a crop), so that a merge knows
//! which pixels its parts must cover even when a tile at an edge is missing. Parts of an
//! older weft have neither field; readers skip fields they do not know, so older weft
//! reads newer parts.

use super::Region;

/// The name of the EXR attribute that holds a part's description.
pub const PART_ATTRIBUTE: &str = "weft.part";

/// A batch of samples: the scene seed and the seed offset it was rendered with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Batch {
    /// The scene seed.
    pub seed: u64,
    /// The seed offset.
    pub seed_offset: u64,
}

/// What a part is a part of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    /// The weft version that rendered it.
    pub version: String,
    /// The hash of the scene and the settings that change pixels, as hex.
    pub scene_hash: String,
    /// The batches of samples in it, without repeats.
    pub batches: Vec<Batch>,
    /// The region of the render it belongs to, which holds the part's own region: the
    /// whole image for a tile or a full render, the crop for a crop, the merged region for
    /// a merge. None for a part written by a weft that did not record it.
    pub whole: Option<Region>,
    /// For a tile, `(I, N)`: the part is band `I` of the `N` bands of `whole`
    /// ([`Region::band`]).
    pub tile: Option<(u32, u32)>,
}

impl PartInfo {
    /// The attribute's text. The same info always gives the same text.
    pub(super) fn to_text(&self) -> String {
        let batches: Vec<String> = self
            .batches
            .iter()
            .map(|b| format!("{}:{}", b.seed, b.seed_offset))
            .collect();
        let mut text = format!(
            "version={};sceneHash={};batches={}",
            self.version,
            self.scene_hash,
            batches.join(",")
        );
        if let Some(whole) = self.whole {
            text += &format!(";whole={whole}");
        }
        if let Some((i, n)) = self.tile {
            text += &format!(";tile={i}/{n}");
        }
        text
    }

    /// The info in the attribute's text. Unknown fields are skipped (a later weft may add
    /// some); whether `whole` and `tile` fit the part is for the caller, which knows its
    /// region.
    pub(super) fn from_text(text: &str) -> Result<PartInfo, String> {
        let (mut version, mut hash, mut batches) = (None, None, None);
        let (mut whole, mut tile) = (None, None);
        for field in text.split(';') {
            let (key, value) = field
                .split_once('=')
                .ok_or_else(|| format!("'{}' is not key=value", excerpt(field)))?;
            match key {
                "version" => version = Some(value.to_owned()),
                "sceneHash" => hash = Some(value.to_owned()),
                "batches" => {
                    let mut list = Vec::new();
                    for b in value.split(',') {
                        let parsed = b.split_once(':').and_then(|(s, o)| {
                            Some(Batch {
                                seed: s.parse().ok()?,
                                seed_offset: o.parse().ok()?,
                            })
                        });
                        list.push(parsed.ok_or_else(|| format!("bad batch '{}'", excerpt(b)))?);
                    }
                    batches = Some(list);
                }
                "whole" => {
                    let region = value
                        .parse::<Region>()
                        .map_err(|_| format!("whole '{}' is not x0,y0,x1,y1", excerpt(value)))?;
                    whole = Some(region);
                }
                "tile" => {
                    let parsed = value
                        .split_once('/')
                        .and_then(|(i, n)| Some((i.parse::<u32>().ok()?, n.parse::<u32>().ok()?)))
                        .filter(|&(i, n)| i < n);
                    tile = Some(parsed.ok_or_else(|| {
                        format!("tile '{}' is not I/N with I < N", excerpt(value))
                    })?);
                }
                _ => {}
            }
        }
        if tile.is_some() && whole.is_none() {
            return Err("it names a tile but not the whole it is a tile of".into());
        }
        Ok(PartInfo {
            version: version.ok_or("no version")?,
            scene_hash: hash.ok_or("no sceneHash")?,
            batches: batches.ok_or("no batches")?,
            whole,
            tile,
        })
    }
}

/// At most 80 characters of `s`, for messages about a forged attribute.
fn excerpt(s: &str) -> String {
    match s.char_indices().nth(80) {
        Some((end, _)) => format!("{}...", &s[..end]),
        None => s.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> PartInfo {
        PartInfo {
            version: "0.1.0".into(),
            scene_hash: "abc123".into(),
            batches: vec![
                Batch {
                    seed: 5,
                    seed_offset: 0,
                },
                Batch {
                    seed: u64::MAX,
                    seed_offset: 7,
                },
            ],
            whole: None,
            tile: None,
        }
    }

    #[test]
    fn the_text_reads_back() {
        let old = info();
        assert_eq!(
            old.to_text(),
            "version=0.1.0;sceneHash=abc123;batches=5:0,18446744073709551615:7"
        );
        assert_eq!(PartInfo::from_text(&old.to_text()).unwrap(), old);
        let tile = PartInfo {
            whole: Some(Region::full((40, 32))),
            tile: Some((2, 3)),
            ..info()
        };
        assert_eq!(
            tile.to_text(),
            "version=0.1.0;sceneHash=abc123;batches=5:0,18446744073709551615:7;whole=0,0,40,32;tile=2/3"
        );
        assert_eq!(PartInfo::from_text(&tile.to_text()).unwrap(), tile);
        // A field of a later weft is skipped.
        let later = format!("{};future=1", tile.to_text());
        assert_eq!(PartInfo::from_text(&later).unwrap(), tile);
    }

    #[test]
    fn forged_fields_are_refused_by_name() {
        let base = "version=1;sceneHash=ab;batches=1:0";
        for (extra, expected) in [
            (";whole=0,0,4", "whole '0,0,4' is not x0,y0,x1,y1"),
            (";whole=4,0,4,4", "whole '4,0,4,4' is not x0,y0,x1,y1"),
            (
                ";whole=0,0,4,4;tile=3/3",
                "tile '3/3' is not I/N with I < N",
            ),
            (";whole=0,0,4,4;tile=1", "tile '1' is not I/N with I < N"),
            (";tile=0/2", "it names a tile but not the whole"),
        ] {
            let e = PartInfo::from_text(&format!("{base}{extra}")).unwrap_err();
            assert!(e.contains(expected), "{extra}: {e}");
        }
        let long = format!("{base};whole={}", "9".repeat(10_000));
        let e = PartInfo::from_text(&long).unwrap_err();
        assert!(e.len() < 200, "{e}");
    }
}
