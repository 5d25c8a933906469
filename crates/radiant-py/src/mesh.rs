//! `radiant.Mesh`: named surfaces made of planar polygons, from a file
//! (`load_mesh`, `builtin_mesh`, through the library's loaders) or from
//! NumPy arrays (through the library's [`MeshBuilder`], so surfaces are
//! named by the same rule as an OBJ file's groups).

use crate::errors::{IntoPyResult, bad_input};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use radiant::geom::{Mesh, Vec3};
use radiant::scene::{self, FaceNotes, MeshBuilder, SurfaceMode};
use radiant_cli::failure::InputContext;
use std::path::{Path, PathBuf};

/// A mesh: surfaces (what results are given for) made of patches (planar
/// convex polygons of 3 or 4 vertices; a face off its plane or not convex
/// is split into triangles of its own vertices, with a `UserWarning`).
#[pyclass(name = "Mesh", module = "radiant", frozen)]
pub struct PyMesh {
    pub mesh: Mesh,
}

/// The surface rule's name in the API.
pub fn surface_mode(surfaces: &str) -> PyResult<SurfaceMode> {
    match surfaces {
        "groups" => Ok(SurfaceMode::Groups),
        "faces" => Ok(SurfaceMode::Faces),
        other => Err(bad_input(format!("surfaces={other:?}: give \"groups\" or \"faces\""))),
    }
}

#[pymethods]
impl PyMesh {
    /// A mesh from vertex coordinates (n, 3), faces (a sequence of vertex
    /// index sequences, or an (m, k) integer array; counter-clockwise seen
    /// from the front) and, optionally, each face's group name (None: the
    /// face is a surface `face<k>` of its own, k counted from 1).
    #[new]
    #[pyo3(signature = (vertices, faces, groups=None))]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        groups: Option<Vec<Option<String>>>,
    ) -> PyResult<PyMesh> {
        let numpy = py.import("numpy")?;
        let points = numpy.call_method1("ascontiguousarray", (vertices, "float64"))?;
        let points: PyReadonlyArray2<'_, f64> =
            points.extract().map_err(|_| bad_input("vertices: give an array of shape (n, 3)"))?;
        if points.shape()[1] != 3 {
            return Err(bad_input(format!("vertices: shape {:?}; give (n, 3)", points.shape())));
        }
        let points: Vec<Vec3> =
            points.as_slice()?.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let faces = face_lists(py, faces)?;
        if let Some(g) = groups.as_ref().filter(|g| g.len() != faces.len()) {
            return Err(bad_input(format!(
                "groups: {} names for {} faces; give one per face",
                g.len(),
                faces.len()
            )));
        }
        let mut builder = MeshBuilder::new(SurfaceMode::Groups);
        let mut notes = FaceNotes::default();
        for (k, face) in faces.iter().enumerate() {
            let corners = face_corners(k, face, &points)?;
            let group = groups.as_ref().and_then(|g| g[k].as_deref());
            let shape =
                builder.add_face(group, &corners).map_err(|e| bad_input(format!("faces[{k}]: {e}")))?;
            notes.record(shape, || format!("faces[{k}]"));
        }
        let mesh = builder.finish().map_err(|e| bad_input(format!("faces: {e}")))?;
        warn_all(py, &notes.warnings("radiant.Mesh"))?;
        Ok(PyMesh { mesh })
    }

    /// The patches' corners, welded (points closer than 1e-9 of the mesh's
    /// size are one), as an (n, 3) float64 array.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, points) = self.welded();
        let flat: Vec<f64> = points.iter().flat_map(|p| p.to_array()).collect();
        flat.into_pyarray(py).reshape([points.len(), 3])
    }

    /// Each patch's indices into `vertices`, in order (counter-clockwise
    /// seen from the front): a list of int64 arrays of 3 or 4 entries.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray1<i64>>> {
        let (loops, _) = self.welded();
        loops.into_iter().map(|l| l.into_iter().map(i64::from).collect::<Vec<_>>().into_pyarray(py)).collect()
    }

    /// The surfaces' names, in surface order.
    #[getter]
    fn surface_names(&self) -> Vec<String> {
        self.mesh.surfaces().iter().map(|s| s.name.clone()).collect()
    }

    /// Each surface's area (length unit squared), float64.
    #[getter]
    fn areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.mesh.surfaces().iter().map(|s| s.area).collect::<Vec<_>>().into_pyarray(py)
    }

    /// Each patch's surface index, int64.
    #[getter]
    fn patch_surfaces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.mesh.patches().iter().map(|p| i64::from(p.surface)).collect::<Vec<_>>().into_pyarray(py)
    }

    /// Each patch's area (length unit squared), float64.
    #[getter]
    fn patch_areas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.mesh.patches().iter().map(|p| p.area).collect::<Vec<_>>().into_pyarray(py)
    }

    /// Each patch's unit normal on its front side, (m, 3) float64.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.patch_vectors(py, |p| p.normal)
    }

    /// Each patch's area centroid, (m, 3) float64.
    #[getter]
    fn centroids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.patch_vectors(py, |p| p.centroid)
    }

    fn __len__(&self) -> usize {
        self.mesh.patches().len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<radiant.Mesh: {} surfaces, {} patches>",
            self.mesh.surfaces().len(),
            self.mesh.patches().len()
        )
    }
}

impl PyMesh {
    fn welded(&self) -> (Vec<Vec<u32>>, Vec<Vec3>) {
        let size = self.mesh.bounds().extent().length();
        let tolerance = if size > 0.0 && size.is_finite() { size * 1e-9 } else { 1e-12 };
        self.mesh.welded_vertices(tolerance, false)
    }

    fn patch_vectors<'py>(
        &self,
        py: Python<'py>,
        of: impl Fn(&radiant::geom::Patch) -> Vec3,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let patches = self.mesh.patches();
        let flat: Vec<f64> = patches.iter().flat_map(|p| of(p).to_array()).collect();
        flat.into_pyarray(py).reshape([patches.len(), 3])
    }
}

/// The faces argument as index lists: an (m, k) integer array or any
/// sequence of index sequences.
fn face_lists(py: Python<'_>, faces: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<i64>>> {
    let numpy = py.import("numpy")?;
    if faces.is_instance(&numpy.getattr("ndarray")?)? {
        let ints = numpy.call_method1("asarray", (faces, "int64"))?;
        let ints: PyReadonlyArray2<'_, i64> = ints
            .extract()
            .map_err(|_| bad_input("faces: give an (m, k) integer array or a list of index lists"))?;
        let k = ints.shape()[1];
        let flat = ints.as_array().iter().copied().collect::<Vec<_>>();
        return Ok(if k == 0 { Vec::new() } else { flat.chunks_exact(k).map(<[i64]>::to_vec).collect() });
    }
    faces.extract().map_err(|_| bad_input("faces: give an (m, k) integer array or a list of index lists"))
}

/// The corners of face `k`, its indices checked against the vertices.
fn face_corners(k: usize, face: &[i64], points: &[Vec3]) -> PyResult<Vec<Vec3>> {
    face.iter()
        .map(|&i| {
            usize::try_from(i).ok().and_then(|i| points.get(i).copied()).ok_or_else(|| {
                bad_input(format!(
                    "faces[{k}]: vertex index {i} is out of range (there are {} vertices)",
                    points.len()
                ))
            })
        })
        .collect()
}

/// Reads a mesh or scene file (OBJ, PLY, STL, glTF, TOML or Mitsuba
/// scene, by content and extension), its groups or faces as surfaces.
#[pyfunction]
#[pyo3(signature = (path, surfaces="groups"))]
pub fn load_mesh(py: Python<'_>, path: PathBuf, surfaces: &str) -> PyResult<PyMesh> {
    let mode = surface_mode(surfaces)?;
    Ok(PyMesh { mesh: read_surfaces(py, &path, mode)? })
}

/// The surfaces of the file at `path` by the library's one loader (as the
/// commands read them); its warnings become Python `UserWarning`s.
pub fn read_surfaces(py: Python<'_>, path: &Path, mode: SurfaceMode) -> PyResult<Mesh> {
    let loaded = py.detach(|| -> anyhow::Result<scene::LoadedMesh> {
        let loaded = scene::load_mesh(path, mode, &Default::default()).input()?;
        loaded.mesh.validate().input()?;
        Ok(loaded)
    });
    let loaded = loaded.py_err()?;
    warn_all(py, &loaded.warnings)?;
    Ok(loaded.mesh)
}

/// Each of a loader's warnings as a Python `UserWarning`.
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for w in warnings {
        let text = std::ffi::CString::new(w.replace('\0', " ")).unwrap_or_default();
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

/// A built-in geometry by name (as `radiant viewfactors --builtin NAME`).
#[pyfunction]
#[pyo3(signature = (name, surfaces="groups"))]
pub fn builtin_mesh(name: &str, surfaces: &str) -> PyResult<PyMesh> {
    let mode = surface_mode(surfaces)?;
    let mesh = scene::builtin_mesh(name, mode).input().and_then(|m| m.validate().input().map(|()| m));
    Ok(PyMesh { mesh: mesh.py_err()? })
}
