//! MIS consistency on a cloth scene: BSDF-only, light-only and MIS renders agree in mean
//! within their standard errors (4 sigma of the difference), and MIS has the lowest
//! variance. The scene has a small bright light (bad for BSDF sampling) and a large one
//! close to the surface (bad for light sampling by area), so that each single strategy has a
//! weakness MIS covers.

mod common;

use common::render_mean;
use glam::{Affine3A, Vec3};
use weft_bsdf::{Cloth, Fabric};
use weft_render::{
    Camera, Emission, Filter, Light, Material, Mesh, RenderSettings, Rgb, Scene, SceneBuilder,
    Strategy,
};

fn scene() -> Scene {
    let mut b = SceneBuilder::new();
    let cloth = b.material(Material::cloth(Cloth::new(
        Fabric::preset("linen-plain").unwrap(),
    )));
    b.object(Mesh::drape(2.0, 0.5, 32), cloth);
    let black = b.material(Material::Black);
    // Small, bright, close light.
    b.emitter(
        Mesh::rectangle(0.1, 0.1).transformed(
            Affine3A::from_translation(Vec3::new(0.5, 0.0, 1.2))
                * Affine3A::from_rotation_x(std::f32::consts::PI),
        ),
        black,
        Emission {
            radiance: Rgb::splat(300.0),
            two_sided: false,
        },
    );
    // Large, dim ceiling light close above the cloth.
    b.emitter(
        Mesh::rectangle(8.0, 8.0).transformed(
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 1.3))
                * Affine3A::from_rotation_x(std::f32::consts::PI),
        ),
        black,
        Emission {
            radiance: Rgb::splat(1.0),
            two_sided: true,
        },
    );
    b.light(Light::ConstantEnv {
        radiance: Rgb::splat(0.2),
    });
    b.camera(Camera::perspective(
        Vec3::new(0.0, -3.0, 1.1),
        Vec3::ZERO,
        Vec3::Z,
        40.0,
    ));
    b.build().unwrap()
}

#[test]
fn strategies_agree_and_mis_has_lowest_variance() {
    let s = scene();
    let run = |strategy| {
        let settings = RenderSettings {
            resolution: (24, 16),
            spp: 64,
            seed: 11,
            max_depth: 3,
            rr_depth: 10,
            strategy,
            filter: Filter::Box { radius: 0.5 },
            ..Default::default()
        };
        render_mean(&s, &settings)
    };
    let (m_mis, se_mis) = run(Strategy::Mis);
    let (m_bsdf, se_bsdf) = run(Strategy::BsdfOnly);
    let (m_light, se_light) = run(Strategy::LightOnly);
    eprintln!("MIS   {m_mis:.5?} se {se_mis:?}");
    eprintln!("BSDF  {m_bsdf:.5?} se {se_bsdf:?}");
    eprintln!("light {m_light:.5?} se {se_light:?}");
    for c in 0..3 {
        for (name, m, se) in [("BSDF", m_bsdf, se_bsdf), ("light", m_light, se_light)] {
            let tol = 4.0 * (se[c] * se[c] + se_mis[c] * se_mis[c]).sqrt();
            assert!(
                (m[c] - m_mis[c]).abs() <= tol,
                "channel {c}: {name}-only mean {} vs MIS {} differ by more than {tol}",
                m[c],
                m_mis[c]
            );
        }
        assert!(
            se_mis[c] < se_bsdf[c] && se_mis[c] < se_light[c],
            "channel {c}: MIS standard error {} is not the lowest (BSDF {}, light {})",
            se_mis[c],
            se_bsdf[c],
            se_light[c]
        );
    }
}
