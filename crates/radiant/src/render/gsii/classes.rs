//! Surface classes of geometric simplification for indirect illumination
//! (Rushmeier, Patterson & Veerasamy 1993, section 3.2).
//!
//! A surface A_j seen from a point at distance at least `r` subtends a
//! solid angle of at most `A_j / r²`. Indirect rays see the detailed scene
//! within the floating radius `r_close = α L` and the simplified scene
//! beyond, so a surface is negligible for them when `A_j / r_close²` is a
//! fraction β of the hemisphere's 2π: surfaces of area below
//! `A_min = 2π β α² L²` (their Eq. 3) are *complex* (used only in the final
//! rendering), the others *normal*; clusters of complex surfaces are
//! replaced by *simple* boxes. `L` is the scene's characteristic length
//! (for a room, its mean dimension).

use crate::render::RenderError;
use crate::scene::{Emitter, Scene};
use std::f64::consts::PI;

/// Which geometry a surface belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SurfaceClass {
    /// Large enough for the radiosity solution and the final rendering.
    Normal,
    /// Smaller than `A_min`: final rendering only.
    Complex,
    /// A replacement box face: radiosity solution only.
    Simple,
}

/// The user's level of detail α and accuracy β, and the characteristic
/// length `L` (`None`: [`characteristic_length`] of the scene).
///
/// The paper gives no values of α and β; the defaults here are α = 0.1
/// (`r_close` a tenth of the room) and β = 0.01 (a complex surface at
/// `r_close` subtends at most 1 % of the hemisphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplifyOptions {
    pub alpha: f64,
    pub beta: f64,
    pub length: Option<f64>,
    /// Axis-parallel rays per box face (method 2) or points x directions
    /// per face (method 1).
    pub rays: u32,
    /// How cluster boxes are made.
    pub method: BoxMethod,
    /// Whether complex surfaces outside the scene's groups are clustered
    /// automatically (else each is an isolated small surface, dropped).
    pub auto_clusters: bool,
}

/// The paper's two replacement boxes (section 3.2, Figs. 4 and 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxMethod {
    /// The bounding box, each face's reflectance the fraction of energy
    /// of random rays entering it that comes out again (too bright: rays
    /// passing through count as reflected).
    Escape,
    /// The bounding box shrunk by the fraction of axis-parallel rays that
    /// hit the cluster, each face's reflectance the mean reflectance hit.
    Shrunk,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            alpha: 0.1,
            beta: 0.01,
            length: None,
            rays: 4096,
            method: BoxMethod::Shrunk,
            auto_clusters: true,
        }
    }
}

/// `r_close` and `A_min` of Eq. 3 for a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Characteristic length `L`.
    pub length: f64,
    /// `r_close = α L`.
    pub r_close: f64,
    /// `A_min = 2π β α² L²`.
    pub a_min: f64,
}

impl SimplifyOptions {
    /// Checks α, β, `L` and the ray count.
    pub fn check(&self) -> Result<(), RenderError> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !(positive(self.alpha) && self.beta > 0.0 && self.beta < 1.0) {
            return Err(RenderError::Settings(format!(
                "gsii: alpha must be positive and beta in (0, 1), got alpha {} beta {}",
                self.alpha, self.beta
            )));
        }
        if self.length.is_some_and(|l| !positive(l)) {
            return Err(RenderError::Settings(format!(
                "gsii: the characteristic length must be positive, got {:?}",
                self.length
            )));
        }
        if self.rays == 0 {
            return Err(RenderError::Settings("gsii: at least one ray per box face".into()));
        }
        Ok(())
    }

    /// Eq. 3 for `scene`.
    pub fn thresholds(&self, scene: &Scene) -> Thresholds {
        let length = self.length.unwrap_or_else(|| characteristic_length(scene));
        eq3(self.alpha, self.beta, length)
    }

    /// The settings as stable text (for render keys).
    pub fn key(&self) -> String {
        format!(
            "alpha {} beta {} length {:?} rays {} method {:?} auto {}",
            self.alpha, self.beta, self.length, self.rays, self.method, self.auto_clusters
        )
    }
}

/// Eq. 3: `r_close = α L`, `A_min = 2π β α² L²`.
pub fn eq3(alpha: f64, beta: f64, length: f64) -> Thresholds {
    let r_close = alpha * length;
    Thresholds { length, r_close, a_min: 2.0 * PI * beta * r_close * r_close }
}

/// The mean of the scene's bounding box dimensions ("in an indoor scene
/// ... the average dimension in a room").
pub fn characteristic_length(scene: &Scene) -> f64 {
    let e = scene.mesh().bounds().extent();
    (e.x + e.y + e.z) / 3.0
}

/// Normal or complex for each surface of `scene`: complex when its area
/// is below `a_min` and it emits no light (light sources stay normal, as
/// the multi-pass method's reclassification keeps every other surface's
/// radiance small beside theirs).
pub fn classify(scene: &Scene, a_min: f64) -> Vec<SurfaceClass> {
    let mut emits = vec![false; scene.mesh().surfaces().len()];
    for e in scene.emitters() {
        if let Emitter::Area { surface, .. } = e {
            emits[*surface as usize] = true;
        }
    }
    scene
        .mesh()
        .surfaces()
        .iter()
        .zip(&emits)
        .map(|(s, &e)| if !e && s.area < a_min { SurfaceClass::Complex } else { SurfaceClass::Normal })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq3_solid_angle_at_r_close_is_beta_of_the_hemisphere() {
        let t = eq3(0.1, 0.01, 3.0);
        assert!((t.r_close - 0.3).abs() < 1e-15);
        assert!((t.a_min / (t.r_close * t.r_close) - 2.0 * PI * 0.01).abs() < 1e-12);
    }

    #[test]
    fn cornell_box_walls_are_normal_and_lights_never_complex() {
        let scene = crate::scene::builtin_scene("cornell-box").unwrap();
        let t = SimplifyOptions::default().thresholds(&scene);
        assert!(classify(&scene, t.a_min).iter().all(|c| *c == SurfaceClass::Normal));
        // With A_min above every surface, only the light stays normal.
        let classes = classify(&scene, f64::INFINITY);
        assert_eq!(classes.iter().filter(|c| **c == SurfaceClass::Normal).count(), 1);
    }

    #[test]
    fn bad_options_are_refused() {
        let bad = |o: SimplifyOptions| o.check().is_err();
        let d = SimplifyOptions::default();
        assert!(bad(SimplifyOptions { alpha: 0.0, ..d }));
        assert!(bad(SimplifyOptions { beta: 1.0, ..d }));
        assert!(bad(SimplifyOptions { length: Some(f64::NAN), ..d }));
        assert!(bad(SimplifyOptions { rays: 0, ..d }));
        assert!(d.check().is_ok());
    }
}
