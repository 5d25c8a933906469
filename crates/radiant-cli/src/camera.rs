//! Camera flags shared by the commands that make pictures: `--eye`,
//! `--target`, `--up` and `--fov` override a default camera.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::geom::Vec3;
use radiant::render::Camera;

#[derive(clap::Args, Debug, Clone, Default)]
pub struct CameraArgs {
    /// Camera position "x,y,z" (default: the scene's; for a mesh, a framing
    /// of its bounds from +z).
    #[arg(long, allow_negative_numbers = true)]
    pub eye: Option<String>,
    /// Point the camera looks at, "x,y,z".
    #[arg(long, allow_negative_numbers = true)]
    pub target: Option<String>,
    /// Up direction of the camera, "x,y,z".
    #[arg(long, allow_negative_numbers = true)]
    pub up: Option<String>,
    /// Full field of view in degrees, along the default camera's axis.
    #[arg(long)]
    pub fov: Option<f64>,
}

impl CameraArgs {
    /// True when no flag was given.
    pub fn is_empty(&self) -> bool {
        self.eye.is_none() && self.target.is_none() && self.up.is_none() && self.fov.is_none()
    }

    /// `camera` with the given flags replacing its eye, target, up and
    /// field of view; a bad vector or a degenerate camera is bad input.
    pub fn apply(&self, camera: &Camera) -> Result<Camera> {
        if self.is_empty() {
            return Ok(*camera);
        }
        let point = |flag: &str, v: &Option<String>, default: Vec3| {
            v.as_deref().map_or(Ok(default), |t| vec3(flag, t))
        };
        let eye = point("--eye", &self.eye, camera.eye())?;
        let target = point("--target", &self.target, camera.target())?;
        let up = point("--up", &self.up, camera.up())?;
        let fov = self.fov.unwrap_or(camera.fov_deg());
        Camera::new(eye, target, up, fov, camera.fov_axis(), camera.width(), camera.height())
            .map_err(|e| bad_input_msg(format!("camera flags: {e}")))
    }
}

/// "x,y,z" as a vector.
pub fn vec3(flag: &str, text: &str) -> Result<Vec3> {
    let bad = || bad_input_msg(format!("{flag} {text:?}: give three numbers \"x,y,z\""));
    let parts: Vec<f64> =
        text.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match parts[..] {
        [x, y, z] => Ok(Vec3::new(x, y, z)),
        _ => Err(bad()),
    }
}
