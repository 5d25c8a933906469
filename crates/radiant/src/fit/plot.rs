//! Polar lobe plots: for several incidence angles, the measured in-plane
//! scan (dots) against fitted models (curves), radius proportional to the
//! BRDF (band mean, linear, each panel scaled to its largest measured value;
//! model curves beyond it are clipped at the rim), angle
//! from the normal (up; the specular side to the right, the light's side
//! to the left with its direction drawn dashed). As SVG text (labelled) or
//! an RGB raster (unlabelled, the same geometry) for PNG.

use super::lobe::{Scan, in_plane_directions};
use crate::material::Material;
use std::f64::consts::FRAC_PI_2;
use std::fmt::Write;

/// A fitted model to draw.
pub struct Curve {
    pub label: String,
    /// sRGB colour.
    pub colour: [u8; 3],
    /// `(signed angle, BRDF)` points along the plane of incidence.
    pub points: Vec<(f64, f64)>,
}

/// One incidence angle.
pub struct Panel {
    pub theta_i: f64,
    pub data: Vec<(f64, f64)>,
    pub curves: Vec<Curve>,
}

/// Colours of successive fits (matplotlib's "tab10" blue, orange, green).
pub const COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [255, 127, 14], [44, 160, 44]];

const PANEL_W: f64 = 320.0;
const PANEL_H: f64 = 190.0;
const RADIUS: f64 = 150.0;
const LEGEND_H: f64 = 28.0;

fn band_mean(v: &[f64; 3], bands: usize) -> f64 {
    v[..bands].iter().sum::<f64>() / bands as f64
}

/// Panels for up to `count` of the scans (spread over the incidence
/// angles), each with the data and every labelled material.
pub fn panels(scans: &[Scan], bands: usize, fits: &[(String, Material)], count: usize) -> Vec<Panel> {
    let n = scans.len();
    let chosen: Vec<usize> = if n <= count || count < 2 {
        (0..n.min(count.max(1))).collect()
    } else {
        (0..count).map(|k| (k * (n - 1) + (count - 1) / 2) / (count - 1)).collect()
    };
    chosen
        .into_iter()
        .map(|k| {
            let scan = &scans[k];
            let data = scan
                .angles
                .iter()
                .zip(&scan.samples)
                .map(|(a, s)| (*a, band_mean(&s.value, bands)))
                .collect();
            let curves = fits
                .iter()
                .zip(COLOURS.iter().cycle())
                .map(|((label, m), colour)| {
                    let points = (-178..=178)
                        .map(|h| {
                            let s = (h as f64 * 0.5).to_radians();
                            let (wi, wo) = in_plane_directions(scan.theta_i, scan.phi_i, s);
                            (s, band_mean(&m.eval(wo, wi).to_array(), bands))
                        })
                        .collect();
                    Curve { label: label.clone(), colour: *colour, points }
                })
                .collect();
            Panel { theta_i: scan.theta_i, data, curves }
        })
        .collect()
}

/// Panel-local pixel position of `(angle, value)` with `scale` = largest
/// value.
fn position(k: usize, angle: f64, value: f64, scale: f64) -> (f64, f64) {
    let r = RADIUS * (value / scale).clamp(0.0, 1.05);
    let (cx, cy) = (k as f64 * PANEL_W + PANEL_W / 2.0, PANEL_H - 15.0);
    (cx + r * angle.sin(), cy - r * angle.cos())
}

fn scale_of(p: &Panel) -> f64 {
    p.data.iter().map(|d| d.1).fold(0.0_f64, f64::max).max(1e-12)
}

/// A line segment between two points of the picture (pixels).
type Segment = [(f64, f64); 2];

/// Line segments of the frame: surface, outer arc, normal, light direction.
fn frame_segments(k: usize, theta_i: f64) -> (Vec<Segment>, Segment) {
    let mut lines = vec![[position(k, -FRAC_PI_2, 1.0, 1.0), position(k, FRAC_PI_2, 1.0, 1.0)]];
    lines.push([position(k, 0.0, 0.0, 1.0), position(k, 0.0, 1.0, 1.0)]);
    let arc: Vec<(f64, f64)> =
        (-18..=18).map(|a| position(k, a as f64 * 5f64.to_radians(), 1.0, 1.0)).collect();
    lines.extend(arc.windows(2).map(|w| [w[0], w[1]]));
    (lines, [position(k, 0.0, 0.0, 1.0), position(k, -theta_i, 1.0, 1.0)])
}

fn width(panels: &[Panel]) -> f64 {
    PANEL_W * panels.len().max(1) as f64
}

/// The plot as an SVG document.
pub fn svg(panels: &[Panel], title: &str) -> String {
    let (w, h) = (width(panels), PANEL_H + LEGEND_H);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let hex = |c: [u8; 3]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    for (k, p) in panels.iter().enumerate() {
        let scale = scale_of(p);
        let (frame, light) = frame_segments(k, p.theta_i);
        for [a, b] in frame {
            let _ = writeln!(
                s,
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#bbb\"/>",
                a.0, a.1, b.0, b.1
            );
        }
        let _ = writeln!(
            s,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>",
            light[0].0, light[0].1, light[1].0, light[1].1
        );
        for c in &p.curves {
            let pts: Vec<String> = c
                .points
                .iter()
                .map(|&(a, v)| position(k, a, v, scale))
                .map(|(x, y)| format!("{x:.1},{y:.1}"))
                .collect();
            let _ = writeln!(
                s,
                "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\" points=\"{}\"/>",
                hex(c.colour),
                pts.join(" ")
            );
        }
        for &(a, v) in &p.data {
            let (x, y) = position(k, a, v, scale);
            let _ = writeln!(s, "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"1.6\" fill=\"black\"/>");
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.0}\" y=\"16\">theta_i = {:.0} deg, max {:.3} 1/sr</text>",
            k as f64 * PANEL_W + 8.0,
            p.theta_i.to_degrees(),
            scale
        );
    }
    let mut x = 8.0;
    let y = PANEL_H + 18.0;
    let _ = writeln!(
        s,
        "<circle cx=\"{x}\" cy=\"{}\" r=\"3\" fill=\"black\"/><text x=\"{}\" y=\"{y}\">data</text>",
        y - 4.0,
        x + 8.0
    );
    x += 60.0;
    for c in panels.first().map(|p| p.curves.as_slice()).unwrap_or_default() {
        let _ = writeln!(
            s,
            "<line x1=\"{x}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"{2}\" stroke-width=\"2\"/><text x=\"{3}\" y=\"{y}\">{4}</text>",
            y - 4.0,
            x + 20.0,
            hex(c.colour),
            x + 26.0,
            escape(&c.label)
        );
        x += 30.0 + 7.0 * c.label.len() as f64;
    }
    let _ = writeln!(s, "<text x=\"{:.0}\" y=\"{y}\" text-anchor=\"end\">{}</text>", w - 8.0, escape(title));
    s.push_str("</svg>\n");
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// An RGB8 raster of the plot: `(width, height, pixels)`.
pub fn raster(panels: &[Panel]) -> (u32, u32, Vec<u8>) {
    let (w, h) = (width(panels) as usize, (PANEL_H + LEGEND_H) as usize);
    let mut canvas = Canvas { w, h, pixels: vec![255; 3 * w * h] };
    for (k, p) in panels.iter().enumerate() {
        let scale = scale_of(p);
        let (frame, light) = frame_segments(k, p.theta_i);
        for [a, b] in frame {
            canvas.line(a, b, [190; 3], 0);
        }
        canvas.line(light[0], light[1], [120; 3], 0);
        for c in &p.curves {
            let pts: Vec<(f64, f64)> = c.points.iter().map(|&(a, v)| position(k, a, v, scale)).collect();
            for seg in pts.windows(2) {
                canvas.line(seg[0], seg[1], c.colour, 1);
            }
        }
        for &(a, v) in &p.data {
            let q = position(k, a, v, scale);
            canvas.dot(q, [0; 3], 1);
        }
    }
    // Legend swatches (no text): data, then each fit in order.
    let y = PANEL_H + 14.0;
    canvas.dot((12.0, y), [0; 3], 2);
    for (j, c) in panels.first().map(|p| p.curves.as_slice()).unwrap_or_default().iter().enumerate() {
        let x = 40.0 + 50.0 * j as f64;
        canvas.line((x, y), (x + 30.0, y), c.colour, 1);
    }
    (w as u32, h as u32, canvas.pixels)
}

struct Canvas {
    w: usize,
    h: usize,
    pixels: Vec<u8>,
}

impl Canvas {
    fn dot(&mut self, (x, y): (f64, f64), colour: [u8; 3], radius: i64) {
        let (cx, cy) = (x.round() as i64, y.round() as i64);
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (px, py) = (cx + dx, cy + dy);
                if px >= 0 && py >= 0 && (px as usize) < self.w && (py as usize) < self.h {
                    let i = 3 * (py as usize * self.w + px as usize);
                    self.pixels[i..i + 3].copy_from_slice(&colour);
                }
            }
        }
    }

    /// A line of half-thickness `radius` pixels, by stepping one pixel at a
    /// time along its longer axis.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), colour: [u8; 3], radius: i64) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.dot((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), colour, radius);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{Layout, find_scans, synthesize};
    use crate::material::Rgb;

    #[test]
    fn plots_have_a_panel_per_chosen_scan_and_draw_the_lobe() {
        let m = Material::lambertian(Rgb::splat(0.5)).unwrap();
        let data = synthesize(|wi, wo| m.eval(wo, wi).to_array(), 1, &Layout::default(), 0.0, 1);
        let scans = find_scans(&data.samples);
        let p = panels(&scans, 1, &[("lambert".into(), m)], 4);
        assert_eq!(p.len(), 4);
        assert!(p[0].theta_i < p[3].theta_i);
        let text = svg(&p, "test");
        assert!(text.starts_with("<svg") && text.contains("lambert") && text.trim_end().ends_with("</svg>"));
        let (w, h, pixels) = raster(&p);
        assert_eq!(pixels.len(), 3 * (w * h) as usize);
        // A Lambertian lobe is a half circle at full radius: its top pixel
        // in the first panel is drawn in the fit's colour.
        let (x, y) = position(0, 0.0, 1.0, 1.0);
        let i = 3 * (y.round() as usize * w as usize + x.round() as usize);
        assert!(pixels[i..i + 3] == COLOURS[0] || pixels[i..i + 3] == [0, 0, 0]);
    }
}
