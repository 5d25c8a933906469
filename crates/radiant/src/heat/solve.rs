//! Solving a net-radiation problem: options, progress, and the driver that
//! sets up one gray system per wavelength band and runs the chosen solver.
//!
//! Banded (non-gray) problems solve one gray problem per band with band
//! emissive powers F_b(T) σT⁴ (see [`super::banded`]) and add the fluxes.
//! A known-flux surface does not know how its flux splits between bands,
//! so those problems iterate ([`super::temperature`]).

use super::STEFAN_BOLTZMANN;
use super::banded::Bands;
use super::direct::{direct_memory_bytes, solve_direct};
use super::enclosure::enclosure_shape;
use super::factors::{FactorPolicy, NodeFactors, Nodes};
use super::gauss_seidel::gauss_seidel;
use super::gray::{GrayOutcome, GrayState, GraySystem, known_flux_emissive_power, net_flux};
use super::problem::{Boundary, HeatProblem, Openings, ProblemError};
use super::result::{HeatSolution, Method, NodeResult, Termination};
use super::shooting::shoot;
use super::specular::SpecularOptions;
use super::temperature::{FluxSplit, flux_temperature};
use crate::formfactor::FormFactorEngine;
use crate::progress::Flow;
use std::time::Instant;
use thiserror::Error;

/// How to solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    pub method: Method,
    pub nodes: Nodes,
    /// Iterations stop when max |ΔJ| / max |J| (Gauss-Seidel update or
    /// unshot radiosity) is at most this; the banded temperature loop when
    /// max |ΔT| / T is.
    pub tolerance: f64,
    /// Sweeps for Gauss-Seidel; shooting may shoot `max_iterations x N`
    /// times; temperature iterations of banded problems.
    pub max_iterations: usize,
    /// The direct solver refuses more nodes than this.
    pub max_direct_nodes: usize,
    /// How specular paths are traced (problems with a specular surface).
    pub specular: SpecularOptions,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            method: Method::default(),
            nodes: Nodes::default(),
            tolerance: 1e-10,
            max_iterations: 10_000,
            max_direct_nodes: 4096,
            specular: SpecularOptions::default(),
        }
    }
}

/// What the progress callback sees after each sweep or shot.
#[derive(Clone, Copy, Debug)]
pub struct Progress<'a> {
    pub method: Method,
    /// Band being solved, of `band_count`.
    pub band: usize,
    pub band_count: usize,
    /// Outer temperature iteration (banded problems with known fluxes).
    pub temperature_iteration: usize,
    /// Sweep or shot within this band's solve.
    pub iteration: usize,
    /// max |ΔJ| / max |J| after it.
    pub residual: f64,
    /// This band's current radiosity per node (W/m²).
    pub radiosity: &'a [f64],
    /// This band's current irradiance per node (W/m²).
    pub irradiance: &'a [f64],
}

/// Why a problem could not be solved.
#[derive(Debug, Error, PartialEq)]
pub enum SolveError {
    #[error(transparent)]
    Problem(#[from] ProblemError),
    #[error("solver options: {0}")]
    Options(String),
    #[error(
        "specular exchange factors need the {nodes} x {nodes} node matrix kept ({:.2} GiB, over the limit of {:.2} GiB): use fewer nodes",
        *bytes as f64 / (1u64 << 30) as f64, KEEP_MATRIX_BYTES as f64 / (1u64 << 30) as f64
    )]
    SpecularTooLarge { nodes: usize, bytes: u64 },
    #[error("tracing the specular paths: {0}")]
    SpecularTrace(String),
    #[error(
        "the direct solver would need {:.2} GiB for {nodes} nodes (limit {limit} nodes); use Gauss-Seidel or shooting",
        *bytes as f64 / (1u64 << 30) as f64
    )]
    TooLargeForDirect { nodes: usize, limit: usize, bytes: u64 },
    #[error(
        "the enclosure is not closed: patch {patch} has |1 - Σ F| = {deviation:.3e} > {tolerance:.3e} (require_closed)"
    )]
    NotClosed { patch: usize, deviation: f64, tolerance: f64 },
    #[error(
        "no surface has a known temperature and the enclosure is closed: the temperatures are undetermined"
    )]
    Undetermined,
    #[error("the direct system is singular")]
    Singular,
    #[error(
        "surface {surface:?}: its heat flux needs σT⁴ = {emissive_power:.6e} W/m² < 0: no temperature gives it"
    )]
    Unphysical { surface: String, emissive_power: f64 },
    #[error(
        "the solution is not finite at surface {0:?}: a temperature or heat flux beyond the floating-point range, or a node that sees only itself with a known flux"
    )]
    NotFinite(String),
}

/// Per-node data fixed for the whole solve.
pub(crate) struct NodeSetup<'p> {
    pub problem: &'p HeatProblem,
    pub surface_of: Vec<u32>,
    /// (1 - Σ_j F_ij)⁺ per node: the fraction seen of the surroundings.
    pub open: Vec<f64>,
}

impl NodeSetup<'_> {
    pub fn boundary(&self, i: usize) -> Boundary {
        self.problem.surfaces[self.surface_of[i] as usize].boundary
    }

    pub fn emissivity(&self, i: usize, band: usize) -> f64 {
        self.problem.surfaces[self.surface_of[i] as usize].emissivity.in_band(band)
    }

    /// Specular reflectance ρˢ of node i in `band` (0 for diffuse surfaces).
    pub fn specular(&self, i: usize, band: usize) -> f64 {
        self.problem.surfaces[self.surface_of[i] as usize].specular_reflectance(band)
    }

    pub fn name(&self, i: usize) -> &str {
        &self.problem.surfaces[self.surface_of[i] as usize].name
    }

    /// Emissive power of temperature `t` in `band` (all of σT⁴ if gray).
    pub fn emissive_power(&self, band: usize, t: f64) -> f64 {
        match &self.problem.bands {
            Some(bands) => bands.emissive_power(band, t),
            None => STEFAN_BOLTZMANN * t.powi(4),
        }
    }

    /// The gray system of `band`; known-flux nodes take their flux in that
    /// band from `split` (the whole flux for a gray problem).
    pub fn system(&self, band: usize, split: &FluxSplit) -> GraySystem {
        let ambient_power = self.emissive_power(band, self.problem.ambient_temperature);
        let n = self.surface_of.len();
        let (emission, reflectance) = (0..n)
            .map(|i| match self.boundary(i) {
                Boundary::Temperature(t) => {
                    let e = self.emissivity(i, band);
                    (e * self.emissive_power(band, t), 1.0 - e - self.specular(i, band))
                }
                Boundary::HeatFlux(q) => {
                    split.band_terms(self, i, band).unwrap_or((q, 1.0 - self.specular(i, band)))
                }
            })
            .unzip();
        GraySystem { emission, reflectance, ambient: self.open.iter().map(|o| o * ambient_power).collect() }
    }
}

/// Solves `problem` with the rows of `engine`, calling `observer` after
/// every sweep or shot; the observer returns `Flow::Stop` to
/// stop early (the solution then says [`Termination::Stopped`]).
pub fn solve<E: FormFactorEngine>(
    problem: &HeatProblem,
    engine: &E,
    options: &SolveOptions,
    observer: &mut dyn FnMut(&Progress<'_>) -> Flow,
) -> Result<HeatSolution, SolveError> {
    let start = Instant::now();
    problem.validate(engine.mesh())?;
    check_options(options, engine)?;
    // Closed when the case says so (checked on the factors below), else
    // when the geometry is (never from the factors alone, whose closure
    // error would look like an opening).
    let closed = match problem.openings {
        Openings::RequireClosed { .. } => true,
        Openings::Allowed => enclosure_shape(engine.mesh()).closed,
    };
    let nodes = node_count(options.nodes, engine);
    let keep_patch_matrix =
        options.method == Method::Direct || direct_memory_bytes(nodes) / 2 <= KEEP_MATRIX_BYTES;
    let reflectance: Vec<f64> = problem.surfaces.iter().map(|s| s.specular_reflectance(0)).collect();
    let specular =
        reflectance.iter().any(|r| *r > 0.0).then_some((reflectance.as_slice(), &options.specular));
    if specular.is_some() && direct_memory_bytes(nodes) / 2 > KEEP_MATRIX_BYTES {
        return Err(SolveError::SpecularTooLarge { nodes, bytes: direct_memory_bytes(nodes) / 2 });
    }
    let policy = FactorPolicy { closed, keep_patch_matrix, specular };
    let factors = NodeFactors::new(engine, options.nodes, policy).map_err(SolveError::SpecularTrace)?;
    let closure = factors.closure();
    if let Openings::RequireClosed { tolerance } = problem.openings
        && closure.max_deviation > tolerance
    {
        return Err(SolveError::NotClosed {
            patch: closure.worst_patch,
            deviation: closure.max_deviation,
            tolerance,
        });
    }
    let open: Vec<f64> = if closed {
        vec![0.0; factors.len()]
    } else {
        factors.row_sums().iter().map(|s| (1.0 - s).max(0.0)).collect()
    };
    let has_temperature = problem.surfaces.iter().any(|s| matches!(s.boundary, Boundary::Temperature(_)));
    // Openings below the closure tolerance are the factors' closure error,
    // not a way out: an all-flux enclosure is then closed, and ill-posed.
    let closed = match problem.openings {
        Openings::RequireClosed { tolerance } => tolerance,
        _ => crate::heat::DEFAULT_CLOSURE_TOLERANCE,
    };
    if !has_temperature && open.iter().all(|o| *o <= closed) {
        return Err(SolveError::Undetermined);
    }
    let setup = NodeSetup { problem, surface_of: factors.surface_of().to_vec(), open };
    let mut solution = Banded { setup: &setup, factors: &factors, options }.run(observer)?;
    check_finite(&solution)?;
    solution.elapsed = start.elapsed();
    Ok(solution)
}

/// Largest patch matrix kept for the iterative solvers (bytes): beyond it
/// rows are recomputed every sweep (O(N) memory) and not corrected.
pub const KEEP_MATRIX_BYTES: u64 = 512 << 20;

fn node_count<E: FormFactorEngine>(nodes: Nodes, engine: &E) -> usize {
    match nodes {
        Nodes::Surfaces => engine.mesh().surfaces().len(),
        Nodes::Patches => engine.mesh().patches().len(),
    }
}

/// Refuses a solution with a value that is not finite (an input at the
/// edge of the floating-point range).
fn check_finite(solution: &HeatSolution) -> Result<(), SolveError> {
    let bad = solution.node_results.iter().find(|r| {
        ![r.temperature, r.heat_flux, r.heat_rate, r.radiosity, r.irradiance].iter().all(|v| v.is_finite())
    });
    match bad {
        Some(r) => Err(SolveError::NotFinite(solution.surface_names[r.surface as usize].clone())),
        None => Ok(()),
    }
}

fn check_options<E: FormFactorEngine>(options: &SolveOptions, engine: &E) -> Result<(), SolveError> {
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(SolveError::Options(format!("tolerance {} is not a positive number", options.tolerance)));
    }
    options.specular.check().map_err(SolveError::Options)?;
    if options.max_iterations == 0 {
        return Err(SolveError::Options("max_iterations is 0".into()));
    }
    let nodes = node_count(options.nodes, engine);
    if options.method == Method::Direct && nodes > options.max_direct_nodes {
        let bytes = direct_memory_bytes(nodes);
        return Err(SolveError::TooLargeForDirect { nodes, limit: options.max_direct_nodes, bytes });
    }
    Ok(())
}

/// The band loop and the temperature iteration around it.
struct Banded<'a, 'p, 'e, E: FormFactorEngine> {
    setup: &'a NodeSetup<'p>,
    factors: &'a NodeFactors<'e, E>,
    options: &'a SolveOptions,
}

/// The summed state of all bands for one temperature iteration.
pub(crate) struct BandSums {
    pub radiosity: Vec<f64>,
    pub irradiance: Vec<f64>,
    /// H per band and node, [band][node].
    pub band_irradiance: Vec<Vec<f64>>,
    pub iterations: usize,
    pub termination: Termination,
}

impl<E: FormFactorEngine> Banded<'_, '_, '_, E> {
    fn band_count(&self) -> usize {
        self.setup.problem.band_count()
    }

    fn run(&self, observer: &mut dyn FnMut(&Progress<'_>) -> Flow) -> Result<HeatSolution, SolveError> {
        let mut split = FluxSplit::initial(self.setup);
        let mut temperatures = self.setup_temperatures(&split);
        let mut iterations = 0;
        let max_outer = if split.is_needed() { self.options.max_iterations } else { 1 };
        let mut outer = 0;
        loop {
            outer += 1;
            let sums = self.solve_bands(&split, outer, observer)?;
            iterations += sums.iterations;
            let converged = sums.termination == Termination::Converged;
            let new_temperatures = match &self.setup.problem.bands {
                Some(bands) if split.is_needed() => split.update(self.setup, bands, &sums, converged)?,
                _ => self.gray_temperatures(&sums, converged)?,
            };
            let change = max_relative_change(&temperatures, &new_temperatures);
            temperatures = new_temperatures;
            let done = !split.is_needed() || change <= self.options.tolerance;
            if !converged || done || outer >= max_outer {
                let termination = match (converged, done) {
                    (false, _) => sums.termination,
                    (true, true) => Termination::Converged,
                    (true, false) => Termination::IterationLimit,
                };
                return Ok(self.solution(&sums, &temperatures, iterations, outer, termination));
            }
        }
    }

    /// Known temperatures, and the temperatures the split was started from.
    fn setup_temperatures(&self, split: &FluxSplit) -> Vec<f64> {
        (0..self.setup.surface_of.len())
            .map(|i| match self.setup.boundary(i) {
                Boundary::Temperature(t) => t,
                Boundary::HeatFlux(_) => split.start_temperature(),
            })
            .collect()
    }

    fn solve_bands(
        &self,
        split: &FluxSplit,
        outer: usize,
        observer: &mut dyn FnMut(&Progress<'_>) -> Flow,
    ) -> Result<BandSums, SolveError> {
        let n = self.setup.surface_of.len();
        let mut sums = BandSums {
            radiosity: vec![0.0; n],
            irradiance: vec![0.0; n],
            band_irradiance: Vec::new(),
            iterations: 0,
            termination: Termination::Converged,
        };
        for band in 0..self.band_count() {
            let system = self.setup.system(band, split);
            let outcome = self.solve_gray(&system, band, outer, observer)?;
            add(&mut sums.radiosity, &outcome.state.radiosity);
            add(&mut sums.irradiance, &outcome.state.irradiance);
            sums.band_irradiance.push(outcome.state.irradiance);
            sums.iterations += outcome.iterations;
            if outcome.termination != Termination::Converged {
                sums.termination = outcome.termination;
                break;
            }
        }
        Ok(sums)
    }

    fn solve_gray(
        &self,
        system: &GraySystem,
        band: usize,
        outer: usize,
        observer: &mut dyn FnMut(&Progress<'_>) -> Flow,
    ) -> Result<GrayOutcome, SolveError> {
        let (method, band_count) = (self.options.method, self.band_count());
        let mut observe = |iteration: usize, residual: f64, state: &GrayState| {
            observer(&Progress {
                method,
                band,
                band_count,
                temperature_iteration: outer,
                iteration,
                residual,
                radiosity: &state.radiosity,
                irradiance: &state.irradiance,
            })
        };
        let (tol, max) = (self.options.tolerance, self.options.max_iterations);
        Ok(match method {
            Method::Direct => solve_direct(self.factors, system).ok_or(SolveError::Singular)?,
            Method::GaussSeidel => gauss_seidel(self.factors, system, tol, max, &mut observe),
            Method::Shooting => {
                shoot(self.factors, system, tol, max.saturating_mul(system.len()), &mut observe)
            }
        })
    }

    /// Temperatures of a gray problem: known ones, and for known fluxes
    /// those of [`known_flux_emissive_power`].
    fn gray_temperatures(&self, sums: &BandSums, converged: bool) -> Result<Vec<f64>, SolveError> {
        (0..self.setup.surface_of.len())
            .map(|i| match self.setup.boundary(i) {
                Boundary::Temperature(t) => Ok(t),
                Boundary::HeatFlux(q) => {
                    let e = self.setup.emissivity(i, 0);
                    let power = known_flux_emissive_power(sums.radiosity[i], q, e, self.setup.specular(i, 0));
                    flux_temperature(self.setup.name(i), power, converged)
                }
            })
            .collect()
    }

    fn solution(
        &self,
        sums: &BandSums,
        temperatures: &[f64],
        iterations: usize,
        temperature_iterations: usize,
        termination: Termination,
    ) -> HeatSolution {
        let setup = self.setup;
        let areas = self.factors.areas();
        let node_results: Vec<NodeResult> = (0..areas.len())
            .map(|i| {
                let heat_flux = match setup.boundary(i) {
                    Boundary::Temperature(_) => {
                        net_flux(sums.radiosity[i], sums.irradiance[i], setup.specular(i, 0))
                    }
                    Boundary::HeatFlux(q) => q,
                };
                NodeResult {
                    surface: setup.surface_of[i],
                    area: areas[i],
                    emissivity: total_emissivity(setup, i, temperatures[i]),
                    temperature: temperatures[i],
                    heat_flux,
                    heat_rate: heat_flux * areas[i],
                    radiosity: sums.radiosity[i],
                    irradiance: sums.irradiance[i],
                }
            })
            .collect();
        let ambient = STEFAN_BOLTZMANN * setup.problem.ambient_temperature.powi(4);
        // What leaves through the openings, A o J, less what comes in and
        // ends on the surface, A o (1 - ρˢ) E_amb (reciprocity with black
        // surroundings).
        let open_heat_rate: f64 = (0..areas.len())
            .map(|i| {
                let absorbed_ambient = ambient - setup.specular(i, 0) * ambient;
                areas[i] * setup.open[i] * (sums.radiosity[i] - absorbed_ambient)
            })
            .sum();
        let net: f64 = node_results.iter().map(|r| r.heat_rate).sum();
        let scale: f64 = node_results.iter().map(|r| r.heat_rate.abs()).sum::<f64>() + open_heat_rate.abs();
        HeatSolution {
            method: self.options.method,
            nodes: self.options.nodes,
            surface_names: setup.problem.surfaces.iter().map(|s| s.name.clone()).collect(),
            node_results,
            iterations,
            temperature_iterations,
            termination,
            energy_residual: if scale > 0.0 { (net - open_heat_rate) / scale } else { 0.0 },
            open_heat_rate,
            closure: self.factors.closure(),
            correction: self.correction(sums),
            specular: self.factors.specular().cloned(),
            elapsed: std::time::Duration::ZERO,
        }
    }
}

impl<E: FormFactorEngine> Banded<'_, '_, '_, E> {
    /// The factors' correction report, with the imbalance the raw matrix
    /// would have left at the solved radiosities.
    fn correction(&self, sums: &BandSums) -> super::result::FactorCorrection {
        let mut report = self.factors.correction().clone();
        report.raw_imbalance =
            self.factors.column_defect().iter().zip(&sums.radiosity).map(|(d, j)| d * j).sum();
        report
    }
}

/// Total emissivity of node i at temperature `t`.
fn total_emissivity(setup: &NodeSetup, i: usize, t: f64) -> f64 {
    let surface = &setup.problem.surfaces[setup.surface_of[i] as usize];
    match (&surface.emissivity, &setup.problem.bands) {
        (super::problem::Emissivity::Banded(e), Some(bands)) => Bands::total_emissivity(bands, e, t),
        _ => surface.emissivity.in_band(0),
    }
}

fn add(sum: &mut [f64], x: &[f64]) {
    sum.iter_mut().zip(x).for_each(|(s, x)| *s += x);
}

/// max_i |b_i - a_i| / max(a_i, b_i), ignoring nodes at 0 K.
fn max_relative_change(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| relative((x - y).abs(), x.abs().max(y.abs()))).fold(0.0, f64::max)
}

fn relative(change: f64, scale: f64) -> f64 {
    if scale > 0.0 { change / scale } else { 0.0 }
}
