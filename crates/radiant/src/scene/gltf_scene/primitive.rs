//! One glTF mesh primitive placed by its node: its triangles in world
//! space, each with its corners' shading normals (`NORMAL`, mapped by the
//! inverse transpose of the node's transform) and texture coordinates, its
//! base colour factor and emitted luminance.
//!
//! Only the `TRIANGLES` mode is read; the others are an error naming the
//! mode. A node whose transform mirrors (negative determinant) reverses
//! the winding, so its triangles' vertices are swapped to keep the front
//! side counter-clockwise (spec 3.7.4). Triangles of zero area are skipped
//! and counted; vertex colours (`COLOR_0`, linear) are averaged over the
//! triangle's three vertices (over the primitive when a base colour
//! texture is bound). Emissive textures are looked up once per triangle,
//! at the nearest texel to its uv centroid (an emitter's radiance is one
//! per surface).

use crate::geom::{Polygon, PolygonError, Vec3};
use crate::material::{Bitmap, Encoding, NormalMap, Rgb, Texture, UvTransform, Wrap};
use glam::{DMat3, DMat4};
use gltf::mesh::Mode;
use gltf::texture::WrappingMode;
use std::collections::HashMap;
use std::sync::Arc;

/// A world-space triangle, counter-clockwise seen from the front, with
/// its corners' shading normals and texture coordinates where the file
/// gives them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Triangle {
    pub(super) vertices: [Vec3; 3],
    /// `NORMAL`, in world space (unit).
    pub(super) normals: Option<[Vec3; 3]>,
    /// The base colour texture's uv set (else the normal texture's,
    /// `TEXCOORD_0` without either).
    pub(super) uvs: Option<[[f64; 2]; 3]>,
    /// glTF's base colour factor x vertex colour (linear, per band); the
    /// base colour texture is bound to the material ([`base_texture`]).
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

/// The buffers and decoded images (by image index and the encoding they
/// were decoded with) of the file.
pub(super) struct Data<'a> {
    pub(super) buffers: &'a [gltf::buffer::Data],
    pub(super) images: &'a HashMap<(usize, Encoding), Arc<Bitmap>>,
}

/// radiant's wrap mode for a glTF sampler's.
fn wrap_of(mode: WrappingMode) -> Wrap {
    match mode {
        WrappingMode::ClampToEdge => Wrap::Clamp,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
        WrappingMode::Repeat => Wrap::Repeat,
    }
}

/// The texture `info` names as a radiant texture (its image decoded, the
/// sampler's wrap along `s` for both axes, nearest texels when `nearest`
/// or the sampler's magnification filter says so, else bilinear).
fn texture_of(
    texture: gltf::Texture,
    encoding: Encoding,
    data: &Data,
    nearest: bool,
) -> Result<Texture, String> {
    let image = texture.source().index();
    let bitmap = data.images.get(&(image, encoding)).ok_or(format!("image {image} was not loaded"))?.clone();
    let sampler = texture.sampler();
    let nearest = nearest || sampler.mag_filter() == Some(gltf::texture::MagFilter::Nearest);
    Ok(Texture::Bitmap { bitmap, wrap: wrap_of(sampler.wrap_s()), to_uv: UvTransform::default(), nearest })
}

/// The base colour texture of `material`, its texels scaled by `scale`
/// (per band), or None without one.
pub(super) fn base_texture(
    material: &gltf::Material,
    data: &Data,
    scale: Rgb,
) -> Result<Option<Texture>, String> {
    let Some(info) = material.pbr_metallic_roughness().base_color_texture() else { return Ok(None) };
    Ok(Some(texture_of(info.texture(), Encoding::ByFormat, data, false)?.scaled(scale)))
}

/// The normal map of `material` (its texture's texels linear, as the
/// spec requires), or None without one.
pub(super) fn normal_map(material: &gltf::Material, data: &Data) -> Result<Option<NormalMap>, String> {
    let Some(info) = material.normal_texture() else { return Ok(None) };
    let texture = texture_of(info.texture(), Encoding::Linear, data, false)?;
    Ok(Some(NormalMap { texture, scale: f64::from(info.scale()) }))
}

/// An emissive texture as a primitive uses it: the texture and its uv
/// set, looked up once per triangle at the nearest texel.
struct Lookup {
    texture: Texture,
    uv: Vec<[f32; 2]>,
}

impl Lookup {
    /// The texel at the uv centroid of the triangle `corners`.
    fn at(&self, corners: [usize; 3]) -> Rgb {
        let mean = |axis: usize| corners.iter().map(|&i| f64::from(self.uv[i][axis])).sum::<f64>() / 3.0;
        self.texture.eval([mean(0), mean(1)])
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
    let normals: Option<Vec<[f32; 3]>> = reader.read_normals().map(Iterator::collect);
    check_len("NORMAL", normals.as_ref().map(Vec::len), n)?;
    let material = primitive.material();
    let pbr = material.pbr_metallic_roughness();
    let textured = pbr.base_color_texture();
    // One uv set per vertex: the base colour texture's, else the normal
    // texture's (a normal texture on another set than the base colour's
    // reads the base colour's).
    let normal_set = material.normal_texture().map(|info| info.tex_coord());
    let uv_set = textured.as_ref().map(|info| info.tex_coord()).or(normal_set).unwrap_or(0);
    let uvs = tex_coords(&reader, uv_set, n, textured.is_some() || normal_set.is_some())?;
    let emissive_texture = match material.emissive_texture() {
        None => None,
        Some(info) => Some(Lookup {
            texture: texture_of(info.texture(), Encoding::ByFormat, data, true)?,
            uv: tex_coords(&reader, info.tex_coord(), n, true)?.unwrap_or_default(),
        }),
    };
    let [r, g, b, _] = pbr.base_color_factor().map(f64::from);
    let base_factor = Rgb::new(r, g, b);
    let strength = material.emissive_strength().map_or(1.0, f64::from);
    let emissive_factor = Rgb::from_array(material.emissive_factor().map(f64::from)) * strength;
    let colour_of = |i: usize| colours.as_ref().map_or(Rgb::WHITE, |c| Rgb::from_array(c[i].map(f64::from)));
    // With a texture bound to the material, vertex colours are averaged
    // over the primitive (one material per primitive and colour).
    let primitive_colour = (textured.is_some() && colours.is_some())
        .then(|| (0..n).map(colour_of).fold(Rgb::BLACK, |a, b| a + b) * (1.0 / n.max(1) as f64));
    let flip = world_from_mesh.determinant() < 0.0;
    let normal_matrix = DMat3::from_mat4(world_from_mesh).inverse().transpose();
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
        let vertex_colour = primitive_colour.unwrap_or_else(|| {
            corners.iter().map(|&i| colour_of(i)).fold(Rgb::BLACK, |a, b| a + b) * (1.0 / 3.0)
        });
        let emission = emissive_texture.as_ref().map_or(Rgb::WHITE, |l| l.at(corners));
        let normal = |i: usize| {
            let n = normals.as_ref().map(|n| Vec3::from_array(n[i].map(f64::from)))?;
            (normal_matrix * n).try_normalize()
        };
        let corner_normals = corners.map(normal);
        out.triangles.push(Triangle {
            vertices,
            normals: corner_normals.iter().all(Option::is_some).then(|| corner_normals.map(Option::unwrap)),
            uvs: uvs.as_ref().map(|uv| corners.map(|i| uv[i].map(f64::from))),
            base_colour: base_factor * vertex_colour,
            emission: emissive_factor * emission,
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

/// The uv set `set` (None when absent and not `required`).
fn tex_coords<'a, 's, F>(
    reader: &gltf::mesh::Reader<'a, 's, F>,
    set: u32,
    n: usize,
    required: bool,
) -> Result<Option<Vec<[f32; 2]>>, String>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
{
    let Some(uv) = reader.read_tex_coords(set) else {
        return match required {
            true => {
                Err(format!("a texture reads TEXCOORD_{set}, which is missing or lies outside its buffer"))
            }
            false => Ok(None),
        };
    };
    let uv: Vec<[f32; 2]> = uv.into_f32().collect();
    check_len(&format!("TEXCOORD_{set}"), Some(uv.len()), n)?;
    Ok(Some(uv))
}
