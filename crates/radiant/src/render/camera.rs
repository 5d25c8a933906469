//! The perspective camera: a pinhole, or a thin lens focused on a plane.
//!
//! Film coordinates are in pixels, `(0, 0)` at the top-left corner of the
//! image, `x` to the right and `y` down. The field of view is the full angle
//! across one image axis ([`FovAxis`], as Mitsuba's `fov_axis`). A crop
//! window ([`Camera::with_crop`]) keeps the field of view of the full film
//! and renders a rectangle of its pixels, as Mitsuba's film crop does.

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
    #[error("the crop window {w} x {h} at ({x}, {y}) does not fit the {width} x {height} film")]
    Crop { x: u32, y: u32, w: u32, h: u32, width: u32, height: u32 },
    #[error("the thin lens needs a finite aperture radius >= 0 and focus distance > 0, got {0} and {1}")]
    Lens(f64, f64),
}

/// A thin lens (pbrt-v4 section 5.2.3; Mitsuba's `thinlens`): rays leave
/// a disk of `aperture_radius` around the eye, perpendicular to the view,
/// and every ray through one film point meets the others on the plane at
/// `focus_distance` along the view (scene length units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    pub aperture_radius: f64,
    pub focus_distance: f64,
}

/// The rectangle of the full film a cropped camera renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Crop {
    x: u32,
    y: u32,
    full_width: u32,
    full_height: u32,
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
    crop: Option<Crop>,
    lens: Option<ThinLens>,
    /// The image is mirrored left to right (a mirroring camera transform).
    mirrored: bool,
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
            crop: None,
            lens: None,
            mirrored: false,
        })
    }

    /// The same camera with another image size (the field of view keeps
    /// its axis; a crop window is dropped, the lens kept).
    pub fn with_size(&self, width: u32, height: u32) -> Result<Camera, CameraError> {
        let camera = Camera::new(self.eye, self.target, self.up, self.fov_deg, self.fov_axis, width, height)?;
        Ok(Camera { lens: self.lens, mirrored: self.mirrored, ..camera })
    }

    /// The camera rendering only the `w x h` pixels at `(x, y)` of its
    /// film (same field of view and pixel directions).
    pub fn with_crop(&self, x: u32, y: u32, w: u32, h: u32) -> Result<Camera, CameraError> {
        let (width, height) = self.full_size();
        let fits = w > 0
            && h > 0
            && x.checked_add(w).is_some_and(|e| e <= width)
            && y.checked_add(h).is_some_and(|e| e <= height);
        if !fits {
            return Err(CameraError::Crop { x, y, w, h, width, height });
        }
        let crop = Some(Crop { x, y, full_width: width, full_height: height });
        Ok(Camera { width: w, height: h, crop, ..*self })
    }

    /// The camera with a thin lens (None: a pinhole).
    pub fn with_lens(&self, lens: Option<ThinLens>) -> Result<Camera, CameraError> {
        if let Some(l) = lens
            && !(l.aperture_radius >= 0.0
                && l.aperture_radius.is_finite()
                && l.focus_distance > 0.0
                && l.focus_distance.is_finite())
        {
            return Err(CameraError::Lens(l.aperture_radius, l.focus_distance));
        }
        Ok(Camera { lens: lens.filter(|l| l.aperture_radius > 0.0), ..*self })
    }

    /// The camera seeing the mirror image: image right points the other
    /// way (as a camera-to-world transform with a negative determinant).
    pub fn mirrored(&self, mirrored: bool) -> Camera {
        Camera { mirrored, ..*self }
    }

    pub fn lens(&self) -> Option<ThinLens> {
        self.lens
    }

    /// The film's full size (the image size unless cropped).
    pub fn full_size(&self) -> (u32, u32) {
        self.crop.map_or((self.width, self.height), |c| (c.full_width, c.full_height))
    }

    /// The crop window's offset on the full film (0, 0 unless cropped).
    pub fn crop_offset(&self) -> (u32, u32) {
        self.crop.map_or((0, 0), |c| (c.x, c.y))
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

    /// The unit direction through film point `(x, y)` (pixels) of the
    /// pinhole at the eye.
    pub fn direction(&self, x: f64, y: f64) -> Vec3 {
        let (w, h) = self.full_size();
        let (cx, cy) = self.crop_offset();
        let sx = (2.0 * (x + f64::from(cx)) / w as f64 - 1.0) * self.half_w;
        let sx = if self.mirrored { -sx } else { sx };
        let sy = (1.0 - 2.0 * (y + f64::from(cy)) / h as f64) * self.half_h;
        (self.forward + sx * self.right + sy * self.true_up).normalize()
    }

    /// Where the camera sees world point `p`: the film point (x, y) (px,
    /// in the crop window) and the sensor's importance per unit solid
    /// angle there, `1 / (a cos³ θ)` with `a` the pixel's area on the
    /// image plane at distance 1 and `θ` the angle from the view axis (a
    /// pixel is the mean radiance over its area on that plane,
    /// `dω = cos³ θ dA`); `None` behind the camera or outside the image.
    /// The pinhole's projection: a thin lens is not taken into account.
    pub fn project(&self, p: Vec3) -> Option<(f64, f64, f64)> {
        let d = p - self.eye;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let (w, h) = self.full_size();
        let (cx, cy) = self.crop_offset();
        let sx = d.dot(self.right) / z;
        let sx = if self.mirrored { -sx } else { sx };
        let sy = d.dot(self.true_up) / z;
        let x = (sx / self.half_w + 1.0) * 0.5 * w as f64 - f64::from(cx);
        let y = (1.0 - sy / self.half_h) * 0.5 * h as f64 - f64::from(cy);
        if !(x >= 0.0 && y >= 0.0 && x < self.width as f64 && y < self.height as f64) {
            return None;
        }
        let cos = z / d.length();
        let pixel_area = 4.0 * self.half_w * self.half_h / (w as f64 * h as f64);
        Some((x, y, 1.0 / (pixel_area * cos * cos * cos)))
    }

    /// The pinhole ray through film point `(x, y)` (pixels).
    pub fn ray(&self, x: f64, y: f64) -> Ray {
        Ray::new(self.eye.as_vec3(), self.direction(x, y).as_vec3())
    }

    /// The ray through film point `(x, y)` and, for a thin lens, through
    /// the lens point of `u` (uniform in the unit square, mapped to the
    /// aperture by Shirley & Chiu's concentric map, 1997); the pinhole ray
    /// without a lens.
    pub fn sample_ray(&self, x: f64, y: f64, u: [f64; 2]) -> Ray {
        let Some(lens) = self.lens else { return self.ray(x, y) };
        let d = self.direction(x, y);
        let focus = self.eye + d * (lens.focus_distance / d.dot(self.forward));
        let [a, b] = concentric_disk(u);
        let origin = self.eye + lens.aperture_radius * (a * self.right + b * self.true_up);
        Ray::new(origin.as_vec3(), (focus - origin).normalize().as_vec3())
    }
}

/// Shirley & Chiu's concentric map of the unit square onto the unit disk.
fn concentric_disk([u, v]: [f64; 2]) -> [f64; 2] {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return [0.0, 0.0];
    }
    let (r, phi) = if a.abs() > b.abs() {
        (a, std::f64::consts::FRAC_PI_4 * (b / a))
    } else {
        (b, std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (a / b))
    };
    [r * phi.cos(), r * phi.sin()]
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

    /// A crop renders the same directions as the full film; a thin lens
    /// focuses every lens sample of one film point on the focal plane.
    #[test]
    fn crops_and_lenses_keep_the_pinhole_geometry() {
        let full = Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 50.0, FovAxis::X, 64, 48).unwrap();
        let crop = full.with_crop(10, 20, 16, 8).unwrap();
        assert_eq!((crop.width(), crop.height(), crop.full_size()), (16, 8, (64, 48)));
        assert!(crop.direction(1.5, 2.5).distance(full.direction(11.5, 22.5)) < 1e-15);
        assert!(full.with_crop(60, 0, 8, 8).is_err());
        for camera in [full, crop, full.mirrored(true), crop.mirrored(true)] {
            let (x, y, _) = camera.project(camera.eye + 3.0 * camera.direction(5.25, 6.5)).unwrap();
            assert!((x - 5.25).abs() < 1e-9 && (y - 6.5).abs() < 1e-9, "projected to ({x}, {y})");
        }
        let mirror = full.mirrored(true);
        let (a, b) = (mirror.direction(10.0, 5.0), full.direction(54.0, 5.0));
        assert!(a.distance(b) < 1e-15, "{a} vs {b}");
        let lens = ThinLens { aperture_radius: 0.1, focus_distance: 3.0 };
        let thin = full.with_lens(Some(lens)).unwrap();
        let pin = full.ray(40.0, 10.0);
        let focus = pin.origin + pin.direction * (3.0 / pin.direction.z);
        for u in [[0.1, 0.9], [0.5, 0.5], [0.99, 0.01]] {
            let r = thin.sample_ray(40.0, 10.0, u);
            assert!(r.origin.z.abs() < 1e-7 && r.origin.length() <= 0.1 + 1e-7);
            let hit = r.origin + r.direction * ((3.0 - r.origin.z) / r.direction.z);
            assert!(hit.distance(focus) < 1e-5, "{hit} vs {focus}");
        }
        assert_eq!(
            full.with_lens(Some(ThinLens { aperture_radius: 0.0, focus_distance: 1.0 })).unwrap().lens(),
            None
        );
        assert!(full.with_lens(Some(ThinLens { aperture_radius: 0.1, focus_distance: 0.0 })).is_err());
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
