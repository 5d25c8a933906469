//! The exact engine: analytic factors with exact occlusion, each pair to
//! a tolerance.
//!
//! For each pair (i, j) that can exchange energy,
//!
//! A_i F_ij = A_e (F^a_er − (1 / A_e) ∫_{A_e} F_{dx→hidden_x(r)} dA_x),
//!
//! with e the smaller patch of the pair and r the other (A_i F_ij = A_j F_ji,
//! so either may be integrated over), F^a_er the unoccluded factor (Siegel &
//! Howell eq. 4.21 by cubature of Lambert's contour integral) and
//! hidden_x(r) the part of r the occluders hide from x ([`super::visible`]).
//! Only occluders in the pair's shaft ([`super::shaft`]) enter, found
//! through a box tree ([`tree`]); pairs with none are exactly unoccluded.
//! Both orders of a pair compute the same numbers, so the engine is
//! reciprocal to rounding and a matrix needs only the pairs j > i.
//!
//! Cubature of F^a_er: over the part of e in front of r's plane (which
//! removes the integrand's kink there), an n × n Gauss product rule with n
//! chosen from ρ = d_e / δ, d_e the diameter of e and δ = |c_e − c_r| −
//! r_e − r_r a lower bound on the distance between the patches: the
//! integrand is analytic in a ball of radius about δ around each point of
//! e, so the rule's error falls like ρ^{2n}. The table below was measured
//! on the 39,000 pairs of the hemi-cube paper's geometry 2 against the adaptive
//! [`polygon_to_polygon`] at 1e-10: every pair within 3e-7. Pairs that
//! touch or nearly do (δ ≤ 0, or ρ beyond the table) use the adaptive
//! cubature at [`ExactOptions::tolerance`].
//!
//! The hidden part: its integrand has kinks where x crosses a penumbra
//! boundary on e. By default ([`HiddenRule::Adaptive`]) it is integrated
//! by adaptive cubature ([`cubature`]) until the estimated error is at
//! most τ F^a_er, so that every row's L1 error is about τ times the
//! unoccluded factors of its occluded pairs; a pair the occluder hides
//! from every vertex of e is wholly hidden (the umbra of a convex
//! occluder is convex) and costs nothing. [`HiddenRule::Fixed`] keeps the
//! composite K × K rule of order m, the slow twin of the tests.

mod cubature;
mod hidden;
mod tree;

use super::analytic::polygon_to_polygon;
use super::occluder::{ClipScratch, Occluders, Plane, Polytope};
use super::rules::GaussRule;
use super::shaft::{hull_planes, separated};
use super::{FormFactorEngine, FormFactorRow};
use crate::geom::{Aabb, Mesh, Vec3};
pub use cubature::{Cubature, Estimate};
use hidden::{HiddenField, HiddenState, wholly_hidden};
use tree::OccluderTree;

/// Gauss order by ρ = d_e / δ: the first entry with ρ < bound.
const RULE_TABLE: [(f64, usize); 5] = [(0.125, 2), (0.5, 3), (2.0, 4), (8.0, 5), (64.0, 6)];

/// Quadrature error bound of [`RULE_TABLE`]'s fixed rules (measured, see
/// the module docs): the error estimate of an unoccluded pair.
const RULE_TABLE_ERROR: f64 = 3e-7;

/// Relative distance (to the pair's size) under which a vertex counts as
/// lying in the other polygon's plane: pairs within it are coplanar or
/// back-facing and exchange nothing. Wider than rounding, so that faces of
/// a tessellated body written with 10 digits still count as coplanar.
const PLANE_TOLERANCE: f64 = 1e-9;

/// The default relative tolerance τ of the hidden part: with it the seed's
/// geometries 1 and 2 are within View3D's default accuracy of View3D's
/// tight matrices (docs/BENCHMARKS.md, section 2).
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// Gauss points per direction in a cell of the adaptive hidden-part rule.
pub const DEFAULT_ORDER: u32 = 3;

/// Most integrand evaluations for one pair's hidden part.
const MAX_HIDDEN_POINTS: usize = 20_000;

/// Smallest error target of a pair's hidden part (relative to its
/// unoccluded factor, absolute below): pairs whose unoccluded factor is
/// tiny are not refined beyond rounding.
const ERROR_FLOOR: f64 = 1e-12;

/// How the hidden part of occluded pairs is integrated over the emitter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HiddenRule {
    /// Adaptive cells of the `order` × `order` Gauss rule until the
    /// estimated error is at most `tolerance` × the pair's unoccluded factor.
    Adaptive { tolerance: f64, order: u32 },
    /// The composite rule of `cells` × `cells` cells of order `order`.
    Fixed { cells: u32, order: u32 },
}

/// How to build an [`ExactEngine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactOptions {
    /// Absolute tolerance of the adaptive cubature for touching pairs.
    pub tolerance: f64,
    pub hidden: HiddenRule,
}

impl ExactOptions {
    /// The default options with hidden-part tolerance τ = `tolerance`.
    pub fn with_tolerance(tolerance: f64) -> ExactOptions {
        ExactOptions {
            hidden: HiddenRule::Adaptive { tolerance, order: DEFAULT_ORDER },
            ..ExactOptions::default()
        }
    }
}

impl ExactOptions {
    fn with_tolerance_default() -> ExactOptions {
        ExactOptions {
            tolerance: 1e-7,
            hidden: HiddenRule::Adaptive { tolerance: DEFAULT_TOLERANCE, order: DEFAULT_ORDER },
        }
    }
}

impl Default for ExactOptions {
    fn default() -> ExactOptions {
        ExactOptions::with_tolerance_default()
    }
}

/// Analytic factors with exact occlusion by the mesh's own bodies.
pub struct ExactEngine<'m> {
    mesh: &'m Mesh,
    occluders: Occluders,
    tree: OccluderTree,
    planes: Vec<Plane>,
    rules: Vec<GaussRule>,
    hidden_rule: GaussRule,
    options: ExactOptions,
    /// [`PLANE_TOLERANCE`] times the mesh's extent: an occluder must reach
    /// farther than this in front of both patches' planes to block.
    plane_tolerance: f64,
}

/// An occluder of one pair: a body of the mesh as it is, or its part in
/// front of the receiver's plane (an index into the workspace's pool).
#[derive(Clone, Copy, Debug)]
enum Blocker {
    Whole(u32),
    Clipped(u32),
}

/// A pair's factor F_ij with its estimated absolute error.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairFactor {
    pub value: f64,
    pub error: f64,
}

/// Scratch for one thread.
pub struct ExactWorkspace {
    points: Vec<(Vec3, f64)>,
    clipped_e: Vec<Vec3>,
    clipped_r: Vec<Vec3>,
    hull: Vec<Vec3>,
    planes: Vec<Plane>,
    candidates: Vec<u32>,
    blockers: Vec<Blocker>,
    pool: Vec<Polytope>,
    clip: ClipScratch,
    state: HiddenState,
    cubature: Cubature,
}

impl<'m> ExactEngine<'m> {
    /// Builds the engine over `mesh`: finds its occluders.
    pub fn new(mesh: &'m Mesh, options: ExactOptions) -> ExactEngine<'m> {
        let planes = mesh
            .patches()
            .iter()
            .map(|p| Plane { normal: p.normal, offset: p.normal.dot(p.centroid) })
            .collect();
        let occluders = Occluders::new(mesh);
        let hidden_order = match options.hidden {
            HiddenRule::Adaptive { order, .. } | HiddenRule::Fixed { order, .. } => order.max(1),
        };
        ExactEngine {
            mesh,
            tree: OccluderTree::new(&occluders.bodies),
            occluders,
            planes,
            rules: (0..=RULE_TABLE.len()).map(|k| GaussRule::new(k + 1)).collect(),
            hidden_rule: GaussRule::new(hidden_order as usize),
            options,
            plane_tolerance: PLANE_TOLERANCE * mesh.bounds().extent().max_element(),
        }
    }

    /// The occluders found in the mesh.
    pub fn occluders(&self) -> &Occluders {
        &self.occluders
    }

    /// F_ij, 0 for pairs that exchange nothing.
    pub fn pair(&self, i: usize, j: usize, ws: &mut ExactWorkspace) -> f64 {
        self.pair_estimate(i, j, ws).value
    }

    /// F_ij with its estimated error. Both orders of a pair integrate over
    /// the same patch e with the same rules, so A_i F_ij = A_j F_ji to
    /// rounding.
    pub fn pair_estimate(&self, i: usize, j: usize, ws: &mut ExactWorkspace) -> PairFactor {
        let patches = self.mesh.patches();
        if i == j
            || (self.occluders.convex_of[i].is_some()
                && self.occluders.convex_of[i] == self.occluders.convex_of[j])
        {
            return PairFactor::default();
        }
        let (ai, aj) = (patches[i].area, patches[j].area);
        let (e, r) = if (aj, j) < (ai, i) { (j, i) } else { (i, j) };
        let scale = self.mesh_pair_scale(i, j);
        clip_front(patches[e].polygon.vertices(), &self.planes[r], &mut ws.clipped_e);
        clip_front(patches[r].polygon.vertices(), &self.planes[e], &mut ws.clipped_r);
        if !strictly_front(&ws.clipped_e, &self.planes[r], scale)
            || !strictly_front(&ws.clipped_r, &self.planes[e], scale)
        {
            return PairFactor::default();
        }
        let (unoccluded, quadrature_error) = self.unoccluded(e, r, ws);
        let to_i = patches[e].area / ai;
        if unoccluded <= 0.0 {
            return PairFactor::default();
        }
        self.shaft_blockers(e, r, ws);
        if ws.blockers.is_empty() {
            return PairFactor { value: unoccluded * to_i, error: quadrature_error * to_i };
        }
        let Some(hidden) = self.hidden(e, r, unoccluded, ws) else {
            return PairFactor::default();
        };
        PairFactor {
            value: (unoccluded - hidden.value).max(0.0) * to_i,
            error: (quadrature_error + hidden.error) * to_i,
        }
    }

    fn mesh_pair_scale(&self, i: usize, j: usize) -> f64 {
        let p = self.mesh.patches();
        p[i].polygon.bounds().union(p[j].polygon.bounds()).extent().max_element()
    }

    /// F^a_er by the fixed rule of [`RULE_TABLE`] or the adaptive cubature,
    /// with its error bound.
    fn unoccluded(&self, e: usize, r: usize, ws: &mut ExactWorkspace) -> (f64, f64) {
        let p = self.mesh.patches();
        let (re, rr) =
            (radius(p[e].polygon.vertices(), p[e].centroid), radius(p[r].polygon.vertices(), p[r].centroid));
        let gap = p[e].centroid.distance(p[r].centroid) - re - rr;
        let order = RULE_TABLE.iter().find(|(bound, _)| gap > 0.0 && 2.0 * re < bound * gap).map(|e| e.1);
        let Some(order) = order else {
            let f =
                polygon_to_polygon(p[e].polygon.vertices(), p[r].polygon.vertices(), self.options.tolerance);
            return (f.value, f.error);
        };
        ws.points.clear();
        self.rules[order - 1].polygon_points(&ws.clipped_e, 1, &mut ws.points);
        let (normal, b, front) = (p[e].normal, p[r].polygon.vertices(), p[r].normal);
        let sum: f64 =
            ws.points.iter().map(|&(x, w)| w * super::analytic::point_to_planar(x, normal, b, front)).sum();
        (sum / p[e].area, RULE_TABLE_ERROR)
    }

    /// The occluders in the shaft of (e, r), clipped to the front of r's
    /// plane, into `ws.blockers` (in occluder order, so both orders of a
    /// pair see the same list). An occluder blocks only if it is not one of
    /// the pair's own and reaches in front of both patches' planes (a
    /// segment from a point of one patch into its front meets that plane
    /// only at its start).
    fn shaft_blockers(&self, e: usize, r: usize, ws: &mut ExactWorkspace) {
        ws.blockers.clear();
        ws.candidates.clear();
        let shaft_box = Aabb::from_points(ws.clipped_e.iter().chain(&ws.clipped_r));
        self.tree.overlapping(&shaft_box, &mut ws.candidates);
        let (plane_e, plane_r) = (&self.planes[e], &self.planes[r]);
        let bodies = &self.occluders.bodies;
        ws.candidates.retain(|&k| {
            !self.occluders.owns(k as usize, e)
                && !self.occluders.owns(k as usize, r)
                && bodies[k as usize].max_height(plane_e) > self.plane_tolerance
                && bodies[k as usize].max_height(plane_r) > self.plane_tolerance
        });
        if ws.candidates.is_empty() {
            return;
        }
        ws.hull.clear();
        ws.hull.extend_from_slice(&ws.clipped_e);
        ws.hull.extend_from_slice(&ws.clipped_r);
        hull_planes(&ws.hull, &mut ws.planes);
        let planes = &ws.planes;
        ws.candidates.retain(|&k| !separated(&bodies[k as usize], planes));
        ws.candidates.sort_unstable();
        let mut pooled = 0;
        for &k in &ws.candidates {
            let body = &bodies[k as usize];
            if body.min_height(plane_r) >= 0.0 {
                ws.blockers.push(Blocker::Whole(k));
                continue;
            }
            if ws.pool.len() == pooled {
                ws.pool.push(Polytope::default());
            }
            if body.clip_front_into(plane_r, &mut ws.pool[pooled], &mut ws.clip) {
                ws.blockers.push(Blocker::Clipped(pooled as u32));
                pooled += 1;
            }
        }
    }

    fn body<'a>(&'a self, blocker: Blocker, pool: &'a [Polytope]) -> &'a Polytope {
        match blocker {
            Blocker::Whole(k) => &self.occluders.bodies[k as usize],
            Blocker::Clipped(k) => &pool[k as usize],
        }
    }

    /// (1 / A_e) ∫ F_{dx→hidden_x(r)} dA_x over the part of e in front of
    /// r, with `ws.blockers` clipped to r's plane; `None` when one blocker
    /// hides r from all of e.
    fn hidden(&self, e: usize, r: usize, unoccluded: f64, ws: &mut ExactWorkspace) -> Option<Estimate> {
        let p = self.mesh.patches();
        let area = p[e].area;
        let ExactWorkspace { blockers, pool, clipped_e, clipped_r, state, cubature, points, .. } = ws;
        let bodies: Vec<&Polytope> = blockers.iter().map(|&b| self.body(b, pool)).collect();
        if wholly_hidden(&bodies, clipped_e, clipped_r, state) {
            return None;
        }
        let geometry = (p[e].normal, p[r].polygon.vertices(), p[r].normal);
        let mut field = HiddenField::new(&bodies, clipped_e, geometry, state);
        Some(match self.options.hidden {
            HiddenRule::Adaptive { tolerance, .. } => {
                let target = area * (tolerance * unoccluded).max(ERROR_FLOOR);
                let estimate =
                    cubature.integrate(clipped_e, &mut |x| field.value(x), target, MAX_HIDDEN_POINTS);
                Estimate { value: estimate.value / area, error: estimate.error / area, ..estimate }
            }
            HiddenRule::Fixed { cells, .. } => {
                points.clear();
                self.hidden_rule.polygon_points(clipped_e, cells.max(1) as usize, points);
                let sum: f64 = points.iter().map(|&(x, w)| w * field.value(x)).sum();
                Estimate { value: sum / area, error: 0.0, points: points.len() }
            }
        })
    }

    /// Fresh scratch for one thread.
    fn new_workspace(&self) -> ExactWorkspace {
        let order = match self.options.hidden {
            HiddenRule::Adaptive { order, .. } | HiddenRule::Fixed { order, .. } => order.max(1) as usize,
        };
        ExactWorkspace {
            points: Vec::new(),
            clipped_e: Vec::new(),
            clipped_r: Vec::new(),
            hull: Vec::new(),
            planes: Vec::new(),
            candidates: Vec::new(),
            blockers: Vec::new(),
            pool: Vec::new(),
            clip: ClipScratch::default(),
            state: HiddenState::default(),
            cubature: Cubature::new(order),
        }
    }
}

fn radius(vertices: &[Vec3], centroid: Vec3) -> f64 {
    vertices.iter().map(|v| v.distance(centroid)).fold(0.0, f64::max)
}

/// The part of `polygon` on the front side of `plane`, into `out`.
fn clip_front(polygon: &[Vec3], plane: &Plane, out: &mut Vec<Vec3>) {
    out.clear();
    let n = polygon.len();
    for k in 0..n {
        let (p, q) = (polygon[k], polygon[(k + 1) % n]);
        let (sp, sq) = (plane.height(p), plane.height(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
}

/// True when some vertex lies in front of `plane` by more than the
/// coplanarity tolerance.
fn strictly_front(polygon: &[Vec3], plane: &Plane, scale: f64) -> bool {
    polygon.len() >= 3 && polygon.iter().any(|v| plane.height(*v) > PLANE_TOLERANCE * scale)
}

impl FormFactorEngine for ExactEngine<'_> {
    type Workspace = ExactWorkspace;

    fn mesh(&self) -> &Mesh {
        self.mesh
    }

    fn workspace(&self) -> ExactWorkspace {
        self.new_workspace()
    }

    fn row(&self, shooter: usize, ws: &mut ExactWorkspace, row: &mut FormFactorRow) {
        row.clear();
        for j in 0..self.mesh.patches().len() {
            let f = self.pair_estimate(shooter, j, ws);
            row.add_estimate(j, f.value, f.error);
        }
    }

    fn reciprocal(&self) -> bool {
        true
    }

    fn upper_row(&self, shooter: usize, ws: &mut ExactWorkspace, row: &mut FormFactorRow) {
        row.clear();
        for j in shooter + 1..self.mesh.patches().len() {
            let f = self.pair_estimate(shooter, j, ws);
            row.add_estimate(j, f.value, f.error);
        }
    }
}
