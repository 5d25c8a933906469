//! The render scene: surfaces with materials, emitters and a camera.
//!
//! Geometry is a [`Mesh`] of planar one-sided polygons in `f64` (the same
//! surfaces the radiosity solvers use); each surface has one material, named
//! so scene files can refer to it. Emitters are diffuse area emitters
//! (emissive surfaces, front side only), point lights and spot lights.
//! Measured spectra, where a scene has them, are kept beside the RGB values
//! for spectral rendering later.

use super::attributes::VertexAttributes;
use crate::geom::{Mesh, MeshError, SurfaceId, Vec3};
use crate::material::{Material, Rgb, SampledSpectrum};
use crate::render::{Camera, EnvironmentMap};
use std::path::PathBuf;
use thiserror::Error;

/// A material with the name scene files use for it.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedMaterial {
    pub name: String,
    pub material: Material,
    /// The measured reflectance spectrum the RGB values came from, if any.
    pub spectrum: Option<SampledSpectrum>,
}

/// A light source.
#[derive(Clone, Debug, PartialEq)]
pub enum Emitter {
    /// Uniform diffuse emission from the front of every polygon of a
    /// surface: radiance `L_e` in W/(m^2 sr) per band.
    Area { surface: SurfaceId, radiance: Rgb, spectrum: Option<SampledSpectrum> },
    /// An isotropic point source of radiant intensity `I` (W/sr per band);
    /// irradiance at distance `d` is `I cos / d^2`.
    Point { position: Vec3, intensity: Rgb },
    /// A point source emitting `I` (W/sr) inside a cone around `direction`:
    /// full intensity within `falloff_start_deg` of the axis, zero beyond
    /// `cone_angle_deg`, a smoothstep in the cosine between (pbrt-v4's spot
    /// light).
    Spot { position: Vec3, direction: Vec3, intensity: Rgb, cone_angle_deg: f64, falloff_start_deg: f64 },
    /// Uniform radiance `L` (W/(m^2 sr) per band) arriving from every
    /// direction the scene does not block (Mitsuba's `constant`).
    Constant { radiance: Rgb },
    /// Radiance arriving from an equirectangular map at infinity
    /// (Mitsuba's `envmap`).
    Environment { map: EnvironmentMap },
    /// Parallel light travelling along `direction`, of irradiance `E`
    /// (W/m^2 per band) on a surface facing it (Mitsuba's `directional`,
    /// glTF's directional lights).
    Directional { direction: Vec3, irradiance: Rgb },
}

/// Radiance of the default environment that lights a scene without
/// emitters (W/(m^2 sr) per band): a white sky, so a diffuse surface of
/// albedo `rho` open to all of it shows radiance `rho`.
pub const DEFAULT_LIGHT_RADIANCE: f64 = 1.0;

/// Why a scene is inconsistent.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SceneError {
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error("{surfaces} surfaces but {materials} material assignments")]
    MaterialCount { surfaces: usize, materials: usize },
    #[error("surface {surface:?} uses material index {index}, but there are {count} materials")]
    MaterialIndex { surface: String, index: usize, count: usize },
    #[error(
        "unknown built-in scene {0:?} (known: cornell-box, cornell-box-mitsuba, pmm-room, pmm-spot-wall, pmm-mirror-caustic, pmm-window-spot, office, office-bright)"
    )]
    UnknownBuiltin(String),
    #[error("emitter {index}: {message}")]
    Emitter { index: usize, message: String },
    #[error("{0}")]
    Attributes(String),
}

/// Everything an integrator needs; see [`Scene::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    mesh: Mesh,
    materials: Vec<NamedMaterial>,
    surface_materials: Vec<usize>,
    emitters: Vec<Emitter>,
    camera: Camera,
    attributes: VertexAttributes,
}

impl Scene {
    /// Checks and builds a scene: `surface_materials[s]` is the index into
    /// `materials` of surface `s`'s material.
    pub fn new(
        mesh: Mesh,
        materials: Vec<NamedMaterial>,
        surface_materials: Vec<usize>,
        emitters: Vec<Emitter>,
        camera: Camera,
    ) -> Result<Scene, SceneError> {
        mesh.validate()?;
        let surfaces = mesh.surfaces();
        if surfaces.len() != surface_materials.len() {
            return Err(SceneError::MaterialCount {
                surfaces: surfaces.len(),
                materials: surface_materials.len(),
            });
        }
        if let Some((s, &index)) = surface_materials.iter().enumerate().find(|(_, m)| **m >= materials.len())
        {
            let surface = surfaces[s].name.clone();
            return Err(SceneError::MaterialIndex { surface, index, count: materials.len() });
        }
        for (index, e) in emitters.iter().enumerate() {
            check_emitter(e, surfaces.len()).map_err(|message| SceneError::Emitter { index, message })?;
        }
        Ok(Scene {
            mesh,
            materials,
            surface_materials,
            emitters,
            camera,
            attributes: VertexAttributes::new(),
        })
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    pub fn materials(&self) -> &[NamedMaterial] {
        &self.materials
    }

    /// The material index of each surface.
    pub fn surface_materials(&self) -> &[usize] {
        &self.surface_materials
    }

    /// The material of surface `s`.
    pub fn material_of(&self, s: SurfaceId) -> &NamedMaterial {
        &self.materials[self.surface_materials[s as usize]]
    }

    pub fn emitters(&self) -> &[Emitter] {
        &self.emitters
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The same scene with shading normals and texture coordinates at the
    /// corners of its patches (checked against the mesh).
    pub fn with_vertex_attributes(mut self, mut attributes: VertexAttributes) -> Result<Scene, SceneError> {
        attributes.check(self.mesh.patches().len()).map_err(SceneError::Attributes)?;
        attributes.pad_to(self.mesh.patches().len());
        self.attributes = attributes;
        Ok(self)
    }

    /// Shading normals and texture coordinates per patch corner (empty
    /// when the loader had none).
    pub fn vertex_attributes(&self) -> &VertexAttributes {
        &self.attributes
    }

    /// True when something in the scene emits light.
    pub fn has_emitters(&self) -> bool {
        !self.emitters.is_empty()
    }

    /// The scene, lit by a uniform white environment
    /// ([`DEFAULT_LIGHT_RADIANCE`]) when it has no emitters, and the
    /// warning to give the user then (the CLI's `--no-default-light`
    /// turns it off).
    pub fn with_default_light(mut self) -> (Scene, Option<String>) {
        if self.has_emitters() {
            return (self, None);
        }
        self.emitters.push(Emitter::Constant { radiance: Rgb::splat(DEFAULT_LIGHT_RADIANCE) });
        let warning = "the scene has no emitters: it is lit by a uniform white environment \
            (radiance 1 W/(m² sr) from every direction); pass --no-default-light to render it unlit";
        (self, Some(warning.to_string()))
    }

    /// The same scene seen through another camera (e.g. another size).
    pub fn with_camera(mut self, camera: Camera) -> Scene {
        self.camera = camera;
        self
    }
}

fn check_emitter(e: &Emitter, surfaces: usize) -> Result<(), String> {
    let check_rgb = |what: &str, c: Rgb| {
        if c.is_finite() && c.min_component() >= 0.0 {
            Ok(())
        } else {
            Err(format!("{what} {c:?} must be finite and >= 0"))
        }
    };
    match e {
        Emitter::Area { surface, radiance, .. } => {
            if *surface as usize >= surfaces {
                return Err(format!("surface index {surface} out of range ({surfaces} surfaces)"));
            }
            check_rgb("radiance", *radiance)
        }
        Emitter::Point { position, intensity } => {
            if !position.is_finite() {
                return Err("position is not finite".into());
            }
            check_rgb("intensity", *intensity)
        }
        Emitter::Spot { position, direction, intensity, cone_angle_deg, falloff_start_deg } => {
            if !position.is_finite() || !direction.is_finite() || direction.length() == 0.0 {
                return Err("position and direction must be finite, direction non-zero".into());
            }
            if !(*cone_angle_deg > 0.0 && *cone_angle_deg <= 90.0) {
                return Err(format!("cone angle must be in (0, 90] degrees, got {cone_angle_deg}"));
            }
            if !(*falloff_start_deg >= 0.0 && falloff_start_deg <= cone_angle_deg) {
                return Err(format!("falloff start must be in [0, cone angle], got {falloff_start_deg}"));
            }
            check_rgb("intensity", *intensity)
        }
        Emitter::Constant { radiance } => check_rgb("radiance", *radiance),
        Emitter::Environment { .. } => Ok(()),
        Emitter::Directional { direction, irradiance } => {
            if !direction.is_finite() || direction.length() == 0.0 {
                return Err("the direction must be finite and non-zero".into());
            }
            check_rgb("irradiance", *irradiance)
        }
    }
}

/// Why a scene file (radiant TOML, Mitsuba XML) could not be read: the
/// file itself, or a problem at a line of it.
#[derive(Debug, Error)]
pub enum SceneFileError {
    #[error("{}: {source}", file.display())]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: {message}", file.display())]
    Invalid { file: PathBuf, line: usize, message: String },
}
