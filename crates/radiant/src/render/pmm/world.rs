//! The multi-pass method's view of a scene: the radiosity system (patches
//! and elements) and the same elements as ray-tracing triangles, so one
//! ray cast finds both the material and the radiosity element at a hit,
//! and element values interpolate over each triangle (Gouraud, the vertex
//! value being the area-weighted mean of the elements around the vertex,
//! Cohen & Greenberg 1985).

use crate::accel::Bvh;
use crate::geom::Vec3;
use crate::io::CellMesh;
use crate::material::{Lambertian, Material, Phong, Rgb, Ward};
use crate::radiosity::{DiffuseOptics, RadiosityScene, RadiositySettings};
use crate::render::RenderScene;
use crate::render::integrator::RenderError;
use crate::scene::Scene;

/// The element-level scene.
pub(crate) struct World {
    pub system: RadiosityScene,
    /// Ray-tracing triangles of the elements, in element order (the
    /// triangles' `patch` is the element index).
    pub scene: RenderScene,
    pub bvh: Bvh,
    /// The element cells, welded per surface, for vertex averages.
    cells: CellMesh,
    /// Radiosity patch -> polygon of the scene's mesh it was cut from.
    pub polygon_of_patch: Vec<u32>,
    /// The scene's polygons (caustic maps live on them).
    pub polygons: Vec<crate::geom::Patch>,
    /// Material index of each surface.
    pub surface_material: Vec<usize>,
    /// Whether any material has a specular-like part.
    pub specular: bool,
    pub warnings: Vec<String>,
}

impl World {
    pub fn new(scene: &Scene, settings: &RadiositySettings) -> Result<World, RenderError> {
        let optics = DiffuseOptics::of(scene);
        let (patches, polygon_of_patch) = scene.mesh().subdivided_with_parents(settings.patches);
        let system = RadiosityScene::new(patches, settings.elements, &optics.reflectance, &optics.emission)
            .map_err(|e| RenderError::Prepass(e.to_string()))?;
        World::with_system(scene, system, polygon_of_patch)
    }

    /// The world of `scene` on a radiosity system made elsewhere (an
    /// animation frame's): `polygon_of_patch` names the polygon of
    /// `scene`'s mesh each of its patches was cut from.
    pub fn with_system(
        scene: &Scene,
        system: RadiosityScene,
        polygon_of_patch: Vec<u32>,
    ) -> Result<World, RenderError> {
        let polygons = scene.mesh().patches().len();
        if polygon_of_patch.len() != system.patches().patches().len()
            || polygon_of_patch.iter().any(|&k| k as usize >= polygons)
        {
            return Err(RenderError::Prepass("the radiosity system was not cut from this scene".into()));
        }
        let rs = element_scene(scene, &system)?;
        let bvh = Bvh::new(rs.triangles());
        let specular = rs.materials().iter().any(|m| !m.split().strong.is_black());
        let cells = CellMesh::welded(system.elements());
        Ok(World {
            system,
            scene: rs,
            bvh,
            cells,
            polygon_of_patch,
            polygons: scene.mesh().patches().to_vec(),
            surface_material: scene.surface_materials().to_vec(),
            specular,
            warnings: Vec::new(),
        })
    }

    /// The element a triangle belongs to.
    pub fn element(&self, triangle: u32) -> usize {
        self.scene.triangle(triangle).patch as usize
    }

    /// The scene polygon an element was cut from.
    pub fn polygon_of_element(&self, element: usize) -> usize {
        self.polygon_of_patch[self.system.patch_of(element)] as usize
    }

    /// Per ray-tracing triangle, the corner values of a per-element
    /// quantity (`values`: RGB per element, element-major), averaged to
    /// the welded vertices.
    pub fn corners(&self, values: &[f64]) -> Vec<[Rgb; 3]> {
        corner_table(&self.cells, values)
    }
}

/// The elements of `system` as ray-tracing triangles (in element order,
/// each triangle's `patch` its element) with `scene`'s materials,
/// emitters and camera.
pub(crate) fn element_scene(scene: &Scene, system: &RadiosityScene) -> Result<RenderScene, RenderError> {
    let elements = Scene::new(
        system.elements().clone(),
        scene.materials().to_vec(),
        scene.surface_materials().to_vec(),
        scene.emitters().to_vec(),
        *scene.camera(),
    )
    .map_err(|e| RenderError::Prepass(e.to_string()))?;
    Ok(RenderScene::new(&elements))
}

/// Per triangle of the fanned `cells` (the order of [`element_scene`]'s
/// triangles), the corner values of a per-cell quantity (`values`: RGB
/// per cell, cell-major), averaged to the welded vertices.
pub(crate) fn corner_table(cells: &CellMesh, values: &[f64]) -> Vec<[Rgb; 3]> {
    let points = cells.point_average(values, 3);
    let at =
        |p: u32| Rgb::new(points[p as usize * 3], points[p as usize * 3 + 1], points[p as usize * 3 + 2]);
    cells
        .cells
        .iter()
        .flat_map(|c| (1..c.len().saturating_sub(1)).map(move |k| [at(c[0]), at(c[k]), at(c[k + 1])]))
        .collect()
}

/// A per-triangle corner table read at a hit's barycentric coordinates.
pub(crate) fn interpolate(table: &[[Rgb; 3]], triangle: u32, uv: [f32; 2]) -> Rgb {
    let [a, b, c] = table[triangle as usize];
    let (u, v) = (uv[0] as f64, uv[1] as f64);
    a * (1.0 - u - v) + b * u + c * v
}

/// The diffuse-like part of a material (Chen et al. 1991 eq. 5's ρ_l):
/// a Lambertian lobe of the weak reflectance.
pub(crate) fn weak_part(m: &Material) -> Option<Material> {
    let weak = m.split().weak;
    (!weak.is_black()).then_some(Material::Lambertian(Lambertian { reflectance: weak }))
}

/// The specular-like part (ρ_h): the material without its diffuse lobe.
pub(crate) fn strong_part(m: &Material) -> Option<Material> {
    let part = match m {
        Material::Lambertian(_) => return None,
        Material::Mirror(_)
        | Material::Dielectric(_)
        | Material::Conductor(_)
        | Material::RoughDielectric(_)
        | Material::ThinDielectric(_) => m.clone(),
        Material::Plastic(p) => Material::Plastic(p.with_diffuse(Rgb::BLACK)),
        Material::Textured(t) => return strong_part(&t.base),
        // Composites: the strong part of each part (a black Lambertian
        // where a part has none); a mask's pass-through stays.
        Material::TwoSided(t) => Material::TwoSided(Box::new(crate::material::TwoSided {
            front: strong_or_black(&t.front),
            back: strong_or_black(&t.back),
        })),
        Material::Blend(b) => Material::Blend(Box::new(crate::material::Blend {
            weight: b.weight,
            a: strong_or_black(&b.a),
            b: strong_or_black(&b.b),
        })),
        Material::Mask(k) => Material::Mask(Box::new(crate::material::Mask {
            opacity: k.opacity,
            inner: strong_or_black(&k.inner),
        })),
        Material::Phong(p) => Material::Phong(Phong::new(Rgb::BLACK, p.ks(), p.exponent()).ok()?),
        Material::Ward(w) => {
            let (ax, ay) = w.alpha();
            Material::Ward(Ward::new(Rgb::BLACK, w.rho_s(), ax, ay).ok()?)
        }
        // Its specular reflectance is 1 - rho_D - epsilon: moving rho_D into
        // epsilon keeps the lobe and removes the diffuse part.
        Material::SandfordRobertson(sr) => Material::SandfordRobertson(
            crate::material::SandfordRobertson::new(Rgb::BLACK, sr.epsilon() + sr.rho_d(), sr.b(), sr.e())
                .ok()?,
        ),
    };
    (!m.split().strong.is_black()).then_some(part)
}

fn strong_or_black(m: &Material) -> Material {
    strong_part(m).unwrap_or(Material::Lambertian(Lambertian { reflectance: Rgb::BLACK }))
}

/// The mean (luminance) reflectances of the two parts, `(ρ_l,ave,
/// ρ_h,ave)` of Chen et al. 1991 eq. 11.
pub(crate) fn part_weights(m: &Material) -> (f64, f64) {
    let s = m.split();
    (s.weak.luminance().max(0.0), s.strong.luminance().max(0.0))
}

/// A uniform point on polygon `vertices` (a convex fan) from `u`.
pub(crate) fn point_on(vertices: &[Vec3], u: [f64; 2]) -> Vec3 {
    let fans: Vec<f64> = (1..vertices.len() - 1)
        .map(|k| 0.5 * (vertices[k] - vertices[0]).cross(vertices[k + 1] - vertices[0]).length())
        .collect();
    let total: f64 = fans.iter().sum();
    let mut pick = u[0] * total;
    let mut k = 0;
    while k + 1 < fans.len() && pick >= fans[k] {
        pick -= fans[k];
        k += 1;
    }
    let u0 = (pick / fans[k].max(1e-300)).clamp(0.0, 1.0);
    let su = u0.sqrt();
    let (a, b) = ((1.0 - u[1]) * su, u[1] * su);
    vertices[0] + a * (vertices[k + 1] - vertices[0]) + b * (vertices[k + 2] - vertices[0])
}
