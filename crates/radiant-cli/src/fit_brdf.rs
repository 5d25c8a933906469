//! `radiant fit-brdf`: fits Ward's or Sandford and Robertson's reflectance
//! model to measured BRDF samples, point by point and by lobe features.

use crate::Common;
use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::progress::stop_requested;
use anyhow::{Context, Result};
use clap::ValueEnum;
use radiant::fit::{
    Criterion, Fit, FitError, FitOptions, Measurements, ModelKind, ParamValue, Problem, Weighting, fit_until,
    parse_csv, plot, read_merl, reflectance_hemisphere,
};
use radiant::limits::Limits;
use radiant::material::Material;
use radiant::scene::NamedMaterial;
use serde_json::{Map, Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const EXAMPLES: &str = "Examples:
  radiant fit-brdf samples.csv                          # Ward, point-wise and lobe fits side by side
  radiant fit-brdf samples.csv --model sandford-robertson --criterion lobe
  radiant fit-brdf samples.csv --weighting log --plot lobes.svg --material fitted.toml
  radiant fit-brdf gray-plastic.binary --model ward-aniso --json   # a MERL table

CSV: a header, then one sample per line: theta_i,phi_i,theta_o,phi_o (radians) and
value (one band) or r,g,b (BRDF in 1/sr), optionally weight.";

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// Ward 1992, isotropic: rho_d, rho_s, alpha.
    Ward,
    /// Ward 1992, anisotropic: rho_d, rho_s, alpha_x (along phi = 0), alpha_y.
    WardAniso,
    /// Sandford & Robertson 1985: rho_d, epsilon, b, e.
    SandfordRobertson,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CriterionArg {
    /// Least squares point by point.
    Rms,
    /// Lobe features: diffuse level, relative peak height, peak direction, width at half height.
    Lobe,
    /// Both fits, side by side.
    Both,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WeightingArg {
    /// Absolute BRDF errors.
    Plain,
    /// Errors times cos(theta_i): reflected radiance per unit incident radiance.
    Cosine,
    /// Errors of log(f + c), c = 1 % of the mean value.
    Log,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Measurements: CSV, or a MERL .binary table.
    pub data: PathBuf,
    #[arg(long, value_enum, default_value_t = ModelArg::Ward)]
    pub model: ModelArg,
    #[arg(long, value_enum, default_value_t = CriterionArg::Both)]
    pub criterion: CriterionArg,
    /// Weighting of the point-wise (rms) criterion.
    #[arg(long, value_enum, default_value_t = WeightingArg::Plain)]
    pub weighting: WeightingArg,
    /// Polar lobe plots of data against the fits (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Writes the fitted model(s) as material blocks for a TOML scene.
    #[arg(long)]
    pub material: Option<PathBuf>,
    /// Name of the material block (suffixed _rms / _lobe with --criterion both).
    #[arg(long, default_value = "fitted")]
    pub material_name: String,
    /// Writes the fitted model's reflectance hemisphere (CSV: theta_i, theta_o,
    /// phi_o in degrees, BRDF per band), suffixed -rms / -lobe with both.
    #[arg(long)]
    pub hemisphere: Option<PathBuf>,
    /// Angular step of --hemisphere (degrees).
    #[arg(long, default_value_t = 5.0)]
    pub hemisphere_step: f64,
    /// MERL tables: keep every K-th cell of each axis.
    #[arg(long, default_value_t = 3)]
    pub merl_step: usize,
    #[command(flatten)]
    pub common: Common,
}

/// Largest data file read (a MERL table is 35 MB), and at most the memory
/// budget of [`radiant::io::input::read`].
const MAX_FILE_BYTES: u64 = 256 << 20;

fn validate(args: &Args) -> Result<()> {
    let ext = |p: &Path| p.extension().map(|e| e.to_ascii_lowercase().to_string_lossy().into_owned());
    if let Some(p) = &args.plot
        && !matches!(ext(p).as_deref(), Some("svg" | "png"))
    {
        return Err(bad_input_msg(format!("--plot {}: name it .svg or .png", p.display())));
    }
    if let Some(p) = &args.material
        && ext(p).as_deref() != Some("toml")
    {
        return Err(bad_input_msg(format!(
            "--material {}: the material block is TOML; name it .toml",
            p.display()
        )));
    }
    if !(args.hemisphere_step.is_finite() && (0.5..=30.0).contains(&args.hemisphere_step)) {
        return Err(bad_input_msg(format!(
            "--hemisphere-step {}: give 0.5 to 30 degrees",
            args.hemisphere_step
        )));
    }
    if !(1..=30).contains(&args.merl_step) {
        return Err(bad_input_msg(format!("--merl-step {}: give 1 to 30", args.merl_step)));
    }
    let name_ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if args.material_name.is_empty() || !args.material_name.chars().all(name_ok) {
        return Err(bad_input_msg(format!(
            "--material-name {:?}: use letters, digits, _ and -",
            args.material_name
        )));
    }
    Ok(())
}

/// A MERL table: the `.binary` extension or its header.
fn is_merl(path: &Path, bytes: &[u8]) -> bool {
    let header: Vec<u8> = [90i32, 90, 180].iter().flat_map(|d| d.to_le_bytes()).collect();
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("binary")) || bytes.starts_with(&header)
}

fn load(args: &Args) -> Result<Measurements> {
    let path = &args.data;
    let bytes = radiant::io::input::read_within(path, MAX_FILE_BYTES.min(Limits::default().memory_bytes))
        .with_context(|| format!("cannot read {}", path.display()))
        .input()?;
    if is_merl(path, &bytes) {
        return read_merl(&bytes, path, args.merl_step).input();
    }
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        bad_input_msg(format!("{}:{line}: not UTF-8 text, nor a MERL table", path.display()))
    })?;
    parse_csv(text, path).input()
}

/// Every output file the flags name (both fits' files with --criterion
/// both), checked writable before any work.
fn outputs(args: &Args) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = args.plot.iter().chain(&args.material).cloned().collect();
    if let Some(h) = &args.hemisphere {
        match args.criterion {
            CriterionArg::Both => paths.extend(["rms", "lobe"].map(|s| suffixed(h, s))),
            _ => paths.push(h.clone()),
        }
    }
    paths
}

fn criteria(args: &Args) -> Vec<Criterion> {
    let w = match args.weighting {
        WeightingArg::Plain => Weighting::Plain,
        WeightingArg::Cosine => Weighting::Cosine,
        WeightingArg::Log => Weighting::Log,
    };
    match args.criterion {
        CriterionArg::Rms => vec![Criterion::PointWise(w)],
        CriterionArg::Lobe => vec![Criterion::Lobe],
        CriterionArg::Both => vec![Criterion::PointWise(w), Criterion::Lobe],
    }
}

fn kind(m: ModelArg) -> ModelKind {
    match m {
        ModelArg::Ward => ModelKind::Ward,
        ModelArg::WardAniso => ModelKind::WardAniso,
        ModelArg::SandfordRobertson => ModelKind::SandfordRobertson,
    }
}

/// `rms` or `lobe`: the suffix of a fit's outputs.
fn short_name(c: Criterion) -> &'static str {
    if c == Criterion::Lobe { "lobe" } else { "rms" }
}

pub fn run(args: Args) -> Result<()> {
    validate(&args)?;
    args.common.thread_pool()?;
    crate::preflight::writable(outputs(&args).iter().map(|p| p.as_path()))?;
    let data = load(&args)?;
    let problem = Problem::new(&data);
    let kind = kind(args.model);
    let criteria = criteria(&args);
    if problem.scans.is_empty() && (criteria.contains(&Criterion::Lobe) || args.plot.is_some()) {
        return Err(crate::failure::bad_input(FitError::NoScans)).context(format!("{}", args.data.display()));
    }
    let mut fits = Vec::new();
    for &c in &criteria {
        let f =
            fit_until(&problem, kind, c, FitOptions::default(), &stop_requested).map_err(|e| match e {
                FitError::Stopped => Stopped("interrupted: fit stopped; nothing was written".into()).into(),
                other => anyhow::Error::from(other),
            })?;
        fits.push(f);
    }
    let materials: Vec<(String, Material)> = fits
        .iter()
        .map(|f| f.params.material().map(|m| (f.criterion.name(), m)))
        .collect::<Result<_, _>>()
        .context("fitted model")?;
    if !args.common.quiet {
        eprint!("{}", table(&args, &data, &problem, &fits));
    }
    write_outputs(&args, &data, &problem, &fits, &materials)?;
    if args.common.json {
        let mut objects: Vec<Value> = fits.iter().map(|f| fit_json(f, data.bands)).collect();
        let line = if objects.len() == 1 { objects.remove(0) } else { Value::Array(objects) };
        println!("{line}");
    }
    Ok(())
}

fn write_outputs(
    args: &Args,
    data: &Measurements,
    problem: &Problem,
    fits: &[Fit],
    materials: &[(String, Material)],
) -> Result<()> {
    let both = fits.len() > 1;
    if let Some(path) = &args.plot {
        let panels = plot::panels(&problem.scans, data.bands, materials, 4);
        let title = format!("{} fitted to {}", fits[0].kind.name(), file_name(&args.data));
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
            write_text(path, &plot::svg(&panels, &title))?;
        } else {
            let (w, h, pixels) = plot::raster(&panels);
            radiant::io::write_png_rgb8(path, w, h, pixels).input()?;
        }
    }
    if let Some(path) = &args.material {
        let named: Vec<NamedMaterial> = fits
            .iter()
            .zip(materials)
            .map(|(f, (_, m))| NamedMaterial {
                name: if both {
                    format!("{}_{}", args.material_name, short_name(f.criterion))
                } else {
                    args.material_name.clone()
                },
                material: m.clone(),
                spectrum: None,
            })
            .collect();
        let header =
            format!("# {} fitted to {} by radiant fit-brdf\n", fits[0].kind.name(), file_name(&args.data));
        write_text(path, &(header + &radiant::scene::write_materials(&named)))?;
    }
    if let Some(path) = &args.hemisphere {
        for (f, (_, m)) in fits.iter().zip(materials) {
            let target = if both { suffixed(path, short_name(f.criterion)) } else { path.clone() };
            write_text(&target, &hemisphere_csv(m, args.hemisphere_step))?;
        }
    }
    Ok(())
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

fn suffixed(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    path.with_file_name(format!("{stem}-{suffix}{ext}"))
}

fn hemisphere_csv(m: &Material, step: f64) -> String {
    let (entries, albedo) = reflectance_hemisphere(m, step);
    let mut s = String::from(
        "# reflectance hemisphere: BRDF (1/sr) per band; phi_o relative to the incidence azimuth\n",
    );
    for (theta_i, a) in &albedo {
        s += &format!("# albedo at theta_i = {theta_i} deg: {} {} {}\n", a.r, a.g, a.b);
    }
    s += "theta_i,theta_o,phi_o,r,g,b\n";
    for e in entries {
        s += &format!(
            "{},{},{},{},{},{}\n",
            e.theta_i_deg, e.theta_o_deg, e.phi_o_deg, e.brdf.r, e.brdf.g, e.brdf.b
        );
    }
    s
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    let mut file = radiant::io::AtomicFile::create(path).input()?;
    file.write_all(text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    file.commit().with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

fn value_json(v: &ParamValue) -> Value {
    match v {
        ParamValue::Scalar(x) => json!(x),
        ParamValue::Bands(x) => json!(x),
    }
}

fn fit_json(f: &Fit, bands: usize) -> Value {
    let named = f.params.named(f.kind, bands);
    let params: Map<String, Value> = named.iter().map(|(k, v)| (k.to_string(), value_json(v))).collect();
    let errors = f.standard_errors.as_ref().map(|se| {
        let mut k = 0;
        let mut out = Map::new();
        for (name, v) in &named {
            let len = if let ParamValue::Bands(b) = v { b.len() } else { 1 };
            let slice = &se[k..k + len];
            out.insert(name.to_string(), if len == 1 { json!(slice[0]) } else { json!(slice) });
            k += len;
        }
        Value::Object(out)
    });
    json!({
        "model": f.kind.name(),
        "criterion": short_name(f.criterion),
        "weighting": match f.criterion { Criterion::PointWise(w) => Some(w.name()), Criterion::Lobe => None },
        "params": params,
        "standard_errors": errors,
        "rms": f.rms,
        "lobe_error": f.lobe_error,
        "max_albedo": f.energy.max_albedo,
        "max_albedo_theta_i_deg": f.energy.at_theta_i.to_degrees(),
        "iterations": f.iterations,
    })
}

/// A parameter with its standard error, per band.
fn cell(v: &ParamValue, se: &[f64]) -> String {
    let values = match v {
        ParamValue::Scalar(x) => vec![*x],
        ParamValue::Bands(x) => x.clone(),
    };
    let parts: Vec<String> = values
        .iter()
        .enumerate()
        .map(|(k, x)| match se.get(k) {
            Some(e) => format!("{x:.4}±{e:.4}"),
            None => format!("{x:.4}"),
        })
        .collect();
    parts.join(" ")
}

/// The fits side by side: parameters, then each fit's errors under both
/// criteria and its largest albedo.
fn table(args: &Args, data: &Measurements, problem: &Problem, fits: &[Fit]) -> String {
    let bands = data.bands;
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    rows.push(("criterion".into(), fits.iter().map(|f| f.criterion.name()).collect()));
    let names = fits[0].params.named(fits[0].kind, bands);
    let mut offset = 0;
    for (k, (name, v)) in names.iter().enumerate() {
        let len = if let ParamValue::Bands(b) = v { b.len() } else { 1 };
        let cells = fits
            .iter()
            .map(|f| {
                let named = f.params.named(f.kind, bands);
                let se = f
                    .standard_errors
                    .as_deref()
                    .map(|s| s[offset..offset + len].to_vec())
                    .unwrap_or_default();
                cell(&named[k].1, &se)
            })
            .collect();
        rows.push((name.to_string(), cells));
        offset += len;
    }
    rows.push(("rms error (1/sr)".into(), fits.iter().map(|f| format!("{:.5}", f.rms)).collect()));
    rows.push((
        "lobe error".into(),
        fits.iter().map(|f| f.lobe_error.map_or("-".into(), |e| format!("{e:.5}"))).collect(),
    ));
    rows.push((
        "max albedo (at theta_i)".into(),
        fits.iter()
            .map(|f| format!("{:.4} ({:.1} deg)", f.energy.max_albedo, f.energy.at_theta_i.to_degrees()))
            .collect(),
    ));
    let label_w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let col_w = rows.iter().flat_map(|r| r.1.iter().map(|c| c.chars().count())).max().unwrap_or(0) + 2;
    let mut s = format!(
        "fit-brdf: {}: {} samples, {} band{}, {} in-plane scans; model {}\n",
        args.data.display(),
        data.samples.len(),
        bands,
        if bands == 1 { "" } else { "s" },
        problem.scans.len(),
        fits[0].kind.name()
    );
    for (label, cells) in rows {
        s += &format!("  {label:<label_w$}");
        for c in cells {
            s += &format!("  {c:<col_w$}");
        }
        s.push('\n');
    }
    s
}
