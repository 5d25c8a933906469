//! glTF colour textures, decoded once and sampled once per triangle.
//!
//! Base colour and emissive textures hold sRGB-encoded values (glTF 2.0
//! spec 3.9.2, 3.9.5); they are decoded to linear with the IEC 61966-2-1
//! transfer function when loaded. Alpha is ignored (radiant's surfaces are
//! opaque). A triangle's colour is the texel nearest to the mean of its
//! three vertices' texture coordinates (its uv centroid), after the
//! sampler's wrap modes; glTF's uv origin is the image's top-left corner
//! (spec 3.7.2.1), as is the image's first row.

use crate::material::Rgb;
use gltf::texture::WrappingMode;

/// A decoded texture in linear RGB, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Texture {
    width: usize,
    height: usize,
    texels: Vec<Rgb>,
}

/// The sRGB decoding function (IEC 61966-2-1) of an encoded value in [0, 1].
pub(super) fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 { encoded / 12.92 } else { ((encoded + 0.055) / 1.055).powf(2.4) }
}

impl Texture {
    /// Decodes PNG or JPEG bytes (the format is read from the data).
    pub(super) fn decode(bytes: &[u8]) -> Result<Texture, String> {
        let image = image::load_from_memory(bytes).map_err(|e| format!("cannot decode the image: {e}"))?;
        let rgb = image.to_rgb32f();
        let (width, height) = (rgb.width() as usize, rgb.height() as usize);
        if width == 0 || height == 0 {
            return Err("the image is empty".into());
        }
        let texels = rgb.pixels().map(|p| Rgb::from_array(p.0.map(|c| srgb_decode(f64::from(c))))).collect();
        Ok(Texture { width, height, texels })
    }

    /// The texel nearest to `uv` (wrapped by `wrap`, per axis).
    pub(super) fn sample(&self, uv: [f64; 2], wrap: [WrappingMode; 2]) -> Rgb {
        let x = texel_index(uv[0], wrap[0], self.width);
        let y = texel_index(uv[1], wrap[1], self.height);
        self.texels[y * self.width + x]
    }
}

/// The texel holding coordinate `t` on an axis of `n` texels; texel `i`
/// covers `[i / n, (i + 1) / n)`.
fn texel_index(t: f64, wrap: WrappingMode, n: usize) -> usize {
    let t = match wrap {
        WrappingMode::ClampToEdge => t.clamp(0.0, 1.0),
        WrappingMode::Repeat => t - t.floor(),
        WrappingMode::MirroredRepeat => {
            let m = t - 2.0 * (0.5 * t).floor();
            if m > 1.0 { 2.0 - m } else { m }
        }
    };
    ((t * n as f64) as usize).min(n - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode_png(rgb: &[[u8; 3]], width: u32) -> Vec<u8> {
        let raw: Vec<u8> = rgb.iter().flatten().copied().collect();
        let image = image::RgbImage::from_raw(width, rgb.len() as u32 / width, raw).unwrap();
        let mut bytes = std::io::Cursor::new(Vec::new());
        image.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        bytes.into_inner()
    }

    /// The decoder inverts the workspace's sRGB encoder.
    #[test]
    fn srgb_decode_inverts_encode() {
        for k in 0..=100 {
            let x = k as f64 / 100.0;
            assert!((srgb_decode(crate::io::srgb_encode(x)) - x).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn samples_the_nearest_texel_from_the_top_left() {
        let png = encode_png(&[[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]], 2);
        let t = Texture::decode(&png).unwrap();
        let clamp = [WrappingMode::ClampToEdge; 2];
        assert_eq!(t.sample([0.25, 0.25], clamp), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(t.sample([0.75, 0.25], clamp), Rgb::new(0.0, 1.0, 0.0));
        assert_eq!(t.sample([0.25, 0.75], clamp), Rgb::new(0.0, 0.0, 1.0));
        assert_eq!(t.sample([7.0, 7.0], clamp), Rgb::WHITE, "clamped to the last texel");
    }

    #[test]
    fn wrap_modes_fold_coordinates() {
        assert_eq!(texel_index(1.25, WrappingMode::Repeat, 4), 1);
        assert_eq!(texel_index(-0.25, WrappingMode::Repeat, 4), 3);
        assert_eq!(texel_index(1.25, WrappingMode::MirroredRepeat, 4), 3);
        assert_eq!(texel_index(-0.25, WrappingMode::MirroredRepeat, 4), 1);
        assert_eq!(texel_index(-3.0, WrappingMode::ClampToEdge, 4), 0);
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(Texture::decode(b"not an image").is_err());
    }
}
