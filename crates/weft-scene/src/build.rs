//! From the element tree to a weft scene: one function per plugin kind.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use weft_bsdf::{Cloth, Fabric, FabricParams, FresnelMode, Quadrature};
use weft_render::ImageTexture;
use weft_render::MaterialId;
use weft_render::sky_image;
use weft_render::{
    Camera, Checkerboard, ClothMaterial, ConductorFresnel, Emission, EnvMap, Filter, Light,
    Material, Mesh, Output, Projection, RenderSettings, Rgb, RgbTexture as Texture, SceneBuilder,
};

use crate::error::{SceneFileError, expected_names};
use crate::inputs::Inputs;
use crate::props::{ColorSource, Props, degrees_to_radians};
use crate::xml::Element;

type R<T> = Result<T, SceneFileError>;

/// Plugin types weft reads, per kind.
pub const INTEGRATORS: &[&str] = &["path", "weft_debug"];
/// Sensor types.
pub const SENSORS: &[&str] = &["perspective", "thinlens", "orthographic"];
/// Shape types.
pub const SHAPES: &[&str] = &[
    "obj",
    "ply",
    "rectangle",
    "disk",
    "cube",
    "sphere",
    "cylinder",
    "weft_drape",
    "weft_cushion",
];
/// BSDF types.
pub const BSDFS: &[&str] = &[
    "diffuse",
    "twosided",
    "conductor",
    "roughconductor",
    "dielectric",
    "plastic",
    "microcylinder",
];
/// Emitter types.
pub const EMITTERS: &[&str] = &[
    "area",
    "point",
    "spot",
    "directional",
    "constant",
    "envmap",
    "weft_sky",
];
/// Texture types.
pub const TEXTURES: &[&str] = &["bitmap", "checkerboard"];
/// Samplers weft maps onto its independent sampler.
pub const SAMPLERS: &[&str] = &[
    "independent",
    "stratified",
    "multijitter",
    "orthogonal",
    "ldsampler",
];
/// Reconstruction filters.
pub const FILTERS: &[&str] = &[
    "box",
    "gaussian",
    "tent",
    "lanczos",
    "mitchell",
    "catmullrom",
];

/// Tessellation of the analytic shapes.
pub const DISK_SEGMENTS: u32 = 128;
/// Sphere tessellation (segments round the equator, rings pole to pole).
pub const SPHERE_SEGMENTS: (u32, u32) = (128, 64);
/// Cylinder tessellation round the axis.
pub const CYLINDER_SEGMENTS: u32 = 128;
/// Mitsuba's `max_depth = -1` (unbounded) becomes this many bounces.
pub const UNBOUNDED_DEPTH: u32 = 1024;

/// How the camera's field of view is given, kept so a new resolution can recompute it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// Diagonal.
    Diagonal,
    /// The smaller image axis.
    Smaller,
    /// The larger image axis.
    Larger,
}

/// The sensor as given, for [`crate::LoadedScene::set_resolution`].
#[derive(Clone, Copy, Debug)]
pub(crate) enum SensorSpec {
    Perspective {
        fov_deg: f32,
        axis: FovAxis,
        lens_radius: f32,
        focus_distance: f32,
    },
    Orthographic {
        half_width: f32,
    },
}

pub(crate) fn projection(spec: SensorSpec, (w, h): (u32, u32)) -> Projection {
    let aspect = w as f32 / h as f32;
    match spec {
        SensorSpec::Perspective {
            fov_deg,
            axis,
            lens_radius,
            focus_distance,
        } => {
            let fov_y = match axis {
                FovAxis::Y => fov_deg.to_radians(),
                FovAxis::X => 2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan(),
                FovAxis::Diagonal => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / (1.0 + aspect * aspect).sqrt())
                        .atan()
                }
                FovAxis::Smaller if w < h => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan()
                }
                FovAxis::Larger if w > h => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan()
                }
                FovAxis::Smaller | FovAxis::Larger => fov_deg.to_radians(),
            };
            Projection::Perspective {
                fov_y,
                lens_radius,
                focus_distance,
            }
        }
        SensorSpec::Orthographic { half_width } => Projection::Orthographic {
            height: 2.0 * half_width / aspect,
        },
    }
}

/// What the build produces.
pub(crate) struct Built {
    pub builder: SceneBuilder,
    pub settings: RenderSettings,
    pub warnings: Vec<String>,
    pub sensor: Option<SensorSpec>,
    /// The files read: those given to [`Build::run`], then meshes, images and fabrics.
    pub inputs: Inputs,
}

pub(crate) struct Build<'e> {
    ids: HashMap<String, &'e Element>,
    b: SceneBuilder,
    materials: HashMap<usize, MaterialId>,
    textures: HashMap<usize, Texture>,
    images: HashMap<(PathBuf, bool), Arc<ImageTexture>>,
    default_material: Option<MaterialId>,
    warnings: Vec<String>,
    settings: RenderSettings,
    sensor: Option<SensorSpec>,
    inputs: Inputs,
}

fn key(e: &Element) -> usize {
    e as *const Element as usize
}

fn plugin_type<'a>(e: &'a Element, valid: &[&str]) -> R<&'a str> {
    let kind = e.tag.as_str();
    e.check_attrs(&["type", "id", "name"])?;
    let a = e.require("type")?;
    if !valid.contains(&a.value.as_str()) {
        return Err(e.attr_error(
            a,
            format!(
                "unknown {kind} type '{}'{}",
                a.value,
                expected_names(&a.value, valid)
            ),
        ));
    }
    Ok(&a.value)
}

/// Gather every element with an id (refs excluded), rejecting duplicates.
fn collect_ids<'e>(e: &'e Element, ids: &mut HashMap<String, &'e Element>) -> R<()> {
    for c in &e.children {
        if c.tag != "ref" {
            if let Some(id) = c.attr("id") {
                if let Some(first) = ids.get(&id.value) {
                    return Err(c.attr_error(
                        id,
                        format!(
                            "id '{}' is already used at {}:{}",
                            id.value, first.file.name, first.pos
                        ),
                    ));
                }
                ids.insert(id.value.clone(), c);
            }
        }
        collect_ids(c, ids)?;
    }
    Ok(())
}

impl<'e> Build<'e> {
    /// Build the scene of `root`; `inputs` holds the files read so far (the XML files),
    /// to which the build adds every file it reads.
    pub fn run(root: &'e Element, inputs: Inputs) -> R<Built> {
        let mut ids = HashMap::new();
        collect_ids(root, &mut ids)?;
        let mut s = Build {
            ids,
            b: SceneBuilder::new(),
            materials: HashMap::new(),
            textures: HashMap::new(),
            images: HashMap::new(),
            default_material: None,
            warnings: Vec::new(),
            settings: RenderSettings {
                resolution: (768, 576),
                spp: 4,
                max_depth: UNBOUNDED_DEPTH,
                rr_depth: 4,
                filter: Filter::Gaussian {
                    radius: 2.0,
                    sigma: 0.5,
                },
                ..Default::default()
            },
            sensor: None,
            inputs,
        };
        let (mut integrator, mut sensor) = (None::<&Element>, None::<&Element>);
        for c in &root.children {
            match c.tag.as_str() {
                "integrator" => {
                    if let Some(first) = integrator {
                        return Err(c.error(format!(
                            "a second <integrator> (the first is at line {})",
                            first.pos.line
                        )));
                    }
                    integrator = Some(c);
                    s.integrator(c)?;
                }
                "sensor" => {
                    if let Some(first) = sensor {
                        return Err(c.error(format!(
                            "a second <sensor> (the first is at line {}); weft renders one camera",
                            first.pos.line
                        )));
                    }
                    sensor = Some(c);
                    s.sensor(c)?;
                }
                "shape" => s.shape(c)?,
                "emitter" => {
                    let light = s.emitter(c)?;
                    match light {
                        Some(l) => {
                            s.b.light(l);
                        }
                        // An area emitter with an id is declared for shapes to reference.
                        None if c.attr("id").is_some() => {}
                        None => {
                            return Err(c.error(
                                "an area emitter must be nested in a <shape> (or given an id for shapes to reference)",
                            ));
                        }
                    }
                }
                "bsdf" => {
                    s.material(c)?;
                }
                "texture" => {
                    s.texture(c)?;
                }
                other => {
                    let top = [
                        "integrator",
                        "sensor",
                        "shape",
                        "emitter",
                        "bsdf",
                        "texture",
                        "include",
                        "default",
                    ];
                    return Err(c.error(format!(
                        "unexpected element <{other}> in <scene>{}",
                        expected_names(other, &top)
                    )));
                }
            }
        }
        if sensor.is_none() {
            s.warnings.push(format!(
                "{}: the scene has no <sensor>; using weft's default camera",
                root.file.name
            ));
        }
        Ok(Built {
            builder: s.b,
            settings: s.settings,
            warnings: s.warnings,
            sensor: s.sensor,
            inputs: s.inputs,
        })
    }

    fn props(&self, e: &'e Element) -> R<Props<'e>> {
        Props::new(e, &self.ids)
    }

    fn integrator(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, INTEGRATORS)?;
        let p = self.props(e)?;
        let depth = |name: &'static str, default: i64| -> R<u32> {
            let d = p.int_opt(name)?.unwrap_or(default);
            if d == -1 {
                return Ok(UNBOUNDED_DEPTH);
            }
            if !(1..=UNBOUNDED_DEPTH as i64).contains(&d) {
                return Err(p.error(
                    name,
                    format!("expected -1 (unbounded) or 1 ..= {UNBOUNDED_DEPTH}, got {d}"),
                ));
            }
            // Mitsuba counts the camera segment; weft counts bounces.
            Ok(d as u32 - 1)
        };
        match ty {
            "path" => {
                self.settings.max_depth = depth("max_depth", -1)?;
                self.settings.rr_depth = depth("rr_depth", 5)?;
                self.settings.output = Output::Radiance;
            }
            _ => {
                let out = p.choice("output", "albedo", &["albedo", "normal", "thread", "uv"])?;
                self.settings.output = match out.as_str() {
                    "albedo" => Output::Albedo,
                    "normal" => Output::Normal,
                    "thread" => Output::ThreadDirection,
                    _ => Output::Uv,
                };
            }
        }
        p.finish()
    }

    fn sensor(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SENSORS)?;
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        // Film and sampler first: the field of view depends on the image's aspect.
        if let Some(film) = p.object("film")? {
            self.film(film)?;
        }
        if let Some(sampler) = p.object("sampler")? {
            self.sampler(sampler)?;
        }
        // Mitsuba's defaults are 1e-2 and 1e4; weft clips only where the file asks, so a
        // scene without them renders like the same scene built in code.
        let near = p.float_in("near_clip", 0.0, 0.0, f32::INFINITY, false)?;
        let far = p.float_in("far_clip", f32::INFINITY, 0.0, f32::INFINITY, false)?;
        if far <= near {
            return Err(p.error(
                "far_clip",
                format!("expected far_clip > near_clip, got {far} and {near}"),
            ));
        }
        let spec = match ty {
            "orthographic" => SensorSpec::Orthographic {
                half_width: Vec3::from(to_world.matrix3.x_axis).length(),
            },
            _ => {
                let fov = p.float_in("fov", 39.597_755, 0.0, 180.0, true)?;
                if fov >= 180.0 {
                    return Err(p.error("fov", "expected a field of view below 180 degrees"));
                }
                let axis = match p
                    .choice(
                        "fov_axis",
                        "x",
                        &["x", "y", "diagonal", "smaller", "larger"],
                    )?
                    .as_str()
                {
                    "x" => FovAxis::X,
                    "y" => FovAxis::Y,
                    "diagonal" => FovAxis::Diagonal,
                    "smaller" => FovAxis::Smaller,
                    _ => FovAxis::Larger,
                };
                let (lens_radius, focus_distance) = if ty == "thinlens" {
                    (
                        p.float_in("aperture_radius", 0.1, 0.0, f32::INFINITY, false)?,
                        p.float_in("focus_distance", 1.0, 0.0, f32::INFINITY, true)?,
                    )
                } else {
                    (0.0, 1.0)
                };
                SensorSpec::Perspective {
                    fov_deg: fov,
                    axis,
                    lens_radius,
                    focus_distance,
                }
            }
        };
        p.finish()?;
        // Mitsuba's camera looks down its local +z with +x to the image's left and +y up.
        let m = to_world.matrix3;
        let (left, up, forward) = (
            Vec3::from(m.x_axis),
            Vec3::from(m.y_axis),
            Vec3::from(m.z_axis),
        );
        let camera = if ty == "orthographic" {
            Camera {
                origin: Vec3::from(to_world.translation),
                right: -left.normalize(),
                up: up.normalize(),
                forward: forward.normalize(),
                projection: projection(spec, self.settings.resolution),
                clip: (near, far),
            }
        } else {
            Camera {
                origin: Vec3::from(to_world.translation),
                right: -left,
                up,
                forward,
                projection: projection(spec, self.settings.resolution),
                clip: (near, far),
            }
        };
        self.b.camera(camera);
        self.sensor = Some(spec);
        Ok(())
    }

    fn film(&mut self, e: &'e Element) -> R<()> {
        plugin_type(e, &["hdrfilm"])?;
        let p = self.props(e)?;
        let dim = |name: &'static str, default: i64| -> R<u32> {
            let v = p.int_opt(name)?.unwrap_or(default);
            if !(1..=16384).contains(&v) {
                return Err(p.error(name, format!("expected 1 ..= 16384 pixels, got {v}")));
            }
            Ok(v as u32)
        };
        self.settings.resolution = (dim("width", 768)?, dim("height", 576)?);
        p.choice("pixel_format", "rgb", &["rgb", "rgba"])?;
        p.choice("file_format", "openexr", &["openexr", "exr"])?;
        if let Some(f) = p.object("rfilter")? {
            let ty = plugin_type(f, FILTERS)?;
            let fp = self.props(f)?;
            self.settings.filter = match ty {
                "box" => Filter::Box {
                    radius: fp.float_in("radius", 0.5, 0.0, 16.0, true)?,
                },
                "gaussian" => {
                    let sigma = fp.float_in("stddev", 0.5, 0.0, 4.0, true)?;
                    Filter::Gaussian {
                        sigma,
                        radius: fp.float_in("radius", 4.0 * sigma, 0.0, 16.0, true)?,
                    }
                }
                other => {
                    self.warnings.push(format!(
                        "{}:{}: weft has no '{other}' filter; using a Gaussian of standard deviation 0.5",
                        f.file.name, f.pos
                    ));
                    fp.float_opt("radius")?;
                    fp.float_opt("B")?;
                    fp.float_opt("C")?;
                    fp.int_opt("lobes")?;
                    Filter::Gaussian {
                        radius: 2.0,
                        sigma: 0.5,
                    }
                }
            };
            fp.finish()?;
        }
        p.finish()
    }

    fn sampler(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SAMPLERS)?;
        let p = self.props(e)?;
        let n = p.int_opt("sample_count")?.unwrap_or(4);
        if !(1..=1 << 20).contains(&n) {
            return Err(p.error("sample_count", format!("expected 1 ..= 1048576, got {n}")));
        }
        self.settings.spp = n as u32;
        let seed = p.int_opt("seed")?.unwrap_or(0);
        if seed < 0 {
            return Err(p.error("seed", format!("expected a seed >= 0, got {seed}")));
        }
        self.settings.seed = seed as u64;
        if ty != "independent" {
            p.bool("jitter", true)?;
            p.int_opt("dimension")?;
            p.int_opt("strength")?;
            self.warnings.push(format!(
                "{}:{}: weft has only an independent sampler; '{ty}' is rendered with it",
                e.file.name, e.pos
            ));
        }
        p.finish()
    }

    fn default_material(&mut self) -> MaterialId {
        *self
            .default_material
            .get_or_insert_with(|| self.b.material(Material::diffuse(Rgb::splat(0.5))))
    }

    fn shape(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SHAPES)?;
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        let face_normals = p.bool("face_normals", false)?;
        let flip = p.bool("flip_normals", false)?;
        let mut mesh = match ty {
            "obj" | "ply" => self.mesh_file(&p, ty)?,
            "rectangle" => Mesh::rectangle(2.0, 2.0),
            "disk" => Mesh::disk(1.0, DISK_SEGMENTS),
            "cube" => Mesh::cube(2.0),
            "sphere" => {
                let r = p.float_in("radius", 1.0, 0.0, f32::INFINITY, true)?;
                let c = p.point_opt("center")?.unwrap_or(Vec3::ZERO);
                Mesh::uv_sphere(r, SPHERE_SEGMENTS.0, SPHERE_SEGMENTS.1)
                    .transformed(Affine3A::from_translation(c))
            }
            "cylinder" => {
                let r = p.float_in("radius", 1.0, 0.0, f32::INFINITY, true)?;
                let p0 = p.point_opt("p0")?.unwrap_or(Vec3::ZERO);
                let p1 = p.point_opt("p1")?.unwrap_or(Vec3::Z);
                let axis = p1 - p0;
                if axis.length() == 0.0 {
                    return Err(p.error("p1", "p0 and p1 coincide"));
                }
                let rot = Mat3::from_quat(glam::Quat::from_rotation_arc(Vec3::Z, axis.normalize()));
                Mesh::cylinder(r, axis.length(), CYLINDER_SEGMENTS)
                    .transformed(Affine3A::from_mat3_translation(rot, (p0 + p1) / 2.0))
            }
            "weft_drape" => {
                let size = p.float_in("size", 2.0, 0.0, f32::INFINITY, true)?;
                let height = p.float("height", 0.5)?;
                let res = p.int_opt("resolution")?.unwrap_or(64);
                if !(1..=1024).contains(&res) {
                    return Err(p.error("resolution", format!("expected 1 ..= 1024, got {res}")));
                }
                Mesh::drape(size, height, res as u32)
            }
            _ => {
                let size = p.float_in("size", 2.0, 0.0, f32::INFINITY, true)?;
                let thickness = p.float_in("thickness", 0.4, 0.0, f32::INFINITY, false)?;
                let res = p.int_opt("resolution")?.unwrap_or(48);
                if !(1..=1024).contains(&res) {
                    return Err(p.error("resolution", format!("expected 1 ..= 1024, got {res}")));
                }
                Mesh::cushion(size, thickness, res as u32)
            }
        };
        if face_normals {
            mesh = mesh.flat();
        }
        if flip {
            mesh = mesh.flip();
        }
        let mesh = mesh.transformed(to_world);
        let material = match p.object("bsdf")? {
            Some(b) => self.material(b)?,
            None => self.default_material(),
        };
        let emission = match p.object("emitter")? {
            Some(em) => {
                let ety = plugin_type(em, EMITTERS)?;
                if ety != "area" {
                    return Err(em.error(format!(
                        "a <shape> takes only an 'area' emitter, found '{ety}'; put other emitters in <scene>"
                    )));
                }
                let ep = self.props(em)?;
                let radiance = ep.rgb_opt("radiance")?.unwrap_or(Rgb::ONE);
                nonnegative(&ep, "radiance", radiance)?;
                ep.finish()?;
                Some(Emission {
                    radiance,
                    two_sided: false,
                })
            }
            None => None,
        };
        p.finish()?;
        match emission {
            Some(em) => self.b.emitter(mesh, material, em),
            None => self.b.object(mesh, material),
        };
        Ok(())
    }

    fn mesh_file(&mut self, p: &Props<'e>, ty: &str) -> R<Mesh> {
        let Some(name) = p.string_opt("filename")? else {
            return Err(p.error("filename", "a mesh shape needs 'filename'"));
        };
        let path = p.owner.resolve(&name);
        let shown = path.display().to_string();
        let bytes = self.inputs.read(&path, std::fs::read).map_err(|err| {
            p.error(
                "filename",
                format!("cannot read the mesh file {shown}: {err}"),
            )
        })?;
        let mut mesh = if ty == "obj" {
            let (m, info) = crate::obj::read_obj(&bytes, &shown)?;
            self.warnings.extend(info.warnings);
            m
        } else {
            crate::ply::read_ply(&bytes, &shown)?
        };
        mesh.validate()
            .map_err(|err| SceneFileError::file(&shown, err.to_string()))?;
        if mesh.normals.is_empty() {
            mesh.normals = crate::geometry::vertex_normals(&mesh);
        }
        if mesh.uvs.is_empty() {
            let (uvs, plane) = crate::geometry::planar_uvs(&mesh);
            mesh.uvs = uvs;
            self.warnings.push(format!(
                "{shown}: the mesh has no texture coordinates; using a planar projection onto its {plane} plane (u along its longest side)"
            ));
        }
        Ok(mesh)
    }

    /// A light that is not an area light, or `None` for an area emitter.
    fn emitter(&mut self, e: &'e Element) -> R<Option<Light>> {
        let ty = plugin_type(e, EMITTERS)?;
        if ty == "area" {
            return Ok(None);
        }
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?;
        let light = match ty {
            "point" => {
                let pos = match (p.point_opt("position")?, to_world) {
                    (Some(_), Some(_)) => {
                        return Err(
                            p.error("position", "give either 'position' or 'to_world', not both")
                        );
                    }
                    (Some(v), None) => v,
                    (None, t) => Vec3::from(t.unwrap_or(Affine3A::IDENTITY).translation),
                };
                let intensity = p.rgb_opt("intensity")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "intensity", intensity)?;
                Light::Point {
                    position: pos,
                    intensity,
                }
            }
            "spot" => {
                let t = to_world.unwrap_or(Affine3A::IDENTITY);
                let intensity = p.rgb_opt("intensity")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "intensity", intensity)?;
                let cutoff = p.float_in("cutoff_angle", 20.0, 0.0, 90.0, true)?;
                let beam = p.float_in("beam_width", cutoff * 0.75, 0.0, cutoff, false)?;
                let pos = Vec3::from(t.translation);
                let dir = Vec3::from(t.matrix3.z_axis).normalize();
                Light::spot(pos, pos + dir, intensity, beam, cutoff)
            }
            "directional" => {
                let d = match (p.point_opt("direction")?, to_world) {
                    (Some(_), Some(_)) => {
                        return Err(p.error(
                            "direction",
                            "give either 'direction' or 'to_world', not both",
                        ));
                    }
                    (Some(v), None) => v,
                    (None, t) => Vec3::from(t.unwrap_or(Affine3A::IDENTITY).matrix3.z_axis),
                };
                if d.length() == 0.0 {
                    return Err(p.error("direction", "the direction is zero"));
                }
                let irradiance = p.rgb_opt("irradiance")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "irradiance", irradiance)?;
                Light::Directional {
                    direction: -d.normalize(),
                    irradiance,
                }
            }
            "constant" => {
                let radiance = p.rgb_opt("radiance")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "radiance", radiance)?;
                Light::ConstantEnv { radiance }
            }
            "envmap" => {
                let Some(name) = p.string_opt("filename")? else {
                    return Err(p.error("filename", "an envmap needs 'filename'"));
                };
                let scale = p.float_in("scale", 1.0, 0.0, f32::INFINITY, false)?;
                let image = self.image(&p, "filename", &name, false)?;
                let rot = rotation_of(&p, to_world)?;
                // Mitsuba's map frame: u = atan2(x, -z), v = acos(y); weft's: u = atan2(y, x),
                // v = acos(z). C takes Mitsuba's local direction to weft's: (-z, x, y).
                let c = Mat3::from_cols(
                    Vec3::new(0.0, 1.0, 0.0),
                    Vec3::new(0.0, 0.0, 1.0),
                    Vec3::new(-1.0, 0.0, 0.0),
                );
                Light::EnvMap(
                    EnvMap::new(image, rot * c.transpose(), scale)
                        .map_err(|err| p.error("filename", err.to_string()))?,
                )
            }
            _ => {
                let sun = p.point_opt("sun")?.unwrap_or(Vec3::new(0.5, 0.8, 0.35));
                if sun.length() == 0.0 {
                    return Err(p.error("sun", "the sun direction is zero"));
                }
                let w = p.int_opt("width")?.unwrap_or(256);
                let h = p.int_opt("height")?.unwrap_or(128);
                for (n, v) in [("width", w), ("height", h)] {
                    if !(1..=4096).contains(&v) {
                        return Err(p.error(n, format!("expected 1 ..= 4096, got {v}")));
                    }
                }
                let scale = p.float_in("scale", 1.0, 0.0, f32::INFINITY, false)?;
                let rot = rotation_of(&p, to_world)?;
                let sky = Arc::new(sky_image(w as usize, h as usize, sun.normalize()));
                Light::EnvMap(
                    EnvMap::new(sky, rot, scale).map_err(|err| p.error("sun", err.to_string()))?,
                )
            }
        };
        p.finish()?;
        Ok(Some(light))
    }

    fn image(&mut self, p: &Props<'e>, prop: &str, name: &str, raw: bool) -> R<Arc<ImageTexture>> {
        let path = p.owner.resolve(name);
        if let Some(img) = self.images.get(&(path.clone(), raw)) {
            return Ok(img.clone());
        }
        let img = self
            .inputs
            .read(&path, |path| crate::image_io::load_image(path, raw))
            .map_err(|m| p.error(prop, m))?;
        let img = Arc::new(img);
        self.images.insert((path, raw), img.clone());
        Ok(img)
    }

    fn texture(&mut self, e: &'e Element) -> R<Texture> {
        if let Some(t) = self.textures.get(&key(e)) {
            return Ok(t.clone());
        }
        let ty = plugin_type(e, TEXTURES)?;
        let p = self.props(e)?;
        let scale = match p.transform("to_uv")? {
            None => 1.0,
            Some(t) => {
                let m = t.matrix3;
                let s = m.x_axis.x;
                if m != glam::Mat3A::from_diagonal(Vec3::splat(s))
                    || Vec3::from(t.translation) != Vec3::ZERO
                {
                    return Err(p.error("to_uv", "weft takes only a uniform <scale> as 'to_uv'"));
                }
                s
            }
        };
        let tex = match ty {
            "bitmap" => {
                let Some(name) = p.string_opt("filename")? else {
                    return Err(p.error("filename", "a bitmap needs 'filename'"));
                };
                let raw = p.bool("raw", false)?;
                p.choice("filter_type", "bilinear", &["bilinear"])?;
                p.choice("wrap_mode", "repeat", &["repeat"])?;
                if scale != 1.0 {
                    return Err(p.error(
                        "to_uv",
                        "weft's bitmap takes no 'to_uv'; scale the mesh's uvs instead",
                    ));
                }
                Texture::Image(self.image(&p, "filename", &name, raw)?)
            }
            _ => {
                let c0 = p.rgb_opt("color0")?.unwrap_or(Rgb::splat(0.4));
                let c1 = p.rgb_opt("color1")?.unwrap_or(Rgb::splat(0.2));
                Texture::Checkerboard(Checkerboard {
                    a: c0,
                    b: c1,
                    scale: 2.0 * scale,
                })
            }
        };
        p.finish()?;
        self.textures.insert(key(e), tex.clone());
        Ok(tex)
    }

    fn color(&mut self, src: ColorSource<'e>) -> R<Texture> {
        match src {
            ColorSource::Constant(c) => Ok(Texture::Constant(c)),
            ColorSource::Texture(t) => self.texture(t),
        }
    }

    fn material(&mut self, e: &'e Element) -> R<MaterialId> {
        if let Some(&id) = self.materials.get(&key(e)) {
            return Ok(id);
        }
        let m = self.material_desc(e)?;
        let id = self.b.material(m);
        self.materials.insert(key(e), id);
        Ok(id)
    }

    fn material_desc(&mut self, e: &'e Element) -> R<Material> {
        let ty = plugin_type(e, BSDFS)?;
        let p = self.props(e)?;
        let m = match ty {
            "diffuse" => {
                let albedo = match p.color_or_texture("reflectance")? {
                    None => Texture::Constant(Rgb::splat(0.5)),
                    Some(src) => self.color(src)?,
                };
                check_albedo(&p, "reflectance", &albedo)?;
                match albedo {
                    // Reflects nothing: the same as weft's black material, and cheaper.
                    Texture::Constant(c) if c == Rgb::ZERO => Material::Black,
                    albedo => Material::diffuse(albedo),
                }
            }
            "twosided" => {
                let inner = p.objects("bsdf");
                match inner.len() {
                    1 => {
                        p.finish()?;
                        return self.material_desc(inner[0]);
                    }
                    0 => return Err(e.error("<bsdf type=\"twosided\"> needs a nested <bsdf>")),
                    _ => {
                        return Err(inner[1].error(
                            "weft's materials are already two-sided and take one nested <bsdf>; for cloth with a different back use microcylinder's 'back'",
                        ));
                    }
                }
            }
            "conductor" | "roughconductor" => {
                let fresnel = conductor_fresnel(&p)?;
                let roughness = if ty == "roughconductor" {
                    p.choice("distribution", "beckmann", &["beckmann", "ggx"])?;
                    let a = p.float_in("alpha", 0.1, 0.0, 1.0, true)?;
                    if p.has("alpha_u") || p.has("alpha_v") {
                        let (u, v) = (p.float("alpha_u", a)?, p.float("alpha_v", a)?);
                        if u != v {
                            return Err(p.error(
                                "alpha_u",
                                "weft's rough conductor is isotropic: alpha_u must equal alpha_v",
                            ));
                        }
                        u
                    } else {
                        a
                    }
                } else {
                    0.0
                };
                Material::conductor(fresnel, roughness)
            }
            "dielectric" => {
                let int = ior(&p, "int_ior", 1.5046)?;
                let ext = ior(&p, "ext_ior", 1.000277)?;
                unit_only(&p, "specular_reflectance")?;
                unit_only(&p, "specular_transmittance")?;
                let eta = int / ext;
                if (eta - 1.0).abs() < 1e-6 {
                    return Err(p.error(
                        "int_ior",
                        "int_ior equals ext_ior: the interface is invisible",
                    ));
                }
                Material::dielectric(eta)
            }
            "plastic" => {
                let albedo = match p.color_or_texture("diffuse_reflectance")? {
                    None => Texture::Constant(Rgb::splat(0.5)),
                    Some(src) => self.color(src)?,
                };
                check_albedo(&p, "diffuse_reflectance", &albedo)?;
                let int_ior = ior(&p, "int_ior", 1.49)?;
                let ext_ior = ior(&p, "ext_ior", 1.000277)?;
                unit_only(&p, "specular_reflectance")?;
                let nonlinear = p.bool("nonlinear", false)?;
                let eta = int_ior / ext_ior;
                if eta.is_nan() || eta <= 1.0 {
                    return Err(p.error(
                        "int_ior",
                        format!(
                            "weft's plastic needs int_ior > ext_ior, got {int_ior} and {ext_ior}"
                        ),
                    ));
                }
                Material::plastic(albedo, eta, nonlinear)
            }
            _ => self.microcylinder(&p)?,
        };
        p.finish()?;
        Ok(m)
    }

    fn microcylinder(&mut self, p: &Props<'e>) -> R<Material> {
        let front = self.fabric_params(p, "", p.string_opt("preset")?, p.string_opt("fabric")?)?;
        let mut tex: [Option<Texture>; 2] = [None, None];
        let mut front = front;
        for (set, names) in [(0usize, WARP_KEYS), (1, WEFT_KEYS)] {
            if let Some(src) = p.color_or_texture(names.albedo)? {
                match src {
                    ColorSource::Constant(c) => front.threads[set].albedo = c,
                    ColorSource::Texture(t) => tex[set] = Some(self.texture(t)?),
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
                let mut back = self.fabric_params(p, "back", preset, file)?;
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
        Ok(Material::Cloth(ClothMaterial {
            cloth: Box::new(Cloth {
                front: front_fabric,
                back: back_fabric,
                rotation: degrees_to_radians(rotation),
            }),
            albedo,
        }))
    }

    /// The base fabric: a preset key or a fabric file (exactly one).
    fn fabric_params(
        &mut self,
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
            (Some(_), Some(_)) => {
                Err(p.error(prop_file, "give either 'preset' or 'fabric', not both"))
            }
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
                self.inputs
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

fn nonnegative(p: &Props<'_>, name: &str, c: Rgb) -> R<()> {
    if c.min_element() < 0.0 {
        return Err(p.error(name, format!("expected values >= 0, got {c}")));
    }
    Ok(())
}

fn check_albedo(p: &Props<'_>, name: &str, t: &Texture) -> R<()> {
    match t {
        Texture::Constant(c) | Texture::Checkerboard(Checkerboard { a: c, .. })
            if c.min_element() < 0.0 || c.max_element() > 1.0 =>
        {
            Err(p.error(
                name,
                format!("expected a reflectance in [0, 1] per channel, got {c}"),
            ))
        }
        Texture::Checkerboard(Checkerboard { b, .. })
            if b.min_element() < 0.0 || b.max_element() > 1.0 =>
        {
            Err(p.error(
                name,
                format!("expected a reflectance in [0, 1] per channel, got {b}"),
            ))
        }
        _ => Ok(()),
    }
}

fn unit_only(p: &Props<'_>, name: &'static str) -> R<()> {
    if let Some(c) = p.rgb_opt(name)? {
        if c != Rgb::ONE {
            return Err(p.error(name, "weft supports only the default 1 here"));
        }
    }
    Ok(())
}

/// The rotation part of an emitter's `to_world`, which must be a rotation.
fn rotation_of(p: &Props<'_>, t: Option<Affine3A>) -> R<Mat3> {
    let Some(t) = t else {
        return Ok(Mat3::IDENTITY);
    };
    let m = Mat3::from(t.matrix3);
    let err = (m * m.transpose() - Mat3::IDENTITY)
        .abs()
        .to_cols_array()
        .iter()
        .fold(0f32, |a, &b| a.max(b));
    if err > 1e-4 || m.determinant() < 0.0 {
        return Err(p.error(
            "to_world",
            "an environment's to_world must be a rotation (no scale or mirror)",
        ));
    }
    Ok(m)
}

/// Named indices of refraction (Mitsuba's table, the common entries).
const IORS: &[(&str, f32)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

fn ior(p: &Props<'_>, name: &'static str, default: f32) -> R<f32> {
    if let Ok(Some(s)) = p.string_opt(name) {
        let names: Vec<&str> = IORS.iter().map(|(n, _)| *n).collect();
        return IORS
            .iter()
            .find(|(n, _)| *n == s)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                p.error(
                    name,
                    format!("unknown material '{s}'{}", expected_names(&s, &names)),
                )
            });
    }
    p.float_in(name, default, 0.0, f32::INFINITY, true)
}

/// Approximate RGB (650, 550, 450 nm) complex indices of common conductors.
const CONDUCTORS: &[(&str, [f32; 3], [f32; 3])] = &[
    ("Au", [0.143, 0.374, 1.442], [3.983, 2.385, 1.603]),
    ("Ag", [0.155, 0.117, 0.138], [4.828, 3.122, 2.147]),
    ("Cu", [0.200, 0.924, 1.102], [3.912, 2.452, 2.142]),
    ("Al", [1.657, 0.880, 0.521], [9.224, 6.270, 4.837]),
    ("Cr", [3.105, 3.183, 2.314], [3.330, 3.330, 3.137]),
    ("Fe", [2.868, 2.917, 2.546], [3.069, 2.930, 2.755]),
    ("Ni", [1.990, 1.700, 1.600], [3.740, 3.260, 2.790]),
    ("Ti", [2.160, 1.940, 1.730], [2.930, 2.740, 2.570]),
];

fn conductor_fresnel(p: &Props<'_>) -> R<ConductorFresnel> {
    let material = p.string_opt("material")?;
    let eta = p.rgb_opt("eta")?;
    let k = p.rgb_opt("k")?;
    let spec = p.rgb_opt("specular_reflectance")?;
    let fresnel = match (material.as_deref(), eta, k) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(p.error(
                "material",
                "give either 'material' or 'eta' and 'k', not both",
            ));
        }
        (None, Some(eta), Some(k)) => ConductorFresnel::Complex { eta, k },
        (None, Some(_), None) => return Err(p.error("eta", "'eta' needs 'k' too")),
        (None, None, Some(_)) => return Err(p.error("k", "'k' needs 'eta' too")),
        (None | Some("none"), None, None) => {
            let f0 = spec.unwrap_or(Rgb::ONE);
            if f0.min_element() < 0.0 || f0.max_element() > 1.0 {
                return Err(p.error(
                    "specular_reflectance",
                    format!("expected values in [0, 1], got {f0}"),
                ));
            }
            return Ok(ConductorFresnel::Reflectance(f0));
        }
        (Some(m), None, None) => {
            let names: Vec<&str> = CONDUCTORS.iter().map(|c| c.0).chain(["none"]).collect();
            let Some((_, eta, k)) = CONDUCTORS.iter().find(|c| c.0 == m) else {
                return Err(p.error(
                    "material",
                    format!("unknown conductor '{m}'{}", expected_names(m, &names)),
                ));
            };
            ConductorFresnel::Complex {
                eta: Vec3::from(*eta),
                k: Vec3::from(*k),
            }
        }
    };
    if spec.is_some_and(|s| s != Rgb::ONE) {
        return Err(p.error(
            "specular_reflectance",
            "weft scales only the 'none' conductor; remove 'specular_reflectance'",
        ));
    }
    Ok(fresnel)
}
