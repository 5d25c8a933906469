//! The film: per-pixel running statistics of radiance samples, in named
//! component layers that an integrator declares and the film develops
//! into the displayed image.
//!
//! Each pixel of each camera layer keeps the count, mean and sum of
//! squared deviations of its samples per band, updated by Welford's
//! algorithm (Welford 1962; Knuth TAOCP vol. 2, 4.2.2), so the pixel value
//! (the mean) and its uncertainty (the standard error of the mean) are
//! available at any time, and the filter-weighted sums of the samples
//! splatted near it. A light layer holds the sums of light-tracing splats,
//! which may land on any pixel; its value is the sum over the number of
//! light paths traced (each path is one sample of the whole image).
//!
//! An integrator's [`FilmLayout`] names the layers and the [`Term`]s the
//! displayed image is developed from: "final" alone for a plain path
//! tracer; for the progressive multi-pass method (Chen et al. 1991) the
//! components `I_disp = I_approx + I_true`, where a term may give way to
//! another layer once that one has samples in the pixel (the radiosity
//! estimate of the interreflections to the Monte Carlo one).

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

/// What a layer accumulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerKind {
    /// Camera samples: per-pixel statistics and filter-weighted splats.
    Camera,
    /// Light-tracing splats onto any pixel, normalised by the number of
    /// light paths traced.
    Light,
}

/// One named component layer: per pixel, the statistics of the samples
/// taken in it (Welford; for adaptive sampling and error images) and the
/// filter-weighted sums of all samples near it (the reconstructed value);
/// for a light layer, the splatted sums and the light paths traced.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    name: String,
    kind: LayerKind,
    pixels: Vec<PixelStats>,
    splats: Vec<Splat>,
    light_paths: u64,
}

impl Layer {
    fn new(name: &str, kind: LayerKind, n: usize) -> Layer {
        let pixels = vec![PixelStats::default(); n];
        Layer { name: name.into(), kind, pixels, splats: vec![Splat::default(); n], light_paths: 0 }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn kind(&self) -> LayerKind {
        self.kind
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

    /// Light paths traced into a light layer (0 for camera layers).
    pub fn light_paths(&self) -> u64 {
        self.light_paths
    }

    /// Counts `n` more light paths (their splats are in the sums).
    pub fn add_light_paths(&mut self, n: u64) {
        self.light_paths += n;
    }

    /// Pixel `k`'s value: for a camera layer the filter-weighted mean where
    /// samples were splatted, else the plain mean of its own samples; for
    /// a light layer the splat sum per light path.
    pub fn value(&self, k: usize) -> Rgb {
        let s = self.splats[k];
        match self.kind {
            LayerKind::Light if self.light_paths == 0 => Rgb::BLACK,
            LayerKind::Light => s.sum / self.light_paths as f64,
            LayerKind::Camera if s.weight > 0.0 => s.sum / s.weight,
            LayerKind::Camera => self.pixels[k].mean,
        }
    }

    /// True when pixel `k` has an estimate (a sample or splat of its own,
    /// or for a light layer any light path).
    pub fn has_samples(&self, k: usize) -> bool {
        match self.kind {
            LayerKind::Light => self.light_paths > 0,
            LayerKind::Camera => self.pixels[k].count > 0 || self.splats[k].weight > 0.0,
        }
    }
}

/// One term of the displayed image: a layer's value, left out of a pixel
/// once the layer `unless` names has samples there (the estimate that
/// supersedes it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Term {
    pub layer: String,
    pub unless: Option<String>,
}

impl Term {
    /// A layer always shown.
    pub fn shown(layer: &str) -> Term {
        Term { layer: layer.into(), unless: None }
    }

    /// A layer shown until `by` has samples in the pixel.
    pub fn superseded(layer: &str, by: &str) -> Term {
        Term { layer: layer.into(), unless: Some(by.into()) }
    }
}

/// The layers an integrator writes and how the film develops them: the
/// displayed image is the sum of the [`Term`]s; layers in no term are
/// component images (and trial statistics) only.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FilmLayout {
    pub layers: Vec<(String, LayerKind)>,
    pub develop: Vec<Term>,
}

impl FilmLayout {
    /// Camera layers, every one shown.
    pub fn camera(names: &[&str]) -> FilmLayout {
        FilmLayout {
            layers: names.iter().map(|n| (n.to_string(), LayerKind::Camera)).collect(),
            develop: names.iter().map(|n| Term::shown(n)).collect(),
        }
    }
}

/// Image-sized layers of pixel statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    layers: Vec<Layer>,
    /// Layer index and superseding layer index of each displayed term.
    develop: Vec<(usize, Option<usize>)>,
}

/// A layout whose terms name layers it lacks, or that repeats a name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("film layout {0:?} repeats a layer or develops one it does not have")]
pub struct LayoutError(pub FilmLayout);

impl Film {
    /// A film with one empty camera layer per name, the display their sum.
    ///
    /// # Panics
    /// If a name repeats.
    pub fn new(width: u32, height: u32, layer_names: &[&str]) -> Film {
        Film::with_layout(width, height, &FilmLayout::camera(layer_names)).expect("distinct layer names")
    }

    /// An empty film of `layout`.
    pub fn with_layout(width: u32, height: u32, layout: &FilmLayout) -> Result<Film, LayoutError> {
        let n = width as usize * height as usize;
        let layers: Vec<Layer> =
            layout.layers.iter().map(|(name, kind)| Layer::new(name, *kind, n)).collect();
        let index = |name: &str| layers.iter().position(|l| l.name == name);
        let repeated = (1..layers.len()).any(|k| index(&layers[k].name) != Some(k));
        let develop: Option<Vec<(usize, Option<usize>)>> = layout
            .develop
            .iter()
            .map(|t| {
                let unless = match &t.unless {
                    Some(u) => Some(index(u)?),
                    None => None,
                };
                Some((index(&t.layer)?, unless))
            })
            .collect();
        match develop {
            Some(develop) if !repeated => Ok(Film { width, height, layers, develop }),
            _ => Err(LayoutError(layout.clone())),
        }
    }

    /// The layout this film was made with.
    pub fn layout(&self) -> FilmLayout {
        let name = |k: usize| self.layers[k].name.clone();
        FilmLayout {
            layers: self.layers.iter().map(|l| (l.name.clone(), l.kind)).collect(),
            develop: self
                .develop
                .iter()
                .map(|&(l, u)| Term { layer: name(l), unless: u.map(name) })
                .collect(),
        }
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

    /// The index of a layer by name.
    pub fn layer_index(&self, name: &str) -> Option<usize> {
        self.layers.iter().position(|l| l.name == name)
    }

    pub(crate) fn layers_mut(&mut self) -> &mut [Layer] {
        &mut self.layers
    }

    /// The displayed terms as (layer, superseding layer) indices.
    pub(crate) fn terms(&self) -> &[(usize, Option<usize>)] {
        &self.develop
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

    /// Pixel `k` of the displayed image: the sum of the terms in force
    /// there (the first term's value unchanged when it is the only one).
    pub fn develop(&self, k: usize) -> Rgb {
        let mut shown =
            self.develop.iter().filter(|(_, unless)| !unless.is_some_and(|u| self.layers[u].has_samples(k)));
        let first = shown.next().map_or(Rgb::BLACK, |(l, _)| self.layers[*l].value(k));
        shown.fold(first, |a, (l, _)| a + self.layers[*l].value(k))
    }

    /// The standard error of the displayed image per pixel: of the sum of
    /// the terms in force, whose samples are independent, `sqrt(Σ se²)`
    /// (a single term's own standard error).
    pub fn display_std_error_image(&self) -> Image {
        self.image(|k| {
            let shown: Vec<Rgb> = self
                .develop
                .iter()
                .filter(|(_, unless)| !unless.is_some_and(|u| self.layers[u].has_samples(k)))
                .map(|(l, _)| self.layers[*l].pixels[k].std_error())
                .collect();
            match shown.as_slice() {
                [one] => *one,
                all => all.iter().fold(Rgb::BLACK, |a, se| a + *se * *se).map(f64::sqrt),
            }
        })
    }

    /// The developed image: what is displayed and written.
    pub fn display_image(&self) -> Image {
        self.image(|k| self.develop(k))
    }

    /// Total samples taken in a layer (light paths for a light layer).
    pub fn sample_count(&self, layer: &str) -> u64 {
        self.layer(layer).map_or(0, |l| match l.kind {
            LayerKind::Light => l.light_paths,
            LayerKind::Camera => l.pixels.iter().map(|p| p.count as u64).sum(),
        })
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

    /// A superseded term shows until its successor has samples; a light
    /// layer is its sums per light path; layers outside the terms are not
    /// shown.
    #[test]
    fn develop_follows_the_terms() {
        let layout = FilmLayout {
            layers: vec![
                ("approx".into(), LayerKind::Camera),
                ("true".into(), LayerKind::Camera),
                ("light".into(), LayerKind::Light),
                ("component".into(), LayerKind::Camera),
            ],
            develop: vec![Term::superseded("approx", "true"), Term::shown("true"), Term::shown("light")],
        };
        let mut f = Film::with_layout(2, 1, &layout).unwrap();
        assert_eq!(f.layout(), layout);
        for k in 0..2 {
            f.layer_mut("approx").unwrap().pixels_mut()[k].add(Rgb::splat(1.0));
            f.layer_mut("component").unwrap().pixels_mut()[k].add(Rgb::splat(9.0));
        }
        f.layer_mut("true").unwrap().pixels_mut()[1].add(Rgb::splat(0.25));
        let light = f.layer_mut("light").unwrap();
        light.splats_mut()[0].sum = Rgb::splat(3.0);
        light.add_light_paths(4);
        let image = f.display_image();
        assert_eq!(image.pixel(0, 0), Rgb::splat(1.75));
        assert_eq!(image.pixel(1, 0), Rgb::splat(0.25));
        assert_eq!(f.sample_count("light"), 4);
        let bad = FilmLayout { develop: vec![Term::shown("nope")], ..layout };
        assert!(Film::with_layout(2, 1, &bad).is_err());
    }
}
