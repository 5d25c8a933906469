//! What `radiant radiosity` writes: VTU (per-element and per-vertex
//! radiosity), PLY (vertex colours), EXR/PNG (an image from the scene
//! camera), the convergence log (CSV) and its plot (SVG).

use anyhow::{Context, Result};
use radiant::io::{CellMesh, DataArray, srgb_encode, write_exr, write_ply, write_png, write_vtu};
use radiant::material::Rgb;
use radiant::radiosity::ShotReport;
use radiant::render::{BackFaces, Camera, GouraudMesh, Image, rasterize};
use std::io::Write;
use std::path::Path;

/// A solution ready to write: elements as cells, radiosity per element
/// (W/m², bands per element) and per point (area-weighted).
pub struct Display {
    pub cells: CellMesh,
    pub bands: usize,
    /// Total radiosity B_e so far.
    pub radiosity: Vec<f64>,
    /// B_e + ρ_e × ambient (Cohen et al. 1988), for display.
    pub display: Vec<f64>,
    /// `display` averaged to the points.
    pub point_display: Vec<f64>,
}

impl Display {
    pub fn new(cells: CellMesh, bands: usize, radiosity: Vec<f64>, display: Vec<f64>) -> Display {
        let point_display = cells.point_average(&display, bands);
        Display { cells, bands, radiosity, display, point_display }
    }

    /// RGB of the first three bands (the rest ignored, missing ones 0).
    fn rgb(&self, values: &[f64], k: usize) -> Rgb {
        let band = |b: usize| if b < self.bands { values[k * self.bands + b] } else { 0.0 };
        Rgb::new(band(0), band(1), band(2))
    }
}

/// Writes the output file by its extension.
pub fn write(path: &Path, display: &Display, camera: &Camera) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("vtu") => write_vtu_file(path, display),
        Some("ply") => write_ply_file(path, display),
        Some("exr") => Ok(write_exr(path, &image(display, camera)?)?),
        Some("png") => Ok(write_png(path, &image(display, camera)?, 0.0)?),
        _ => Err(crate::failure::bad_input_msg(format!("{}: unknown output format", path.display()))),
    }
}

/// True for an extension [`write`] knows.
pub fn known_extension(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("vtu" | "ply" | "exr" | "png"))
}

/// True for the outputs drawn as pictures at the camera's size.
pub fn is_image(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("exr" | "png"))
}

fn write_vtu_file(path: &Path, d: &Display) -> Result<()> {
    let cell = [
        DataArray { name: "radiosity", components: d.bands, values: &d.radiosity },
        DataArray { name: "display_radiosity", components: d.bands, values: &d.display },
    ];
    let point = [DataArray { name: "display_radiosity", components: d.bands, values: &d.point_display }];
    Ok(write_vtu(path, &d.cells, &point, &cell)?)
}

fn write_ply_file(path: &Path, d: &Display) -> Result<()> {
    let colours: Vec<[u8; 3]> = (0..d.cells.points.len())
        .map(|p| {
            // Displayed radiance L = B / π, clamped to [0, 1] and sRGB encoded.
            let c = d.rgb(&d.point_display, p).to_array();
            c.map(|x| (srgb_encode((x / std::f64::consts::PI).clamp(0.0, 1.0)) * 255.0).round() as u8)
        })
        .collect();
    Ok(write_ply(path, &d.cells, &colours)?)
}

/// Antialiasing samples per pixel axis of the image (a k x k grid of
/// sub-pixel centres, box-averaged: 16 per pixel).
const IMAGE_SAMPLES: u32 = 4;

/// The image through `camera` by the library's z-buffer rasteriser (the
/// hemi-cube's scan converter): the display radiosity interpolated from
/// the vertices (Gouraud, perspective-correct), as radiance B / π.
pub fn image(d: &Display, camera: &Camera) -> Result<Image> {
    let mesh = GouraudMesh::from_points(&d.cells, d.bands, &d.point_display);
    rasterize(&mesh, camera, IMAGE_SAMPLES, BackFaces::Black).map_err(crate::failure::bad_input)
}

/// Writes the convergence log as CSV (`shots,seconds,unshot_fraction`) and
/// an SVG plot of log10(unshot fraction) against shots beside it.
pub fn write_log(path: &Path, log: &[ShotReport]) -> Result<()> {
    let mut csv = radiant::io::AtomicFile::create(path)?;
    writeln!(csv, "shots,seconds,unshot_fraction")?;
    for r in log {
        writeln!(csv, "{},{},{}", r.shots, r.seconds, r.unshot_fraction)?;
    }
    csv.commit()?;
    let svg_path = path.with_extension("svg");
    let mut svg = radiant::io::AtomicFile::create(&svg_path)?;
    svg.write_all(plot(log).as_bytes()).with_context(|| format!("writing {}", svg_path.display()))?;
    svg.commit()?;
    Ok(())
}

/// A line plot of log10(unshot fraction) against shots, 640 x 400.
fn plot(log: &[ShotReport]) -> String {
    let (w, h, m) = (640.0, 400.0, 50.0);
    let last = log.last().map_or(1, |r| r.shots.max(1)) as f64;
    let first = log.first().map_or(0, |r| r.shots) as f64;
    let logs: Vec<f64> = log.iter().map(|r| r.unshot_fraction.max(1e-300).log10()).collect();
    let low = logs.iter().copied().fold(0.0, f64::min).floor().min(-1.0);
    let x = |s: f64| m + (s - first) / (last - first).max(1.0) * (w - 2.0 * m);
    let y = |l: f64| m + l / low * (h - 2.0 * m);
    let points: Vec<String> =
        log.iter().zip(&logs).map(|(r, l)| format!("{:.1},{:.1}", x(r.shots as f64), y(*l))).collect();
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<line x1="{m}" y1="{m}" x2="{m}" y2="{b}" stroke="black"/>
<line x1="{m}" y1="{b}" x2="{r}" y2="{b}" stroke="black"/>
<text x="{cx}" y="{t}" text-anchor="middle">shots ({first} .. {last})</text>
<text x="12" y="{cy}" transform="rotate(-90 12 {cy})" text-anchor="middle">log10 unshot fraction</text>
"#,
        b = h - m,
        r = w - m,
        cx = w / 2.0,
        t = h - 15.0,
        cy = h / 2.0,
    );
    for k in 0..=(-low as i64) {
        let yy = y(-(k as f64));
        out += &format!(r#"<text x="{}" y="{yy:.1}" text-anchor="end">{}</text>"#, m - 5.0, -k);
        out += "\n";
    }
    out += &format!(r#"<polyline fill="none" stroke="steelblue" points="{}"/>"#, points.join(" "));
    out += "\n</svg>\n";
    out
}
