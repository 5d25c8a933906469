//! The exact engine: analytic factors with exact occlusion.
//!
//! For each pair (i, j) that can exchange energy,
//!
//! F_ij = F^a_ij − (1 / A_i) ∫_{A_i} F_{dx→hidden_x(j)} dA_x,
//!
//! with F^a_ij the unoccluded factor (Siegel & Howell eq. 4.21 by cubature
//! of Lambert's contour integral) and hidden_x(j) the part of j the
//! occluders hide from x ([`super::visible`]). Only occluders in the pair's
//! shaft ([`super::shaft`]) enter; pairs with none are exactly unoccluded.
//!
//! Cubature of F^a_ij: over the part of i in front of j's plane (which
//! removes the integrand's kink there), an n × n Gauss product rule with n
//! chosen from ρ = d_i / δ, d_i the diameter of i and δ = |c_i − c_j| −
//! r_i − r_j a lower bound on the distance between the patches: the
//! integrand is analytic in a ball of radius about δ around each point of
//! i, so the rule's error falls like ρ^{2n}. The table below was measured
//! on the 39,000 pairs of the hemi-cube paper's geometry 2 against the adaptive
//! [`polygon_to_polygon`] at 1e-10: every pair within 3e-7. Pairs that
//! touch or nearly do (δ ≤ 0, or ρ beyond the table) use the adaptive
//! cubature at [`ExactOptions::tolerance`].
//!
//! Cubature of the hidden part: its integrand has kinks where x crosses a
//! penumbra boundary on i, so it uses a composite K × K rule of order m
//! ([`ExactOptions::hidden_cells`], [`ExactOptions::hidden_order`]).

use super::analytic::polygon_to_polygon;
use super::occluder::{ClipScratch, Cone, Occluders, Plane, Polytope};
use super::rules::GaussRule;
use super::shaft::{hull_planes, separated};
use super::visible::{HiddenScratch, hidden_factor};
use super::{FormFactorEngine, FormFactorRow};
use crate::geom::{Mesh, Vec3};

/// Gauss order by ρ = d_i / δ: the first entry with ρ < bound.
const RULE_TABLE: [(f64, usize); 5] = [(0.125, 2), (0.5, 3), (2.0, 4), (8.0, 5), (64.0, 6)];

/// Relative distance (to the pair's size) under which a vertex counts as
/// lying in the other polygon's plane: pairs within it are coplanar or
/// back-facing and exchange nothing. Wider than rounding, so that faces of
/// a tessellated body written with 10 digits still count as coplanar.
const PLANE_TOLERANCE: f64 = 1e-9;

/// How to build an [`ExactEngine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactOptions {
    /// Absolute tolerance of the adaptive cubature for touching pairs.
    pub tolerance: f64,
    /// K: the hidden part's rule splits i into K × K cells.
    pub hidden_cells: u32,
    /// m: Gauss points per direction in each cell.
    pub hidden_order: u32,
}

impl Default for ExactOptions {
    fn default() -> ExactOptions {
        ExactOptions { tolerance: 1e-6, hidden_cells: 2, hidden_order: 3 }
    }
}

/// Analytic factors with exact occlusion by the mesh's own bodies.
pub struct ExactEngine<'m> {
    mesh: &'m Mesh,
    occluders: Occluders,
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

/// Scratch for one thread.
#[derive(Default)]
pub struct ExactWorkspace {
    points: Vec<(Vec3, f64)>,
    clipped_i: Vec<Vec3>,
    clipped_j: Vec<Vec3>,
    hull: Vec<Vec3>,
    planes: Vec<Plane>,
    /// The row whose candidates `candidates` holds.
    row: Option<usize>,
    /// Occluders that can block rays leaving the row's patch.
    candidates: Vec<u32>,
    blockers: Vec<Blocker>,
    pool: Vec<Polytope>,
    clip: ClipScratch,
    cones: Vec<Cone>,
    facing: Vec<bool>,
    hidden: HiddenScratch,
}

impl<'m> ExactEngine<'m> {
    /// Builds the engine over `mesh`: finds its occluders.
    pub fn new(mesh: &'m Mesh, options: ExactOptions) -> ExactEngine<'m> {
        let planes = mesh
            .patches()
            .iter()
            .map(|p| Plane { normal: p.normal, offset: p.normal.dot(p.centroid) })
            .collect();
        ExactEngine {
            mesh,
            occluders: Occluders::new(mesh),
            planes,
            rules: (0..=RULE_TABLE.len()).map(|k| GaussRule::new(k + 1)).collect(),
            hidden_rule: GaussRule::new(options.hidden_order.max(1) as usize),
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
        let patches = self.mesh.patches();
        if i == j
            || (self.occluders.convex_of[i].is_some()
                && self.occluders.convex_of[i] == self.occluders.convex_of[j])
        {
            return 0.0;
        }
        let (a, b) = (patches[i].polygon.vertices(), patches[j].polygon.vertices());
        let scale = self.mesh_pair_scale(i, j);
        clip_front(a, &self.planes[j], &mut ws.clipped_i);
        clip_front(b, &self.planes[i], &mut ws.clipped_j);
        if !strictly_front(&ws.clipped_i, &self.planes[j], scale)
            || !strictly_front(&ws.clipped_j, &self.planes[i], scale)
        {
            return 0.0;
        }
        let unoccluded = self.unoccluded(i, j, ws);
        if unoccluded <= 0.0 {
            return 0.0;
        }
        // The hidden part integrates over the smaller patch (its rule's
        // error grows with the emitter's size) and converts by
        // reciprocity, A_i H_ij = A_j H_ji, so both orders agree.
        let (ai, aj) = (patches[i].area, patches[j].area);
        let (emitter, receiver) = if (aj, j) < (ai, i) { (j, i) } else { (i, j) };
        self.shaft_blockers(i, j, receiver, ws);
        if ws.blockers.is_empty() {
            return unoccluded;
        }
        let hidden = self.hidden(emitter, receiver, ws) * patches[emitter].area / ai;
        (unoccluded - hidden).max(0.0)
    }

    fn mesh_pair_scale(&self, i: usize, j: usize) -> f64 {
        let p = self.mesh.patches();
        p[i].polygon.bounds().union(p[j].polygon.bounds()).extent().max_element()
    }

    /// F^a_ij by the fixed rule of [`RULE_TABLE`] or the adaptive cubature.
    fn unoccluded(&self, i: usize, j: usize, ws: &mut ExactWorkspace) -> f64 {
        let p = self.mesh.patches();
        let (ri, rj) =
            (radius(p[i].polygon.vertices(), p[i].centroid), radius(p[j].polygon.vertices(), p[j].centroid));
        let gap = p[i].centroid.distance(p[j].centroid) - ri - rj;
        let order = RULE_TABLE.iter().find(|(bound, _)| gap > 0.0 && 2.0 * ri < bound * gap).map(|e| e.1);
        let Some(order) = order else {
            return polygon_to_polygon(
                p[i].polygon.vertices(),
                p[j].polygon.vertices(),
                self.options.tolerance,
            )
            .value;
        };
        ws.points.clear();
        self.rules[order - 1].polygon_points(&ws.clipped_i, 1, &mut ws.points);
        let (normal, b, front) = (p[i].normal, p[j].polygon.vertices(), p[j].normal);
        let sum: f64 =
            ws.points.iter().map(|&(x, w)| w * super::analytic::point_to_planar(x, normal, b, front)).sum();
        sum / p[i].area
    }

    /// The occluders that can block rays leaving patch `i`: not its own,
    /// and not wholly behind or in its plane (a segment from a point of i
    /// to a point in front of it meets that plane only at its start), into
    /// `ws.candidates` unless they are there already.
    fn row_candidates(&self, i: usize, ws: &mut ExactWorkspace) {
        if ws.row == Some(i) {
            return;
        }
        ws.row = Some(i);
        ws.candidates.clear();
        let plane = &self.planes[i];
        ws.candidates.extend(
            (0..self.occluders.bodies.len())
                .filter(|&k| {
                    !self.occluders.owns(k, i)
                        && self.occluders.bodies[k].max_height(plane) > self.plane_tolerance
                })
                .map(|k| k as u32),
        );
    }

    /// The occluders in the shaft of (i, j), clipped to the front of the
    /// receiver's plane (i's or j's), into `ws.blockers`.
    fn shaft_blockers(&self, i: usize, j: usize, receiver: usize, ws: &mut ExactWorkspace) {
        self.row_candidates(i, ws);
        ws.blockers.clear();
        let mut planes_ready = false;
        let mut pooled = 0;
        let (plane_j, plane_r) = (&self.planes[j], &self.planes[receiver]);
        for &k in &ws.candidates {
            let body = &self.occluders.bodies[k as usize];
            if self.occluders.owns(k as usize, j) || body.max_height(plane_j) <= self.plane_tolerance {
                continue;
            }
            if !planes_ready {
                ws.hull.clear();
                ws.hull.extend_from_slice(&ws.clipped_i);
                ws.hull.extend_from_slice(&ws.clipped_j);
                hull_planes(&ws.hull, &mut ws.planes);
                planes_ready = true;
            }
            if separated(body, &ws.planes) {
                continue;
            }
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

    /// (1 / A_e) ∫ F_{dx→hidden_x(r)} dA_x over the part of emitter e in
    /// front of receiver r, with `ws.blockers` clipped to r's plane.
    fn hidden(&self, e: usize, r: usize, ws: &mut ExactWorkspace) -> f64 {
        let p = self.mesh.patches();
        ws.points.clear();
        let clipped_e = if ws.row == Some(e) { &ws.clipped_i } else { &ws.clipped_j };
        self.hidden_rule.polygon_points(clipped_e, self.options.hidden_cells as usize, &mut ws.points);
        ws.cones.resize_with(ws.blockers.len(), Cone::default);
        let (normal, b, front) = (p[e].normal, p[r].polygon.vertices(), p[r].normal);
        let mut sum = 0.0;
        for &(x, w) in &ws.points {
            for (blocker, cone) in ws.blockers.iter().zip(ws.cones.iter_mut()) {
                let body = match *blocker {
                    Blocker::Whole(k) => &self.occluders.bodies[k as usize],
                    Blocker::Clipped(k) => &ws.pool[k as usize],
                };
                body.hidden_cone(x, &mut ws.facing, cone);
            }
            sum += w * hidden_factor(x, normal, b, front, &ws.cones, &mut ws.hidden);
        }
        sum / p[e].area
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
        ExactWorkspace::default()
    }

    fn row(&self, shooter: usize, ws: &mut ExactWorkspace, row: &mut FormFactorRow) {
        row.clear();
        for j in 0..self.mesh.patches().len() {
            let f = self.pair(shooter, j, ws);
            row.add(j, f);
        }
    }
}
