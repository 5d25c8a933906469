//! A scene at a time: its animation applied to the render scene (for
//! images and from-scratch solves) and to a radiosity system (for the
//! progressive update, which needs the same patches and elements in every
//! frame).
//!
//! The radiosity system of a frame is the rest system's patches and
//! elements moved by their surface's transform, never subdivided again:
//! element e is the same piece of the same surface in every frame, which
//! is what lets a progressive update carry a solution from frame to frame
//! and a temporal filter follow an element (motion compensation).

use super::motion::Animation;
use crate::geom::{Mesh, MeshError, Polygon, Subdivision, Vec3};
use crate::radiosity::{Element, RadiosityScene, SceneError};
use crate::render::Camera;
use crate::scene::{Emitter, Scene};
use glam::DAffine3;
use thiserror::Error;

/// Why a scene cannot be put in its pose at some time.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PoseError {
    #[error(
        "at t = {time} s the animation of surface {surface:?} mirrors or flattens it (determinant {det:e})"
    )]
    Mirrors { time: f64, surface: String, det: f64 },
    #[error("at t = {time} s: {source}")]
    Mesh {
        time: f64,
        #[source]
        source: MeshError,
    },
    #[error("at t = {time} s: {source}")]
    System {
        time: f64,
        #[source]
        source: SceneError,
    },
    #[error("at t = {time} s the camera: {message}")]
    Camera { time: f64, message: String },
    #[error("at t = {time} s: {message}")]
    Scene { time: f64, message: String },
}

/// A render scene (its rest pose) and what moves in it.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimatedScene {
    pub scene: Scene,
    pub animation: Animation,
}

/// Per-surface transforms at `time`, checked to keep fronts (positive
/// determinant).
fn checked_transforms(
    animation: &Animation,
    mesh: &Mesh,
    time: f64,
) -> Result<Vec<Option<DAffine3>>, PoseError> {
    let transforms = animation.surface_transforms(mesh.surfaces().len(), time);
    for (s, m) in transforms.iter().enumerate() {
        if let Some(m) = m {
            let det = m.matrix3.determinant();
            if !(det > 0.0 && det.is_finite()) {
                return Err(PoseError::Mirrors { time, surface: mesh.surfaces()[s].name.clone(), det });
            }
        }
    }
    Ok(transforms)
}

/// `mesh` with the polygons of each surface moved by its transform.
fn moved_mesh(mesh: &Mesh, transforms: &[Option<DAffine3>], time: f64) -> Result<Mesh, PoseError> {
    let mut out = Mesh::new();
    for s in mesh.surfaces() {
        out.add_surface(s.name.clone());
    }
    for p in mesh.patches() {
        let vertices = moved(&p.polygon, transforms[p.surface as usize]);
        out.add_polygon(p.surface, &vertices).map_err(|source| PoseError::Mesh { time, source })?;
    }
    Ok(out)
}

fn moved(polygon: &Polygon, transform: Option<DAffine3>) -> Vec<Vec3> {
    match transform {
        Some(m) => polygon.vertices().iter().map(|v| m.transform_point3(*v)).collect(),
        None => polygon.vertices().to_vec(),
    }
}

impl AnimatedScene {
    /// A scene that does not move.
    pub fn still(scene: Scene) -> AnimatedScene {
        AnimatedScene { scene, animation: Animation::default() }
    }

    /// The render scene at `time` (s).
    pub fn at(&self, time: f64) -> Result<Scene, PoseError> {
        let scene = &self.scene;
        let transforms = checked_transforms(&self.animation, scene.mesh(), time)?;
        let mesh = moved_mesh(scene.mesh(), &transforms, time)?;
        let emitters = (0..scene.emitters().len()).map(|k| self.emitter_at(k, time)).collect();
        let camera = self.camera_at(time)?;
        Scene::new(mesh, scene.materials().to_vec(), scene.surface_materials().to_vec(), emitters, camera)
            .map_err(|e| PoseError::Scene { time, message: e.to_string() })
    }

    /// The camera at `time`: eye and target moved as points, up as a
    /// direction.
    pub fn camera_at(&self, time: f64) -> Result<Camera, PoseError> {
        let c = *self.scene.camera();
        let Some(m) = self.animation.camera_transform(time) else { return Ok(c) };
        Camera::new(
            m.transform_point3(c.eye()),
            m.transform_point3(c.target()),
            m.transform_vector3(c.up()),
            c.fov_deg(),
            c.fov_axis(),
            c.width(),
            c.height(),
        )
        .map_err(|e| PoseError::Camera { time, message: e.to_string() })
    }

    /// Emitter `k` at `time`: a point or spot light moved by its motion
    /// (an area emitter moves with its surface).
    fn emitter_at(&self, k: usize, time: f64) -> Emitter {
        let e = self.scene.emitters()[k].clone();
        let Some(m) = self.animation.emitter_transform(k, time) else { return e };
        match e {
            Emitter::Point { position, intensity } => {
                Emitter::Point { position: m.transform_point3(position), intensity }
            }
            Emitter::Spot { position, direction, intensity, cone_angle_deg, falloff_start_deg } => {
                Emitter::Spot {
                    position: m.transform_point3(position),
                    direction: m.transform_vector3(direction).normalize_or_zero(),
                    intensity,
                    cone_angle_deg,
                    falloff_start_deg,
                }
            }
            area => area,
        }
    }
}

/// The radiosity system of an animated scene in any frame: the rest
/// system's patches and elements moved (module docs).
#[derive(Clone, Debug)]
pub struct PosedSystem {
    rest: RadiosityScene,
    elements: Subdivision,
    reflectance: Vec<Vec<f64>>,
    emission: Vec<Vec<f64>>,
}

impl PosedSystem {
    /// The rest system: `patches` is the rest scene's patch mesh, split
    /// into elements by `elements`; optics per surface and band.
    pub fn new(
        patches: Mesh,
        elements: Subdivision,
        reflectance: Vec<Vec<f64>>,
        emission: Vec<Vec<f64>>,
    ) -> Result<PosedSystem, SceneError> {
        let rest = RadiosityScene::new(patches, elements, &reflectance, &emission)?;
        Ok(PosedSystem { rest, elements, reflectance, emission })
    }

    /// The system at rest.
    pub fn rest(&self) -> &RadiosityScene {
        &self.rest
    }

    /// The system at `time` (s): each moving surface's patches and
    /// elements moved by its transform.
    pub fn at(&self, animation: &Animation, time: f64) -> Result<RadiosityScene, PoseError> {
        let transforms = checked_transforms(animation, self.rest.patches(), time)?;
        let patches = moved_mesh(self.rest.patches(), &transforms, time)?;
        let system = RadiosityScene::new(patches, self.elements, &self.reflectance, &self.emission)
            .map_err(|source| PoseError::System { time, source })?;
        let elements: Vec<Element> = (0..self.rest.elements().patches().len())
            .map(|e| {
                let rest = self.rest.element(e);
                let surface = self.rest.elements().patches()[e].surface as usize;
                let vertices = moved(&rest.polygon, transforms[surface]);
                let polygon = Polygon::new(&vertices).map_err(|source| PoseError::Mesh {
                    time,
                    source: MeshError::Polygon {
                        surface: self.rest.patches().surfaces()[surface].name.clone(),
                        source,
                    },
                })?;
                Ok(Element { polygon, ..rest })
            })
            .collect::<Result<_, PoseError>>()?;
        system.with_elements(&elements).map_err(|source| PoseError::System { time, source })
    }
}
