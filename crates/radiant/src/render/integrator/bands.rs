//! The parallel work of one wave: camera samples over bands of image rows
//! and light paths in fixed chunks, each merged into the film in a fixed
//! order (band order, path order), so the image does not depend on which
//! thread did what.

use super::technique::Technique;
use super::{Adaptive, BAND_ROWS, Budget, converged};
use crate::material::Rgb;
use crate::render::Camera;
use crate::render::film::{Film, PixelStats};
use crate::render::filter::Filter;
use crate::render::sampler::Sampler;
use crate::render::splat::SplatBlock;
use rayon::prelude::*;
use std::ops::Range;

/// The driver's plan for one wave.
pub(super) struct Wave {
    /// Samples to add to every pixel that wants them.
    pub size: u32,
    /// Cap on the samples of a pixel.
    pub cap: u32,
    pub adaptive: Option<Adaptive>,
}

impl Wave {
    /// A wave of `size` samples per pixel under `budget`.
    pub fn new(budget: Budget, size: u32) -> Wave {
        match budget {
            Budget::Samples(n) => Wave { size, cap: n, adaptive: None },
            Budget::Time(_) => Wave { size, cap: u32::MAX, adaptive: None },
            Budget::Adaptive(a) => Wave { size, cap: a.max_samples, adaptive: Some(a) },
        }
    }

    /// Samples this wave adds to a pixel whose trials are `p` and whose
    /// displayed luminance is `shown()`.
    fn samples_for(&self, p: &PixelStats, shown: impl FnOnce() -> f64) -> u32 {
        let n = p.count();
        match &self.adaptive {
            Some(a) if n >= a.min_samples && converged(p, shown(), a) => 0,
            Some(a) if n < a.min_samples => a.min_samples - n,
            _ => self.size.min(self.cap.saturating_sub(n)),
        }
    }
}

/// The displayed luminance of pixel `k` while a pass writes `layers`, its
/// trial statistics being `trial`: the trial mean plus every displayed
/// term the pass does not write and that stays in force (a term whose
/// superseding layer this pass writes gives way to it).
pub(super) fn shown(film: &Film, layers: &[usize], trial: &PixelStats, k: usize) -> f64 {
    let mut shown = trial.mean();
    for &(l, unless) in film.terms() {
        let superseded = unless.is_some_and(|u| layers.contains(&u) || film.layers()[u].has_samples(k));
        if !layers.contains(&l) && !superseded {
            shown += film.layers()[l].value(k);
        }
    }
    shown.luminance()
}

/// What one band of a wave produced.
struct BandWork {
    taken: u64,
    /// The band's pixel statistics, per pass layer.
    stats: Vec<Vec<PixelStats>>,
    blocks: Vec<SplatBlock>,
}

/// Where and how camera samples are taken.
pub(super) struct CameraPassRef<'a> {
    pub technique: &'a dyn Technique,
    pub pass: usize,
    /// Film layer indices the pass writes (the first is the trial layer).
    pub layers: &'a [usize],
    pub camera: &'a Camera,
    pub seed: u64,
    pub filter: &'a Filter,
}

/// Adds this wave's samples to every pixel of bands `bands`, in parallel;
/// returns how many were taken. Each band works on copies of its pixels
/// and splats into its own blocks, written back and merged in band order
/// afterwards. Adaptive waves do not splat: with unequal sample counts the
/// weighted average would lean toward the pixels that took more samples
/// (the dark, noisy ones: -7 % image mean measured on the Cornell box at
/// 64 x 64), so those images are box-filtered (each pixel the mean of its
/// own samples).
pub(super) fn run_bands(pass: &CameraPassRef, wave: &Wave, film: &mut Film, bands: Range<usize>) -> u64 {
    let (width, height) = (film.width() as usize, film.height() as usize);
    let n = width * height;
    let shared: &Film = film;
    let work: Vec<(usize, BandWork)> = bands
        .into_par_iter()
        .map(|band| (band, band_work(pass, wave, shared, band, width, height)))
        .collect();
    let mut taken = 0;
    for (band, w) in work {
        let first = (band * BAND_ROWS * width).min(n);
        for (&l, stats) in pass.layers.iter().zip(&w.stats) {
            film.layers_mut()[l].pixels_mut()[first..first + stats.len()].copy_from_slice(stats);
        }
        for (&l, block) in pass.layers.iter().zip(&w.blocks) {
            block.merge_into(&mut film.layers_mut()[l]);
        }
        taken += w.taken;
    }
    taken
}

fn band_work(
    pass: &CameraPassRef,
    wave: &Wave,
    film: &Film,
    band: usize,
    width: usize,
    height: usize,
) -> BandWork {
    let n = width * height;
    let first = (band * BAND_ROWS * width).min(n);
    let last = (first + BAND_ROWS * width).min(n);
    let mut stats: Vec<Vec<PixelStats>> =
        pass.layers.iter().map(|&l| film.layers()[l].pixels()[first..last].to_vec()).collect();
    let rows = band * BAND_ROWS..(band * BAND_ROWS + (last - first).div_ceil(width));
    let splatting = wave.adaptive.is_none();
    let mut blocks: Vec<SplatBlock> = if splatting {
        pass.layers.iter().map(|_| SplatBlock::new(width, height, rows.clone(), pass.filter)).collect()
    } else {
        Vec::new()
    };
    let mut out = vec![Rgb::BLACK; pass.layers.len()];
    let mut taken = 0u64;
    for (k, index) in (first..last).enumerate() {
        let count = wave.samples_for(&stats[0][k], || shown(film, pass.layers, &stats[0][k], index));
        for _ in 0..count {
            let (x, y) = pixel_sample(pass, index, width, stats[0][k].count(), &mut out);
            for (i, l) in out.iter().enumerate() {
                stats[i][k].add(*l);
                if splatting {
                    blocks[i].add(x, y, *l);
                }
            }
        }
        taken += count as u64;
    }
    BandWork { taken, stats, blocks }
}

/// Sample `s` of the pixel with row-major index `index`: the film point
/// (uniform in the pixel, px), and in `out` the radiance per pass layer
/// arriving through it.
fn pixel_sample(pass: &CameraPassRef, index: usize, width: usize, s: u32, out: &mut [Rgb]) -> (f64, f64) {
    let mut sampler = Sampler::new(pass.seed, index as u64, s as u64);
    let [u, v] = sampler.next_2d();
    let (x, y) = ((index % width) as f64 + u, (index / width) as f64 + v);
    out.fill(Rgb::BLACK);
    pass.technique.sample(pass.pass, pass.camera.ray(x, y), &mut sampler, out);
    // A non-finite sample (a numerical accident) would poison the pixel's
    // mean for good; it is dropped as black, as pbrt-v4 does.
    out.iter_mut().filter(|l| !l.is_finite()).for_each(|l| *l = Rgb::BLACK);
    (x, y)
}

/// Light paths per chunk: one random stream each, `(seed, chunk, path in
/// chunk)`, so a chunk's paths are one stratified sequence.
const LIGHT_CHUNK: u64 = 4096;

/// Traces light paths `paths` (global indices) of pass `pass` and adds
/// their splats to light layer `layer`, in path order; chunks run in
/// parallel, a few per thread at a time, so the splat lists stay small.
pub(super) fn run_light_paths(
    technique: &dyn Technique,
    pass: usize,
    seed: u64,
    paths: Range<u64>,
    film: &mut Film,
    layer: usize,
) {
    let (width, height) = (film.width() as usize, film.height() as usize);
    let count = paths.end.saturating_sub(paths.start);
    let batch = LIGHT_CHUNK * 4 * rayon::current_num_threads().max(1) as u64;
    let mut at = paths.start;
    while at < paths.end {
        let end = (at + batch).min(paths.end);
        let pieces: Vec<Range<u64>> = (at / LIGHT_CHUNK..(end - 1) / LIGHT_CHUNK + 1)
            .map(|c| (c * LIGHT_CHUNK).max(at)..((c + 1) * LIGHT_CHUNK).min(end))
            .collect();
        let splats: Vec<Vec<(usize, Rgb)>> = pieces
            .into_par_iter()
            .map(|piece| {
                let mut list = Vec::new();
                for p in piece {
                    let mut sampler = Sampler::new(seed, p / LIGHT_CHUNK, p % LIGHT_CHUNK);
                    technique.light_path(pass, &mut sampler, &mut |x, y, l| {
                        let inside = x >= 0.0 && y >= 0.0 && x < width as f64 && y < height as f64;
                        if inside && l.is_finite() {
                            list.push((y as usize * width + x as usize, l));
                        }
                    });
                }
                list
            })
            .collect();
        let target = film.layers_mut()[layer].splats_mut();
        for (k, l) in splats.iter().flatten() {
            target[*k].sum += *l;
        }
        at = end;
    }
    film.layers_mut()[layer].add_light_paths(count);
}
