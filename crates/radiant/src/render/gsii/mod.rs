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
pub mod simplify;

pub use boxes::{ClusterGeometry, SimpleBox, absorbed_fraction, escape_box, shrunk_box};
pub use classes::{
    BoxMethod, SimplifyOptions, SurfaceClass, Thresholds, characteristic_length, classify, eq3,
};
pub use clusters::{Cluster, find_clusters};
pub use simplify::{ClusterBox, ClusterReport, Simplified, SimplifyReport, simplify};
