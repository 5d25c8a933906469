//! Distances between two view-factor matrices of the same mesh, as used to
//! compare with View3D (data/reference/README.md): the
//! area-weighted mean over rows of Σ_J |F_IJ - F_IJ(ref)|, and the largest
//! entry error.

use serde::Serialize;

/// How far a matrix is from a reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MatrixError {
    /// Σ_I A_I Σ_J |F_IJ - R_IJ| / Σ_I A_I.
    pub mean_row_l1: f64,
    /// max_IJ |F_IJ - R_IJ|.
    pub max_entry: f64,
    /// Where the largest entry error is.
    pub worst: (usize, usize),
}

/// Compares row-major S x S matrices `f` and `reference` with row areas.
///
/// # Panics
/// If the lengths disagree.
pub fn matrix_error(f: &[f64], reference: &[f64], areas: &[f64]) -> MatrixError {
    let s = areas.len();
    assert_eq!(f.len(), s * s);
    assert_eq!(reference.len(), s * s);
    let mut weighted = 0.0;
    let mut max_entry: f64 = 0.0;
    let mut worst = (0, 0);
    for i in 0..s {
        let mut l1 = 0.0;
        for j in 0..s {
            let e = (f[i * s + j] - reference[i * s + j]).abs();
            l1 += e;
            if e > max_entry {
                max_entry = e;
                worst = (i, j);
            }
        }
        weighted += areas[i] * l1;
    }
    MatrixError { mean_row_l1: weighted / areas.iter().sum::<f64>(), max_entry, worst }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_rows_by_area() {
        let reference = [0.0, 1.0, 1.0, 0.0];
        let f = [0.0, 0.9, 1.0, 0.2];
        let e = matrix_error(&f, &reference, &[1.0, 3.0]);
        // rows: 0.1 (area 1) and 0.2 (area 3): (0.1 + 0.6) / 4
        assert!((e.mean_row_l1 - 0.175).abs() < 1e-15);
        assert!((e.max_entry - 0.2).abs() < 1e-15);
        assert_eq!(e.worst, (1, 1));
    }
}
