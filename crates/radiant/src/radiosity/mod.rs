//! Radiosity: the diffuse energy balance B = E + ρ F B on a mesh of
//! patches (shooters) and elements (receivers), solved by progressive
//! refinement (Cohen, Chen, Wallace & Greenberg 1988; as used by Hall & Rushmeier 1993,
//! Chen, Rushmeier, Miller & Turner 1991 and Rushmeier, Patterson & Veerasamy 1993) and, for
//! checking, by gathering.
//!
//! Radiosity B and emission E are in W/m² per band (any number of bands,
//! e.g. RGB); reflectances ρ are per band and in [0, 1).

mod adaptive;
mod checkpoint;
pub mod directional;
mod field;
mod gather;
mod progressive;
mod scene_solve;
mod shooters;
mod system;
mod unshot;

pub use adaptive::{AdaptiveError, AdaptiveOptions, AdaptiveRefinement};
pub use checkpoint::CheckpointError;
pub use field::BandField;
pub use gather::{DIRECT_LIMIT, DirectError, GatherMethod, GatherReport, gather, solve_direct};
pub use progressive::{ProgressiveRefinement, ProgressiveState, ShotReport, StopReason, StopRule};
pub use scene_solve::{DiffuseOptics, RadiosityError, RadiositySettings, RadiositySolution, solve_radiosity};
pub use shooters::{
    AnyShooter, AnyShooterWorkspace, HemicubeShooter, HemicubeShooterWorkspace, ReceiverShooter,
    ReceiverVisibility, ReceiverWorkspace, ShooterKind,
};
pub use system::{Element, RadiosityScene, SceneError};

use crate::formfactor::FormFactorRow;

/// Gives, for one shooting patch p, the receiver factors F_{e→p} of every
/// element e: the fraction of the energy leaving e that reaches p, so that
/// the radiosity e receives from p's unshot radiosity ΔB_p is
/// ΔB_e = ρ_e ΔB_p F_{e→p} (reciprocity turns the hemi-cube's F_{p→e} into
/// F_{p→e} A_p / A_e).
pub trait Shooter: Sync {
    /// Per-thread scratch memory.
    type Workspace: Send;

    /// Fresh scratch memory.
    fn workspace(&self) -> Self::Workspace;

    /// The options that change its numbers, in words (a checkpoint is tied
    /// to them).
    fn options(&self) -> String;

    /// Fills `received` (cleared first, one entry per element) for `patch`.
    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        workspace: &mut Self::Workspace,
        received: &mut FormFactorRow,
    );
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::formfactor::DenseEngine;

    /// A shooter with a synthetic closed, reciprocal factor set:
    /// F_{e→p} = A_p / (A_total - A_own surface) for p on another surface.
    pub(crate) struct DenseShooter {
        /// F_{e→p}, element-major.
        factors: Vec<f64>,
        patches: usize,
    }

    impl DenseShooter {
        pub(crate) fn exact_cube(scene: &RadiosityScene) -> DenseShooter {
            let mesh = scene.patches();
            let total: f64 = mesh.surfaces().iter().map(|s| s.area).sum();
            let patches = mesh.patches();
            let factors = scene
                .elements()
                .patches()
                .iter()
                .flat_map(|e| {
                    let own = mesh.surfaces()[e.surface as usize].area;
                    patches
                        .iter()
                        .map(move |p| if p.surface == e.surface { 0.0 } else { p.area / (total - own) })
                })
                .collect();
            DenseShooter { factors, patches: patches.len() }
        }

        /// The element-level solution of B_e = E_e + ρ_e Σ_p F_{e→p} B_p,
        /// by Jacobi iteration to convergence.
        pub(crate) fn direct_solution(&self, scene: &RadiosityScene) -> Vec<f64> {
            let bands = scene.bands();
            let elements = scene.elements().patches();
            let mut b: Vec<f64> =
                (0..elements.len()).flat_map(|e| scene.emission(scene.patch_of(e)).to_vec()).collect();
            for _ in 0..5000 {
                let mut patch_b = vec![0.0; self.patches * bands];
                for (e, x) in elements.iter().enumerate() {
                    let p = scene.patch_of(e);
                    let a_p = scene.patches().patches()[p].area;
                    for k in 0..bands {
                        patch_b[p * bands + k] += x.area / a_p * b[e * bands + k];
                    }
                }
                for e in 0..elements.len() {
                    for k in 0..bands {
                        let h: f64 = (0..self.patches)
                            .map(|p| self.factors[e * self.patches + p] * patch_b[p * bands + k])
                            .sum();
                        b[e * bands + k] = scene.emission(scene.patch_of(e))[k] + scene.reflectance(e)[k] * h;
                    }
                }
            }
            b
        }

        /// The same factors as a patch-level engine (elements must be the patches).
        pub(crate) fn patch_engine(&self, scene: &RadiosityScene) -> DenseEngine {
            assert_eq!(scene.elements().patches().len(), self.patches);
            DenseEngine::new(scene.patches().clone(), self.factors.clone()).unwrap()
        }
    }

    impl Shooter for DenseShooter {
        type Workspace = ();
        fn workspace(&self) {}
        fn options(&self) -> String {
            "dense test factors".into()
        }
        fn receiver_factors(
            &self,
            scene: &RadiosityScene,
            patch: usize,
            _: &mut (),
            received: &mut FormFactorRow,
        ) {
            received.clear();
            for e in 0..scene.elements().patches().len() {
                received.add(e, self.factors[e * self.patches + patch]);
            }
        }
    }
}
