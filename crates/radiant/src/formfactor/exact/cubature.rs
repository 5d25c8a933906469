//! Adaptive cubature over a convex planar polygon, for the hidden part of
//! an occluded pair.
//!
//! The hidden part's integrand (the factor of the shadowed part of the
//! receiver seen from a point of the emitter) is smooth except along the
//! penumbra boundaries, where it has kinks. A fixed composite rule spends
//! the same effort everywhere; this one refines only where the integrand
//! needs it, to an absolute tolerance per pair (global adaptive cubature in
//! the manner of Berntsen, Espelid & Genz 1991, as in
//! [`crate::formfactor::analytic::polygon_to_polygon`]).
//!
//! The polygon is one bilinear square (a quadrilateral) or a fan of
//! collapsed squares (Duffy 1982). A cell is a square [u, u + h] × [v, v +
//! h] of one of them, integrated with an m × m Gauss-Legendre product rule
//! (degree 2m − 1). Each cell also holds the rule's values on its four
//! children; their sum is the cell's estimate and |Q(cell) − Σ Q(children)|
//! its error estimate, which over-states the children's error by about
//! 2^{2m} where the integrand is smooth. The cell with the largest
//! estimate is split until the total is at most the tolerance or the
//! point budget is spent.

use crate::formfactor::rules::GaussRule;
use crate::geom::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// An integral with its estimated absolute error and its cost.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub error: f64,
    /// Integrand evaluations spent.
    pub points: usize,
}

/// One square [u, u + h] × [v, v + h] of base square `square`, with its
/// children's rule values and the error estimate.
#[derive(Clone, Copy, Debug)]
struct Cell {
    square: u32,
    u: f64,
    v: f64,
    h: f64,
    children: [f64; 4],
    error: f64,
    /// Creation order: ties go to the older cell, so results are
    /// reproducible.
    id: u32,
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cell {
    fn cmp(&self, other: &Self) -> Ordering {
        self.error.total_cmp(&other.error).then(other.id.cmp(&self.id))
    }
}

/// Reusable state of the adaptive cubature (one per thread).
#[derive(Clone, Debug)]
pub struct Cubature {
    rule: GaussRule,
    squares: Vec<[Vec3; 4]>,
    heap: BinaryHeap<Cell>,
    next_id: u32,
    points: usize,
}

impl Cubature {
    /// Cells integrated with the `order` × `order` Gauss product rule.
    pub fn new(order: usize) -> Cubature {
        Cubature {
            rule: GaussRule::new(order),
            squares: Vec::new(),
            heap: BinaryHeap::new(),
            next_id: 0,
            points: 0,
        }
    }

    /// ∫_P f dA over the convex planar `polygon`, refined until the
    /// estimated absolute error is at most `tolerance` (units of f times
    /// area) or about `max_points` evaluations are spent.
    pub fn integrate(
        &mut self,
        polygon: &[Vec3],
        f: &mut dyn FnMut(Vec3) -> f64,
        tolerance: f64,
        max_points: usize,
    ) -> Estimate {
        self.squares.clear();
        self.heap.clear();
        self.next_id = 0;
        self.points = 0;
        squares_of(polygon, &mut self.squares);
        let mut total_error = 0.0;
        for s in 0..self.squares.len() as u32 {
            let coarse = self.rule_value(s, 0.0, 0.0, 1.0, f);
            let cell = self.cell(s, 0.0, 0.0, 1.0, coarse, f);
            total_error += cell.error;
            self.heap.push(cell);
        }
        while total_error > tolerance && self.points < max_points {
            let Some(worst) = self.heap.pop() else { break };
            total_error -= worst.error;
            let h = 0.5 * worst.h;
            for (k, &coarse) in worst.children.iter().enumerate() {
                let (u, v) = child_corner(worst.u, worst.v, h, k);
                let cell = self.cell(worst.square, u, v, h, coarse, f);
                total_error += cell.error;
                self.heap.push(cell);
            }
        }
        let mut leaves = std::mem::take(&mut self.heap).into_vec();
        leaves.sort_unstable_by_key(|c| c.id);
        let estimate = Estimate {
            value: leaves.iter().map(|c| c.children.iter().sum::<f64>()).sum(),
            error: leaves.iter().map(|c| c.error).sum(),
            points: self.points,
        };
        leaves.clear();
        self.heap = BinaryHeap::from(leaves);
        estimate
    }

    /// A cell whose own rule value is `coarse`: evaluates its children.
    fn cell(
        &mut self,
        square: u32,
        u: f64,
        v: f64,
        h: f64,
        coarse: f64,
        f: &mut dyn FnMut(Vec3) -> f64,
    ) -> Cell {
        let half = 0.5 * h;
        let children = std::array::from_fn(|k| {
            let (cu, cv) = child_corner(u, v, half, k);
            self.rule_value(square, cu, cv, half, f)
        });
        let error = (coarse - children.iter().sum::<f64>()).abs();
        let id = self.next_id;
        self.next_id += 1;
        Cell { square, u, v, h, children, error, id }
    }

    /// The m × m rule on cell [u, u + h] × [v, v + h] of `square`.
    fn rule_value(&mut self, square: u32, u: f64, v: f64, h: f64, f: &mut dyn FnMut(Vec3) -> f64) -> f64 {
        let [p0, p1, p2, p3] = self.squares[square as usize];
        let at = |s: f64, t: f64| (1.0 - t) * ((1.0 - s) * p0 + s * p1) + t * ((1.0 - s) * p3 + s * p2);
        let (nodes, weights) = (self.rule.nodes(), self.rule.weights());
        self.points += nodes.len() * nodes.len();
        let mut sum = 0.0;
        for (nv, wv) in nodes.iter().zip(weights) {
            let t = v + h * nv;
            for (nu, wu) in nodes.iter().zip(weights) {
                let s = u + h * nu;
                let du = (1.0 - t) * (p1 - p0) + t * (p2 - p3);
                let dv = (1.0 - s) * (p3 - p0) + s * (p2 - p1);
                sum += wu * wv * du.cross(dv).length() * f(at(s, t));
            }
        }
        sum * h * h
    }
}

/// Lower corner of child `k` (of side `h`) of the cell at (u, v).
fn child_corner(u: f64, v: f64, h: f64, k: usize) -> (f64, f64) {
    (u + h * (k & 1) as f64, v + h * (k >> 1) as f64)
}

/// The bilinear squares covering a convex polygon: the quadrilateral
/// itself, or the fan of collapsed squares (a, b, c, c).
fn squares_of(polygon: &[Vec3], out: &mut Vec<[Vec3; 4]>) {
    match polygon.len() {
        0..=2 => {}
        4 => out.push([polygon[0], polygon[1], polygon[2], polygon[3]]),
        n => out.extend((1..n - 1).map(|k| [polygon[0], polygon[k], polygon[k + 1], polygon[k + 1]])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_square() -> Vec<Vec3> {
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
    }

    #[test]
    fn polynomials_are_exact_at_once() {
        // Degree 2m − 1 in each parameter: one level, error ~ rounding.
        let mut c = Cubature::new(3);
        let mut f = |x: Vec3| x.x.powi(5) * x.y.powi(3);
        let e = c.integrate(&unit_square(), &mut f, 1e-12, 10_000);
        assert!((e.value - 1.0 / 24.0).abs() < 1e-15, "{e:?}");
        assert!(e.error < 1e-15 && e.points == 45, "{e:?}");
        // A triangle: the fan's collapsed squares keep the area.
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let e = c.integrate(&tri, &mut |_| 1.0, 1e-12, 10_000);
        assert!((e.value - 0.5).abs() < 1e-15);
    }

    #[test]
    fn a_kink_is_refined_to_the_tolerance() {
        // |x - 1/3| has a kink inside the square: the estimate converges
        // to the tolerance, and the true error is within it.
        let exact = (1.0f64 / 3.0).powi(2) / 2.0 + (2.0f64 / 3.0).powi(2) / 2.0;
        let mut c = Cubature::new(2);
        let mut previous = usize::MAX;
        for tol in [1e-3, 1e-5, 1e-7] {
            let mut f = |x: Vec3| (x.x - 1.0 / 3.0).abs();
            let e = c.integrate(&unit_square(), &mut f, tol, 1_000_000);
            assert!(e.error <= tol, "{tol}: {e:?}");
            assert!((e.value - exact).abs() <= e.error, "{tol}: {e:?} vs {exact}");
            assert!(previous == usize::MAX || e.points > previous);
            previous = e.points;
        }
    }

    #[test]
    fn the_point_budget_ends_a_hopeless_refinement() {
        let mut c = Cubature::new(2);
        let mut f = |x: Vec3| if x.x + x.y < 0.7 { 1.0 } else { 0.0 };
        let e = c.integrate(&unit_square(), &mut f, 0.0, 2000);
        assert!(e.points < 2100 && e.error > 0.0, "{e:?}");
    }
}
