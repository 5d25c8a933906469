//! The pinhole perspective camera.
//!
//! Film coordinates are in pixels, `(0, 0)` at the top-left corner of the
//! image, `x` to the right and `y` down. The field of view is the full angle
//! across one image axis ([`FovAxis`], as Mitsuba's `fov_axis`).

use crate::accel::Ray;
use crate::geom::Vec3;
use thiserror::Error;

/// Which image axis the field of view spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// The shorter of the two (Mitsuba's `fov_axis = "smaller"`).
    Smaller,
    /// The longer of the two.
    Larger,
}

impl FovAxis {
    /// The name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            FovAxis::X => "x",
            FovAxis::Y => "y",
            FovAxis::Smaller => "smaller",
            FovAxis::Larger => "larger",
        }
    }

    pub fn from_name(name: &str) -> Option<FovAxis> {
        [FovAxis::X, FovAxis::Y, FovAxis::Smaller, FovAxis::Larger].into_iter().find(|a| a.name() == name)
    }
}

/// Why a camera could not be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum CameraError {
    #[error("the image size {0} x {1} is empty")]
    EmptyImage(u32, u32),
    #[error("the image size {0} x {1} has more than {max} pixels", max = crate::limits::MAX_PIXELS)]
    TooManyPixels(u32, u32),
    #[error("the field of view must be in (0, 180) degrees, got {0}")]
    FieldOfView(f64),
    #[error("the camera looks at its own position")]
    ZeroViewDirection,
    #[error("the up vector is zero or parallel to the view direction")]
    UpParallel,
    #[error("the camera position or target is not finite")]
    NotFinite,
}

/// A look-at pinhole camera; see [`Camera::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: Vec3,
    target: Vec3,
    up: Vec3,
    fov_deg: f64,
    fov_axis: FovAxis,
    width: u32,
    height: u32,
    /// World-space basis: image right, image up, forward.
    right: Vec3,
    true_up: Vec3,
    forward: Vec3,
    /// Half extents of the image plane at distance 1.
    half_w: f64,
    half_h: f64,
}

impl Camera {
    /// A camera at `eye` looking at `target`, `up` roughly up in the image,
    /// `fov_deg` the full angle across `fov_axis`, `width x height` pixels.
    pub fn new(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_deg: f64,
        fov_axis: FovAxis,
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        if width == 0 || height == 0 {
            return Err(CameraError::EmptyImage(width, height));
        }
        if u64::from(width) * u64::from(height) > crate::limits::MAX_PIXELS {
            return Err(CameraError::TooManyPixels(width, height));
        }
        if !(fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(CameraError::FieldOfView(fov_deg));
        }
        if !eye.is_finite() || !target.is_finite() || !up.is_finite() {
            return Err(CameraError::NotFinite);
        }
        let forward = (target - eye).try_normalize().ok_or(CameraError::ZeroViewDirection)?;
        let right = forward.cross(up).try_normalize().ok_or(CameraError::UpParallel)?;
        if forward.cross(up).length() < 1e-9 * up.length() {
            return Err(CameraError::UpParallel);
        }
        let true_up = right.cross(forward);
        let aspect = width as f64 / height as f64;
        let half = (0.5 * fov_deg.to_radians()).tan();
        let along_x = match fov_axis {
            FovAxis::X => true,
            FovAxis::Y => false,
            FovAxis::Smaller => width <= height,
            FovAxis::Larger => width > height,
        };
        let (half_w, half_h) = if along_x { (half, half / aspect) } else { (half * aspect, half) };
        Ok(Camera {
            eye,
            target,
            up,
            fov_deg,
            fov_axis,
            width,
            height,
            right,
            true_up,
            forward,
            half_w,
            half_h,
        })
    }

    /// The same camera with another image size (the field of view keeps
    /// its axis).
    pub fn with_size(&self, width: u32, height: u32) -> Result<Camera, CameraError> {
        Camera::new(self.eye, self.target, self.up, self.fov_deg, self.fov_axis, width, height)
    }

    pub fn eye(&self) -> Vec3 {
        self.eye
    }

    pub fn target(&self) -> Vec3 {
        self.target
    }

    pub fn up(&self) -> Vec3 {
        self.up
    }

    pub fn fov_deg(&self) -> f64 {
        self.fov_deg
    }

    pub fn fov_axis(&self) -> FovAxis {
        self.fov_axis
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The unit direction through film point `(x, y)` (pixels).
    pub fn direction(&self, x: f64, y: f64) -> Vec3 {
        let sx = (2.0 * x / self.width as f64 - 1.0) * self.half_w;
        let sy = (1.0 - 2.0 * y / self.height as f64) * self.half_h;
        (self.forward + sx * self.right + sy * self.true_up).normalize()
    }

    /// The primary ray through film point `(x, y)` (pixels).
    /// Where the camera sees world point `p`: the film point (x, y) (px)
    /// and the sensor's importance per unit solid angle there,
    /// `1 / (a cos³ θ)` with `a` the pixel's area on the image plane at
    /// distance 1 and `θ` the angle from the view axis (a pixel is the
    /// mean radiance over its area on that plane, `dω = cos³ θ dA`); `None`
    /// behind the camera or outside the image.
    pub fn project(&self, p: Vec3) -> Option<(f64, f64, f64)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let (sx, sy) = (d.dot(self.right) / z, d.dot(self.true_up) / z);
        let x = (sx / self.half_w + 1.0) * 0.5 * self.width as f64;
        let y = (1.0 - sy / self.half_h) * 0.5 * self.height as f64;
        if !(x >= 0.0 && y >= 0.0 && x < self.width as f64 && y < self.height as f64) {
            return None;
        }
        let cos = z / d.length();
        let pixel_area = 4.0 * self.half_w * self.half_h / (self.width as f64 * self.height as f64);
        Some((x, y, 1.0 / (pixel_area * cos * cos * cos)))
    }

    pub fn ray(&self, x: f64, y: f64) -> Ray {
        Ray::new(self.eye.as_vec3(), self.direction(x, y).as_vec3())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_span_the_field_of_view() {
        let c = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 90.0, FovAxis::Smaller, 200, 100).unwrap();
        // Smaller axis is y: the top edge centre is 45 degrees up.
        let top = c.direction(100.0, 0.0);
        assert!((top.angle_between(Vec3::Z).to_degrees() - 45.0).abs() < 1e-9);
        assert!(top.y > 0.0);
        // Forward +z, up +y: image right is -x (right-handed).
        assert!(c.direction(200.0, 50.0).x < 0.0);
        let x = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 90.0, FovAxis::X, 200, 100).unwrap();
        assert!((x.direction(200.0, 50.0).angle_between(Vec3::Z).to_degrees() - 45.0).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_cameras() {
        let mk = |eye, up, fov, w, h| Camera::new(eye, Vec3::Z, up, fov, FovAxis::Y, w, h);
        assert_eq!(mk(Vec3::ZERO, Vec3::Y, 0.0, 8, 8), Err(CameraError::FieldOfView(0.0)));
        assert_eq!(mk(Vec3::ZERO, Vec3::Z, 40.0, 8, 8), Err(CameraError::UpParallel));
        assert_eq!(mk(Vec3::ZERO, Vec3::Y, 40.0, 0, 8), Err(CameraError::EmptyImage(0, 8)));
        assert_eq!(mk(Vec3::Z, Vec3::Y, 40.0, 8, 8), Err(CameraError::ZeroViewDirection));
    }
}
