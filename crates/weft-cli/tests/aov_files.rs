//! A scene with Mitsuba's `aov` and `moment` channels, end to end: the EXR `weft render`
//! writes holds them beside R, G, B and spp; tiles merge into the very bytes of the whole
//! render, a checkpoint resumed gives the very bytes of an uninterrupted render, and the
//! radiance (PNG and R, G, B) is the nested path tracer's image, bit for bit.

mod common;

use std::path::{Path, PathBuf};

use common::{assert_ok, dir, s, weft};
use weft_render::Part;

/// A sphere on a plane under a constant sky; `integrator` is the scene's integrator.
fn scene(dir: &Path, name: &str, integrator: &str) -> PathBuf {
    let xml = format!(
        r#"<scene version="3.0.0">
  {integrator}
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, -6, 2" target="0, 0, 0.5" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="18"/></film>
  </sensor>
  <shape type="sphere"><point name="center" x="0" y="0" z="1"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.3, 0.2"/></bsdf></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="4"/></transform></shape>
  <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
</scene>"#
    );
    let path = dir.join(name);
    std::fs::write(&path, xml).unwrap();
    path
}

const AOVS: &str = r#"<integrator type="aov">
    <string name="aovs" value="dd:depth, nn:sh_normal, alb:albedo, pos:position, tex:uv"/>
    <integrator type="moment" name="m"><integrator type="path" name="p"><integer name="max_depth" value="4"/></integrator></integrator>
  </integrator>"#;

const PLAIN: &str = r#"<integrator type="path"><integer name="max_depth" value="4"/></integrator>"#;

fn render(args: &[&str]) {
    let run = weft(&[&["render", "--threads", "2"], args].concat(), "");
    assert_ok(&run, &format!("weft render {args:?}"));
}

fn part(path: &Path) -> Part {
    Part::read_exr(path).unwrap()
}

#[track_caller]
fn assert_same_bytes(a: &Path, b: &Path) {
    assert!(
        std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
        "{} and {} differ",
        a.display(),
        b.display()
    );
}

#[test]
fn the_exr_holds_mitsubas_channels_and_the_radiance_is_the_nested_integrators() {
    let d = dir("aov-channels");
    let aov = scene(&d, "aov.xml", AOVS);
    let plain = scene(&d, "plain.xml", PLAIN);
    let (a, b) = (d.join("aov.exr"), d.join("plain.exr"));
    render(&[s(&aov), "--spp", "8", "-o", s(&a)]);
    render(&[s(&plain), "--spp", "8", "-o", s(&b)]);
    let (pa, pb) = (part(&a), part(&b));
    let names: Vec<&str> = pa.channels.iter().map(|c| c.0.as_str()).collect();
    // Sorted, as an EXR holds them.
    assert_eq!(
        names,
        [
            "alb.B", "alb.G", "alb.R", "dd.T", "m.A", "m.B", "m.G", "m.R", "m.m2_p.X", "m.m2_p.Y",
            "m.m2_p.Z", "m.p.X", "m.p.Y", "m.p.Z", "nn.X", "nn.Y", "nn.Z", "pos.X", "pos.Y",
            "pos.Z", "tex.U", "tex.V",
        ]
    );
    assert!(pb.channels.is_empty());
    // The radiance is the nested path tracer's, bit for bit, and so is the PNG.
    assert_eq!(pa.pixels, pb.pixels);
    assert_eq!(pa.spp, pb.spp);
    assert_same_bytes(&a.with_extension("png"), &b.with_extension("png"));
    // m.R is the radiance too (the mean of the same samples with the same weights), and
    // the sky is everywhere, so m.A is 1.
    let channel = |name: &str| &pa.channels.iter().find(|c| c.0 == name).unwrap().1;
    for (i, p) in pa.pixels.iter().enumerate() {
        assert!((channel("m.R")[i] - p.x).abs() <= 1e-6 * p.x.abs().max(1.0));
        assert_eq!(channel("m.A")[i], 1.0);
    }
    // The middle of the image is the sphere: diffuse reflectance (0.7, 0.3, 0.2).
    let centre = 9 * 24 + 12;
    assert!((channel("alb.R")[centre] - 0.7).abs() < 1e-6);
    assert!((channel("alb.G")[centre] - 0.3).abs() < 1e-6);
    assert!(channel("dd.T")[centre] > 4.0 && channel("dd.T")[centre] < 6.5);
}

#[test]
fn tiles_merge_and_resumes_are_bit_identical_with_channels() {
    let d = dir("aov-long");
    let aov = scene(&d, "aov.xml", AOVS);
    let full = d.join("full.exr");
    render(&[s(&aov), "--spp", "8", "-o", s(&full)]);

    // Three tiles, merged.
    let tiles: Vec<PathBuf> = (0..3).map(|i| d.join(format!("t{i}.exr"))).collect();
    for (i, t) in tiles.iter().enumerate() {
        render(&[
            s(&aov),
            "--spp",
            "8",
            "--tile",
            &format!("{i}/3"),
            "-o",
            s(t),
        ]);
    }
    let merged = d.join("merged.exr");
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(|t| s(t)));
    args.extend(["-o", s(&merged)]);
    assert_ok(&weft(&args, ""), "weft merge");
    assert_same_bytes(&merged, &full);
    assert_eq!(part(&merged).channels.len(), 22);

    // Half the samples with a kept checkpoint, then resumed to all of them.
    let (ckpt, half, resumed) = (d.join("r.ckpt"), d.join("half.exr"), d.join("resumed.exr"));
    render(&[
        s(&aov),
        "--spp",
        "4",
        "--checkpoint",
        s(&ckpt),
        "--keep-checkpoint",
        "-o",
        s(&half),
    ]);
    render(&["--resume", s(&ckpt), "--spp", "8", "-o", s(&resumed)]);
    assert_same_bytes(&resumed, &full);
    assert_same_bytes(&resumed.with_extension("png"), &full.with_extension("png"));
}
