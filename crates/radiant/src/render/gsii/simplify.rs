//! The simplified scene (Rushmeier, Patterson & Veerasamy 1993, Fig. 6's
//! Simplifier): the normal surfaces of the detailed scene, in their order
//! and with their materials, then one box per cluster of complex surfaces
//! (six surfaces `simple_<cluster>_<face>`, each with its own diffuse
//! material); isolated complex surfaces are dropped. Emitters keep their
//! surfaces (light sources are never complex).

use super::boxes::{ClusterGeometry, SimpleBox, escape_box, padded, shrunk_box};
use super::classes::{BoxMethod, SimplifyOptions, SurfaceClass, Thresholds, classify};
use super::clusters::{Cluster, find_clusters};
use crate::geom::{Mesh, SurfaceId};
use crate::material::{Material, Rgb};
use crate::render::RenderError;
use crate::scene::{Emitter, NamedMaterial, Scene};

/// Seed of the box rays (fixed: the simplified scene is part of the
/// input of a solution, not of a render's seed).
const BOX_SEED: u64 = 0x6511_b0c5;

/// Names of the box faces, in [`SimpleBox::rho`]'s order.
const FACES: [&str; 6] = ["xm", "xp", "ym", "yp", "zm", "zp"];

/// A cluster and the box that replaces it.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusterBox {
    pub cluster: Cluster,
    pub simple: SimpleBox,
    /// Area-weighted mean diffuse reflectance of the cluster's surfaces.
    pub rho: Rgb,
}

/// A detailed scene's simplification.
#[derive(Clone, Debug)]
pub struct Simplified {
    /// Normal surfaces then the boxes' faces.
    pub scene: Scene,
    pub thresholds: Thresholds,
    /// Class of each surface of the detailed scene (normal or complex).
    pub classes: Vec<SurfaceClass>,
    pub clusters: Vec<ClusterBox>,
    /// Complex surfaces in no box.
    pub dropped: Vec<SurfaceId>,
    /// The detailed surface of each of the simplified scene's first
    /// `normal.len()` surfaces.
    pub normal: Vec<SurfaceId>,
}

/// Simplifies `scene` (classes by Eq. 3, clusters, boxes by the options'
/// method); deterministic.
pub fn simplify(scene: &Scene, options: &SimplifyOptions) -> Result<Simplified, RenderError> {
    options.check()?;
    let thresholds = options.thresholds(scene);
    let classes = classify(scene, thresholds.a_min);
    let (clusters, dropped) = find_clusters(scene, &classes, &thresholds, options.auto_clusters);
    let min_edge = 1e-3 * thresholds.length;
    let boxes: Vec<ClusterBox> = clusters
        .into_iter()
        .enumerate()
        .map(|(k, cluster)| {
            let g = ClusterGeometry::of_surfaces(scene, &cluster.surfaces);
            let bounds = padded(g.bounds(), min_edge);
            let seed = BOX_SEED ^ k as u64;
            let simple = match options.method {
                BoxMethod::Shrunk => shrunk_box(&g, bounds, options.rays, seed),
                BoxMethod::Escape => escape_box(&g, bounds, options.rays, seed),
            };
            ClusterBox { rho: mean_rho(scene, &cluster.surfaces), cluster, simple }
        })
        .collect();
    let (simple_scene, normal) = build(scene, &classes, &boxes)?;
    Ok(Simplified { scene: simple_scene, thresholds, classes, clusters: boxes, dropped, normal })
}

/// Area-weighted mean diffuse reflectance of `surfaces`.
fn mean_rho(scene: &Scene, surfaces: &[SurfaceId]) -> Rgb {
    let all = scene.mesh().surfaces();
    let area: f64 = surfaces.iter().map(|&s| all[s as usize].area).sum();
    let sum = surfaces
        .iter()
        .fold(Rgb::BLACK, |a, &s| a + scene.material_of(s).material.split().weak * all[s as usize].area);
    sum / area.max(f64::MIN_POSITIVE)
}

fn build(
    scene: &Scene,
    classes: &[SurfaceClass],
    boxes: &[ClusterBox],
) -> Result<(Scene, Vec<SurfaceId>), RenderError> {
    let bad = |e: String| RenderError::Prepass(format!("gsii: the simplified scene is invalid: {e}"));
    let surfaces = scene.mesh().surfaces();
    let mut mesh = Mesh::new();
    let mut new_id = vec![None; surfaces.len()];
    let mut normal = Vec::new();
    let mut assign = Vec::new();
    for (s, surface) in surfaces.iter().enumerate() {
        if classes[s] == SurfaceClass::Normal {
            new_id[s] = Some(mesh.add_surface(surface.name.clone()));
            normal.push(s as SurfaceId);
            assign.push(scene.surface_materials()[s]);
        }
    }
    for p in scene.mesh().patches() {
        if let Some(s) = new_id[p.surface as usize] {
            mesh.add_polygon(s, p.polygon.vertices()).map_err(|e| bad(e.to_string()))?;
        }
    }
    let mut materials = scene.materials().to_vec();
    for b in boxes {
        for (k, quad) in b.simple.faces() {
            let s = mesh.add_surface(format!("simple_{}_{}", b.cluster.name, FACES[k]));
            let r = b.simple.rho[k];
            let rho = Rgb::new(r.r.clamp(0.0, 1.0), r.g.clamp(0.0, 1.0), r.b.clamp(0.0, 1.0));
            let material = Material::lambertian(rho).map_err(|e| bad(e.to_string()))?;
            assign.push(materials.len());
            materials.push(NamedMaterial {
                name: format!("simple_{}_{}", b.cluster.name, FACES[k]),
                material,
                spectrum: None,
            });
            mesh.add_polygon(s, &quad).map_err(|e| bad(e.to_string()))?;
        }
    }
    let emitters = scene
        .emitters()
        .iter()
        .filter_map(|e| match e {
            Emitter::Area { surface, radiance, spectrum } => new_id[*surface as usize]
                .map(|s| Emitter::Area { surface: s, radiance: *radiance, spectrum: spectrum.clone() }),
            other => Some(other.clone()),
        })
        .collect();
    let simple =
        Scene::new(mesh, materials, assign, emitters, *scene.camera()).map_err(|e| bad(e.to_string()))?;
    Ok((simple, normal))
}

/// Counts and measures of a simplification, for the user.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SimplifyReport {
    pub length: f64,
    pub r_close: f64,
    pub a_min: f64,
    pub surfaces: usize,
    pub normal_surfaces: usize,
    pub complex_surfaces: usize,
    pub simple_surfaces: usize,
    pub dropped_surfaces: usize,
    pub clusters: Vec<ClusterReport>,
    /// Polygons of the detailed and of the simplified scene.
    pub detailed_polygons: usize,
    pub simplified_polygons: usize,
    pub normal_area: f64,
    pub complex_area: f64,
    pub dropped_area: f64,
}

/// One cluster: its surfaces' area and mean reflectance (luminance), its
/// box's.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ClusterReport {
    pub name: String,
    pub from_group: bool,
    pub surfaces: usize,
    pub area: f64,
    pub rho: f64,
    pub box_area: f64,
    pub box_rho: f64,
}

impl Simplified {
    /// The report of this simplification of `detailed`.
    pub fn report(&self, detailed: &Scene) -> SimplifyReport {
        let surfaces = detailed.mesh().surfaces();
        let count = |c: SurfaceClass| self.classes.iter().filter(|x| **x == c).count();
        let area = |c: SurfaceClass| {
            self.classes.iter().zip(surfaces).filter(|(x, _)| **x == c).map(|(_, s)| s.area).sum::<f64>()
        };
        SimplifyReport {
            length: self.thresholds.length,
            r_close: self.thresholds.r_close,
            a_min: self.thresholds.a_min,
            surfaces: surfaces.len(),
            normal_surfaces: count(SurfaceClass::Normal),
            complex_surfaces: count(SurfaceClass::Complex),
            simple_surfaces: self.scene.mesh().surfaces().len() - self.normal.len(),
            dropped_surfaces: self.dropped.len(),
            clusters: self
                .clusters
                .iter()
                .map(|c| ClusterReport {
                    name: c.cluster.name.clone(),
                    from_group: c.cluster.from_group,
                    surfaces: c.cluster.surfaces.len(),
                    area: c.cluster.area,
                    rho: c.rho.luminance(),
                    box_area: c.simple.area(),
                    box_rho: c.simple.mean_rho().luminance(),
                })
                .collect(),
            detailed_polygons: detailed.mesh().patches().len(),
            simplified_polygons: self.scene.mesh().patches().len(),
            normal_area: area(SurfaceClass::Normal),
            complex_area: area(SurfaceClass::Complex),
            dropped_area: self.dropped.iter().map(|&s| surfaces[s as usize].area).sum(),
        }
    }
}
