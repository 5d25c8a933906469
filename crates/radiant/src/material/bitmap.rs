//! Images as shading data: linear RGB texels, read from OpenEXR, Radiance
//! HDR, PNG or JPEG, looked up with wrap modes and bilinear filtering.
//!
//! 8-bit formats (PNG, JPEG) hold sRGB-encoded values unless the caller
//! says they are linear (Mitsuba's `raw`, glTF's non-colour textures); they
//! are decoded with the IEC 61966-2-1 transfer function once, when read.
//! Float formats (EXR, HDR) are linear. Rows are stored from the top, so
//! texture coordinate `v = 0` is the image's first row (Mitsuba 3 and glTF
//! both put the uv origin at the top-left corner).

use super::Rgb;
use std::fmt;
use std::path::Path;

/// How coordinates outside `[0, 1]` are folded back.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// Periodic.
    #[default]
    Repeat,
    /// Periodic with every other period mirrored.
    Mirror,
    /// The edge texel continues outwards.
    Clamp,
}

impl Wrap {
    /// The mode for a Mitsuba `wrap_mode` name.
    pub fn from_name(name: &str) -> Option<Wrap> {
        match name {
            "repeat" => Some(Wrap::Repeat),
            "mirror" => Some(Wrap::Mirror),
            "clamp" => Some(Wrap::Clamp),
            _ => None,
        }
    }

    /// The texel index for integer position `i` on an axis of `n` texels.
    fn index(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        let k = match self {
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m < n { m } else { 2 * n - 1 - m }
            }
        };
        k as usize
    }
}

/// A linear-RGB image, rows from the top.
#[derive(Clone, PartialEq)]
pub struct Bitmap {
    width: usize,
    height: usize,
    texels: Vec<Rgb>,
    /// Where it came from (for messages and `Debug`).
    name: String,
}

/// Whether 8-bit data are sRGB-encoded colours or linear values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// sRGB for 8-bit formats, linear for float formats.
    ByFormat,
    /// Linear whatever the format (normal maps, roughness, masks given raw).
    Linear,
}

/// The sRGB decoding function (IEC 61966-2-1) of an encoded value in [0, 1].
pub fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.04045 { encoded / 12.92 } else { ((encoded + 0.055) / 1.055).powf(2.4) }
}

impl Bitmap {
    /// An image of `width * height` texels (row-major from the top).
    pub fn new(
        width: usize,
        height: usize,
        texels: Vec<Rgb>,
        name: impl Into<String>,
    ) -> Result<Bitmap, String> {
        let name = name.into();
        if width == 0 || height == 0 || texels.len() != width * height {
            return Err(format!("{name}: {width} x {height} image with {} texels", texels.len()));
        }
        if let Some(t) = texels.iter().find(|t| !t.is_finite()) {
            return Err(format!("{name}: a texel is not finite ({t:?})"));
        }
        Ok(Bitmap { width, height, texels, name })
    }

    /// Reads an image file: OpenEXR (`.exr`) by its extension, anything
    /// else by its content (PNG, JPEG, Radiance HDR).
    pub fn read(path: &Path, encoding: Encoding) -> Result<Bitmap, String> {
        let name = path.display().to_string();
        let is_exr = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        if is_exr {
            let image = crate::io::read_exr(path).map_err(|e| e.to_string())?;
            return Bitmap::new(image.width as usize, image.height as usize, image.pixels, name);
        }
        let bytes = crate::io::input::read(path).map_err(|e| format!("{name}: cannot read the file: {e}"))?;
        Bitmap::decode(&bytes, encoding, name)
    }

    /// Decodes PNG, JPEG or Radiance HDR bytes (the format is read from
    /// the data).
    pub fn decode(bytes: &[u8], encoding: Encoding, name: impl Into<String>) -> Result<Bitmap, String> {
        let name = name.into();
        let image =
            image::load_from_memory(bytes).map_err(|e| format!("{name}: cannot decode the image: {e}"))?;
        let float = matches!(image.color(), image::ColorType::Rgb32F | image::ColorType::Rgba32F);
        let srgb = !float && encoding == Encoding::ByFormat;
        let rgb = image.to_rgb32f();
        let decode = |c: f32| if srgb { srgb_decode(f64::from(c)) } else { f64::from(c) };
        let texels = rgb.pixels().map(|p| Rgb::from_array(p.0.map(decode))).collect();
        Bitmap::new(rgb.width() as usize, rgb.height() as usize, texels, name)
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Texel `(x, y)` after wrapping each index.
    pub fn texel(&self, x: i64, y: i64, wrap: Wrap) -> Rgb {
        self.texels[wrap.index(y, self.height) * self.width + wrap.index(x, self.width)]
    }

    /// The texels, row-major from the top.
    pub fn texels(&self) -> &[Rgb] {
        &self.texels
    }

    /// Bilinear interpolation at continuous texel coordinates `(x, y)`
    /// (texel `(i, j)` is centred at `(i + 0.5, j + 0.5)`).
    pub fn bilinear(&self, x: f64, y: f64, wrap: Wrap) -> Rgb {
        let (x, y) = (x - 0.5, y - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (i, j) = (x0 as i64, y0 as i64);
        let row = |j: i64| self.texel(i, j, wrap) * (1.0 - fx) + self.texel(i + 1, j, wrap) * fx;
        row(j) * (1.0 - fy) + row(j + 1) * fy
    }

    /// Bilinear lookup at texture coordinates `uv` (`[0, 1]^2` spans the
    /// image, `v = 0` at the top).
    pub fn eval_uv(&self, uv: [f64; 2], wrap: Wrap) -> Rgb {
        self.bilinear(uv[0] * self.width as f64, uv[1] * self.height as f64, wrap)
    }

    /// The image with every texel multiplied by `scale` (per band; finite
    /// for finite texels).
    pub fn scaled(&self, scale: Rgb) -> Bitmap {
        let texels = self.texels.iter().map(|t| *t * scale).collect();
        Bitmap { texels, name: self.name.clone(), ..*self }
    }

    /// The mean of all texels.
    pub fn mean(&self) -> Rgb {
        self.texels.iter().fold(Rgb::BLACK, |a, t| a + *t) / self.texels.len() as f64
    }
}

/// A bitmap's name and size; its texels are too many to print.
impl fmt::Debug for Bitmap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Bitmap({:?}, {} x {}, mean {:?})", self.name, self.width, self.height, self.mean())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_two() -> Bitmap {
        let t = vec![Rgb::splat(0.0), Rgb::splat(1.0), Rgb::splat(2.0), Rgb::splat(3.0)];
        Bitmap::new(2, 2, t, "test").unwrap()
    }

    #[test]
    fn bilinear_hits_texel_centres_and_blends_between() {
        let b = two_by_two();
        assert_eq!(b.bilinear(0.5, 0.5, Wrap::Clamp), Rgb::splat(0.0));
        assert_eq!(b.bilinear(1.5, 1.5, Wrap::Clamp), Rgb::splat(3.0));
        assert_eq!(b.bilinear(1.0, 1.0, Wrap::Clamp), Rgb::splat(1.5));
        assert_eq!(b.eval_uv([0.5, 0.25], Wrap::Clamp), Rgb::splat(0.5));
        // Repeat blends the last column with the first.
        assert_eq!(b.bilinear(2.0, 0.5, Wrap::Repeat), Rgb::splat(0.5));
    }

    #[test]
    fn wrap_modes_fold_indices() {
        assert_eq!(Wrap::Repeat.index(5, 4), 1);
        assert_eq!(Wrap::Repeat.index(-1, 4), 3);
        assert_eq!(Wrap::Mirror.index(4, 4), 3);
        assert_eq!(Wrap::Mirror.index(-1, 4), 0);
        assert_eq!(Wrap::Clamp.index(-7, 4), 0);
    }

    #[test]
    fn png_is_decoded_from_srgb_unless_linear() {
        let raw = vec![128u8, 128, 128];
        let image = image::RgbImage::from_raw(1, 1, raw).unwrap();
        let mut bytes = std::io::Cursor::new(Vec::new());
        image.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        let srgb = Bitmap::decode(bytes.get_ref(), Encoding::ByFormat, "a").unwrap();
        let linear = Bitmap::decode(bytes.get_ref(), Encoding::Linear, "a").unwrap();
        assert!((srgb.texel(0, 0, Wrap::Clamp).r - srgb_decode(128.0 / 255.0)).abs() < 1e-6);
        assert!((linear.texel(0, 0, Wrap::Clamp).r - 128.0 / 255.0).abs() < 1e-6);
        assert!(Bitmap::decode(b"not an image", Encoding::ByFormat, "x").is_err());
    }
}
