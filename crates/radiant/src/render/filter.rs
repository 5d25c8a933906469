//! Pixel reconstruction filters, applied by splatting.
//!
//! Each sample is placed uniformly in its pixel and then adds its radiance,
//! weighted by the filter at the distance to each nearby pixel centre, to
//! every pixel within the filter's radius; a pixel's value is
//! `sum(w L) / sum(w)` (the weighted-average film of pbrt-v3 and Mitsuba 3;
//! pbrt-v4 section 8.8.1). Neighbouring samples share a pixel, which for
//! the Gaussian lowers the per-pixel variance by about `4 pi sigma^2`
//! samples' worth over giving each sample to one pixel. Adaptive budgets
//! box-filter instead (see the render driver).

/// A reconstruction filter (separable: `w(dx, dy) = w(dx) w(dy)`); the
/// kinds of Mitsuba 3's `rfilter` plugins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Uniform over the pixel's square (radius 0.5 px).
    Box,
    /// Gaussian with standard deviation `stddev` px, cut at 4 `stddev`
    /// and shifted to reach zero there, as Mitsuba 3's `gaussian`
    /// (`w(d) = max(0, exp(-d^2 / 2 sigma^2) - exp(-8))`; default 0.5 px).
    Gaussian { stddev: f64 },
    /// `w(d) = max(0, 1 - |d| / radius)` (Mitsuba's default radius: 1 px).
    Tent { radius: f64 },
    /// The cubic of Mitchell & Netravali (1988, "Reconstruction filters in
    /// computer graphics", eq. 8) with parameters `b`, `c` (radius 2 px;
    /// Mitsuba's `mitchell` default `b = c = 1/3`, `catmullrom` is `b = 0,
    /// c = 1/2`). Negative lobes sharpen.
    Mitchell { b: f64, c: f64 },
    /// The windowed sinc `sinc(d) sinc(d / lobes)` for `|d| < lobes` px
    /// (Mitsuba's `lanczos`, default 3 lobes).
    Lanczos { lobes: u32 },
}

impl Default for Filter {
    fn default() -> Self {
        Filter::Gaussian { stddev: 0.5 }
    }
}

impl Filter {
    /// Radius of the support (px).
    pub fn radius(&self) -> f64 {
        match *self {
            Filter::Box => 0.5,
            Filter::Gaussian { stddev } => 4.0 * stddev,
            Filter::Tent { radius } => radius,
            Filter::Mitchell { .. } => 2.0,
            Filter::Lanczos { lobes } => f64::from(lobes),
        }
    }

    /// The weight at distance `d` (px, one axis) from a pixel centre; zero
    /// at and beyond the radius.
    pub fn weight(&self, d: f64) -> f64 {
        match *self {
            Filter::Box => f64::from(u8::from(d.abs() < 0.5)),
            Filter::Gaussian { stddev } => {
                let alpha = -0.5 / (stddev * stddev);
                let r = self.radius();
                if d.abs() >= r { 0.0 } else { ((alpha * d * d).exp() - (alpha * r * r).exp()).max(0.0) }
            }
            Filter::Tent { radius } => (1.0 - d.abs() / radius).max(0.0),
            Filter::Mitchell { b, c } => mitchell(d.abs(), b, c),
            Filter::Lanczos { lobes } => {
                let (x, a) = (d.abs(), f64::from(lobes));
                match x {
                    _ if x >= a => 0.0,
                    _ if x < 1e-9 => 1.0,
                    _ => {
                        let (p, q) = (std::f64::consts::PI * x, std::f64::consts::PI * x / a);
                        p.sin() * q.sin() / (p * q)
                    }
                }
            }
        }
    }

    /// Mitsuba 3's name of the filter's kind.
    pub fn name(&self) -> &'static str {
        match self {
            Filter::Box => "box",
            Filter::Gaussian { .. } => "gaussian",
            Filter::Tent { .. } => "tent",
            Filter::Mitchell { .. } => "mitchell",
            Filter::Lanczos { .. } => "lanczos",
        }
    }
}

/// Mitchell & Netravali's cubic at `x = |d|` (their eq. 8, times 1/6).
fn mitchell(x: f64, b: f64, c: f64) -> f64 {
    let (x2, x3) = (x * x, x * x * x);
    let w = if x < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x3 + (-18.0 + 12.0 * b + 6.0 * c) * x2 + (6.0 - 2.0 * b)
    } else if x < 2.0 {
        (-b - 6.0 * c) * x3 + (6.0 * b + 30.0 * c) * x2 + (-12.0 * b - 48.0 * c) * x + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    w / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_vanish_at_the_radius_and_peak_at_the_centre() {
        let g = Filter::Gaussian { stddev: 0.5 };
        assert_eq!(g.weight(2.0), 0.0);
        assert!(g.weight(1.999) > 0.0 && g.weight(0.0) > g.weight(0.3) && g.weight(0.3) == g.weight(-0.3));
        assert!((g.weight(0.0) - (1.0 - (-8.0f64).exp())).abs() < 1e-15);
        assert_eq!((Filter::Box.weight(0.49), Filter::Box.weight(0.5)), (1.0, 0.0));
    }

    /// Each kernel is continuous at its knots, zero at its radius, and
    /// (for the ones that interpolate or are normalised) has the known
    /// integral: the Mitchell family integrates to 1 over the line, the
    /// tent to its radius, Catmull-Rom is 1 at 0 and 0 at 1.
    #[test]
    fn kernels_have_their_known_shapes() {
        let integral = |f: Filter| {
            let (r, n) = (f.radius(), 20_000);
            (0..n).map(|k| f.weight(-r + (k as f64 + 0.5) * 2.0 * r / n as f64)).sum::<f64>() * 2.0 * r
                / n as f64
        };
        for f in [Filter::Mitchell { b: 1.0 / 3.0, c: 1.0 / 3.0 }, Filter::Mitchell { b: 0.0, c: 0.5 }] {
            assert!((integral(f) - 1.0).abs() < 1e-6, "{f:?}: {}", integral(f));
            assert!((f.weight(1.0 - 1e-9) - f.weight(1.0 + 1e-9)).abs() < 1e-7);
            assert!(f.weight(2.0).abs() < 1e-12);
        }
        let cr = Filter::Mitchell { b: 0.0, c: 0.5 };
        assert!((cr.weight(0.0) - 1.0).abs() < 1e-15 && cr.weight(1.0).abs() < 1e-15);
        assert!((integral(Filter::Tent { radius: 1.5 }) - 1.5).abs() < 1e-6);
        let l = Filter::Lanczos { lobes: 3 };
        assert!(
            l.weight(0.0) == 1.0
                && l.weight(1.0).abs() < 1e-15
                && l.weight(1.5) < 0.0
                && l.weight(3.0) == 0.0
        );
    }
}
