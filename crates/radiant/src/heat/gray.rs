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

/// max |x_i| (0 for an empty slice).
pub(crate) fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `change` relative to the radiosity scale `scale` (0 when both vanish).
pub(crate) fn relative(change: f64, scale: f64) -> f64 {
    if scale > 0.0 { change / scale } else { change }
}
