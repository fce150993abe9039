//! Mitsuba 3's `aov` and `moment` integrators: the extra image channels they add to the
//! nested integrator's image, named and ordered as Mitsuba 3.9.1 names them.
//!
//! - `aov` with `aovs="a:depth,b:uv"` and a nested integrator named `image`: `image.R`,
//!   `image.G`, `image.B`, `image.A` (the nested integrator's radiance and coverage), the
//!   nested integrator's own channels prefixed `image.`, then `a.T`, `b.U`, `b.V`.
//! - `moment` with a nested integrator named `image`: the nested channels prefixed
//!   `image.`, then `image.X`, `image.Y`, `image.Z` (the radiance as XYZ), then every one
//!   of those again prefixed `m2_`, each sample adding its square.
//!
//! Each channel is the filter-weighted mean of the samples' values, as Mitsuba's film
//! develops its AOVs, so `m2_image.Y - image.Y²` is the variance of the samples.

use std::collections::HashSet;

use weft_render::{AovKind, ChannelGroup, ChannelSource, channel_names};

use super::{Build, R};
use crate::xml::Element;

/// The name Mitsuba 3.9.1 gives a nested object without a `name` attribute: `_arg_<i>`,
/// `i` counting the parent's unnamed children.
fn nested_name(e: &Element) -> String {
    match e.attr("name") {
        Some(a) => a.value.clone(),
        None => "_arg_0".into(),
    }
}

/// `inner`'s groups with `prefix.` before their names.
fn prefixed(prefix: &str, inner: Vec<ChannelGroup>) -> Vec<ChannelGroup> {
    inner
        .into_iter()
        .map(|g| ChannelGroup {
            name: format!("{prefix}.{}", g.name),
            ..g
        })
        .collect()
}

/// An error if two channels have the same name, as Mitsuba's film refuses them.
pub(super) fn refuse_duplicates(e: &Element, groups: &[ChannelGroup]) -> R<()> {
    let mut seen = HashSet::new();
    for name in channel_names(groups) {
        if ["R", "G", "B", "spp"].contains(&name.as_str()) || !seen.insert(name.clone()) {
            return Err(e.error(format!(
                "the integrator's channels name '{name}' twice (channels: {})",
                channel_names(groups).join(", ")
            )));
        }
    }
    Ok(())
}

impl<'e> Build<'e> {
    /// The one integrator nested in `ty`, if any; more are refused.
    fn nested_integrator(ty: &str, inner: &[&'e Element]) -> R<Option<&'e Element>> {
        if let Some(extra) = inner.get(1) {
            return Err(extra.error(format!(
                "weft renders one integrator nested in '{ty}' (Mitsuba renders each into its own channels)"
            )));
        }
        Ok(inner.first().copied())
    }

    /// `aov`: the nested integrator's RGBA and channels, then the first-hit AOVs of the
    /// `aovs` list.
    pub(super) fn aov(&mut self, e: &'e Element) -> R<Vec<ChannelGroup>> {
        let p = self.props(e)?;
        let Some(list) = p.string_opt("aovs")? else {
            return Err(e.error(
                "'aov' needs the string 'aovs', a list of name:type pairs such as \"dd:depth,nn:sh_normal\"",
            ));
        };
        let mut aovs = Vec::new();
        // Mitsuba splits the list at commas and spaces, then each entry at its colon.
        for entry in list.split([',', ' ']).filter(|t| !t.is_empty()) {
            let parts: Vec<&str> = entry.split(':').collect();
            let [name, ty] = parts[..] else {
                return Err(p.error("aovs", format!("'{entry}' is not a name:type pair")));
            };
            if name.is_empty() || ty.is_empty() {
                return Err(p.error("aovs", format!("'{entry}' is not a name:type pair")));
            }
            let Some(kind) = AovKind::from_name(ty) else {
                let supported: Vec<&str> = AovKind::ALL.iter().map(|(_, n)| *n).collect();
                let why = AovKind::REFUSED
                    .iter()
                    .find(|(n, _)| *n == ty)
                    .map_or("it is not a Mitsuba 3 AOV type".to_string(), |(_, why)| {
                        format!("weft does not compute it: {why}")
                    });
                return Err(p.error(
                    "aovs",
                    format!(
                        "the AOV type '{ty}' of '{entry}': {why} (weft computes {})",
                        supported.join(", ")
                    ),
                ));
            };
            aovs.push(ChannelGroup {
                name: name.to_string(),
                source: ChannelSource::Aov(kind),
                squared: false,
            });
        }
        if aovs
            .iter()
            .any(|g| g.source == ChannelSource::Aov(AovKind::Albedo))
        {
            self.warn(
                e,
                "the albedo AOV is weft's albedo of the material seen from the camera: Mitsuba's diffuse reflectance for 'diffuse' from the front, weft's own for other materials",
            );
        }
        let inner = p.objects("integrator");
        let nested = Self::nested_integrator("aov", &inner)?;
        p.finish()?;
        let mut groups = Vec::new();
        match nested {
            Some(i) => {
                let name = nested_name(i);
                let inner = self.integrator_channels(i)?;
                groups.push(ChannelGroup {
                    name: name.clone(),
                    source: ChannelSource::Rgba,
                    squared: false,
                });
                groups.extend(prefixed(&name, inner));
            }
            None => self.warn(
                e,
                "'aov' has no nested integrator: weft renders its path tracer into R, G, B, where Mitsuba writes 0",
            ),
        }
        groups.extend(aovs);
        Ok(groups)
    }

    /// `moment`: the nested integrator's channels and its radiance as XYZ, then all of
    /// them again as second moments (`m2_`).
    pub(super) fn moment(&mut self, e: &'e Element) -> R<Vec<ChannelGroup>> {
        let p = self.props(e)?;
        let inner = p.objects("integrator");
        let nested = Self::nested_integrator("moment", &inner)?;
        p.finish()?;
        let Some(i) = nested else {
            return Err(
                e.error("'moment' needs a nested integrator, whose samples' moments it records")
            );
        };
        let name = nested_name(i);
        let inner = self.integrator_channels(i)?;
        if inner.iter().any(|g| g.squared) {
            return Err(i.error(
                "weft does not nest 'moment' in 'moment' (its second moments of second moments)",
            ));
        }
        let mut first = prefixed(&name, inner);
        first.push(ChannelGroup {
            name,
            source: ChannelSource::Xyz,
            squared: false,
        });
        let second: Vec<ChannelGroup> = first
            .iter()
            .map(|g| ChannelGroup {
                name: format!("m2_{}", g.name),
                squared: true,
                ..g.clone()
            })
            .collect();
        first.extend(second);
        Ok(first)
    }
}
