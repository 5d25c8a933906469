//! Preview frames: what the solver publishes ([`Source`]) and what the
//! server shows ([`Frame`]: linear RGB layers, encoded to PNG on request).
//!
//! A frame is made on the server's worker thread, never on the solver's:
//! a radiosity source is rendered there through the camera with a few
//! samples per pixel (in the worker's own one-thread pool), a film
//! snapshot is reduced to its images and convergence figures.

use radiant::io::{CellMesh, srgb_encode};
use radiant::render::{
    Budget, Camera, FINAL_LAYER, Film, Filter, Flow, Image, PixelStats, RadiosityView, RenderOptions,
    render_radiosity,
};
use std::sync::Arc;

/// Samples per pixel of a radiosity preview frame: enough to antialias
/// the element edges, cheap next to a shot.
const PREVIEW_SPP: u32 = 2;

/// What the solver publishes.
pub enum Source {
    /// A snapshot of the camera pass's film.
    Film(Film),
    /// The radiosity solution so far (display radiosity B_e + ρ_e × ambient
    /// per element, W/m², `bands` per element), to be seen through `camera`.
    Radiosity { cells: Arc<CellMesh>, bands: usize, display: Vec<f64>, camera: Box<Camera>, filter: Filter },
    /// Pictures to be drawn on the worker (e.g. false-colour fields).
    Picture(super::PictureJob),
}

/// Drawn images for a frame: colour layers (linear RGB, shown), value
/// layers (one number per pixel in every channel, read by `/pixel`) and
/// lines saying what the colours mean.
pub struct Picture {
    pub layers: Vec<(String, Image)>,
    pub values: Vec<(String, Image)>,
    pub legend: Vec<String>,
}

/// One preview image and its layers.
pub struct Frame {
    pub id: u64,
    pub width: u32,
    pub height: u32,
    /// Linear RGB layers: "final" (the displayed image), "stddev" (its
    /// standard error), then the film's component layers if it has several.
    layers: Vec<(String, Image)>,
    /// Pictures: a value per pixel per named quantity (see [`Picture`]).
    values: Vec<(String, Image)>,
    pub legend: Vec<String>,
    /// Camera pass: fraction of pixels whose standard error of luminance
    /// is at most `accuracy` × their luminance (at least 2 samples).
    pub converged_fraction: f64,
    /// Camera pass: RMS standard error of luminance / mean luminance.
    pub noise: f64,
}

impl Frame {
    /// Turns a source into frame `id` (`None` if a radiosity source could
    /// not be rendered). `accuracy` is the relative error a converged
    /// pixel has.
    pub fn new(id: u64, source: Source, accuracy: f64) -> Option<Frame> {
        match source {
            Source::Film(film) => Some(Frame::of_film(id, &film, accuracy)),
            Source::Radiosity { cells, bands, display, camera, filter } => {
                let view = RadiosityView::new(&cells, bands, &display);
                let options = RenderOptions {
                    budget: Budget::Samples(PREVIEW_SPP),
                    filter,
                    ..RenderOptions::default()
                };
                let output = render_radiosity(&view, &camera, &options, &mut |_, _| Flow::Continue).ok()?;
                Some(Frame::of_film(id, &output.film, accuracy))
            }
            Source::Picture(draw) => draw().and_then(|p| Frame::of_picture(id, p)),
        }
    }

    /// A frame of drawn layers (the first one's size; `None` if empty).
    fn of_picture(id: u64, picture: Picture) -> Option<Frame> {
        let Picture { layers, values, legend } = picture;
        let (width, height) = layers.first().map(|(_, image)| (image.width, image.height))?;
        Some(Frame { id, width, height, layers, values, legend, converged_fraction: 0.0, noise: 0.0 })
    }

    fn of_film(id: u64, film: &Film, accuracy: f64) -> Frame {
        let mut layers =
            vec![("final".to_string(), film.display_image()), ("stddev".to_string(), std_error(film))];
        if film.layers().len() > 1 {
            layers.extend(
                film.layers().iter().filter_map(|l| Some((l.name().to_string(), film.mean_image(l.name())?))),
            );
        }
        let pixels = film.layer(FINAL_LAYER).or(film.layers().first()).map_or(&[][..], |l| l.pixels());
        let (converged_fraction, noise) = convergence(pixels, accuracy);
        let (values, legend) = (Vec::new(), Vec::new());
        Frame {
            id,
            width: film.width(),
            height: film.height(),
            layers,
            values,
            legend,
            converged_fraction,
            noise,
        }
    }

    pub fn layer_names(&self) -> Vec<String> {
        self.layers.iter().map(|(name, _)| name.clone()).collect()
    }

    fn layer(&self, name: &str) -> Option<&Image> {
        self.layers.iter().find(|(n, _)| n == name).map(|(_, image)| image)
    }

    /// At pixel (x, y): the linear values (W/(m² sr), RGB) of every
    /// layer, or for a picture with value layers those values (all three
    /// channels the same).
    pub fn pixel(&self, x: u32, y: u32) -> Option<Vec<(String, [f64; 3])>> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let layers = if self.values.is_empty() { &self.layers } else { &self.values };
        Some(layers.iter().map(|(name, image)| (name.clone(), image.pixel(x, y).to_array())).collect())
    }

    /// A layer as 8-bit sRGB PNG after scaling by 2^exposure (clamped to
    /// [0, 1], as `radiant::io::write_png`).
    pub fn png(&self, layer: &str, exposure: f64) -> Option<Vec<u8>> {
        use image::ImageEncoder;
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        let image = self.layer(layer)?;
        let scale = exposure.exp2();
        let bytes: Vec<u8> = image
            .pixels
            .iter()
            .flat_map(|p| p.to_array())
            .map(|c| (srgb_encode((c * scale).clamp(0.0, 1.0)) * 255.0).round() as u8)
            .collect();
        let mut out = Vec::new();
        let encoder = PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive);
        encoder.write_image(&bytes, image.width, image.height, image::ExtendedColorType::Rgb8).ok()?;
        Some(out)
    }
}

/// The standard error of the displayed image: of the sum of the layers,
/// whose samples are independent, `sqrt(Σ se_l²)` per band.
fn std_error(film: &Film) -> Image {
    let n = film.width() as usize * film.height() as usize;
    let mut sum = vec![radiant::material::Rgb::BLACK; n];
    for layer in film.layers() {
        for (s, p) in sum.iter_mut().zip(layer.pixels()) {
            let se = p.std_error();
            *s += se * se;
        }
    }
    Image {
        width: film.width(),
        height: film.height(),
        pixels: sum.into_iter().map(|s| s.map(f64::sqrt)).collect(),
    }
}

/// (Converged-pixel fraction, relative RMS noise) of a layer's pixels.
fn convergence(pixels: &[PixelStats], accuracy: f64) -> (f64, f64) {
    if pixels.is_empty() {
        return (0.0, 0.0);
    }
    let n = pixels.len() as f64;
    let converged = pixels
        .iter()
        .filter(|p| p.count() >= 2 && p.std_error().luminance() <= accuracy * p.mean().luminance())
        .count();
    let mean = pixels.iter().map(|p| p.mean().luminance()).sum::<f64>() / n;
    let square_error = pixels.iter().map(|p| p.std_error().luminance().powi(2)).sum::<f64>() / n;
    let noise = if mean > 0.0 { square_error.sqrt() / mean } else { 0.0 };
    (converged as f64 / n, noise)
}

#[cfg(test)]
mod tests {
    use super::*;
    use radiant::material::Rgb;

    /// A 2 x 1 film: pixel 0 constant (converged, zero error), pixel 1
    /// alternating 0 and 2 (mean 1, standard error 1/sqrt(n)).
    fn film(samples: u32) -> Film {
        let mut film = Film::new(2, 1, &[FINAL_LAYER]);
        let Some(layer) = film.layer_mut(FINAL_LAYER) else { unreachable!() };
        for k in 0..samples {
            layer.pixels_mut()[0].add(Rgb::splat(0.5));
            layer.pixels_mut()[1].add(Rgb::splat(if k % 2 == 0 { 0.0 } else { 2.0 }));
        }
        film
    }

    #[test]
    fn convergence_counts_pixels_below_the_relative_error() {
        // 4 samples of {0, 2}: variance 4/3, standard error sqrt(1/3) ≈ 0.577.
        let f = Frame::of_film(1, &film(4), 0.05);
        assert_eq!(f.converged_fraction, 0.5);
        let expected = ((1.0_f64 / 3.0) / 2.0).sqrt() / 0.75;
        assert!((f.noise - expected).abs() < 1e-12, "{} vs {expected}", f.noise);
        assert_eq!(Frame::of_film(1, &film(4), 0.6).converged_fraction, 1.0);
    }

    #[test]
    fn layers_pixels_and_png() {
        let f = Frame::of_film(7, &film(4), 0.05);
        assert_eq!(f.layer_names(), ["final", "stddev"]);
        let values = f.pixel(1, 0).unwrap_or_default();
        assert_eq!(values[1].0, "stddev");
        assert!((values[1].1[0] - (1.0_f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(f.pixel(2, 0).is_none(), "out of the image");
        let png = f.png("final", 0.0).unwrap_or_default();
        assert_eq!(&png[1..4], b"PNG");
        let decoded = image::load_from_memory(&png).map(|i| i.to_rgb8()).ok();
        // No splats: pixel 0 shows its plain mean 0.5, sRGB 0.7354 -> 188.
        let expected = (srgb_encode(0.5) * 255.0).round() as u8;
        assert_eq!(expected, 188);
        assert_eq!(decoded.map(|i| i.get_pixel(0, 0).0[0]), Some(expected));
        assert!(f.png("nope", 0.0).is_none());
    }
}
