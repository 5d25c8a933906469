//! Geometric simplification for indirect illumination, GSII (Rushmeier,
//! Patterson & Veerasamy 1993), on top of the progressive multi-pass
//! method ([`crate::render::pmm`]).
//!
//! The detailed scene is split into *normal* surfaces and *complex* ones
//! (smaller than `A_min` of Eq. 3, [`classes`]); clusters of complex
//! surfaces (from the scene's groups or found automatically, [`clusters`])
//! are replaced by *simple* boxes ([`boxes`], the paper's methods 1 and
//! 2) in a simplified scene ([`simplify`]). The radiosity solution runs on
//! the simplified scene; the renderer uses the detailed scene for view,
//! specular and shadow rays, and for indirect rays the detailed geometry
//! within `r_close = α L` of the point being shaded and the simplified
//! geometry, with its radiosity, beyond (see `render::pmm`'s GSII hooks).

pub mod boxes;
pub mod classes;
pub mod clusters;
mod detail;
mod lores;
pub mod simplify;

pub use boxes::{ClusterGeometry, SimpleBox, absorbed_fraction, escape_box, shrunk_box};
pub use classes::{
    BoxMethod, SimplifyOptions, SurfaceClass, Thresholds, characteristic_length, classify, eq3,
};
pub use clusters::{Cluster, find_clusters};
pub(crate) use detail::{Detail, Segments};
pub(crate) use lores::GsiiLowFrequency;
pub use simplify::{ClusterBox, ClusterReport, Simplified, SimplifyReport, simplify};

use crate::render::pmm::PmmSettings;
use crate::render::{Adaptive, RenderError};

/// Settings of a GSII render: the multi-pass method's (its radiosity
/// passes run on the simplified scene), the simplification, and the
/// floating radius (`None`: `r_close = α L` of Eq. 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GsiiSettings {
    pub pmm: PmmSettings,
    pub simplify: SimplifyOptions,
    pub r_close: Option<f64>,
}

/// The paper's stopping rule of both passes (section 5): trials until the
/// sample standard deviation is 5 % of the value, at least 10 and at most
/// 30 per pixel.
pub const PAPER_TRIALS: Adaptive = Adaptive { accuracy: 0.05, min_samples: 10, max_samples: 30 };

impl Default for GsiiSettings {
    fn default() -> Self {
        GsiiSettings {
            pmm: PmmSettings { high: PAPER_TRIALS, low: Some(PAPER_TRIALS), ..PmmSettings::default() },
            simplify: SimplifyOptions::default(),
            r_close: None,
        }
    }
}

impl GsiiSettings {
    /// The settings as stable text (for checkpoints).
    pub fn key(&self) -> String {
        format!("gsii {} {} r_close {:?}", self.pmm.key(), self.simplify.key(), self.r_close)
    }

    /// Checks the numbers a user gives.
    pub fn check(&self) -> Result<(), RenderError> {
        self.pmm.check()?;
        self.simplify.check()?;
        if self.r_close.is_some_and(|r| !(r >= 0.0 && r.is_finite())) {
            return Err(RenderError::Settings(format!("gsii: r_close must be >= 0, got {:?}", self.r_close)));
        }
        Ok(())
    }
}
