//! The weave rendered (weave spec section 11, checks 13 to 16): the close-up's period and
//! diagonal in the spectrum, its mean against the unwoven fabric, the far view bit for
//! bit, and the see-through furnace and shadows.

mod common;

use glam::{Affine3A, Vec3};
use weft_bsdf::weave::{ShadowMode, TwillDirection, WeaveMatrix, WeaveParams, WovenCloth};
use weft_bsdf::{Cloth, Fabric, FabricParams, Rgb, directional_albedo, preset};
use weft_render::{
    Camera, Emission, Filter, Image, Light, Material, Mesh, Projection, RenderSettings, Scene,
    SceneBuilder, Strategy, render,
};

use common::image_bits;

/// Check 13's fabric: linen-plain with a red warp and a blue weft.
fn red_blue_linen() -> FabricParams {
    let mut p = preset("linen-plain").unwrap();
    p.threads[0].albedo = Rgb::new(0.8, 0.05, 0.05);
    p.threads[1].albedo = Rgb::new(0.05, 0.05, 0.8);
    p
}

/// The unit quad z = 0 with uv = (x, y), `material` on it, an orthographic camera looking
/// down -z at exactly the quad from `camera_z`, and `lights`.
fn quad_scene(material: Material, camera_z: f32, lights: Vec<Light>) -> Scene {
    let mut b = SceneBuilder::new();
    let m = b.material(material);
    b.object(
        Mesh::rectangle(1.0, 1.0).transformed(Affine3A::from_translation(Vec3::new(0.5, 0.5, 0.0))),
        m,
    );
    for l in lights {
        b.light(l);
    }
    b.camera(Camera::look_at(
        Vec3::new(0.5, 0.5, camera_z),
        Vec3::new(0.5, 0.5, 0.0),
        Vec3::Y,
        Projection::Orthographic { height: 1.0 },
    ));
    b.build().unwrap()
}

fn settings(resolution: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        resolution: (resolution, resolution),
        spp,
        seed: 11,
        strategy: Strategy::Mis,
        filter: Filter::Box { radius: 0.5 },
        ..Default::default()
    }
}

/// Check 13's close-up (`weave` None: the same fabric without `[weave]`).
fn close_up(weave: Option<&WeaveParams>, resolution: u32, spp: u32) -> Image {
    let p = red_blue_linen();
    let material = match weave {
        Some(w) => Material::woven_cloth(WovenCloth::new(&p, &p, Some(w), Rgb::ZERO, 0.0).unwrap()),
        None => Material::cloth(Cloth::new(Fabric::new(p).unwrap())),
    };
    let light = Light::Directional {
        direction: Vec3::new(0.3, 0.2, 0.93).normalize(),
        irradiance: Rgb::splat(3.0),
    };
    let scene = quad_scene(material, 1.0, vec![light]);
    let (img, stats) = render(&scene, &settings(resolution, spp), &|_, _| {}).unwrap();
    assert_eq!(stats.dropped, 0);
    img
}

fn twill_2_1_z() -> WeaveParams {
    WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        48.0,
        24.0,
    )
}

/// |DFT|^2 of `a` (n x n, indexed [v][u]) at every (k_u, k_v), k in 0..n, by rows then
/// columns.
fn power_spectrum(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = a.len();
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|k| {
            let t = -2.0 * std::f64::consts::PI * k as f64 / n as f64;
            (t.cos(), t.sin())
        })
        .unzip();
    // Along u for each row v.
    let mut rows = vec![vec![(0.0, 0.0); n]; n];
    for (v, row) in a.iter().enumerate() {
        for ku in 0..n {
            let (mut re, mut im) = (0.0, 0.0);
            for (u, x) in row.iter().enumerate() {
                let k = (ku * u) % n;
                re += x * cos[k];
                im += x * sin[k];
            }
            rows[v][ku] = (re, im);
        }
    }
    let mut power = vec![vec![0.0; n]; n];
    for ku in 0..n {
        for kv in 0..n {
            let (mut re, mut im) = (0.0, 0.0);
            for (v, row) in rows.iter().enumerate() {
                let k = (kv * v) % n;
                let (a, b) = row[ku];
                re += a * cos[k] - b * sin[k];
                im += a * sin[k] + b * cos[k];
            }
            power[kv][ku] = re * re + im * im;
        }
    }
    power
}

/// Check 13: the rendered close-up's red channel has its power on the repeat lattice
/// (8 m, 16 n), and its diagonal peak where the z twill puts it.
#[test]
fn close_up_shows_the_repeat_and_the_twill_diagonal() {
    let n = 256usize;
    // 16 spp rather than the spec's 64, for CI time: the footprint is then 0.023 cell,
    // still one node (the point model).
    let img = close_up(Some(&twill_2_1_z()), n as u32, 16);
    // Red as [v][u]: image row 0 is the top, v = 1.
    let mut red: Vec<Vec<f64>> = (0..n)
        .map(|v| {
            let row = n - 1 - v;
            (0..n)
                .map(|u| f64::from(img.pixels[row * n + u].x))
                .collect()
        })
        .collect();
    let mean = red.iter().flatten().sum::<f64>() / (n * n) as f64;
    for x in red.iter_mut().flatten() {
        *x -= mean;
    }
    let p = power_spectrum(&red);
    let at =
        |ku: i64, kv: i64| p[kv.rem_euclid(n as i64) as usize][ku.rem_euclid(n as i64) as usize];
    let (mut on, mut total, mut off) = (0.0, 0.0, Vec::new());
    for (kv, row) in p.iter().enumerate() {
        for (ku, &x) in row.iter().enumerate() {
            total += x;
            if ku % 8 == 0 && kv % 16 == 0 {
                on += x;
            } else {
                off.push(x);
            }
        }
    }
    off.sort_by(f64::total_cmp);
    let median = off[off.len() / 2];
    let diagonal = at(8, -16) + at(-8, 16);
    let mirror = at(8, 16) + at(-8, -16);
    eprintln!(
        "on the lattice {:.4}, diagonal / mirror {:.3e}, diagonal / median off {:.3e}",
        on / total,
        diagonal / mirror,
        diagonal / 2.0 / median
    );
    assert!(
        on / total >= 0.98,
        "only {} of the power on the lattice",
        on / total
    );
    assert!(
        diagonal >= 100.0 * mirror,
        "diagonal {diagonal:e}, its mirror {mirror:e}"
    );
    assert!(
        diagonal / 2.0 >= 100.0 * median,
        "diagonal {diagonal:e}, median off the lattice {median:e}"
    );
}

/// Check 14: the close-up's mean is the unwoven fabric's (the averaging identity and the
/// preserved mean, weave spec 4.4 and 5.5).
#[test]
fn close_up_mean_is_the_far_field() {
    let n = 128;
    let woven = close_up(Some(&twill_2_1_z()), n, 4);
    let far = close_up(None, n, 4);
    let (m, se, f) = (woven.mean(), woven.mean_standard_error(), far.mean());
    eprintln!("woven mean {m:?} (se {se:?}), unwoven {f:?}");
    for c in 0..3 {
        let err = (m[c] - f[c]).abs();
        assert!(
            err <= 5e-3 * f[c],
            "channel {c}: {} against {} (0.5% is {})",
            m[c],
            f[c],
            5e-3 * f[c]
        );
        assert!(
            err <= 4.0 * se[c],
            "channel {c}: {} against {}, 4 standard errors {}",
            m[c],
            f[c],
            4.0 * se[c]
        );
    }
}

/// Check 15: seen from afar (a pixel spans 6 x 12 cells, beyond the 3 x 3 repeat), the
/// woven fabric renders bit for bit as the fabric without a weave.
#[test]
fn far_view_is_bit_identical_to_the_unwoven_fabric() {
    let woven = close_up(Some(&twill_2_1_z()), 4, 1);
    let far = close_up(None, 4, 1);
    assert_eq!(image_bits(&woven), image_bits(&far));
}

/// Linen-plain on plain weave with a white transmission and a black gap, at `density`
/// threads per unit both ways.
fn see_through(density: f64, shadows: ShadowMode) -> (WovenCloth, FabricParams) {
    let mut p = preset("linen-plain").unwrap();
    p.gap = Rgb::ZERO;
    let mut w = WeaveParams::new(WeaveMatrix::plain(), density, density);
    w.shadows = shadows;
    (WovenCloth::new(&p, &p, Some(&w), Rgb::ONE, 0.0).unwrap(), p)
}

/// Check 16, the furnace: in a constant environment of radiance 1 on both sides, the
/// image of the sheet seen head-on is rho_far(n) + tau_far(n), close up and from afar.
#[test]
fn see_through_furnace() {
    for (density, label) in [(24.0, "close-up"), (2400.0, "far view")] {
        let (cloth, p) = see_through(density, ShadowMode::Averaged);
        let rho = directional_albedo(&Fabric::new(p).unwrap(), Vec3::Z, (128, 256));
        let tau = cloth.transmittance(
            &weft_bsdf::weave::Footprint {
                duv: None,
                ..weft_bsdf::weave::Footprint::point(0.0, 0.0)
            },
            Vec3::Z,
        );
        assert!(tau > 0.0, "linen-plain has gaps");
        let scene = quad_scene(
            Material::woven_cloth(cloth),
            1.0,
            vec![Light::ConstantEnv { radiance: Rgb::ONE }],
        );
        let (mean, se) = common::render_mean(&scene, &settings(32, 64));
        let expected = (rho.value + Rgb::splat(tau)).to_array().map(f64::from);
        let tol: [f64; 3] =
            std::array::from_fn(|c| 4.0 * se[c] + f64::from(rho.error.to_array()[c]));
        for c in 0..3 {
            assert!(
                (mean[c] - expected[c]).abs() <= tol[c],
                "{label}: channel {c}: mean {} expected {} (rho {:?}, tau {tau}), tolerance {}",
                mean[c],
                expected[c],
                rho.value,
                tol[c]
            );
        }
        eprintln!("{label}: mean {mean:?} expected {expected:?} se {se:?}");
    }
}

/// Check 16, the shadows: a diffuse floor under the sheet, lit straight from above by a
/// directional light, gets the same mean irradiance with resolved as with averaged
/// shadows (the resolved shadow is the gap pattern, the averaged one its mean).
#[test]
fn resolved_and_averaged_shadows_have_the_same_mean() {
    let floor_image = |shadows| {
        let (cloth, _) = see_through(24.0, shadows);
        let mut b = SceneBuilder::new();
        let sheet = b.material(Material::woven_cloth(cloth));
        b.object(
            Mesh::rectangle(1.0, 1.0)
                .transformed(Affine3A::from_translation(Vec3::new(0.5, 0.5, 1.0))),
            sheet,
        );
        let floor = b.material(Material::diffuse(Rgb::splat(0.5)));
        b.object(
            Mesh::rectangle(3.0, 3.0)
                .transformed(Affine3A::from_translation(Vec3::new(0.5, 0.5, 0.0))),
            floor,
        );
        b.light(Light::Directional {
            direction: Vec3::Z,
            irradiance: Rgb::splat(std::f32::consts::PI),
        });
        // Between floor and sheet, looking down at the floor under the sheet.
        b.camera(Camera::look_at(
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::Y,
            Projection::Orthographic { height: 1.0 },
        ));
        let scene = b.build().unwrap();
        let s = RenderSettings {
            max_depth: 1,
            ..settings(48, 16)
        };
        common::render_mean(&scene, &s)
    };
    let (averaged, se_a) = floor_image(ShadowMode::Averaged);
    let (resolved, se_r) = floor_image(ShadowMode::Resolved);
    eprintln!("averaged {averaged:?} (se {se_a:?}), resolved {resolved:?} (se {se_r:?})");
    for c in 0..3 {
        let se = (se_a[c].powi(2) + se_r[c].powi(2)).sqrt();
        assert!(averaged[c] > 0.0 && averaged[c] < 0.5, "{averaged:?}");
        assert!(
            (averaged[c] - resolved[c]).abs() <= 4.0 * se + 1e-6,
            "channel {c}: averaged {} resolved {} (4 standard errors {})",
            averaged[c],
            resolved[c],
            4.0 * se
        );
    }
    // The resolved shadow is a pattern: noisy where the averaged one is not.
    assert!(se_r[0] > 10.0 * se_a[0], "{se_r:?} {se_a:?}");
}

/// Check 13's negative control: the s twill puts the diagonal peak on the mirror.
#[test]
fn an_s_twill_moves_the_diagonal_peak() {
    let n = 128usize;
    let s = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::S).unwrap(),
        48.0,
        24.0,
    );
    for (w, z) in [(twill_2_1_z(), true), (s, false)] {
        let img = close_up(Some(&w), n as u32, 4);
        let red: Vec<Vec<f64>> = (0..n)
            .map(|v| {
                (0..n)
                    .map(|u| f64::from(img.pixels[(n - 1 - v) * n + u].x))
                    .collect()
            })
            .collect();
        let p = power_spectrum(&red);
        let at = |ku: i64, kv: i64| {
            p[kv.rem_euclid(n as i64) as usize][ku.rem_euclid(n as i64) as usize]
        };
        let (diagonal, mirror) = (at(8, -16) + at(-8, 16), at(8, 16) + at(-8, -16));
        if z {
            assert!(diagonal > 100.0 * mirror, "z: {diagonal:e} {mirror:e}");
        } else {
            assert!(mirror > 100.0 * diagonal, "s: {diagonal:e} {mirror:e}");
        }
    }
}

/// A woven scene renders bit for bit alike on one thread and on two.
#[test]
fn woven_renders_do_not_depend_on_the_thread_count() {
    let (cloth, _) = see_through(24.0, ShadowMode::Resolved);
    let scene = quad_scene(
        Material::woven_cloth(cloth),
        1.0,
        vec![
            Light::ConstantEnv {
                radiance: Rgb::splat(0.5),
            },
            Light::Directional {
                direction: Vec3::new(0.3, 0.2, 0.93).normalize(),
                irradiance: Rgb::splat(3.0),
            },
        ],
    );
    let run = |threads| {
        let s = RenderSettings {
            threads: Some(threads),
            ..settings(24, 4)
        };
        image_bits(&render(&scene, &s, &|_, _| {}).unwrap().0)
    };
    assert_eq!(run(1), run(2));
}

/// MIS through the gaps: a see-through linen sheet 1 above a white floor, an area light
/// 0.6 above the sheet. Light the floor reflects up through a gap onto the light is found
/// by the path after a crossing, and weighed against light sampling at the vertex before
/// the crossing (the floor), whose shadow ray crosses the same gap; weighed at the
/// crossing instead (the light's density there is about (1.6 / 0.6)^2 times the floor's),
/// the weights of the two strategies would not sum to one. The MIS render's mean agrees
/// with the light-only render's (4 sigma of the difference; with the crossing's point in
/// the weight, MIS was 0.359 against 0.343 in red, more than twice the tolerance).
#[test]
fn mis_across_a_gap_weighs_against_the_vertex_before_it() {
    let (cloth, _) = see_through(24.0, ShadowMode::Averaged);
    let mut b = SceneBuilder::new();
    let sheet = b.material(Material::woven_cloth(cloth));
    b.object(Mesh::rectangle(2.0, 2.0), sheet);
    let floor = b.material(Material::diffuse(Rgb::splat(0.9)));
    b.object(
        Mesh::rectangle(6.0, 6.0)
            .transformed(Affine3A::from_translation(Vec3::new(0.0, 0.0, -1.0))),
        floor,
    );
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(2.0, 2.0).transformed(
            Affine3A::from_translation(Vec3::new(1.2, 1.2, 0.6))
                * Affine3A::from_rotation_x(std::f32::consts::PI),
        ),
        black,
        Emission {
            radiance: Rgb::splat(10.0),
            two_sided: false,
        },
    );
    b.camera(Camera::perspective(
        Vec3::new(0.0, -0.5, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        50.0,
    ));
    let scene = b.build().unwrap();
    let run = |strategy| {
        let s = RenderSettings {
            max_depth: 4,
            strategy,
            ..settings(24, 256)
        };
        common::render_mean(&scene, &s)
    };
    let (m_mis, se_mis) = run(Strategy::Mis);
    let (m_light, se_light) = run(Strategy::LightOnly);
    eprintln!("MIS {m_mis:.5?} se {se_mis:?}, light {m_light:.5?} se {se_light:?}");
    for c in 0..3 {
        let tol = 4.0 * (se_mis[c].powi(2) + se_light[c].powi(2)).sqrt();
        assert!(
            (m_mis[c] - m_light[c]).abs() <= tol,
            "channel {c}: MIS {} light-only {} differ by more than {tol}",
            m_mis[c],
            m_light[c]
        );
    }
}
