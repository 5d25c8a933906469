//! `radiant render --integrator gsii` and `radiant simplify`: the flags of
//! geometric simplification for indirect illumination (Rushmeier,
//! Patterson & Veerasamy 1993) and their checks.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::render::gsii::{BoxMethod, SimplifyOptions};

/// The simplification's flags (`--integrator gsii` and `simplify`).
#[derive(clap::Args, Debug, Clone)]
pub struct SimplifyArgs {
    /// Gsii: level of detail α, r_close = α L (Eq. 3).
    #[arg(long, default_value_t = 0.1)]
    pub alpha: f64,
    /// Gsii: accuracy β, A_min = 2π β α² L² (Eq. 3).
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    /// Gsii: the characteristic length L (default: the mean edge of the
    /// scene's bounding box).
    #[arg(long)]
    pub length: Option<f64>,
    /// Gsii: how cluster boxes are made: shrunk (the paper's method 2) or
    /// escape (method 1, too bright: for comparison).
    #[arg(long, value_enum, default_value_t = BoxArg::Shrunk)]
    pub box_method: BoxArg,
    /// Gsii: rays per box face.
    #[arg(long, default_value_t = 4096)]
    pub box_rays: u32,
    /// Gsii: only the scene's groups (`object/part` names) are clusters;
    /// other complex surfaces are dropped.
    #[arg(long)]
    pub no_auto_clusters: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BoxArg {
    Shrunk,
    Escape,
}

impl SimplifyArgs {
    /// The options, checked.
    pub fn options(&self) -> Result<SimplifyOptions> {
        let options = self.values();
        options.check().map_err(|e| bad_input_msg(e.to_string()))?;
        Ok(options)
    }

    /// The options as given (checked where they are used).
    pub fn values(&self) -> SimplifyOptions {
        SimplifyOptions {
            alpha: self.alpha,
            beta: self.beta,
            length: self.length,
            rays: self.box_rays,
            method: match self.box_method {
                BoxArg::Shrunk => BoxMethod::Shrunk,
                BoxArg::Escape => BoxMethod::Escape,
            },
            auto_clusters: !self.no_auto_clusters,
        }
    }
}

/// `--integrator gsii`'s own flags.
#[derive(clap::Args, Debug)]
pub struct GsiiArgs {
    #[command(flatten)]
    pub simplify: SimplifyArgs,
    /// Gsii: the floating radius r_close in scene units (default α L; 0
    /// gives every indirect ray the radiosity solution, as pmm).
    #[arg(long)]
    pub r_close: Option<f64>,
}
