//! From world triangles to what the scan converter draws: eye
//! coordinates, clipping, the sample-grid polygon, the 1/d plane and the
//! perspective-correct shading planes of each triangle, binned by band.
//!
//! Eye coordinates (a, b, d) scale the camera's image axes so the view
//! frustum is |a| <= d, |b| <= d: d is the distance along the view axis
//! (length unit), a = (q · right) / tan(θ_x / 2) and b likewise, for q the
//! offset from the eye. That is the frustum of the hemi-cube's top face, so
//! its clipper serves unchanged, with the same near plane policy (1e-7 x
//! the mesh diagonal, below the f32 depth resolution). The sample grid is
//! (W k) x (H k), x right and y down: x = (a/d + 1) W k / 2,
//! y = (1 - b/d) H k / 2, matching [`Camera::direction`].

use super::tile::BAND_ROWS;
use super::{BackFaces, GouraudMesh, MAX_SAMPLE_EXTENT, MAX_SAMPLES, RasterError};
use crate::formfactor::hemicube::{DepthPlane, FacePolygon, MAX_CLIPPED, ScreenPolygon, clip_to_frustum};
use crate::geom::{Aabb, Vec3};
use crate::material::Rgb;
use crate::render::Camera;

/// Near plane distance relative to the mesh diagonal (hemi-cube policy).
const NEAR: f64 = 1e-7;

/// f(x, y) = x_coef x + y_coef y + constant over sample coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Affine {
    pub x: f64,
    pub y: f64,
    pub c: f64,
}

impl Affine {
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        self.x * x + self.y * y + self.c
    }
}

/// The radiance over a triangle, L(x, y) = numerator(x, y) /
/// denominator(x, y) per band: Σ_k L_k (r · e_k) over r · N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shade {
    pub numerator: [Affine; 3],
    pub denominator: Affine,
}

impl Shade {
    /// The radiance at sample coordinates (x, y).
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> Rgb {
        let inverse = 1.0 / self.denominator.at(x, y);
        Rgb::from_array(self.numerator.map(|n| n.at(x, y) * inverse))
    }
}

/// One triangle, clipped and projected to the sample grid.
#[derive(Clone, Copy, Debug)]
pub struct Projected {
    pub screen: ScreenPolygon,
    pub depth: DepthPlane,
    pub shade: Shade,
}

/// The camera as a map from world points to eye and sample coordinates.
#[derive(Clone, Copy, Debug)]
struct Eye {
    origin: Vec3,
    forward: Vec3,
    /// Image right and up over tan of the half field of view per axis.
    right: Vec3,
    up: Vec3,
    /// Half the sample grid's width and height.
    half: [f64; 2],
}

impl Eye {
    /// Recovers the camera's linear map from [`Camera::direction`], which
    /// is the normalised `forward + s_x half_w right + s_y half_h up`.
    fn new(camera: &Camera, samples: u32) -> Eye {
        let (w, h) = (camera.width() as f64, camera.height() as f64);
        let forward = camera.direction(0.5 * w, 0.5 * h);
        let axis = |d: Vec3| {
            let scaled = d / d.dot(forward) - forward;
            scaled / scaled.length_squared()
        };
        let (right, up) = (axis(camera.direction(w, 0.5 * h)), axis(camera.direction(0.5 * w, 0.0)));
        let k = samples as f64;
        Eye { origin: camera.eye(), forward, right, up, half: [0.5 * w * k, 0.5 * h * k] }
    }

    /// Eye coordinates (a, b, d) of a world point.
    fn view(&self, p: Vec3) -> Vec3 {
        let q = p - self.origin;
        Vec3::new(q.dot(self.right), q.dot(self.up), q.dot(self.forward))
    }

    /// r · v for the view ray r = (s_a, s_b, 1) through sample point
    /// (x, y), s_a = x / half_w - 1, s_b = 1 - y / half_h.
    fn along_ray(&self, v: Vec3) -> Affine {
        Affine { x: v.x / self.half[0], y: -v.y / self.half[1], c: v.z - v.x + v.y }
    }

    /// Sample coordinates of an eye-space point with d > 0.
    fn screen(&self, [a, b, d]: [f64; 3]) -> [f64; 2] {
        [(a / d + 1.0) * self.half[0], (1.0 - b / d) * self.half[1]]
    }
}

/// The projected triangles of a mesh (by mesh index; `None` for those
/// out of view or degenerate) and, per band of [`BAND_ROWS`] pixel rows,
/// the ids of those reaching it (ascending).
#[derive(Clone, Debug)]
pub struct Views {
    /// Samples per pixel axis, k.
    pub samples: usize,
    /// Sample grid width, W k.
    pub width: usize,
    pub triangles: Vec<Option<Projected>>,
    pub bins: Vec<Vec<u32>>,
}

impl Views {
    pub fn new(
        mesh: &GouraudMesh,
        camera: &Camera,
        samples: u32,
        back_faces: BackFaces,
    ) -> Result<Views, RasterError> {
        if !(1..=MAX_SAMPLES).contains(&samples) {
            return Err(RasterError::Samples(samples));
        }
        let (w, h) = (camera.width(), camera.height());
        if w.max(h) as u64 * samples as u64 > MAX_SAMPLE_EXTENT {
            return Err(RasterError::TooLarge(w, h, samples));
        }
        if mesh.triangles.len() >= u32::MAX as usize {
            return Err(RasterError::TooManyTriangles(mesh.triangles.len()));
        }
        let eye = Eye::new(camera, samples);
        let near = NEAR * diagonal(&mesh.triangles);
        let triangles: Vec<Option<Projected>> = (mesh.triangles.iter().zip(&mesh.radiance))
            .map(|(t, l)| project(&eye, near, t, l, back_faces))
            .collect();
        let k = samples as usize;
        let bands = (h as usize).div_ceil(BAND_ROWS);
        let mut bins = vec![Vec::new(); bands];
        for (id, t) in triangles.iter().enumerate().filter_map(|(id, t)| Some((id, t.as_ref()?))) {
            for band in bands_reached(&t.screen, BAND_ROWS * k, bands) {
                bins[band].push(id as u32);
            }
        }
        Ok(Views { samples: k, width: w as usize * k, triangles, bins })
    }
}

/// The diagonal of the triangles' bounding box (length unit).
fn diagonal(triangles: &[[Vec3; 3]]) -> f64 {
    Aabb::from_points(triangles.iter().flatten()).extent().length()
}

/// Clips and projects one triangle; `None` when it misses the view, is
/// degenerate or edge-on (det(A, B, C) = 0: it covers no sample), or is a
/// back face that `back_faces` culls.
fn project(
    eye: &Eye,
    near: f64,
    world: &[Vec3; 3],
    radiance: &[Rgb; 3],
    back_faces: BackFaces,
) -> Option<Projected> {
    let front = (world[1] - world[0]).cross(world[2] - world[0]).dot(world[0] - eye.origin) < 0.0;
    if !front && back_faces == BackFaces::Culled {
        return None;
    }
    let [a, b, c] = world.map(|p| eye.view(p));
    let normal = (b - a).cross(c - a);
    let det = a.dot(normal);
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let clipped =
        clip_to_frustum(&FacePolygon::new(&[a.to_array(), b.to_array(), c.to_array()]), false, near)?;
    let mut screen = ScreenPolygon { points: [[0.0; 2]; MAX_CLIPPED], len: clipped.len };
    for (out, v) in screen.points.iter_mut().zip(clipped.vertices()) {
        *out = eye.screen(*v);
    }
    // 1/d = (r · N) / det on the triangle's plane (p = d r, p · N = det).
    let w = eye.along_ray(normal / det);
    let depth = DepthPlane { x_coef: w.x, y_coef: w.y, constant: w.c };
    let edges = [b.cross(c), c.cross(a), a.cross(b)];
    let band = |k: usize| {
        let weighted = (0..3).fold(Vec3::ZERO, |s, v| s + radiance[v].to_array()[k] * edges[v]);
        if front { eye.along_ray(weighted) } else { Affine::default() }
    };
    let shade = Shade { numerator: [band(0), band(1), band(2)], denominator: eye.along_ray(normal) };
    Some(Projected { screen, depth, shade })
}

/// The bands of `band_samples` sample rows that a polygon's rows of
/// sample centres can reach (conservative; the fill rule decides).
fn bands_reached(screen: &ScreenPolygon, band_samples: usize, bands: usize) -> std::ops::Range<usize> {
    let ys = screen.points[..screen.len].iter().map(|p| p[1]);
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| (lo.min(y), hi.max(y)));
    let band = |y: f64| ((y.max(0.0) / band_samples as f64) as usize).min(bands);
    band(lo)..(band(hi) + 1).min(bands)
}
