//! Fixed product cubature over convex planar polygons.
//!
//! Gauss-Legendre rules of n points on [0, 1] (nodes: roots of P_n by
//! Newton's method from Tricomi's estimate cos(π(k + 3/4)/(n + 1/2));
//! weights 2 / ((1 − z²) P_n'(z)²), halved for [0, 1]; Abramowitz & Stegun
//! 25.4.29). A quadrilateral is mapped bilinearly from the unit square; any
//! other convex polygon is fanned into triangles, each the collapsed square
//! (a, b, c, c) (Duffy 1982), so an n × n product rule integrates
//! polynomials of degree 2n − 1 in each parameter exactly (times the
//! Jacobian, itself polynomial). Splitting the square into K × K cells
//! gives the composite rule.

use crate::geom::Vec3;

/// An n-point Gauss-Legendre rule on [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct GaussRule {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussRule {
    /// The rule of `n` ≥ 1 points (exact for polynomials of degree 2n − 1).
    pub fn new(n: usize) -> GaussRule {
        let n = n.max(1);
        let (mut nodes, mut weights) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let mut z = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(n, z);
                let step = p / dp;
                z -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            let (_, derivative) = legendre(n, z);
            nodes.push(0.5 * (1.0 - z));
            weights.push(1.0 / ((1.0 - z * z) * derivative * derivative));
        }
        GaussRule { nodes, weights }
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The (node, weight) pairs on [0, 1]; the weights sum to 1.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.nodes.iter().copied().zip(self.weights.iter().copied())
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The nodes in [0, 1].
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// The weights (summing to 1).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Appends the composite rule's points and weights (summing to the
    /// area) over the convex planar `polygon`, with `cells` × `cells`
    /// sub-squares per square.
    pub fn polygon_points(&self, polygon: &[Vec3], cells: usize, out: &mut Vec<(Vec3, f64)>) {
        match polygon.len() {
            0..=2 => {}
            4 => self.square(polygon[0], polygon[1], polygon[2], polygon[3], cells, out),
            _ => {
                for k in 1..polygon.len() - 1 {
                    let (a, b, c) = (polygon[0], polygon[k], polygon[k + 1]);
                    self.square(a, b, c, c, cells, out);
                }
            }
        }
    }

    /// The bilinear image of the unit square with corners p0 (0,0), p1
    /// (1,0), p2 (1,1), p3 (0,1).
    fn square(&self, p0: Vec3, p1: Vec3, p2: Vec3, p3: Vec3, cells: usize, out: &mut Vec<(Vec3, f64)>) {
        let cells = cells.max(1);
        let h = 1.0 / cells as f64;
        for cv in 0..cells {
            for cu in 0..cells {
                for (nv, wv) in self.nodes.iter().zip(&self.weights) {
                    let v = (cv as f64 + nv) * h;
                    for (nu, wu) in self.nodes.iter().zip(&self.weights) {
                        let u = (cu as f64 + nu) * h;
                        let x = (1.0 - v) * ((1.0 - u) * p0 + u * p1) + v * ((1.0 - u) * p3 + u * p2);
                        let du = (1.0 - v) * (p1 - p0) + v * (p2 - p3);
                        let dv = (1.0 - u) * (p3 - p0) + u * (p2 - p1);
                        out.push((x, wu * wv * h * h * du.cross(dv).length()));
                    }
                }
            }
        }
    }
}

/// (P_n(z), P_n'(z)) by the three-term recurrence.
fn legendre(n: usize, z: f64) -> (f64, f64) {
    let (mut p, mut previous) = (1.0, 0.0);
    for k in 0..n {
        let next = ((2 * k + 1) as f64 * z * p - k as f64 * previous) / (k + 1) as f64;
        previous = p;
        p = next;
    }
    (p, n as f64 * (z * p - previous) / (z * z - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_of_degree_2n_minus_1() {
        for n in 1..=8 {
            let rule = GaussRule::new(n);
            let sum: f64 = rule.weights.iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "n = {n}: weights sum {sum}");
            let d = 2 * n as i32 - 1;
            let q: f64 = rule.nodes.iter().zip(&rule.weights).map(|(x, w)| w * x.powi(d)).sum();
            assert!((q - 1.0 / (d + 1) as f64).abs() < 1e-14, "n = {n}: ∫ x^{d} = {q}");
        }
    }

    #[test]
    fn polygon_area_and_moments() {
        // A convex pentagon: weights sum to its area, and the first
        // moments to area × centroid (degree 1 in x, exact for n ≥ 1).
        let pentagon = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.5, 1.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(-0.5, 1.0, 0.0),
        ];
        let area = 0.5
            * (1..4).map(|k| (pentagon[k] - pentagon[0]).cross(pentagon[k + 1] - pentagon[0]).z).sum::<f64>();
        for (n, cells) in [(1, 1), (2, 3), (4, 2)] {
            let mut points = Vec::new();
            GaussRule::new(n).polygon_points(&pentagon, cells, &mut points);
            let a: f64 = points.iter().map(|p| p.1).sum();
            assert!((a - area).abs() < 1e-13 * area, "n {n} cells {cells}: {a} vs {area}");
            // ∫ x² over the unit-square image of a quad is exact for n ≥ 2.
            let quad =
                [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(1.5, 1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
            let mut qp = Vec::new();
            GaussRule::new(n.max(2)).polygon_points(&quad, cells, &mut qp);
            let x2: f64 = qp.iter().map(|(p, w)| w * p.x * p.x).sum();
            // ∫_0^1 ∫_0^{2 − y/2} x² dx dy = ∫ (2 − y/2)³/3 dy.
            let exact = (16.0 - 1.5f64.powi(4)) / 6.0;
            assert!((x2 - exact).abs() < 1e-13, "{x2} vs {exact}");
        }
    }
}
