//! The film: per-pixel running statistics of radiance samples, in named
//! component layers.
//!
//! Each pixel of each layer keeps the count, mean and sum of squared
//! deviations of its samples per band, updated by Welford's algorithm
//! (Welford 1962; Knuth TAOCP vol. 2, 4.2.2), so the pixel value (the mean)
//! and its uncertainty (the standard error of the mean) are available at
//! any time. Layers hold components of the displayed image: "final" for a
//! plain path tracer, and e.g. "approx" and "true" for the
//! progressive multi-pass method (`I_disp = I_approx + I_true`, Chen, Rushmeier, Miller & Turner 1991).

use crate::material::Rgb;

/// Running statistics of one pixel's samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelStats {
    count: u32,
    mean: Rgb,
    /// Sum of squared deviations from the mean, per band.
    m2: Rgb,
}

impl PixelStats {
    /// Adds one sample (Welford's update).
    pub fn add(&mut self, x: Rgb) {
        self.count += 1;
        let delta = x - self.mean;
        self.mean += delta * (1.0 / self.count as f64);
        self.m2 += delta * (x - self.mean);
    }

    /// Statistics restored from their parts (a checkpoint's bit-exact
    /// copy of [`PixelStats::count`], [`PixelStats::mean`], [`PixelStats::m2`]).
    pub fn from_parts(count: u32, mean: Rgb, m2: Rgb) -> PixelStats {
        PixelStats { count, mean, m2 }
    }

    pub fn count(&self) -> u32 {
        self.count
    }

    /// The sum of squared deviations from the mean, per band (W²/(m⁴ sr²)).
    pub fn m2(&self) -> Rgb {
        self.m2
    }

    /// The sample mean: the pixel's estimate.
    pub fn mean(&self) -> Rgb {
        self.mean
    }

    /// The unbiased sample variance per band (zero below two samples).
    pub fn variance(&self) -> Rgb {
        if self.count < 2 { Rgb::BLACK } else { self.m2 / (self.count - 1) as f64 }
    }

    /// The standard error of the mean, `sqrt(variance / count)`.
    pub fn std_error(&self) -> Rgb {
        if self.count < 2 { Rgb::BLACK } else { (self.variance() / self.count as f64).map(f64::sqrt) }
    }
}

/// A linear RGB image, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Rgb>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> Rgb {
        self.pixels[(y * self.width + x) as usize]
    }

    /// The mean over all pixels.
    pub fn mean(&self) -> Rgb {
        self.pixels.iter().fold(Rgb::BLACK, |a, p| a + *p) / self.pixels.len() as f64
    }
}

/// Filter-weighted radiance sums of one pixel (splatting reconstruction).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Splat {
    /// `sum(w L)` over the samples that reached the pixel.
    pub sum: Rgb,
    /// `sum(w)`.
    pub weight: f64,
}

/// One named component layer: per pixel, the statistics of the samples
/// taken in it (Welford; for adaptive sampling and error images) and the
/// filter-weighted sums of all samples near it (the reconstructed value).
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    name: String,
    pixels: Vec<PixelStats>,
    splats: Vec<Splat>,
}

impl Layer {
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn pixels(&self) -> &[PixelStats] {
        &self.pixels
    }

    pub fn pixels_mut(&mut self) -> &mut [PixelStats] {
        &mut self.pixels
    }

    pub fn splats(&self) -> &[Splat] {
        &self.splats
    }

    pub fn splats_mut(&mut self) -> &mut [Splat] {
        &mut self.splats
    }

    /// Pixel `k`'s value: the filter-weighted mean where samples were
    /// splatted, else the plain mean of its own samples.
    pub fn value(&self, k: usize) -> Rgb {
        let s = self.splats[k];
        if s.weight > 0.0 { s.sum / s.weight } else { self.pixels[k].mean }
    }
}

/// Image-sized layers of pixel statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    layers: Vec<Layer>,
}

impl Film {
    /// A film with one empty layer per name.
    pub fn new(width: u32, height: u32, layer_names: &[&str]) -> Film {
        let n = width as usize * height as usize;
        let layers = layer_names
            .iter()
            .map(|name| Layer {
                name: (*name).into(),
                pixels: vec![PixelStats::default(); n],
                splats: vec![Splat::default(); n],
            })
            .collect();
        Film { width, height, layers }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    pub fn layer(&self, name: &str) -> Option<&Layer> {
        self.layers.iter().find(|l| l.name == name)
    }

    pub fn layer_mut(&mut self, name: &str) -> Option<&mut Layer> {
        self.layers.iter_mut().find(|l| l.name == name)
    }

    fn image(&self, f: impl Fn(usize) -> Rgb) -> Image {
        let n = self.width as usize * self.height as usize;
        Image { width: self.width, height: self.height, pixels: (0..n).map(f).collect() }
    }

    /// A layer's reconstructed image ([`Layer::value`]), if the layer exists.
    pub fn mean_image(&self, layer: &str) -> Option<Image> {
        self.layer(layer).map(|l| self.image(|k| l.value(k)))
    }

    /// The per-pixel standard error of the mean of the samples taken in
    /// each pixel of a layer (an upper bound for the splatted value's).
    pub fn std_error_image(&self, layer: &str) -> Option<Image> {
        self.layer(layer).map(|l| self.image(|k| l.pixels[k].std_error()))
    }

    /// The sum of all layers' values: the displayed image.
    pub fn display_image(&self) -> Image {
        self.image(|k| self.layers.iter().fold(Rgb::BLACK, |a, l| a + l.value(k)))
    }

    /// Total samples taken in a layer.
    pub fn sample_count(&self, layer: &str) -> u64 {
        self.layer(layer).map_or(0, |l| l.pixels.iter().map(|p| p.count as u64).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welford_matches_the_two_pass_formulas() {
        let xs = [1.0, 4.0, 2.5, 1e3, -3.0];
        let mut p = PixelStats::default();
        xs.iter().for_each(|x| p.add(Rgb::splat(*x)));
        let mean = xs.iter().sum::<f64>() / 5.0;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / 4.0;
        assert!((p.mean().r - mean).abs() < 1e-12 && (p.variance().g - var).abs() < 1e-9 * var);
        assert!((p.std_error().b - (var / 5.0).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn display_sums_layers() {
        let mut f = Film::new(2, 1, &["approx", "true"]);
        f.layer_mut("approx").unwrap().pixels_mut()[1].add(Rgb::splat(1.0));
        f.layer_mut("true").unwrap().pixels_mut()[1].add(Rgb::splat(0.5));
        assert_eq!(f.display_image().pixel(1, 0), Rgb::splat(1.5));
        assert!(f.mean_image("final").is_none());
        assert_eq!(f.sample_count("approx"), 1);
    }
}
