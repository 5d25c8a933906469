//! `radiant render --integrator pmm`: the flags of the progressive
//! multi-pass method and their checks.

use crate::failure::bad_input_msg;
use crate::render::Args;
use anyhow::Result;
use radiant::radiosity::RadiositySettings;
use radiant::render::Adaptive;
use radiant::render::pmm::{PmmSettings, PrrStop};

/// The method's flags (`--integrator pmm` only).
#[derive(clap::Args, Debug)]
pub struct PmmArgs {
    /// Pmm: the radiosity pass (I_int) ends at this unshot fraction, or
    /// after this time with an `s` suffix (e.g. 2s); Ctrl-C or the
    /// preview's interrupt end it too.
    #[arg(long, default_value = "0.05")]
    pub prr_stop: String,
    /// Pmm: the solution goes on to this unshot fraction (I_final) before
    /// the low-frequency pass.
    #[arg(long, default_value_t = 0.002)]
    pub prr_final: f64,
    /// Pmm: patches whose radiosity is at least this fraction of the
    /// brightest one's are light sources in the high-frequency pass.
    #[arg(long, default_value_t = 0.25)]
    pub source_threshold: f64,
    /// Pmm: caustic photons traced from the sources.
    #[arg(long, default_value_t = 262_144)]
    pub photons: u64,
    /// Pmm: photons each caustic reconstruction kernel grows to cover.
    #[arg(long, default_value_t = 32)]
    pub neighbours: u32,
    /// Pmm: stop after the high-frequency pass (no low-frequency pass).
    #[arg(long)]
    pub no_low_frequency: bool,
}

/// `--prr-stop`: a fraction, or seconds with an `s` suffix.
fn prr_stop(text: &str) -> Result<PrrStop> {
    let bad =
        || bad_input_msg(format!("--prr-stop {text}: give an unshot fraction in [0, 1) or seconds like 2s"));
    match text.strip_suffix('s') {
        Some(t) => {
            let s: f64 = t.parse().map_err(|_| bad())?;
            if !(s > 0.0 && s.is_finite()) {
                return Err(bad());
            }
            Ok(PrrStop { unshot_fraction: 0.0, seconds: Some(s) })
        }
        None => {
            let f: f64 = text.parse().map_err(|_| bad())?;
            if !(0.0..1.0).contains(&f) {
                return Err(bad());
            }
            Ok(PrrStop { unshot_fraction: f, seconds: None })
        }
    }
}

/// The method's settings from the flags: the radiosity meshing of
/// `radiosity`, trials per `--accuracy` (default 5 %) with `--min-spp` /
/// `--max-spp` when given, the depth of `--max-depth`.
pub fn settings(args: &Args, radiosity: RadiositySettings, max_depth: u32) -> Result<PmmSettings> {
    let p = &args.pmm;
    let defaults = PmmSettings::default();
    let trials = |d: Adaptive| match args.accuracy {
        Some(accuracy) => Adaptive { accuracy, min_samples: args.min_spp, max_samples: args.max_spp },
        None => d,
    };
    let settings = PmmSettings {
        radiosity: RadiositySettings { hemicube: defaults.radiosity.hemicube, ..radiosity },
        prr_stop: prr_stop(&p.prr_stop)?,
        final_fraction: p.prr_final,
        source_threshold: p.source_threshold,
        photons: p.photons,
        neighbours: p.neighbours,
        high: trials(defaults.high),
        low: (!p.no_low_frequency).then(|| trials(defaults.low.unwrap_or(defaults.high))),
        max_depth,
        ..defaults
    };
    settings.check().map_err(|e| bad_input_msg(e.to_string()))?;
    Ok(settings)
}
