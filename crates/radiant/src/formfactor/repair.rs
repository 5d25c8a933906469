//! Closure repair that keeps reciprocity: the least change of the exchange
//! areas G_IJ = A_I F_IJ that makes every row sum to one.
//!
//! With S the symmetric part (a weighted mean of G_IJ and G_JI that favours
//! the smaller surface's row, weights 1/A²), the corrected matrix is
//! G'_IJ = S_IJ (1 + λ_I + λ_J): the minimiser of Σ (G'_IJ - S_IJ)² / S_IJ
//! subject to G' = G'ᵀ and Σ_J G'_IJ = A_I (a weighted least-squares
//! adjustment in the manner of van Leersum 1989 and Lawson 1995). The
//! weights make corrections proportional to each entry, so pairs that do
//! not see each other stay at zero. The multipliers solve the signless
//! Laplacian system (D + S) λ = r, D = diag(Σ_J S_IJ), r_I = A_I - Σ_J S_IJ,
//! here by conjugate gradients.

use super::SurfaceMatrix;
use serde::Serialize;
use thiserror::Error;

/// Relative residual at which the multipliers are accepted.
const TOLERANCE: f64 = 1e-13;

/// What the repair changed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RepairReport {
    /// max |F'_IJ - F_IJ|.
    pub max_change: f64,
    /// max |1 - Σ_J F_IJ| before the repair.
    pub closure_before: f64,
    /// max |1 - Σ_J F'_IJ| after it.
    pub closure_after: f64,
    /// Conjugate-gradient iterations.
    pub iterations: usize,
}

/// Why a matrix cannot be repaired.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RepairError {
    #[error("surface {0:?} sees nothing: its row cannot be scaled to sum to one")]
    EmptyRow(String),
    #[error("the closure errors are too large to repair without making factors negative (surface {0:?})")]
    WouldGoNegative(String),
    #[error("the correction did not converge (relative residual {0:.2e})")]
    NoConvergence(f64),
}

/// [`repair_exchange`]'s failures, by row index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RowRepairError {
    EmptyRow(usize),
    WouldGoNegative(usize),
    NoConvergence(f64),
}

impl RowRepairError {
    /// The error with rows named by `names`.
    pub fn named(self, names: &[String]) -> RepairError {
        match self {
            RowRepairError::EmptyRow(i) => RepairError::EmptyRow(names[i].clone()),
            RowRepairError::WouldGoNegative(i) => RepairError::WouldGoNegative(names[i].clone()),
            RowRepairError::NoConvergence(r) => RepairError::NoConvergence(r),
        }
    }
}

/// Enforces closure on `matrix` in place, keeping it reciprocal.
pub fn repair_closure(matrix: &mut SurfaceMatrix) -> Result<RepairReport, RepairError> {
    let areas = matrix.areas().to_vec();
    let names = matrix.names().to_vec();
    let n = matrix.len();
    let mut values = matrix.values().to_vec();
    let report = repair_exchange(&areas, &mut values).map_err(|e| e.named(&names))?;
    for i in 0..n {
        matrix.row_mut(i).copy_from_slice(&values[i * n..(i + 1) * n]);
    }
    Ok(report)
}

/// Enforces closure on the row-major N x N factors `values` of nodes with
/// `areas`, keeping them reciprocal (the least change of the module docs).
/// On failure `values` is left as it was.
pub fn repair_exchange(areas: &[f64], values: &mut [f64]) -> Result<RepairReport, RowRepairError> {
    let n = areas.len();
    let closure =
        |v: &[f64]| v.chunks_exact(n.max(1)).map(|r| (1.0 - r.iter().sum::<f64>()).abs()).fold(0.0, f64::max);
    let closure_before = closure(values);
    let symmetric: Vec<f64> = (0..n * n)
        .map(|k| {
            let (i, j) = (k / n, k % n);
            // Weights 1/A²: trust the row of the smaller surface, whose
            // point-sampled factors are the more accurate ones.
            let (wi, wj) = (areas[i].powi(-2), areas[j].powi(-2));
            (wi * areas[i] * values[k] + wj * areas[j] * values[j * n + i]) / (wi + wj)
        })
        .collect();
    let degree: Vec<f64> = symmetric.chunks_exact(n.max(1)).map(|r| r.iter().sum()).collect();
    if let Some(i) = degree.iter().position(|&d| d <= 0.0) {
        return Err(RowRepairError::EmptyRow(i));
    }
    let rhs: Vec<f64> = (0..n).map(|i| areas[i] - degree[i]).collect();
    let apply = |x: &[f64], out: &mut [f64]| {
        for i in 0..n {
            let row = &symmetric[i * n..(i + 1) * n];
            out[i] = degree[i] * x[i] + row.iter().zip(x).map(|(s, x)| s * x).sum::<f64>();
        }
    };
    let (lambda, iterations) = conjugate_gradient(apply, &rhs, 4 * n + 100)?;
    let mut corrected = vec![0.0; n * n];
    let mut max_change: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let f = symmetric[i * n + j] * (1.0 + lambda[i] + lambda[j]) / areas[i];
            if f < 0.0 {
                return Err(RowRepairError::WouldGoNegative(i));
            }
            max_change = max_change.max((f - values[i * n + j]).abs());
            corrected[i * n + j] = f;
        }
    }
    values.copy_from_slice(&corrected);
    Ok(RepairReport { max_change, closure_before, closure_after: closure(values), iterations })
}

/// Solves A x = b for a symmetric positive (semi-)definite operator `apply`.
fn conjugate_gradient(
    apply: impl Fn(&[f64], &mut [f64]),
    b: &[f64],
    max_iterations: usize,
) -> Result<(Vec<f64>, usize), RowRepairError> {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let n = b.len();
    let norm_b = dot(b, b).sqrt();
    let mut x = vec![0.0; n];
    if norm_b == 0.0 {
        return Ok((x, 0));
    }
    let mut r = b.to_vec();
    let mut p = r.clone();
    let mut ap = vec![0.0; n];
    let mut rr = dot(&r, &r);
    for iteration in 1..=max_iterations {
        apply(&p, &mut ap);
        let alpha = rr / dot(&p, &ap);
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        let rr_next = dot(&r, &r);
        if rr_next.sqrt() <= TOLERANCE * norm_b {
            return Ok((x, iteration));
        }
        for k in 0..n {
            p[k] = r[k] + (rr_next / rr) * p[k];
        }
        rr = rr_next;
    }
    Err(RowRepairError::NoConvergence(rr.sqrt() / norm_b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three_surfaces() -> SurfaceMatrix {
        // A perturbed exact enclosure: areas 1, 2, 3, rows not summing to 1,
        // slightly non-reciprocal, one pair (0, 0) that must stay zero.
        SurfaceMatrix::from_values(
            vec!["a".into(), "b".into(), "c".into()],
            vec![1.0, 2.0, 3.0],
            vec![0.0, 0.41, 0.57, 0.2, 0.18, 0.60, 0.19, 0.41, 0.37],
        )
    }

    #[test]
    fn closes_rows_keeps_reciprocity_and_zeros() {
        let mut m = three_surfaces();
        let report = repair_closure(&mut m).unwrap();
        assert!(report.closure_before > 0.01);
        assert!(report.closure_after < 1e-12, "{report:?}");
        for i in 0..3 {
            for j in 0..3 {
                let (gi, gj) = (m.areas()[i] * m.get(i, j), m.areas()[j] * m.get(j, i));
                assert!((gi - gj).abs() < 1e-14, "reciprocity {i} {j}");
            }
        }
        assert_eq!(m.get(0, 0), 0.0);
        assert!(report.max_change < 0.05);
    }

    #[test]
    fn an_exact_matrix_is_left_alone() {
        // Unit cube faces: F = 0.2 to each other face (area-symmetric).
        let n = 6;
        let values = (0..n * n).map(|k| if k / n == k % n { 0.0 } else { 0.2 }).collect();
        let mut m = SurfaceMatrix::from_values((0..n).map(|k| k.to_string()).collect(), vec![1.0; n], values);
        let before = m.clone();
        let report = repair_closure(&mut m).unwrap();
        assert!(report.max_change < 1e-15);
        assert_eq!(m.names(), before.names());
    }

    #[test]
    fn refuses_rows_that_see_nothing() {
        let mut m = SurfaceMatrix::from_values(vec!["x".into(), "y".into()], vec![1.0, 1.0], vec![0.0; 4]);
        assert_eq!(repair_closure(&mut m), Err(RepairError::EmptyRow("x".into())));
    }
}
