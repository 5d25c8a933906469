//! Stanford PLY meshes (Turk 1994), ASCII and binary of either byte order.
//!
//! A small reader of our own: one pass over the body, no per-element maps
//! (the `ply-rs` family builds one per vertex, which is slow at a million
//! faces), errors with the line (ASCII) or the element index (binary),
//! and counts checked against the bytes left before anything is
//! allocated. Read: the `vertex` element's `x y z`, its normals `nx ny
//! nz` and texture coordinates (`u v`, `s t`, `texture_u texture_v` or
//! `texture_s texture_t`) when present, and the `face` element's
//! `vertex_indices` (or `vertex_index`) list, faces of any size, or the
//! `tristrips` element's strips ([`read_tristrips`]). Other elements and
//! properties are skipped.

use super::mesh_data::{Corner, MeshData, Place};
use super::obj::{LoadError, LoadErrorKind};
use crate::geom::Vec3;
use std::path::Path;

/// How the body is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

/// A scalar type of the format and its size in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

/// A property: a scalar, or a list of scalars with a count before it.
#[derive(Clone, Debug, PartialEq)]
struct Property {
    name: String,
    kind: Scalar,
    /// The count's type, for a list.
    list: Option<Scalar>,
}

#[derive(Clone, Debug, PartialEq)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

impl Element {
    fn find(&self, names: &[&str]) -> Option<usize> {
        names.iter().find_map(|n| self.properties.iter().position(|p| p.name == *n))
    }

    /// The smallest size of one record in a binary body (lists empty).
    fn min_record_bytes(&self) -> usize {
        self.properties.iter().map(|p| p.list.unwrap_or(p.kind).size()).sum()
    }
}

/// The parsed header: encoding, elements, and where the body starts.
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    body: usize,
    /// Lines before the body (for ASCII line numbers).
    lines: usize,
}

type Fail = (Option<usize>, String);

fn parse_header(bytes: &[u8]) -> Result<Header, Fail> {
    let end = find(bytes, b"end_header").ok_or((None, "no `end_header` line".to_owned()))?;
    let body = bytes[end..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |k| end + k + 1);
    let text = String::from_utf8_lossy(&bytes[..end]);
    let (mut encoding, mut elements) = (None, Vec::<Element>::new());
    for (k, line) in text.lines().enumerate().skip(1) {
        let at = |m: String| (Some(k + 1), m);
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [] | ["comment" | "obj_info", ..] => {}
            ["format", kind, _version] => {
                encoding = Some(match *kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Little,
                    "binary_big_endian" => Encoding::Big,
                    other => return Err(at(format!("unknown format {other:?}"))),
                })
            }
            ["element", name, count] => {
                let count =
                    count.parse().map_err(|_| at(format!("element count {count:?} is not a number")))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            ["property", rest @ ..] => {
                let element = elements.last_mut().ok_or(at("a property before any element".into()))?;
                element.properties.push(property(rest).ok_or(at(format!("malformed property `{line}`")))?);
            }
            _ => return Err(at(format!("unknown header line `{}`", line.trim()))),
        }
    }
    let encoding = encoding.ok_or((Some(2), "no `format` line".to_owned()))?;
    Ok(Header { encoding, elements, body, lines: text.lines().count() + 1 })
}

fn property(words: &[&str]) -> Option<Property> {
    match words {
        ["list", count, kind, name] => Some(Property {
            name: name.to_string(),
            kind: Scalar::parse(kind)?,
            list: Some(Scalar::parse(count)?),
        }),
        [kind, name] => Some(Property { name: name.to_string(), kind: Scalar::parse(kind)?, list: None }),
        _ => None,
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// Reads a PLY file into a [`MeshData`] (no groups: one surface per file
/// unless faces are asked for).
pub fn read_ply(path: &Path) -> Result<MeshData, LoadError> {
    let bytes =
        crate::io::input::read(path).map_err(|e| LoadError::new(path, None, LoadErrorKind::Read(e)))?;
    parse_ply(&bytes, path)
}

/// Parses PLY bytes; `path` names the file in errors.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<MeshData, LoadError> {
    let fail = |(line, message): Fail| LoadError::new(path, line, LoadErrorKind::Invalid(message));
    let header = parse_header(bytes).map_err(fail)?;
    let body = &bytes[header.body..];
    let mut source = match header.encoding {
        Encoding::Ascii => Source::Ascii(Tokens::new(body, header.lines)),
        e => Source::Binary { bytes: body, at: 0, big: e == Encoding::Big },
    };
    let mut data = MeshData::default();
    for element in &header.elements {
        source.check_room(element).map_err(fail)?;
        match element.name.as_str() {
            "vertex" => read_vertices(&mut source, element, &mut data).map_err(fail)?,
            "face" => read_faces(&mut source, element, &mut data).map_err(fail)?,
            "tristrips" => read_tristrips(&mut source, element, &mut data).map_err(fail)?,
            _ => (0..element.count).try_for_each(|_| source.skip(element)).map_err(fail)?,
        }
    }
    let (normals, uvs) = (data.normals.len(), data.uvs.len());
    data.corners.iter_mut().for_each(|c| *c = Corner::shared(c.position, normals > 0, uvs > 0));
    data.check_indices().map_err(|(place, message)| match place {
        Place::Line(l) => LoadError::new(path, Some(l as usize), LoadErrorKind::Invalid(message)),
        Place::Index(i) => LoadError::new(path, None, LoadErrorKind::Invalid(format!("face {i}: {message}"))),
    })?;
    if data.faces.is_empty() {
        return Err(LoadError::new(path, None, LoadErrorKind::Empty));
    }
    Ok(data)
}

fn read_vertices(source: &mut Source, element: &Element, data: &mut MeshData) -> Result<(), Fail> {
    let need =
        |name: &str| element.find(&[name]).ok_or((None, format!("the vertex element has no `{name}`")));
    let xyz = [need("x")?, need("y")?, need("z")?];
    let normal = match (element.find(&["nx"]), element.find(&["ny"]), element.find(&["nz"])) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let uv = [["u", "v"], ["s", "t"], ["texture_u", "texture_v"], ["texture_s", "texture_t"]]
        .iter()
        .find_map(|[a, b]| Some([element.find(&[a])?, element.find(&[b])?]));
    data.positions.reserve(element.count);
    let mut values = vec![0.0; element.properties.len()];
    for _ in 0..element.count {
        for (k, p) in element.properties.iter().enumerate() {
            values[k] = match p.list {
                None => source.scalar(p.kind)?,
                Some(count) => {
                    let n = source.count(count)?;
                    (0..n).try_for_each(|_| source.scalar(p.kind).map(drop))?;
                    0.0
                }
            };
        }
        data.positions.push(Vec3::new(values[xyz[0]], values[xyz[1]], values[xyz[2]]));
        if let Some([a, b, c]) = normal {
            data.normals.push(Vec3::new(values[a], values[b], values[c]));
        }
        if let Some([u, v]) = uv {
            data.uvs.push([values[u], values[v]]);
        }
    }
    Ok(())
}

/// Calls `each` for every record of `element` (a `face` or `tristrips`
/// element) with the source at its `vertex_indices` list: the record's
/// index and place, the list's length and scalar type; the record's other
/// properties are skipped.
fn read_index_lists(
    source: &mut Source,
    element: &Element,
    mut each: impl FnMut(&mut Source, usize, Place, usize, Scalar) -> Result<(), Fail>,
) -> Result<(), Fail> {
    let list = element
        .find(&["vertex_indices", "vertex_index"])
        .filter(|&k| element.properties[k].list.is_some())
        .ok_or((None, format!("the {} element has no `vertex_indices` list", element.name)))?;
    for index in 0..element.count {
        let place = source.place(index);
        for (k, p) in element.properties.iter().enumerate() {
            let n = match p.list {
                Some(count) => source.count(count)?,
                None => 1,
            };
            if k == list {
                each(source, index, place, n, p.kind)?;
            } else {
                (0..n).try_for_each(|_| source.scalar(p.kind).map(drop))?;
            }
        }
    }
    Ok(())
}

fn read_faces(source: &mut Source, element: &Element, data: &mut MeshData) -> Result<(), Fail> {
    data.faces.reserve(element.count);
    let mut corners = Vec::new();
    read_index_lists(source, element, |source, index, place, n, kind| {
        if n < 3 {
            return Err((source.line(), format!("face {}: {n} vertex indices, a face needs 3", index + 1)));
        }
        corners.clear();
        for _ in 0..n {
            let i = source.scalar(kind)?;
            if !(i >= 0.0 && i <= u32::MAX as f64 && i.fract() == 0.0) {
                return Err((source.line(), format!("face {}: vertex index {i} is not valid", index + 1)));
            }
            corners.push(Corner::shared(i as u32, false, false));
        }
        data.push_face(&corners, None, None, place);
        Ok(())
    })
}

/// The `tristrips` element (as in the Stanford models, e.g. igea.ply):
/// each record a `vertex_indices` list of strips separated by -1. Strip
/// `v0 v1 v2 v3 ...` gives triangles `(v0 v1 v2)`, `(v2 v1 v3)`, ...: every
/// other one reversed so that all keep the first one's winding. Triangles
/// with a repeated index are the strip's stitches, not faces, and are
/// left out without a word.
fn read_tristrips(source: &mut Source, element: &Element, data: &mut MeshData) -> Result<(), Fail> {
    let mut strip: Vec<u32> = Vec::new();
    read_index_lists(source, element, |source, index, place, n, kind| {
        strip.clear();
        for _ in 0..n {
            let i = source.scalar(kind)?;
            if i == -1.0 {
                push_strip(&strip, place, data);
                strip.clear();
            } else if i >= 0.0 && i <= u32::MAX as f64 && i.fract() == 0.0 {
                strip.push(i as u32);
            } else {
                return Err((source.line(), format!("strip {}: vertex index {i} is not valid", index + 1)));
            }
        }
        push_strip(&strip, place, data);
        Ok(())
    })
}

/// The triangles of one strip (see [`read_tristrips`]).
fn push_strip(strip: &[u32], place: Place, data: &mut MeshData) {
    for (k, w) in strip.windows(3).enumerate() {
        let [a, b, c] = if k % 2 == 0 { [w[0], w[1], w[2]] } else { [w[1], w[0], w[2]] };
        if a != b && b != c && a != c {
            let corners = [a, b, c].map(|i| Corner::shared(i, false, false));
            data.push_face(&corners, None, None, place);
        }
    }
}

/// The body being read.
enum Source<'a> {
    Ascii(Tokens<'a>),
    Binary { bytes: &'a [u8], at: usize, big: bool },
}

impl Source<'_> {
    /// Refuses counts the bytes left cannot hold (before reserving).
    fn check_room(&self, element: &Element) -> Result<(), Fail> {
        let left = match self {
            Source::Ascii(t) => (t.bytes.len() - t.at) / 2 + 1,
            Source::Binary { bytes, at, .. } => (bytes.len() - at) / element.min_record_bytes().max(1) + 1,
        };
        if element.count > left {
            let what = format!(
                "the header declares {} {} elements, more than the file holds",
                element.count, element.name
            );
            return Err((None, what));
        }
        Ok(())
    }

    /// Where the next record starts.
    fn place(&mut self, index: usize) -> Place {
        match self {
            Source::Ascii(t) => {
                t.skip_space();
                Place::Line(t.line as u32)
            }
            Source::Binary { .. } => Place::Index(index as u32 + 1),
        }
    }

    fn line(&self) -> Option<usize> {
        match self {
            Source::Ascii(t) => Some(t.line),
            Source::Binary { .. } => None,
        }
    }

    fn scalar(&mut self, kind: Scalar) -> Result<f64, Fail> {
        match self {
            Source::Ascii(t) => t.number(),
            Source::Binary { bytes, at, big } => {
                let n = kind.size();
                let b = bytes.get(*at..*at + n).ok_or((None, "the file ends inside its data".to_owned()))?;
                *at += n;
                Ok(decode(kind, b, *big))
            }
        }
    }

    fn count(&mut self, kind: Scalar) -> Result<usize, Fail> {
        let n = self.scalar(kind)?;
        if !(n >= 0.0 && n.fract() == 0.0 && n < 1e9) {
            return Err((self.line(), format!("list length {n} is not valid")));
        }
        Ok(n as usize)
    }

    fn skip(&mut self, element: &Element) -> Result<(), Fail> {
        for p in &element.properties {
            let n = match p.list {
                Some(count) => self.count(count)?,
                None => 1,
            };
            (0..n).try_for_each(|_| self.scalar(p.kind).map(drop))?;
        }
        Ok(())
    }
}

fn decode(kind: Scalar, b: &[u8], big: bool) -> f64 {
    macro_rules! num {
        ($t:ty) => {{
            let a = b.try_into().expect("sized by Scalar::size");
            f64::from(if big { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) })
        }};
    }
    match kind {
        Scalar::I8 => f64::from(b[0] as i8),
        Scalar::U8 => f64::from(b[0]),
        Scalar::I16 => num!(i16),
        Scalar::U16 => num!(u16),
        Scalar::I32 => num!(i32),
        Scalar::U32 => num!(u32),
        Scalar::F32 => num!(f32),
        Scalar::F64 => num!(f64),
    }
}

/// Whitespace-separated numbers with their line numbers.
struct Tokens<'a> {
    bytes: &'a [u8],
    at: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(bytes: &'a [u8], header_lines: usize) -> Tokens<'a> {
        Tokens { bytes, at: 0, line: header_lines + 1 }
    }

    fn skip_space(&mut self) {
        while let Some(&b) = self.bytes.get(self.at).filter(|b| b.is_ascii_whitespace()) {
            self.line += usize::from(b == b'\n');
            self.at += 1;
        }
    }

    fn number(&mut self) -> Result<f64, Fail> {
        self.skip_space();
        let start = self.at;
        while self.bytes.get(self.at).is_some_and(|b| !b.is_ascii_whitespace()) {
            self.at += 1;
        }
        let word = &self.bytes[start..self.at];
        if word.is_empty() {
            return Err((Some(self.line), "the file ends inside its data".into()));
        }
        let text = std::str::from_utf8(word).unwrap_or("");
        text.parse()
            .map_err(|_| (Some(self.line), format!("{:?} is not a number", String::from_utf8_lossy(word))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment a unit square and a triangle\nelement vertex 5\n\
property float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n\
property float s\nproperty float t\nelement face 2\nproperty list uchar int vertex_indices\n\
property uchar flags\nend_header\n0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n\
2 2 0 0 0 1 0.5 0.5\n4 0 1 2 3 7\n3 1 4 2 0\n";

    /// The same mesh in ASCII and in both binary byte orders reads the
    /// same, normals and uvs included.
    #[test]
    fn ascii_and_binary_agree() {
        let ascii = parse_ply(ASCII.as_bytes(), Path::new("a.ply")).unwrap();
        assert_eq!(ascii.positions.len(), 5);
        assert_eq!(ascii.normals, vec![Vec3::Z; 5]);
        assert_eq!(ascii.uvs[2], [1.0, 1.0]);
        assert_eq!(ascii.faces.len(), 2);
        assert_eq!(ascii.faces[1].place, Place::Line(23));
        assert_eq!(ascii.corners_of(&ascii.faces[1])[1], Corner::shared(4, true, true));
        for big in [false, true] {
            let bytes = binary(&ascii, big);
            let b = parse_ply(&bytes, Path::new("b.ply")).unwrap();
            assert_eq!(
                (b.positions.clone(), b.normals.clone(), b.uvs.clone()),
                (ascii.positions.clone(), ascii.normals.clone(), ascii.uvs.clone())
            );
            assert_eq!(b.corners, ascii.corners);
            assert_eq!(b.faces[1].place, Place::Index(2));
        }
    }

    /// Writes `m` as binary PLY (double vertices, int indices, one extra
    /// byte per face to skip).
    fn binary(m: &MeshData, big: bool) -> Vec<u8> {
        let order = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut out = format!(
            "ply\nformat {order} 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
property double nx\nproperty double ny\nproperty double nz\nproperty double u\nproperty double v\n\
element face {}\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n",
            m.positions.len(),
            m.faces.len()
        )
        .into_bytes();
        let f = |x: f64| if big { x.to_be_bytes() } else { x.to_le_bytes() };
        for k in 0..m.positions.len() {
            let (p, n, uv) = (m.positions[k], m.normals[k], m.uvs[k]);
            for x in [p.x, p.y, p.z, n.x, n.y, n.z, uv[0], uv[1]] {
                out.extend(f(x));
            }
        }
        for face in &m.faces {
            out.push(face.corners as u8);
            for c in m.corners_of(face) {
                out.extend(if big {
                    (c.position as i32).to_be_bytes()
                } else {
                    (c.position as i32).to_le_bytes()
                });
            }
            out.push(0);
        }
        out
    }

    /// Strips keep the first triangle's winding, -1 starts a new strip,
    /// and stitching triangles (a repeated index) are left out.
    #[test]
    fn tristrips_become_triangles_of_one_winding() {
        let text = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n\
element tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 1 0\n\
10 1 2 0 3 -1 1 1 2 4 2\n";
        let m = parse_ply(text.as_bytes(), Path::new("s.ply")).unwrap();
        let faces: Vec<Vec<u32>> =
            m.faces.iter().map(|f| m.corners_of(f).iter().map(|c| c.position).collect()).collect();
        assert_eq!(faces, [vec![1, 2, 0], vec![0, 2, 3], vec![2, 1, 4]]);
        assert!(m.faces.iter().all(|f| f.place == Place::Line(15)));
        let (mesh, _) = m
            .build(
                Path::new("s.ply"),
                super::super::SurfaceMode::Groups,
                super::super::SurfaceKey::Group,
                crate::geom::NonPlanar::Split,
            )
            .unwrap();
        assert!(mesh.patches().iter().all(|p| p.normal == Vec3::Z), "one winding");
        assert!((mesh.patches().iter().map(|p| p.area).sum::<f64>() - 1.5).abs() < 1e-12);
        let bad = text.replace("-1 1 1", "-2 1 1");
        let err = parse_ply(bad.as_bytes(), Path::new("s.ply")).unwrap_err().to_string();
        assert!(err.starts_with("s.ply:15: strip 1: vertex index -2 is not valid"), "{err}");
    }

    #[test]
    fn errors_name_the_line_or_the_element() {
        let err = |text: &str| parse_ply(text.as_bytes(), Path::new("e.ply")).unwrap_err().to_string();
        let short = ASCII.replace("3 1 4 2 0\n", "3 1 4\n");
        assert!(err(&short).contains("ends inside its data"), "{}", err(&short));
        let bad = ASCII.replace("3 1 4 2 0", "3 1 9 2 0");
        assert!(err(&bad).starts_with("e.ply:23: vertex index 9 is beyond the 5 given"), "{}", err(&bad));
        let nan = ASCII.replace("2 2 0 0 0 1", "2 x 0 0 0 1");
        assert!(err(&nan).starts_with("e.ply:21: \"x\" is not a number"), "{}", err(&nan));
        let huge = ASCII.replace("element face 2", "element face 4000000000");
        assert!(err(&huge).contains("more than the file holds"), "{}", err(&huge));
        let bytes = binary(&parse_ply(ASCII.as_bytes(), Path::new("a.ply")).unwrap(), false);
        let cut = parse_ply(&bytes[..bytes.len() - 3], Path::new("c.ply")).unwrap_err().to_string();
        assert!(cut.starts_with("c.ply: the file ends inside its data"), "{cut}");
        assert!(err("ply\nformat ascii 1.0\n").contains("end_header"));
    }
}
