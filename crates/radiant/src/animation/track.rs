//! Keyframe tracks: a value (a translation, a rotation, a scale) given at
//! increasing times, and how it moves between them.
//!
//! On the segment between keys k and k+1 (times t_k < t_{k+1}, length
//! h = t_{k+1} - t_k, s = (t - t_k) / h in [0, 1]):
//!
//! - [`Interpolation::Step`]: the value of key k;
//! - [`Interpolation::Linear`]: (1 - s) p_k + s p_{k+1}; rotations by
//!   spherical linear interpolation (Shoemake 1985), the short way round;
//! - [`Interpolation::Smooth`]: the cubic Hermite curve
//!   p(s) = h00 p_k + h10 h m_k + h01 p_{k+1} + h11 h m_{k+1}, with
//!   h00 = 2s³ - 3s² + 1, h10 = s³ - 2s² + s, h01 = -2s³ + 3s², h11 = s³ - s²,
//!   and Catmull-Rom velocities at the inner keys,
//!   m_k = (p_{k+1} - p_{k-1}) / (t_{k+1} - t_{k-1}) (Catmull & Rom 1974,
//!   for uneven key times), zero at the first and last key: the motion
//!   passes through every key with a continuous velocity and starts and
//!   stops at rest (two keys give an ease-in, ease-out);
//! - [`Interpolation::CubicSpline`]: the same Hermite curve with the
//!   velocities the file gives (glTF 2.0 spec, appendix C: each key has an
//!   in-tangent a_k and out-tangent b_k, m = b_k leaving key k and
//!   a_{k+1} arriving at key k+1).
//!
//! Rotations are unit quaternions; Hermite curves run on their four
//! components (consecutive keys flipped into one hemisphere for Smooth) and
//! are normalised after. Before the first key and after the last the value
//! holds.

use glam::{DQuat, DVec3};
use thiserror::Error;

/// How a track moves between its keys (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    #[default]
    Linear,
    Smooth,
    CubicSpline,
}

impl Interpolation {
    /// From the TOML scene format's names: "step", "linear", "smooth".
    pub fn from_name(name: &str) -> Option<Interpolation> {
        match name {
            "step" => Some(Interpolation::Step),
            "linear" => Some(Interpolation::Linear),
            "smooth" => Some(Interpolation::Smooth),
            _ => None,
        }
    }
}

/// Why a track cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum TrackError {
    #[error("a track needs at least one key")]
    Empty,
    #[error("key times must be finite and strictly increasing (key {0})")]
    Times(usize),
    #[error("{0} values for {1} key times")]
    Count(usize, usize),
    #[error("key {0} has a value that is not finite")]
    NotFinite(usize),
    #[error("key {0}: a rotation must be a non-zero quaternion")]
    ZeroRotation(usize),
    #[error("a cubic spline track needs tangents (Track::cubic_spline)")]
    NeedsTangents,
}

/// A value that can be keyed: a vector space for Hermite curves, with its
/// own linear interpolation and normalisation.
pub trait Keyed:
    Copy + std::ops::Add<Output = Self> + std::ops::Sub<Output = Self> + std::ops::Mul<f64, Output = Self>
{
    /// The straight (vectors) or great-circle (rotations) path.
    fn between(self, other: Self, s: f64) -> Self;
    /// Back onto the value's manifold (unit length for rotations).
    fn normalised(self) -> Self;
    fn is_finite(self) -> bool;
    /// Prepares a key list: rotations are normalised (and, for `flip`,
    /// turned into the hemisphere of the previous key).
    fn prepare(values: &mut [Self], flip: bool) -> Result<(), TrackError>;
}

impl Keyed for DVec3 {
    fn between(self, other: Self, s: f64) -> Self {
        self.lerp(other, s)
    }
    fn normalised(self) -> Self {
        self
    }
    fn is_finite(self) -> bool {
        DVec3::is_finite(self)
    }
    fn prepare(_: &mut [Self], _: bool) -> Result<(), TrackError> {
        Ok(())
    }
}

impl Keyed for DQuat {
    fn between(self, other: Self, s: f64) -> Self {
        self.slerp(other, s)
    }
    fn normalised(self) -> Self {
        self.normalize()
    }
    fn is_finite(self) -> bool {
        DQuat::is_finite(self)
    }
    fn prepare(values: &mut [Self], flip: bool) -> Result<(), TrackError> {
        for k in 0..values.len() {
            if values[k].length_squared() == 0.0 {
                return Err(TrackError::ZeroRotation(k));
            }
            values[k] = values[k].normalize();
            if flip && k > 0 && values[k].dot(values[k - 1]) < 0.0 {
                values[k] = -values[k];
            }
        }
        Ok(())
    }
}

/// Keys of one value: times (seconds), values and, for
/// [`Interpolation::CubicSpline`], each key's (in, out) tangents in value
/// units per second.
#[derive(Clone, Debug, PartialEq)]
pub struct Track<V> {
    times: Vec<f64>,
    values: Vec<V>,
    /// Velocity leaving (Smooth: also arriving at) each key, per second;
    /// for CubicSpline the file's (in, out) pair.
    tangents: Vec<(V, V)>,
    interpolation: Interpolation,
}

impl<V: Keyed> Track<V> {
    /// A Step, Linear or Smooth track (CubicSpline needs
    /// [`Track::cubic_spline`]).
    pub fn new(
        times: Vec<f64>,
        mut values: Vec<V>,
        interpolation: Interpolation,
    ) -> Result<Self, TrackError> {
        check_keys(&times, values.len())?;
        check_values(&values)?;
        V::prepare(&mut values, interpolation == Interpolation::Smooth)?;
        let tangents = match interpolation {
            Interpolation::Smooth => catmull_rom(&times, &values),
            Interpolation::CubicSpline => return Err(TrackError::NeedsTangents),
            _ => Vec::new(),
        };
        Ok(Track { times, values, tangents, interpolation })
    }

    /// A glTF CUBICSPLINE track: (in-tangent, value, out-tangent) per key.
    pub fn cubic_spline(times: Vec<f64>, keys: Vec<(V, V, V)>) -> Result<Self, TrackError> {
        check_keys(&times, keys.len())?;
        let mut values: Vec<V> = keys.iter().map(|k| k.1).collect();
        let tangents: Vec<(V, V)> = keys.iter().map(|k| (k.0, k.2)).collect();
        check_values(&values)?;
        check_values(&tangents.iter().flat_map(|t| [t.0, t.1]).collect::<Vec<_>>())?;
        V::prepare(&mut values, false)?;
        Ok(Track { times, values, tangents, interpolation: Interpolation::CubicSpline })
    }

    /// The time of the last key (s).
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The value at time `t` (s); the end values hold outside the keys.
    pub fn at(&self, t: f64) -> V {
        let last = self.times.len() - 1;
        if t.is_nan() || t <= self.times[0] {
            return self.values[0];
        }
        if t >= self.times[last] {
            return self.values[last];
        }
        // The segment [t_k, t_{k+1}) holding t.
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let h = self.times[k + 1] - self.times[k];
        let s = (t - self.times[k]) / h;
        let (p0, p1) = (self.values[k], self.values[k + 1]);
        match self.interpolation {
            Interpolation::Step => p0,
            Interpolation::Linear => p0.between(p1, s),
            Interpolation::Smooth => hermite(p0, self.tangents[k].1 * h, p1, self.tangents[k + 1].1 * h, s),
            Interpolation::CubicSpline => {
                hermite(p0, self.tangents[k].1 * h, p1, self.tangents[k + 1].0 * h, s)
            }
        }
    }
}

fn check_keys(times: &[f64], values: usize) -> Result<(), TrackError> {
    if times.is_empty() {
        return Err(TrackError::Empty);
    }
    if times.len() != values {
        return Err(TrackError::Count(values, times.len()));
    }
    if let Some(k) = (0..times.len()).find(|&k| !times[k].is_finite() || (k > 0 && times[k] <= times[k - 1]))
    {
        return Err(TrackError::Times(k));
    }
    Ok(())
}

fn check_values<V: Keyed>(values: &[V]) -> Result<(), TrackError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(TrackError::NotFinite(k)),
        None => Ok(()),
    }
}

/// Catmull-Rom velocities (per second) for uneven key times, zero at the
/// ends; stored as (arriving, leaving), which are equal.
fn catmull_rom<V: Keyed>(times: &[f64], values: &[V]) -> Vec<(V, V)> {
    let n = values.len();
    (0..n)
        .map(|k| {
            let m = if k == 0 || k + 1 == n {
                values[k] * 0.0
            } else {
                (values[k + 1] - values[k - 1]) * (1.0 / (times[k + 1] - times[k - 1]))
            };
            (m, m)
        })
        .collect()
}

/// The cubic Hermite curve from p0 to p1 with end derivatives d0, d1 (per
/// unit s), at s in [0, 1]; normalised.
fn hermite<V: Keyed>(p0: V, d0: V, p1: V, d1: V, s: f64) -> V {
    let (s2, s3) = (s * s, s * s * s);
    let value = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + d0 * (s3 - 2.0 * s2 + s)
        + p1 * (3.0 * s2 - 2.0 * s3)
        + d1 * (s3 - s2);
    value.normalised()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn v(x: f64) -> DVec3 {
        DVec3::new(x, 2.0 * x, -x)
    }

    #[test]
    fn step_linear_and_holding_outside_the_keys() {
        let times = vec![1.0, 2.0, 4.0];
        let values = vec![v(0.0), v(1.0), v(5.0)];
        let linear = Track::new(times.clone(), values.clone(), Interpolation::Linear).unwrap();
        assert_eq!(linear.at(0.0), v(0.0));
        assert_eq!(linear.at(9.0), v(5.0));
        assert_relative_eq!(linear.at(1.5).x, 0.5);
        assert_relative_eq!(linear.at(3.0).x, 3.0);
        let step = Track::new(times, values, Interpolation::Step).unwrap();
        assert_eq!(step.at(1.999), v(0.0));
        assert_eq!(step.at(2.0), v(1.0));
        assert_eq!(step.end(), 4.0);
    }

    #[test]
    fn smooth_passes_through_the_keys_with_continuous_velocity_and_rests_at_the_ends() {
        let times = vec![0.0, 1.0, 3.0, 3.5];
        let values = vec![v(0.0), v(2.0), v(1.0), v(4.0)];
        let track = Track::new(times.clone(), values.clone(), Interpolation::Smooth).unwrap();
        for (t, p) in times.iter().zip(&values) {
            assert_relative_eq!(track.at(*t).x, p.x, epsilon = 1e-12);
        }
        let velocity = |t: f64| (track.at(t + 1e-6).x - track.at(t - 1e-6).x) / 2e-6;
        // Continuous at inner keys: the one-sided slopes agree, and equal
        // the Catmull-Rom value (p_{k+1} - p_{k-1}) / (t_{k+1} - t_{k-1}).
        let one_sided = |t: f64, side: f64| side * (track.at(t + side * 1e-7).x - track.at(t).x) / 1e-7;
        assert_relative_eq!(one_sided(1.0, -1.0), one_sided(1.0, 1.0), epsilon = 1e-4);
        assert_relative_eq!(one_sided(1.0, 1.0), (1.0 - 0.0) / 3.0, epsilon = 1e-4);
        assert_relative_eq!(one_sided(3.0, -1.0), (4.0 - 2.0) / 2.5, epsilon = 1e-4);
        // At rest at the first and last keys.
        assert!(one_sided(0.0, 1.0).abs() < 1e-5);
        assert!(one_sided(3.5, -1.0).abs() < 1e-5);
        // Two keys: the smoothstep ease, half way at the middle.
        let ease = Track::new(vec![0.0, 2.0], vec![v(0.0), v(1.0)], Interpolation::Smooth).unwrap();
        assert_relative_eq!(ease.at(1.0).x, 0.5, epsilon = 1e-15);
        assert_relative_eq!(ease.at(0.5).x, 3.0 * 0.0625 - 2.0 * 0.015625, epsilon = 1e-15);
        assert!(velocity(1.0) > 0.0);
    }

    #[test]
    fn rotations_stay_unit_and_take_the_short_way() {
        let a = DQuat::from_rotation_y(0.0);
        let b = -DQuat::from_rotation_y(1.0); // the same rotation, other hemisphere
        for interpolation in [Interpolation::Linear, Interpolation::Smooth] {
            let track = Track::new(vec![0.0, 1.0], vec![a, b], interpolation).unwrap();
            let mid = track.at(0.5);
            assert_relative_eq!(mid.length(), 1.0, epsilon = 1e-12);
            let angle = mid.angle_between(DQuat::IDENTITY);
            assert_relative_eq!(angle, 0.5, epsilon = 1e-12);
        }
        assert_eq!(
            Track::new(vec![0.0], vec![DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)], Interpolation::Linear),
            Err(TrackError::ZeroRotation(0))
        );
    }

    #[test]
    fn cubic_spline_follows_the_gltf_formula() {
        // p(s) = (2s³-3s²+1) v0 + (s³-2s²+s) h b0 + (-2s³+3s²) v1 + (s³-s²) h a1.
        let (v0, b0, a1, v1) = (v(1.0), v(3.0), v(-2.0), v(2.0));
        let track = Track::cubic_spline(vec![0.0, 2.0], vec![(v(9.0), v0, b0), (a1, v1, v(9.0))]).unwrap();
        let s: f64 = 0.3;
        let h = 2.0;
        let expected = v0 * (2.0 * s.powi(3) - 3.0 * s * s + 1.0)
            + b0 * h * (s.powi(3) - 2.0 * s * s + s)
            + v1 * (-2.0 * s.powi(3) + 3.0 * s * s)
            + a1 * h * (s.powi(3) - s * s);
        assert_relative_eq!(track.at(0.6).x, expected.x, epsilon = 1e-12);
    }

    #[test]
    fn refuses_bad_keys() {
        let linear = Interpolation::Linear;
        assert_eq!(Track::<DVec3>::new(vec![], vec![], linear), Err(TrackError::Empty));
        assert_eq!(Track::new(vec![0.0, 0.0], vec![v(0.0), v(1.0)], linear), Err(TrackError::Times(1)));
        assert_eq!(Track::new(vec![f64::NAN], vec![v(0.0)], linear), Err(TrackError::Times(0)));
        assert_eq!(Track::new(vec![0.0], vec![v(f64::INFINITY)], linear), Err(TrackError::NotFinite(0)));
        assert_eq!(Track::new(vec![0.0, 1.0], vec![v(0.0)], linear), Err(TrackError::Count(1, 2)));
    }
}
