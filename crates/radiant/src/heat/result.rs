//! Results of a net-radiation solve: per node, per surface, and the
//! checks that come with them (energy balance, closure, convergence).

use super::factors::Nodes;
use std::time::Duration;

/// How far the factor rows are from closing the enclosure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Closure {
    /// max_i |1 - Σ_j F_ij| over the patch rows.
    pub max_deviation: f64,
    /// The patch with that deviation.
    pub worst_patch: usize,
    /// Σ_i A_i (1 - Σ_j F_ij) / Σ_i A_i: the area-weighted fraction of
    /// emitted energy that leaves through openings (negative when the rows
    /// sum to more than one on average).
    pub open_fraction: f64,
}

impl Closure {
    /// The closure of rows with sums `row_sums` over patches of `areas`.
    pub fn from_row_sums(row_sums: &[f64], areas: &[f64]) -> Closure {
        let (worst_patch, max_deviation) = row_sums
            .iter()
            .map(|s| (1.0 - s).abs())
            .enumerate()
            .fold((0, 0.0), |best, (i, d)| if d > best.1 { (i, d) } else { best });
        let total: f64 = areas.iter().sum();
        let open: f64 = row_sums.iter().zip(areas).map(|(s, a)| a * (1.0 - s)).sum();
        Closure { max_deviation, worst_patch, open_fraction: open / total }
    }
}

/// What became of the factor matrix before the solve.
#[derive(Clone, Debug, PartialEq)]
pub enum CorrectionOutcome {
    /// Not decided yet.
    Pending,
    /// The geometry is open: rows that do not sum to one see the
    /// surroundings, nothing is corrected.
    Open,
    /// Made exactly reciprocal and closed by the least weighted change;
    /// `max_change` = max |F'_ij − F_ij|.
    Applied { max_change: f64 },
    /// A closed enclosure whose patch rows are recomputed (the matrix is
    /// not kept), so they are used as computed.
    RowsRecomputed,
    /// The correction was impossible (why); the raw matrix is used.
    Failed(String),
}

/// How far the raw factors of a closed enclosure were from closure and
/// reciprocity, and what was done about it.
#[derive(Clone, Debug, PartialEq)]
pub struct FactorCorrection {
    /// Solved as a closed enclosure: the geometry is one
    /// ([`super::enclosure_shape`]), or the case requires it.
    pub closed: bool,
    /// max_i |1 − Σ_j F_ij| over the node rows before the correction.
    pub closure_before: f64,
    /// Σ_i A_i |1 − Σ_j F_ij| / Σ_i A_i before.
    pub closure_mean_before: f64,
    /// max |A_i F_ij − A_j F_ji| / max A_i F_ij before (0 when rows are
    /// not kept).
    pub reciprocity_before: f64,
    pub outcome: CorrectionOutcome,
    /// Σ_j J_j (A_j − Σ_i A_i F_ij) with the raw factors and the solved
    /// radiosities (W): the power the raw matrix would have created (> 0)
    /// or lost, i.e. by how much its heat rates would not balance.
    pub raw_imbalance: f64,
}

impl FactorCorrection {
    /// Measures the raw node `matrix` (row-major over `areas`), or the raw
    /// patch `closure` when the matrix is not kept.
    pub(crate) fn measure(
        matrix: Option<&[f64]>,
        areas: &[f64],
        closure: Closure,
        closed: bool,
    ) -> FactorCorrection {
        let n = areas.len();
        let total: f64 = areas.iter().sum();
        let (closure_before, closure_mean_before, reciprocity_before) = match matrix {
            Some(m) => {
                let deviation: Vec<f64> =
                    m.chunks(n.max(1)).map(|r| (1.0 - r.iter().sum::<f64>()).abs()).collect();
                let mean = deviation.iter().zip(areas).map(|(d, a)| d * a).sum::<f64>() / total;
                let mut largest: f64 = 0.0;
                let mut worst: f64 = 0.0;
                for i in 0..n {
                    for j in 0..n {
                        let g = areas[i] * m[i * n + j];
                        largest = largest.max(g);
                        worst = worst.max((g - areas[j] * m[j * n + i]).abs());
                    }
                }
                let reciprocity = if largest > 0.0 { worst / largest } else { 0.0 };
                (deviation.iter().copied().fold(0.0, f64::max), mean, reciprocity)
            }
            None => (closure.max_deviation, closure.open_fraction.abs(), 0.0),
        };
        FactorCorrection {
            closed,
            closure_before,
            closure_mean_before,
            reciprocity_before,
            outcome: CorrectionOutcome::Pending,
            raw_imbalance: 0.0,
        }
    }
}

/// The solver that produced a solution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// LU factorisation of the dense N x N system (nalgebra).
    Direct,
    /// Gauss-Seidel sweeps with rows recomputed every sweep (Rushmeier, Baum & Hall 1991).
    #[default]
    GaussSeidel,
    /// Progressive shooting of the largest unshot power (Southwell).
    Shooting,
}

/// Why an iterative solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// The residual fell under the tolerance (always so for `Direct`).
    Converged,
    /// The progress callback asked to stop.
    Stopped,
    /// The iteration limit was reached first.
    IterationLimit,
}

/// Results at one node (surface or patch). SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeResult {
    /// Mesh surface the node belongs to (the surface itself for surface nodes).
    pub surface: u32,
    /// m².
    pub area: f64,
    /// Total hemispherical emissivity at the node's temperature.
    pub emissivity: f64,
    /// K.
    pub temperature: f64,
    /// Net flux leaving, q = J - H (W/m²).
    pub heat_flux: f64,
    /// Q = q A (W).
    pub heat_rate: f64,
    /// J (W/m²), summed over bands.
    pub radiosity: f64,
    /// H (W/m²), summed over bands.
    pub irradiance: f64,
}

/// A solved net-radiation problem.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatSolution {
    pub method: Method,
    pub nodes: Nodes,
    /// Mesh surface names, indexed by [`NodeResult::surface`].
    pub surface_names: Vec<String>,
    pub node_results: Vec<NodeResult>,
    /// Sweeps (Gauss-Seidel), shots (shooting) or factorisations (direct),
    /// summed over bands and temperature iterations.
    pub iterations: usize,
    /// Outer temperature iterations of a banded problem with known-flux
    /// surfaces (1 otherwise).
    pub temperature_iterations: usize,
    pub termination: Termination,
    /// (Σ_i Q_i - Q_open) / (Σ_i |Q_i| + |Q_open|): zero for an exact
    /// solution with reciprocal factors.
    pub energy_residual: f64,
    /// Q_open = Σ_i A_i (1 - Σ_j F_ij) (J_i - σT_amb⁴): net power (W) lost
    /// through openings.
    pub open_heat_rate: f64,
    pub closure: Closure,
    /// The closure and reciprocity correction of the factors.
    pub correction: FactorCorrection,
    /// The specular paths traced, when some surface has a specular
    /// fraction (the factors are then specular exchange factors).
    pub specular: Option<super::specular::SpecularReport>,
    pub elapsed: Duration,
}

/// One line of the surface results CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceRow {
    pub surface: String,
    /// m².
    pub area: f64,
    /// Area-weighted mean emissivity.
    pub emissivity: f64,
    /// Area-weighted mean temperature (K).
    pub temperature: f64,
    /// heat_rate / area (W/m²), positive when net energy leaves.
    pub heat_flux: f64,
    /// W.
    pub heat_rate: f64,
    /// Area-weighted mean radiosity (W/m²).
    pub radiosity: f64,
    /// Area-weighted mean irradiance (W/m²).
    pub irradiance: f64,
}

impl SurfaceRow {
    /// The CSV header of [`SurfaceRow::values`] after the name.
    pub const CSV_HEADER: &'static str =
        "surface,area,emissivity,temperature,heat_flux,heat_rate,radiosity,irradiance";

    /// The numeric columns in CSV order.
    pub fn values(&self) -> [f64; 7] {
        [
            self.area,
            self.emissivity,
            self.temperature,
            self.heat_flux,
            self.heat_rate,
            self.radiosity,
            self.irradiance,
        ]
    }
}

impl HeatSolution {
    /// Totals per mesh surface: areas and heat rates add; emissivity,
    /// temperature, radiosity and irradiance are area-weighted means (so
    /// J A and H A add up too).
    pub fn surface_rows(&self) -> Vec<SurfaceRow> {
        let mut sums = vec![[0.0; 6]; self.surface_names.len()];
        for r in &self.node_results {
            let s = &mut sums[r.surface as usize];
            let weighted = [r.area, r.emissivity, r.temperature, r.heat_rate, r.radiosity, r.irradiance];
            for (k, w) in weighted.iter().enumerate() {
                s[k] += if k == 0 || k == 3 { *w } else { w * r.area };
            }
        }
        self.surface_names
            .iter()
            .zip(sums)
            .map(|(name, [a, e, t, q, j, h])| SurfaceRow {
                surface: name.clone(),
                area: a,
                emissivity: e / a,
                temperature: t / a,
                heat_flux: q / a,
                heat_rate: q,
                radiosity: j / a,
                irradiance: h / a,
            })
            .collect()
    }

    /// The results of the mesh surface named `name`.
    pub fn surface(&self, name: &str) -> Option<SurfaceRow> {
        self.surface_rows().into_iter().find(|r| r.surface == name)
    }
}
