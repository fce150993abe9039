//! The `aov` and `moment` integrators: their channels' values against values derived by
//! hand, and their names and order against what Mitsuba 3.9.1 writes.
//!
//! The scenes are seen by a 90-degree pinhole camera at z = 5 looking at the origin, y up,
//! 9x9 pixels with a box filter: the centre ray of pixel (i, j) has the direction
//! (s(i), -s(j), -1) with s(i) = (2 i + 1 - 9) / 9, so on the plane z = 0 it hits
//! (5 s(i), -5 s(j), 0). Position and uv are affine in the film point on that plane, so
//! a pixel's box-filtered mean is their value at its centre.

use std::sync::atomic::AtomicBool;

use weft_render::{Region, Renderer};
use weft_scene::{LoadOptions, LoadedScene as Loaded, load_str};

const N: u32 = 9;

fn s(i: u32) -> f64 {
    (2.0 * i as f64 + 1.0 - N as f64) / N as f64
}

fn load(integrator: &str, spp: u32, body: &str) -> Loaded {
    load_fov(integrator, spp, body, 90.0)
}

/// The scene with a field of view of `fov` degrees. The sampler is `multijitter`, which
/// weft renders with its Sobol sequence: the mean of an affine function over a pixel's
/// 256 samples is then within a 256th of its range over the pixel (each 1D projection of
/// the points is stratified).
fn load_fov(integrator: &str, spp: u32, body: &str, fov: f64) -> Loaded {
    let xml = format!(
        r#"<scene version="3.0.0">
        {integrator}
        <sensor type="perspective"><float name="fov" value="{fov}"/>
          <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
          <sampler type="multijitter"><integer name="sample_count" value="{spp}"/></sampler>
          <film type="hdrfilm"><integer name="width" value="{N}"/><integer name="height" value="{N}"/>
            <rfilter type="box"/></film>
        </sensor>
        {body}</scene>"#
    );
    load_str(
        &xml,
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    )
    .unwrap()
}

/// The channels' names and images, and the RGB image with its variance, after `spp`
/// samples.
struct Rendered {
    names: Vec<String>,
    images: Vec<Vec<f32>>,
    image: weft_render::Image,
}

impl Rendered {
    fn at(&self, name: &str, i: u32, j: u32) -> f64 {
        let c = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no channel {name} in {:?}", self.names));
        self.images[c][(j * N + i) as usize] as f64
    }
}

fn render(l: &Loaded) -> Rendered {
    let r = Renderer::new(&l.scene, &l.settings).unwrap();
    let mut film = r.film(Region::full(l.settings.resolution)).unwrap();
    r.pass(
        &mut film,
        l.settings.spp,
        &AtomicBool::new(false),
        &|_, _| {},
    )
    .unwrap();
    Rendered {
        names: film.channel_names().to_vec(),
        images: film.channel_images(),
        image: film.image(),
    }
}

/// A diffuse plane of reflectance (0.2, 0.4, 0.6) at z = 0 filling the view (a
/// rectangle scaled 10: uv = ((x / 10 + 1) / 2, (y / 10 + 1) / 2), Mitsuba's rectangle).
const PLANE: &str = r#"<shape type="rectangle"><bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf>
    <transform name="to_world"><scale value="10"/></transform></shape>
    <emitter type="constant"/>"#;

const ALL_AOVS: &str = r#"<integrator type="aov">
    <string name="aovs" value="a:albedo, d:depth, p:position, u:uv, g:geo_normal, n:sh_normal"/>
    <integrator type="path" name="img"/></integrator>"#;

#[test]
fn first_hit_aovs_of_a_plane_are_the_values_derived_by_hand() {
    let r = render(&load(ALL_AOVS, 256, PLANE));
    for (i, j) in [(4, 4), (0, 0), (8, 2), (3, 7)] {
        let (x, y) = (5.0 * s(i), -5.0 * s(j));
        let close = |name: &str, expected: f64, tol: f64| {
            let v = r.at(name, i, j);
            assert!(
                (v - expected).abs() < tol,
                "pixel ({i}, {j}) {name}: {v}, expected {expected}"
            );
        };
        // The pixel is 10/9 wide on the plane: within 10 / 9 / 256 < 5e-3.
        close("p.X", x, 5e-3);
        close("p.Y", y, 5e-3);
        close("p.Z", 0.0, 1e-5);
        close("u.U", (x / 10.0 + 1.0) / 2.0, 2.5e-4);
        close("u.V", (y / 10.0 + 1.0) / 2.0, 2.5e-4);
        for n in ["g", "n"] {
            close(&format!("{n}.X"), 0.0, 1e-6);
            close(&format!("{n}.Y"), 0.0, 1e-6);
            close(&format!("{n}.Z"), 1.0, 1e-6);
        }
        close("a.R", 0.2, 1e-6);
        close("a.G", 0.4, 1e-6);
        close("a.B", 0.6, 1e-6);
        // Depth is Mitsuba's: the distance along the ray from its near clip plane (at
        // 1e-2, the default), (5 - 0.01) sqrt(1 + sx² + sy²), over the pixel's square of
        // screen coordinates (side 2/9): its mean by the midpoint rule. (Mitsuba 3.9.1
        // gives 5.01049, 8.02436, 7.04621, 6.11294 at these pixels.)
        let k = 200;
        let mut depth = 0.0;
        for a in 0..k {
            for b in 0..k {
                let sx = s(i) + (2.0 / 9.0) * ((a as f64 + 0.5) / k as f64 - 0.5);
                let sy = s(j) + (2.0 / 9.0) * ((b as f64 + 0.5) / k as f64 - 0.5);
                depth += 4.99 * (1.0 + sx * sx + sy * sy).sqrt();
            }
        }
        close("d.T", depth / (k * k) as f64, 2e-3);
        // The nested path tracer's coverage: the plane is everywhere.
        close("img.A", 1.0, 1e-9);
    }
}

#[test]
fn a_ray_that_hits_nothing_gives_zeros_and_no_coverage() {
    // Nothing in the scene: every AOV is 0, and so is the coverage without an environment.
    let r = render(&load(ALL_AOVS, 4, ""));
    for c in 0..r.names.len() {
        assert!(r.images[c].iter().all(|&v| v == 0.0), "{}", r.names[c]);
    }
    // With a visible environment, every sample is covered (Mitsuba's path tracer).
    let r = render(&load(ALL_AOVS, 4, r#"<emitter type="constant"/>"#));
    assert!((0..N).all(|i| r.at("img.A", i, 0) == 1.0));
    assert_eq!(r.at("d.T", 3, 3), 0.0);
    let hidden = ALL_AOVS.replace(
        r#"name="img"/>"#,
        r#"name="img"><boolean name="hide_emitters" value="true"/></integrator>"#,
    );
    let r = render(&load(&hidden, 4, r#"<emitter type="constant"/>"#));
    assert_eq!(r.at("img.A", 3, 3), 0.0);
}

#[test]
fn sphere_normals_at_the_image_centre_face_the_camera() {
    // The unit sphere seen from z = 5 through a 10-degree view: the centre ray hits
    // (0, 0, 1), normal (0, 0, 1), and the centre pixel's rays hit within 0.04 of it.
    // weft's sphere is a mesh: interpolated normals are within 1e-2 there, the facet's
    // within its half-angle (180 / 16 rings / 2 degrees: cos > 0.99).
    let sphere = r#"<shape type="sphere"/>"#;
    let r = render(&load_fov(ALL_AOVS, 64, sphere, 10.0));
    for (n, tol) in [("n", 1e-2), ("g", 0.1)] {
        for (c, e) in [("X", 0.0), ("Y", 0.0), ("Z", 1.0)] {
            let v = r.at(&format!("{n}.{c}"), 4, 4);
            assert!((v - e).abs() < tol, "{n}.{c} = {v}");
        }
    }
    assert!((r.at("p.Z", 4, 4) - 1.0).abs() < 1e-2);
    // Depth: 4 - 0.01 (from the near clip plane) along the centre ray, and within 1e-2
    // over the centre pixel (the mesh's facet lies up to 1 - cos(5.6 degrees) < 5e-3
    // inside the sphere).
    let d = r.at("d.T", 4, 4);
    assert!((d - 3.99).abs() < 1e-2, "{d}");
}

/// A constant environment seen directly: every sample is the same radiance c, so the
/// first moment is its XYZ and the second that squared.
#[test]
fn moments_of_a_constant_are_the_value_and_its_square() {
    let integrator =
        r#"<integrator type="moment"><integrator type="path" name="image"/></integrator>"#;
    let env = r#"<emitter type="constant"><rgb name="radiance" value="0.25, 0.5, 1"/></emitter>"#;
    let r = render(&load(integrator, 8, env));
    assert_eq!(
        r.names,
        [
            "image.X",
            "image.Y",
            "image.Z",
            "m2_image.X",
            "m2_image.Y",
            "m2_image.Z"
        ]
    );
    // sRGB to XYZ by hand: X = 0.412453 / 4 + 0.357580 / 2 + 0.180423, and so on.
    let xyz = [
        0.412453 * 0.25 + 0.357580 * 0.5 + 0.180423,
        0.212671 * 0.25 + 0.715160 * 0.5 + 0.072169,
        0.019334 * 0.25 + 0.119193 * 0.5 + 0.950227,
    ];
    for (c, e) in ["X", "Y", "Z"].iter().zip(xyz) {
        for (i, j) in [(0, 0), (4, 4), (8, 5)] {
            let m1 = r.at(&format!("image.{c}"), i, j);
            let m2 = r.at(&format!("m2_image.{c}"), i, j);
            assert!((m1 - e).abs() < 1e-6 * e, "{c}: {m1} against {e}");
            assert!(
                (m2 - e * e).abs() < 2e-6 * e * e,
                "m2 {c}: {m2} against {}",
                e * e
            );
        }
    }
}

/// A grey light of radiance 2 covers x >= 0, the right half of the centre column: each
/// sample there sees 2 or 0, half of them 2, so the variance of the samples is 1.
#[test]
fn second_minus_first_moment_squared_is_the_sample_variance() {
    let integrator =
        r#"<integrator type="moment"><integrator type="path" name="image"/></integrator>"#;
    let light = r#"<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="2"/></emitter>
        <transform name="to_world"><scale value="10"/><translate x="10"/></transform></shape>"#;
    let spp = 256;
    let r = render(&load(integrator, spp, light));
    let n = spp as f64;
    let mut mean_var = 0.0;
    for j in 0..N {
        let (m1, m2) = (r.at("image.Y", 4, j), r.at("m2_image.Y", 4, j));
        let var = m2 - m1 * m1;
        // The nested integrator's own samples: the film's variance of the mean of the
        // green channel (the radiance is grey, so Y is green), s² / n with the unbiased
        // s², is (m2 - m1²) / (n - 1).
        let film = r.image.variance[(j * N + 4) as usize].y as f64;
        assert!(
            (var - (n - 1.0) * film).abs() < 1e-4,
            "row {j}: m2 - m1² = {var}, the samples' variance (n - 1) var = {}",
            (n - 1.0) * film
        );
        mean_var += var / N as f64;
    }
    // Bernoulli: 2² · p (1 - p) with p = 1/2, up to the sampler's stratification.
    assert!((mean_var - 1.0).abs() < 0.03, "{mean_var}");
    // Away from the edge the samples agree: no variance.
    assert!(r.at("m2_image.Y", 6, 4) - r.at("image.Y", 6, 4).powi(2) < 1e-5);
}

/// The channel names and their order for nested integrators, as Mitsuba 3.9.1
/// (scalar_rgb) lists them after R, G, B: each integrator loaded in the venv with
/// `mi.load_string`, rendered, and its film's `bitmap().struct_()` names printed.
#[test]
fn channel_names_and_order_are_mitsubas() {
    let aovs = |inner: &str| {
        format!(
            r#"<integrator type="aov"><string name="aovs" value="nn:sh_normal, position:position, depth.y:depth"/>{inner}</integrator>"#
        )
    };
    let cases: [(String, &[&str]); 6] = [
        (
            aovs(r#"<integrator type="path" name="image"/>"#),
            &[
                "image.R", "image.G", "image.B", "image.A", "nn.X", "nn.Y", "nn.Z",
                "position.X", "position.Y", "position.Z", "depth.y.T",
            ],
        ),
        (
            r#"<integrator type="aov"><string name="aovs" value="a:albedo,d:depth,p:position,u:uv,g:geo_normal,s:sh_normal"/><integrator type="path" name="img"/></integrator>"#.into(),
            &[
                "img.R", "img.G", "img.B", "img.A", "a.R", "a.G", "a.B", "d.T", "p.X", "p.Y",
                "p.Z", "u.U", "u.V", "g.X", "g.Y", "g.Z", "s.X", "s.Y", "s.Z",
            ],
        ),
        (
            r#"<integrator type="aov"><string name="aovs" value="d:depth"/><integrator type="path"/></integrator>"#.into(),
            &["_arg_0.R", "_arg_0.G", "_arg_0.B", "_arg_0.A", "d.T"],
        ),
        (
            r#"<integrator type="moment"><integrator type="path"/></integrator>"#.into(),
            &["_arg_0.X", "_arg_0.Y", "_arg_0.Z", "m2__arg_0.X", "m2__arg_0.Y", "m2__arg_0.Z"],
        ),
        (
            r#"<integrator type="moment"><integrator type="aov" name="a"><string name="aovs" value="dd:depth"/><integrator type="path" name="p"/></integrator></integrator>"#.into(),
            &[
                "a.p.R", "a.p.G", "a.p.B", "a.p.A", "a.dd.T", "a.X", "a.Y", "a.Z", "m2_a.p.R",
                "m2_a.p.G", "m2_a.p.B", "m2_a.p.A", "m2_a.dd.T", "m2_a.X", "m2_a.Y", "m2_a.Z",
            ],
        ),
        (
            r#"<integrator type="aov"><string name="aovs" value="dd:depth"/><integrator type="moment" name="m"><integrator type="path" name="p"/></integrator></integrator>"#.into(),
            &[
                "m.R", "m.G", "m.B", "m.A", "m.p.X", "m.p.Y", "m.p.Z", "m.m2_p.X", "m.m2_p.Y",
                "m.m2_p.Z", "dd.T",
            ],
        ),
    ];
    for (integrator, expected) in cases {
        let l = load(&integrator, 1, "");
        assert_eq!(
            weft_render::channel_names(&l.settings.channels),
            expected,
            "{integrator}"
        );
    }
    // A plain integrator adds none.
    assert!(
        load(r#"<integrator type="path"/>"#, 1, "")
            .settings
            .channels
            .is_empty()
    );
}

fn load_error(integrator: &str) -> String {
    let xml = format!(
        r#"<scene version="3.0.0">
{integrator}
</scene>"#
    );
    let e = load_str(
        &xml,
        "inline.xml",
        std::path::Path::new("."),
        &LoadOptions::default(),
    );
    match e {
        Ok(_) => panic!("{integrator} loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn types_weft_does_not_compute_and_bad_lists_are_refused_by_name() {
    let aov = |list: &str| {
        format!(
            r#"<integrator type="aov"><string name="aovs" value="{list}"/><integrator type="path"/></integrator>"#
        )
    };
    for (list, expected) in [
        (
            "dd:depth, pi:prim_index",
            "inline.xml:2:24: 'aovs' of <integrator type=\"aov\">: the AOV type 'prim_index' of 'pi:prim_index': weft does not compute it: weft's primitives are its own triangles, not Mitsuba's (weft computes albedo, depth, position, uv, geo_normal, sh_normal)",
        ),
        (
            "x:dp_du",
            "the AOV type 'dp_du' of 'x:dp_du': weft does not compute it",
        ),
        (
            "x:duv_dx",
            "'duv_dx' of 'x:duv_dx': weft does not compute it",
        ),
        (
            "x:shape_index",
            "'shape_index' of 'x:shape_index': weft does not compute it",
        ),
        (
            "x:boundary_test",
            "'boundary_test' of 'x:boundary_test': weft does not compute it",
        ),
        (
            "x:dept",
            "the AOV type 'dept' of 'x:dept': it is not a Mitsuba 3 AOV type",
        ),
        ("depth", "'depth' is not a name:type pair"),
        (":depth", "':depth' is not a name:type pair"),
        ("a:b:depth", "'a:b:depth' is not a name:type pair"),
        (
            "d:depth,d:depth",
            "inline.xml:2:1: the integrator's channels name 'd.T' twice",
        ),
    ] {
        let e = load_error(&aov(list));
        assert!(e.contains(expected), "{list}: {e}");
    }
    let e = load_error(r#"<integrator type="aov"><integrator type="path"/></integrator>"#);
    assert!(e.contains("'aov' needs the string 'aovs'"), "{e}");
    let e = load_error(r#"<integrator type="moment"/>"#);
    assert!(e.contains("'moment' needs a nested integrator"), "{e}");
    let e = load_error(
        r#"<integrator type="moment"><integrator type="path"/><integrator type="direct"/></integrator>"#,
    );
    assert!(
        e.contains("weft renders one integrator nested in 'moment'"),
        "{e}"
    );
    let e = load_error(
        r#"<integrator type="moment"><integrator type="moment"><integrator type="path"/></integrator></integrator>"#,
    );
    assert!(e.contains("weft does not nest 'moment' in 'moment'"), "{e}");
}

/// The plane of the first test as an instance of a group, moved to z = -1 and turned a
/// quarter about z: the AOVs see the world-space hit (instances carry hits out).
#[test]
fn aovs_of_an_instance_are_in_world_space() {
    let instanced = r#"<shape type="shapegroup" id="g"><shape type="rectangle">
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf>
        <transform name="to_world"><scale value="10"/></transform></shape></shape>
        <shape type="instance"><ref id="g"/><transform name="to_world">
        <rotate z="1" angle="90"/><translate z="-1"/></transform></shape>"#;
    let r = render(&load(ALL_AOVS, 256, instanced));
    for (i, j) in [(4, 4), (0, 0), (8, 2)] {
        // The ray to (5 s(i), -5 s(j), 0) goes on to z = -1: 6/5 as far.
        let (x, y) = (6.0 * s(i), -6.0 * s(j));
        let close = |name: &str, expected: f64, tol: f64| {
            let v = r.at(name, i, j);
            assert!(
                (v - expected).abs() < tol,
                "pixel ({i}, {j}) {name}: {v}, expected {expected}"
            );
        };
        close("p.X", x, 6e-3);
        close("p.Y", y, 6e-3);
        close("p.Z", -1.0, 1e-5);
        close("n.Z", 1.0, 1e-6);
        close("g.Z", 1.0, 1e-6);
        close("a.B", 0.6, 1e-6);
        // Turned a quarter about z: the world point (x, y) is the group point
        // (gx, gy) = (y, -x), whose uv is Mitsuba's rectangle's ((gx / 10 + 1) / 2,
        // (gy / 10 + 1) / 2).
        close("u.U", (y / 10.0 + 1.0) / 2.0, 3e-4);
        close("u.V", (-x / 10.0 + 1.0) / 2.0, 3e-4);
    }
    // Depth at the centre: (6 - 0.01) times the centre pixel's mean of
    // sqrt(1 + sx² + sy²), 1 + (1/9)² / 3 to second order (the midpoint sum of the first
    // test gives the same to 1e-5).
    let d = r.at("d.T", 4, 4);
    assert!((d - 5.99 * 1.004115).abs() < 2e-3, "{d}");
}
