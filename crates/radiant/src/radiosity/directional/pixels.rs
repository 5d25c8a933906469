//! The hemi-cube as a discretisation of the directions above a patch, as
//! the explicit method uses it (Hall & Rushmeier 1993, Fig. 1): per pixel
//! its unit direction in the hemi-cube frame, its delta form factor ΔF, the
//! pixel in the mirror direction (Eq. 10) and the pixel group it belongs to
//! (Eq. 15, Fig. 7).
//!
//! Pixels are numbered as in [`ItemBuffer`]: the top face's R × R pixels,
//! then the four R × R/2 side faces in [`Face::ALL`] order, each in scan
//! order. Pixel (c, r) of the top face looks along (a, b, 1) with
//! a = -1 + (c + ½) 2/R, b = -1 + (r + ½) 2/R; of a side face along
//! (1, a, b) for +x, (-1, -a, b) for -x, (-a, 1, b) for +y and (a, -1, b)
//! for -y, with b = (r + ½) 2/R. The mirror direction about the normal,
//! (x, y, z) → (-x, -y, z), maps the hemi-cube onto itself pixel for pixel:
//! top (c, r) → (R-1-c, R-1-r), and a side face's (c, r) to the same (c, r)
//! of the opposite face.

use crate::formfactor::hemicube::{DeltaFormFactors, Face, ItemBuffer};
use crate::geom::Vec3;

/// Per-pixel directions, factors, mirror pixels and groups of a hemi-cube.
#[derive(Clone, Debug)]
pub struct HemicubePixels {
    resolution: usize,
    /// First pixel of each face, in [`Face::ALL`] order.
    face_start: [usize; 5],
    /// Unit direction per pixel (hemi-cube frame, z = normal).
    direction: Vec<Vec3>,
    /// Delta form factor per pixel.
    delta: Vec<f64>,
    /// The pixel in the mirror direction.
    mirror: Vec<u32>,
    /// The pixel group of each pixel.
    group: Vec<u32>,
    /// Per group: its ΔF-weighted mean direction (unit) and total ΔF.
    group_direction: Vec<Vec3>,
    group_factor: Vec<f64>,
}

impl HemicubePixels {
    /// The pixels of `delta`'s hemi-cube, grouped in square tiles of
    /// `group_size` × `group_size` pixels per face (tiles at a face's edge
    /// may be smaller).
    ///
    /// # Panics
    /// If `group_size` is 0.
    pub fn new(delta: &DeltaFormFactors, group_size: usize) -> HemicubePixels {
        assert!(group_size > 0, "pixel groups need at least one pixel");
        let r = delta.resolution() as usize;
        let buffer = ItemBuffer::new(r);
        let n = 3 * r * r;
        let mut pixels = HemicubePixels {
            resolution: r,
            face_start: Face::ALL.map(|f| buffer.range(f).start),
            direction: vec![Vec3::Z; n],
            delta: vec![0.0; n],
            mirror: vec![0; n],
            group: vec![0; n],
            group_direction: Vec::new(),
            group_factor: Vec::new(),
        };
        let step = 2.0 / r as f64;
        let mut first_group = 0;
        for face in Face::ALL {
            let range = buffer.range(face);
            let rows = face.rows(r);
            let tiles_x = r.div_ceil(group_size);
            for row in 0..rows {
                for c in 0..r {
                    let k = range.start + row * r + c;
                    let a = -1.0 + (c as f64 + 0.5) * step;
                    let b = (row as f64 + 0.5) * step - if face.is_side() { 0.0 } else { 1.0 };
                    let local = match face {
                        Face::Top => Vec3::new(a, b, 1.0),
                        Face::PosX => Vec3::new(1.0, a, b),
                        Face::NegX => Vec3::new(-1.0, -a, b),
                        Face::PosY => Vec3::new(-a, 1.0, b),
                        Face::NegY => Vec3::new(a, -1.0, b),
                    };
                    pixels.direction[k] = local.normalize();
                    pixels.delta[k] = delta.face(face)[row * r + c];
                    pixels.mirror[k] = match face {
                        Face::Top => (range.start + (r - 1 - row) * r + (r - 1 - c)) as u32,
                        _ => (buffer.range(opposite(face)).start + row * r + c) as u32,
                    };
                    pixels.group[k] = (first_group + (row / group_size) * tiles_x + c / group_size) as u32;
                }
            }
            first_group += tiles_x * rows.div_ceil(group_size);
        }
        pixels.group_direction = vec![Vec3::ZERO; first_group];
        pixels.group_factor = vec![0.0; first_group];
        for k in 0..n {
            let g = pixels.group[k] as usize;
            pixels.group_direction[g] += pixels.delta[k] * pixels.direction[k];
            pixels.group_factor[g] += pixels.delta[k];
        }
        pixels.group_direction.iter_mut().for_each(|d| *d = d.normalize());
        pixels
    }

    /// The resolution R.
    pub fn resolution(&self) -> usize {
        self.resolution
    }

    /// Number of pixels, 3 R².
    pub fn len(&self) -> usize {
        self.delta.len()
    }

    /// Always false (a hemi-cube has at least 12 pixels).
    pub fn is_empty(&self) -> bool {
        self.delta.is_empty()
    }

    /// Unit direction of pixel `k` in the hemi-cube frame.
    #[inline]
    pub fn direction(&self, pixel: usize) -> Vec3 {
        self.direction[pixel]
    }

    /// Delta form factor of pixel `k`.
    #[inline]
    pub fn delta(&self, pixel: usize) -> f64 {
        self.delta[pixel]
    }

    /// The pixel in the mirror direction of pixel `k` (Hall & Rushmeier 1993, Eq. 10's p').
    #[inline]
    pub fn mirror(&self, pixel: usize) -> usize {
        self.mirror[pixel] as usize
    }

    /// The pixel through which the unit direction `d` (hemi-cube frame,
    /// d.z > 0; directions at or below the base go to the lowest row) is seen.
    pub fn pixel_of(&self, d: Vec3) -> usize {
        let r = self.resolution;
        let z = d.z.max(1e-12);
        let (face, a, b) = if z >= d.x.abs() && z >= d.y.abs() {
            (Face::Top, d.x / z, d.y / z + 1.0)
        } else if d.x.abs() >= d.y.abs() {
            let x = d.x.abs();
            if d.x > 0.0 { (Face::PosX, d.y / x, z / x) } else { (Face::NegX, -d.y / x, z / x) }
        } else {
            let y = d.y.abs();
            if d.y > 0.0 { (Face::PosY, -d.x / y, z / y) } else { (Face::NegY, d.x / y, z / y) }
        };
        let cell = |t: f64, n: usize| ((t * r as f64 / 2.0).floor().max(0.0) as usize).min(n - 1);
        let (c, row) = (cell(a + 1.0, r), cell(b, face.rows(r)));
        self.face_start[face.index()] + row * r + c
    }

    /// The group of pixel `k`.
    #[inline]
    pub fn group(&self, pixel: usize) -> usize {
        self.group[pixel] as usize
    }

    /// Number of pixel groups.
    pub fn groups(&self) -> usize {
        self.group_factor.len()
    }

    /// The ΔF-weighted mean direction of group `g` (unit, hemi-cube frame).
    pub fn group_direction(&self, group: usize) -> Vec3 {
        self.group_direction[group]
    }
}

/// The side face across the normal.
fn opposite(face: Face) -> Face {
    match face {
        Face::Top => Face::Top,
        Face::PosX => Face::NegX,
        Face::NegX => Face::PosX,
        Face::PosY => Face::NegY,
        Face::NegY => Face::PosY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_pixels_are_mirror_directions_and_groups_tile_the_hemicube() {
        let delta = DeltaFormFactors::new(8).unwrap();
        let pixels = HemicubePixels::new(&delta, 3);
        assert_eq!(pixels.len(), 192);
        let total: f64 = (0..pixels.len()).map(|k| pixels.delta(k)).sum();
        assert!((total - 1.0).abs() < 1e-12);
        for k in 0..pixels.len() {
            let d = pixels.direction(k);
            let m = pixels.direction(pixels.mirror(k));
            assert!((m - Vec3::new(-d.x, -d.y, d.z)).length() < 1e-12, "pixel {k}");
            assert_eq!(pixels.mirror(pixels.mirror(k)), k);
            assert!((pixels.delta(pixels.mirror(k)) - pixels.delta(k)).abs() < 1e-15);
            // The delta factor is the cosine-weighted solid angle over π: about cos θ dω / π.
            assert!(d.z > 0.0);
        }
        for k in (0..pixels.len()).step_by(7) {
            assert_eq!(pixels.pixel_of(pixels.direction(k)), k);
        }
        // Top 3x3 tiles of an 8-wide face, sides 3 x 2 tiles each.
        assert_eq!(pixels.groups(), 9 + 4 * 6);
        let group_total: f64 = pixels.group_factor.iter().sum();
        assert!((group_total - 1.0).abs() < 1e-12);
    }
}
