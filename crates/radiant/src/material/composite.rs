//! Materials made of materials (Mitsuba 3's `twosided`, `blendbsdf` and
//! `mask`).
//!
//! - [`TwoSided`]: the front material seen from the front, the back
//!   material (the front one again when a file names one) seen from the
//!   back, each in its own side's frame (the directions mirrored through
//!   the surface).
//! - [`Blend`]: `f = (1 - w) f_a + w f_b`; sampling picks `b` with
//!   probability `w`, and the density is the same mixture.
//! - [`Mask`]: with probability `1 - opacity` light passes straight
//!   through (a null interaction, weight 1), else the inner material
//!   scatters it: `f = opacity f_inner`.

use super::{BsdfSample, Material, Rgb};
use crate::geom::Vec3;

/// One material per side.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoSided {
    pub front: Material,
    pub back: Material,
}

/// A linear blend of two materials by `weight` in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Blend {
    pub weight: f64,
    pub a: Material,
    pub b: Material,
}

/// A partly transparent surface of opacity `opacity` in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    pub opacity: f64,
    pub inner: Material,
}

fn flip(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

impl TwoSided {
    /// The side `wo` is on and the directions in its frame.
    fn side(&self, wo: Vec3, wi: Vec3) -> (&Material, Vec3, Vec3) {
        if wo.z >= 0.0 { (&self.front, wo, wi) } else { (&self.back, flip(wo), flip(wi)) }
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        let (m, o, i) = self.side(wo, wi);
        m.eval(o, i)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        let (m, o, i) = self.side(wo, wi);
        m.pdf(o, i)
    }

    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        let (m, o, _) = self.side(wo, wo);
        let s = m.sample(o, u)?;
        Some(BsdfSample { wi: if wo.z >= 0.0 { s.wi } else { flip(s.wi) }, ..s })
    }
}

impl Blend {
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        self.a.eval(wo, wi) * (1.0 - self.weight) + self.b.eval(wo, wi) * self.weight
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.a.pdf(wo, wi) * (1.0 - self.weight) + self.b.pdf(wo, wi) * self.weight
    }

    /// `u[0]` picks the part (and is rescaled to [0, 1) for it).
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        let w = self.weight;
        let (first, chosen, p) =
            if u[0] < w { (&self.b, u[0] / w, w) } else { (&self.a, (u[0] - w) / (1.0 - w), 1.0 - w) };
        let s = first.sample(wo, [chosen.min(1.0 - f64::EPSILON), u[1], u[2]])?;
        if s.delta {
            // A delta lobe is only reached through its own part.
            return Some(BsdfSample { pdf: s.pdf * p, ..s });
        }
        let pdf = self.pdf(wo, s.wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample { weight: self.eval(wo, s.wi) * (s.wi.z.abs() / pdf), pdf, ..s })
    }
}

impl Mask {
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        self.inner.eval(wo, wi) * self.opacity
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f64 {
        self.inner.pdf(wo, wi) * self.opacity
    }

    /// `u[0]` decides pass-through or the inner material (rescaled).
    pub fn sample(&self, wo: Vec3, u: [f64; 3]) -> Option<BsdfSample> {
        let o = self.opacity;
        if u[0] >= o {
            return Some(BsdfSample { wi: -wo, weight: Rgb::WHITE, pdf: 1.0 - o, delta: true });
        }
        let s = self.inner.sample(wo, [u[0] / o, u[1], u[2]])?;
        Some(BsdfSample { pdf: s.pdf * o, ..s })
    }
}
