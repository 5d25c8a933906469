//! What `radiant render` writes: the images (EXR, PNG, NumPy .npy, the standard-error
//! EXR, one EXR per film layer with `--layers`) and the one-line summary.

use crate::failure::{InputContext, bad_input_msg};
use crate::render::{Args, IntegratorArg, Plan};
use crate::render_phases::{Phase, TrialError, trial_errors};
use anyhow::{Context, Result};
use radiant::material::Rgb;
use radiant::render::{Film, RenderOutput};
use std::path::{Path, PathBuf};

/// Image files to write.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outputs {
    exr: Vec<PathBuf>,
    png: Vec<PathBuf>,
    npy: Vec<PathBuf>,
    stddev: Option<PathBuf>,
}

impl Outputs {
    pub fn from_args(args: &Args) -> Result<Outputs> {
        Outputs::for_paths(&args.output, args.stddev.as_ref())
    }

    /// The images `--output paths` and `--stddev stddev` name.
    pub fn for_paths(paths: &[PathBuf], stddev: Option<&PathBuf>) -> Result<Outputs> {
        let mut out = Outputs::default();
        for path in paths {
            match extension(path).as_deref() {
                Some("exr") => out.exr.push(path.clone()),
                Some("png") => out.png.push(path.clone()),
                Some("npy") => out.npy.push(path.clone()),
                None => {
                    out.exr.push(path.with_extension("exr"));
                    out.png.push(path.with_extension("png"));
                }
                Some(e) => {
                    return Err(bad_input_msg(format!(
                        "--output {}: unknown image type .{e} (give .exr, .png, .npy or no extension for .exr and .png)",
                        path.display()
                    )));
                }
            }
        }
        if let Some(path) = stddev {
            if extension(path).as_deref() != Some("exr") {
                return Err(bad_input_msg(format!("--stddev {}: give an .exr file", path.display())));
            }
            out.stddev = Some(path.clone());
        }
        for path in out.all() {
            writable_dir(path)?;
        }
        Ok(out)
    }

    pub fn all(&self) -> impl Iterator<Item = &PathBuf> {
        self.exr.iter().chain(&self.png).chain(&self.npy).chain(&self.stddev)
    }

    /// Writes every image of `film` (atomically, each file).
    pub fn write(&self, film: &Film, exposure: f64) -> Result<()> {
        let image = film.display_image();
        // A film of several layers (a multi-pass render's components) is
        // written as a multi-part EXR: the displayed image first, then
        // every layer by name.
        let components: Vec<(String, radiant::render::Image)> = if film.layers().len() > 1 {
            film.layers()
                .iter()
                .filter_map(|l| Some((l.name().to_string(), film.mean_image(l.name())?)))
                .collect()
        } else {
            Vec::new()
        };
        let mut layers: Vec<(&str, &radiant::render::Image)> = vec![("display", &image)];
        layers.extend(components.iter().map(|(n, i)| (n.as_str(), i)));
        for path in &self.exr {
            if components.is_empty() {
                radiant::io::write_exr(path, &image)?;
            } else {
                radiant::io::write_exr_layers(path, &layers)?;
            }
        }
        for path in &self.png {
            radiant::io::write_png(path, &image, exposure)?;
        }
        for path in &self.npy {
            radiant::io::write_image_npy(path, &image)?;
        }
        if let Some(path) = &self.stddev {
            radiant::io::write_exr(path, &film.display_std_error_image())?;
        }
        Ok(())
    }
}

pub fn extension(path: &Path) -> Option<String> {
    path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// Fails early (exit 2) when a file could not be created in `path`'s
/// directory, rather than after a long render.
pub fn writable_dir(path: &Path) -> Result<()> {
    crate::preflight::writable([path])
}

/// Writes a text file atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    use std::io::Write;
    let mut file = radiant::io::AtomicFile::create(path).input()?;
    file.write_all(text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    file.commit().with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// What a render reports (`--json`).
#[derive(serde::Serialize)]
pub struct Summary {
    integrator: IntegratorArg,
    width: u32,
    height: u32,
    /// Surfaces and polygons of the scene.
    surfaces: usize,
    polygons: usize,
    /// Mean samples per pixel, and the fewest and most in any pixel.
    spp: f64,
    min_spp: u32,
    max_spp: u32,
    samples: u64,
    seconds: f64,
    samples_per_s: f64,
    threads: usize,
    /// Mean linear RGB radiance over the image.
    mean_rgb: [f64; 3],
    stopped: bool,
    outputs: Vec<String>,
    /// Wall and CPU seconds of each pre-pass stage and camera pass.
    phases: Vec<Phase>,
    /// Each trial layer's mean `I_dev / I`.
    trials: Vec<TrialError>,
}

impl Summary {
    pub fn new(output: &RenderOutput, plan: &Plan, integrator: IntegratorArg) -> Summary {
        let film = &output.film;
        // The most-sampled camera layer (the path tracer's only one; a
        // multi-pass render's last trials).
        let trials =
            film.layers().iter().max_by_key(|l| l.pixels().iter().map(|p| p.count() as u64).sum::<u64>());
        let counts: Vec<u32> = trials.map_or(Vec::new(), |l| l.pixels().iter().map(|p| p.count()).collect());
        let pixels = (film.width() as f64 * film.height() as f64).max(1.0);
        let seconds = output.elapsed.as_secs_f64();
        let mean: Rgb = film.display_image().mean();
        Summary {
            integrator,
            width: film.width(),
            height: film.height(),
            surfaces: plan.scene.mesh().surfaces().len(),
            polygons: plan.scene.mesh().patches().len(),
            spp: output.samples as f64 / pixels,
            min_spp: counts.iter().copied().min().unwrap_or(0),
            max_spp: counts.iter().copied().max().unwrap_or(0),
            samples: output.samples,
            seconds,
            samples_per_s: output.samples as f64 / seconds.max(1e-9),
            threads: rayon::current_num_threads(),
            mean_rgb: mean.to_array(),
            stopped: output.stopped,
            outputs: plan.outputs.all().map(|p| p.display().to_string()).collect(),
            phases: Vec::new(),
            trials: trial_errors(film),
        }
    }

    /// The summary with the render's phases.
    pub fn with_phases(mut self, phases: &[Phase]) -> Summary {
        self.phases = phases.to_vec();
        self
    }

    pub fn print(&self, json: bool, quiet: bool) -> Result<()> {
        if json {
            println!("{}", serde_json::to_string(self)?);
        }
        if !quiet {
            let [r, g, b] = self.mean_rgb;
            eprintln!(
                "{} x {}, {:.1} spp ({}..{}), {:.2} s on {} threads, {:.3} Msamples/s, mean RGB ({r:.5}, {g:.5}, {b:.5})",
                self.width,
                self.height,
                self.spp,
                self.min_spp,
                self.max_spp,
                self.seconds,
                self.threads,
                self.samples_per_s / 1e6
            );
            eprintln!("wrote {}", self.outputs.join(", "));
        }
        Ok(())
    }
}
