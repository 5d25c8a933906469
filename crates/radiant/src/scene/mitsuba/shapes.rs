//! Mitsuba 3 shape plugins as planar polygons in object space.
//!
//! Mitsuba's canonical shapes: `rectangle` is `[-1, 1]^2` at `z = 0` facing
//! `+z`; `cube` is `[-1, 1]^3` facing outwards; `disk` is the unit disk at
//! `z = 0` facing `+z`; `sphere` is centred at `center` with `radius`
//! (default the unit sphere), facing outwards. Curved shapes are
//! tessellated (disk: 64-gon; sphere: 48 x 24 latitude-longitude
//! trapezoids, whose area is 0.3 % below the sphere's). `obj` loads a
//! Wavefront file (relative to the scene file) as one surface. Texture
//! coordinates follow Mitsuba's parameterisations (rectangle, sphere) or
//! the file's `vt`; shading normals the sphere's radius or the file's
//! `vn`.

use super::MitsubaError;
use super::reader::Reader;
use crate::geom::Vec3;
use roxmltree::Node;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// Shape plugins this importer knows.
pub(super) const SUPPORTED: &str = "obj, rectangle, cube, disk, sphere";

/// A shape's polygons and whether its front follows Mitsuba's normal
/// transform (analytic shapes) rather than the transformed winding (meshes).
pub(super) struct ShapePolygons {
    pub polygons: Vec<Vec<Vec3>>,
    pub analytic: bool,
    /// Per polygon, its vertices' shading normals (object space), where
    /// the shape has them.
    pub normals: Option<Vec<Vec<Vec3>>>,
    /// Per polygon, its vertices' texture coordinates, as Mitsuba's.
    pub uvs: Option<Vec<Vec<[f64; 2]>>>,
}

impl ShapePolygons {
    fn plain(polygons: Vec<Vec<Vec3>>, analytic: bool) -> ShapePolygons {
        ShapePolygons { polygons, analytic, normals: None, uvs: None }
    }
}

/// Mitsuba's rectangle parameterisation: `uv = ((x + 1) / 2, (y + 1) / 2)`.
fn rectangle_uv(p: &[Vec3]) -> Vec<[f64; 2]> {
    p.iter().map(|v| [0.5 * (v.x + 1.0), 0.5 * (v.y + 1.0)]).collect()
}

const DISK_SIDES: usize = 64;
const SPHERE_SEGMENTS: usize = 48;
const SPHERE_RINGS: usize = 24;

fn rectangle() -> Vec<Vec<Vec3>> {
    vec![vec![
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(-1.0, 1.0, 0.0),
    ]]
}

fn disk() -> Vec<Vec<Vec3>> {
    let ring = (0..DISK_SIDES).map(|k| {
        let phi = TAU * k as f64 / DISK_SIDES as f64;
        Vec3::new(phi.cos(), phi.sin(), 0.0)
    });
    vec![ring.collect()]
}

/// Latitude-longitude polygons, counter-clockwise seen from outside.
fn sphere(center: Vec3, radius: f64) -> ShapePolygons {
    let point = |ring: usize, seg: usize| {
        let theta = PI * ring as f64 / SPHERE_RINGS as f64;
        let phi = TAU * seg as f64 / SPHERE_SEGMENTS as f64;
        center + radius * Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    };
    // Mitsuba's uv: (phi / 2 pi, theta / pi); the normal is radial.
    let uv =
        |ring: usize, seg: usize| [seg as f64 / SPHERE_SEGMENTS as f64, ring as f64 / SPHERE_RINGS as f64];
    let (mut polygons, mut normals, mut uvs) = (Vec::new(), Vec::new(), Vec::new());
    for ring in 0..SPHERE_RINGS {
        for seg in 0..SPHERE_SEGMENTS {
            let corners = [(ring, seg), (ring + 1, seg), (ring + 1, seg + 1), (ring, seg + 1)];
            // The poles' degenerate edges collapse quads into triangles.
            let mut c: Vec<(Vec3, [f64; 2])> =
                corners.iter().map(|&(r, s)| (point(r, s), uv(r, s))).collect();
            c.dedup_by(|a, b| a.0.distance(b.0) < 1e-12 * radius);
            if c.len() == 4 && c[0].0.distance(c[3].0) < 1e-12 * radius {
                c.pop();
            }
            normals.push(c.iter().map(|(p, _)| (*p - center) / radius).collect());
            uvs.push(c.iter().map(|(_, t)| *t).collect());
            polygons.push(c.into_iter().map(|(p, _)| p).collect());
        }
    }
    ShapePolygons { polygons, analytic: true, normals: Some(normals), uvs: Some(uvs) }
}

/// An OBJ's patches as polygons, with their corners' attributes where
/// every patch has them (a mesh with some faces lacking `vn` is shaded
/// flat, as Mitsuba recomputes normals for the whole mesh then).
fn obj_polygons(mesh: &crate::geom::Mesh, a: &crate::scene::VertexAttributes) -> ShapePolygons {
    let patches = mesh.patches();
    let polygons: Vec<Vec<Vec3>> = patches.iter().map(|p| p.polygon.vertices().to_vec()).collect();
    let n = |k: usize| polygons[k].len();
    let normals = (0..patches.len()).map(|k| a.normals(k).map(|c| c[..n(k)].to_vec())).collect();
    let uvs = (0..patches.len()).map(|k| a.uvs(k).map(|c| c[..n(k)].to_vec())).collect();
    ShapePolygons { polygons, analytic: false, normals, uvs }
}

impl Reader<'_> {
    /// The object-space polygons of a `<shape>`.
    pub(super) fn shape_polygons(&self, node: Node, dir: &Path) -> Result<ShapePolygons, MitsubaError> {
        let kind = self.need(node, "type")?;
        match kind.as_str() {
            "rectangle" => {
                let polygons = rectangle();
                let uvs = Some(polygons.iter().map(|p| rectangle_uv(p)).collect());
                Ok(ShapePolygons { uvs, ..ShapePolygons::plain(polygons, true) })
            }
            "cube" => {
                Ok(ShapePolygons::plain(super::super::toml_scene::box_polygons(-Vec3::ONE, Vec3::ONE), false))
            }
            "disk" => Ok(ShapePolygons::plain(disk(), true)),
            "sphere" => {
                let center = self.point(node, "center")?.unwrap_or(Vec3::ZERO);
                let radius = self.float(node, "radius")?.unwrap_or(1.0);
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(self.error(node, format!("sphere radius must be > 0, got {radius}")));
                }
                Ok(sphere(center, radius))
            }
            "obj" => {
                let name = self
                    .string(node, "filename")?
                    .ok_or_else(|| self.error(node, "obj shape needs `filename`"))?;
                let path = crate::io::input::resolve(dir, std::path::Path::new(&name))
                    .map_err(|e| self.error(node, format!("mesh file {name:?}: {e}")))?;
                let (mesh, attributes) =
                    crate::scene::load_obj_with_attributes(path, crate::scene::SurfaceMode::Groups)
                        .map_err(|e| self.error(node, format!("mesh file {e}")))?;
                Ok(obj_polygons(&mesh, &attributes))
            }
            other => {
                Err(self.error(node, format!("unsupported shape plugin {other:?} (supported: {SUPPORTED})")))
            }
        }
    }
}
