//! The scene hash: what a checkpoint and a part are checked against before a resume or a
//! merge mixes their samples. It covers everything a render's pixels depend on except the
//! seeds, each input hashed by name with a fixed encoding (never through `Debug`), so that
//! whether a checkpoint resumes depends on the inputs alone.
//!
//! The hash is xxh3-128 over a sequence of fields; a field is its length in bytes (u64,
//! little-endian) followed by its bytes. Integers are little-endian, an f32 is its bit
//! pattern, a name is its UTF-8 text. The fields, in order:
//!
//! 1. `weft scene hash 2` (the encoding), then the weft version;
//! 2. `files` and their count, then the content of each file the scene reads, in the
//!    order the loader lists them (not their paths, so a scene folder may move); or, for
//!    the built-in scene, `the built-in default scene`;
//! 3. `defines` and their count, then each `-D` as its name and its value, in the order
//!    given;
//! 4. each setting that changes pixels, as its name and its value:
//!    `resolution` (width, height: u32 each), `max_depth` (u32), `rr_depth` (u32),
//!    `strategy` (`mis`, `bsdf-only`, `light-only`), `output` (`radiance`, `albedo`,
//!    `normal`, `thread-direction`, `uv`), `filter` (`box` and its radius, or `gaussian-splat-2`
//!    (the splatted Gaussian with weights of IEEE `f64` arithmetic; weft before the
//!    splatting film wrote `gaussian`, and with weights of libm's `expf`,
//!    `gaussian-splat`) and its radius and sigma: f32 each), then, unless it is the independent sampler
//!    (so that hashes from before samplers stay valid), `sampler` and its name (`sobol`);
//! 5. only for a scene whose paths take one light sample per group of lights at their
//!    first vertex (`Scene::splits_light_groups`: finite lights and lights at infinity,
//!    picked at each point), `light samples` and `one per group at the first vertex`, so
//!    that checkpoints and parts of wefts that took one light sample there (same version
//!    number, other pixels) do not mix with these, while the hashes of other scenes stay
//!    what they were;
//! 6. only for a scene with an environment map (`envmap` or `weft_sky`, or the built-in
//!    scene's sky), `environment map` and `bilinear cells, ieee atan2, tile by the first
//!    number, two sky samples where split, four and two bsdf where glossy`: such a map is
//!    sampled by its bilinear blend, its directions are turned to uv by weft's own
//!    `atan2`, a light pick takes the light sample's first number (the rest passed on to
//!    the map's tile), and where the groups split the lights at infinity take two samples
//!    at the first vertex, four and two BSDF samples for them at a glossy BSDF, so its
//!    pixels differ from those of wefts before (same version number; those before the
//!    glossy counts wrote the text without `, four and two bsdf where glossy`, those
//!    before the two sky samples `bilinear cells, ieee atan2`), while scenes without one
//!    keep their hash.
//!
//! Not hashed: `spp`, `threads` and `tile_size`, which do not change a pixel's value at a
//! given sample count; and the seeds (`seed`, `seed_offset`), so that batches of one scene
//! share the hash (the checkpoint's job and each part record them apart).
//! docs/long-renders.md lists the same fields.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use weft_render::{Filter, Light, Output, RenderSettings, SamplerKind, Scene, Strategy};
use xxhash_rust::xxh3::Xxh3;

/// What the hash takes from the loaded scene's lights, beyond its files.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightFields {
    /// [`weft_render::Scene::splits_light_groups`].
    pub groups_split: bool,
    /// Whether the scene has an environment map.
    pub env_map: bool,
}

impl LightFields {
    /// The fields of `scene`.
    pub fn of(scene: &Scene) -> LightFields {
        LightFields {
            groups_split: scene.splits_light_groups(),
            env_map: scene.lights.iter().any(|l| matches!(l, Light::EnvMap(_))),
        }
    }
}

/// The hash of a render's inputs (see the module docs for what it covers and how):
/// `inputs` are the files the scene reads (none: the built-in scene), `defines` the `-D`
/// values. Tiles rendered on different machines share it; a changed scene does not.
pub fn scene_hash(
    inputs: Option<&[PathBuf]>,
    defines: &[(String, String)],
    settings: &RenderSettings,
    lights: LightFields,
) -> Result<[u8; 16]> {
    let read = |path: &Path| {
        std::fs::read(path).with_context(|| format!("reading {} to hash the scene", path.display()))
    };
    let version = env!("CARGO_PKG_VERSION");
    digest(version, inputs, read, defines, settings, lights)
}

/// [`scene_hash`] as weft `version` computes it, with `read` giving each input file's
/// content.
fn digest(
    version: &str,
    inputs: Option<&[PathBuf]>,
    read: impl Fn(&Path) -> Result<Vec<u8>>,
    defines: &[(String, String)],
    settings: &RenderSettings,
    lights: LightFields,
) -> Result<[u8; 16]> {
    let mut h = Fields(Xxh3::new());
    h.text("weft scene hash 2");
    h.text(version);
    match inputs {
        None => h.text("the built-in default scene"),
        Some(paths) => {
            h.text("files");
            h.count(paths.len());
            for path in paths {
                h.bytes(&read(path)?);
            }
        }
    }
    h.text("defines");
    h.count(defines.len());
    for (name, value) in defines {
        h.text(name);
        h.text(value);
    }
    // Every field named, so that a new setting does not compile until it is put on one
    // side or the other.
    let RenderSettings {
        resolution: (width, height),
        max_depth,
        rr_depth,
        strategy,
        sampler,
        output,
        filter,
        spp: _,
        seed: _,
        seed_offset: _,
        threads: _,
        tile_size: _,
        hide_emitters,
        channels,
    } = settings;
    h.text("resolution");
    h.u32(*width);
    h.u32(*height);
    h.text("max_depth");
    h.u32(*max_depth);
    h.text("rr_depth");
    h.u32(*rr_depth);
    h.text("strategy");
    h.text(match strategy {
        Strategy::Mis => "mis",
        Strategy::BsdfOnly => "bsdf-only",
        Strategy::LightOnly => "light-only",
    });
    h.text("output");
    h.text(match output {
        Output::Radiance => "radiance",
        Output::Albedo => "albedo",
        Output::Normal => "normal",
        Output::ThreadDirection => "thread-direction",
        Output::Uv => "uv",
    });
    // Only when set, so that the hashes of existing renders stay what they were.
    if *hide_emitters {
        h.text("hide_emitters");
    }
    if !channels.is_empty() {
        h.text("channels");
        h.count(channels.len());
        for g in channels {
            h.text(&g.name);
            h.text(&format!("{:?}", g.source));
            h.text(if g.squared { "squared" } else { "value" });
        }
    }
    h.text("filter");
    match *filter {
        Filter::Box { radius } => {
            h.text("box");
            h.f32(radius);
        }
        Filter::Gaussian { radius, sigma } => {
            // Splatted since the film's gather: not `gaussian`, which named the
            // importance-sampled filter, nor `gaussian-splat`, whose weights came from
            // libm's `expf` (bits that differ from these weights' and between processors),
            // so parts and checkpoints of those wefts never mix with these.
            h.text("gaussian-splat-2");
            h.f32(radius);
            h.f32(sigma);
        }
    }
    match sampler {
        SamplerKind::Independent => {}
        SamplerKind::Sobol => {
            h.text("sampler");
            h.text("sobol");
        }
    }
    if lights.groups_split {
        h.text("light samples");
        h.text("one per group at the first vertex");
    }
    if lights.env_map {
        h.text("environment map");
        h.text(
            "bilinear cells, ieee atan2, tile by the first number, two sky samples where split, \
             four and two bsdf where glossy",
        );
    }
    Ok(h.0.digest128().to_le_bytes())
}

/// A hash fed with length-prefixed fields, so that no two sequences of fields give the
/// same bytes.
struct Fields(Xxh3);

impl Fields {
    fn bytes(&mut self, bytes: &[u8]) {
        self.0.update(&(bytes.len() as u64).to_le_bytes());
        self.0.update(bytes);
    }

    fn text(&mut self, text: &str) {
        self.bytes(text.as_bytes());
    }

    fn count(&mut self, n: usize) {
        self.bytes(&(n as u64).to_le_bytes());
    }

    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }

    fn f32(&mut self, v: f32) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
}

/// A hash as lowercase hex.
pub fn hex(hash: &[u8; 16]) -> String {
    hash.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_render::{AovKind, ChannelGroup, ChannelSource};

    fn group(name: &str, source: ChannelSource, squared: bool) -> ChannelGroup {
        ChannelGroup {
            name: name.into(),
            source,
            squared,
        }
    }

    /// Settings with every field written out (not `Default`, which may change).
    fn settings() -> RenderSettings {
        RenderSettings {
            resolution: (64, 48),
            spp: 16,
            seed: 0,
            seed_offset: 0,
            max_depth: 8,
            rr_depth: 3,
            strategy: Strategy::Mis,
            sampler: SamplerKind::Independent,
            output: Output::Radiance,
            filter: Filter::Gaussian {
                radius: 1.5,
                sigma: 0.5,
            },
            threads: None,
            tile_size: 16,
            hide_emitters: false,
            channels: Vec::new(),
        }
    }

    /// The hash of weft 0.1.0 for files whose contents are `files`, without touching the
    /// disk: each file's path is its content.
    fn of(files: Option<&[&str]>, defines: &[(&str, &str)], settings: &RenderSettings) -> [u8; 16] {
        let paths: Option<Vec<PathBuf>> = files.map(|f| f.iter().map(PathBuf::from).collect());
        let defines: Vec<(String, String)> = defines
            .iter()
            .map(|(n, v)| (n.to_string(), v.to_string()))
            .collect();
        let read = |path: &Path| Ok(path.as_os_str().as_encoded_bytes().to_vec());
        digest(
            "0.1.0",
            paths.as_deref(),
            read,
            &defines,
            settings,
            LightFields::default(),
        )
        .unwrap()
    }

    fn hash(settings: &RenderSettings) -> [u8; 16] {
        of(Some(&["<scene/>"]), &[], settings)
    }

    #[test]
    fn each_setting_that_changes_pixels_changes_the_hash() {
        let s = settings();
        let with = |change: fn(&mut RenderSettings)| {
            let mut changed = s.clone();
            change(&mut changed);
            changed
        };
        let changed = [
            ("resolution", with(|s| s.resolution = (65, 48))),
            ("resolution", with(|s| s.resolution = (64, 49))),
            ("resolution", with(|s| s.resolution = (48, 64))),
            ("max_depth", with(|s| s.max_depth = 3)),
            ("rr_depth", with(|s| s.rr_depth = 4)),
            ("strategy", with(|s| s.strategy = Strategy::BsdfOnly)),
            ("strategy", with(|s| s.strategy = Strategy::LightOnly)),
            ("sampler", with(|s| s.sampler = SamplerKind::Sobol)),
            ("output", with(|s| s.output = Output::Albedo)),
            ("output", with(|s| s.output = Output::Normal)),
            ("output", with(|s| s.output = Output::ThreadDirection)),
            ("output", with(|s| s.output = Output::Uv)),
            ("hide_emitters", with(|s| s.hide_emitters = true)),
            (
                "channels",
                with(|s| s.channels = vec![group("dd", ChannelSource::Aov(AovKind::Depth), false)]),
            ),
            (
                "channels",
                with(|s| s.channels = vec![group("dd", ChannelSource::Aov(AovKind::Depth), true)]),
            ),
            (
                "channels",
                with(|s| s.channels = vec![group("d", ChannelSource::Aov(AovKind::Depth), false)]),
            ),
            (
                "channels",
                with(|s| s.channels = vec![group("dd", ChannelSource::Aov(AovKind::Uv), false)]),
            ),
            ("filter", with(|s| s.filter = Filter::Box { radius: 1.5 })),
            ("filter", with(|s| s.filter = Filter::Box { radius: 0.5 })),
            (
                "filter",
                with(|s| {
                    s.filter = Filter::Gaussian {
                        radius: 2.0,
                        sigma: 0.5,
                    }
                }),
            ),
            (
                "filter",
                with(|s| {
                    s.filter = Filter::Gaussian {
                        radius: 1.5,
                        sigma: 0.6,
                    }
                }),
            ),
        ];
        let mut seen = vec![hash(&s)];
        for (field, settings) in &changed {
            let h = hash(settings);
            assert!(
                !seen.contains(&h),
                "changing {field} ({settings:?}) gives a hash seen before"
            );
            seen.push(h);
        }
    }

    #[test]
    fn settings_that_do_not_change_pixels_leave_the_hash() {
        let s = settings();
        let base = hash(&s);
        let same = [
            (
                "spp",
                RenderSettings {
                    spp: 1000,
                    ..s.clone()
                },
            ),
            (
                "seed",
                RenderSettings {
                    seed: 9,
                    ..s.clone()
                },
            ),
            (
                "seed_offset",
                RenderSettings {
                    seed_offset: 2,
                    ..s.clone()
                },
            ),
            (
                "threads",
                RenderSettings {
                    threads: Some(1),
                    ..s.clone()
                },
            ),
            (
                "tile_size",
                RenderSettings {
                    tile_size: 32,
                    ..s.clone()
                },
            ),
        ];
        for (field, settings) in &same {
            assert_eq!(hash(settings), base, "changing {field} changed the hash");
        }
    }

    #[test]
    fn the_hash_covers_file_contents_defines_and_the_version() {
        let s = settings();
        let scene = Some(&["<scene/>"][..]);
        let base = of(scene, &[], &s);
        let others = [
            ("another file content", of(Some(&["<scene />"]), &[], &s)),
            ("one more file", of(Some(&["<scene/>", ""]), &[], &s)),
            ("no files", of(Some(&[]), &[], &s)),
            ("the built-in scene", of(None, &[], &s)),
            ("a -D", of(scene, &[("a", "1")], &s)),
            ("another -D value", of(scene, &[("a", "2")], &s)),
            ("a -D value with =", of(scene, &[("a", "b=c")], &s)),
            ("a -D name with =", of(scene, &[("a=b", "c")], &s)),
            ("two -D", of(scene, &[("a", "1"), ("b", "1")], &s)),
            ("two -D swapped", of(scene, &[("b", "1"), ("a", "1")], &s)),
        ];
        let mut seen = vec![base];
        for (what, h) in &others {
            assert!(!seen.contains(h), "{what} gives a hash seen before");
            seen.push(*h);
        }
        let read = |path: &Path| Ok(path.as_os_str().as_encoded_bytes().to_vec());
        let paths = [PathBuf::from("<scene/>")];
        let newer = digest("0.1.1", Some(&paths), read, &[], &s, LightFields::default()).unwrap();
        assert!(
            !seen.contains(&newer),
            "another weft version gives a hash seen before"
        );
    }

    #[test]
    fn files_are_hashed_by_content_not_path() {
        let dir = std::env::temp_dir().join(format!("weft-scene-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.xml"), dir.join("b.xml"));
        std::fs::write(&a, "<scene/>").unwrap();
        std::fs::write(&b, "<scene/>").unwrap();
        let s = settings();
        let of = |path: &PathBuf| {
            scene_hash(
                Some(std::slice::from_ref(path)),
                &[],
                &s,
                LightFields::default(),
            )
            .unwrap()
        };
        assert_eq!(of(&a), of(&b));
        std::fs::write(&b, "<scene />").unwrap();
        assert_ne!(of(&a), of(&b));
        let error = scene_hash(
            Some(&[dir.join("missing.xml")]),
            &[],
            &s,
            LightFields::default(),
        )
        .unwrap_err();
        assert!(
            format!("{error:#}").contains("to hash the scene"),
            "{error:#}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_encoding_is_fixed() {
        // A checkpoint resumes only if this build hashes its scene as the build that
        // wrote it did: a change here must be deliberate (and bump "weft scene hash N").
        // The value was computed apart from this code: the fields of the module docs
        // written out by hand and hashed with `xxh128sum` (whose hex is big-endian; this
        // is the little-endian byte order the checkpoint stores).
        // (The filter field is `gaussian-splat-2`; with `gaussian-splat`, as before the
        // weights of IEEE arithmetic, the same script gives a7cf6a64... and a65dffbe...;
        // with `gaussian`, as before the splatting film, 42522fbf... and a5189792...: the
        // values this test held then. The script, fields written out in Python and hashed
        // with the `xxhash` package's `xxh3_128`, gives all three pairs.)
        let h = of(Some(&["<scene/>"]), &[("a", "1")], &settings());
        assert_eq!(hex(&h), "748fde8eb0b9a42d31910798f3d8b048");
        // The same with the Sobol sampler: two more fields, `sampler` and `sobol`.
        let mut sobol = settings();
        sobol.sampler = SamplerKind::Sobol;
        let h = of(Some(&["<scene/>"]), &[("a", "1")], &sobol);
        assert_eq!(hex(&h), "301340ef941183cf184491374141194a");
        // And for a scene that takes one light sample per group at the first vertex: two
        // more fields, `light samples` and `one per group at the first vertex` (the same
        // script).
        let read = |path: &Path| Ok(path.as_os_str().as_encoded_bytes().to_vec());
        let (paths, defines) = ([PathBuf::from("<scene/>")], [("a".into(), "1".into())]);
        let split = LightFields {
            groups_split: true,
            env_map: false,
        };
        let h = digest("0.1.0", Some(&paths), read, &defines, &sobol, split).unwrap();
        assert_eq!(hex(&h), "0d7eb1a2c5e3ffc059ad6a0f40428ead");
        // And with an environment map: two more fields after those, `environment map` and
        // `bilinear cells, ieee atan2, tile by the first number, two sky samples where
        // split, four and two bsdf where glossy` (the same script, `env=True`, with the
        // text as its argument; without `, four and two bsdf where glossy` it gives
        // 3621c4ec... and 84e615a0..., the values this test held before the glossy counts;
        // with `bilinear cells, ieee atan2` 381d7764... and 55caa123..., those before the
        // two sky samples); without the split, only those two.
        let both = LightFields {
            env_map: true,
            ..split
        };
        let h = digest("0.1.0", Some(&paths), read, &defines, &sobol, both).unwrap();
        assert_eq!(hex(&h), "28ea4c9ed60d8f55ccd2b51ad639dc66");
        let env = LightFields {
            groups_split: false,
            env_map: true,
        };
        let h = digest("0.1.0", Some(&paths), read, &defines, &sobol, env).unwrap();
        assert_eq!(hex(&h), "188494c1cbb70be252d1c8c7f4843126");
    }

    #[test]
    fn a_scene_of_both_light_groups_is_hashed_apart() {
        // The built-in scene has a key light and an environment map: its paths take one
        // light sample per group, and its hash is not the one-sample weft's. A scene of
        // one light group keeps its hash.
        let scene = weft_render::default_scene().unwrap();
        assert!(scene.splits_light_groups());
        let s = weft_render::default_settings();
        let split = LightFields {
            groups_split: true,
            env_map: false,
        };
        let split = scene_hash(None, &[], &s, split).unwrap();
        let one = scene_hash(None, &[], &s, LightFields::default()).unwrap();
        assert_ne!(split, one);
        let read = |_: &Path| Ok(Vec::new());
        assert_eq!(
            one,
            digest(
                env!("CARGO_PKG_VERSION"),
                None,
                read,
                &[],
                &s,
                LightFields::default()
            )
            .unwrap()
        );
    }

    #[test]
    fn a_scene_with_an_environment_map_is_hashed_apart() {
        // The built-in scene's sky is an environment map: its fields name it, and its
        // hash is not the one of the weft before bilinear sampling (both fields of the
        // split, without the map's).
        let scene = weft_render::default_scene().unwrap();
        let fields = LightFields::of(&scene);
        assert_eq!(
            fields,
            LightFields {
                groups_split: true,
                env_map: true
            }
        );
        let s = weft_render::default_settings();
        let before = LightFields {
            env_map: false,
            ..fields
        };
        assert_ne!(
            scene_hash(None, &[], &s, fields).unwrap(),
            scene_hash(None, &[], &s, before).unwrap()
        );
        // A scene of a constant environment alone has neither field.
        let mut b = weft_render::SceneBuilder::new();
        b.light(Light::ConstantEnv {
            radiance: weft_render::Rgb::ONE,
        });
        let scene = b.build().unwrap();
        assert_eq!(LightFields::of(&scene), LightFields::default());
    }

    #[test]
    fn the_guide_lists_every_setting_and_whether_it_is_hashed() {
        let guide = include_str!("../../../../docs/long-renders.md");
        let start = guide
            .find("**What counts as the scene.**")
            .expect("the section on the scene hash");
        let section = &guide[start..];
        let section = &section[..section.find("\n#").unwrap_or(section.len())];
        for field in [
            "resolution",
            "max_depth",
            "rr_depth",
            "strategy",
            "output",
            "filter",
            "sampler",
        ] {
            assert!(section.contains(&format!("`{field}`")), "hashed: {field}");
        }
        for field in ["spp", "threads", "tile_size", "seed", "seed_offset"] {
            assert!(
                section.contains(&format!("`{field}`")),
                "not hashed: {field}"
            );
        }
    }
}
