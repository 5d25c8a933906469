//! The scene prepared for ray tracing: `f32` triangles for a
//! [`RayCaster`](crate::accel::RayCaster), and per triangle the patch and
//! surface it came from, its geometric normal, material and emission.

use super::Camera;
use super::light::LightSet;
use crate::accel::Vec3f;
use crate::geom::{SurfaceId, Vec3};
use crate::material::{Frame, Material, Rgb};
use crate::scene::{Emitter, Scene};

/// A triangle's shading data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleInfo {
    /// Index of the patch in the scene's mesh.
    pub patch: u32,
    pub surface: SurfaceId,
    /// Unit geometric normal on the front side (counter-clockwise).
    pub normal: Vec3,
    /// The shading frame around `normal` (`frame.n == normal`), built once
    /// per triangle instead of at every path vertex.
    pub frame: Frame,
    /// Index into [`RenderScene::materials`].
    pub material: u32,
    /// Emitted radiance from the front side (black for non-emitters).
    pub emission: Rgb,
    /// Area (scene length unit squared).
    pub area: f64,
}

/// Triangles, their data and the light sources of one [`Scene`].
#[derive(Clone, Debug)]
pub struct RenderScene {
    triangles: Vec<[Vec3f; 3]>,
    info: Vec<TriangleInfo>,
    materials: Vec<Material>,
    lights: LightSet,
    camera: Camera,
    /// Ray offset for spawning secondary rays (scene length unit).
    epsilon: f64,
}

impl RenderScene {
    /// Fans every patch into triangles (in patch order) and collects the
    /// emitters.
    pub fn new(scene: &Scene) -> RenderScene {
        let mut emission = vec![Rgb::BLACK; scene.mesh().surfaces().len()];
        for e in scene.emitters() {
            if let Emitter::Area { surface, radiance, .. } = e {
                emission[*surface as usize] += *radiance;
            }
        }
        let (mut triangles, mut info, mut corners) = (Vec::new(), Vec::new(), Vec::new());
        for (k, p) in scene.mesh().patches().iter().enumerate() {
            for t in p.polygon.triangles() {
                triangles.push(t.map(|v| v.as_vec3()));
                corners.push(t);
                info.push(TriangleInfo {
                    patch: k as u32,
                    surface: p.surface,
                    normal: p.normal,
                    frame: Frame::from_z(p.normal),
                    material: scene.surface_materials()[p.surface as usize] as u32,
                    emission: emission[p.surface as usize],
                    area: 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length(),
                });
            }
        }
        let lights = LightSet::new(&corners, &info, scene.emitters());
        let extent =
            scene.mesh().bounds().max.distance(scene.mesh().bounds().min).max(scene.camera().eye().length());
        RenderScene {
            triangles,
            info,
            materials: scene.materials().iter().map(|m| m.material.clone()).collect(),
            lights,
            camera: *scene.camera(),
            epsilon: 1e-5 * extent.max(1e-3),
        }
    }

    /// The triangles to build a ray caster from (`Bvh::new(scene.triangles())`).
    pub fn triangles(&self) -> &[[Vec3f; 3]] {
        &self.triangles
    }

    pub fn triangle(&self, t: u32) -> &TriangleInfo {
        &self.info[t as usize]
    }

    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    pub fn lights(&self) -> &LightSet {
        &self.lights
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Distance to offset ray origins from surfaces: 1e-5 of the scene's
    /// size, far above `f32` rounding of positions (~6e-8 relative).
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }
}
