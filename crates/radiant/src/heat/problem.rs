//! The net-radiation problem: what is known on each surface of a mesh.
//!
//! Built from a case file ([`super::HeatCase::problem`]) or directly; the
//! solvers check it again with [`HeatProblem::validate`], since its fields
//! are public.

use super::banded::Bands;
use crate::geom::Mesh;
use thiserror::Error;

/// Emissivity of a diffuse surface (dimensionless, in (0, 1]).
#[derive(Clone, Debug, PartialEq)]
pub enum Emissivity {
    /// The same at all wavelengths.
    Gray(f64),
    /// One value per band of [`HeatProblem::bands`].
    Banded(Vec<f64>),
}

impl Emissivity {
    /// The emissivity in `band` (the gray value for every band).
    pub fn in_band(&self, band: usize) -> f64 {
        match self {
            Emissivity::Gray(e) => *e,
            Emissivity::Banded(e) => e[band],
        }
    }
}

/// The known quantity of a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Boundary {
    /// Temperature (K).
    Temperature(f64),
    /// Net radiative heat flux leaving the surface (W/m²); 0 = re-radiating.
    HeatFlux(f64),
}

/// One surface's radiative properties and known quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceCondition {
    pub name: String,
    pub emissivity: Emissivity,
    pub boundary: Boundary,
    /// Share s of the reflectivity 1 - ε that is mirror-like, in [0, 1]
    /// (0: diffuse): specular reflectance ρˢ = s (1 - ε), diffuse
    /// ρᵈ = (1 - s)(1 - ε) (Modest, Radiative Heat Transfer, §6).
    pub specular_fraction: f64,
}

impl SurfaceCondition {
    /// The specular reflectance ρˢ = s (1 - ε) in `band`.
    pub fn specular_reflectance(&self, band: usize) -> f64 {
        self.specular_fraction * (1.0 - self.emissivity.in_band(band))
    }
}

/// What happens to radiation that leaves through openings (rows of the
/// factor matrix summing to less than one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Openings {
    /// Allowed: the missing fraction reaches black surroundings at
    /// [`HeatProblem::ambient_temperature`].
    Allowed,
    /// Refused when some row sum is further than `tolerance` from one.
    RequireClosed { tolerance: f64 },
}

/// A net-radiation problem over the surfaces of a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatProblem {
    /// One per mesh surface, indexed by [`crate::geom::SurfaceId`].
    pub surfaces: Vec<SurfaceCondition>,
    /// Wavelength bands when some surface is non-gray.
    pub bands: Option<Bands>,
    /// Temperature (K) of the black surroundings seen through openings.
    pub ambient_temperature: f64,
    pub openings: Openings,
}

/// Why a problem cannot be solved as given.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ProblemError {
    #[error("surface {surface:?}: {reason}")]
    Value { surface: String, reason: String },
    #[error("ambient temperature: {0}")]
    Ambient(String),
    #[error("the problem has surfaces {problem:?} but the mesh has {mesh:?}")]
    Surfaces { problem: Vec<String>, mesh: Vec<String> },
}

/// Checks an emissivity value: in (0, 1].
pub(crate) fn check_emissivity(e: f64) -> Result<(), String> {
    if e > 0.0 && e <= 1.0 { Ok(()) } else { Err(format!("emissivity {e} is outside (0, 1]")) }
}

/// Checks a specular fraction: in [0, 1].
pub(crate) fn check_specular_fraction(s: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&s) {
        Ok(())
    } else {
        Err(format!(
            "specular_fraction {s} is outside [0, 1] (the mirror-like share of the reflectivity 1 - emissivity)"
        ))
    }
}

/// Why a specular surface with band emissivities is refused: its specular
/// reflectance, and so the exchange factors, would differ by band.
pub(crate) const SPECULAR_BANDED: &str = "specular_fraction > 0 with band emissivities is not supported (the exchange factors would differ by band): give this surface a gray emissivity";

/// Largest heat flux accepted (W/m²): far beyond any physical value, and
/// small enough that sums of them over any mesh stay within the
/// floating-point range.
pub const MAX_POWER: f64 = 1e200;

/// Checks a temperature: finite, from 0 to [`MAX_TEMPERATURE`].
pub(crate) fn check_temperature(t: f64) -> Result<(), String> {
    if (0.0..=MAX_TEMPERATURE).contains(&t) {
        Ok(())
    } else {
        let t = if t.abs() >= 1e7 { format!("{t:e}") } else { format!("{t}") };
        Err(format!("temperature {t} K: give a finite temperature from 0 to {MAX_TEMPERATURE:e} K"))
    }
}

/// The highest temperature a case may give (K): σT⁴ is then 5.7e16
/// W/m², far from overflowing the sums of the solvers (at T = 1e100 K
/// σT⁴ is infinite and the results are NaN).
pub const MAX_TEMPERATURE: f64 = 1e6;

/// Checks a heat flux: finite and within [`MAX_POWER`] in magnitude.
pub(crate) fn check_heat_flux(q: f64) -> Result<(), String> {
    if !q.is_finite() {
        return Err(format!("heat flux {q} W/m^2 is not finite"));
    }
    if q.abs() > MAX_POWER {
        return Err(format!("heat flux {q:e} W/m^2 is out of range (at most {MAX_POWER:.0e} in magnitude)"));
    }
    Ok(())
}

/// Checks a band emissivity list against the bands.
pub(crate) fn check_band_emissivities(values: &[f64], bands: Option<&Bands>) -> Result<(), String> {
    let Some(bands) = bands else {
        return Err("a list of emissivities needs `bands = [...]` (edges in micrometres)".into());
    };
    if values.len() != bands.count() {
        return Err(format!(
            "{} band emissivities given, but {} edges make {} bands",
            values.len(),
            bands.edges().len(),
            bands.count()
        ));
    }
    values.iter().try_for_each(|&e| check_emissivity(e))
}

impl HeatProblem {
    /// Number of wavelength bands solved (1 for a gray problem).
    pub fn band_count(&self) -> usize {
        self.bands.as_ref().map_or(1, Bands::count)
    }

    /// Checks every value and that the surfaces are the mesh's, in order.
    pub fn validate(&self, mesh: &Mesh) -> Result<(), ProblemError> {
        let names: Vec<&str> = mesh.surfaces().iter().map(|s| s.name.as_str()).collect();
        if self.surfaces.iter().map(|s| s.name.as_str()).ne(names.iter().copied()) {
            return Err(ProblemError::Surfaces {
                problem: self.surfaces.iter().map(|s| s.name.clone()).collect(),
                mesh: names.iter().map(|s| s.to_string()).collect(),
            });
        }
        check_temperature(self.ambient_temperature).map_err(ProblemError::Ambient)?;
        self.surfaces.iter().try_for_each(|s| {
            self.check_surface(s).map_err(|reason| ProblemError::Value { surface: s.name.clone(), reason })
        })
    }

    fn check_surface(&self, s: &SurfaceCondition) -> Result<(), String> {
        match &s.emissivity {
            Emissivity::Gray(e) => check_emissivity(*e)?,
            Emissivity::Banded(e) => check_band_emissivities(e, self.bands.as_ref())?,
        }
        check_specular_fraction(s.specular_fraction)?;
        if s.specular_fraction > 0.0 && matches!(s.emissivity, Emissivity::Banded(_)) {
            return Err(SPECULAR_BANDED.to_string());
        }
        match s.boundary {
            Boundary::Temperature(t) => check_temperature(t),
            Boundary::HeatFlux(q) => check_heat_flux(q),
        }
    }
}
