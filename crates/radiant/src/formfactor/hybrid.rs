//! The hybrid engine: the hemi-cube decides visibility, the contour integral
//! gives the factor (the remedy of Hall & Rushmeier 1993 for the hemi-cube's
//! inaccuracy for near surfaces: once the visible surface is known, its form
//! factor may be computed analytically; Baum, Rushmeier & Winget 1989).
//!
//! For shooter i and each patch j the hemi-cube sees, it gives the visible
//! factor v_ij (pixels j wins) and the unoccluded factor u_ij (pixels j
//! covers, ignoring depth). The visible fraction v_ij / u_ij corrects the
//! exact unoccluded area-to-area factor F^a_ij:
//!
//! F_ij = F^a_ij · v_ij / u_ij,
//!
//! which is exact for unoccluded pairs (the ratio is 1) and, for partly
//! occluded ones, replaces the hemi-cube's point-sampled, aliased size of j
//! by the exact one while keeping its visibility estimate. That estimate is
//! still taken from i's centroid; where it matters (rows with partly
//! occluded pairs) the shooter is split into K x K sub-emitters, each with
//! its own hemi-cube and visible fraction (emitter subdivision):
//!
//! F_ij = Σ_s (A_s / A_i) F^a_sj · v_sj / u_sj.

use super::analytic::polygon_to_polygon;
use super::hemicube::{HemicubeEngine, HemicubeError, HemicubeOptions, HemicubeWorkspace};
use super::{FormFactorEngine, FormFactorRow};
use crate::geom::{Mesh, Polygon};

/// Absolute quadrature tolerance for each analytic pair factor.
const PAIR_TOLERANCE: f64 = 1e-7;

/// Visible fractions above this count as unoccluded.
const UNOCCLUDED: f64 = 1.0 - 1e-9;

/// How to build a [`HybridEngine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HybridOptions {
    pub hemicube: HemicubeOptions,
    /// K: rows with partly occluded pairs re-estimate visibility from K x K
    /// sub-emitters (1 = from the centroid only).
    pub emitter_subdivision: u32,
}

/// Hemi-cube visibility with analytic factors.
pub struct HybridEngine<'m> {
    hemicube: HemicubeEngine<'m>,
    emitter_subdivision: u32,
}

/// Scratch for one thread.
pub struct HybridWorkspace {
    hemicube: HemicubeWorkspace,
    visible: FormFactorRow,
    unoccluded: FormFactorRow,
    partial: Vec<u32>,
}

impl<'m> HybridEngine<'m> {
    /// Builds the engine over `mesh`.
    pub fn new(mesh: &'m Mesh, options: HybridOptions) -> Result<HybridEngine<'m>, HemicubeError> {
        Ok(HybridEngine {
            hemicube: HemicubeEngine::new(mesh, options.hemicube)?,
            emitter_subdivision: options.emitter_subdivision.max(1),
        })
    }

    /// Adds Σ_s (A_s / A_i) F^a_sj v_sj / u_sj for the patches `partial`.
    fn subdivided_emitter(&self, shooter: usize, ws: &mut HybridWorkspace, row: &mut FormFactorRow) {
        let patch = &self.mesh().patches()[shooter];
        let parts = patch.polygon.subdivide(self.emitter_subdivision);
        let partial = std::mem::take(&mut ws.partial);
        for part in &parts {
            self.hemicube.row_from_point(
                part.centroid(),
                patch.normal,
                Some(shooter),
                &mut ws.hemicube,
                &mut ws.visible,
                Some(&mut ws.unoccluded),
            );
            let weight = part.area() / patch.area;
            for &j in &partial {
                let j = j as usize;
                let (v, u) = (ws.visible.values()[j], ws.unoccluded.values()[j]);
                if v > 0.0 && u > 0.0 {
                    row.add(
                        j,
                        weight * pair_factor(part, &self.mesh().patches()[j].polygon) * (v / u).min(1.0),
                    );
                }
            }
        }
        ws.partial = partial;
    }
}

/// The exact unoccluded factor between two polygons.
fn pair_factor(a: &Polygon, b: &Polygon) -> f64 {
    polygon_to_polygon(a.vertices(), b.vertices(), PAIR_TOLERANCE).value
}

impl FormFactorEngine for HybridEngine<'_> {
    type Workspace = HybridWorkspace;

    fn mesh(&self) -> &Mesh {
        self.hemicube.mesh()
    }

    fn workspace(&self) -> HybridWorkspace {
        let n = self.mesh().patches().len();
        HybridWorkspace {
            hemicube: self.hemicube.workspace(),
            visible: FormFactorRow::new(n),
            unoccluded: FormFactorRow::new(n),
            partial: Vec::new(),
        }
    }

    fn row(&self, shooter: usize, ws: &mut HybridWorkspace, row: &mut FormFactorRow) {
        row.clear();
        self.hemicube.row_with_coverage(shooter, &mut ws.hemicube, &mut ws.visible, &mut ws.unoccluded);
        let patches = self.mesh().patches();
        ws.partial.clear();
        for (j, u) in ws.unoccluded.nonzeros() {
            let v = ws.visible.values()[j];
            if v <= 0.0 {
                continue;
            }
            let fraction = v / u;
            if fraction >= UNOCCLUDED || self.emitter_subdivision == 1 {
                row.add(j, pair_factor(&patches[shooter].polygon, &patches[j].polygon) * fraction.min(1.0));
            } else {
                ws.partial.push(j as u32);
            }
        }
        if !ws.partial.is_empty() {
            self.subdivided_emitter(shooter, ws, row);
        }
    }
}
