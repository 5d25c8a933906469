//! The per-pixel trials of the three passes, as vertex policies of the
//! path loop (Chen et al. 1991, "Solving the Rendering Equation" and the
//! pseudo-code of the high- and low-frequency passes).
//!
//! At each vertex the reflected radiance is split by eq. 11's Russian
//! roulette, `I_r = ρ_l,ave (I_l / ρ_l,ave) + ρ_h,ave (I_h / ρ_h,ave) +
//! (1 - ρ_l,ave - ρ_h,ave) 0`: the diffuse-like part is chosen with
//! probability ρ_l,ave, the specular-like with ρ_h,ave, and none
//! otherwise; at the first vertex, where "null results for rays directly
//! to the eye increase the variance", the two are chosen in the ratio
//! ρ_l,ave : ρ_h,ave with no null choice. The specular-like part is
//! followed by sampling it (mirror, refraction, glossy lobe) until a
//! diffuse-like part is chosen.
//!
//! - Radiosity view (after the radiosity pass): at the first diffuse-like
//!   choice, `B_int / π` of the element there (I_int, Fig. 3a).
//! - High frequency, at the first diffuse-like choice x: I_approx =
//!   `I_prr(x)` after negative light (Fig. 5b; what it removed, Fig. 5a,
//!   as a component), and I_true = the direct light of the sources by
//!   next-event estimation (Fig. 5c, eq. 10) plus the caustic map's
//!   irradiance times `ρ_l / π` (Fig. 5d). Emitters met before x (the
//!   highlight paths, E s* L) are counted as emission, with light sampling
//!   and MIS at glossy vertices.
//! - Low frequency: at x one diffuse-like direction is sampled; at the
//!   next diffuse-like vertex y the trial is `I_prr(y)`, taken whole (the
//!   specular-like part of y is followed by roulette): `B_final / π` for
//!   a non-source, `(B_final - π L_nee) / π` for a source (its part the
//!   direct light did not cover: I_final - I_int for a reflector, its
//!   reflected light for an emitter) (Fig. 5e).

use super::photons::CausticLookup;
use super::world::{interpolate, part_weights, strong_part, weak_part};
use crate::accel::RayCaster;
use crate::material::{Material, Rgb};
use crate::render::integrator::path::power_heuristic;
use crate::render::integrator::path_loop::{Next, Vertex, VertexPolicy, Walk, spawn, visible};
use crate::render::{LightSet, RenderScene, Sampler};
use std::f64::consts::PI;

/// A per-triangle table at a hit, black below `offset`.
pub(crate) fn at(table: &[[Rgb; 3]], offset: u32, triangle: u32, uv: [f32; 2]) -> Rgb {
    triangle.checked_sub(offset).map_or(Rgb::BLACK, |t| interpolate(table, t, uv))
}

/// Eq. 11's choice at a vertex: the part and its probability.
// A stack temporary per vertex (see `Next`): not boxed.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Part {
    Weak(f64),
    Strong(Material, f64),
    Null,
}

pub(crate) fn choose(m: &Material, first: bool, u: f64) -> Part {
    let (rho_l, rho_h) = part_weights(m);
    let (pl, ph) = if first {
        let sum = rho_l + rho_h;
        if sum <= 0.0 {
            return Part::Null;
        }
        (rho_l / sum, rho_h / sum)
    } else {
        let sum = (rho_l + rho_h).max(1.0);
        (rho_l / sum, rho_h / sum)
    };
    if u < pl {
        Part::Weak(pl)
    } else if u < pl + ph {
        strong_part(m).map_or(Part::Null, |s| Part::Strong(s, ph))
    } else {
        Part::Null
    }
}

/// Emitted radiance toward the path at `v`, MIS-weighted against light
/// sampling of the scene's emitters after a glossy bounce.
fn emission(scene: &RenderScene, v: &Vertex, walk: &Walk) -> Rgb {
    if v.wo.z <= 0.0 || v.info.emission.is_black() {
        return Rgb::BLACK;
    }
    let weight = match walk.last_pdf {
        None => 1.0,
        Some(pb) => {
            let d = v.p.distance(walk.last_p);
            power_heuristic(pb, scene.lights().pdf_triangle(v.triangle, v.info.area, d, v.wo.z))
        }
    };
    v.info.emission * weight
}

/// Light sampling of `lights` for `material` at `v` (W/(m² sr)), with MIS
/// against `material`'s sampling when `mis`.
pub(crate) fn sample_light<C: RayCaster + ?Sized>(
    scene: &RenderScene,
    caster: &C,
    lights: &LightSet,
    material: &Material,
    v: &Vertex,
    mis: bool,
    s: &mut Sampler,
) -> Rgb {
    let Some(ls) = lights.sample(v.p, s.next_2d()) else { return Rgb::BLACK };
    let wi = v.frame.to_local(ls.wi);
    let f = material.eval(v.wo, wi);
    if f.is_black() || wi.z <= 0.0 || !visible(scene, caster, &spawn(scene, v, ls.wi), ls.point) {
        return Rgb::BLACK;
    }
    let weight = if ls.delta || !mis { 1.0 } else { power_heuristic(ls.pdf, material.pdf(v.wo, wi)) };
    f * ls.radiance * (wi.z * weight / ls.pdf)
}

/// The specular-like step shared by the passes: highlight light sampling
/// at a glossy lobe (into `highlight`), then scatter by the part.
fn strong_step<C: RayCaster + ?Sized>(
    scene: &RenderScene,
    caster: &C,
    v: &Vertex,
    walk: &Walk,
    (part, p): (Material, f64),
    s: &mut Sampler,
    highlight: Option<&mut Rgb>,
) -> Next {
    if let Some(h) = highlight
        && !part.is_delta()
    {
        *h += walk.beta / p * sample_light(scene, caster, scene.lights(), &part, v, true, s);
    }
    Next::Scatter { material: part, scale: 1.0 / p }
}

/// The radiosity view: `B_int / π` at the first diffuse-like choice.
pub(crate) struct RadiosityView<'a> {
    pub radiance: &'a [[Rgb; 3]],
}

impl VertexPolicy for RadiosityView<'_> {
    type Out = Rgb;

    fn visit<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        out: &mut Rgb,
    ) -> Next {
        if !v.faces_path() {
            return Next::Stop;
        }
        match choose(&v.material, walk.depth == 1, s.next_1d()) {
            Part::Weak(p) => {
                *out += walk.beta / p * interpolate(self.radiance, v.triangle, v.uv);
                Next::Stop
            }
            Part::Strong(m, p) => {
                if v.wo.z > 0.0 {
                    *out += walk.beta * v.info.emission;
                }
                strong_step(scene, caster, v, walk, (m, p), s, None)
            }
            Part::Null => {
                if v.wo.z > 0.0 {
                    *out += walk.beta * v.info.emission;
                }
                Next::Stop
            }
        }
    }
}

/// One high-frequency trial, by component.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct HighFrequency {
    pub emission: Rgb,
    pub direct: Rgb,
    pub caustic: Rgb,
    pub direct_prr: Rgb,
    pub indirect_prr: Rgb,
}

pub(crate) struct HighFrequencyPass<'a> {
    /// Triangles below `offset` have no radiosity element (GSII's complex
    /// surfaces); the tables are indexed by `triangle - offset`.
    pub offset: u32,
    pub sources: &'a LightSet,
    pub direct_prr: &'a [[Rgb; 3]],
    pub indirect_prr: &'a [[Rgb; 3]],
    pub caustics: &'a CausticLookup<'a>,
}

impl VertexPolicy for HighFrequencyPass<'_> {
    type Out = HighFrequency;

    fn visit<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        out: &mut HighFrequency,
    ) -> Next {
        out.emission += walk.beta * emission(scene, v, walk);
        if !v.faces_path() {
            return Next::Stop;
        }
        match choose(&v.material, walk.depth == 1, s.next_1d()) {
            Part::Weak(p) => {
                let w = walk.beta / p;
                out.direct_prr += w * at(self.direct_prr, self.offset, v.triangle, v.uv);
                out.indirect_prr += w * at(self.indirect_prr, self.offset, v.triangle, v.uv);
                if let Some(weak) = weak_part(&v.material) {
                    out.direct += w * sample_light(scene, caster, self.sources, &weak, v, false, s);
                    let rho = weak.split().weak;
                    out.caustic += w * rho * self.caustics.irradiance(v.triangle, self.offset, v.p) / PI;
                }
                Next::Stop
            }
            Part::Strong(m, p) => strong_step(scene, caster, v, walk, (m, p), s, Some(&mut out.emission)),
            Part::Null => Next::Stop,
        }
    }
}

/// A low-frequency trial and whether its diffuse-like bounce was made.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct LowFrequency {
    pub indirect: Rgb,
    pub bounced: bool,
}

pub(crate) struct LowFrequencyPass<'a> {
    /// `I_prr` for the second diffuse-like vertex (corner radiance).
    pub lookup: &'a [[Rgb; 3]],
    /// As [`HighFrequencyPass::offset`].
    pub offset: u32,
}

impl LowFrequencyPass<'_> {
    /// A vertex after the diffuse-like bounce: its whole diffuse-like
    /// radiance is the lookup `I_prr`, taken at every trial, and only the
    /// specular-like part is followed, with probability ρ_h,ave (eq. 11's
    /// roulette restricted to the part that needs more rays). Choosing the
    /// lookup with probability ρ_l,ave as well, as eq. 11 would, leaves the
    /// mean unchanged but multiplies its variance by (1 - ρ_l) / ρ_l for
    /// nothing: the lookup costs no ray.
    pub(crate) fn look_up<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        out: &mut LowFrequency,
    ) -> Next {
        out.indirect += walk.beta * at(self.lookup, self.offset, v.triangle, v.uv);
        let p = part_weights(&v.material).1.min(1.0);
        match strong_part(&v.material) {
            Some(m) if s.next_1d() < p => strong_step(scene, caster, v, walk, (m, p), s, None),
            _ => Next::Stop,
        }
    }
}

impl VertexPolicy for LowFrequencyPass<'_> {
    type Out = LowFrequency;

    fn visit<C: RayCaster + ?Sized>(
        &self,
        scene: &RenderScene,
        caster: &C,
        v: &Vertex,
        walk: &Walk,
        s: &mut Sampler,
        out: &mut LowFrequency,
    ) -> Next {
        if !v.faces_path() {
            return Next::Stop;
        }
        if out.bounced {
            return self.look_up(scene, caster, v, walk, s, out);
        }
        match choose(&v.material, walk.depth == 1, s.next_1d()) {
            Part::Weak(p) => {
                out.bounced = true;
                weak_part(&v.material)
                    .map_or(Next::Stop, |weak| Next::Scatter { material: weak, scale: 1.0 / p })
            }
            Part::Strong(m, p) => strong_step(scene, caster, v, walk, (m, p), s, None),
            Part::Null => Next::Stop,
        }
    }
}
