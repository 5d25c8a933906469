//! The radiosity system: patches that shoot, the elements they are split
//! into that receive, and per-band reflectance and emission.

use crate::formfactor::FormFactorRow;
use crate::geom::{Mesh, MeshError, Polygon, Subdivision};
use thiserror::Error;

/// Why a radiosity scene cannot be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SceneError {
    #[error("{what} has {got} entries, the mesh has {expected} surfaces")]
    SurfaceCount { what: &'static str, got: usize, expected: usize },
    #[error("surface {surface:?}: {what} has {got} bands, expected {expected}")]
    BandCount { surface: String, what: &'static str, got: usize, expected: usize },
    #[error("surface {surface:?}: reflectance {value} is outside [0, 1)")]
    Reflectance { surface: String, value: f64 },
    #[error("surface {surface:?}: emission {value} W/m² is negative or not finite")]
    Emission { surface: String, value: f64 },
    #[error("a radiosity scene needs at least one band")]
    NoBands,
    #[error("element list: {0}")]
    Elements(String),
}

/// One receiving element: its polygon, the patch it belongs to and how many
/// times adaptive subdivision split its way down from an initial element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    pub polygon: Polygon,
    pub patch: u32,
    pub level: u8,
}

/// Patches, elements and their optical data.
#[derive(Clone, Debug)]
pub struct RadiosityScene {
    patches: Mesh,
    elements: Mesh,
    element_patch: Vec<u32>,
    /// Adaptive subdivision level of each element (0 = initial element).
    element_level: Vec<u8>,
    /// How the initial elements were made from the patches.
    element_subdivision: Subdivision,
    /// First element of each patch, plus one past the last element.
    patch_elements: Vec<usize>,
    bands: usize,
    /// Per element and band, element-major.
    reflectance: Vec<f64>,
    /// Per surface and band, surface-major.
    surface_reflectance: Vec<f64>,
    /// Emitted radiosity per patch and band (W/m²), patch-major.
    emission: Vec<f64>,
}

impl RadiosityScene {
    /// Builds the system from a patch mesh, how finely to split patches
    /// into elements, and per-surface reflectance and emission (W/m²), one
    /// value per band.
    pub fn new(
        patches: Mesh,
        elements: Subdivision,
        surface_reflectance: &[Vec<f64>],
        surface_emission: &[Vec<f64>],
    ) -> Result<RadiosityScene, SceneError> {
        let surfaces = patches.surfaces();
        let bands = surface_reflectance.first().map_or(0, Vec::len);
        if bands == 0 {
            return Err(SceneError::NoBands);
        }
        for (what, table) in [("reflectance", surface_reflectance), ("emission", surface_emission)] {
            if table.len() != surfaces.len() {
                return Err(SceneError::SurfaceCount { what, got: table.len(), expected: surfaces.len() });
            }
            for (s, values) in surfaces.iter().zip(table) {
                if values.len() != bands {
                    return Err(SceneError::BandCount {
                        surface: s.name.clone(),
                        what,
                        got: values.len(),
                        expected: bands,
                    });
                }
            }
        }
        for (s, values) in surfaces.iter().zip(surface_reflectance) {
            if let Some(&value) = values.iter().find(|v| !(0.0..1.0).contains(*v)) {
                return Err(SceneError::Reflectance { surface: s.name.clone(), value });
            }
        }
        for (s, values) in surfaces.iter().zip(surface_emission) {
            if let Some(&value) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(SceneError::Emission { surface: s.name.clone(), value });
            }
        }
        let element_subdivision = elements;
        let (elements, element_patch) = patches.subdivided_with_parents(elements);
        let emission = patches
            .patches()
            .iter()
            .flat_map(|p| surface_emission[p.surface as usize].iter().copied())
            .collect();
        let mut scene = RadiosityScene {
            patches,
            element_level: vec![0; element_patch.len()],
            elements,
            element_patch,
            element_subdivision,
            patch_elements: Vec::new(),
            bands,
            reflectance: Vec::new(),
            surface_reflectance: surface_reflectance.concat(),
            emission,
        };
        scene.index_elements();
        Ok(scene)
    }

    /// Fills the per-patch element ranges and the element reflectances from
    /// `elements`, `element_patch` (contiguous per patch, checked by callers).
    fn index_elements(&mut self) {
        let mut patch_elements = vec![0; self.patches.patches().len() + 1];
        for &p in &self.element_patch {
            patch_elements[p as usize + 1] += 1;
        }
        for k in 1..patch_elements.len() {
            patch_elements[k] += patch_elements[k - 1];
        }
        self.patch_elements = patch_elements;
        let bands = self.bands;
        self.reflectance = self
            .elements
            .patches()
            .iter()
            .flat_map(|e| self.surface_reflectance[e.surface as usize * bands..][..bands].iter().copied())
            .collect();
    }

    /// The same patches and optics with another element mesh (adaptive
    /// subdivision, a restored checkpoint). Elements must be grouped by
    /// patch in patch order, every patch having at least one.
    pub fn with_elements(&self, elements: &[Element]) -> Result<RadiosityScene, SceneError> {
        let bad = |what: String| SceneError::Elements(what);
        let patches = self.patches.patches();
        let mut mesh = Mesh::new();
        for s in self.patches.surfaces() {
            mesh.add_surface(s.name.clone());
        }
        let mut previous = 0u32;
        for (k, e) in elements.iter().enumerate() {
            let patch = patches
                .get(e.patch as usize)
                .ok_or_else(|| bad(format!("element {k}: no patch {}", e.patch)))?;
            if e.patch < previous || e.patch > previous + 1 || (k == 0 && e.patch != 0) {
                return Err(bad(format!("element {k}: elements are not grouped by patch in order")));
            }
            previous = e.patch;
            mesh.add_polygon(patch.surface, e.polygon.vertices())
                .map_err(|err: MeshError| bad(format!("element {k}: {err}")))?;
        }
        if elements.last().map(|e| e.patch as usize + 1) != Some(patches.len()) {
            return Err(bad("the last patches have no elements".into()));
        }
        let mut scene = RadiosityScene {
            elements: mesh,
            element_patch: elements.iter().map(|e| e.patch).collect(),
            element_level: elements.iter().map(|e| e.level).collect(),
            ..self.clone_without_elements()
        };
        scene.index_elements();
        Ok(scene)
    }

    fn clone_without_elements(&self) -> RadiosityScene {
        RadiosityScene {
            patches: self.patches.clone(),
            elements: Mesh::new(),
            element_patch: Vec::new(),
            element_level: Vec::new(),
            element_subdivision: self.element_subdivision,
            patch_elements: Vec::new(),
            bands: self.bands,
            reflectance: Vec::new(),
            surface_reflectance: self.surface_reflectance.clone(),
            emission: self.emission.clone(),
        }
    }

    /// Element `e` with its patch and level.
    pub fn element(&self, element: usize) -> Element {
        Element {
            polygon: self.elements.patches()[element].polygon,
            patch: self.element_patch[element],
            level: self.element_level[element],
        }
    }

    /// Adaptive subdivision level of element `e` (0 for an initial element).
    pub fn element_level(&self, element: usize) -> u8 {
        self.element_level[element]
    }

    /// How the initial elements were made, in words (part of the solver
    /// options a checkpoint is tied to).
    pub fn element_options(&self) -> String {
        let s = self.element_subdivision;
        match s.max_area {
            Some(a) => format!("elements {0}x{0}, max area {a:e}", s.factor),
            None => format!("elements {0}x{0}", s.factor),
        }
    }

    /// The shooting patches.
    pub fn patches(&self) -> &Mesh {
        &self.patches
    }

    /// The receiving elements.
    pub fn elements(&self) -> &Mesh {
        &self.elements
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.bands
    }

    /// The patch element `e` belongs to.
    pub fn patch_of(&self, element: usize) -> usize {
        self.element_patch[element] as usize
    }

    /// Element-to-patch factors from a patch-to-element row, by reciprocity:
    /// F_{e→p} = F_{p→e} A_p / A_e (Cohen et al. 1988, the hemi-cube at the
    /// shooter giving the factors the receivers need). `from_patch` holds
    /// F_{p→e} per element; the patch's own elements are skipped (a planar
    /// patch cannot reach them). `received` is cleared first.
    pub fn receive_by_reciprocity(
        &self,
        patch: usize,
        from_patch: &mut FormFactorRow,
        received: &mut FormFactorRow,
    ) {
        received.clear();
        let shooter_area = self.patches.patches()[patch].area;
        let elements = self.elements.patches();
        for (e, f) in from_patch.nonzeros() {
            if self.patch_of(e) != patch {
                received.add(e, f * shooter_area / elements[e].area);
            }
        }
    }

    /// The elements of `patch`, a contiguous range.
    pub fn elements_of(&self, patch: usize) -> std::ops::Range<usize> {
        self.patch_elements[patch]..self.patch_elements[patch + 1]
    }

    /// Reflectance of element `e` per band.
    pub fn reflectance(&self, element: usize) -> &[f64] {
        &self.reflectance[element * self.bands..][..self.bands]
    }

    /// Emitted radiosity of patch `p` per band (W/m²).
    pub fn emission(&self, patch: usize) -> &[f64] {
        &self.emission[patch * self.bands..][..self.bands]
    }

    /// A fingerprint of the patch geometry and optical data, to refuse
    /// resuming a snapshot on a different scene (FNV-1a over the raw
    /// numbers). The elements are not part of it: they change during an
    /// adaptive run and are stored in the checkpoint itself.
    pub fn fingerprint(&self) -> u64 {
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |x: f64| {
            for byte in x.to_le_bytes() {
                hash = (hash ^ byte as u64).wrapping_mul(0x0100_0000_01b3);
            }
        };
        for p in self.patches.patches() {
            p.polygon.vertices().iter().for_each(|v| [v.x, v.y, v.z].into_iter().for_each(&mut feed));
            feed(p.surface as f64);
        }
        self.surface_reflectance.iter().chain(&self.emission).copied().for_each(&mut feed);
        feed(self.bands as f64);
        hash
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geom::Vec3;

    /// A closed unit cube of six inward walls: wall 0 (floor) emits 1 W/m²
    /// in band 0, every wall reflects `rho`.
    pub(crate) fn cube_scene(rho: [f64; 2], elements: u32) -> RadiosityScene {
        box_scene(Vec3::ONE, rho, elements)
    }

    /// [`cube_scene`] stretched to a box of the given size.
    pub(crate) fn box_scene(size: Vec3, rho: [f64; 2], elements: u32) -> RadiosityScene {
        let mut mesh = Mesh::new();
        let corner =
            |k: usize| size * Vec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64);
        // Each face listed counter-clockwise seen from inside.
        let faces = [[1, 3, 2, 0], [6, 7, 5, 4], [4, 5, 1, 0], [3, 7, 6, 2], [2, 6, 4, 0], [5, 7, 3, 1]];
        for (k, f) in faces.iter().enumerate() {
            let s = mesh.add_surface(format!("wall{k}"));
            mesh.add_polygon(s, &f.map(corner)).unwrap();
        }
        for p in mesh.patches() {
            assert!((p.normal.dot(0.5 * size - p.centroid)) > 0.0, "inward");
        }
        let emission: Vec<Vec<f64>> =
            (0..6).map(|k| if k == 0 { vec![1.0, 0.0] } else { vec![0.0, 0.0] }).collect();
        let subdivision = Subdivision { factor: elements, max_area: None };
        RadiosityScene::new(
            mesh.subdivided(Subdivision { factor: 2, max_area: None }),
            subdivision,
            &vec![rho.to_vec(); 6],
            &emission,
        )
        .unwrap()
    }

    #[test]
    fn elements_are_contiguous_per_patch() {
        let scene = cube_scene([0.5, 0.3], 3);
        assert_eq!(scene.patches().patches().len(), 24);
        assert_eq!(scene.elements().patches().len(), 24 * 9);
        for p in 0..24 {
            let range = scene.elements_of(p);
            assert_eq!(range.len(), 9);
            assert!(range.clone().all(|e| scene.patch_of(e) == p));
        }
        assert_eq!(scene.reflectance(5), &[0.5, 0.3]);
        assert_eq!(scene.emission(0), &[1.0, 0.0]);
        assert_ne!(scene.fingerprint(), cube_scene([0.5, 0.31], 3).fingerprint());
    }

    #[test]
    fn with_elements_rebuilds_the_same_mesh_and_refuses_bad_lists() {
        let scene = cube_scene([0.5, 0.3], 2);
        let elements: Vec<Element> =
            (0..scene.elements().patches().len()).map(|e| scene.element(e)).collect();
        let same = scene.with_elements(&elements).unwrap();
        assert_eq!(same.elements(), scene.elements());
        assert_eq!(same.fingerprint(), scene.fingerprint());
        let mut swapped = elements.clone();
        swapped.swap(0, 10);
        assert!(matches!(scene.with_elements(&swapped), Err(SceneError::Elements(_))));
        assert!(matches!(scene.with_elements(&elements[..8]), Err(SceneError::Elements(_))));
        let mut foreign = elements;
        foreign[95].patch = 99;
        assert!(matches!(scene.with_elements(&foreign), Err(SceneError::Elements(_))));
    }

    #[test]
    fn rejects_bad_optics() {
        let mut mesh = Mesh::new();
        let s = mesh.add_surface("w");
        mesh.add_polygon(s, &[Vec3::ZERO, Vec3::X, Vec3::Y]).unwrap();
        let sub = Subdivision::default();
        let err = RadiosityScene::new(mesh.clone(), sub, &[vec![1.0]], &[vec![0.0]]).unwrap_err();
        assert!(matches!(err, SceneError::Reflectance { .. }));
        let err = RadiosityScene::new(mesh.clone(), sub, &[vec![0.5]], &[vec![f64::NAN]]).unwrap_err();
        assert!(matches!(err, SceneError::Emission { .. }));
        let err = RadiosityScene::new(mesh, sub, &[vec![0.5, 0.5]], &[vec![0.0]]).unwrap_err();
        assert!(matches!(err, SceneError::BandCount { .. }));
    }
}
