//! Equal-time image error against Mitsuba 3 on the same Cornell box file.
//!
//! Both tools render the same Mitsuba XML scene for each time budget; the
//! error is the RMSE (over the masked pixels and the three channels)
//! against a long-run reference image. Mask: pixels more than
//! [`HALO_PX`] pixels (Chebyshev distance) from any pixel whose reference
//! luminance exceeds [`LIGHT_LUMINANCE`] (the light itself is ~14.5; no
//! lit wall exceeds ~0.9): the light's edge pixels and its reconstruction
//! halo (the Gaussian reaches 4 sigma = 2 px) would otherwise dominate the
//! error and measure the pixel-filter convention, not the light transport.
//! Mitsuba is re-measured in the same run by
//! `benchmarks/mitsuba_equal_time.py`; radiant reads its EXRs back and
//! applies the same mask.

use crate::Common;
use crate::failure::{InputContext, bad_input_msg};
use anyhow::{Context, Result, bail};
use radiant::accel::Bvh;
use radiant::render::{
    Budget, Film, Flow, Image, Integrator, PathTracer, RenderOptions, RenderScene, render,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// Reference luminance above which a pixel shows the light.
pub const LIGHT_LUMINANCE: f64 = 1.0;
/// Pixels around the light left out of the error.
pub const HALO_PX: i64 = 3;

fn shared(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/cornell-box-mitsuba").join(path)
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mitsuba 3 scene (default: data/reference/cornell-box-mitsuba).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Reference EXR the errors are measured against.
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Time budgets in seconds.
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 10.0, 60.0])]
    pub budgets: Vec<f64>,
    /// Python interpreter with the `mitsuba` package.
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// The helper script.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Mitsuba variant (falls back to scalar_rgb when it cannot load).
    #[arg(long, default_value = "llvm_ad_rgb")]
    pub variant: String,
    /// Path depth from which radiant's Russian roulette may end a path
    /// (default: the path tracer's, Mitsuba's 5).
    #[arg(long)]
    pub rr_depth: Option<u32>,
    /// Skips Mitsuba (radiant's errors only).
    #[arg(long)]
    pub no_mitsuba: bool,
    /// Where the images go (default: a temporary directory).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
}

/// One tool at one budget.
#[derive(Clone, Debug, Deserialize, Serialize)]
struct Run {
    budget_s: f64,
    spp: f64,
    wall_s: f64,
    /// CPU seconds of the process (all threads) during the render.
    cpu_s: f64,
    rmse: f64,
}

#[derive(Deserialize)]
struct MitsubaRecord {
    budget_s: f64,
    spp: f64,
    wall_s: f64,
    cpu_s: f64,
    exr: PathBuf,
    variant: String,
    mitsuba: String,
}

/// The pixels the error is measured on (module docs).
pub fn error_mask(reference: &Image) -> Vec<bool> {
    let (w, h) = (reference.width as i64, reference.height as i64);
    let light: Vec<bool> = reference.pixels.iter().map(|p| p.luminance() > LIGHT_LUMINANCE).collect();
    let near_light = |x: i64, y: i64| {
        (y - HALO_PX..=y + HALO_PX)
            .flat_map(|j| (x - HALO_PX..=x + HALO_PX).map(move |i| (i, j)))
            .any(|(i, j)| i >= 0 && j >= 0 && i < w && j < h && light[(j * w + i) as usize])
    };
    (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| !near_light(x, y)).collect()
}

/// RMSE over the masked pixels and the three channels.
pub fn masked_rmse(image: &Image, reference: &Image, mask: &[bool]) -> Result<f64> {
    if (image.width, image.height) != (reference.width, reference.height) {
        bail!("image {}x{} vs reference {}x{}", image.width, image.height, reference.width, reference.height);
    }
    let (mut sum, mut n) = (0.0, 0usize);
    for ((a, b), keep) in image.pixels.iter().zip(&reference.pixels).zip(mask) {
        if *keep {
            let d = *a - *b;
            sum += (d * d).to_array().iter().sum::<f64>();
            n += 3;
        }
    }
    Ok((sum / n.max(1) as f64).sqrt())
}

fn mitsuba_runs(args: &Args, scene: &Path, out: &Path) -> Result<(Vec<MitsubaRecord>, String)> {
    let script = args.script.clone().unwrap_or_else(|| {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/mitsuba_equal_time.py")
    });
    let budgets: Vec<String> = args.budgets.iter().map(|b| b.to_string()).collect();
    let output = Command::new(&args.python)
        .arg(&script)
        .arg(scene)
        .arg(out)
        .args(["--budgets", &budgets.join(","), "--variant", &args.variant])
        .output()
        .with_context(|| format!("running {} {}", args.python, script.display()))?;
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    if !output.status.success() {
        bail!("the Mitsuba helper failed ({}):\n{stderr}", output.status);
    }
    let records = String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(serde_json::from_str)
        .collect::<Result<Vec<MitsubaRecord>, _>>()
        .context("reading the Mitsuba helper's output")?;
    Ok((records, stderr))
}

/// CPU seconds (user + system, all threads) of this process so far, from
/// /proc (clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces): utime, stime are 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let ticks: f64 = rest.split_whitespace().skip(11).take(2).filter_map(|t| t.parse::<f64>().ok()).sum();
    ticks / 100.0
}

/// A film, its mean samples per pixel, wall and CPU seconds.
fn radiant_run(scene: &RenderScene, bvh: &Bvh, options: &RenderOptions) -> Result<(Film, f64, f64, f64)> {
    let cpu = cpu_seconds();
    let out = render(scene, bvh, options, &mut |_, _| Flow::Continue).input()?;
    let pixels = (out.film.width() * out.film.height()) as f64;
    Ok((out.film, out.samples as f64 / pixels, out.elapsed.as_secs_f64(), cpu_seconds() - cpu))
}

/// Samples per second at 1 thread and at all threads (8 spp each).
fn throughput(scene: &RenderScene, bvh: &Bvh, options: &RenderOptions) -> Result<Vec<(usize, f64)>> {
    let mut rates = Vec::new();
    let pixels = (scene.camera().width() * scene.camera().height()) as f64;
    let mut counts = vec![1, rayon::current_num_threads()];
    counts.dedup();
    for threads in counts {
        let opts = RenderOptions { budget: Budget::Samples(8), ..*options };
        let (result, wall) = super::timed(threads, || radiant_run(scene, bvh, &opts))?;
        rates.push((threads, result?.1 * pixels / wall));
    }
    Ok(rates)
}

pub fn run(args: Args, common: &Common) -> Result<()> {
    if args.budgets.iter().any(|b| !(b.is_finite() && *b > 0.0)) {
        return Err(bad_input_msg("--budgets: give positive seconds, e.g. 1,10,60"));
    }
    let scene_path = args.scene.clone().unwrap_or_else(|| shared("cornell_box_mitsuba.xml"));
    let reference =
        radiant::io::read_exr(&args.reference.clone().unwrap_or_else(|| shared("ref.exr"))).input()?;
    let imported = radiant::scene::load_mitsuba(&scene_path).input()?;
    let scene = RenderScene::new(&imported.scene);
    let bvh = Bvh::new(scene.triangles());
    let mask = error_mask(&reference);
    let out_dir = args.out_dir.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("radiant-bench-mitsuba-{}", std::process::id()))
    });
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let defaults = PathTracer::default();
    let integrator = Integrator::Path(PathTracer {
        max_depth: imported.max_depth.unwrap_or(65),
        rr_depth: args.rr_depth.unwrap_or(defaults.rr_depth),
    });
    let base = RenderOptions { integrator, budget: Budget::Samples(1), seed: 0, filter: imported.filter };
    let (mitsuba, helper_log) = if args.no_mitsuba {
        (Vec::new(), String::new())
    } else {
        mitsuba_runs(&args, &scene_path, &out_dir)?
    };
    let mut radiant_runs = Vec::new();
    for (k, budget) in args.budgets.iter().enumerate() {
        let options = RenderOptions {
            budget: Budget::Time(Duration::from_secs_f64(*budget)),
            seed: k as u64 + 1,
            ..base
        };
        let (film, spp, wall_s, cpu_s) = radiant_run(&scene, &bvh, &options)?;
        let image = film.display_image();
        radiant::io::write_exr(&out_dir.join(format!("radiant_{budget}s.exr")), &image)?;
        radiant_runs.push(Run {
            budget_s: *budget,
            spp,
            wall_s,
            cpu_s,
            rmse: masked_rmse(&image, &reference, &mask)?,
        });
    }
    let mut mitsuba_rows = Vec::new();
    for m in &mitsuba {
        let image = radiant::io::read_exr(&m.exr)?;
        mitsuba_rows.push(Run {
            budget_s: m.budget_s,
            spp: m.spp,
            wall_s: m.wall_s,
            cpu_s: m.cpu_s,
            rmse: masked_rmse(&image, &reference, &mask)?,
        });
    }
    let rates = throughput(&scene, &bvh, &base)?;
    let masked = mask.iter().filter(|k| **k).count();
    let version = mitsuba.first().map(|m| format!("mitsuba {} {}", m.mitsuba, m.variant));
    if common.json {
        println!(
            "{}",
            serde_json::json!({"radiant": radiant_runs, "mitsuba": mitsuba_rows, "mitsuba_version": version,
                "masked_pixels": masked, "samples_per_s": rates, "threads": rayon::current_num_threads()})
        );
        return Ok(());
    }
    if !helper_log.trim().is_empty() && !common.quiet {
        eprintln!("{}", helper_log.trim());
    }
    print_table(&radiant_runs, &mitsuba_rows, version.as_deref(), masked, reference.pixels.len(), &rates);
    Ok(())
}

fn print_table(
    radiant: &[Run],
    mitsuba: &[Run],
    version: Option<&str>,
    masked: usize,
    pixels: usize,
    rates: &[(usize, f64)],
) {
    println!(
        "Masked RMSE against the 4608 spp reference ({masked} of {pixels} pixels; {}):",
        version.unwrap_or("Mitsuba not run")
    );
    println!();
    println!(
        "| budget (s) | radiant spp | radiant wall / CPU (s) | radiant RMSE | Mitsuba spp | Mitsuba wall / CPU (s) | Mitsuba RMSE | ratio | at equal wall time | at equal CPU time |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (k, r) in radiant.iter().enumerate() {
        let Some(m) = mitsuba.get(k) else {
            println!(
                "| {} | {:.1} | {:.2} / {:.2} | {:.5} | - | - | - | - | - | - |",
                r.budget_s, r.spp, r.wall_s, r.cpu_s, r.rmse
            );
            continue;
        };
        // RMSE ~ t^-1/2: both compared at the same measured time.
        let at = |a: f64, b: f64| (r.rmse * a.sqrt()) / (m.rmse * b.sqrt());
        println!(
            "| {} | {:.1} | {:.2} / {:.2} | {:.5} | {} | {:.2} / {:.2} | {:.5} | {:.3} | {:.3} | {:.3} |",
            r.budget_s,
            r.spp,
            r.wall_s,
            r.cpu_s,
            r.rmse,
            m.spp,
            m.wall_s,
            m.cpu_s,
            m.rmse,
            r.rmse / m.rmse,
            at(r.wall_s, m.wall_s),
            at(r.cpu_s, m.cpu_s)
        );
    }
    println!();
    for (threads, rate) in rates {
        println!("radiant path tracer: {:.3} Msamples/s on {threads} thread(s)", rate / 1e6);
    }
}
