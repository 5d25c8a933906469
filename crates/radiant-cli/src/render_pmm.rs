//! `radiant render --integrator pmm`: the flags of the progressive
//! multi-pass method (checked by [`radiant_cli::render_request`]).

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
