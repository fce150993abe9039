//! `microcylinder`: weft's cloth, the microcylinder model of Sadeghi et al. 2013 (the
//! spec's section 5 parameters; the fabric file format is `docs/fabric-format.md`).

use weft_bsdf::{Cloth, Fabric, FabricParams, FresnelMode, Quadrature};
use weft_render::{Material, Texture};

use super::check_albedo;
use crate::build::{Build, R};
use crate::error::{SceneFileError, expected_names};
use crate::props::{ColorSource, Props, degrees_to_radians};

/// The cloth `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let front = fabric_params(b, p, "", p.string_opt("preset")?, p.string_opt("fabric")?)?;
    let mut tex: [Option<Texture>; 2] = [None, None];
    let mut front = front;
    for (set, names) in [(0usize, WARP_KEYS), (1, WEFT_KEYS)] {
        if let Some(src) = p.color_or_texture(names.albedo)? {
            match src {
                ColorSource::Constant(c) => front.threads[set].albedo = c,
                ColorSource::Texture(t) => tex[set] = Some(b.texture(t)?),
            }
        }
    }
    apply_overrides(p, &mut front, &FRONT_KEYS)?;
    let front_fabric = make_fabric(p, front.clone(), "")?;
    let back_arg = p.string_opt("back")?;
    let back_fabric = match back_arg {
        None => {
            for k in BACK_KEYS.all() {
                if p.has(k) {
                    return Err(p.error(
                        k,
                        "a back override needs 'back' (a preset key or a .toml fabric file)",
                    ));
                }
            }
            front_fabric.clone()
        }
        Some(arg) => {
            let (preset, file) = if arg.ends_with(".toml") {
                (None, Some(arg))
            } else {
                (Some(arg), None)
            };
            let mut back = fabric_params(b, p, "back", preset, file)?;
            for names in [BACK_WARP_KEYS, BACK_WEFT_KEYS] {
                if let Some(src) = p.color_or_texture(names.albedo)? {
                    match src {
                        ColorSource::Constant(c) => {
                            let set = if names.albedo.contains("warp") { 0 } else { 1 };
                            back.threads[set].albedo = c;
                        }
                        ColorSource::Texture(_) => {
                            return Err(p.error(names.albedo, "albedo textures apply to both sides; give them as warp.albedo / weft.albedo"));
                        }
                    }
                }
            }
            apply_overrides(p, &mut back, &BACK_KEYS)?;
            make_fabric(p, back, "back.")?
        }
    };
    let rotation = p.float_in("rotation", 0.0, -360.0, 360.0, false)?;
    let albedo = if tex.iter().any(Option::is_some) {
        let [a, b] = tex;
        Some(Box::new([
            a.unwrap_or(Texture::Constant(front.threads[0].albedo)),
            b.unwrap_or(Texture::Constant(front.threads[1].albedo)),
        ]))
    } else {
        None
    };
    if let Some(a) = &albedo {
        for t in a.iter() {
            check_albedo(p, "warp.albedo", t)?;
        }
    }
    Ok(Material::Cloth {
        cloth: Box::new(Cloth {
            front: front_fabric,
            back: back_fabric,
            rotation: degrees_to_radians(rotation),
        }),
        albedo,
    })
}

/// The base fabric: a preset key or a fabric file (exactly one).
fn fabric_params<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
    side: &str,
    preset: Option<String>,
    file: Option<String>,
) -> R<FabricParams> {
    let (prop_preset, prop_file) = if side.is_empty() {
        ("preset", "fabric")
    } else {
        ("back", "back")
    };
    match (preset, file) {
        (Some(_), Some(_)) => Err(p.error(prop_file, "give either 'preset' or 'fabric', not both")),
        (None, None) => Err(p.owner.error(format!(
            "{}: the microcylinder bsdf needs 'preset' ({}) or 'fabric' (a .toml fabric file)",
            p.label,
            weft_bsdf::PRESET_KEYS.join(", ")
        ))),
        (Some(key), None) => weft_bsdf::preset(&key).map_err(|_| {
            p.error(
                prop_preset,
                format!(
                    "unknown preset '{key}'{}",
                    expected_names(&key, &weft_bsdf::PRESET_KEYS)
                ),
            )
        }),
        (None, Some(file)) => {
            let path = p.owner.resolve(&file);
            if !path.is_file() {
                return Err(p.error(
                    prop_file,
                    format!("fabric file {} does not exist", path.display()),
                ));
            }
            b.inputs
                .read(&path, weft_fabric::load)
                .map_err(|err| SceneFileError {
                    file: err.file.clone(),
                    position: err.position.map(|q| crate::error::Position {
                        line: q.line,
                        column: q.column,
                    }),
                    message: format!(
                        "{} (fabric file of {} at {}:{})",
                        err.kind, p.label, p.owner.file.name, p.owner.pos
                    ),
                })
        }
    }
}

fn make_fabric(p: &Props<'_>, params: FabricParams, prefix: &str) -> R<Fabric> {
    Fabric::new(params).map_err(|err| {
        let field = err.field().unwrap_or("").to_owned();
        // "warp.albedo.r" and "warp.offsets[2]" are set by the "warp.albedo" / "warp.offsets" property.
        let base = field.split('[').next().unwrap_or("");
        let base = base
            .strip_suffix(".r")
            .or(base.strip_suffix(".g"))
            .or(base.strip_suffix(".b"))
            .unwrap_or(base);
        let prop = format!("{prefix}{base}");
        if p.has(&prop) {
            p.error(&prop, err.to_string())
        } else {
            p.owner.error(format!(
                "{}: {err} (from the preset or fabric file)",
                p.label
            ))
        }
    })
}

/// The override property names of one thread set.
#[derive(Clone, Copy)]
struct SetKeys {
    eta: &'static str,
    albedo: &'static str,
    kd: &'static str,
    gamma_s: &'static str,
    gamma_v: &'static str,
    coverage: &'static str,
    offsets: &'static str,
    lengths: &'static str,
}

impl SetKeys {
    fn all(&self) -> [&'static str; 8] {
        [
            self.eta,
            self.albedo,
            self.kd,
            self.gamma_s,
            self.gamma_v,
            self.coverage,
            self.offsets,
            self.lengths,
        ]
    }
}

struct FabricKeys {
    sets: [SetKeys; 2],
    gap: &'static str,
    quadrature: &'static str,
    tangent_samples: &'static str,
    fresnel: &'static str,
}

impl FabricKeys {
    fn all(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = self.sets.iter().flat_map(|s| s.all()).collect();
        v.extend([
            self.gap,
            self.quadrature,
            self.tangent_samples,
            self.fresnel,
        ]);
        v
    }
}

macro_rules! set_keys {
    ($p:literal) => {
        SetKeys {
            eta: concat!($p, "eta"),
            albedo: concat!($p, "albedo"),
            kd: concat!($p, "kd"),
            gamma_s: concat!($p, "gamma_s"),
            gamma_v: concat!($p, "gamma_v"),
            coverage: concat!($p, "coverage"),
            offsets: concat!($p, "offsets"),
            lengths: concat!($p, "lengths"),
        }
    };
}

const WARP_KEYS: SetKeys = set_keys!("warp.");
const WEFT_KEYS: SetKeys = set_keys!("weft.");
const BACK_WARP_KEYS: SetKeys = set_keys!("back.warp.");
const BACK_WEFT_KEYS: SetKeys = set_keys!("back.weft.");
const FRONT_KEYS: FabricKeys = FabricKeys {
    sets: [WARP_KEYS, WEFT_KEYS],
    gap: "gap",
    quadrature: "quadrature",
    tangent_samples: "tangent_samples",
    fresnel: "fresnel",
};
const BACK_KEYS: FabricKeys = FabricKeys {
    sets: [BACK_WARP_KEYS, BACK_WEFT_KEYS],
    gap: "back.gap",
    quadrature: "back.quadrature",
    tangent_samples: "back.tangent_samples",
    fresnel: "back.fresnel",
};

/// Apply the per-parameter overrides (except albedo, read before) to `f`.
fn apply_overrides(p: &Props<'_>, f: &mut FabricParams, keys: &FabricKeys) -> R<()> {
    for (set, k) in keys.sets.iter().enumerate() {
        let t = &mut f.threads[set];
        for (name, slot) in [
            (k.eta, &mut t.eta),
            (k.kd, &mut t.kd),
            (k.gamma_s, &mut t.gamma_s),
            (k.gamma_v, &mut t.gamma_v),
            (k.coverage, &mut t.coverage),
        ] {
            if let Some(v) = p.float_opt(name)? {
                *slot = v;
            }
        }
        if let Some(s) = p.string_opt(k.offsets)? {
            t.offsets = number_list(p, k.offsets, &s)?;
        }
        if let Some(s) = p.string_opt(k.lengths)? {
            t.lengths = Some(number_list(p, k.lengths, &s)?);
        }
    }
    if let Some(g) = p.rgb_opt(keys.gap)? {
        f.gap = g;
    }
    if let Some(q) = p.string_opt(keys.quadrature)? {
        f.quadrature = match q.as_str() {
            "midpoint" => Quadrature::Midpoint,
            "control-points" => Quadrature::ControlPoints,
            _ => {
                return Err(p.error(
                    keys.quadrature,
                    format!(
                        "unknown quadrature '{q}'{}",
                        expected_names(&q, &weft_fabric::QUADRATURE_NAMES)
                    ),
                ));
            }
        };
    }
    if let Some(fr) = p.string_opt(keys.fresnel)? {
        f.fresnel = match fr.as_str() {
            "exact" => FresnelMode::Exact,
            "schlick" => FresnelMode::Schlick,
            _ => {
                return Err(p.error(
                    keys.fresnel,
                    format!(
                        "unknown fresnel '{fr}'{}",
                        expected_names(&fr, &weft_fabric::FRESNEL_NAMES)
                    ),
                ));
            }
        };
    }
    if let Some(n) = p.int_opt(keys.tangent_samples)? {
        if !(1..=weft_fabric::MAX_TANGENT_SAMPLES as i64).contains(&n) {
            return Err(p.error(
                keys.tangent_samples,
                format!(
                    "expected 1 ..= {}, got {n}",
                    weft_fabric::MAX_TANGENT_SAMPLES
                ),
            ));
        }
        f.tangent_samples = Some(n as u32);
    }
    Ok(())
}

fn number_list(p: &Props<'_>, name: &str, s: &str) -> R<Vec<f32>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(|w| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(p.error(
                name,
                format!(
                    "'{w}' is not a finite number (expected numbers separated by commas or spaces)"
                ),
            )),
        })
        .collect()
}
