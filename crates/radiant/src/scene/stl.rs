//! STL meshes, binary and ASCII.
//!
//! Binary: an 80-byte header, a little-endian `u32` triangle count, and
//! per triangle a normal, three vertices (`f32` each) and a 2-byte
//! attribute; the length must be exactly `84 + 50 n`. ASCII: `solid NAME`
//! ... `facet normal nx ny nz` `outer loop` `vertex x y z`... `endloop`
//! `endfacet` ... `endsolid`; several solids in one file are groups named
//! after them. The front is the counter-clockwise side of the vertices (as
//! the format asks); facets whose stored normal points against that are
//! counted in a warning. STL shares no vertices, so each facet has its own.

use super::mesh_data::{Corner, MeshData, Place};
use super::obj::{LoadError, LoadErrorKind};
use crate::geom::Vec3;
use std::path::Path;

/// Reads an STL file; facets whose stored normal disagrees with their
/// winding are reported in `warnings`.
pub fn read_stl(path: &Path, warnings: &mut Vec<String>) -> Result<MeshData, LoadError> {
    let bytes =
        crate::io::input::read(path).map_err(|e| LoadError::new(path, None, LoadErrorKind::Read(e)))?;
    parse_stl(&bytes, path, warnings)
}

/// Parses STL bytes (binary when the length fits the header's count, else
/// ASCII); `path` names the file in errors.
pub fn parse_stl(bytes: &[u8], path: &Path, warnings: &mut Vec<String>) -> Result<MeshData, LoadError> {
    let mut data = MeshData::default();
    let mut against = 0;
    let binary_count = bytes.get(80..84).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as usize);
    match binary_count {
        Some(n) if bytes.len() == 84 + 50 * n => binary(&bytes[84..], n, &mut data, &mut against),
        _ if bytes.trim_ascii_start().starts_with(b"solid") => ascii(bytes, &mut data, &mut against)
            .map_err(|(line, m)| LoadError::new(path, Some(line), LoadErrorKind::Invalid(m)))?,
        Some(n) => {
            let message = format!(
                "a binary STL of {n} triangles is {} bytes, but the file has {} (and it is not ASCII STL: no `solid`)",
                84 + 50 * n,
                bytes.len()
            );
            return Err(LoadError::new(path, None, LoadErrorKind::Invalid(message)));
        }
        None => {
            let message = "too short for a binary STL and not ASCII STL (no `solid`)".to_owned();
            return Err(LoadError::new(path, None, LoadErrorKind::Invalid(message)));
        }
    }
    if data.faces.is_empty() {
        return Err(LoadError::new(path, None, LoadErrorKind::Empty));
    }
    if against > 0 {
        warnings.push(format!(
            "{}: {against} facet normal{} against the vertex winding; the winding (counter-clockwise = front) is used",
            path.display(),
            if against == 1 { " points" } else { "s point" }
        ));
    }
    Ok(data)
}

/// Adds a facet, counting a stored normal that opposes its winding.
fn facet(
    data: &mut MeshData,
    normal: Vec3,
    vertices: &[Vec3],
    group: Option<u32>,
    place: Place,
    against: &mut usize,
) {
    let first = data.positions.len() as u32;
    data.positions.extend_from_slice(vertices);
    let corners: Vec<Corner> =
        (0..vertices.len() as u32).map(|k| Corner::shared(first + k, false, false)).collect();
    data.push_face(&corners, group, None, place);
    let winding = crate::geom::newell(vertices);
    *against += usize::from(normal.dot(winding) < 0.0);
}

fn binary(body: &[u8], n: usize, data: &mut MeshData, against: &mut usize) {
    let f = |b: &[u8], k: usize| {
        f64::from(f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]]))
    };
    data.positions.reserve(3 * n);
    for (t, record) in body.chunks_exact(50).enumerate() {
        let v = |k: usize| Vec3::new(f(record, 3 * k), f(record, 3 * k + 1), f(record, 3 * k + 2));
        facet(data, v(0), &[v(1), v(2), v(3)], None, Place::Index(t as u32 + 1), against);
    }
}

fn ascii(bytes: &[u8], data: &mut MeshData, against: &mut usize) -> Result<(), (usize, String)> {
    let text = String::from_utf8_lossy(bytes);
    let (mut group, mut normal, mut start) = (None, Vec3::ZERO, 0);
    let mut loop_vertices = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |w: &str| w.parse::<f64>().map_err(|_| (k + 1, format!("{w:?} is not a number")));
        let xyz = |w: &[&str]| -> Result<Vec3, (usize, String)> {
            match w {
                [x, y, z] => Ok(Vec3::new(number(x)?, number(y)?, number(z)?)),
                _ => Err((k + 1, format!("expected three numbers: `{}`", line.trim()))),
            }
        };
        match words.as_slice() {
            [] | ["endloop"] | ["endsolid", ..] => {}
            ["solid", name @ ..] => group = (!name.is_empty()).then(|| data.name_index(&name.join(" "))),
            ["facet", "normal", rest @ ..] => (normal, start) = (xyz(rest)?, k + 1),
            ["outer", "loop"] => loop_vertices.clear(),
            ["vertex", rest @ ..] => loop_vertices.push(xyz(rest)?),
            ["endfacet"] if loop_vertices.len() < 3 => {
                return Err((k + 1, format!("a facet needs 3 vertices, got {}", loop_vertices.len())));
            }
            ["endfacet"] => facet(data, normal, &loop_vertices, group, Place::Line(start as u32), against),
            _ => return Err((k + 1, format!("unknown STL statement `{}`", line.trim()))),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid top\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n\
   vertex 0 1 0\n  endloop\n endfacet\nendsolid top\nsolid bottom\n facet normal 0 0 1\n  outer loop\n\
   vertex 0 0 -1\n   vertex 0 1 -1\n   vertex 1 0 -1\n  endloop\n endfacet\nendsolid bottom\n";

    fn to_binary(m: &MeshData) -> Vec<u8> {
        let mut out = vec![b's'; 80];
        out.extend((m.faces.len() as u32).to_le_bytes());
        for f in &m.faces {
            out.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
            for c in m.corners_of(f) {
                let p = m.positions[c.position as usize];
                out.extend([p.x, p.y, p.z].iter().flat_map(|x| (*x as f32).to_le_bytes()));
            }
            out.extend([0, 0]);
        }
        out
    }

    /// ASCII solids are groups; the binary twin of the file reads the same
    /// triangles; a normal against the winding is counted.
    #[test]
    fn ascii_and_binary_agree() {
        let mut warnings = Vec::new();
        let a = parse_stl(ASCII.as_bytes(), Path::new("a.stl"), &mut warnings).unwrap();
        assert_eq!(a.names, ["top", "bottom"]);
        assert_eq!((a.faces[1].group, a.faces[1].place), (Some(1), Place::Line(11)));
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("1 facet normal points against"), "{warnings:?}");
        let bytes = to_binary(&a);
        let b = parse_stl(&bytes, Path::new("b.stl"), &mut warnings).unwrap();
        assert_eq!((b.positions, b.corners), (a.positions, a.corners));
        assert_eq!(warnings.len(), 1, "zero normals are not counted");
        let e = parse_stl(&bytes[..bytes.len() - 1], Path::new("c.stl"), &mut warnings).unwrap_err();
        assert!(
            e.to_string().contains("a binary STL of 2 triangles is 184 bytes, but the file has 183"),
            "{e}"
        );
        let e = parse_stl(
            ASCII.replace("vertex 1 0 0", "vertex 1 0").as_bytes(),
            Path::new("d.stl"),
            &mut warnings,
        );
        assert!(e.unwrap_err().to_string().starts_with("d.stl:5: expected three numbers"));
    }
}
