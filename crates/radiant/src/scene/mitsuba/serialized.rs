//! Mitsuba's `serialized` mesh files: zlib streams of indexed triangle
//! meshes, several to a file, with an end-of-file table of their offsets.
//!
//! The layout, from the format description in Mitsuba 3's
//! `src/shapes/serialized.cpp` (all little-endian): a `u16` magic `0x041C`
//! and a `u16` version, then a zlib stream. Versions 3 and 4: a `u32` flag
//! word (`0x1` normals, `0x2` texture coordinates, `0x8` vertex colours,
//! `0x2000` double precision), the shape's name as a NUL-terminated string
//! (version 4 only), `u64` vertex and triangle counts, then the positions,
//! normals, uvs and colours as arrays (3, 3, 2, 3 numbers per vertex) and
//! three `u32` indices per triangle. Version 5: the flag word (low bits
//! `0x1` normals, `0x2` tangents, `0x4` uvs; `0x1000` single precision),
//! the name as a `u32` length and its bytes, `u64` counts of vertices,
//! triangles, surface points and normal groups, 8 `f32` per vertex
//! (position, normal or encoded frame, uv) and 4 `u32` per triangle (three
//! indices and a BSDF index). The file ends with each mesh's offset (`u64`,
//! `u32` in version 3) and a `u32` mesh count; `shape_index` picks one.

use crate::geom::Vec3;
use crate::scene::mesh_data::{Corner, MeshData, Place};
use crate::scene::obj::{LoadError, LoadErrorKind};
use flate2::read::ZlibDecoder;
use std::io::Read;
use std::path::Path;

const MAGIC: u16 = 0x041C;

/// The meshes in a `serialized` file.
pub fn serialized_count(bytes: &[u8]) -> Result<usize, String> {
    let (_, version) = header(bytes)?;
    let count = tail_u32(bytes)? as usize;
    let entry = if version >= 4 { 8 } else { 4 };
    if count == 0 || count.saturating_mul(entry) + 4 > bytes.len() {
        return Err(format!("the end-of-file table gives {count} meshes, which the file cannot hold"));
    }
    Ok(count)
}

/// Reads mesh `shape_index` of a `serialized` file.
pub fn read_serialized(path: &Path, shape_index: usize) -> Result<MeshData, LoadError> {
    let bytes =
        crate::io::input::read(path).map_err(|e| LoadError::new(path, None, LoadErrorKind::Read(e)))?;
    parse_serialized(&bytes, shape_index).map_err(|m| LoadError::new(path, None, LoadErrorKind::Invalid(m)))
}

/// Parses mesh `shape_index` of `serialized` bytes.
pub fn parse_serialized(bytes: &[u8], shape_index: usize) -> Result<MeshData, String> {
    let (_, version) = header(bytes)?;
    let offset = match shape_index {
        0 => 0,
        k => {
            let count = serialized_count(bytes)?;
            if k >= count {
                return Err(format!(
                    "shape_index {k} is out of range: the file holds {count} meshes (0..{})",
                    count - 1
                ));
            }
            mesh_offset(bytes, version, count, k)?
        }
    };
    let (_, v) = header(bytes.get(offset..).ok_or("a mesh offset lies beyond the file")?)?;
    let stream = ZlibDecoder::new(&bytes[offset + 4..]);
    let mut r = Stream(stream);
    let data = match v {
        3 | 4 => legacy(&mut r, v),
        5 => version5(&mut r),
        other => Err(format!("unsupported serialized version {other} (3, 4 and 5 are read)")),
    }?;
    r.finish()?;
    Ok(data)
}

fn header(bytes: &[u8]) -> Result<(u16, u16), String> {
    let b = bytes.get(..4).ok_or("too short for a serialized mesh")?;
    let (magic, version) = (u16::from_le_bytes([b[0], b[1]]), u16::from_le_bytes([b[2], b[3]]));
    if magic != MAGIC {
        return Err(format!("not a Mitsuba serialized mesh (magic {magic:#06x}, expected {MAGIC:#06x})"));
    }
    Ok((magic, version))
}

fn tail_u32(bytes: &[u8]) -> Result<u32, String> {
    let b = bytes.get(bytes.len().saturating_sub(4)..).filter(|b| b.len() == 4).ok_or("too short")?;
    Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// The byte offset of mesh `k` from the end-of-file table.
fn mesh_offset(bytes: &[u8], version: u16, count: usize, k: usize) -> Result<usize, String> {
    let n = bytes.len();
    let offset = if version >= 4 {
        let at = n - 4 - 8 * (count - k);
        u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes")) as usize
    } else {
        let at = n - 4 * (count - k + 1);
        u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes")) as usize
    };
    if offset.checked_add(4).is_none_or(|end| end > n) {
        return Err(format!("mesh {k} starts at byte {offset}, beyond the file's {n}"));
    }
    Ok(offset)
}

/// The decompressed stream, read in place.
struct Stream<R: Read>(R);

impl<R: Read> Stream<R> {
    /// Exactly `n` bytes; memory grows with what the stream really holds,
    /// so a header claiming absurd counts fails on its data, not on an
    /// allocation.
    fn bytes(&mut self, n: usize) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        (&mut self.0)
            .take(n as u64)
            .read_to_end(&mut out)
            .map_err(|e| format!("the compressed data is damaged: {e}"))?;
        if out.len() < n {
            return Err("the mesh data ends early".into());
        }
        Ok(out)
    }

    /// Reads the rest of the stream, so that zlib's checksum is verified.
    fn finish(&mut self) -> Result<(), String> {
        std::io::copy(&mut self.0, &mut std::io::sink())
            .map_err(|e| format!("the compressed data is damaged: {e}"))?;
        Ok(())
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.bytes(4)?.try_into().expect("4 bytes")))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.bytes(8)?.try_into().expect("8 bytes")))
    }

    /// `n` numbers of `f32` or (`double`) `f64`.
    fn floats(&mut self, n: usize, double: bool) -> Result<Vec<f64>, String> {
        let size = if double { 8 } else { 4 };
        let raw = self.bytes(n.checked_mul(size).ok_or("counts overflow")?)?;
        Ok(match double {
            true => raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect(),
            false => {
                raw.chunks_exact(4).map(|c| f64::from(f32::from_le_bytes(c.try_into().expect("4")))).collect()
            }
        })
    }

    fn u32s(&mut self, n: usize) -> Result<Vec<u32>, String> {
        let raw = self.bytes(n.checked_mul(4).ok_or("counts overflow")?)?;
        Ok(raw.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().expect("4"))).collect())
    }

    fn counts(&mut self) -> Result<(usize, usize), String> {
        let (v, f) = (self.u64()?, self.u64()?);
        if v > u32::MAX as u64 || f > u32::MAX as u64 {
            return Err(format!("{v} vertices and {f} triangles are beyond what radiant reads (2^32)"));
        }
        Ok((v as usize, f as usize))
    }
}

fn vec3s(values: &[f64]) -> Vec<Vec3> {
    values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

fn legacy<R: Read>(r: &mut Stream<R>, version: u16) -> Result<MeshData, String> {
    let flags = r.u32()?;
    if version == 4 {
        while r.bytes(1)?[0] != 0 {}
    }
    let (nv, nf) = r.counts()?;
    let double = flags & 0x2000 != 0;
    let mut data = MeshData { positions: vec3s(&r.floats(3 * nv, double)?), ..MeshData::default() };
    if flags & 0x1 != 0 {
        data.normals = vec3s(&r.floats(3 * nv, double)?);
    }
    if flags & 0x2 != 0 {
        data.uvs = r.floats(2 * nv, double)?.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    }
    if flags & 0x8 != 0 {
        r.floats(3 * nv, double)?;
    }
    let indices = r.u32s(3 * nf)?;
    triangles(&mut data, indices.chunks_exact(3));
    Ok(data)
}

fn version5<R: Read>(r: &mut Stream<R>) -> Result<MeshData, String> {
    let flags = r.u32()?;
    let name_len = r.u32()? as usize;
    r.bytes(name_len)?;
    if flags & 0x1000 == 0 {
        return Err("a version 5 mesh must be single precision (flag 0x1000)".into());
    }
    let (nv, nf) = r.counts()?;
    let (_points, _groups) = (r.u64()?, r.u64()?);
    let records = r.floats(8 * nv, false)?;
    let (normals, tangents, uvs) = (flags & 0x1 != 0, flags & 0x2 != 0, flags & 0x4 != 0);
    let mut data = MeshData::default();
    for v in records.chunks_exact(8) {
        data.positions.push(Vec3::new(v[0], v[1], v[2]));
        if normals && !tangents {
            data.normals.push(Vec3::new(v[3], v[4], v[5]));
        }
        if uvs {
            data.uvs.push([v[6], v[7]]);
        }
    }
    let faces = r.u32s(4 * nf)?;
    triangles(&mut data, faces.chunks_exact(4).map(|f| &f[..3]));
    Ok(data)
}

fn triangles<'a>(data: &mut MeshData, faces: impl Iterator<Item = &'a [u32]>) {
    let (normals, uvs) = (!data.normals.is_empty(), !data.uvs.is_empty());
    for (k, f) in faces.enumerate() {
        let corners = [0, 1, 2].map(|i| Corner::shared(f[i], normals, uvs));
        data.push_face(&corners, None, None, Place::Index(k as u32 + 1));
    }
}

/// Writes meshes as a version 4 `serialized` file (for tests and the
/// test corpus): single precision, normals and uvs when the mesh has them.
pub fn write_serialized(meshes: &[&MeshData]) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::new();
    let mut offsets = Vec::new();
    for m in meshes {
        offsets.push(out.len() as u64);
        out.extend(MAGIC.to_le_bytes());
        out.extend(4u16.to_le_bytes());
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        let flags = 0x1000 | u32::from(!m.normals.is_empty()) | (u32::from(!m.uvs.is_empty()) << 1);
        let mut raw = flags.to_le_bytes().to_vec();
        raw.extend(b"radiant\0");
        raw.extend((m.positions.len() as u64).to_le_bytes());
        raw.extend((m.faces.len() as u64).to_le_bytes());
        let f32s =
            |raw: &mut Vec<u8>, xs: &[f64]| xs.iter().for_each(|x| raw.extend((*x as f32).to_le_bytes()));
        m.positions.iter().for_each(|p| f32s(&mut raw, &p.to_array()));
        m.normals.iter().for_each(|n| f32s(&mut raw, &n.to_array()));
        m.uvs.iter().for_each(|uv| f32s(&mut raw, uv));
        for f in &m.faces {
            m.corners_of(f).iter().take(3).for_each(|c| raw.extend(c.position.to_le_bytes()));
        }
        z.write_all(&raw).expect("writing to memory");
        out.extend(z.finish().expect("writing to memory"));
    }
    offsets.iter().for_each(|o| out.extend(o.to_le_bytes()));
    out.extend((meshes.len() as u32).to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron(shift: f64) -> MeshData {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z]
                .into_iter()
                .map(|p| p + Vec3::splat(shift))
                .collect(),
            normals: vec![Vec3::Z; 4],
            uvs: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.5]],
            ..MeshData::default()
        };
        for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
            m.push_face(&f.map(|i| Corner::shared(i, true, true)), None, None, Place::Index(0));
        }
        m
    }

    /// Two meshes written and read back by index, with their normals and
    /// uvs; a bad index and damaged data are errors, not panics.
    #[test]
    fn meshes_round_trip_by_shape_index() {
        let (a, b) = (tetrahedron(0.0), tetrahedron(2.0));
        let bytes = write_serialized(&[&a, &b]);
        assert_eq!(serialized_count(&bytes), Ok(2));
        for (k, m) in [(0, &a), (1, &b)] {
            let back = parse_serialized(&bytes, k).unwrap();
            assert_eq!((&back.positions, &back.normals, &back.uvs), (&m.positions, &m.normals, &m.uvs));
            assert_eq!(back.corners, m.corners);
            assert_eq!(back.faces[3].place, Place::Index(4));
        }
        assert!(parse_serialized(&bytes, 2).unwrap_err().contains("out of range"));
        let mut damaged = bytes.clone();
        damaged[10] ^= 0xff;
        assert!(parse_serialized(&damaged, 0).is_err());
        assert!(parse_serialized(&bytes[..30], 0).is_err());
        assert!(parse_serialized(b"PK\x03\x04", 0).unwrap_err().contains("magic"));
    }
}
