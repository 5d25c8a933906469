//! One glTF mesh primitive placed by its node: its triangles in world
//! space, each with its base colour and emitted luminance.
//!
//! Only the `TRIANGLES` mode is read; the others are an error naming the
//! mode. A node whose transform mirrors (negative determinant) reverses
//! the winding, so its triangles' vertices are swapped to keep the front
//! side counter-clockwise (spec 3.7.4). Triangles of zero area are skipped
//! and counted; vertex colours (`COLOR_0`, linear) are averaged over the
//! triangle's three vertices.

use super::texture::Texture;
use crate::geom::{Polygon, PolygonError, Vec3};
use crate::material::Rgb;
use glam::DMat4;
use gltf::mesh::Mode;
use std::collections::HashMap;

/// A world-space triangle, counter-clockwise seen from the front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Triangle {
    pub(super) vertices: [Vec3; 3],
    /// glTF's base colour (linear, per band): factor x vertex colour x
    /// texture.
    pub(super) base_colour: Rgb,
    /// Emitted luminance (cd/m² per band): factor x strength x texture.
    pub(super) emission: Rgb,
}

/// The triangles read from a primitive and how many were skipped as
/// degenerate.
pub(super) struct Triangles {
    pub(super) triangles: Vec<Triangle>,
    pub(super) degenerate: usize,
}

/// The buffers and decoded textures (by image index) of the file.
pub(super) struct Data<'a> {
    pub(super) buffers: &'a [gltf::buffer::Data],
    pub(super) textures: &'a HashMap<usize, Texture>,
}

/// A colour texture as a primitive uses it: the image, the uv set and the
/// sampler's wrap modes.
struct Lookup<'t> {
    texture: &'t Texture,
    uv: Vec<[f32; 2]>,
    wrap: [gltf::texture::WrappingMode; 2],
}

impl Lookup<'_> {
    /// The texel at the uv centroid of the triangle `corners`.
    fn at(&self, corners: [usize; 3]) -> Rgb {
        let mean = |axis: usize| corners.iter().map(|&i| f64::from(self.uv[i][axis])).sum::<f64>() / 3.0;
        self.texture.sample([mean(0), mean(1)], self.wrap)
    }
}

/// Refuses POSITION and index accessors of a type the glTF 2.0
/// specification does not allow for them (3.7.2.1: POSITION is VEC3 of
/// FLOAT; indices are SCALAR of unsigned byte, short or int), which the
/// reader would otherwise reinterpret.
fn check_accessor_types(primitive: &gltf::Primitive) -> Result<(), String> {
    use gltf::accessor::{DataType, Dimensions};
    if let Some(a) = primitive.get(&gltf::Semantic::Positions)
        && (a.dimensions(), a.data_type()) != (Dimensions::Vec3, DataType::F32)
    {
        let found = format!("{:?} of {:?}", a.dimensions(), a.data_type());
        return Err(format!("POSITION accessor {} is {found}; glTF requires Vec3 of F32", a.index()));
    }
    if let Some(a) = primitive.indices() {
        let unsigned = matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32);
        if a.dimensions() != Dimensions::Scalar || !unsigned {
            let found = format!("{:?} of {:?}", a.dimensions(), a.data_type());
            return Err(format!(
                "indices accessor {} is {found}; glTF requires an unsigned Scalar",
                a.index()
            ));
        }
    }
    Ok(())
}

/// Reads `primitive` and places it with `world_from_mesh`.
pub(super) fn read_triangles(
    primitive: &gltf::Primitive,
    world_from_mesh: DMat4,
    data: &Data,
) -> Result<Triangles, String> {
    if primitive.mode() != Mode::Triangles {
        return Err(format!("mode {:?} is not supported (only Triangles)", primitive.mode()));
    }
    check_accessor_types(primitive)?;
    let reader = primitive.reader(|b| data.buffers.get(b.index()).map(|d| d.0.as_slice()));
    let positions: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or("no POSITION data (the attribute is missing or its accessor lies outside its buffer)")?
        .collect();
    let n = positions.len();
    let indices: Vec<usize> = match primitive.indices() {
        None => (0..n).collect(),
        Some(_) => reader
            .read_indices()
            .ok_or("the indices accessor lies outside its buffer")?
            .into_u32()
            .map(|i| i as usize)
            .collect(),
    };
    if !indices.len().is_multiple_of(3) {
        return Err(format!("{} indices is not a whole number of triangles", indices.len()));
    }
    if let Some(bad) = indices.iter().find(|&&i| i >= n) {
        return Err(format!("index {bad} is beyond the {n} vertices"));
    }
    let colours: Option<Vec<[f32; 3]>> = reader.read_colors(0).map(|c| c.into_rgb_f32().collect());
    check_len("COLOR_0", colours.as_ref().map(Vec::len), n)?;
    let material = primitive.material();
    let pbr = material.pbr_metallic_roughness();
    let base_texture = lookup(&reader, pbr.base_color_texture(), data, n)?;
    let emissive_texture = lookup(&reader, material.emissive_texture(), data, n)?;
    let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
    let base_factor = Rgb::new(r, g, b);
    let strength = material.emissive_strength().map_or(1.0, f64::from);
    let emissive_factor = Rgb::from_array(material.emissive_factor().map(f64::from)) * strength;
    let flip = world_from_mesh.determinant() < 0.0;
    let mut out = Triangles { triangles: Vec::with_capacity(indices.len() / 3), degenerate: 0 };
    for (t, c) in indices.chunks_exact(3).enumerate() {
        let corners = if flip { [c[0], c[2], c[1]] } else { [c[0], c[1], c[2]] };
        let vertices =
            corners.map(|i| world_from_mesh.transform_point3(Vec3::from_array(positions[i].map(f64::from))));
        match Polygon::new(&vertices) {
            Ok(_) => {}
            Err(e @ PolygonError::NotFinite { .. }) => return Err(format!("triangle {t}: {e}")),
            Err(_) => {
                out.degenerate += 1;
                continue;
            }
        }
        let vertex_colour = colours.as_ref().map_or(Rgb::WHITE, |c| {
            corners.iter().map(|&i| Rgb::from_array(c[i].map(f64::from))).fold(Rgb::BLACK, |a, b| a + b)
                * (1.0 / 3.0)
        });
        let texel = |l: &Option<Lookup>| l.as_ref().map_or(Rgb::WHITE, |l| l.at(corners));
        out.triangles.push(Triangle {
            vertices,
            base_colour: base_factor * vertex_colour * texel(&base_texture),
            emission: emissive_factor * texel(&emissive_texture),
        });
    }
    Ok(out)
}

fn check_len(what: &str, len: Option<usize>, n: usize) -> Result<(), String> {
    match len {
        Some(len) if len != n => Err(format!("{what} has {len} values for {n} vertices")),
        _ => Ok(()),
    }
}

/// The texture `info` names, with the uv set it reads; None without one.
fn lookup<'t, 'a, 's, F>(
    reader: &gltf::mesh::Reader<'a, 's, F>,
    info: Option<gltf::texture::Info<'a>>,
    data: &Data<'t>,
    n: usize,
) -> Result<Option<Lookup<'t>>, String>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let Some(info) = info else { return Ok(None) };
    let image = info.texture().source().index();
    let texture = data.textures.get(&image).ok_or(format!("image {image} was not loaded"))?;
    let set = info.tex_coord();
    let uv: Vec<[f32; 2]> = reader
        .read_tex_coords(set)
        .ok_or(format!("a texture reads TEXCOORD_{set}, which is missing or lies outside its buffer"))?
        .into_f32()
        .collect();
    check_len(&format!("TEXCOORD_{set}"), Some(uv.len()), n)?;
    let sampler = info.texture().sampler();
    Ok(Some(Lookup { texture, uv, wrap: [sampler.wrap_s(), sampler.wrap_t()] }))
}
