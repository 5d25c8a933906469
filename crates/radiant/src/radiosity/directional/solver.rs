//! [`DirectionalRefinement`]: progressive refinement with a group of
//! non-Lambertian surfaces (Hall & Rushmeier 1993, §3).
//!
//! Lambertian patches shoot as in [`ProgressiveRefinement`], except that the
//! receivers of the group are taken out of each shot
//! ([`ProgressiveRefinement::shoot_routed`]): what the shot sends them is
//! kept as B_s,nr of the shooter with the shooter's factor F_{Q→M}. When
//! the group's unshot power (the power its members were sent, times their
//! directional-hemispherical reflectance at the incidence angle) is larger
//! than that of every Lambertian patch, every member shoots once
//! ([`super::group`]), and B_s,nr is cleared.
//!
//! [`EnergyBalance`] keeps the books: at any point, emitted power = power
//! absorbed + escaped + still unshot (Lambertian B_u and B_u,nL, power in
//! flight to the group, emission the group has not shot yet), to rounding.

use super::group::{GroupScratch, Incident};
use super::{HemicubePixels, Reflection, SurfaceOptics};
use crate::formfactor::hemicube::{HemicubeEngine, HemicubeError, HemicubeOptions, HemicubeWorkspace};
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::Vec3;
use crate::progress::Flow;
use crate::radiosity::field::BandField;
use crate::radiosity::{
    HemicubeShooter, ProgressiveRefinement, ProgressiveState, RadiosityScene, StopReason, StopRule,
};
use std::time::Instant;
use thiserror::Error;

/// Why a directional system cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DirectionalError {
    #[error("{got} surface optics for {expected} surfaces")]
    SurfaceCount { got: usize, expected: usize },
    #[error("surface {0:?}: a general reflector needs the 3 RGB bands of its material")]
    Bands(String),
    #[error(
        "surface {0:?}: spot emission must have one finite, non-negative radiance per band and a unit axis"
    )]
    Spot(String),
    #[error("pixel groups must have at least 1 pixel")]
    GroupSize,
    #[error(transparent)]
    Hemicube(#[from] HemicubeError),
}

/// A radiosity scene with directional optics, its shooters and hemi-cube.
pub struct DirectionalSystem<'s> {
    pub(super) scene: &'s RadiosityScene,
    pub(super) optics: Vec<SurfaceOptics>,
    pub(super) shooter: HemicubeShooter<'s>,
    pub(super) engine: HemicubeEngine<'s>,
    pub(super) pixels: HemicubePixels,
    /// Per patch: its index among the members of the group.
    pub(super) member_of: Vec<Option<u32>>,
    /// The patches of the group, ascending.
    pub(super) members: Vec<usize>,
    pub(super) incident_rule: IncidentRule,
}

/// How a member turns what it was sent into incident radiance per pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IncidentRule {
    /// The radiance as it left the source, through the member's own
    /// hemi-cube (Hall & Rushmeier 1993, Eqs. 8 and 15): accurate for
    /// members small against their sources, energy balanced only to the
    /// hemi-cubes' reciprocity error.
    #[default]
    Gathered,
    /// Exactly the power the source's hemi-cube sent, spread over the
    /// pixels through which the member sees it: energy balanced to
    /// rounding, but a member that covers few pixels of its source's
    /// hemi-cube gets an aliased share.
    Reciprocal,
}

impl<'s> DirectionalSystem<'s> {
    /// `optics` per surface of `scene`; hemi-cubes of `hemicube` options
    /// at every shooter, pixel groups of `group_size` × `group_size` pixels
    /// (Eq. 15).
    pub fn new(
        scene: &'s RadiosityScene,
        optics: Vec<SurfaceOptics>,
        hemicube: HemicubeOptions,
        group_size: usize,
    ) -> Result<Self, DirectionalError> {
        let surfaces = scene.patches().surfaces();
        if optics.len() != surfaces.len() {
            return Err(DirectionalError::SurfaceCount { got: optics.len(), expected: surfaces.len() });
        }
        if group_size == 0 {
            return Err(DirectionalError::GroupSize);
        }
        for (s, o) in surfaces.iter().zip(&optics) {
            if matches!(o.reflection, Reflection::General { .. }) && scene.bands() != 3 {
                return Err(DirectionalError::Bands(s.name.clone()));
            }
            if let Some(spot) = &o.spot {
                let ok = spot.radiance.len() == scene.bands()
                    && spot.radiance.iter().all(|l| l.is_finite() && *l >= 0.0)
                    && (spot.axis.length() - 1.0).abs() < 1e-9
                    && spot.exponent.is_finite()
                    && spot.exponent >= 0.0;
                if !ok {
                    return Err(DirectionalError::Spot(s.name.clone()));
                }
            }
        }
        let shooter = HemicubeShooter::new(scene, hemicube)?;
        let engine = HemicubeEngine::new(scene.elements(), hemicube)?;
        let pixels = HemicubePixels::new(engine.delta_form_factors(), group_size);
        let patches = scene.patches().patches();
        let members: Vec<usize> =
            (0..patches.len()).filter(|&p| optics[patches[p].surface as usize].is_directional()).collect();
        let mut member_of = vec![None; patches.len()];
        for (m, &p) in members.iter().enumerate() {
            member_of[p] = Some(m as u32);
        }
        Ok(DirectionalSystem {
            scene,
            optics,
            shooter,
            engine,
            pixels,
            member_of,
            members,
            incident_rule: IncidentRule::default(),
        })
    }

    /// The same system with another [`IncidentRule`].
    pub fn with_incident_rule(mut self, rule: IncidentRule) -> Self {
        self.incident_rule = rule;
        self
    }

    /// The radiosity scene.
    pub fn scene(&self) -> &'s RadiosityScene {
        self.scene
    }

    /// The patches of the non-Lambertian group.
    pub fn members(&self) -> &[usize] {
        &self.members
    }

    /// The optics of `patch`'s surface.
    pub(super) fn optics_of(&self, patch: usize) -> &SurfaceOptics {
        &self.optics[self.scene.patches().patches()[patch].surface as usize]
    }

    /// ρ_dh per band of member `patch` for light arriving from the unit
    /// world direction `toward_source` (pointing away from the patch).
    pub(super) fn albedo(&self, patch: usize, toward_source: Vec3) -> Vec<f64> {
        let p = &self.scene.patches().patches()[patch];
        let element = self.scene.elements_of(patch).start;
        match &self.optics_of(patch).reflection {
            Reflection::General { hemisphere, .. } => hemisphere.albedo(toward_source.dot(p.normal)).to_vec(),
            _ => self.scene.reflectance(element).to_vec(),
        }
    }

    /// A solver at the state before any shot.
    pub fn refinement(&'s self) -> DirectionalRefinement<'s> {
        DirectionalRefinement::new(self)
    }
}

/// The power books of a run (W, summed over bands).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBalance {
    /// Power emitted (diffuse and spot emission).
    pub emitted: f64,
    /// Absorbed by Lambertian elements, (1 - ρ) of what they received.
    pub absorbed_lambertian: f64,
    /// Absorbed by the group: received minus reflected.
    pub absorbed_directional: f64,
    /// Shot through hemi-cube pixels that see nothing.
    pub escaped: f64,
    /// Lambertian unshot power, Σ A (B_u + B_u,nL).
    pub unshot_lambertian: f64,
    /// Power sent to the group and not yet redistributed.
    pub in_flight: f64,
    /// Emission of group members not yet shot.
    pub unshot_emission: f64,
    /// Power the group gathered minus the power it was sent (0 with
    /// [`IncidentRule::Reciprocal`]; the hemi-cubes' reciprocity error
    /// with [`IncidentRule::Gathered`]).
    pub reciprocity: f64,
}

impl EnergyBalance {
    /// emitted + reciprocity - (absorbed + escaped + unshot + in flight):
    /// 0 to rounding.
    pub fn residual(&self) -> f64 {
        self.emitted + self.reciprocity
            - self.absorbed_lambertian
            - self.absorbed_directional
            - self.escaped
            - self.unshot_lambertian
            - self.in_flight
            - self.unshot_emission
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalReport {
    /// Shots so far (a group phase counts as one).
    pub shots: u64,
    /// Group phases so far.
    pub group_shots: u64,
    /// The Lambertian patch that shot, or `None` for a group phase.
    pub patch: Option<usize>,
    pub unshot_fraction: f64,
    pub seconds: f64,
}

/// A directional progressive solution in progress.
pub struct DirectionalRefinement<'s> {
    pub(super) system: &'s DirectionalSystem<'s>,
    pub(super) prr: ProgressiveRefinement<'s, HemicubeShooter<'s>>,
    pub(super) workspace: HemicubeWorkspace,
    /// B_s,nr per patch (W/m² per band).
    pub(super) shot_not_redistributed: BandField,
    /// B_u,nL per patch (W/m² per band), and the patches that have some.
    pub(super) unshot_from_group: BandField,
    pub(super) touched_from_group: Vec<usize>,
    /// Per member: what it was sent and has not redistributed.
    pub(super) incident: Vec<Incident>,
    /// Per member: what the running group phase sends it (for the next).
    pub(super) next: Vec<Incident>,
    /// Per member: its emitted radiance not yet shot (isotropic part, W/(m² sr) per band) and whether its spot is unshot.
    pub(super) emission: BandField,
    pub(super) spot_unshot: bool,
    /// Estimated reflected power of the group's next phase (W).
    pub(super) group_power: f64,
    pub(super) next_group_power: f64,
    pub(super) group_shots: u64,
    pub(super) energy: EnergyBalance,
    pub(super) scratch: GroupScratch,
    row: FormFactorRow,
}

impl<'s> DirectionalRefinement<'s> {
    fn new(system: &'s DirectionalSystem<'s>) -> Self {
        let scene = system.scene;
        let bands = scene.bands();
        let patches = scene.patches().patches();
        let mut prr = ProgressiveRefinement::new(scene, &system.shooter);
        let members = system.members.len();
        let mut emission = BandField::zeros(members, bands);
        let mut energy =
            EnergyBalance { emitted: prr.state().initial_unshot_power, ..EnergyBalance::default() };
        let mut scratch = GroupScratch::new(system);
        for (m, &p) in system.members.iter().enumerate() {
            // A member's diffuse emission is shot by the group, as isotropic radiance E / π.
            let e = scene.emission(p).to_vec();
            emission.add_scaled(m, &e, 1.0 / std::f64::consts::PI);
            prr.add_unshot(p, &e.iter().map(|x| -x).collect::<Vec<_>>());
            for element in scene.elements_of(p) {
                prr.add_radiosity(element, &e.iter().map(|x| -x).collect::<Vec<_>>());
            }
            let power =
                patches[p].area * scratch.emitted_flux(system, m, &emission, true).iter().sum::<f64>();
            energy.unshot_emission += power;
        }
        let spot_power = energy.unshot_emission
            - system
                .members
                .iter()
                .map(|&p| patches[p].area * scene.emission(p).iter().sum::<f64>())
                .sum::<f64>();
        energy.emitted += spot_power;
        let group_power = energy.unshot_emission;
        let workspace = system.engine.workspace();
        DirectionalRefinement {
            system,
            prr,
            workspace,
            shot_not_redistributed: BandField::zeros(patches.len(), bands),
            unshot_from_group: BandField::zeros(patches.len(), bands),
            touched_from_group: Vec::new(),
            incident: vec![Incident::default(); members],
            next: vec![Incident::default(); members],
            emission,
            spot_unshot: true,
            group_power,
            next_group_power: 0.0,
            group_shots: 0,
            energy,
            scratch,
            row: FormFactorRow::new(patches.len()),
        }
    }

    /// The Lambertian part of the solution: radiosity B per element (for
    /// members, the radiosity they have shot), B_u per patch.
    pub fn progressive(&self) -> &ProgressiveRefinement<'s, HemicubeShooter<'s>> {
        &self.prr
    }

    /// Total radiosity per element (W/m², element-major).
    pub fn radiosity(&self) -> &[f64] {
        &self.prr.state().radiosity
    }

    /// B_s,nr per patch.
    pub fn shot_not_redistributed(&self) -> &BandField {
        &self.shot_not_redistributed
    }

    /// The power books so far.
    pub fn energy(&self) -> EnergyBalance {
        let mut e = self.energy;
        let patches = self.system.scene.patches().patches();
        e.unshot_lambertian = self.prr.total_unshot_power()
            + self
                .touched_from_group
                .iter()
                .map(|&p| patches[p].area * self.unshot_from_group.magnitude(p))
                .sum::<f64>();
        e
    }

    /// Group phases so far.
    pub fn group_shots(&self) -> u64 {
        self.group_shots
    }

    /// Total unshot power over the emitted power (0 when nothing emits).
    pub fn unshot_fraction(&self) -> f64 {
        let e = self.energy();
        if e.emitted == 0.0 {
            return 0.0;
        }
        (e.unshot_lambertian + self.group_power) / e.emitted
    }

    /// One step: the group shoots when its unshot power is the largest,
    /// else the Lambertian patch with the most; `None` when nothing is left.
    pub fn step(&mut self) -> Option<Option<usize>> {
        let lambertian = self.prr.next_shooter();
        let best = lambertian.map_or(0.0, |p| self.prr.unshot_power(p));
        if !self.system.members.is_empty() && self.group_power > 0.0 && self.group_power >= best {
            self.shoot_group();
            return Some(None);
        }
        let patch = lambertian?;
        self.shoot_lambertian(patch);
        Some(Some(patch))
    }

    /// A Lambertian patch shoots; what it sends to the group is recorded.
    fn shoot_lambertian(&mut self, patch: usize) {
        let system = self.system;
        let scene = system.scene;
        let elements = scene.elements().patches();
        let shooter_area = scene.patches().patches()[patch].area;
        let row = &mut self.row;
        row.clear();
        let mut seen = 0.0;
        let mut absorbed = 0.0;
        let shot = self.prr.shoot_routed(patch, |shot, received| {
            received.retain(|e, f| {
                let to_patch = f * elements[e].area / shooter_area;
                seen += to_patch;
                let owner = scene.patch_of(e);
                if system.member_of[owner].is_some() {
                    row.add(owner, to_patch);
                    return false;
                }
                let rho = scene.reflectance(e);
                absorbed +=
                    elements[e].area * f * shot.iter().zip(rho).map(|(x, r)| x * (1.0 - r)).sum::<f64>();
                true
            });
        });
        let power: f64 = shooter_area * shot.iter().sum::<f64>();
        self.energy.escaped += power * (1.0 - seen);
        self.energy.absorbed_lambertian += absorbed;
        self.shot_not_redistributed.add_scaled(patch, &shot, 1.0);
        let source = scene.patches().patches()[patch].centroid;
        for (member_patch, factor) in self.row.nonzeros() {
            let m = system.member_of[member_patch].map_or(0, |m| m as usize);
            self.incident[m].lambertian.insert(patch as u32, factor);
            let to = (source - scene.patches().patches()[member_patch].centroid).normalize_or_zero();
            let albedo = system.albedo(member_patch, to);
            self.energy.in_flight += power * factor;
            self.group_power +=
                shooter_area * factor * shot.iter().zip(&albedo).map(|(x, a)| x * a).sum::<f64>();
        }
    }

    /// Shoots until `rule` says stop or `observe` (after every step, with
    /// the report and the Lambertian part of the state) says stop.
    pub fn run(
        &mut self,
        rule: &StopRule,
        mut observe: impl FnMut(&DirectionalReport, &ProgressiveState) -> Flow,
    ) -> StopReason {
        let start = Instant::now();
        loop {
            if self.unshot_fraction() <= rule.unshot_fraction {
                return StopReason::Converged;
            }
            if rule.max_shots.is_some_and(|n| self.prr.state().shots >= n) {
                return StopReason::ShotBudget;
            }
            if rule.max_seconds.is_some_and(|s| start.elapsed().as_secs_f64() >= s) {
                return StopReason::TimeBudget;
            }
            let Some(patch) = self.step() else {
                return StopReason::NothingToShoot;
            };
            let report = DirectionalReport {
                shots: self.prr.state().shots,
                group_shots: self.group_shots,
                patch,
                unshot_fraction: self.unshot_fraction(),
                seconds: start.elapsed().as_secs_f64(),
            };
            if observe(&report, self.prr.state()) == Flow::Stop {
                return StopReason::Interrupted;
            }
        }
    }

    /// The state, giving up the solver: radiosity B per element (members:
    /// what they shot) and Lambertian B_u per patch.
    pub fn into_state(self) -> ProgressiveState {
        self.prr.into_state()
    }

    /// Radiosity for display: B_e + ρ_e × ambient of the Lambertian unshot power.
    pub fn display_radiosity(&self) -> Vec<f64> {
        self.prr.display_radiosity()
    }
}
