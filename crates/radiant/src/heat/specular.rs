//! Specular-diffuse exchange factors, traced through mirror-like
//! reflections.
//!
//! A surface reflects a share s of its reflectivity 1 - ε like a mirror:
//! ρˢ = s (1 - ε), and the rest diffusely, ρᵈ = (1 - s)(1 - ε). The
//! net-radiation method then exchanges diffusely leaving energy through
//! the specular exchange factors E_ij (Modest, Radiative Heat Transfer,
//! 3rd ed., §6.3; Siegel & Howell, Thermal Radiation Heat Transfer,
//! "specular view factors"): the fraction of the energy leaving i
//! diffusely that arrives at j directly or after any number of specular
//! reflections, each reflection at k weighting it by ρˢ_k. Energy
//! arriving at j is absorbed (ε_j), reflected diffusely (ρᵈ_j) or
//! reflected on (ρˢ_j), so in a closed enclosure
//!
//! Σ_j (1 - ρˢ_j) E_ij = 1    (closure),    A_i E_ij = A_j E_ji    (reciprocity).
//!
//! E_ij = F_ij + S_ij: the direct part is the form-factor engine's F, the
//! reflected part S is traced here. From patch i, rays leave uniformly
//! over the patch in cosine-weighted directions (the distribution of
//! diffuse energy); each front-side hit on a surface with ρˢ > 0 reflects
//! the ray, about the normal of the smooth surface the facets stand for
//! ([`super::smooth_normals`]), with its weight multiplied by ρˢ, and
//! every later hit adds the weight it arrives with to S_ij. A path ends
//! when it escapes, hits a back side, or its weight after a reflection
//! falls under [`SpecularOptions::weight_cutoff`] (or it made
//! [`SpecularOptions::max_bounces`] reflections). The energy it still
//! carried, w, is deposited where it stands: S_ij gains w / (1 - ρˢ_j),
//! so that the whole w ends (absorbed or diffusely reflected) at j and the
//! closure above holds in the counts; the deposited fraction is reported
//! ([`SpecularReport::truncated`]).
//!
//! Rays per patch are proportional to its area ([`SpecularOptions`]), so
//! every ray of a surface carries the same weight in its surface's row;
//! each ray's random numbers come from the ray-cast engine's stream of
//! (seed, patch, sample), and rows are summed in patch order: the factors
//! do not depend on the thread count.

use super::smooth_normals::SmoothNormals;
use crate::accel::Ray;
use crate::formfactor::RayCastEngine;
use crate::geom::{Mesh, Vec3};
use rayon::prelude::*;

/// How the specular paths are traced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularOptions {
    /// Rays from each surface, spread over its patches by area.
    pub rays_per_surface: u32,
    /// Fewest rays from one patch.
    pub min_rays_per_patch: u32,
    /// Seed of the ray streams.
    pub seed: u64,
    /// A path ends when its weight (energy share) falls under this.
    pub weight_cutoff: f64,
    /// A path ends after this many specular reflections.
    pub max_bounces: u32,
}

impl Default for SpecularOptions {
    fn default() -> Self {
        SpecularOptions {
            rays_per_surface: 400_000,
            min_rays_per_patch: 64,
            seed: 1,
            weight_cutoff: 1e-6,
            max_bounces: 1000,
        }
    }
}

impl SpecularOptions {
    /// Checks the options: positive counts, cutoff in (0, 1).
    pub fn check(&self) -> Result<(), String> {
        if self.rays_per_surface == 0 || self.min_rays_per_patch == 0 || self.max_bounces == 0 {
            return Err("specular rays and bounces must be at least 1".into());
        }
        if !(self.weight_cutoff > 0.0 && self.weight_cutoff < 1.0) {
            return Err(format!("specular weight cutoff {} is not in (0, 1)", self.weight_cutoff));
        }
        Ok(())
    }

    /// Rays from a patch of area `area` on a surface of area `surface_area`.
    fn rays(&self, area: f64, surface_area: f64) -> u32 {
        let share = (self.rays_per_surface as f64 * area / surface_area).ceil();
        (share.min(u32::MAX as f64) as u32).max(self.min_rays_per_patch)
    }
}

/// What the tracing did and how good the factors it gave were.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecularReport {
    /// Rays that left the patches.
    pub rays: u64,
    /// Specular reflections traced.
    pub reflections: u64,
    /// Area-weighted share of the diffusely leaving energy still on a
    /// specular path when the path was ended (deposited where it stood).
    pub truncated: f64,
    /// Paths ended by [`SpecularOptions::max_bounces`].
    pub bounce_limited: u64,
    /// max_i |1 - Σ_j (1 - ρˢ_j) E_ij| of the node factors before the
    /// correction.
    pub closure_before: f64,
    /// max |A_i E_ij - A_j E_ji| / max A_i E_ij before the correction.
    pub reciprocity_before: f64,
    /// Seconds spent tracing.
    pub seconds: f64,
}

/// The traced part of the exchange: Σ_{i∈I} A_i S_ij summed over the
/// patches j of node J, row-major over the nodes.
pub(crate) struct TracedExchange {
    pub exchange_area: Vec<f64>,
    pub report: SpecularReport,
}

/// One patch's traced row: (node, A_i S_ij) pairs and its statistics.
struct PatchRow {
    entries: Vec<(u32, f64)>,
    reflections: u64,
    truncated: f64,
    bounce_limited: u64,
}

/// Traces the specular paths from every patch of `mesh`. `reflectance`
/// is ρˢ per mesh surface, `node_of` the node of each patch.
pub(crate) fn trace(
    mesh: &Mesh,
    reflectance: &[f64],
    node_of: &[u32],
    node_count: usize,
    options: &SpecularOptions,
) -> Result<TracedExchange, String> {
    let start = std::time::Instant::now();
    let caster = RayCastEngine::try_new(mesh, 1, options.seed).map_err(|e| e.to_string())?;
    let smooth = SmoothNormals::new(mesh);
    let tracer = Tracer { mesh, caster: &caster, smooth: &smooth, reflectance, node_of, options };
    let rows: Vec<PatchRow> = (0..mesh.patches().len())
        .into_par_iter()
        .map_init(|| (vec![0.0; node_count], Vec::new()), |(row, touched), i| tracer.row(i, row, touched))
        .collect();
    let mut exchange_area = vec![0.0; node_count * node_count];
    let mut report = SpecularReport {
        rays: 0,
        reflections: 0,
        truncated: 0.0,
        bounce_limited: 0,
        closure_before: 0.0,
        reciprocity_before: 0.0,
        seconds: 0.0,
    };
    let total_area: f64 = mesh.patches().iter().map(|p| p.area).sum();
    for (i, row) in rows.iter().enumerate() {
        let from = node_of[i] as usize * node_count;
        row.entries.iter().for_each(|&(j, g)| exchange_area[from + j as usize] += g);
        report.rays += tracer.rays(i) as u64;
        report.reflections += row.reflections;
        report.truncated += row.truncated / total_area;
        report.bounce_limited += row.bounce_limited;
    }
    report.seconds = start.elapsed().as_secs_f64();
    Ok(TracedExchange { exchange_area, report })
}

struct Tracer<'a> {
    mesh: &'a Mesh,
    caster: &'a RayCastEngine<'a>,
    smooth: &'a SmoothNormals,
    reflectance: &'a [f64],
    node_of: &'a [u32],
    options: &'a SpecularOptions,
}

impl Tracer<'_> {
    fn rays(&self, i: usize) -> u32 {
        let patch = &self.mesh.patches()[i];
        self.options.rays(patch.area, self.mesh.surfaces()[patch.surface as usize].area)
    }

    fn specular(&self, patch: usize) -> f64 {
        self.reflectance[self.mesh.patches()[patch].surface as usize]
    }

    /// The traced row of patch i, accumulated in `row` (zeroed again
    /// after) with the nodes it touched in `touched`.
    fn row(&self, i: usize, row: &mut [f64], touched: &mut Vec<u32>) -> PatchRow {
        let rays = self.rays(i);
        let weight = self.mesh.patches()[i].area / rays as f64;
        let mut out = PatchRow { entries: Vec::new(), reflections: 0, truncated: 0.0, bounce_limited: 0 };
        let mut add = |j: usize, w: f64| {
            let node = self.node_of[j];
            if row[node as usize] == 0.0 {
                touched.push(node);
            }
            row[node as usize] += weight * w;
        };
        for k in 0..rays {
            let ray = self.caster.sample_ray_of(i, k, rays);
            self.path(ray, &mut add, &mut out);
        }
        out.truncated *= weight;
        out.entries = touched.drain(..).map(|j| (j, std::mem::take(&mut row[j as usize]))).collect();
        out.entries.sort_unstable_by_key(|e| e.0);
        out
    }

    /// Follows one diffusely leaving ray through its specular
    /// reflections, adding every reflected arrival (weight) with `add`.
    fn path(&self, mut ray: Ray, add: &mut impl FnMut(usize, f64), out: &mut PatchRow) {
        let patches = self.mesh.patches();
        let mut w = 1.0;
        for bounce in 0..=self.options.max_bounces {
            let Some((j, hit)) = self.caster.first_hit(&ray) else { return };
            let normal = patches[j].normal;
            if ray.direction.dot(normal.as_vec3()) >= 0.0 {
                return;
            }
            if bounce > 0 {
                add(j, w);
            }
            let rho = self.specular(j);
            if rho == 0.0 {
                return;
            }
            let next = w * rho;
            if next < self.options.weight_cutoff || bounce == self.options.max_bounces {
                add(j, next / (1.0 - rho));
                out.truncated += next;
                out.bounce_limited += u64::from(bounce == self.options.max_bounces);
                return;
            }
            w = next;
            out.reflections += 1;
            let point = ray.at(hit.t).as_dvec3();
            let d = ray.direction.as_dvec3();
            let reflected = self.reflected(d, normal, self.smooth.at(j, hit.triangle, hit.u, hit.v));
            ray = Ray::new(self.caster.lifted(point, normal), reflected.as_vec3());
        }
    }
}

impl Tracer<'_> {
    /// The mirror direction of `d` about the smooth normal, or about the
    /// facet normal where the smooth one would send the ray into the facet
    /// (or sees it arrive from behind).
    fn reflected(&self, d: Vec3, facet: Vec3, smooth: Vec3) -> Vec3 {
        let r = mirror(d, smooth);
        if d.dot(smooth) < 0.0 && r.dot(facet) > 0.0 { r } else { mirror(d, facet) }
    }
}

/// The mirror direction of `d` about the unit normal `n`: d - 2 (d·n) n.
fn mirror(d: Vec3, n: Vec3) -> Vec3 {
    d - 2.0 * d.dot(n) * n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_keeps_the_tangent_and_flips_the_normal_part() {
        let d = Vec3::new(0.3, -0.4, -0.5);
        let r = mirror(d, Vec3::Z);
        assert_eq!(r, Vec3::new(0.3, -0.4, 0.5));
        assert!((r.length() - d.length()).abs() < 1e-15);
    }

    #[test]
    fn rays_follow_area_with_a_floor() {
        let o = SpecularOptions { rays_per_surface: 1000, min_rays_per_patch: 16, ..Default::default() };
        assert_eq!(o.rays(0.25, 1.0), 250);
        assert_eq!(o.rays(0.001, 1.0), 16);
        assert!(o.check().is_ok());
        assert!(SpecularOptions { weight_cutoff: 0.0, ..o }.check().is_err());
        assert!(SpecularOptions { max_bounces: 0, ..o }.check().is_err());
    }
}
