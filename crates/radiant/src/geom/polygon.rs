//! Planar, convex, one-sided polygons of three or four vertices.
//!
//! These are the surfaces of the hemi-cube method (Rushmeier, Baum & Hall 1991: "all
//! surfaces in the enclosure be planar polygons. Each surface is visible
//! from only one side"). Larger convex polygons are split into triangles by
//! the mesh builder.

use super::{Aabb, Vec3};
use thiserror::Error;

/// Most vertices a [`Polygon`] holds.
pub const MAX_VERTICES: usize = 4;

/// Relative tolerance for planarity: largest vertex distance from the
/// polygon's plane divided by its diameter.
const PLANARITY_TOLERANCE: f64 = 1e-5;

/// Relative tolerance for a zero area: area divided by diameter squared.
const DEGENERACY_TOLERANCE: f64 = 1e-12;

/// Why a vertex list is not a valid polygon.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PolygonError {
    #[error("a polygon needs 3 or 4 vertices, got {0}")]
    VertexCount(usize),
    #[error("vertex {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NotFinite { index: usize, x: f64, y: f64, z: f64 },
    #[error("the polygon has zero area (collinear or repeated vertices)")]
    ZeroArea,
    #[error("the polygon is not planar: a vertex lies {relative:.3e} of its diameter off its plane")]
    NonPlanar { relative: f64 },
    #[error("the polygon is not convex (or its vertices are not in one winding order)")]
    NonConvex,
}

/// A planar convex polygon with 3 or 4 vertices, front side counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polygon {
    vertices: [Vec3; MAX_VERTICES],
    len: u8,
}

impl Polygon {
    /// Checks and builds a polygon from 3 or 4 vertices in counter-clockwise
    /// order seen from the front.
    pub fn new(vertices: &[Vec3]) -> Result<Polygon, PolygonError> {
        if !(3..=MAX_VERTICES).contains(&vertices.len()) {
            return Err(PolygonError::VertexCount(vertices.len()));
        }
        if let Some((index, v)) = vertices.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PolygonError::NotFinite { index, x: v.x, y: v.y, z: v.z });
        }
        let mut stored = [vertices[0]; MAX_VERTICES];
        stored[..vertices.len()].copy_from_slice(vertices);
        let polygon = Polygon { vertices: stored, len: vertices.len() as u8 };
        polygon.validate()?;
        Ok(polygon)
    }

    /// Builds a polygon without checks, for vertices derived from a valid
    /// polygon (subdivision, clipping).
    pub(crate) fn new_unchecked(vertices: &[Vec3]) -> Polygon {
        debug_assert!((3..=MAX_VERTICES).contains(&vertices.len()));
        let mut stored = [vertices[0]; MAX_VERTICES];
        stored[..vertices.len()].copy_from_slice(vertices);
        Polygon { vertices: stored, len: vertices.len() as u8 }
    }

    fn validate(&self) -> Result<(), PolygonError> {
        let diameter = self.diameter();
        let twice_area = self.newell().length();
        if diameter == 0.0 || twice_area <= 2.0 * DEGENERACY_TOLERANCE * diameter * diameter {
            return Err(PolygonError::ZeroArea);
        }
        let normal = self.normal();
        let centroid = self.vertex_mean();
        let off_plane = self.vertices().iter().map(|v| (*v - centroid).dot(normal).abs()).fold(0.0, f64::max);
        if off_plane > PLANARITY_TOLERANCE * diameter {
            return Err(PolygonError::NonPlanar { relative: off_plane / diameter });
        }
        let n = self.vertices().len();
        let turns_left = (0..n).all(|k| {
            let (a, b, c) = (self.vertex(k), self.vertex(k + 1), self.vertex(k + 2));
            (b - a).cross(c - b).dot(normal) > -DEGENERACY_TOLERANCE * diameter * diameter
        });
        if !turns_left {
            return Err(PolygonError::NonConvex);
        }
        Ok(())
    }

    /// The vertices, counter-clockwise seen from the front.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices[..self.len as usize]
    }

    /// Vertex `k` modulo the vertex count.
    pub fn vertex(&self, k: usize) -> Vec3 {
        self.vertices[k % self.len as usize]
    }

    /// Newell's vector: twice the area times the unit normal.
    fn newell(&self) -> Vec3 {
        let v = self.vertices();
        (0..v.len()).fold(Vec3::ZERO, |acc, k| acc + v[k].cross(v[(k + 1) % v.len()]))
    }

    /// Area (length unit squared).
    pub fn area(&self) -> f64 {
        0.5 * self.newell().length()
    }

    /// Unit normal on the front side.
    pub fn normal(&self) -> Vec3 {
        self.newell().normalize()
    }

    fn vertex_mean(&self) -> Vec3 {
        self.vertices().iter().sum::<Vec3>() / self.len as f64
    }

    /// Area centroid (the centre of the hemi-cube placed on this polygon).
    pub fn centroid(&self) -> Vec3 {
        let v = self.vertices();
        let (weighted, total) = (1..v.len() - 1).fold((Vec3::ZERO, 0.0), |(c, a), k| {
            let tri_area = (v[k] - v[0]).cross(v[k + 1] - v[0]).length();
            (c + tri_area * (v[0] + v[k] + v[k + 1]) / 3.0, a + tri_area)
        });
        weighted / total
    }

    /// Largest distance between two vertices.
    pub fn diameter(&self) -> f64 {
        let v = self.vertices();
        let mut d: f64 = 0.0;
        for a in 0..v.len() {
            for b in a + 1..v.len() {
                d = d.max(v[a].distance(v[b]));
            }
        }
        d
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.vertices())
    }

    /// The triangles of a fan from vertex 0, front side preserved.
    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        let v = self.vertices();
        (1..v.len() - 1).map(move |k| [v[0], v[k], v[k + 1]])
    }

    /// Splits into `k * k` polygons of equal parameter size: a triangle by a
    /// barycentric grid, a quadrilateral by a bilinear grid (whose cells
    /// are planar and convex when the quadrilateral is).
    pub fn subdivide(&self, k: u32) -> Vec<Polygon> {
        let k = k.max(1) as usize;
        if k == 1 {
            return vec![*self];
        }
        match self.len {
            3 => self.subdivide_triangle(k),
            _ => self.subdivide_quad(k),
        }
    }

    fn subdivide_triangle(&self, k: usize) -> Vec<Polygon> {
        let [a, b, c] = [self.vertices[0], self.vertices[1], self.vertices[2]];
        let point =
            |i: usize, j: usize| a + (b - a) * (i as f64 / k as f64) + (c - a) * (j as f64 / k as f64);
        let mut out = Vec::with_capacity(k * k);
        for j in 0..k {
            for i in 0..k - j {
                out.push(Polygon::new_unchecked(&[point(i, j), point(i + 1, j), point(i, j + 1)]));
                if i + j + 1 < k {
                    out.push(Polygon::new_unchecked(&[
                        point(i + 1, j),
                        point(i + 1, j + 1),
                        point(i, j + 1),
                    ]));
                }
            }
        }
        out
    }

    fn subdivide_quad(&self, k: usize) -> Vec<Polygon> {
        let [p0, p1, p2, p3] = self.vertices;
        let point = |u: usize, v: usize| {
            let (s, t) = (u as f64 / k as f64, v as f64 / k as f64);
            (1.0 - t) * ((1.0 - s) * p0 + s * p1) + t * ((1.0 - s) * p3 + s * p2)
        };
        let mut out = Vec::with_capacity(k * k);
        for v in 0..k {
            for u in 0..k {
                out.push(Polygon::new_unchecked(&[
                    point(u, v),
                    point(u + 1, v),
                    point(u + 1, v + 1),
                    point(u, v + 1),
                ]));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn unit_square() -> Polygon {
        Polygon::new(&[
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ])
        .unwrap()
    }

    #[test]
    fn square_measures() {
        let p = unit_square();
        assert_relative_eq!(p.area(), 1.0);
        assert_relative_eq!(p.normal().z, 1.0);
        assert!(p.centroid().abs_diff_eq(Vec3::new(0.5, 0.5, 0.0), 1e-15));
        assert_eq!(p.triangles().count(), 2);
    }

    #[test]
    fn centroid_is_area_weighted() {
        // A right triangle's centroid is the vertex mean.
        let t = Polygon::new(&[Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)]).unwrap();
        assert!(t.centroid().abs_diff_eq(Vec3::new(1.0, 1.0, 0.0), 1e-15));
        // A trapezoid's centroid is not its vertex mean.
        let q = Polygon::new(&[
            Vec3::ZERO,
            Vec3::new(4.0, 0.0, 0.0),
            Vec3::new(3.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ])
        .unwrap();
        // Centroid height of a trapezoid with bases a=4 (y=0), b=2 (y=1): h(2b+a)/(3(a+b)) = 8/18.
        assert_relative_eq!(q.centroid().y, 8.0 / 18.0, epsilon = 1e-14);
    }

    #[test]
    fn rejects_bad_polygons() {
        let z = Vec3::ZERO;
        let x = Vec3::X;
        let y = Vec3::Y;
        assert_eq!(Polygon::new(&[z, x]), Err(PolygonError::VertexCount(2)));
        assert!(matches!(
            Polygon::new(&[z, x, Vec3::new(f64::NAN, 0.0, 0.0)]),
            Err(PolygonError::NotFinite { index: 2, .. })
        ));
        assert_eq!(Polygon::new(&[z, x, 2.0 * x]), Err(PolygonError::ZeroArea));
        assert!(matches!(
            Polygon::new(&[z, x, x + y + 0.1 * Vec3::Z, y]),
            Err(PolygonError::NonPlanar { .. })
        ));
        // A dart: one reflex vertex.
        let dart = [z, 2.0 * x, x + 0.5 * y, x + 2.0 * y];
        assert_eq!(Polygon::new(&dart), Err(PolygonError::NonConvex));
    }

    #[test]
    fn subdivision_preserves_area_and_orientation() {
        let t = Polygon::new(&[Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.3)]).unwrap();
        for p in [unit_square(), t] {
            for k in 1..6 {
                let parts = p.subdivide(k);
                assert_eq!(parts.len(), (k * k) as usize);
                let area: f64 = parts.iter().map(Polygon::area).sum();
                assert_relative_eq!(area, p.area(), max_relative = 1e-13);
                for part in &parts {
                    assert!(part.normal().dot(p.normal()) > 1.0 - 1e-12);
                    assert_relative_eq!(part.area(), p.area() / (k * k) as f64, max_relative = 1e-9);
                }
            }
        }
    }
}
