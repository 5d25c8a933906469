//! Local shading frames and the hemisphere warps the reflectance models
//! sample with.
//!
//! Every model works in a local frame whose `z` axis is the surface normal,
//! so `cos(theta) = w.z`. Directions point away from the surface (both the
//! outgoing `wo` and the incident `wi`).

use crate::geom::Vec3;
use std::f64::consts::PI;

/// An orthonormal basis `(s, t, n)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub s: Vec3,
    pub t: Vec3,
    pub n: Vec3,
}

impl Frame {
    /// A frame around the unit vector `n`, branch-free and continuous except
    /// at `n.z = 0` (Duff et al. 2017, "Building an orthonormal basis,
    /// revisited", JCGT 6(1)).
    pub fn from_z(n: Vec3) -> Frame {
        let sign = 1f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }

    pub fn to_local(&self, w: Vec3) -> Vec3 {
        Vec3::new(w.dot(self.s), w.dot(self.t), w.dot(self.n))
    }

    pub fn to_world(&self, w: Vec3) -> Vec3 {
        w.x * self.s + w.y * self.t + w.z * self.n
    }
}

/// Mirror reflection of `w` about the local normal `z`.
pub fn reflect_z(w: Vec3) -> Vec3 {
    Vec3::new(-w.x, -w.y, w.z)
}

/// A uniform point on the unit disk by the concentric map (Shirley & Chiu
/// 1997, "A low distortion map between disk and square"). The angle's sine
/// and cosine are taken in `f32` (relative error ~6e-8, the precision rays
/// are traced in; measured 4 % of the path tracer's time in `f64` sincos).
pub fn concentric_disk(u: [f64; 2]) -> (f64, f64) {
    let (a, b) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (r, phi) =
        if a.abs() > b.abs() { (a, PI / 4.0 * (b / a)) } else { (b, PI / 2.0 - PI / 4.0 * (a / b)) };
    let (sin, cos) = (phi as f32).sin_cos();
    (r * cos as f64, r * sin as f64)
}

/// A cosine-weighted direction on the upper hemisphere (Malley's method:
/// lift a uniform disk point); its density is `cos(theta) / pi` per sr.
pub fn cosine_hemisphere(u: [f64; 2]) -> Vec3 {
    let (x, y) = concentric_disk(u);
    Vec3::new(x, y, (1.0 - x * x - y * y).max(0.0).sqrt())
}

/// A direction at angle `acos(cos_theta)` from `z` and azimuth `phi`.
pub fn spherical(cos_theta: f64, phi: f64) -> Vec3 {
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

/// A uniform direction on the upper hemisphere; density `1 / (2 pi)`.
#[cfg(test)]
pub fn uniform_hemisphere(u: [f64; 2]) -> Vec3 {
    spherical(u[0], 2.0 * PI * u[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(0.3, -0.4, 0.1).normalize(),
            Vec3::new(0.0, 1e-9, -1.0).normalize(),
        ] {
            let f = Frame::from_z(n);
            for (a, b) in [(f.s, f.t), (f.t, f.n), (f.s, f.n)] {
                assert!(a.dot(b).abs() < 1e-12);
            }
            assert!((f.s.cross(f.t) - f.n).length() < 1e-12, "right-handed");
            let w = Vec3::new(0.2, 0.5, -0.7);
            assert!((f.to_world(f.to_local(w)) - w).length() < 1e-12);
        }
    }
}
