//! Wavefront OBJ meshes: loading with file:line errors.
//!
//! `tobj` parses the vertex and face statements (with `f64` positions, its
//! `use_f64` feature). A small line scanner of our own records, for every
//! `f` statement, its line and its group, so that the surfaces follow
//! [`SurfaceMode`] and geometric errors (zero area, not planar, not convex,
//! non-finite coordinates) name the face and its line. tobj's own errors
//! carry no line: when it fails, the shortest prefix of the file it rejects
//! is found by bisection, and its last line is the offending one.
//!
//! [`parse_obj`] ignores materials; [`parse_obj_by_material`] gathers the
//! faces by their `usemtl` material instead of their group (the MTL files
//! themselves are read by the OBJ scene loader). The `_with_attributes`
//! twins also return each face's normals (`vn`) and texture coordinates
//! (`vt`, with `v` flipped to the top-left origin of Mitsuba and glTF) as
//! [`VertexAttributes`]; `l` (polyline) statements are skipped, since they
//! have no area.

use super::attributes::{FaceAttributes, VertexAttributes};
use super::surfaces::{FaceError, MeshBuilder, SurfaceMode};
use crate::geom::{Mesh, Vec3};
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an OBJ file could not be loaded: the file, the line when one is to
/// blame, and what is wrong.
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

/// What is wrong in an OBJ file.
#[derive(Debug, Error)]
pub enum LoadErrorKind {
    #[error("cannot read the file: {0}")]
    Read(#[source] std::io::Error),
    #[error("the file is not UTF-8 text")]
    NotUtf8,
    #[error("{problem}: `{text}`")]
    Syntax { problem: String, text: String },
    #[error("face {face}: {source}")]
    Face {
        /// 1-based index of the face among the file's `f` statements.
        face: usize,
        #[source]
        source: FaceError,
    },
    #[error("the file has no faces")]
    Empty,
    /// The line scanner and tobj disagree on the number of `f`/`l`
    /// statements (a guard: surfaces would otherwise be misnamed).
    #[error(
        "found {statements} face and line statements but the OBJ parser gave {faces}; please report this file"
    )]
    Inconsistent { statements: usize, faces: usize },
}

/// Loads an OBJ file (counter-clockwise = front), gathering faces into
/// surfaces as `mode` says. Faces of more than four vertices are split
/// into triangle fans by [`Mesh::add_polygon`].
pub fn load_obj(path: impl AsRef<Path>, mode: SurfaceMode) -> Result<Mesh, LoadError> {
    load_obj_with_attributes(path, mode).map(|(mesh, _)| mesh)
}

/// [`load_obj`] and the faces' normals and texture coordinates.
pub fn load_obj_with_attributes(
    path: impl AsRef<Path>,
    mode: SurfaceMode,
) -> Result<(Mesh, VertexAttributes), LoadError> {
    let path = path.as_ref();
    let error = |line, kind| LoadError { path: path.to_owned(), line, kind };
    let bytes = crate::io::input::read(path).map_err(|e| error(None, LoadErrorKind::Read(e)))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        error(Some(line), LoadErrorKind::NotUtf8)
    })?;
    build(&text, path, mode, Key::Group)
}

/// Parses OBJ text; `path` only names the source in errors.
pub fn parse_obj(text: &str, path: &Path, mode: SurfaceMode) -> Result<Mesh, LoadError> {
    build(text, path, mode, Key::Group).map(|(mesh, _)| mesh)
}

/// Parses OBJ text into one surface per `usemtl` material, named after it
/// (faces before any `usemtl` are surfaces `face<k>`).
pub fn parse_obj_by_material(text: &str, path: &Path) -> Result<Mesh, LoadError> {
    parse_obj_by_material_with_attributes(text, path).map(|(mesh, _)| mesh)
}

/// [`parse_obj_by_material`] and the faces' normals and texture coordinates.
pub fn parse_obj_by_material_with_attributes(
    text: &str,
    path: &Path,
) -> Result<(Mesh, VertexAttributes), LoadError> {
    build(text, path, SurfaceMode::Groups, Key::Material)
}

/// What gathers faces into surfaces.
#[derive(Clone, Copy)]
enum Key {
    Group,
    Material,
}

fn build(
    text: &str,
    path: &Path,
    mode: SurfaceMode,
    key: Key,
) -> Result<(Mesh, VertexAttributes), LoadError> {
    let error = |line, kind| LoadError { path: path.to_owned(), line, kind };
    let statements = scan(text).map_err(|(line, kind)| error(Some(line), kind))?;
    let faces = tobj_faces(text).map_err(|(line, kind)| error(Some(line), kind))?;
    if faces.len() != statements.len() {
        let kind = LoadErrorKind::Inconsistent { statements: statements.len(), faces: faces.len() };
        return Err(error(None, kind));
    }
    let mut builder = MeshBuilder::new(mode);
    for (statement, face) in statements.iter().zip(faces) {
        if let Statement::Face { line, group, material } = statement {
            let name = match key {
                Key::Group => group,
                Key::Material => material,
            };
            let data = FaceAttributes { normals: face.normals.as_deref(), uvs: face.uvs.as_deref() };
            builder.add_face_with(name.as_deref(), &face.positions, data).map_err(|source| {
                error(Some(*line), LoadErrorKind::Face { face: builder.faces(), source })
            })?;
        }
    }
    builder.finish_with_attributes().map_err(|_| error(None, LoadErrorKind::Empty))
}

/// A statement tobj turns into a face, in file order.
#[derive(Debug, PartialEq)]
enum Statement {
    /// `f`: a face at a 1-based line, in a group and with a material
    /// (`None`: outside any).
    Face { line: usize, group: Option<String>, material: Option<String> },
    /// `l`: a polyline, skipped.
    Polyline,
}

/// Records the `f` and `l` statements with their lines, groups and
/// materials, and rejects faces of fewer than three vertices.
fn scan(text: &str) -> Result<Vec<Statement>, (usize, LoadErrorKind)> {
    let mut group: Option<String> = None;
    let mut material: Option<String> = None;
    let mut statements = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let mut words = raw.split_whitespace();
        match words.next() {
            Some("g" | "o") => {
                let name = raw.trim_start()[1..].trim();
                group = (!name.is_empty()).then(|| name.to_owned());
            }
            Some("usemtl") => material = words.next().map(str::to_owned),
            Some("f") => {
                let count = words.count();
                if count < 3 {
                    let problem = format!("a face needs at least 3 vertex indices, got {count}");
                    return Err((k + 1, LoadErrorKind::Syntax { problem, text: excerpt(raw.trim()) }));
                }
                statements.push(Statement::Face {
                    line: k + 1,
                    group: group.clone(),
                    material: material.clone(),
                });
            }
            Some("l") => statements.push(Statement::Polyline),
            _ => {}
        }
    }
    Ok(statements)
}

/// A face's (or polyline's) vertices and, where the file gives them for
/// every vertex, their normals and texture coordinates.
struct ObjFace {
    positions: Vec<Vec3>,
    normals: Option<Vec<Vec3>>,
    uvs: Option<Vec<[f64; 2]>>,
}

/// Runs tobj over `text`: the vertices of every face and polyline in
/// file order, or the offending line and what is wrong.
fn tobj_faces(text: &str) -> Result<Vec<ObjFace>, (usize, LoadErrorKind)> {
    let models = match run_tobj(text) {
        Ok(models) => models,
        Err(_) => return Err(locate_tobj_error(text)),
    };
    let mut faces = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let arities = match mesh.face_arities.is_empty() {
            true => vec![3; mesh.indices.len() / 3],
            false => mesh.face_arities.clone(),
        };
        let position = |i: u32| {
            let p = &mesh.positions[3 * i as usize..3 * i as usize + 3];
            Vec3::new(p[0], p[1], p[2])
        };
        let normal = |i: u32| {
            let n = &mesh.normals[3 * i as usize..3 * i as usize + 3];
            Vec3::new(n[0], n[1], n[2])
        };
        let uv = |i: u32| [mesh.texcoords[2 * i as usize], 1.0 - mesh.texcoords[2 * i as usize + 1]];
        let mut start = 0;
        for arity in arities {
            let end = start + arity as usize;
            let range = start..end;
            let positions = mesh.indices[range.clone()].iter().map(|&i| position(i)).collect();
            let normals = (mesh.normal_indices.len() >= end)
                .then(|| mesh.normal_indices[range.clone()].iter().map(|&i| normal(i)).collect());
            let uvs = (mesh.texcoord_indices.len() >= end)
                .then(|| mesh.texcoord_indices[range].iter().map(|&i| uv(i)).collect());
            faces.push(ObjFace { positions, normals, uvs });
            start = end;
        }
    }
    Ok(faces)
}

fn run_tobj(text: &str) -> Result<Vec<tobj::Model>, tobj::LoadError> {
    let options =
        tobj::LoadOptions { single_index: false, triangulate: false, ..tobj::LoadOptions::default() };
    // Materials are not needed for geometry: every `mtllib` is answered
    // with "not found", which tobj records and otherwise ignores.
    let (models, _materials) =
        tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| Err(tobj::LoadError::OpenFileFailed))?;
    Ok(models)
}

/// Finds the line tobj rejects: the last line of the shortest rejected
/// prefix (bisection over line counts; the empty prefix is accepted and the
/// whole text is not).
fn locate_tobj_error(text: &str) -> (usize, LoadErrorKind) {
    let ends: Vec<usize> = text
        .split_inclusive('\n')
        .scan(0, |end, l| {
            *end += l.len();
            Some(*end)
        })
        .collect();
    let prefix = |lines: usize| if lines == 0 { "" } else { &text[..ends[lines - 1]] };
    let (mut accepted, mut rejected) = (0, ends.len());
    while rejected - accepted > 1 {
        let mid = (accepted + rejected) / 2;
        match run_tobj(prefix(mid)) {
            Ok(_) => accepted = mid,
            Err(_) => rejected = mid,
        }
    }
    let problem = match run_tobj(prefix(rejected)) {
        Err(e) => describe(e),
        Ok(_) => "rejected by the OBJ parser".to_owned(),
    };
    let line = excerpt(text.lines().nth(rejected - 1).unwrap_or("").trim());
    (rejected, LoadErrorKind::Syntax { problem, text: line })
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

/// tobj's error in words a user can act on.
fn describe(error: tobj::LoadError) -> String {
    use tobj::LoadError as E;
    match error {
        E::PositionParseError => "malformed vertex: expected `v x y z` with three numbers".into(),
        E::ScalingByZeroError => "the vertex weight w is zero".into(),
        E::ColorParseError => "malformed vertex: expected `v x y z`, `v x y z w` or `v x y z r g b`".into(),
        E::NormalParseError => "malformed normal: expected `vn x y z`".into(),
        E::TexcoordParseError => "malformed texture coordinate: expected `vt u v`".into(),
        E::FaceParseError => {
            "malformed face: expected vertex indices like `f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`".into()
        }
        E::FaceVertexOutOfBounds => "the face refers to a vertex that is not defined".into(),
        E::FaceTexCoordOutOfBounds => "the face refers to a texture coordinate that is not defined".into(),
        E::FaceNormalOutOfBounds => "the face refers to a normal that is not defined".into(),
        other => other.to_string(),
    }
}
