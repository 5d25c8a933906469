//! One phase of the non-Lambertian group (Hall & Rushmeier 1993, §3 and
//! §5): every member M looks out through its hemi-cube, turns what it was
//! sent into the radiance arriving through each pixel, reflects it
//! (Eq. 8 isotropic, Eq. 10 mirror, Eqs. 15-17 reflectance hemisphere, or
//! Eq. 8 pixel by pixel) and shoots it through each pixel (Eq. 9): to a
//! Lambertian element e as ΔB_e = ρ_e π I_p ΔF_p A_M / A_e, to another
//! member P as the radiance I_{u,M,P} averaged over the pixels through
//! which M sees P (Eq. 11), kept for the next phase.

use super::solver::{DirectionalRefinement, DirectionalSystem};
use super::{IncidentRule, Reflection, SpotEmission};
use crate::formfactor::FormFactorRow;
use crate::formfactor::hemicube::{Face, HemicubeFrame, NONE};
use crate::geom::Vec3;
use crate::radiosity::field::BandField;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// What a member was sent and has not redistributed yet.
#[derive(Clone, Debug, Default)]
pub(crate) struct Incident {
    /// Lambertian shooters Q since the member last shot, with their
    /// factor F_{Q→M} (the radiosity sent is their B_s,nr).
    pub lambertian: BTreeMap<u32, f64>,
    /// Members Q that shot at it: F_{Q→M} and the Eq. 11 radiance
    /// I_{u,Q,M} per band (while a phase runs: Σ I ΔF, averaged at its end).
    pub directional: BTreeMap<u32, (f64, Vec<f64>)>,
}

/// Scratch memory of a group phase.
pub(crate) struct GroupScratch {
    /// Element id seen through each pixel.
    ids: Vec<u32>,
    /// Radiance arriving, leaving and emitted through each pixel (W/(m² sr)).
    incoming: BandField,
    outgoing: BandField,
    emitted: BandField,
    /// F_{M→Q} per patch, from the member's hemi-cube.
    seen: FormFactorRow,
    /// The element row of the member's hemi-cube (unused beyond the item buffer).
    elements: FormFactorRow,
    /// Radiance arriving from each source patch, and the sources set.
    source_radiance: BandField,
    sources: Vec<usize>,
    /// Irradiance received per Lambertian element, and the elements set.
    irradiance: BandField,
    receivers: Vec<usize>,
    /// Eq. 15's H_g per pixel group and Eq. 16's node radiances.
    group_irradiance: Vec<[f64; 3]>,
    nodes: Vec<[f64; 3]>,
}

impl GroupScratch {
    pub fn new(system: &DirectionalSystem) -> GroupScratch {
        let scene = system.scene;
        let bands = scene.bands();
        let pixels = system.pixels.len();
        let patches = scene.patches().patches().len();
        let elements = scene.elements().patches().len();
        GroupScratch {
            ids: vec![NONE; pixels],
            incoming: BandField::zeros(pixels, bands),
            outgoing: BandField::zeros(pixels, bands),
            emitted: BandField::zeros(pixels, bands),
            seen: FormFactorRow::new(patches),
            elements: FormFactorRow::new(elements),
            source_radiance: BandField::zeros(patches, bands),
            sources: Vec::new(),
            irradiance: BandField::zeros(elements, bands),
            receivers: Vec::new(),
            group_irradiance: vec![[0.0; 3]; system.pixels.groups()],
            nodes: Vec::new(),
        }
    }

    /// Fills `emitted` with member `m`'s unshot emission per pixel
    /// (isotropic `emission` and, if `spot`, its spotlight) and returns
    /// Σ_p π L_p ΔF_p per band (W/m²).
    pub fn emitted_flux(
        &mut self,
        system: &DirectionalSystem,
        m: usize,
        emission: &BandField,
        spot: bool,
    ) -> Vec<f64> {
        let patch = system.members[m];
        let frame = HemicubeFrame::from_patch(&system.scene.patches().patches()[patch]);
        let spot: Option<&SpotEmission> = if spot { system.optics_of(patch).spot.as_ref() } else { None };
        let pixels = &system.pixels;
        let bands = emission.bands();
        let mut flux = vec![0.0; bands];
        for k in 0..pixels.len() {
            let d = pixels.direction(k);
            let world = frame.u * d.x + frame.v * d.y + frame.n * d.z;
            let out = self.emitted.get_mut(k);
            for b in 0..bands {
                out[b] = emission.get(m)[b] + spot.map_or(0.0, |s| s.radiance(world, b));
                flux[b] += PI * out[b] * pixels.delta(k);
            }
        }
        flux
    }
}

impl DirectionalRefinement<'_> {
    /// Every member shoots once, then the books move to the next phase.
    pub(super) fn shoot_group(&mut self) {
        for m in 0..self.system.members.len() {
            self.shoot_member(m);
        }
        self.shot_not_redistributed.clear();
        for p in std::mem::take(&mut self.touched_from_group) {
            let delta = self.unshot_from_group.get(p).to_vec();
            self.prr.add_unshot(p, &delta);
            self.unshot_from_group.clear_item(p);
        }
        let members = self.system.members.len();
        self.incident = std::mem::replace(&mut self.next, vec![Incident::default(); members]);
        for incident in &mut self.incident {
            for (factor, radiance) in incident.directional.values_mut() {
                radiance.iter_mut().for_each(|x| *x /= *factor);
            }
        }
        self.group_power = std::mem::take(&mut self.next_group_power);
        self.spot_unshot = false;
        self.emission.clear();
        self.group_shots += 1;
        self.prr.count_shot();
    }

    /// Member `m` shoots what it was sent and its unshot emission.
    fn shoot_member(&mut self, m: usize) {
        let system = self.system;
        let (scene, pixels) = (system.scene, &system.pixels);
        let pm = system.members[m];
        let patch = &scene.patches().patches()[pm];
        let frame = HemicubeFrame::from_patch(patch);
        let s = &mut self.scratch;
        system.engine.view_row(&frame, None, &mut self.workspace, &mut s.elements, None);
        let buffer = self.workspace.item_buffer();
        s.ids.clear();
        Face::ALL.iter().for_each(|&f| s.ids.extend_from_slice(buffer.items(f)));
        s.seen.clear();
        for (k, &id) in s.ids.iter().enumerate() {
            if id != NONE && scene.patch_of(id as usize) != pm {
                s.seen.add(scene.patch_of(id as usize), pixels.delta(k));
            }
        }
        let received = self.incoming_radiance(m, &frame);
        let reflected = self.reflect(m, &received);
        let s = &mut self.scratch;
        let emitted = if self.spot_unshot || self.emission.magnitude(m) > 0.0 {
            s.emitted_flux(system, m, &self.emission, self.spot_unshot)
        } else {
            s.emitted.clear();
            vec![0.0; scene.bands()]
        };
        let area = patch.area;
        self.energy.unshot_emission -= area * emitted.iter().sum::<f64>();
        self.energy.absorbed_directional += area * (received.iter().sum::<f64>() - reflected);
        self.deliver(m, &frame);
        self.incident[m] = Incident::default();
    }

    /// The radiance arriving through each pixel of member `m` (into
    /// `scratch.incoming`) from what it was sent; returns the irradiance
    /// H_M per band (W/m²) and adds to the books' reciprocity term the
    /// difference between the power gathered and the power sent.
    ///
    /// A source Q sent the irradiance E_{Q,M} = B_s,nr,Q F_{Q→M} A_Q / A_M
    /// (Lambertian Q) or π I_{u,Q,M} F_{Q→M} A_Q / A_M (a member), with the
    /// factor F_{Q→M} of Q's own hemi-cube. [`IncidentRule::Gathered`]
    /// takes the radiance through the pixels that see Q as it left Q,
    /// B_s,nr,Q / π or I_{u,Q,M} (the paper's Eqs. 8 and 15); the power
    /// then follows M's hemi-cube, F_{M→Q}. [`IncidentRule::Reciprocal`]
    /// spreads exactly E_{Q,M} over those pixels, I = E / (π F_{M→Q}), a
    /// source M does not see going to the pixel toward its centroid.
    fn incoming_radiance(&mut self, m: usize, frame: &HemicubeFrame) -> Vec<f64> {
        let system = self.system;
        let scene = system.scene;
        let bands = scene.bands();
        let patches = scene.patches().patches();
        let pm = system.members[m];
        let s = &mut self.scratch;
        let incident = &self.incident[m];
        let mut total = vec![0.0; bands];
        let mut sent_power = 0.0;
        let mut fallback: Vec<(usize, Vec<f64>)> = Vec::new();
        let sources = incident
            .lambertian
            .iter()
            .map(|(&q, &f)| (q as usize, f, self.shot_not_redistributed.get(q as usize).to_vec()))
            .chain(
                incident
                    .directional
                    .iter()
                    .map(|(&q, (f, i))| (q as usize, *f, i.iter().map(|x| PI * x).collect())),
            );
        s.sources.clear();
        let gathered_rule = system.incident_rule == IncidentRule::Gathered;
        for (q, factor, radiosity) in sources {
            let scale = factor * patches[q].area / patches[pm].area;
            let irradiance: Vec<f64> = radiosity.iter().map(|b| b * scale).collect();
            sent_power += patches[pm].area * irradiance.iter().sum::<f64>();
            let f_mq = s.seen.values()[q];
            if gathered_rule && system.member_of[q].is_none() {
                // Gathered below from every Lambertian patch M sees, whether or not Q's hemi-cube saw M.
                continue;
            }
            let (radiance, gathered) = match system.incident_rule {
                IncidentRule::Gathered => (radiosity.iter().map(|b| b / PI).collect::<Vec<_>>(), f_mq),
                IncidentRule::Reciprocal if f_mq > 0.0 => {
                    (irradiance.iter().map(|e| e / (PI * f_mq)).collect(), f_mq)
                }
                IncidentRule::Reciprocal => {
                    let to = frame.direction_to_local(patches[q].centroid - frame.eye);
                    let k = system.pixels.pixel_of(Vec3::from_array(to).normalize_or(Vec3::Z));
                    let radiance: Vec<f64> =
                        irradiance.iter().map(|e| e / (PI * system.pixels.delta(k))).collect();
                    fallback.push((k, radiance));
                    total.iter_mut().zip(&irradiance).for_each(|(t, e)| *t += e);
                    continue;
                }
            };
            total.iter_mut().zip(&radiance).for_each(|(t, i)| *t += PI * i * gathered);
            if f_mq > 0.0 {
                s.source_radiance.add_scaled(q, &radiance, 1.0);
                s.sources.push(q);
            }
        }
        if gathered_rule {
            for (q, f_mq) in s.seen.nonzeros() {
                let radiosity = self.shot_not_redistributed.get(q);
                if system.member_of[q].is_none() && radiosity.iter().any(|b| *b != 0.0) {
                    s.source_radiance.add_scaled(q, radiosity, 1.0 / PI);
                    s.sources.push(q);
                    total.iter_mut().zip(radiosity).for_each(|(t, b)| *t += b * f_mq);
                }
            }
        }
        for (k, &id) in s.ids.iter().enumerate() {
            let incoming = s.incoming.get_mut(k);
            incoming.fill(0.0);
            if id != NONE {
                let q = scene.patch_of(id as usize);
                if q != pm {
                    incoming.copy_from_slice(s.source_radiance.get(q));
                }
            }
        }
        for (k, radiance) in fallback {
            s.incoming.add_scaled(k, &radiance, 1.0);
        }
        for &q in &s.sources {
            s.source_radiance.clear_item(q);
        }
        self.energy.in_flight -= sent_power;
        self.energy.reciprocity += patches[pm].area * total.iter().sum::<f64>() - sent_power;
        total
    }

    /// The reflected radiance through each pixel (into `scratch.outgoing`)
    /// from `scratch.incoming`; returns the reflected flux Σ_p π I_p ΔF_p
    /// summed over bands (W/m²).
    fn reflect(&mut self, m: usize, received: &[f64]) -> f64 {
        let system = self.system;
        let scene = system.scene;
        let pm = system.members[m];
        let pixels = &system.pixels;
        let rho = scene.reflectance(scene.elements_of(pm).start);
        let s = &mut self.scratch;
        let bands = scene.bands();
        match &system.optics_of(pm).reflection {
            Reflection::Lambertian | Reflection::Isotropic => {
                // Eq. 8 with ρ_bd = ρ / π: Σ_q (ρ/π) I_q π ΔF_q = ρ H / π in every direction.
                let radiance: Vec<f64> = (0..bands).map(|b| rho[b] * received[b] / PI).collect();
                (0..pixels.len()).for_each(|k| s.outgoing.get_mut(k).copy_from_slice(&radiance));
            }
            Reflection::Mirror => {
                // Eq. 10: the radiance through p is ρ_s times what arrives through the mirror pixel p'.
                for k in 0..pixels.len() {
                    let (incoming, outgoing) = (s.incoming.get(pixels.mirror(k)), s.outgoing.get_mut(k));
                    for b in 0..bands {
                        outgoing[b] = rho[b] * incoming[b];
                    }
                }
            }
            Reflection::General { hemisphere, material, direct } => {
                if *direct {
                    reflect_direct(material, pixels, &s.incoming, &mut s.outgoing);
                } else {
                    // Eq. 15: irradiance per pixel group; Eq. 16: radiance at the nodes; Eq. 17: interpolated per pixel.
                    s.group_irradiance.iter_mut().for_each(|h| *h = [0.0; 3]);
                    for k in 0..pixels.len() {
                        let (h, i) = (&mut s.group_irradiance[pixels.group(k)], s.incoming.get(k));
                        (0..3).for_each(|b| h[b] += PI * i[b] * pixels.delta(k));
                    }
                    s.nodes.clear();
                    s.nodes.resize(hemisphere.nodes(), [0.0; 3]);
                    for (g, h) in s.group_irradiance.iter().enumerate() {
                        if h.iter().any(|x| *x != 0.0) {
                            hemisphere.reflect(pixels.group_direction(g), *h, &mut s.nodes);
                        }
                    }
                    for k in 0..pixels.len() {
                        let i = hemisphere.interpolate(&s.nodes, pixels.direction(k));
                        s.outgoing.get_mut(k).copy_from_slice(&i);
                    }
                }
            }
        }
        (0..pixels.len()).map(|k| PI * pixels.delta(k) * s.outgoing.get(k).iter().sum::<f64>()).sum()
    }

    /// Shoots `outgoing + emitted` through every pixel of member `m` (Eq. 9).
    fn deliver(&mut self, m: usize, frame: &HemicubeFrame) {
        let system = self.system;
        let scene = system.scene;
        let bands = scene.bands();
        let (patches, elements) = (scene.patches().patches(), scene.elements().patches());
        let pm = system.members[m];
        let area = patches[pm].area;
        let pixels = &system.pixels;
        let s = &mut self.scratch;
        let mut shot = vec![0.0; bands];
        let mut sent: BTreeMap<u32, (f64, Vec<f64>)> = BTreeMap::new();
        let mut flux = vec![0.0; bands];
        for k in 0..pixels.len() {
            let (out, emitted) = (s.outgoing.get(k), s.emitted.get(k));
            let delta = pixels.delta(k);
            for b in 0..bands {
                flux[b] = PI * (out[b] + emitted[b]) * delta;
                shot[b] += flux[b];
            }
            let id = s.ids[k];
            let owner = if id == NONE { None } else { Some(scene.patch_of(id as usize)) };
            match owner {
                Some(p) if p == pm => self.energy.escaped += area * flux.iter().sum::<f64>(),
                None => self.energy.escaped += area * flux.iter().sum::<f64>(),
                Some(p) if system.member_of[p].is_some() => {
                    let entry = sent.entry(p as u32).or_insert_with(|| (0.0, vec![0.0; bands]));
                    entry.0 += delta;
                    entry.1.iter_mut().zip(&flux).for_each(|(x, f)| *x += f / PI);
                }
                Some(_) => {
                    let e = id as usize;
                    if s.irradiance.magnitude(e) == 0.0 {
                        s.receivers.push(e);
                    }
                    s.irradiance.add_scaled(e, &flux, area / elements[e].area);
                }
            }
        }
        for e in std::mem::take(&mut s.receivers) {
            let p = scene.patch_of(e);
            let h = s.irradiance.get(e);
            let rho = scene.reflectance(e);
            let delta: Vec<f64> = h.iter().zip(rho).map(|(h, r)| r * h).collect();
            self.energy.absorbed_lambertian +=
                elements[e].area * h.iter().zip(rho).map(|(h, r)| (1.0 - r) * h).sum::<f64>();
            self.prr.add_radiosity(e, &delta);
            if self.unshot_from_group.magnitude(p) == 0.0 {
                self.touched_from_group.push(p);
            }
            self.unshot_from_group.add_scaled(p, &delta, elements[e].area / patches[p].area);
            s.irradiance.clear_item(e);
        }
        for e in scene.elements_of(pm) {
            self.prr.add_radiosity(e, &shot);
        }
        for (p, (factor, radiance_times_factor)) in sent {
            let power = area * PI * radiance_times_factor.iter().sum::<f64>();
            self.energy.in_flight += power;
            let to = (frame.eye - patches[p as usize].centroid).normalize_or_zero();
            let albedo = system.albedo(p as usize, to);
            self.next_group_power +=
                area * PI * radiance_times_factor.iter().zip(&albedo).map(|(x, a)| x * a).sum::<f64>();
            let target = system.member_of[p as usize].map_or(0, |t| t as usize);
            self.next[target].directional.insert(pm as u32, (factor, radiance_times_factor));
        }
    }
}

/// Eq. 8 pixel by pixel: I_p = Σ_q ρ_bd(q, p) I_q π ΔF_q with the
/// material's own BRDF (O(N_pixel²); the slow twin of the reflectance
/// hemisphere).
fn reflect_direct(
    material: &crate::material::Material,
    pixels: &super::HemicubePixels,
    incoming: &BandField,
    outgoing: &mut BandField,
) {
    let lit: Vec<usize> = (0..pixels.len()).filter(|&q| incoming.magnitude(q) > 0.0).collect();
    for p in 0..pixels.len() {
        let wo = pixels.direction(p);
        let mut sum = [0.0; 3];
        for &q in &lit {
            let f = material.eval(wo, pixels.direction(q)).to_array();
            let i = incoming.get(q);
            for b in 0..3 {
                sum[b] += f[b] * i[b] * PI * pixels.delta(q);
            }
        }
        outgoing.get_mut(p).copy_from_slice(&sum);
    }
}
