//! Delta form factors: the form factor from the hemi-cube's base point to
//! each of its pixels (Rushmeier, Baum & Hall 1991: "The form factor associated
//! with each pixel is generally referred to as a delta-form factor").
//!
//! Each pixel's factor is computed *exactly*, as the factor from a
//! differential area to the pixel's rectangle, by the contour integral for a
//! point to a polygon (Siegel & Howell, "Thermal Radiation Heat Transfer",
//! the differential-area-to-polygon formula; Baum et al. 1989, eq. 5):
//!
//! F_dA→P = (1 / 2π) Σ_k β_k (n · (v_k × v_{k+1}) / |v_k × v_{k+1}|),
//!
//! with v_k the polygon's vertices relative to the point, β_k the angle
//! between v_k and v_{k+1}, and n the point's unit normal. The pixels tile
//! the hemi-cube, whose projection onto the unit hemisphere is the whole
//! hemisphere, so the exact factors sum to 1 (up to rounding, about
//! n_pixels · ε). The classical midpoint formulas of Cohen & Greenberg
//! 1985, ΔF = ΔA / (π (x² + y² + 1)²) on the top face and
//! ΔF = z ΔA / (π (y² + z² + 1)²) on a side face, agree with these to
//! O(1/R²) relative but do not sum to 1 exactly.
//!
//! Layout (hemi-cube coordinates, unit half-width, z along the normal): the
//! top face is R × R pixels over [-1,1]² at z = 1; each side face is R
//! columns × R/2 rows over a ∈ [-1,1], b = z ∈ [0,1] at unit distance. Pixel
//! (c, r) of a face has index r·R + c (scan order), centre
//! (-1 + (c + ½)·2/R, -1 + (r + ½)·2/R) on the top and
//! (-1 + (c + ½)·2/R, (r + ½)·2/R) on a side. The four side faces have the
//! same factors in their own (a, b) coordinates, so one table serves them.

use super::{Face, HemicubeError};
use crate::geom::Vec3;
use std::f64::consts::PI;

/// Largest resolution accepted: a 8192 hemi-cube already has 2·10⁸ pixels
/// (1.6 GB of factors); anything larger is a typo.
pub const MAX_RESOLUTION: u32 = 8192;

/// Exact delta form factors and their per-face cumulative sums for one
/// hemi-cube resolution R (dimensionless fractions of the hemisphere).
#[derive(Clone, Debug)]
pub struct DeltaFormFactors {
    resolution: u32,
    top: FaceFactors,
    side: FaceFactors,
}

/// The factors of one face in scan order, and their running sums.
#[derive(Clone, Debug)]
struct FaceFactors {
    delta: Vec<f64>,
    cumulative: Vec<f64>,
}

impl FaceFactors {
    fn new(delta: Vec<f64>) -> FaceFactors {
        let cumulative = running_sums(&delta);
        FaceFactors { delta, cumulative }
    }
}

/// Prefix sums, each correctly rounded up to about one ulp: Neumaier's
/// compensated summation keeps the error of every prefix at O(ε) relative,
/// independent of its length, so a difference of two prefixes (a run in
/// the pixel-coherence sum) has an absolute error of a few ε.
fn running_sums(values: &[f64]) -> Vec<f64> {
    let (mut sum, mut compensation) = (0.0f64, 0.0f64);
    values
        .iter()
        .map(|&v| {
            let t = sum + v;
            compensation += if sum.abs() >= v.abs() { (sum - t) + v } else { (v - t) + sum };
            sum = t;
            sum + compensation
        })
        .collect()
}

impl DeltaFormFactors {
    /// Computes the factors for resolution `resolution` (even, 2 to
    /// [`MAX_RESOLUTION`]).
    pub fn new(resolution: u32) -> Result<DeltaFormFactors, HemicubeError> {
        validate_resolution(resolution)?;
        let r = resolution as usize;
        let pixel = 2.0 / resolution as f64;
        let top = pixels(r, r, |c, row| {
            let (x0, y0) = (-1.0 + c as f64 * pixel, -1.0 + row as f64 * pixel);
            rectangle_factor([x0, x0 + pixel], [y0, y0 + pixel], |a, b| Vec3::new(a, b, 1.0))
        });
        let side = pixels(r, r / 2, |c, row| {
            let (a0, b0) = (-1.0 + c as f64 * pixel, row as f64 * pixel);
            rectangle_factor([a0, a0 + pixel], [b0, b0 + pixel], |a, b| Vec3::new(1.0, a, b))
        });
        Ok(DeltaFormFactors { resolution, top: FaceFactors::new(top), side: FaceFactors::new(side) })
    }

    /// The resolution R: pixels along a full edge of the top face.
    pub fn resolution(&self) -> u32 {
        self.resolution
    }

    /// Delta factors of one face in scan order (R × R on the top, R × R/2
    /// on a side).
    pub fn face(&self, face: Face) -> &[f64] {
        &self.factors(face).delta
    }

    /// Cumulative factors of one face: entry q is the sum of the face's
    /// delta factors 0..=q in scan order (Rushmeier, Baum & Hall 1991).
    pub fn cumulative(&self, face: Face) -> &[f64] {
        &self.factors(face).cumulative
    }

    /// Smallest delta factor (a top-face corner pixel): F / δ_min bounds
    /// the number of pixels a factor F can be made of.
    pub fn min_delta(&self) -> f64 {
        self.top.delta.iter().chain(&self.side.delta).copied().fold(f64::INFINITY, f64::min)
    }

    /// Sum over the whole hemi-cube (1 up to rounding).
    pub fn total(&self) -> f64 {
        Face::ALL.iter().map(|&f| self.cumulative(f).last().copied().unwrap_or(0.0)).sum()
    }

    fn factors(&self, face: Face) -> &FaceFactors {
        if face == Face::Top { &self.top } else { &self.side }
    }
}

/// Checks that `resolution` is even and in 2..=[`MAX_RESOLUTION`].
pub fn validate_resolution(resolution: u32) -> Result<(), HemicubeError> {
    if resolution < 2 || !resolution.is_multiple_of(2) {
        return Err(HemicubeError::Resolution(resolution));
    }
    if resolution > MAX_RESOLUTION {
        return Err(HemicubeError::ResolutionTooLarge(resolution));
    }
    Ok(())
}

fn pixels(columns: usize, rows: usize, factor: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    (0..rows).flat_map(|r| (0..columns).map(move |c| (c, r))).map(|(c, r)| factor(c, r)).collect()
}

/// Factor from a differential area at the origin with normal +z to the
/// rectangle {point(a, b) : a ∈ a_range, b ∈ b_range}.
fn rectangle_factor(a: [f64; 2], b: [f64; 2], point: impl Fn(f64, f64) -> Vec3) -> f64 {
    let corners = [point(a[0], b[0]), point(a[1], b[0]), point(a[1], b[1]), point(a[0], b[1])];
    point_polygon_factor(Vec3::Z, &corners)
}

/// The contour integral (1/2π) Σ β_k n·(v_k × v_{k+1})/|v_k × v_{k+1}|
/// for vertices relative to the point and unit normal `normal`: the
/// unoccluded factor from the differential area to the polygon, for a
/// polygon wholly above the point's plane (the sum's sign only tells the
/// winding; the absolute value is returned).
pub(super) fn point_polygon_factor(normal: Vec3, vertices: &[Vec3]) -> f64 {
    let n = vertices.len();
    let sum: f64 = (0..n)
        .map(|k| {
            let (p, q) = (vertices[k], vertices[(k + 1) % n]);
            let cross = p.cross(q);
            let sine = cross.length();
            let angle = sine.atan2(p.dot(q));
            angle * cross.dot(normal) / sine
        })
        .sum();
    (sum / (2.0 * PI)).abs()
}

/// Cohen & Greenberg's midpoint delta factor of top-face pixel (c, row):
/// ΔA / (π (x² + y² + 1)²) at the pixel centre.
#[cfg(test)]
fn midpoint_top(resolution: u32, c: usize, row: usize) -> f64 {
    let pixel = 2.0 / resolution as f64;
    let (x, y) = (-1.0 + (c as f64 + 0.5) * pixel, -1.0 + (row as f64 + 0.5) * pixel);
    pixel * pixel / (PI * (x * x + y * y + 1.0).powi(2))
}

/// Cohen & Greenberg's midpoint delta factor of side-face pixel (c, row):
/// z ΔA / (π (y² + z² + 1)²) at the pixel centre.
#[cfg(test)]
fn midpoint_side(resolution: u32, c: usize, row: usize) -> f64 {
    let pixel = 2.0 / resolution as f64;
    let (y, z) = (-1.0 + (c as f64 + 0.5) * pixel, (row as f64 + 0.5) * pixel);
    z * pixel * pixel / (PI * (y * y + z * z + 1.0).powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_factors_sum_to_one() {
        for r in [2, 4, 10, 50, 128, 300] {
            let d = DeltaFormFactors::new(r).unwrap();
            let pixels = 3.0 * (r * r) as f64;
            // Each factor is good to a few ε relative; the compensated
            // running sums add no error of their own beyond ~ε.
            let bound = 8.0 * f64::EPSILON * pixels.sqrt().max(1.0);
            assert!((d.total() - 1.0).abs() < bound, "R = {r}: total {} (bound {bound:e})", d.total());
            let naive: f64 = Face::ALL.iter().flat_map(|&f| d.face(f)).sum();
            assert!((naive - 1.0).abs() < 4.0 * pixels * f64::EPSILON);
        }
    }

    #[test]
    fn top_face_holds_the_known_share() {
        // Point to a centred 2 x 2 square at unit height: four corner
        // rectangles A = B = 1 (Howell B-3), each
        // (1/2π)[A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))].
        let d = DeltaFormFactors::new(40).unwrap();
        let top: f64 = d.face(Face::Top).iter().sum();
        let s = 0.5f64.sqrt();
        let expected = 4.0 / (2.0 * PI) * 2.0 * s * s.atan();
        assert!((top - expected).abs() < 1e-13, "{top} vs {expected}");
    }

    #[test]
    fn midpoint_rule_agrees_to_second_order() {
        let worst = |r: u32| {
            let d = DeltaFormFactors::new(r).unwrap();
            let ru = r as usize;
            let mut worst: f64 = 0.0;
            for row in 0..ru {
                for c in 0..ru {
                    let exact = d.face(Face::Top)[row * ru + c];
                    worst = worst.max((midpoint_top(r, c, row) / exact - 1.0).abs());
                    if row < ru / 2 {
                        let exact = d.face(Face::PosX)[row * ru + c];
                        worst = worst.max((midpoint_side(r, c, row) / exact - 1.0).abs());
                    }
                }
            }
            worst
        };
        let (coarse, fine) = (worst(20), worst(40));
        // O(1/R²): halving the pixel quarters the relative difference.
        assert!(coarse < 4.0 / 400.0, "coarse {coarse}");
        let ratio = coarse / fine;
        assert!((3.5..4.5).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn cumulative_factors_run_in_scan_order() {
        let d = DeltaFormFactors::new(16).unwrap();
        for face in [Face::Top, Face::NegY] {
            let (delta, cum) = (d.face(face), d.cumulative(face));
            assert_eq!(delta.len(), cum.len());
            let mut sum = 0.0;
            for (q, (&f, &c)) in delta.iter().zip(cum).enumerate() {
                sum += f;
                assert!((c - sum).abs() <= 4.0 * (q + 1) as f64 * f64::EPSILON * sum);
                assert!(q == 0 || c >= cum[q - 1]);
            }
        }
        assert_eq!(d.face(Face::Top).len(), 256);
        assert_eq!(d.face(Face::PosY).len(), 128);
    }

    #[test]
    fn bad_resolutions_are_rejected() {
        assert_eq!(DeltaFormFactors::new(0).unwrap_err(), HemicubeError::Resolution(0));
        assert_eq!(DeltaFormFactors::new(7).unwrap_err(), HemicubeError::Resolution(7));
        assert_eq!(DeltaFormFactors::new(8194).unwrap_err(), HemicubeError::ResolutionTooLarge(8194));
        assert!(DeltaFormFactors::new(2).is_ok());
    }
}
