//! The hidden part's integrand over the emitter of one occluded pair.
//!
//! At a point x of emitter e the integrand is F_{dx→hidden_x(r)}, the
//! factor of the part of receiver r the pair's blockers hide from x
//! ([`hidden_factor`]). Each blocker's silhouette is cached for the
//! emitter ([`Polytope::silhouette_cache`]): from an emitter on one side of
//! every face plane of a blocker (the usual case) the silhouette edges are
//! the same for every x and only their planes through x are computed.
//!
//! Before any cubature, [`wholly_hidden`] checks whether one blocker hides
//! all of r from every vertex of e; then it hides r from every point of e,
//! since the umbra of a convex body is convex (the set of points x for
//! which the segment from x to a fixed y meets a convex body is convex, and
//! the umbra is the intersection of those sets over y ∈ r).

use crate::formfactor::occluder::{Cone, Polytope, SilhouetteCache};
use crate::formfactor::visible::{HiddenScratch, hidden_factor};
use crate::geom::Vec3;

/// Scratch kept between pairs.
#[derive(Default)]
pub struct HiddenState {
    cones: Vec<Cone>,
    silhouettes: Vec<SilhouetteCache>,
    scratch: HiddenScratch,
}

/// The integrand of one pair, prepared for the points of one emitter.
pub struct HiddenField<'a> {
    /// The pair's blockers, clipped to the front of r's plane.
    bodies: &'a [&'a Polytope],
    /// e's unit normal, r's vertices and r's unit front normal.
    normal: Vec3,
    receiver: &'a [Vec3],
    front: Vec3,
    state: &'a mut HiddenState,
}

impl<'a> HiddenField<'a> {
    /// The field of `bodies` for points of the convex `emitter` region
    /// (unit normal `normal`) and the receiver (`receiver`, `front`).
    pub fn new(
        bodies: &'a [&'a Polytope],
        emitter: &[Vec3],
        (normal, receiver, front): (Vec3, &'a [Vec3], Vec3),
        state: &'a mut HiddenState,
    ) -> HiddenField<'a> {
        let n = bodies.len();
        state.silhouettes.resize_with(n.max(state.silhouettes.len()), SilhouetteCache::default);
        state.cones.resize_with(n.max(state.cones.len()), Cone::default);
        for (body, cache) in bodies.iter().zip(state.silhouettes.iter_mut()) {
            body.silhouette_cache(emitter, cache);
        }
        HiddenField { bodies, normal, receiver, front, state }
    }

    /// F_{dx→hidden_x(r)} at a point `x` of the emitter.
    pub fn value(&mut self, x: Vec3) -> f64 {
        let HiddenState { cones, silhouettes, scratch } = &mut *self.state;
        for ((body, cache), cone) in self.bodies.iter().zip(silhouettes.iter_mut()).zip(cones.iter_mut()) {
            body.hidden_cone_cached(x, cache, cone);
        }
        hidden_factor(x, self.normal, self.receiver, self.front, &cones[..self.bodies.len()], scratch)
    }
}

/// True when one of `bodies` hides all of `receiver` (the part of r in
/// front of e's plane) from every vertex of `emitter`: the pair is wholly
/// hidden.
pub fn wholly_hidden(
    bodies: &[&Polytope],
    emitter: &[Vec3],
    receiver: &[Vec3],
    state: &mut HiddenState,
) -> bool {
    state.silhouettes.resize_with(state.silhouettes.len().max(1), SilhouetteCache::default);
    state.cones.resize_with(state.cones.len().max(1), Cone::default);
    let (cache, cone) = (&mut state.silhouettes[0], &mut state.cones[0]);
    bodies.iter().any(|body| {
        body.silhouette_cache(emitter, cache);
        emitter.iter().all(|&x| {
            body.hidden_cone_cached(x, cache, cone);
            !cone.empty && receiver.iter().all(|&y| cone.normals.iter().all(|m| m.dot(y - cone.apex) > 0.0))
        })
    })
}
