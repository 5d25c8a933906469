//! Progressive refinement radiosity (PRR): the patch with the most unshot
//! power shoots it to every element through its hemi-cube, until the unshot
//! power falls below a fraction of the initial
//! (Cohen, Chen, Wallace & Greenberg 1988).
//!
//! Each patch p keeps its unshot radiosity ΔB_p per band and each element e
//! its total radiosity B_e. A shot from p adds, for every element e,
//! ΔB_e = ρ_e ΔB_p F_{e→p} to B_e and ΔB_e A_e / A_p(e) to the unshot
//! radiosity of the patch owning e, then sets ΔB_p = 0. The state after any
//! shot is a consistent partial solution (the document's I_int): by the
//! linearity of transport the remaining shots only add to it.
//!
//! Per shot the work outside the shooter is O(elements it reaches): the
//! updates go to the touched elements only, and the next shooter and the
//! unshot fraction come from blocked sums and maxima ([`super::unshot`])
//! refreshed where the shot changed something.

use super::unshot::{UnshotBlocks, patch_power, total_unshot_power};
use super::{RadiosityScene, Shooter};
use crate::formfactor::FormFactorRow;
use crate::progress::Flow;
use std::time::Instant;

/// The solution so far; with the element mesh, everything needed to resume.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProgressiveState {
    /// Shots done.
    pub shots: u64,
    /// Total radiosity B per element and band (W/m²), element-major.
    pub radiosity: Vec<f64>,
    /// Unshot radiosity ΔB per patch and band (W/m²), patch-major.
    pub unshot: Vec<f64>,
    /// Σ_p A_p Σ_b E_pb: the power to shoot at the start (W).
    pub initial_unshot_power: f64,
    /// [`RadiosityScene::fingerprint`] of the scene this state belongs to.
    pub fingerprint: u64,
    /// The solver options that change the numbers (shooter, hemi-cube
    /// resolution, elements, adaptive subdivision), in words.
    pub options: String,
}

/// When to stop shooting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopRule {
    /// Stop when unshot power / initial unshot power falls below this
    /// (the paper's user-set percentage; 0.01 by default).
    pub unshot_fraction: f64,
    /// Stop after this many shots in total.
    pub max_shots: Option<u64>,
    /// Stop after this many seconds of this run.
    pub max_seconds: Option<f64>,
}

impl Default for StopRule {
    fn default() -> Self {
        StopRule { unshot_fraction: 0.01, max_shots: None, max_seconds: None }
    }
}

/// Why a run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The unshot fraction reached the rule's threshold.
    Converged,
    /// There is no unshot power left at all.
    NothingToShoot,
    ShotBudget,
    TimeBudget,
    /// The observer asked to stop (Ctrl-C, a user interrupting the pass).
    Interrupted,
}

/// What one shot did, for progress and convergence logs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShotReport {
    /// Shots done, counting this one.
    pub shots: u64,
    /// The patch that shot.
    pub patch: usize,
    /// Unshot fraction after the shot.
    pub unshot_fraction: f64,
    /// Seconds since the start of this run.
    pub seconds: f64,
}

/// A progressive solution in progress.
pub struct ProgressiveRefinement<'a, S: Shooter> {
    scene: &'a RadiosityScene,
    shooter: &'a S,
    state: ProgressiveState,
    workspace: S::Workspace,
    received: FormFactorRow,
    blocks: UnshotBlocks,
}

impl<'a, S: Shooter> ProgressiveRefinement<'a, S> {
    /// The state before any shot: B = E on every element, ΔB = E.
    pub fn new(scene: &'a RadiosityScene, shooter: &'a S) -> Self {
        let options = format!("{}, {}", shooter.options(), scene.element_options());
        Self::resume(scene, shooter, ProgressiveState::initial(scene, options))
    }

    /// Continues from a saved state of `scene` (checkpoints are checked
    /// against the scene's fingerprint when they are decoded).
    pub fn resume(scene: &'a RadiosityScene, shooter: &'a S, state: ProgressiveState) -> Self {
        let received = FormFactorRow::new(scene.elements().patches().len());
        let blocks = UnshotBlocks::new(scene, &state);
        ProgressiveRefinement { scene, shooter, workspace: shooter.workspace(), state, received, blocks }
    }

    /// The state, giving up the solver.
    pub fn into_state(self) -> ProgressiveState {
        self.state
    }

    /// The current state (a consistent partial solution).
    pub fn state(&self) -> &ProgressiveState {
        &self.state
    }

    /// Unshot power of patch `p`, summed over bands (W).
    pub fn unshot_power(&self, patch: usize) -> f64 {
        self.state.unshot_power(self.scene, patch)
    }

    /// Total unshot power over its initial value (0 when nothing emits);
    /// the same number as [`ProgressiveState::unshot_fraction`].
    pub fn unshot_fraction(&self) -> f64 {
        self.state.fraction_of(self.blocks.total())
    }

    /// The patch with the most unshot power (the lowest index on ties), if
    /// any has some.
    pub fn next_shooter(&self) -> Option<usize> {
        self.blocks.best()
    }

    /// Shoots patch `p`'s unshot radiosity to every element; returns what
    /// it shot, ΔB_p per band (W/m²).
    pub fn shoot(&mut self, patch: usize) -> Vec<f64> {
        self.shoot_routed(patch, |_, _| {})
    }

    /// [`ProgressiveRefinement::shoot`] with the per-shot update behind the
    /// shooter: `route` sees what is shot (ΔB_p per band) and the receiver
    /// factors F_{e→p} before they are delivered, and may take receivers
    /// out ([`FormFactorRow::retain`]) whose energy another transport
    /// carries (the non-Lambertian group of [`super::directional`]).
    pub fn shoot_routed(&mut self, patch: usize, route: impl FnOnce(&[f64], &mut FormFactorRow)) -> Vec<f64> {
        let scene = self.scene;
        let bands = scene.bands();
        let shot: Vec<f64> = self.state.unshot[patch * bands..][..bands].to_vec();
        self.state.unshot[patch * bands..][..bands].iter_mut().for_each(|u| *u = 0.0);
        self.blocks.touch(patch);
        self.shooter.receiver_factors(scene, patch, &mut self.workspace, &mut self.received);
        route(&shot, &mut self.received);
        deliver(scene, &mut self.state, &mut self.blocks, &shot, &mut self.received);
        self.state.shots += 1;
        shot
    }

    /// Adds `delta` (W/m² per band) to the radiosity B of `element` only,
    /// for radiosity that reaches it by another transport (its unshot
    /// share goes through [`ProgressiveRefinement::add_unshot`]).
    pub fn add_radiosity(&mut self, element: usize, delta: &[f64]) {
        let bands = self.scene.bands();
        for (b, d) in self.state.radiosity[element * bands..][..bands].iter_mut().zip(delta) {
            *b += d;
        }
    }

    /// Adds `delta` (W/m² per band, either sign) to the unshot radiosity ΔB of `patch`.
    pub fn add_unshot(&mut self, patch: usize, delta: &[f64]) {
        let bands = self.scene.bands();
        for (u, d) in self.state.unshot[patch * bands..][..bands].iter_mut().zip(delta) {
            *u += d;
        }
        self.blocks.touch(patch);
        self.blocks.refresh(self.scene, &self.state);
    }

    /// Σ_p A_p Σ_b |ΔB_pb| (W), the numerator of the unshot fraction.
    pub fn total_unshot_power(&self) -> f64 {
        self.blocks.total()
    }

    /// Counts a shot made by another transport (the non-Lambertian group).
    pub fn count_shot(&mut self) {
        self.state.shots += 1;
    }

    /// Adds to every element e the radiosity ρ_e X F_{e→p} that a shot of
    /// X = `amount` (ΔB per band, W/m², either sign) delivers through the
    /// receiver factors `received` (F_{e→p} of some patch p, as
    /// [`Shooter::receiver_factors`] gives them), and its area-weighted
    /// share to the unshot radiosity of e's patch. The shooting patch's
    /// own unshot radiosity and the shot count are left alone: with a
    /// negative amount and the factors of an earlier geometry this takes
    /// back what a shot delivered there, with a positive amount and the
    /// new factors it delivers it again (Chen 1990, incremental radiosity).
    pub fn deliver(&mut self, amount: &[f64], received: &mut FormFactorRow) {
        deliver(self.scene, &mut self.state, &mut self.blocks, amount, received);
    }

    /// Why to stop now, if the rule says so (checked before every shot).
    pub(super) fn stop_now(&self, rule: &StopRule, start: Instant) -> Option<StopReason> {
        if self.unshot_fraction() <= rule.unshot_fraction {
            return Some(StopReason::Converged);
        }
        if rule.max_shots.is_some_and(|n| self.state.shots >= n) {
            return Some(StopReason::ShotBudget);
        }
        if rule.max_seconds.is_some_and(|s| start.elapsed().as_secs_f64() >= s) {
            return Some(StopReason::TimeBudget);
        }
        None
    }

    /// Shoots until `rule` says stop or `observe` (called after every shot)
    /// returns [`Flow::Stop`].
    pub fn run(
        &mut self,
        rule: &StopRule,
        mut observe: impl FnMut(&ShotReport, &ProgressiveState) -> Flow,
    ) -> StopReason {
        let start = Instant::now();
        loop {
            if let Some(reason) = self.stop_now(rule, start) {
                return reason;
            }
            let Some(patch) = self.next_shooter() else {
                return StopReason::NothingToShoot;
            };
            self.shoot(patch);
            let report = ShotReport {
                shots: self.state.shots,
                patch,
                unshot_fraction: self.unshot_fraction(),
                seconds: start.elapsed().as_secs_f64(),
            };
            if observe(&report, &self.state) == Flow::Stop {
                return StopReason::Interrupted;
            }
        }
    }

    /// The ambient radiosity per band (Cohen et al. 1988, eq. 8-10): the
    /// unshot power spread evenly and reflected by the area-mean reflectance
    /// ρ̄, A = Σ ΔB_p A_p / Σ A_p / (1 - ρ̄).
    pub fn ambient(&self) -> Vec<f64> {
        self.state.ambient(self.scene)
    }

    /// Radiosity for display of an unconverged solution: B_e + ρ_e × ambient.
    pub fn display_radiosity(&self) -> Vec<f64> {
        self.state.display_radiosity(self.scene)
    }
}

/// [`ProgressiveRefinement::deliver`] on the parts of a solver.
fn deliver(
    scene: &RadiosityScene,
    state: &mut ProgressiveState,
    blocks: &mut UnshotBlocks,
    amount: &[f64],
    received: &mut FormFactorRow,
) {
    let bands = scene.bands();
    let elements = scene.elements().patches();
    let patches = scene.patches().patches();
    for (e, factor) in received.nonzeros() {
        let owner = scene.patch_of(e);
        let share = elements[e].area / patches[owner].area;
        let rho = scene.reflectance(e);
        for b in 0..bands {
            let delta = rho[b] * amount[b] * factor;
            state.radiosity[e * bands + b] += delta;
            state.unshot[owner * bands + b] += delta * share;
        }
        blocks.touch(owner);
    }
    blocks.refresh(scene, state);
}

impl ProgressiveState {
    /// The state before any shot: B = E on every element, ΔB = E.
    pub fn initial(scene: &RadiosityScene, options: String) -> ProgressiveState {
        let bands = scene.bands();
        let patches = scene.patches().patches();
        let unshot: Vec<f64> = (0..patches.len()).flat_map(|p| scene.emission(p).to_vec()).collect();
        let radiosity = (0..scene.elements().patches().len())
            .flat_map(|e| scene.emission(scene.patch_of(e)).to_vec())
            .collect();
        let initial_unshot_power = patches
            .iter()
            .enumerate()
            .map(|(p, patch)| patch.area * unshot[p * bands..][..bands].iter().sum::<f64>())
            .sum();
        ProgressiveState {
            shots: 0,
            radiosity,
            unshot,
            initial_unshot_power,
            fingerprint: scene.fingerprint(),
            options,
        }
    }

    /// Unshot power of patch `p`, summed over bands (W).
    pub fn unshot_power(&self, scene: &RadiosityScene, patch: usize) -> f64 {
        patch_power(scene, self, patch)
    }

    /// Total unshot power (summed by blocks, [`super::unshot`]) over its
    /// initial value (0 when nothing emits).
    pub fn unshot_fraction(&self, scene: &RadiosityScene) -> f64 {
        self.fraction_of(total_unshot_power(scene, self))
    }

    /// `total` over the initial unshot power (0 when nothing emits).
    fn fraction_of(&self, total: f64) -> f64 {
        if self.initial_unshot_power == 0.0 {
            return 0.0;
        }
        total / self.initial_unshot_power
    }

    /// See [`ProgressiveRefinement::ambient`].
    pub fn ambient(&self, scene: &RadiosityScene) -> Vec<f64> {
        let bands = scene.bands();
        let elements = scene.elements().patches();
        let patches = scene.patches().patches();
        let area: f64 = elements.iter().map(|e| e.area).sum();
        (0..bands)
            .map(|b| {
                let rho_mean =
                    elements.iter().enumerate().map(|(e, x)| x.area * scene.reflectance(e)[b]).sum::<f64>()
                        / area;
                let unshot =
                    patches.iter().enumerate().map(|(p, x)| x.area * self.unshot[p * bands + b]).sum::<f64>()
                        / area;
                unshot / (1.0 - rho_mean)
            })
            .collect()
    }

    /// See [`ProgressiveRefinement::display_radiosity`].
    pub fn display_radiosity(&self, scene: &RadiosityScene) -> Vec<f64> {
        let ambient = self.ambient(scene);
        let bands = scene.bands();
        let mut out = self.radiosity.clone();
        for (e, values) in out.chunks_exact_mut(bands).enumerate() {
            let rho = scene.reflectance(e);
            for b in 0..bands {
                values[b] += rho[b] * ambient[b];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::system::tests::cube_scene;
    use super::super::tests::DenseShooter;
    use super::*;

    #[test]
    fn converges_to_the_direct_solution_and_conserves_energy() {
        let scene = cube_scene([0.6, 0.3], 1);
        let shooter = DenseShooter::exact_cube(&scene);
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        let reason =
            prr.run(&StopRule { unshot_fraction: 1e-12, ..StopRule::default() }, |_, _| Flow::Continue);
        assert_eq!(reason, StopReason::Converged);
        let direct = shooter.direct_solution(&scene);
        for (a, b) in prr.state().radiosity.iter().zip(&direct) {
            assert!((a - b).abs() < 1e-10, "{a} vs {b}");
        }
        // In a closed enclosure: emitted power = absorbed power, Σ A (1-ρ)/ρ (B - E) = Σ A E.
        let elements = scene.elements().patches();
        for band in 0..1 {
            let emitted: f64 =
                (0..elements.len()).map(|e| elements[e].area * scene.emission(scene.patch_of(e))[band]).sum();
            let absorbed: f64 = (0..elements.len())
                .map(|e| {
                    let rho = scene.reflectance(e)[band];
                    let reflected =
                        prr.state().radiosity[e * 2 + band] - scene.emission(scene.patch_of(e))[band];
                    elements[e].area * reflected * (1.0 - rho) / rho
                })
                .sum();
            assert!((emitted - absorbed).abs() < 1e-9 * emitted);
        }
    }

    #[test]
    fn ambient_fills_in_the_unshot_energy() {
        let scene = cube_scene([0.5, 0.5], 1);
        let shooter = DenseShooter::exact_cube(&scene);
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        prr.run(&StopRule { max_shots: Some(3), unshot_fraction: 0.0, ..StopRule::default() }, |_, _| {
            Flow::Continue
        });
        let direct = shooter.direct_solution(&scene);
        let err = |b: &[f64]| b.iter().zip(&direct).step_by(2).map(|(x, y)| (x - y).abs()).sum::<f64>();
        assert!(err(&prr.display_radiosity()) < 0.5 * err(&prr.state().radiosity));
    }

    #[test]
    fn interrupting_and_resuming_gives_the_same_numbers() {
        let scene = cube_scene([0.7, 0.2], 2);
        let shooter = DenseShooter::exact_cube(&scene);
        let rule = StopRule { unshot_fraction: 1e-6, ..StopRule::default() };
        let mut whole = ProgressiveRefinement::new(&scene, &shooter);
        whole.run(&rule, |_, _| Flow::Continue);
        let mut first = ProgressiveRefinement::new(&scene, &shooter);
        let reason = first.run(&rule, |r, _| if r.shots == 7 { Flow::Stop } else { Flow::Continue });
        assert_eq!(reason, StopReason::Interrupted);
        let mut second = ProgressiveRefinement::resume(&scene, &shooter, first.state().clone());
        second.run(&rule, |_, _| Flow::Continue);
        assert_eq!(second.state(), whole.state());
    }
}
