//! Scenes for benchmarks and examples: the Cornell box and a large mesh, and the process's
//! memory figures. Public on purpose (the benches, examples and the CLI's figures use
//! it), as a module so that its names stay out of the crate's root.

use glam::{Affine3A, Vec3};

use crate::Rgb;
use crate::camera::Camera;
use crate::light::{Emission, Light};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::scene::{Scene, SceneBuilder, SceneError};

/// The classic Cornell box: five diffuse walls (red left, green right), a short and a
/// tall box, one square area light under the ceiling. The box spans [-1, 1]^3, z up,
/// open towards -y where the camera is.
pub fn cornell_box() -> Result<Scene, SceneError> {
    let mut b = SceneBuilder::new();
    let white = b.material(Material::diffuse(Rgb::new(0.73, 0.73, 0.73)));
    let red = b.material(Material::diffuse(Rgb::new(0.65, 0.05, 0.05)));
    let green = b.material(Material::diffuse(Rgb::new(0.12, 0.45, 0.15)));
    let black = b.material(Material::Black);
    let wall = |xf: Affine3A| Mesh::rectangle(2.0, 2.0).transformed(xf);
    use std::f32::consts::FRAC_PI_2;
    // Floor (facing +z), ceiling (facing -z), back wall (facing -y).
    b.object(wall(Affine3A::from_translation(-Vec3::Z)), white);
    b.object(
        wall(Affine3A::from_translation(Vec3::Z) * Affine3A::from_rotation_x(std::f32::consts::PI)),
        white,
    );
    b.object(
        wall(Affine3A::from_translation(Vec3::Y) * Affine3A::from_rotation_x(FRAC_PI_2)),
        white,
    );
    // Left wall (facing +x), right wall (facing -x).
    b.object(
        wall(Affine3A::from_translation(-Vec3::X) * Affine3A::from_rotation_y(FRAC_PI_2)),
        red,
    );
    b.object(
        wall(Affine3A::from_translation(Vec3::X) * Affine3A::from_rotation_y(-FRAC_PI_2)),
        green,
    );
    // Short box and tall box.
    let short = Affine3A::from_translation(Vec3::new(0.33, -0.3, -0.7))
        * Affine3A::from_rotation_z(-0.3)
        * Affine3A::from_scale(Vec3::new(0.6, 0.6, 0.6));
    b.object(Mesh::cube(1.0).transformed(short), white);
    let tall = Affine3A::from_translation(Vec3::new(-0.35, 0.3, -0.4))
        * Affine3A::from_rotation_z(0.3)
        * Affine3A::from_scale(Vec3::new(0.6, 0.6, 1.2));
    b.object(Mesh::cube(1.0).transformed(tall), white);
    // The light, just under the ceiling, facing down.
    b.emitter(
        Mesh::rectangle(0.5, 0.4).transformed(
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 0.999))
                * Affine3A::from_rotation_x(std::f32::consts::PI),
        ),
        black,
        Emission {
            radiance: Rgb::new(17.0, 12.0, 4.0),
            two_sided: false,
        },
    );
    b.camera(Camera::perspective(
        Vec3::new(0.0, -3.9, 0.0),
        Vec3::ZERO,
        Vec3::Z,
        38.0,
    ));
    b.build()
}

/// A UV sphere of about `triangles` triangles (diffuse) under a constant environment,
/// seen whole by the camera: for BVH build and traversal figures.
pub fn big_mesh(triangles: usize) -> Result<Scene, SceneError> {
    let rings = ((triangles as f64 / 4.0).sqrt().max(2.0)) as u32;
    let mut b = SceneBuilder::new();
    let grey = b.material(Material::diffuse(Rgb::splat(0.5)));
    b.object(Mesh::uv_sphere(1.0, 2 * rings, rings), grey);
    b.light(Light::ConstantEnv { radiance: Rgb::ONE });
    b.camera(Camera::perspective(
        Vec3::new(0.0, -3.5, 0.5),
        Vec3::ZERO,
        Vec3::Z,
        40.0,
    ));
    b.build()
}

/// The wavy sheet of `scripts/bench-vs-mitsuba.sh`: an `n` x `n` vertex grid over
/// [-1.5, 1.5]^2 with z = 0.08 sin 9x cos 7y + 0.05 sin 23(x + y/2), 2 (n - 1)^2 flat
/// triangles (n = 708: 999,698).
pub fn wavy_sheet_mesh(n: u32) -> Mesh {
    let n = n.max(2);
    let mut m = Mesh::default();
    for i in 0..n {
        for j in 0..n {
            let x = -1.5 + 3.0 * j as f32 / (n - 1) as f32;
            let y = -1.5 + 3.0 * i as f32 / (n - 1) as f32;
            let z = 0.08 * (9.0 * x).sin() * (7.0 * y).cos() + 0.05 * (23.0 * (x + 0.5 * y)).sin();
            m.positions.push(Vec3::new(x, y, z));
        }
    }
    let at = |i: u32, j: u32| i * n + j;
    for (a, b, c) in [(0, 1, 3), (0, 3, 2)] {
        for i in 0..n - 1 {
            for j in 0..n - 1 {
                let corner = [at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)];
                m.indices.push([corner[a], corner[b], corner[c]]);
            }
        }
    }
    m
}

/// The benchmark's sheet scene: [`wavy_sheet_mesh`] (diffuse) under a constant
/// environment, seen from (0, -2.2, 1.6) as in the script: for BVH build and traversal
/// figures on a large mesh.
pub fn wavy_sheet(n: u32) -> Result<Scene, SceneError> {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::new(0.6, 0.5, 0.4)));
    b.object(wavy_sheet_mesh(n), m);
    b.light(Light::ConstantEnv {
        radiance: Rgb::new(0.3, 0.35, 0.4),
    });
    b.camera(Camera::perspective(
        Vec3::new(0.0, -2.2, 1.6),
        Vec3::ZERO,
        Vec3::Z,
        45.0,
    ));
    b.build()
}

/// Peak resident memory of this process in bytes (Linux `VmHWM`), if known.
pub fn peak_memory_bytes() -> Option<u64> {
    read_status_kib("VmHWM:").map(|k| k * 1024)
}

/// Current resident memory of this process in bytes (Linux `VmRSS`), if known.
pub fn resident_memory_bytes() -> Option<u64> {
    read_status_kib("VmRSS:").map(|k| k * 1024)
}

fn read_status_kib(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    line[key.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}
