//! Image files: OpenEXR (linear `f32` RGB, via the `exr` crate) and PNG
//! (8-bit sRGB, via the `image` crate).
//!
//! Files are written atomically: to a temporary file in the target's
//! directory, then renamed over the target, so a reader (a viewer watching
//! progress images) never sees a half-written file.

use super::AtomicFile;
use crate::render::Image;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why an image could not be written or read.
#[derive(Debug, Error)]
pub enum ImageWriteError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Encode { path: PathBuf, message: String },
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.0031308 { 12.92 * linear } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 }
}

/// Writes the bytes `write` produces to `path` through an [`AtomicFile`]
/// (one temporary file per writer, removed on failure, stale ones of
/// killed runs cleaned up).
fn atomically(
    path: &Path,
    write: impl FnOnce(&mut AtomicFile) -> Result<(), String>,
) -> Result<(), ImageWriteError> {
    let encode = |message: String| ImageWriteError::Encode { path: path.into(), message };
    let mut file = AtomicFile::create(path).map_err(|e| encode(e.to_string()))?;
    write(&mut file).map_err(encode)?;
    file.commit().map_err(|e| encode(e.to_string()))
}

/// Writes linear RGB as 32-bit float OpenEXR (RLE in 64 x 64 tiles). The
/// tiles are compressed in parallel but written in increasing order, so
/// the bytes do not depend on which thread finished first.
pub fn write_exr(path: &Path, image: &Image) -> Result<(), ImageWriteError> {
    use exr::prelude::*;
    let w = image.width as usize;
    let encoding = Encoding { line_order: LineOrder::Increasing, ..Encoding::FAST_LOSSLESS };
    let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
        let p: crate::material::Rgb = image.pixels[y * w + x];
        (p.r as f32, p.g as f32, p.b as f32)
    });
    let exr = exr::prelude::Image::from_encoded_channels((w, image.height as usize), encoding, channels);
    atomically(path, |file| exr.write().to_buffered(file).map_err(|e| e.to_string()))
}

/// Writes several named RGB images of one size into one multi-part
/// OpenEXR file (atomically): the first is the one [`read_exr`] and most
/// viewers show, the others are named layers (e.g. a render's component
/// images).
pub fn write_exr_layers(path: &Path, layers: &[(&str, &Image)]) -> Result<(), ImageWriteError> {
    use exr::prelude::*;
    let Some((_, first)) = layers.first() else {
        return Err(ImageWriteError::Encode { path: path.into(), message: "no layers".into() });
    };
    let (w, h) = (first.width as usize, first.height as usize);
    let rgb = |image: &crate::render::Image| {
        let image = image.clone();
        SpecificChannels::rgb(move |p: Vec2<usize>| {
            let c = image.pixels[p.y() * image.width as usize + p.x()];
            (c.r as f32, c.g as f32, c.b as f32)
        })
    };
    let parts: Vec<_> = layers
        .iter()
        .filter(|(_, image)| image.width as usize == w && image.height as usize == h)
        .map(|(name, image)| {
            Layer::new((w, h), LayerAttributes::named(*name), Encoding::FAST_LOSSLESS, rgb(image))
        })
        .collect();
    let attributes = ImageAttributes::new(IntegerBounds::from_dimensions((w, h)));
    let exr = exr::prelude::Image::from_layers(attributes, parts);
    atomically(path, |file| exr.write().to_buffered(file).map_err(|e| e.to_string()))
}

/// Reads the RGB channels of an OpenEXR file (for comparisons with
/// reference images).
pub fn read_exr(path: &Path) -> Result<Image, ImageWriteError> {
    use exr::prelude::*;
    let encode = |message: String| ImageWriteError::Encode { path: path.into(), message };
    let read = read_first_rgba_layer_from_file(
        path,
        |size, _| (size.width(), vec![crate::material::Rgb::BLACK; size.width() * size.height()]),
        |(w, pixels), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            pixels[pos.y() * *w + pos.x()] = crate::material::Rgb::new(r as f64, g as f64, b as f64);
        },
    )
    .map_err(|e| encode(e.to_string()))?;
    let size = read.layer_data.size;
    let (_, pixels) = read.layer_data.channel_data.pixels;
    Ok(crate::render::Image { width: size.width() as u32, height: size.height() as u32, pixels })
}

/// Writes 8-bit sRGB PNG after scaling by `2^exposure_stops`; values are
/// clamped to [0, 1] and dithering is not applied.
pub fn write_png(path: &Path, image: &Image, exposure_stops: f64) -> Result<(), ImageWriteError> {
    let scale = exposure_stops.exp2();
    let mut bytes = Vec::with_capacity(image.pixels.len() * 3);
    for p in &image.pixels {
        for c in p.to_array() {
            bytes.push((srgb_encode((c * scale).clamp(0.0, 1.0)) * 255.0).round() as u8);
        }
    }
    write_png_rgb8(path, image.width, image.height, bytes)
}

/// Writes 8-bit sRGB bytes (row-major, RGB interleaved, top row first) as
/// PNG, atomically.
pub fn write_png_rgb8(path: &Path, width: u32, height: u32, bytes: Vec<u8>) -> Result<(), ImageWriteError> {
    atomically(path, |file| {
        let buffer = ::image::RgbImage::from_raw(width, height, bytes)
            .ok_or_else(|| "pixel count does not match the image size".to_string())?;
        buffer.write_to(file, ::image::ImageFormat::Png).map_err(|e| e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Rgb;

    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("radiant-io-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn exr_round_trips_and_png_is_srgb() {
        let dir = scratch_dir("image");
        let image = Image {
            width: 3,
            height: 2,
            pixels: (0..6).map(|k| Rgb::new(k as f64 * 0.25, 1e-3, 20.0)).collect(),
        };
        let exr_path = dir.join("a.exr");
        write_exr(&exr_path, &image).unwrap();
        let back = read_exr(&exr_path).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        for (a, b) in image.pixels.iter().zip(&back.pixels) {
            assert!((*a - *b).map(f64::abs).max_component() < 1e-6 * a.max_component());
        }
        let png_path = dir.join("a.png");
        write_png(&png_path, &image, -1.0).unwrap();
        let png = ::image::open(&png_path).unwrap().to_rgb8();
        // Pixel 1: r = 0.25 linear, exposure -1 stop -> 0.125 -> sRGB 0.389.
        assert_eq!(png.get_pixel(1, 0)[0], (srgb_encode(0.125) * 255.0).round() as u8);
        assert_eq!(png.get_pixel(1, 0)[2], 255, "clamped");
        let leftovers = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".tmp"))
            .count();
        assert_eq!(leftovers, 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Row 11 of issue 13: the tiles of an EXR were written in the order
    /// the threads finished them, so one image gave different files.
    #[test]
    fn regression_row11_exr_bytes_do_not_depend_on_threads() {
        let dir = scratch_dir("exr-order");
        let (width, height) = (300, 200);
        let pixels =
            (0..width * height).map(|k| Rgb::new((k % 97) as f64, (k % 13) as f64 * 0.1, 0.5)).collect();
        let image = Image { width, height, pixels };
        let write = |threads: usize, name: &str| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| write_exr(&dir.join(name), &image)).unwrap();
            std::fs::read(dir.join(name)).unwrap()
        };
        let first = write(1, "1.exr");
        for k in 0..6 {
            assert!(write(4, &format!("4-{k}.exr")) == first, "run {k} on 4 threads differs");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn errors_name_the_file() {
        let image = Image { width: 1, height: 1, pixels: vec![Rgb::WHITE] };
        let err = write_png(Path::new("/nonexistent-dir/x.png"), &image, 0.0).unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir/x.png"));
    }
}
