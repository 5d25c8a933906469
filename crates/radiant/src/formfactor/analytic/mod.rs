//! Analytic (contour-integral) form factors with no occlusion.
//!
//! - [`point_to_polygon`]: differential area to polygon, exact (Lambert's
//!   contour integral, clipped to the front half-space).
//! - [`polygon_to_polygon`]: polygon to polygon by adaptive cubature of
//!   the former, to a requested absolute tolerance.
//! - [`AnalyticEngine`]: a [`FormFactorEngine`](super::FormFactorEngine)
//!   over a mesh built on them, **exact only for scenes without
//!   occluders**; the independent check of the hemi-cube (the note of
//!   Hall & Rushmeier 1993: once the visible surface is known, its form factor may
//!   be computed analytically instead).

mod contour;
mod engine;
mod quadrature;

pub use contour::point_to_polygon;
pub(crate) use contour::{edge_term, point_to_planar};
pub use engine::AnalyticEngine;
pub use quadrature::{FormFactorEstimate, MAX_EVALUATIONS, polygon_to_polygon};
