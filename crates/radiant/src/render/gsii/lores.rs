//! GSII's low-frequency (LORES) pass as a vertex policy (Rushmeier,
//! Patterson & Veerasamy 1993, section 4.3): "the rays from the first
//! visible object out to the environment consider normal + complex
//! surfaces only within a radius r_close. If a surface is intersected
//! within this radius, the illumination calculation continues as in a
//! Monte Carlo path tracing solution. Beyond this radius, only normal +
//! simple surfaces are intersected, and the radiance of any surface
//! beyond r_close is taken to be the radiance from the radiosity
//! solution."
//!
//! Up to the first diffuse-like bounce the path is the multi-pass
//! method's low-frequency path (in the detailed scene). After it, a hit
//! beyond `r_close` (in the simplified world) is the multi-pass lookup
//! `I_prr` (its specular-like part followed there); a hit within `r_close`
//! is a path-tracing vertex: next-event estimation of the same sources as
//! the high-frequency pass and a new indirect ray by eq. 11's roulette.
//! The sources' light was counted at the vertex before by next-event
//! estimation: emission is never counted, and a reflector source hit
//! right after such a vertex gives its radiance less the `B_int / π` the
//! estimation took (unbiased for the sum). With `r_close = 0` the pass is
//! the multi-pass method's, bit for bit.

use super::detail::{Mode, Segments};
use crate::accel::RayCaster;
use crate::material::Rgb;
use crate::render::LightSet;
use crate::render::RenderScene;
use crate::render::Sampler;
use crate::render::integrator::path_loop::{Next, Vertex, VertexPolicy, Walk};
use crate::render::pmm::estimators::{LowFrequency, LowFrequencyPass, Part, choose, sample_light};
use crate::render::pmm::world::{World, weak_part};

/// The LORES policy (module docs).
pub(crate) struct GsiiLowFrequency<'a> {
    pub low: LowFrequencyPass<'a>,
    pub segments: &'a Segments<'a>,
    /// The high-frequency pass's sources.
    pub sources: &'a LightSet,
    /// Per world element, the radiance next-event estimation takes of a
    /// reflector source.
    pub reflector_nee: &'a [Rgb],
    pub world: &'a World,
}

impl VertexPolicy for GsiiLowFrequency<'_> {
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
        if !out.bounced {
            let next = self.low.visit(scene, caster, v, walk, s, out);
            if out.bounced {
                self.segments.set(Mode::Indirect);
                self.segments.set_after_nee(true);
            }
            return next;
        }
        if !v.faces_path() {
            return Next::Stop;
        }
        if self.segments.last_far() {
            self.segments.set(Mode::Far);
            return self.low.look_up(scene, caster, v, walk, s, out);
        }
        if self.segments.after_nee()
            && let Some(t) = v.triangle.checked_sub(self.segments.offset())
        {
            out.indirect = out.indirect - walk.beta * self.reflector_nee[self.world.element(t)];
        }
        self.segments.set(Mode::Indirect);
        match choose(&v.material, false, s.next_1d()) {
            Part::Weak(p) => {
                let Some(weak) = weak_part(&v.material) else { return Next::Stop };
                out.indirect += walk.beta / p * sample_light(scene, caster, self.sources, &weak, v, false, s);
                self.segments.set_after_nee(true);
                Next::Scatter { material: weak, scale: 1.0 / p }
            }
            Part::Strong(m, p) => {
                self.segments.set_after_nee(false);
                Next::Scatter { material: m, scale: 1.0 / p }
            }
            Part::Null => Next::Stop,
        }
    }
}
