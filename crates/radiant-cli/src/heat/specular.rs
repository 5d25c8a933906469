//! The specular flags of `radiant heat` and the lines that report the
//! traced specular paths.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::heat::{SpecularOptions, SpecularReport};

#[derive(clap::Args, Debug)]
pub struct SpecularArgs {
    /// Rays traced from each surface for the specular exchange factors
    /// (only when some surface has a specular_fraction), spread over its
    /// patches by area [default: 400000].
    #[arg(long)]
    pub specular_rays: Option<u32>,
    /// Seed of the specular ray streams [default: 1].
    #[arg(long)]
    pub specular_seed: Option<u64>,
}

impl SpecularArgs {
    pub fn options(&self) -> Result<SpecularOptions> {
        let defaults = SpecularOptions::default();
        if self.specular_rays == Some(0) {
            return Err(bad_input_msg("--specular-rays 0: give at least 1"));
        }
        Ok(SpecularOptions {
            rays_per_surface: self.specular_rays.unwrap_or(defaults.rays_per_surface),
            seed: self.specular_seed.unwrap_or(defaults.seed),
            ..defaults
        })
    }
}

/// The specular paths as reported (JSON and text).
#[derive(serde::Serialize)]
pub struct SpecularSummary {
    rays: u64,
    reflections: u64,
    /// Area-weighted share of the leaving energy still on a specular path
    /// when its path was ended (deposited where it stood).
    truncated: f64,
    bounce_limited: u64,
    /// max |1 - Σ_j (1 - ρˢ_j) E_ij| and reciprocity of the exchange
    /// factors before the correction.
    closure_before: f64,
    reciprocity_before: f64,
    seconds: f64,
}

impl SpecularSummary {
    pub fn new(r: &SpecularReport) -> SpecularSummary {
        SpecularSummary {
            rays: r.rays,
            reflections: r.reflections,
            truncated: r.truncated,
            bounce_limited: r.bounce_limited,
            closure_before: r.closure_before,
            reciprocity_before: r.reciprocity_before,
            seconds: r.seconds,
        }
    }

    pub fn print(&self) {
        eprintln!(
            "specular exchange factors: {} rays, {} mirror reflections, {:.2e} of the energy left on ended paths, {:.2} s; before correction closure {:.2e}, reciprocity {:.2e}",
            self.rays,
            self.reflections,
            self.truncated,
            self.seconds,
            self.closure_before,
            self.reciprocity_before
        );
    }
}
