//! The gray (one-band) net-radiation system shared by the three solvers.
//!
//! For diffuse gray surfaces (Siegel & Howell, "Thermal Radiation Heat
//! Transfer", net-radiation method) node i has radiosity J_i and
//! irradiance
//!
//! H_i = Σ_j F_ij J_j + (1 - Σ_j F_ij) E_amb,
//!
//! the second term coming from black surroundings at E_amb = σT_amb⁴
//! through openings. Every node's equation has the form J_i = e_i + ρ_i H_i:
//!
//! - known temperature: J_i = ε_i E_i + (1 - ε_i) H_i (e = εE, ρ = 1 - ε);
//! - known net flux q_i = J_i - H_i: J_i = q_i + H_i (e = q, ρ = 1).
//!
//! In a band b the same holds with E_i the band's emissive power.

use crate::progress::Flow;

use super::result::Termination;

/// J = e + ρ H with H = F J + h, per node.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GraySystem {
    /// e_i (W/m²): emitted (known T) or prescribed net flux (known q).
    pub emission: Vec<f64>,
    /// ρ_i: 1 - ε_i (known T) or 1 (known q).
    pub reflectance: Vec<f64>,
    /// h_i (W/m²): irradiance from the surroundings, (1 - Σ_j F_ij) E_amb.
    pub ambient: Vec<f64>,
}

impl GraySystem {
    pub fn len(&self) -> usize {
        self.emission.len()
    }

    /// The right-hand side e_i + ρ_i h_i of (I - ρF) J = e + ρ h.
    pub fn source(&self, i: usize) -> f64 {
        self.emission[i] + self.reflectance[i] * self.ambient[i]
    }
}

/// Radiosity and irradiance of every node (W/m²).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GrayState {
    pub radiosity: Vec<f64>,
    pub irradiance: Vec<f64>,
}

/// What a gray solve returns.
pub(crate) struct GrayOutcome {
    pub state: GrayState,
    pub iterations: usize,
    pub termination: Termination,
}

/// The callback the solvers call after each sweep or shot: iteration
/// count, relative residual, current state.
pub(crate) type Observe<'o> = dyn FnMut(usize, f64, &GrayState) -> Flow + 'o;

/// Net flux (W/m²) leaving a known-temperature node from its radiosity J
/// and irradiance H: q = ε (E_b - H) = J - (1 - ρˢ) H, since what the
/// node reflects specularly (ρˢ H) is part of neither J nor q; q = J - H
/// for a diffuse node.
pub fn net_flux(radiosity: f64, irradiance: f64, specular_reflectance: f64) -> f64 {
    radiosity - irradiance + specular_reflectance * irradiance
}

/// Emissive power σT⁴ (W/m²) of a gray node of known net flux q: from
/// q = ε (σT⁴ - H) and J = q + (1 - ρˢ) H, σT⁴ = q/ε + (J - q)/(1 - ρˢ),
/// written J + q (1 - ε)/ε + ρˢ (J - q)/(1 - ρˢ) so that a diffuse node
/// (ρˢ = 0) has σT⁴ = J + q (1 - ε)/ε exactly; ε = 1 gives σT⁴ = J.
pub fn known_flux_emissive_power(
    radiosity: f64,
    flux: f64,
    emissivity: f64,
    specular_reflectance: f64,
) -> f64 {
    let (j, q, e, rho) = (radiosity, flux, emissivity, specular_reflectance);
    j + q * (1.0 - e) / e + rho * (j - q) / (1.0 - rho)
}

/// max |x_i| (0 for an empty slice).
pub(crate) fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `change` relative to the radiosity scale `scale` (0 when both vanish).
pub(crate) fn relative(change: f64, scale: f64) -> f64 {
    if scale > 0.0 { change / scale } else { change }
}
