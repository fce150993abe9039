//! Check 18 of the weave spec (section 11): a woven quad and its mirror image render as
//! mirror images. Mirroring the uv map makes sigma_Y = -1 (weave spec 1.3); a renderer
//! that ignored it would put the across highlight on the wrong side of the warp and run
//! the weft's curve the wrong way. The matrix printed for the back face is checked by
//! weft-cli's `weave` test.

use glam::Vec3;
use weft_bsdf::weave::{TwillDirection, WeaveMatrix, WeaveParams, WovenCloth};
use weft_bsdf::{FabricParams, Rgb, preset};
use weft_render::{
    Camera, Filter, Image, Light, Material, Mesh, Projection, RenderSettings, SceneBuilder,
    Strategy, render,
};
use weft_stats::special::chi2_sf;

/// The quad [-1/2, 1/2]^2 (z = 0, facing +z) with uv = (x + 1/2, y + 1/2), or its mirror
/// x -> -x with each vertex keeping its uv (so uv = (1/2 - x, y + 1/2)) and the winding
/// reversed (so it still faces +z).
fn quad(mirrored: bool) -> Mesh {
    let mut m = Mesh::rectangle(1.0, 1.0);
    if mirrored {
        for p in &mut m.positions {
            p.x = -p.x;
        }
        for t in &mut m.indices {
            t.swap(1, 2);
        }
    }
    m
}

/// Check 18's scene: `p` as a 2/1 z twill on the quad, a perspective camera and a point
/// light off every axis; with `mirrored`, the quad, camera and light mirrored x -> -x.
fn render_quad(p: &FabricParams, mirrored: bool, resolution: u32, spp: u32) -> Image {
    let s = if mirrored { -1.0 } else { 1.0 };
    let w = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        12.0,
        12.0,
    );
    let cloth = WovenCloth::new(p, p, Some(&w), Rgb::ZERO, 0.0).unwrap();
    let mut b = SceneBuilder::new();
    let m = b.material(Material::woven_cloth(cloth));
    b.object(quad(mirrored), m);
    b.light(Light::Point {
        position: Vec3::new(0.45 * s, 0.3, 1.1),
        intensity: Rgb::splat(1.5),
    });
    b.camera(Camera::look_at(
        Vec3::new(0.3 * s, -0.55, 1.45),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y: 42f32.to_radians(),
            lens_radius: 0.0,
            focus_distance: 1.0,
        },
    ));
    let scene = b.build().unwrap();
    let settings = RenderSettings {
        resolution: (resolution, resolution),
        spp,
        seed: 18,
        strategy: Strategy::Mis,
        filter: Filter::Box { radius: 0.5 },
        ..Default::default()
    };
    let (img, stats) = render(&scene, &settings, &|_, _| {}).unwrap();
    assert_eq!(stats.dropped, 0);
    img
}

/// The per-pixel z-tests of `a` against `b` mirrored left-right, per channel, with a
/// Bonferroni correction at 1% over every pixel and channel with a variance: the
/// number of tests, the smallest p-value, and the tests that fail (pixels without any
/// variance in both images must be equal).
fn mirror_z_tests(a: &Image, b: &Image) -> (usize, f64, Vec<String>) {
    let (w, h) = (a.width as usize, a.height as usize);
    let mut tests = Vec::new();
    let mut failures = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let (i, j) = (y * w + x, y * w + (w - 1 - x));
            let (pa, pb) = (a.pixels[i].to_array(), b.pixels[j].to_array());
            let (va, vb) = (a.variance[i].to_array(), b.variance[j].to_array());
            for c in 0..3 {
                let var = f64::from(va[c]) + f64::from(vb[c]);
                let d = f64::from(pa[c]) - f64::from(pb[c]);
                if var > 0.0 {
                    tests.push((chi2_sf(d * d / var, 1.0), x, y, c, pa[c], pb[c]));
                } else if d.abs() > 1e-6 * f64::from(pa[c].abs().max(pb[c].abs())) {
                    failures.push(format!(
                        "pixel ({x}, {y}) channel {c}: {} against {} with no variance",
                        pa[c], pb[c]
                    ));
                }
            }
        }
    }
    let alpha = 0.01 / tests.len().max(1) as f64;
    let mut min_p = 1.0f64;
    for &(p, x, y, c, va, vb) in &tests {
        min_p = min_p.min(p);
        if p < alpha {
            failures.push(format!(
                "pixel ({x}, {y}) channel {c}: {va} against the mirror's {vb}, p = {p:.3e}"
            ));
        }
    }
    (tests.len(), min_p, failures)
}

#[test]
fn the_mirrored_quad_renders_as_the_mirror_image() {
    let (n, spp) = (128, 256);
    // Linen-plain: its tangent curves are antisymmetric (offsets -25, 25 degrees), so the
    // weft, whose curve a mirrored uv map reads backwards (sigma_Y = -1), is its own
    // mirror image.
    let linen = preset("linen-plain").unwrap();
    let first = render_quad(&linen, false, n, spp);
    let mirror = render_quad(&linen, true, n, spp);
    // The quad fills much of the view: not a trivial pass.
    let lit = first.pixels.iter().filter(|p| p.x > 0.0).count();
    assert!(
        lit > n as usize * n as usize / 3,
        "only {lit} pixels see the quad"
    );
    let (tests, min_p, failures) = mirror_z_tests(&first, &mirror);
    eprintln!(
        "check 18: {tests} z-tests, smallest p {min_p:.3e} (Bonferroni 1% threshold {:.3e}), {} failures",
        0.01 / tests as f64,
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {tests} tests fail, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );

    // Negative control: with a weft curve that is not antisymmetric (offsets -25, 5), the
    // weft read backwards is no longer its own mirror image, as the weft of a renderer
    // that ignored sigma_Y would not be: the same tests must see it, even on a quarter of
    // the pixels at a quarter of the samples (for CI time; at the full size 11701 of
    // 25224 tests fail).
    let mut lopsided = linen.clone();
    lopsided.threads[1].offsets = vec![-25.0, 5.0];
    let first = render_quad(&lopsided, false, n / 2, spp / 4);
    let mirror = render_quad(&lopsided, true, n / 2, spp / 4);
    let (_, min_p, failures) = mirror_z_tests(&first, &mirror);
    eprintln!(
        "negative control: {} failures, smallest p {min_p:.3e}",
        failures.len()
    );
    assert!(
        failures.len() > 20,
        "the z-tests do not see a weft curve that is not its mirror image ({} failures)",
        failures.len()
    );
}
