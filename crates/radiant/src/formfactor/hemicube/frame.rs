//! The hemi-cube frame placed on a patch and its five faces as views.
//!
//! Rushmeier, Baum & Hall 1991: "the process begins by transforming the coordinates
//! of all surfaces to a coordinate system centered on A_i with the positive
//! z axis perpendicular to one of the screens". The frame's local
//! coordinates (x, y, z) have z along the patch normal; each face then
//! reads them as (a, b, d): screen axes a, b and depth d along the face's
//! axis. The top face sees a/d, b/d ∈ [-1,1]; a side face sees
//! a/d ∈ [-1,1], b/d ∈ [0,1] (the upper half, b = z).

use crate::geom::{Patch, Vec3};

/// An orthonormal frame at the hemi-cube's eye: `u`, `v` span the base,
/// `n` is the normal (local z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemicubeFrame {
    /// Eye point (world coordinates, length unit).
    pub eye: Vec3,
    pub u: Vec3,
    pub v: Vec3,
    pub n: Vec3,
}

impl HemicubeFrame {
    /// The frame on a patch: eye at the centroid, z along the normal, x
    /// along the patch's first edge (so every run orients the hemi-cube the
    /// same way and rows are reproducible).
    pub fn from_patch(patch: &Patch) -> HemicubeFrame {
        let edge = patch.polygon.vertex(1) - patch.polygon.vertex(0);
        HemicubeFrame::with_up(patch.centroid, patch.normal, edge)
    }

    /// A frame at any point with unit normal `normal`; x is the world axis
    /// least aligned with the normal, made orthogonal to it (deterministic).
    pub fn from_normal(eye: Vec3, normal: Vec3) -> HemicubeFrame {
        let a = normal.abs();
        let hint = if a.x <= a.y && a.x <= a.z {
            Vec3::X
        } else if a.y <= a.z {
            Vec3::Y
        } else {
            Vec3::Z
        };
        HemicubeFrame::with_up(eye, normal, hint)
    }

    /// A frame with x along `hint` projected onto the base plane; `hint`
    /// must not be parallel to `normal`.
    pub fn with_up(eye: Vec3, normal: Vec3, hint: Vec3) -> HemicubeFrame {
        let n = normal.normalize();
        let u = (hint - hint.dot(n) * n).normalize();
        HemicubeFrame { eye, u, v: n.cross(u), n }
    }

    /// Local coordinates (x, y, z) of a world point.
    #[inline]
    pub fn to_local(&self, p: Vec3) -> [f64; 3] {
        let d = p - self.eye;
        [d.dot(self.u), d.dot(self.v), d.dot(self.n)]
    }

    /// Local components of a world direction.
    #[inline]
    pub fn direction_to_local(&self, d: Vec3) -> [f64; 3] {
        [d.dot(self.u), d.dot(self.v), d.dot(self.n)]
    }
}

/// One of the five hemi-cube faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Face {
    /// The face at z = 1, R x R pixels.
    Top,
    /// Side faces at x = ±1, y = ±1, R x R/2 pixels each.
    PosX,
    NegX,
    PosY,
    NegY,
}

/// Bits of [`frustum_mask`]: one per half-space bounding a face's frustum
/// (and bit 0, z >= 0: in front of the base plane).
const Z: u16 = 1 << 0;
const TOP: u16 = 0b1_1110;
const POS_X: u16 = Z | 1 << 5 | 1 << 6 | 1 << 9;
const NEG_X: u16 = Z | 1 << 7 | 1 << 8 | 1 << 10;
const POS_Y: u16 = Z | 1 << 8 | 1 << 6 | 1 << 11;
const NEG_Y: u16 = Z | 1 << 7 | 1 << 5 | 1 << 12;

/// The half-spaces of all face frusta that a local point lies in (within
/// `tolerance`, length unit): bit 0 z, 1-4 z ∓ x, z ∓ y (top), 5-8
/// x - y, x + y, -x - y, y - x (sides), 9-12 x - z, -x - z, y - z, -y - z
/// (upper edges of the sides). A box meets a face frustum only if, for each
/// of the face's bits, some corner has it ([`Face::frustum_bits`]).
pub fn frustum_mask([x, y, z]: [f64; 3], tolerance: f64) -> u16 {
    let distances =
        [z, z - x, z + x, z - y, z + y, x - y, x + y, -x - y, y - x, x - z, -x - z, y - z, -y - z];
    distances.iter().enumerate().fold(0, |m, (k, &d)| if d >= -tolerance { m | 1 << k } else { m })
}

impl Face {
    /// The faces in buffer order.
    pub const ALL: [Face; 5] = [Face::Top, Face::PosX, Face::NegX, Face::PosY, Face::NegY];

    /// Index in [`Face::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// True for the four half-height faces.
    pub fn is_side(self) -> bool {
        self != Face::Top
    }

    /// Pixel rows of the face for resolution R (R or R/2).
    pub fn rows(self, resolution: usize) -> usize {
        if self.is_side() { resolution / 2 } else { resolution }
    }

    /// Face coordinates (a, b, d) of a local point (x, y, z).
    #[inline]
    pub fn view(self, [x, y, z]: [f64; 3]) -> [f64; 3] {
        match self {
            Face::Top => [x, y, z],
            Face::PosX => [y, z, x],
            Face::NegX => [-y, z, -x],
            Face::PosY => [-x, z, y],
            Face::NegY => [x, z, -y],
        }
    }

    /// The [`frustum_mask`] bits that bound this face's frustum.
    pub fn frustum_bits(self) -> u16 {
        match self {
            Face::Top => TOP,
            Face::PosX => POS_X,
            Face::NegX => NEG_X,
            Face::PosY => POS_Y,
            Face::NegY => NEG_Y,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_follows_the_first_edge() {
        let f = HemicubeFrame::from_normal(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.3, -0.2, 0.9).normalize());
        for (a, b) in [(f.u, f.v), (f.v, f.n), (f.n, f.u)] {
            assert!(a.dot(b).abs() < 1e-15);
        }
        assert!((f.u.cross(f.v) - f.n).length() < 1e-15);
        let p = f.eye + 0.5 * f.u - 2.0 * f.n;
        let l = f.to_local(p);
        assert!((l[0] - 0.5).abs() < 1e-15 && l[1].abs() < 1e-15 && (l[2] + 2.0).abs() < 1e-15);
    }

    #[test]
    fn every_direction_of_the_upper_hemisphere_is_in_one_face() {
        let mut seen = [0usize; 5];
        for k in 0..2000 {
            let t = k as f64 * 0.618_034 * std::f64::consts::TAU;
            let z = (k as f64 + 0.5) / 2000.0;
            let s = (1.0 - z * z).sqrt();
            let p = [s * t.cos(), s * t.sin(), z];
            let mask = frustum_mask(p, 0.0);
            let faces: Vec<Face> =
                Face::ALL.into_iter().filter(|f| mask & f.frustum_bits() == f.frustum_bits()).collect();
            assert_eq!(faces.len(), 1, "{p:?} in {faces:?}");
            let [a, b, d] = faces[0].view(p);
            assert!(d > 0.0 && a.abs() <= d && b.abs() <= d && (faces[0] == Face::Top || b >= 0.0));
            seen[faces[0].index()] += 1;
        }
        assert!(seen.iter().all(|&n| n > 100), "{seen:?}");
    }
}
