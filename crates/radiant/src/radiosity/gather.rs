//! Gathering solutions of the patch-level system B = E + ρ F B: Jacobi and
//! Gauss-Seidel sweeps with every row of factors recomputed from the engine
//! in every sweep (O(N) memory; Rushmeier, Baum & Hall 1991), and a dense direct
//! solve for small N, the reference the iterative methods are tested
//! against.

use super::RadiosityScene;
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::progress::{Flow, Progress};
use rayon::prelude::*;
use thiserror::Error;

/// Rows computed in parallel before they are applied in order.
const ROWS_PER_THREAD_PER_BLOCK: usize = 8;

/// Which sweep to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GatherMethod {
    /// Every patch from the previous sweep's values.
    Jacobi,
    /// Every patch from the newest values (converges about twice as fast).
    GaussSeidel,
}

/// How a gathering run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatherReport {
    pub sweeps: usize,
    /// max |B_new - B_old| / max |B| in the last sweep.
    pub change: f64,
    pub converged: bool,
}

/// Why the direct solve refused or failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DirectError {
    #[error(
        "{patches} patches need a dense {gib:.1} GiB matrix; the direct solve is limited to {limit} patches (use gathering or progressive refinement)"
    )]
    TooLarge { patches: usize, gib: f64, limit: usize },
    #[error("the system I - ρF is singular")]
    Singular,
}

/// Largest N for the dense direct solve (a 64-bit N x N matrix: 512 MB).
pub const DIRECT_LIMIT: usize = 8192;

/// Reflectance of each patch per band (its first element's, since a patch
/// lies in one surface).
fn patch_reflectance(scene: &RadiosityScene) -> Vec<f64> {
    (0..scene.patches().patches().len())
        .flat_map(|p| scene.reflectance(scene.elements_of(p).start).to_vec())
        .collect()
}

/// The rows `range` of `engine` in parallel, as sparse (j, F_ij) lists.
fn sparse_rows<E: FormFactorEngine>(engine: &E, range: std::ops::Range<usize>) -> Vec<Vec<(usize, f64)>> {
    let n = engine.mesh().patches().len();
    range
        .into_par_iter()
        .map_init(
            || (engine.workspace(), FormFactorRow::new(n)),
            |(ws, row), i| {
                engine.row(i, ws, row);
                row.nonzeros().collect()
            },
        )
        .collect()
}

/// Iterates B = E + ρ F B over the patches of `scene` with rows from
/// `engine` (whose mesh must be `scene.patches()`), from B = E, until the
/// relative change is below `tolerance` or `max_sweeps`. Returns the patch
/// radiosity (patch-major, per band).
pub fn gather<E: FormFactorEngine>(
    scene: &RadiosityScene,
    engine: &E,
    method: GatherMethod,
    tolerance: f64,
    max_sweeps: usize,
    progress: &dyn Progress,
) -> (Vec<f64>, GatherReport) {
    let n = scene.patches().patches().len();
    assert_eq!(engine.mesh().patches().len(), n, "the engine must be built on the scene's patches");
    let bands = scene.bands();
    let rho = patch_reflectance(scene);
    let emission: Vec<f64> = (0..n).flat_map(|p| scene.emission(p).to_vec()).collect();
    let mut b = emission.clone();
    let mut report = GatherReport { sweeps: 0, change: f64::INFINITY, converged: false };
    let block = ROWS_PER_THREAD_PER_BLOCK * rayon::current_num_threads();
    while report.sweeps < max_sweeps {
        let previous = b.clone();
        let mut start = 0;
        while start < n {
            let end = (start + block).min(n);
            let rows = sparse_rows(engine, start..end);
            for (i, row) in (start..end).zip(rows) {
                for band in 0..bands {
                    let irradiance =
                        |source: &[f64]| row.iter().map(|&(j, f)| f * source[j * bands + band]).sum::<f64>();
                    let h =
                        if method == GatherMethod::Jacobi { irradiance(&previous) } else { irradiance(&b) };
                    b[i * bands + band] = emission[i * bands + band] + rho[i * bands + band] * h;
                }
            }
            start = end;
        }
        report.sweeps += 1;
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
        report.change = b.iter().zip(&previous).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale;
        if report.change <= tolerance {
            report.converged = true;
            break;
        }
        if progress.advance(report.sweeps, max_sweeps) == Flow::Stop {
            break;
        }
    }
    (b, report)
}

/// Solves (I - ρF) B = E densely (LU with partial pivoting) on the patches
/// of `scene`, with rows from `engine`.
pub fn solve_direct<E: FormFactorEngine>(
    scene: &RadiosityScene,
    engine: &E,
) -> Result<Vec<f64>, DirectError> {
    let n = scene.patches().patches().len();
    if n > DIRECT_LIMIT {
        return Err(DirectError::TooLarge {
            patches: n,
            gib: (n * n * 8) as f64 / (1u64 << 30) as f64,
            limit: DIRECT_LIMIT,
        });
    }
    let bands = scene.bands();
    let rho = patch_reflectance(scene);
    let rows = sparse_rows(engine, 0..n);
    let mut out = vec![0.0; n * bands];
    for band in 0..bands {
        let mut system = nalgebra::DMatrix::<f64>::identity(n, n);
        for (i, row) in rows.iter().enumerate() {
            for &(j, f) in row {
                system[(i, j)] -= rho[i * bands + band] * f;
            }
        }
        let rhs = nalgebra::DVector::from_iterator(n, (0..n).map(|p| scene.emission(p)[band]));
        let solution = system.lu().solve(&rhs).ok_or(DirectError::Singular)?;
        for p in 0..n {
            out[p * bands + band] = solution[p];
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::system::tests::cube_scene;
    use super::super::tests::DenseShooter;
    use super::super::{ProgressiveRefinement, StopRule};
    use super::*;
    use crate::progress::Silent;

    #[test]
    fn jacobi_gauss_seidel_direct_and_progressive_agree() {
        let scene = cube_scene([0.8, 0.4], 1);
        let shooter = DenseShooter::exact_cube(&scene);
        let engine = shooter.patch_engine(&scene);
        let direct = solve_direct(&scene, &engine).unwrap();
        let (jacobi, rj) = gather(&scene, &engine, GatherMethod::Jacobi, 1e-13, 1000, &Silent);
        let (seidel, rs) = gather(&scene, &engine, GatherMethod::GaussSeidel, 1e-13, 1000, &Silent);
        assert!(rj.converged && rs.converged);
        assert!(rs.sweeps < rj.sweeps, "Gauss-Seidel {} sweeps vs Jacobi {}", rs.sweeps, rj.sweeps);
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        prr.run(&StopRule { unshot_fraction: 1e-14, ..StopRule::default() }, |_, _| Flow::Continue);
        for k in 0..direct.len() {
            for other in [jacobi[k], seidel[k], prr.state().radiosity[k]] {
                assert!(
                    (other - direct[k]).abs() < 1e-10 * direct[k].abs().max(1.0),
                    "{k}: {other} vs {}",
                    direct[k]
                );
            }
        }
    }
}
