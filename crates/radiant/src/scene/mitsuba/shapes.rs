//! Mitsuba 3 shape plugins as planar polygons in object space.
//!
//! Mitsuba's canonical shapes: `rectangle` is `[-1, 1]^2` at `z = 0` facing
//! `+z`; `cube` is `[-1, 1]^3` facing outwards; `disk` is the unit disk at
//! `z = 0` facing `+z`; `sphere` is centred at `center` with `radius`
//! (default the unit sphere), facing outwards. Curved shapes are
//! tessellated (disk: 64-gon; sphere: 48 x 24 latitude-longitude
//! trapezoids, whose area is 0.3 % below the sphere's). `obj` loads a
//! Wavefront file (relative to the scene file) as one surface.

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
fn sphere(center: Vec3, radius: f64) -> Vec<Vec<Vec3>> {
    let point = |ring: usize, seg: usize| {
        let theta = PI * ring as f64 / SPHERE_RINGS as f64;
        let phi = TAU * seg as f64 / SPHERE_SEGMENTS as f64;
        center + radius * Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    };
    let mut polygons = Vec::new();
    for ring in 0..SPHERE_RINGS {
        for seg in 0..SPHERE_SEGMENTS {
            let quad =
                [point(ring, seg), point(ring + 1, seg), point(ring + 1, seg + 1), point(ring, seg + 1)];
            // The poles' degenerate edges collapse quads into triangles.
            let mut p: Vec<Vec3> = quad.to_vec();
            p.dedup_by(|a, b| a.distance(*b) < 1e-12 * radius);
            if p.len() == 4 && p[0].distance(p[3]) < 1e-12 * radius {
                p.pop();
            }
            polygons.push(p);
        }
    }
    polygons
}

impl Reader<'_> {
    /// The object-space polygons of a `<shape>`.
    pub(super) fn shape_polygons(&self, node: Node, dir: &Path) -> Result<ShapePolygons, MitsubaError> {
        let kind = self.need(node, "type")?;
        let analytic = |polygons| Ok(ShapePolygons { polygons, analytic: true });
        match kind.as_str() {
            "rectangle" => analytic(rectangle()),
            "cube" => Ok(ShapePolygons {
                polygons: super::super::toml_scene::box_polygons(-Vec3::ONE, Vec3::ONE),
                analytic: false,
            }),
            "disk" => analytic(disk()),
            "sphere" => {
                let center = self.point(node, "center")?.unwrap_or(Vec3::ZERO);
                let radius = self.float(node, "radius")?.unwrap_or(1.0);
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(self.error(node, format!("sphere radius must be > 0, got {radius}")));
                }
                analytic(sphere(center, radius))
            }
            "obj" => {
                let name = self
                    .string(node, "filename")?
                    .ok_or_else(|| self.error(node, "obj shape needs `filename`"))?;
                let path = crate::io::input::resolve(dir, std::path::Path::new(&name))
                    .map_err(|e| self.error(node, format!("mesh file {name:?}: {e}")))?;
                let mesh = crate::scene::load_obj(path, crate::scene::SurfaceMode::Groups)
                    .map_err(|e| self.error(node, format!("mesh file {e}")))?;
                let polygons = mesh.patches().iter().map(|p| p.polygon.vertices().to_vec()).collect();
                Ok(ShapePolygons { polygons, analytic: false })
            }
            other => {
                Err(self.error(node, format!("unsupported shape plugin {other:?} (supported: {SUPPORTED})")))
            }
        }
    }
}
