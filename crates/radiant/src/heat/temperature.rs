//! Temperatures of known-flux surfaces, and the temperature iteration of
//! non-gray problems.
//!
//! In band b a diffuse surface obeys q_b = ε_b (F_b(T) σT⁴ - H_b) (from
//! q_b = J_b - H_b and J_b = ε_b F_b(T) σT⁴ + (1 - ε_b) H_b). A surface with
//! known total flux q has unknown T and an unknown split of q among bands,
//! so banded problems iterate on T:
//!
//! 1. solve every band with the known-flux surfaces held at their current
//!    temperature (first T₀, the mean known temperature), as if known;
//! 2. with the band irradiances H_b fixed, find the new T from
//!    Σ_b ε_b F_b(T) σT⁴ = q + Σ_b ε_b H_b (bisection: the left side grows
//!    with T);
//! 3. repeat until max |ΔT| / T ≤ tolerance.
//!
//! A fixed point is the band solution: each band's equations hold and the
//! band fluxes add to q. Every pass has known temperatures only, so all
//! irradiances are physical. The error contracts linearly by the part of
//! a change in the surface's own emission that comes back to it as
//! absorbed irradiance, Σ_b ε_b ∂H_b/∂T / Σ_b ε_b ∂E_b/∂T < 1 (for two
//! gray plates (1-ε₁)ε₂ / (ε₁ + ε₂ - ε₁ε₂)): few passes in open or
//! absorbing enclosures, many when the surface sees mostly reflective
//! walls. (Splitting q among bands instead and iterating on the split
//! converges in one step for gray surfaces but diverges when the partner
//! surface is reflective in a band: its response to the split is
//! -ε₂(1/ε₁ - 1), which exceeds 1 in magnitude for ε₁ = 0.2, ε₂ = 0.8.)

use super::STEFAN_BOLTZMANN;
use super::banded::Bands;
use super::problem::Boundary;
use super::solve::{BandSums, NodeSetup, SolveError};

/// The current temperature of each known-flux node of a banded problem.
pub(crate) struct FluxSplit {
    /// None for known-temperature nodes and gray problems.
    temperatures: Vec<Option<f64>>,
    start_temperature: f64,
}

impl FluxSplit {
    /// The first pass: known-flux nodes of a banded problem at the mean
    /// known temperature T₀ (the ambient one if none is known).
    pub fn initial(setup: &NodeSetup) -> FluxSplit {
        let n = setup.surface_of.len();
        let known: Vec<f64> = (0..n)
            .filter_map(|i| match setup.boundary(i) {
                Boundary::Temperature(t) => Some(t),
                Boundary::HeatFlux(_) => None,
            })
            .collect();
        let start_temperature = if known.is_empty() {
            setup.problem.ambient_temperature
        } else {
            known.iter().sum::<f64>() / known.len() as f64
        };
        let iterate = setup.problem.bands.is_some();
        let temperatures = (0..n)
            .map(|i| match setup.boundary(i) {
                Boundary::HeatFlux(_) if iterate => Some(start_temperature),
                _ => None,
            })
            .collect();
        FluxSplit { temperatures, start_temperature }
    }

    /// True when the problem needs the iteration.
    pub fn is_needed(&self) -> bool {
        self.temperatures.iter().any(Option::is_some)
    }

    /// Temperature the iteration starts from (K).
    pub fn start_temperature(&self) -> f64 {
        self.start_temperature
    }

    /// (e_i, ρ_i) of known-flux node i in `band` when the iteration holds
    /// it at a temperature (else the gray e = q, ρ = 1 applies).
    pub fn band_terms(&self, setup: &NodeSetup, i: usize, band: usize) -> Option<(f64, f64)> {
        self.temperatures[i].map(|t| {
            let e = setup.emissivity(i, band);
            (e * setup.emissive_power(band, t), 1.0 - e - setup.specular(i, band))
        })
    }

    /// Step 2: the new temperature of every node.
    pub fn update(
        &mut self,
        setup: &NodeSetup,
        bands: &Bands,
        sums: &BandSums,
        converged: bool,
    ) -> Result<Vec<f64>, SolveError> {
        (0..setup.surface_of.len())
            .map(|i| match setup.boundary(i) {
                Boundary::Temperature(t) => Ok(t),
                Boundary::HeatFlux(q) => {
                    let emissivity: Vec<f64> = (0..bands.count()).map(|b| setup.emissivity(i, b)).collect();
                    let absorbed: f64 =
                        emissivity.iter().zip(&sums.band_irradiance).map(|(e, h)| e * h[i]).sum();
                    let t = band_temperature(setup.name(i), bands, &emissivity, q + absorbed, converged)?;
                    self.temperatures[i] = Some(t);
                    Ok(t)
                }
            })
            .collect()
    }
}

/// T from the emissive power σT⁴ = `power` (W/m²) of a known-flux surface;
/// a negative power is an impossible flux once converged, and NaN (not
/// known yet) before.
pub(crate) fn flux_temperature(surface: &str, power: f64, converged: bool) -> Result<f64, SolveError> {
    if power >= 0.0 {
        Ok((power / STEFAN_BOLTZMANN).powf(0.25))
    } else if converged {
        Err(SolveError::Unphysical { surface: surface.to_string(), emissive_power: power })
    } else {
        Ok(f64::NAN)
    }
}

/// T with Σ_b ε_b F_b(T) σT⁴ = `emitted` (W/m²), by bisection between the
/// gray bounds ε_max σT⁴ ≤ ... ≤ ε_min σT⁴.
fn band_temperature(
    surface: &str,
    bands: &Bands,
    emissivity: &[f64],
    emitted: f64,
    converged: bool,
) -> Result<f64, SolveError> {
    let e_min = emissivity.iter().copied().fold(1.0, f64::min);
    let e_max = emissivity.iter().copied().fold(0.0, f64::max);
    let mut lo = flux_temperature(surface, emitted / e_max, converged)?;
    let mut hi = flux_temperature(surface, emitted / e_min, converged)?;
    if lo.is_nan() {
        return Ok(lo);
    }
    let emission =
        |t: f64| -> f64 { emissivity.iter().enumerate().map(|(b, e)| e * bands.emissive_power(b, t)).sum() };
    while hi - lo > 1e-15 * hi {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if emission(mid) < emitted { lo = mid } else { hi = mid }
    }
    Ok(0.5 * (lo + hi))
}
