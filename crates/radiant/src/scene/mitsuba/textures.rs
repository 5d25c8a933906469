//! Mitsuba 3 texture plugins mapped onto [`Texture`], and BSDF parameters
//! that may be textured.
//!
//! | Mitsuba | radiant |
//! |---|---|
//! | `bitmap` | [`Texture::Bitmap`]: `filename` (PNG, JPEG, EXR, HDR; found as every file name is), `raw` (false: 8-bit images are sRGB-decoded), `filter_type` (bilinear, nearest; Mitsuba 0.6's mip-mapped `trilinear` and `ewa` read as bilinear, which they are under magnification), `wrap_mode` (repeat, mirror, clamp), `to_uv` |
//! | `checkerboard` | [`Texture::Checkerboard`]: `color0` (0.4), `color1` (0.2), `to_uv` |
//!
//! A texture is given in place (`<texture name="reflectance" type=...>`)
//! or by reference to a top-level `<texture id=...>` (`<ref
//! name="reflectance" id=.../>`). `to_uv` is read as Mitsuba 3 reads a 4 x
//! 4 transform for uv: `u' = m00 u + m01 v + m03`, `v' = m10 u + m11 v +
//! m13` (checked against Mitsuba 3.9: `<translate x=...>` moves `u`, the
//! third row and column are dropped).

use super::MitsubaError;
use super::reader::Reader;
use crate::material::{Bitmap, Encoding, Param, Rgb, Texture, UvTransform, Wrap};
use roxmltree::Node;
use std::sync::Arc;

/// Texture plugins this importer knows.
pub(super) const SUPPORTED: &str = "bitmap, checkerboard";

impl Reader<'_> {
    /// The texture bound to property `name` of `node`, if it is one: a
    /// nested `<texture name=...>` or a `<ref name=... id=...>` to a
    /// `<texture id=...>` (in this file or an included one).
    pub(super) fn texture_prop(&self, node: Node, name: &str) -> Result<Option<Texture>, MitsubaError> {
        match self.prop(node, name)? {
            Some(p) if p.has_tag_name("texture") => self.texture(p).map(Some),
            _ => Ok(None),
        }
    }

    /// A colour parameter that may be textured: the constant (or
    /// `default`), and the texture pushed onto `bindings` as `param`.
    pub(super) fn color_param(
        &self,
        node: Node,
        name: &str,
        param: Param,
        default: Rgb,
        bindings: &mut Vec<(Param, Texture)>,
    ) -> Result<Rgb, MitsubaError> {
        if let Some(t) = self.texture_prop(node, name)? {
            bindings.push((param, t));
            return Ok(default);
        }
        Ok(self.color(node, name)?.unwrap_or(default))
    }

    /// A fraction parameter that may be textured (a texture's luminance).
    pub(super) fn float_param(
        &self,
        node: Node,
        name: &str,
        param: Param,
        default: f64,
        bindings: &mut Vec<(Param, Texture)>,
    ) -> Result<f64, MitsubaError> {
        if let Some(t) = self.texture_prop(node, name)? {
            bindings.push((param, t));
            return Ok(default);
        }
        Ok(self.float(node, name)?.unwrap_or(default))
    }

    /// A `<texture>` element.
    fn texture(&self, node: Node) -> Result<Texture, MitsubaError> {
        let kind = self.need(node, "type")?;
        let to_uv = self.to_uv(node)?;
        match kind.as_str() {
            "checkerboard" => Ok(Texture::Checkerboard {
                color0: self.color(node, "color0")?.unwrap_or(Rgb::splat(0.4)),
                color1: self.color(node, "color1")?.unwrap_or(Rgb::splat(0.2)),
                to_uv,
            }),
            "bitmap" => {
                let file = self
                    .string(node, "filename")?
                    .ok_or_else(|| self.error(node, "bitmap texture needs `filename`"))?;
                let encoding = if self.boolean(node, "raw")? { Encoding::Linear } else { Encoding::ByFormat };
                let path = self.resolve_path(node, &file)?;
                let bitmap =
                    Bitmap::read(&path, encoding).map_err(|e| self.error(node, format!("bitmap: {e}")))?;
                let wrap_name = self.string(node, "wrap_mode")?.unwrap_or_else(|| "repeat".into());
                let wrap = Wrap::from_name(&wrap_name).ok_or_else(|| {
                    self.error(node, format!("wrap_mode {wrap_name:?} unknown (repeat, mirror, clamp)"))
                })?;
                let nearest = match self.string(node, "filter_type")?.as_deref() {
                    // Mitsuba 0.6's mip-mapped filters: bilinear under
                    // magnification, so read as bilinear (no mip maps here).
                    None | Some("bilinear" | "trilinear" | "ewa") => false,
                    Some("nearest") => true,
                    Some(other) => {
                        let known = "bilinear, nearest; trilinear and ewa read as bilinear";
                        return Err(self.error(node, format!("filter_type {other:?} unknown ({known})")));
                    }
                };
                Ok(Texture::Bitmap { bitmap: Arc::new(bitmap), wrap, to_uv, nearest })
            }
            other => {
                Err(self
                    .error(node, format!("unsupported texture plugin {other:?} (supported: {SUPPORTED})")))
            }
        }
    }

    /// `to_uv` as a 2-D affine map (see the module notes).
    fn to_uv(&self, node: Node) -> Result<UvTransform, MitsubaError> {
        let m = self.transform(node, "to_uv")?;
        let row = |i: usize| [m.col(0)[i], m.col(1)[i], m.col(3)[i]];
        Ok(UvTransform([row(0), row(1)]))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{MitsubaScene, parse_mitsuba};
    use crate::geom::Vec3;
    use crate::material::{Material, Rgb, srgb_decode};
    use std::path::Path;

    fn scene(body: &str, file: &Path) -> Result<MitsubaScene, super::MitsubaError> {
        let text = format!(
            r#"<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="6"/></film></sensor>
{body}
</scene>"#
        );
        parse_mitsuba(&text, file)
    }

    fn reflectance(m: &Material, uv: [f64; 2]) -> Rgb {
        match m.at(uv).into_owned() {
            Material::Lambertian(l) => l.reflectance,
            other => panic!("{other:?}"),
        }
    }

    /// A top-level checkerboard by reference, with `to_uv` scale then
    /// translate (Mitsuba 3: `u' = 2 u + 0.25`), on a rectangle whose uv
    /// follows Mitsuba's `((x + 1) / 2, (y + 1) / 2)`.
    #[test]
    fn checkerboard_by_reference_with_to_uv() {
        let body = r#"
<texture type="checkerboard" id="checks"><rgb name="color0" value="0.1"/><rgb name="color1" value="0.7"/>
<transform name="to_uv"><scale x="2" y="2"/><translate x="0.25"/></transform></texture>
<bsdf type="diffuse" id="floor"><ref name="reflectance" id="checks"/></bsdf>
<shape type="rectangle"><ref id="floor"/></shape>"#;
        let s = scene(body, Path::new("t.xml")).unwrap();
        let m = &s.scene.materials()[0].material;
        assert!(m.is_textured());
        // u' = 2 * 0.05 + 0.25 = 0.35, v' = 0.2: both below one half.
        assert_eq!(reflectance(m, [0.05, 0.1]), Rgb::splat(0.1));
        // u' = 2 * 0.15 + 0.25 = 0.55: above; v' below.
        assert_eq!(reflectance(m, [0.15, 0.1]), Rgb::splat(0.7));
        let a = s.scene.vertex_attributes();
        let patch = &s.scene.mesh().patches()[0];
        for (c, v) in patch.polygon.vertices().iter().enumerate() {
            assert_eq!(a.uvs(0).unwrap()[c], [0.5 * (v.x + 1.0), 0.5 * (v.y + 1.0)]);
        }
        assert!(a.normals(0).is_none());
    }

    /// A nested 2 x 1 bitmap: 8-bit texels are sRGB-decoded unless `raw`;
    /// `nearest` picks texels; an unknown wrap mode is an error naming the
    /// line, a texture where none is read stands in as its mean (warned).
    #[test]
    fn bitmaps_decode_filter_and_refuse() {
        let dir = std::env::temp_dir().join(format!("radiant-mitsuba-bitmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        image::RgbImage::from_raw(2, 1, vec![255, 0, 0, 0, 0, 128])
            .unwrap()
            .save(dir.join("two.png"))
            .unwrap();
        let file = dir.join("t.xml");
        let bsdf = |props: &str| {
            format!(
                r#"<bsdf type="diffuse" id="b"><texture type="bitmap" name="reflectance">
<string name="filename" value="two.png"/>{props}</texture></bsdf>
<shape type="rectangle"><ref id="b"/></shape>"#
            )
        };
        let s = scene(&bsdf(r#"<string name="filter_type" value="nearest"/>"#), &file).unwrap();
        let m = &s.scene.materials()[0].material;
        assert_eq!(reflectance(m, [0.25, 0.5]), Rgb::new(1.0, 0.0, 0.0));
        // 8-bit texels reach [0, 1] in f32 (the image crate), then decode.
        let level = f64::from(128.0f32 / 255.0);
        assert_eq!(reflectance(m, [0.75, 0.5]).b, srgb_decode(level));
        let raw = scene(
            &bsdf(r#"<boolean name="raw" value="true"/><string name="filter_type" value="nearest"/>"#),
            &file,
        )
        .unwrap();
        let b = reflectance(&raw.scene.materials()[0].material, [0.75, 0.5]).b;
        assert_eq!(b, level);
        // Bilinear, repeat: halfway between the texel centres the colours mix.
        let mixed = reflectance(m, [0.5, 0.5]);
        assert_eq!(mixed, m.at([0.5, 0.5]).split().weak);
        let e = scene(&bsdf(r#"<string name="wrap_mode" value="spiral"/>"#), &file).unwrap_err();
        assert!(e.to_string().contains("t.xml:5") && e.to_string().contains("spiral"), "{e}");
        let alpha = r#"<bsdf type="roughconductor" id="b">
<texture type="checkerboard" name="alpha"/></bsdf>
<shape type="rectangle"><ref id="b"/></shape>"#;
        let w = scene(alpha, &file).unwrap().warnings.join("\n");
        assert!(w.contains("t.xml:6") && w.contains("for `alpha`") && w.contains("uniform"), "{w}");
        let e = scene(r#"<bsdf type="diffuse" id="b"><ref name="reflectance" id="nothing"/></bsdf>"#, &file)
            .unwrap_err();
        assert!(e.to_string().contains("nothing"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// An OBJ's `vt`/`vn` reach the scene: uv with `v` flipped, normals
    /// through the inverse transpose of a non-uniform `to_world`, and
    /// reversed by `flip_normals`.
    #[test]
    fn obj_attributes_follow_the_transform() {
        let dir = std::env::temp_dir().join(format!("radiant-mitsuba-objattr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 1 0 1\nvn 0 0 1\nvn 0 0 1\nf 1/1/1 2/2/2 3/3/3\n";
        std::fs::write(dir.join("tri.obj"), obj).unwrap();
        let file = dir.join("t.xml");
        let shape = |flip: &str| {
            format!(
                r#"<shape type="obj"><string name="filename" value="tri.obj"/>{flip}
<transform name="to_world"><scale x="2" y="1" z="1"/></transform></shape>"#
            )
        };
        for (flip, sign) in [("", 1.0), (r#"<boolean name="flip_normals" value="true"/>"#, -1.0)] {
            let s = scene(&shape(flip), &file).unwrap();
            let (mesh, a) = (s.scene.mesh(), s.scene.vertex_attributes());
            let p = &mesh.patches()[0];
            let corner = p.polygon.vertices().iter().position(|v| *v == Vec3::ZERO).unwrap();
            // (1, 0, 1) under the inverse transpose of diag(2, 1, 1).
            let expected = sign * Vec3::new(0.5, 0.0, 1.0).normalize();
            assert!((a.normals(0).unwrap()[corner] - expected).length() < 1e-12);
            assert_eq!(a.uvs(0).unwrap()[corner], [0.0, 1.0]);
            let top = p.polygon.vertices().iter().position(|v| *v == Vec3::Y).unwrap();
            assert_eq!(a.uvs(0).unwrap()[top], [0.0, 0.0]);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
