//! The scene prepared for ray tracing: `f32` triangles for a
//! [`RayCaster`](crate::accel::RayCaster), and per triangle the patch and
//! surface it came from, its geometric normal, material and emission.

use super::Camera;
use super::light::LightSet;
use crate::accel::Vec3f;
use crate::geom::{SurfaceId, Vec3};
use crate::material::{Frame, Material, Rgb};
use crate::scene::{Emitter, Scene, VertexAttributes};

/// Triangle `j` of patch `k`'s fan (corners 0, j + 1, j + 2 of the patch).
fn triangle_corners(a: &VertexAttributes, k: usize, j: usize, t: &[Vec3; 3]) -> Corners {
    let ids = [0, j + 1, j + 2];
    let normals = a.normals(k).map(|n| ids.map(|i| n[i]));
    let uvs = a.uvs(k).map(|u| ids.map(|i| u[i]));
    // The edges `e1, e2` are `dp/du du_k + dp/dv dv_k`: solved for both.
    let derivatives = uvs.and_then(|u| {
        let (du1, dv1, du2, dv2) =
            (u[1][0] - u[0][0], u[1][1] - u[0][1], u[2][0] - u[0][0], u[2][1] - u[0][1]);
        let det = du1 * dv2 - dv1 * du2;
        let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
        (det.abs() > 1e-20).then(|| ((dv2 * e1 - dv1 * e2) / det, (du1 * e2 - du2 * e1) / det))
    });
    Corners { normals, uvs, dp_du: derivatives.map(|d| d.0), dp_dv: derivatives.map(|d| d.1) }
}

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

/// A triangle's interpolated shading data: corner normals and texture
/// coordinates (from the scene's vertex attributes), and the surface's
/// direction of increasing `u`, `dp/du` (for anisotropic materials).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Corners {
    normals: Option<[Vec3; 3]>,
    uvs: Option<[[f64; 2]; 3]>,
    dp_du: Option<Vec3>,
    /// The direction of increasing `v`, `dp/dv` (for normal maps' handedness).
    dp_dv: Option<Vec3>,
}

/// Triangles, their data and the light sources of one [`Scene`].
#[derive(Clone, Debug)]
pub struct RenderScene {
    triangles: Vec<[Vec3f; 3]>,
    info: Vec<TriangleInfo>,
    /// Per triangle; empty when the scene has no vertex attributes.
    corners: Vec<Corners>,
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
        let attributes = scene.vertex_attributes();
        let mut shading = Vec::new();
        for (k, p) in scene.mesh().patches().iter().enumerate() {
            for (j, t) in p.polygon.triangles().enumerate() {
                if !attributes.is_empty() {
                    shading.push(triangle_corners(attributes, k, j, &t));
                }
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
            corners: shading,
            materials: scene.materials().iter().map(|m| m.material.clone()).collect(),
            lights,
            camera: *scene.camera(),
            epsilon: 1e-5 * extent.max(1e-3),
        }
    }

    /// The shading frame (its normal the interpolated shading normal tilted
    /// by the material's [`NormalMap`](crate::material::NormalMap) where it
    /// has one, its first axis along `dp/du` where the triangle has texture
    /// coordinates) and the texture coordinates at barycentric coordinates
    /// `b` (`point = (1 - b0 - b1) p0 + b0 p1 + b1 p2`) of triangle `t`.
    /// Without texture coordinates `uv` is `b`, as in Mitsuba 3.
    pub fn shading(&self, t: u32, b: [f64; 2]) -> (Frame, [f64; 2]) {
        let info = &self.info[t as usize];
        let Some(c) = self.corners.get(t as usize) else { return (info.frame, b) };
        let w = [1.0 - b[0] - b[1], b[0], b[1]];
        let n = c.normals.map_or(info.normal, |n| {
            (w[0] * n[0] + w[1] * n[1] + w[2] * n[2]).try_normalize().unwrap_or(info.normal)
        });
        let uv = c.uvs.map_or(b, |u| [0, 1].map(|i| w[0] * u[0][i] + w[1] * u[1][i] + w[2] * u[2][i]));
        let s = c.dp_du.and_then(|d| (d - n * n.dot(d)).try_normalize());
        let frame = match s {
            Some(s) => Frame { s, t: n.cross(s), n },
            None if c.normals.is_none() => info.frame,
            None => Frame::from_z(n),
        };
        let normal_map = self.materials[info.material as usize].normal_map();
        let frame = match (normal_map, s, c.dp_dv) {
            (Some(map), Some(_), Some(dp_dv)) => {
                // +1 where `t = n x s` points to decreasing v (image up).
                let handedness = if frame.t.dot(dp_dv) > 0.0 { -1.0 } else { 1.0 };
                map.perturb(&frame, handedness, uv)
            }
            _ => frame,
        };
        (frame, uv)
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
