//! Wavefront OBJ geometry, read in one pass with file:line errors.
//!
//! A small reader of our own (the statements are few and line-based):
//! `v` (a fourth number, the rational weight, and trailing vertex colours
//! are ignored), `vt`, `vn`, `f` with `p`, `p/t`, `p//n` or `p/t/n`
//! corners (1-based, negative counts back from the last defined), `g` and
//! `o` (the rest of the line names the group), `usemtl` and `mtllib`; `l`,
//! `p`, smoothing groups, free-form statements and comments are skipped.
//! Bytes outside UTF-8 (Latin-1 comments, names) are read lossily. Faces
//! become a [`MeshData`], so the surfaces follow [`SurfaceMode`] and a
//! geometric error (zero area, non-finite coordinates) names the face and
//! its line; faces off their plane or not convex are split into triangles
//! ([`crate::geom::Mesh::add_face`]).
//!
//! [`parse_obj`] gathers faces by group, [`parse_obj_by_material`] by
//! their `usemtl` material (the MTL files themselves are read by the OBJ
//! scene loader). [`load_obj_with_attributes`] (and the OBJ scene loader)
//! also return each face's shading normals (`vn`) and texture coordinates
//! (`vt`, with `v` flipped to the top-left origin of Mitsuba and glTF) as
//! [`VertexAttributes`]. The time is linear in the file's size.

use super::attributes::VertexAttributes;
use super::mesh_data::{Corner, MeshData, Place, SurfaceKey};
use super::surfaces::{FaceError, FaceNotes, SurfaceMode};
use crate::geom::{Mesh, NonPlanar, Vec3};
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a mesh file (OBJ, PLY, STL, Mitsuba `serialized`) could not be
/// loaded: the file, the line when one is to blame, and what is wrong.
#[derive(Debug, Error)]
pub struct LoadError {
    pub path: PathBuf,
    /// 1-based line number.
    pub line: Option<usize>,
    #[source]
    pub kind: LoadErrorKind,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.path.display(), self.kind),
            None => write!(f, "{}: {}", self.path.display(), self.kind),
        }
    }
}

/// What is wrong in a mesh file.
#[derive(Debug, Error)]
pub enum LoadErrorKind {
    #[error("cannot read the file: {0}")]
    Read(#[source] std::io::Error),
    #[error("{problem}: `{text}`")]
    Syntax { problem: String, text: String },
    #[error("face {face}: {source}")]
    Face {
        /// 1-based index of the face among the file's faces.
        face: usize,
        #[source]
        source: FaceError,
    },
    #[error("the file has no faces")]
    Empty,
    /// A structural problem of a binary or header-driven file.
    #[error("{0}")]
    Invalid(String),
}

impl LoadError {
    /// An error of `kind` in `path`, at `line` if one is to blame.
    pub fn new(path: &Path, line: Option<usize>, kind: LoadErrorKind) -> LoadError {
        LoadError { path: path.to_owned(), line, kind }
    }
}

/// An OBJ file as read: its mesh and the statements the scene loader needs.
#[derive(Debug, Default)]
pub(crate) struct ObjFile {
    pub data: MeshData,
    /// `mtllib` statements: line and the rest of the line.
    pub mtllibs: Vec<(usize, String)>,
    /// `usemtl` statements: line and material name.
    pub usemtls: Vec<(usize, String)>,
}

/// Loads an OBJ file (counter-clockwise = front), gathering faces into
/// surfaces as `mode` says.
pub fn load_obj(path: impl AsRef<Path>, mode: SurfaceMode) -> Result<Mesh, LoadError> {
    load_obj_with_attributes(path, mode).map(|(mesh, _)| mesh)
}

/// [`load_obj`] and the faces' normals and texture coordinates.
pub fn load_obj_with_attributes(
    path: impl AsRef<Path>,
    mode: SurfaceMode,
) -> Result<(Mesh, VertexAttributes), LoadError> {
    let path = path.as_ref();
    let mut file = read_obj_file(path)?;
    file.data.flip_v();
    let (mesh, _, attributes) =
        file.data.build_with_attributes(path, mode, SurfaceKey::Group, NonPlanar::Split)?;
    Ok((mesh, attributes))
}

/// Parses OBJ text; `path` only names the source in errors.
pub fn parse_obj(text: &str, path: &Path, mode: SurfaceMode) -> Result<Mesh, LoadError> {
    let file = parse_obj_file(text.as_bytes(), path)?;
    Ok(file.data.build(path, mode, SurfaceKey::Group, NonPlanar::Split)?.0)
}

/// Parses OBJ text into one surface per `usemtl` material, named after it
/// (faces before any `usemtl` are surfaces `face<k>`).
pub fn parse_obj_by_material(text: &str, path: &Path) -> Result<Mesh, LoadError> {
    parse_obj_by_material_noted(text.as_bytes(), path).map(|(mesh, _, _)| mesh)
}

/// [`parse_obj_by_material`] of bytes, with the faces it split and the
/// faces' normals and texture coordinates (`v` flipped, as above).
pub(crate) fn parse_obj_by_material_noted(
    bytes: &[u8],
    path: &Path,
) -> Result<(Mesh, FaceNotes, VertexAttributes), LoadError> {
    let mut file = parse_obj_file(bytes, path)?;
    file.data.flip_v();
    file.data.build_with_attributes(path, SurfaceMode::Groups, SurfaceKey::Material, NonPlanar::Split)
}

/// Reads and parses an OBJ file.
pub(crate) fn read_obj_file(path: &Path) -> Result<ObjFile, LoadError> {
    let bytes =
        crate::io::input::read(path).map_err(|e| LoadError::new(path, None, LoadErrorKind::Read(e)))?;
    parse_obj_file(&bytes, path)
}

/// Parses OBJ bytes; `path` names the source in errors.
pub(crate) fn parse_obj_file(bytes: &[u8], path: &Path) -> Result<ObjFile, LoadError> {
    let mut reader = Reader::default();
    for (k, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(raw);
        reader.statement(k + 1, line.trim()).map_err(|(problem, text)| {
            LoadError::new(path, Some(k + 1), LoadErrorKind::Syntax { problem, text: excerpt(&text) })
        })?;
    }
    if reader.file.data.faces.is_empty() {
        return Err(LoadError::new(path, None, LoadErrorKind::Empty));
    }
    Ok(reader.file)
}

/// A line quoted in a message: at most [`EXCERPT_CHARS`] characters, so a
/// malformed 10 MB line is not echoed whole.
fn excerpt(line: &str) -> String {
    match line.char_indices().nth(EXCERPT_CHARS) {
        Some((end, _)) => format!("{}... ({} more bytes)", &line[..end], line.len() - end),
        None => line.to_owned(),
    }
}

/// Most characters of a line an error message quotes.
const EXCERPT_CHARS: usize = 80;

/// A problem and the text it is in.
type Problem = (String, String);

#[derive(Default)]
struct Reader {
    file: ObjFile,
    group: Option<u32>,
    material: Option<u32>,
    corners: Vec<Corner>,
}

impl Reader {
    fn statement(&mut self, line: usize, text: &str) -> Result<(), Problem> {
        let (keyword, rest) = text.split_once(char::is_whitespace).unwrap_or((text, ""));
        let rest = rest.trim();
        let bad = |problem: &str| (problem.to_owned(), text.to_owned());
        let data = &mut self.file.data;
        match keyword {
            "v" => match numbers(rest).as_deref() {
                Some([x, y, z] | [x, y, z, _] | [x, y, z, _, _, _] | [x, y, z, _, _, _, _]) => {
                    data.positions.push(Vec3::new(*x, *y, *z))
                }
                _ => return Err(bad("malformed vertex: expected `v x y z` with three numbers")),
            },
            "vt" => match numbers(rest).as_deref() {
                Some([u]) => data.uvs.push([*u, 0.0]),
                Some([u, v] | [u, v, _]) => data.uvs.push([*u, *v]),
                _ => return Err(bad("malformed texture coordinate: expected `vt u v`")),
            },
            "vn" => match numbers(rest).as_deref() {
                Some([x, y, z]) => data.normals.push(Vec3::new(*x, *y, *z)),
                _ => return Err(bad("malformed normal: expected `vn x y z`")),
            },
            "f" => self.face(line, rest).map_err(|p| (p, text.to_owned()))?,
            "g" | "o" => self.group = (!rest.is_empty()).then(|| data.name_index(rest)),
            "usemtl" => {
                self.material = (!rest.is_empty()).then(|| data.name_index(rest));
                self.file.usemtls.push((line, rest.to_owned()));
            }
            "mtllib" => self.file.mtllibs.push((line, rest.to_owned())),
            _ => {}
        }
        Ok(())
    }

    fn face(&mut self, line: usize, rest: &str) -> Result<(), String> {
        self.corners.clear();
        let data = &self.file.data;
        let counts = [data.positions.len(), data.uvs.len(), data.normals.len()];
        for word in rest.split_whitespace() {
            let mut parts = word.split('/');
            let mut index = |k: usize| -> Result<Option<u32>, String> {
                match parts.next().filter(|s| !s.is_empty()) {
                    None if k == 0 => Err(MALFORMED_FACE.into()),
                    None => Ok(None),
                    Some(s) => resolve(s, counts[k], ["vertex", "texture coordinate", "normal"][k]).map(Some),
                }
            };
            let (position, uv, normal) = (index(0)?, index(1)?, index(2)?);
            if parts.next().is_some() {
                return Err(MALFORMED_FACE.into());
            }
            self.corners.push(Corner { position: position.unwrap_or(0), normal, uv });
        }
        if self.corners.len() < 3 {
            return Err(format!("a face needs at least 3 vertex indices, got {}", self.corners.len()));
        }
        let (group, material) = (self.group, self.material);
        self.file.data.push_face(&self.corners, group, material, Place::Line(line as u32));
        Ok(())
    }
}

const MALFORMED_FACE: &str =
    "malformed face: expected vertex indices like `f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`";

/// The 0-based index an OBJ index names: 1-based, or negative counting
/// back from the `count` defined so far.
fn resolve(text: &str, count: usize, what: &str) -> Result<u32, String> {
    let i: i64 = text.parse().map_err(|_| MALFORMED_FACE.to_owned())?;
    let resolved = if i > 0 { i - 1 } else { count as i64 + i };
    if i == 0 || resolved < 0 || resolved >= count as i64 {
        return Err(format!("the face refers to {what} {i}, which is not defined (there are {count} above)"));
    }
    Ok(resolved as u32)
}

/// The numbers of a statement, or None if any word is not one.
fn numbers(text: &str) -> Option<Vec<f64>> {
    text.split_whitespace().map(|w| w.parse::<f64>().ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_keep_their_own_uv_and_normal_indices() {
        let text =
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\ng a b\nusemtl m\nf 1/2/1 2//1 -1/1\n";
        let file = parse_obj_file(text.as_bytes(), Path::new("t.obj")).unwrap();
        let d = &file.data;
        assert_eq!(d.corners[0], Corner { position: 0, uv: Some(1), normal: Some(0) });
        assert_eq!(d.corners[1], Corner { position: 1, uv: None, normal: Some(0) });
        assert_eq!(d.corners[2], Corner { position: 2, uv: Some(0), normal: None });
        assert_eq!((d.faces[0].group, d.faces[0].material), (Some(0), Some(1)));
        assert_eq!(d.names, ["a b", "m"]);
        assert_eq!(file.usemtls, [(8, "m".to_owned())]);
        let e = parse_obj_file(b"v 0 0 0\nf 1 1 -2\n", Path::new("t.obj")).unwrap_err();
        assert!(e.to_string().starts_with("t.obj:2: the face refers to vertex -2"), "{e}");
    }
}
