//! One band of pixel rows: visibility into a depth and item buffer by the
//! hemi-cube's scan converter, then deferred Gouraud shading and the box
//! average of each pixel's k x k samples.

use super::project::{Projected, Views};
use crate::formfactor::hemicube::{DepthPlane, FaceTarget, NONE, ScreenPolygon};
use crate::material::Rgb;

/// Pixel rows per band (the unit of parallel work).
pub const BAND_ROWS: usize = 8;

/// A band's depth (w = 1/d) and item (triangle id) buffers, reused.
pub struct Buffers {
    depth: Vec<f32>,
    item: Vec<u32>,
}

impl Buffers {
    pub fn new(views: &Views) -> Buffers {
        let n = views.width * BAND_ROWS * views.samples;
        Buffers { depth: vec![0.0; n], item: vec![NONE; n] }
    }
}

/// Renders band `band` into `out` (its pixel rows, row-major).
pub fn render_band(views: &Views, band: usize, buffers: &mut Buffers, out: &mut [Rgb]) {
    let k = views.samples;
    let pixel_width = views.width / k;
    let rows = out.len() / pixel_width;
    let first_row = band * BAND_ROWS * k;
    let items = visible(views, band, first_row, rows * k, buffers);
    let norm = 1.0 / (k * k) as f64;
    for (index, pixel) in out.iter_mut().enumerate() {
        let (px, py) = (index % pixel_width, index / pixel_width);
        let mut sum = Rgb::BLACK;
        for sy in py * k..(py + 1) * k {
            let y = (first_row + sy) as f64 + 0.5;
            for sx in px * k..(px + 1) * k {
                let id = items[sy * views.width + sx];
                if let Some(t) = views.triangles.get(id as usize).and_then(Option::as_ref) {
                    sum += t.shade.at(sx as f64 + 0.5, y);
                }
            }
        }
        *pixel = sum * norm;
    }
}

/// Draws the band's triangles (ascending id, so exact depth ties go to the
/// smaller, as in the hemi-cube) into `sample_rows` rows starting at
/// sample row `first_row`; returns the item buffer.
pub fn visible<'b>(
    views: &Views,
    band: usize,
    first_row: usize,
    sample_rows: usize,
    buffers: &'b mut Buffers,
) -> &'b [u32] {
    let n = views.width * sample_rows;
    let (depth, item) = (&mut buffers.depth[..n], &mut buffers.item[..n]);
    depth.fill(0.0);
    item.fill(NONE);
    let mut target = FaceTarget::new(views.width, sample_rows, depth, item);
    for &id in &views.bins[band] {
        if let Some(t) = &views.triangles[id as usize] {
            let (screen, plane) = shifted(t, first_row as f64);
            target.draw(&screen, &plane, id, |_, _| {});
        }
    }
    &buffers.item[..n]
}

/// A triangle's polygon and depth plane in band coordinates, `y0` sample
/// rows up. Two triangles sharing an edge shift its ends identically, so
/// the fill rule's guarantees hold within the band.
fn shifted(t: &Projected, y0: f64) -> (ScreenPolygon, DepthPlane) {
    let mut screen = t.screen;
    screen.points[..screen.len].iter_mut().for_each(|p| p[1] -= y0);
    let plane = DepthPlane { constant: t.depth.constant + t.depth.y_coef * y0, ..t.depth };
    (screen, plane)
}
