//! The two fitting criteria of the seed report: "a simple minimization of
//! rms error data point by data point", and matching "various features of
//! the experimental data -- such as the relative height and width of the
//! lobe of maximum reflection" ([`super::lobe`]).
//!
//! Point-wise residuals, sample `k`, band `b`, weight `w_k`:
//! - [`Weighting::Plain`]: `sqrt(w_k) (f_m - f_d)` (1/sr);
//! - [`Weighting::Cosine`]: `sqrt(w_k) cos(theta_i) (f_m - f_d)`, the error
//!   in reflected radiance per unit incident radiance, as in the cosine-
//!   weighted fits of Ngan, Matusik & Durand 2005 ("Experimental analysis
//!   of BRDF models", EGSR);
//! - [`Weighting::Log`]: `sqrt(w_k) (ln(f_m + c) - ln(f_d + c))` with `c`
//!   one hundredth of the data's weighted mean, so relative errors count
//!   except far below the typical level.

use super::data::{BrdfSample, Measurements};
use super::lobe::{LobeFeatures, Scan, features, find_scans, residuals};
use crate::material::Material;
use rayon::prelude::*;

/// How point-wise errors are weighted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weighting {
    Plain,
    Cosine,
    Log,
}

impl Weighting {
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Plain => "plain",
            Weighting::Cosine => "cosine",
            Weighting::Log => "log",
        }
    }

    pub fn from_name(name: &str) -> Option<Weighting> {
        [Weighting::Plain, Weighting::Cosine, Weighting::Log].into_iter().find(|w| w.name() == name)
    }
}

/// What a fit minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// Least squares point by point.
    PointWise(Weighting),
    /// Lobe features per incidence scan.
    Lobe,
}

impl Criterion {
    /// `rms` (with its weighting in parentheses unless plain) or `lobe`.
    pub fn name(self) -> String {
        match self {
            Criterion::PointWise(Weighting::Plain) => "rms".into(),
            Criterion::PointWise(w) => format!("rms ({})", w.name()),
            Criterion::Lobe => "lobe".into(),
        }
    }
}

/// Measurements prepared for fitting: their scans and the scans' features.
pub struct Problem<'a> {
    pub data: &'a Measurements,
    pub scans: Vec<Scan>,
    scan_features: Vec<LobeFeatures>,
    log_offset: f64,
    total_weight: f64,
}

/// The model at each sample, per band.
pub fn model_values(material: &Material, samples: &[BrdfSample]) -> Vec<[f64; 3]> {
    samples.par_iter().map(|s| material.eval(s.wo, s.wi).to_array()).collect()
}

impl<'a> Problem<'a> {
    pub fn new(data: &'a Measurements) -> Problem<'a> {
        let scans = data.scans.clone().unwrap_or_else(|| find_scans(&data.samples));
        let bands = data.bands;
        let scan_features = scans
            .iter()
            .map(|s| features(&s.angles, &s.samples.iter().map(|x| x.value).collect::<Vec<_>>(), bands))
            .collect();
        let total_weight: f64 = data.samples.iter().map(|s| s.weight).sum();
        let weighted_sum: f64 =
            data.samples.iter().map(|s| s.weight * s.value[..bands].iter().sum::<f64>() / bands as f64).sum();
        let log_offset = (0.01 * weighted_sum / total_weight).max(1e-12);
        Problem { data, scans, scan_features, log_offset, total_weight }
    }

    /// The features of the data's scans.
    pub fn data_features(&self) -> &[LobeFeatures] {
        &self.scan_features
    }

    /// Point-wise residuals of `material`.
    pub fn pointwise_residuals(&self, material: &Material, weighting: Weighting) -> Vec<f64> {
        let bands = self.data.bands;
        let model = model_values(material, &self.data.samples);
        let c = self.log_offset;
        let mut out = Vec::with_capacity(bands * model.len());
        for (s, m) in self.data.samples.iter().zip(&model) {
            let w = s.weight.sqrt();
            for (fm, fd) in m[..bands].iter().zip(&s.value[..bands]) {
                out.push(match weighting {
                    Weighting::Plain => w * (fm - fd),
                    Weighting::Cosine => w * s.wi.z * (fm - fd),
                    Weighting::Log => w * ((fm + c).ln() - (fd + c).ln()),
                });
            }
        }
        out
    }

    /// The model's lobe features on each data scan.
    pub fn model_features(&self, material: &Material) -> Vec<LobeFeatures> {
        self.scans
            .iter()
            .map(|s| features(&s.angles, &model_values(material, &s.samples), self.data.bands))
            .collect()
    }

    /// Lobe-feature residuals (empty without scans).
    pub fn lobe_residuals(&self, material: &Material) -> Vec<f64> {
        let mut out = Vec::new();
        for (m, d) in self.model_features(material).iter().zip(&self.scan_features) {
            residuals(m, d, self.data.bands, &mut out);
        }
        out
    }

    /// Residuals under `criterion`.
    pub fn residuals(&self, material: &Material, criterion: Criterion) -> Vec<f64> {
        match criterion {
            Criterion::PointWise(w) => self.pointwise_residuals(material, w),
            Criterion::Lobe => self.lobe_residuals(material),
        }
    }

    /// Weighted RMS error point by point (1/sr), over samples and bands.
    pub fn rms(&self, material: &Material) -> f64 {
        let r = self.pointwise_residuals(material, Weighting::Plain);
        (r.iter().map(|v| v * v).sum::<f64>() / (self.total_weight * self.data.bands as f64)).sqrt()
    }

    /// RMS of the lobe residuals (dimensionless); `None` without scans.
    pub fn lobe_error(&self, material: &Material) -> Option<f64> {
        let r = self.lobe_residuals(material);
        (!r.is_empty()).then(|| (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt())
    }
}
