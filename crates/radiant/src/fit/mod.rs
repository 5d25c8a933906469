//! Reflectance models fitted to measured BRDF data (seed S9): which of
//! Ward's model and Sandford and Robertson's is "straightforward to fit to
//! experimental data", and how to judge a fit: least squares point by
//! point, or the features of the lobe of maximum reflection.
//!
//! Data ([`Measurements`]) come from CSV ([`parse_csv`]), MERL tables
//! ([`read_merl`]) or a BRDF sampled by [`synthesize`]. A [`Problem`] holds
//! the data with its in-plane [`Scan`]s; [`fit`] fits a [`ModelKind`] under
//! a [`Criterion`] and reports the [`Fit`] with its errors under both
//! criteria and its energy check. The fitted parameters make a path-tracer
//! [`crate::material::Material`] exactly ([`ModelParams::material`]).
//! [`plot`] draws lobes of data and fits.

mod albedo;
mod data;
mod fitting;
mod lm;
mod lobe;
mod merl;
mod model;
mod objective;
pub mod plot;
mod synthetic;

#[cfg(test)]
mod tests;

pub use albedo::{EnergyCheck, HemisphereEntry, directional_albedo, energy_check, reflectance_hemisphere};
pub use data::{BrdfSample, Measurements, parse_csv};
pub use fitting::{Fit, FitOptions, fit, fit_until, flatten};
pub use lm::LmOptions;
pub use lobe::{LobeFeatures, Scan, features, find_scans, in_plane_directions};
pub use merl::{MerlTable, read_merl, write_merl_bytes};
pub use model::{ModelKind, ModelParams, ParamValue};
pub use objective::{Criterion, Problem, Weighting, model_values};
pub use synthetic::{Layout, ReferenceMicrofacet, directions, synthesize};

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why data could not be read or a model not fitted.
#[derive(Debug, Error)]
pub enum FitError {
    /// A bad line of a text file.
    #[error("{}:{line}: {message}", path.display())]
    Line { path: PathBuf, line: usize, message: String },
    /// A bad binary file.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    #[error(
        "the lobe criterion needs in-plane scans: at least 7 samples with the same incidence direction \
         and phi_o within 0.5 degrees of the plane of incidence"
    )]
    NoScans,
    #[error("stopped before the fit converged")]
    Stopped,
    #[error("no starting point gives a valid model")]
    NoStart,
    #[error("fitted model is invalid: {0}")]
    Model(String),
}

impl FitError {
    pub(crate) fn at(path: &Path, line: usize, message: impl Into<String>) -> FitError {
        FitError::Line { path: path.to_owned(), line, message: message.into() }
    }
}
