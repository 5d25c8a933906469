//! Scenes described by primitives (rectangles, boxes, spheres, open
//! cylinders) with materials and emitters, built into a radiant [`Scene`]
//! (tessellated into planar polygons) and written as Mitsuba 3 XML with
//! the same primitives as Mitsuba's own shapes, so both renderers see one
//! scene.
//!
//! Conventions as Mitsuba's: a rectangle is `[-1, 1]²` at z = 0 facing +z
//! under its `to_world` map, a cube `[-1, 1]³` facing out; a cylinder runs
//! from `p0` to `p1` with no caps; spheres face out. Polygons are counter-
//! clockwise seen from their front.

use super::model::{Emitter, NamedMaterial, Scene, SceneError};
use crate::geom::{Mesh, Vec3};
use crate::material::{Material, Rgb};
use crate::render::{Camera, FovAxis};
use std::f64::consts::{PI, TAU};
use std::fmt::Write;

/// Segments around a tessellated sphere, and its rings.
pub const SEGMENTS: usize = 24;
pub const RINGS: usize = 12;
/// Segments around a tessellated cylinder.
pub const CYLINDER_SEGMENTS: usize = 12;

/// A shape of a recipe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// The parallelogram `centre ± u ± v`, facing `u x v`.
    Rectangle {
        centre: Vec3,
        u: Vec3,
        v: Vec3,
    },
    /// The axis-aligned box `[lo, hi]`, facing out (or in, for a room).
    Cuboid {
        lo: Vec3,
        hi: Vec3,
        inward: bool,
    },
    Sphere {
        centre: Vec3,
        radius: f64,
    },
    /// An open tube from `p0` to `p1`.
    Cylinder {
        p0: Vec3,
        p1: Vec3,
        radius: f64,
    },
}

/// A named shape with a material (index into the recipe's materials) and
/// its emitted radiance, if it is an area light.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub name: &'static str,
    pub shape: Shape,
    pub material: usize,
    pub radiance: Option<Rgb>,
}

/// A spot light: position, the point it aims at, intensity (W/sr), cone
/// and full-intensity half angles (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    pub position: Vec3,
    pub target: Vec3,
    pub intensity: Rgb,
    pub cone_deg: f64,
    pub beam_deg: f64,
}

/// A scene by primitives.
#[derive(Clone, Debug, PartialEq)]
pub struct Recipe {
    pub materials: Vec<(&'static str, Material)>,
    pub parts: Vec<Part>,
    pub spots: Vec<Spot>,
    pub eye: Vec3,
    pub target: Vec3,
    pub fov_deg: f64,
    pub width: u32,
    pub height: u32,
}

impl Shape {
    /// The shape's polygons, counter-clockwise seen from their front.
    pub fn polygons(&self) -> Vec<Vec<Vec3>> {
        match *self {
            Shape::Rectangle { centre, u, v } => {
                vec![vec![centre - u - v, centre + u - v, centre + u + v, centre - u + v]]
            }
            Shape::Cuboid { lo, hi, inward } => cuboid(lo, hi, inward),
            Shape::Sphere { centre, radius } => sphere(centre, radius),
            Shape::Cylinder { p0, p1, radius } => cylinder(p0, p1, radius),
        }
    }
}

fn cuboid(lo: Vec3, hi: Vec3, inward: bool) -> Vec<Vec<Vec3>> {
    let c = |x: usize, y: usize, z: usize| Vec3::new([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z]);
    // Outward counter-clockwise faces: -x, +x, -y, +y, -z, +z.
    let faces = [
        [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
        [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
        [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
        [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
    ];
    faces
        .iter()
        .map(|f| {
            let mut f = f.to_vec();
            if inward {
                f.reverse();
            }
            f
        })
        .collect()
}

fn sphere(centre: Vec3, radius: f64) -> Vec<Vec<Vec3>> {
    let point = |ring: usize, seg: usize| {
        let (theta, phi) = (PI * ring as f64 / RINGS as f64, TAU * seg as f64 / SEGMENTS as f64);
        centre + radius * Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    };
    let mut out = Vec::new();
    for ring in 0..RINGS {
        for seg in 0..SEGMENTS {
            let mut p =
                vec![point(ring, seg), point(ring + 1, seg), point(ring + 1, seg + 1), point(ring, seg + 1)];
            if ring == 0 {
                p.remove(0);
            } else if ring == RINGS - 1 {
                p.remove(1);
            }
            out.push(p);
        }
    }
    out
}

fn cylinder(p0: Vec3, p1: Vec3, radius: f64) -> Vec<Vec<Vec3>> {
    let axis = (p1 - p0).normalize();
    let a = axis.any_orthonormal_vector();
    let b = axis.cross(a);
    let ring = |k: usize| {
        let phi = TAU * k as f64 / CYLINDER_SEGMENTS as f64;
        radius * (phi.cos() * a + phi.sin() * b)
    };
    (0..CYLINDER_SEGMENTS)
        .map(|k| vec![p0 + ring(k), p0 + ring(k + 1), p1 + ring(k + 1), p1 + ring(k)])
        .collect()
}

impl Recipe {
    /// The radiant scene: one surface per part.
    pub fn build(&self) -> Result<Scene, SceneError> {
        let mut mesh = Mesh::new();
        let (mut assign, mut emitters) = (Vec::new(), Vec::new());
        for part in &self.parts {
            let s = mesh.add_surface(part.name);
            assign.push(part.material);
            for p in part.shape.polygons() {
                mesh.add_polygon(s, &p)?;
            }
            if let Some(radiance) = part.radiance {
                emitters.push(Emitter::Area { surface: s, radiance, spectrum: None });
            }
        }
        for spot in &self.spots {
            emitters.push(Emitter::Spot {
                position: spot.position,
                direction: spot.target - spot.position,
                intensity: spot.intensity,
                cone_angle_deg: spot.cone_deg,
                falloff_start_deg: spot.beam_deg,
            });
        }
        let materials = self
            .materials
            .iter()
            .map(|(name, m)| NamedMaterial { name: (*name).into(), material: m.clone(), spectrum: None })
            .collect();
        let camera =
            Camera::new(self.eye, self.target, Vec3::Y, self.fov_deg, FovAxis::X, self.width, self.height)
                .map_err(|e| SceneError::Emitter { index: 0, message: format!("camera: {e}") })?;
        Scene::new(mesh, materials, assign, emitters, camera)
    }

    /// The scene as Mitsuba 3 XML (`path` integrator, `sample_count`
    /// samples per pixel).
    pub fn mitsuba_xml(&self, sample_count: u32) -> String {
        let v = |p: Vec3| format!("{}, {}, {}", p.x, p.y, p.z);
        let rgb = |c: Rgb| format!("{}, {}, {}", c.r, c.g, c.b);
        let mut x = String::from("<scene version=\"3.0.0\">\n");
        x += "    <!-- written by radiant (scene::Recipe::mitsuba_xml) -->\n";
        x += "    <integrator type=\"path\"><integer name=\"max_depth\" value=\"65\"/></integrator>\n";
        let _ = writeln!(
            x,
            "    <sensor type=\"perspective\">\n        <float name=\"fov\" value=\"{}\"/>\n        <string name=\"fov_axis\" value=\"x\"/>\n        <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"0, 1, 0\"/></transform>\n        <sampler type=\"independent\"><integer name=\"sample_count\" value=\"{sample_count}\"/></sampler>\n        <film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/><integer name=\"height\" value=\"{}\"/><rfilter type=\"gaussian\"/></film>\n    </sensor>",
            self.fov_deg,
            v(self.eye),
            v(self.target),
            self.width,
            self.height
        );
        for (name, m) in &self.materials {
            let body = match m {
                Material::Lambertian(l) => {
                    format!("type=\"diffuse\"><rgb name=\"reflectance\" value=\"{}\"/>", rgb(l.reflectance))
                }
                Material::Mirror(r) => format!(
                    "type=\"conductor\"><string name=\"material\" value=\"none\"/><rgb name=\"specular_reflectance\" value=\"{}\"/>",
                    rgb(r.reflectance)
                ),
                Material::Dielectric(d) => {
                    format!(
                        "type=\"dielectric\"><float name=\"int_ior\" value=\"{}\"/><float name=\"ext_ior\" value=\"1\"/>",
                        d.ior
                    )
                }
                other => format!(
                    "type=\"diffuse\"><rgb name=\"reflectance\" value=\"{}\"/>",
                    rgb(other.split().weak)
                ),
            };
            let _ = writeln!(x, "    <bsdf id=\"{name}\" {body}</bsdf>");
        }
        for part in &self.parts {
            let shape = match part.shape {
                Shape::Rectangle { centre, u, v: w } => {
                    let n = u.cross(w).normalize();
                    format!(
                        "type=\"rectangle\">\n        <transform name=\"to_world\"><matrix value=\"{} {} {} {}  {} {} {} {}  {} {} {} {}  0 0 0 1\"/></transform>",
                        u.x, w.x, n.x, centre.x, u.y, w.y, n.y, centre.y, u.z, w.z, n.z, centre.z
                    )
                }
                Shape::Cuboid { lo, hi, inward } => {
                    let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
                    format!(
                        "type=\"cube\">\n        <transform name=\"to_world\"><scale value=\"{}\"/><translate value=\"{}\"/></transform>{}",
                        v(h),
                        v(c),
                        if inward { "\n        <boolean name=\"flip_normals\" value=\"true\"/>" } else { "" }
                    )
                }
                Shape::Sphere { centre, radius } => {
                    format!(
                        "type=\"sphere\">\n        <point name=\"center\" value=\"{}\"/><float name=\"radius\" value=\"{radius}\"/>",
                        v(centre)
                    )
                }
                Shape::Cylinder { p0, p1, radius } => format!(
                    "type=\"cylinder\">\n        <point name=\"p0\" value=\"{}\"/><point name=\"p1\" value=\"{}\"/><float name=\"radius\" value=\"{radius}\"/>",
                    v(p0),
                    v(p1)
                ),
            };
            let emitter = part.radiance.map_or(String::new(), |l| {
                format!(
                    "\n        <emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                    rgb(l)
                )
            });
            let material = self.materials[part.material].0;
            let _ =
                writeln!(x, "    <shape {shape}\n        <ref id=\"{material}\"/>{emitter}\n    </shape>");
        }
        for s in &self.spots {
            let _ = writeln!(
                x,
                "    <emitter type=\"spot\">\n        <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>\n        <rgb name=\"intensity\" value=\"{}\"/><float name=\"cutoff_angle\" value=\"{}\"/><float name=\"beam_width\" value=\"{}\"/>\n    </emitter>",
                v(s.position),
                v(s.target),
                v(up_for(s.target - s.position)),
                rgb(s.intensity),
                s.cone_deg,
                s.beam_deg
            );
        }
        x += "</scene>\n";
        x
    }

    /// Whether every shape is one the current Mitsuba reader of radiant
    /// takes (`cylinder` is not yet).
    pub fn needs_cylinders(&self) -> bool {
        self.parts.iter().any(|p| matches!(p.shape, Shape::Cylinder { .. }))
    }
}

/// An up vector not parallel to `d`.
fn up_for(d: Vec3) -> Vec3 {
    if d.normalize().y.abs() > 0.9 { Vec3::Z } else { Vec3::Y }
}
