//! Radiation heat transfer in enclosures of diffuse surfaces: the
//! net-radiation (radiosity) method.
//!
//! The second use of fast form factors in the research report (Rushmeier, Baum & Hall 1991): solve
//! for radiosities with Gauss-Seidel while the factor rows
//! are recomputed, so memory stays O(N), and show the solution while it
//! converges. Data flow:
//!
//! case file --[`HeatCase::read`]--> [`HeatCase`] --[`HeatCase::problem`]
//! (mesh)--> [`HeatProblem`] --[`solve`] (engine, [`SolveOptions`],
//! progress callback)--> [`HeatSolution`] --[`HeatSolution::surface_rows`]-->
//! CSV rows.
//!
//! Units: metres, kelvin, W/m², W; wavelengths in µm.

mod banded;
mod case;
mod choice;
mod direct;
mod enclosure;
mod factors;
mod gauss_seidel;
mod gray;
mod problem;
mod result;
mod shooting;
mod smooth_normals;
mod solve;
mod specular;
mod temperature;
pub mod validation;

pub use banded::{Bands, BandsError, SECOND_RADIATION_CONSTANT, blackbody_fraction};
pub use case::{CaseError, DEFAULT_CLOSURE_TOLERANCE, HeatCase, Located, Properties, SurfaceEntry};
pub use choice::{DIRECT_MAX_NODES, method_for_size, size_choice_note};
pub use direct::direct_memory_bytes;
pub use enclosure::{EnclosureShape, enclosure_shape};
pub use factors::Nodes;
pub use gray::{known_flux_emissive_power, net_flux};
pub use problem::{Boundary, Emissivity, HeatProblem, Openings, ProblemError, SurfaceCondition};
pub use result::{
    Closure, CorrectionOutcome, FactorCorrection, HeatSolution, Method, NodeResult, SurfaceRow, Termination,
};
pub use solve::{Progress, SolveError, SolveOptions, solve};
pub use specular::{SpecularOptions, SpecularReport};

/// Stefan-Boltzmann constant σ (W m⁻² K⁻⁴), CODATA 2018.
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;
