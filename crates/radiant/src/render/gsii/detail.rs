//! The detailed scene of a GSII render beside the simplified world, and
//! the ray caster of the floating radius (Rushmeier, Patterson &
//! Veerasamy 1993, section 4.3 and Fig. 3).
//!
//! The detailed render scene holds the complex surfaces' triangles first
//! and then the world's element triangles in the world's order, so a
//! triangle `t >= offset` is world triangle `t - offset` and every
//! per-triangle radiosity table of the multi-pass method applies to it.
//! Its BVH covers the complex triangles and the world's normal ones (not
//! the boxes). [`Segments`] casts:
//! - view, specular and shadow rays in the detailed geometry;
//! - an indirect ray in the detailed geometry up to `r_close`, and beyond
//!   (when nothing was hit) in the simplified world, whose triangles are
//!   reported as `t + offset`; the faces of a box are invisible from
//!   inside it (a point among a cluster's surfaces sees the world beyond
//!   the box it is in);
//! - after a hit in the simplified world, the rest of the path there.

use super::simplify::Simplified;
use crate::accel::{Bvh, Hit, Ray, RayCaster};
use crate::geom::Mesh;
use crate::render::RenderError;
use crate::render::RenderScene;
use crate::render::gsii::SurfaceClass;
use crate::render::pmm::world::World;
use crate::scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// The detailed geometry of a GSII render.
pub(crate) struct Detail {
    pub scene: RenderScene,
    /// Complex and normal triangles.
    pub bvh: Bvh,
    /// Complex triangles (the world's come after them).
    pub offset: u32,
    pub r_close: f64,
    /// The first world triangle of a box face.
    simple_from: u32,
    /// Front normal of each world triangle (for the inside of boxes).
    world_normals: Vec<crate::accel::Vec3f>,
}

impl Detail {
    pub fn new(
        detailed: &Scene,
        simplified: &Simplified,
        world: &World,
        r_close: f64,
    ) -> Result<Detail, RenderError> {
        let bad = |e: String| RenderError::Prepass(format!("gsii: the detailed scene is invalid: {e}"));
        let elements = world.system.elements();
        let mut mesh = Mesh::new();
        for s in elements.surfaces() {
            mesh.add_surface(s.name.clone());
        }
        let mut assign = simplified.scene.surface_materials().to_vec();
        let mut complex = vec![None; detailed.mesh().surfaces().len()];
        for (s, class) in simplified.classes.iter().enumerate() {
            if *class == SurfaceClass::Complex {
                complex[s] = Some(mesh.add_surface(detailed.mesh().surfaces()[s].name.clone()));
                assign.push(detailed.surface_materials()[s]);
            }
        }
        for p in detailed.mesh().patches() {
            if let Some(s) = complex[p.surface as usize] {
                mesh.add_polygon(s, p.polygon.vertices()).map_err(|e| bad(e.to_string()))?;
            }
        }
        for p in elements.patches() {
            mesh.add_polygon(p.surface, p.polygon.vertices()).map_err(|e| bad(e.to_string()))?;
        }
        let scene = Scene::new(
            mesh,
            simplified.scene.materials().to_vec(),
            assign,
            simplified.scene.emitters().to_vec(),
            *detailed.camera(),
        )
        .map_err(|e| bad(e.to_string()))?;
        let scene = RenderScene::new(&scene);
        let world_triangles = world.scene.triangles().len();
        let offset = (scene.triangles().len() - world_triangles) as u32;
        let normal_surfaces = simplified.normal.len() as u32;
        let simple_from = (0..world_triangles as u32)
            .find(|&t| world.scene.triangle(t).surface >= normal_surfaces)
            .unwrap_or(world_triangles as u32);
        let bvh = Bvh::new(&scene.triangles()[..(offset + simple_from) as usize]);
        let world_normals =
            (0..world_triangles as u32).map(|t| world.scene.triangle(t).normal.as_vec3()).collect();
        Ok(Detail { scene, bvh, offset, r_close, simple_from, world_normals })
    }

    /// A caster for one camera sample.
    pub fn segments<'a>(&'a self, world: &'a Bvh) -> Segments<'a> {
        Segments {
            detail: self,
            world,
            mode: AtomicU8::new(Mode::Eye as u8),
            far: AtomicBool::new(false),
            after_nee: AtomicBool::new(false),
        }
    }
}

/// What the next ray of a path is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Mode {
    /// View and specular rays from the eye: detailed.
    Eye = 0,
    /// An indirect ray: detailed within `r_close`, simplified beyond.
    Indirect = 1,
    /// After a hit beyond `r_close`: simplified.
    Far = 2,
}

/// The ray caster of one GSII camera sample (a path's state in atomics,
/// as a caster must be `Sync`; each sample has its own).
pub(crate) struct Segments<'a> {
    detail: &'a Detail,
    world: &'a Bvh,
    mode: AtomicU8,
    far: AtomicBool,
    after_nee: AtomicBool,
}

impl Segments<'_> {
    pub fn set(&self, mode: Mode) {
        self.mode.store(mode as u8, Ordering::Relaxed);
    }

    /// True when the last hit was in the simplified world.
    pub fn last_far(&self) -> bool {
        self.far.load(Ordering::Relaxed)
    }

    /// Whether the vertex before the next one estimated the sources'
    /// direct light by next-event estimation.
    pub fn set_after_nee(&self, yes: bool) {
        self.after_nee.store(yes, Ordering::Relaxed);
    }

    pub fn after_nee(&self) -> bool {
        self.after_nee.load(Ordering::Relaxed)
    }

    pub fn offset(&self) -> u32 {
        self.detail.offset
    }

    fn near(&self, ray: &Ray) -> Option<Hit> {
        self.far.store(false, Ordering::Relaxed);
        self.detail.bvh.intersect(ray)
    }

    /// The closest hit in the simplified world, looking through box faces
    /// from inside.
    fn beyond(&self, ray: &Ray) -> Option<Hit> {
        self.far.store(true, Ordering::Relaxed);
        let mut ray = *ray;
        for _ in 0..8 {
            let h = self.world.intersect(&ray)?;
            let inside_box = h.triangle >= self.detail.simple_from
                && ray.direction.dot(self.detail.world_normals[h.triangle as usize]) > 0.0;
            if !inside_box {
                return Some(Hit { triangle: h.triangle + self.detail.offset, ..h });
            }
            ray.t_min = h.t * (1.0 + 1e-6) + 1e-7;
        }
        None
    }
}

impl RayCaster for Segments<'_> {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        match self.mode.load(Ordering::Relaxed) {
            0 => self.near(ray),
            1 => {
                let t_close = (self.detail.r_close / f64::from(ray.direction.length())) as f32;
                let near = Ray { t_max: ray.t_max.min(t_close), ..*ray };
                self.near(&near).or_else(|| self.beyond(&Ray { t_min: ray.t_min.max(t_close), ..*ray }))
            }
            _ => self.beyond(ray),
        }
    }

    /// Shadow rays see the detailed scene.
    fn occluded(&self, ray: &Ray) -> bool {
        self.detail.bvh.occluded(ray)
    }
}
