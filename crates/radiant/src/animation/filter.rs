//! Temporal filters of per-frame values: element radiosities (each element
//! is the same piece of the same surface in every frame, so filtering by
//! element follows moving objects: motion compensated) or image pixels
//! (a fixed place on the screen: not motion compensated).
//!
//! With x_k the values of frame k, the filtered values are
//!
//! - box of radius r: y_k = Σ_{j=k-r}^{k+r} x_j / (2r + 1);
//! - Gaussian of deviation σ (frames): y_k = Σ_j w_{j-k} x_j / Σ_j w_{j-k},
//!   w_d = exp(-d² / 2σ²), |d| <= ⌈3σ⌉;
//! - exponential with weight α: y_k = α x_k + (1 - α) y_{k-1}, y_first =
//!   x_first (causal, no look-ahead);
//!
//! where a centred window reaches past the first or last frame, the weights
//! of the frames it holds are renormalised. A centred window needs the
//! frames after k: [`TemporalFilter::push`] hands frame k back once frame
//! k + r is in, [`TemporalFilter::finish`] the rest. Averaging the
//! progressive solutions of nearby frames averages their residual errors,
//! which is what lets each frame be solved on a coarser mesh or to a looser
//! tolerance for the same flicker (Rushmeier's 1990 progress report; the
//! note it announces is not in the source).

use std::collections::VecDeque;

/// Which temporal filter (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterKind {
    None,
    Box { radius: usize },
    Gaussian { sigma: f64 },
    Exponential { alpha: f64 },
}

impl FilterKind {
    /// Frames each side of the centre a window holds (0 for causal filters).
    pub fn radius(&self) -> usize {
        match *self {
            FilterKind::Box { radius } => radius,
            FilterKind::Gaussian { sigma } => (3.0 * sigma).ceil() as usize,
            FilterKind::None | FilterKind::Exponential { .. } => 0,
        }
    }

    /// The weight of a frame `d` frames from the centre.
    fn weight(&self, d: usize) -> f64 {
        match *self {
            FilterKind::Gaussian { sigma } => (-((d * d) as f64) / (2.0 * sigma * sigma)).exp(),
            _ => 1.0,
        }
    }

    /// Refuses parameters that are not a filter: σ and α must be finite,
    /// σ > 0 (at most 100 frames) and 0 < α <= 1, radius at most 100.
    pub fn check(&self) -> Result<(), String> {
        match *self {
            FilterKind::Box { radius } if radius > 100 => {
                Err(format!("box radius {radius}: at most 100 frames"))
            }
            FilterKind::Gaussian { sigma } if !(sigma > 0.0 && sigma <= 100.0) => {
                Err(format!("gaussian sigma {sigma}: give more than 0 and at most 100 frames"))
            }
            FilterKind::Exponential { alpha } if !(alpha > 0.0 && alpha <= 1.0) => {
                Err(format!("exponential alpha {alpha}: give more than 0 and at most 1"))
            }
            _ => Ok(()),
        }
    }
}

/// A filter running over a sequence of frames (module docs).
#[derive(Clone, Debug)]
pub struct TemporalFilter {
    kind: FilterKind,
    /// Frames in, oldest first, with their numbers: the window's past and
    /// the frames waiting for their future.
    frames: VecDeque<(i64, Vec<f64>)>,
    /// The next frame to hand back.
    next: Option<i64>,
    /// The exponential filter's last output.
    smoothed: Option<Vec<f64>>,
}

impl TemporalFilter {
    pub fn new(kind: FilterKind) -> TemporalFilter {
        TemporalFilter { kind, frames: VecDeque::new(), next: None, smoothed: None }
    }

    /// Takes frame `frame` (numbers consecutive) and hands back the frames
    /// now filtered, in order.
    pub fn push(&mut self, frame: i64, values: Vec<f64>) -> Vec<(i64, Vec<f64>)> {
        if let FilterKind::Exponential { alpha } = self.kind {
            let y = match self.smoothed.take() {
                Some(prev) => values.iter().zip(&prev).map(|(x, p)| alpha * x + (1.0 - alpha) * p).collect(),
                None => values,
            };
            self.smoothed = Some(y.clone());
            return vec![(frame, y)];
        }
        self.next.get_or_insert(frame);
        self.frames.push_back((frame, values));
        let r = self.kind.radius() as i64;
        let mut out = Vec::new();
        while let Some(next) = self.next.filter(|&n| n + r <= frame) {
            out.push((next, self.centred(next)));
            self.advance(next);
        }
        out
    }

    /// Hands back the frames still waiting for their future (the windows
    /// cut at the last frame).
    pub fn finish(&mut self) -> Vec<(i64, Vec<f64>)> {
        let mut out = Vec::new();
        while let Some(next) = self.next.filter(|&n| self.frames.back().is_some_and(|(last, _)| n <= *last)) {
            out.push((next, self.centred(next)));
            self.advance(next);
        }
        out
    }

    /// The weighted mean over the frames held within the radius of `centre`.
    fn centred(&self, centre: i64) -> Vec<f64> {
        let r = self.kind.radius() as i64;
        let window = self.frames.iter().filter(|(k, _)| (k - centre).abs() <= r);
        let mut sum: Option<Vec<f64>> = None;
        let mut total = 0.0;
        for (k, x) in window {
            let w = self.kind.weight((k - centre).unsigned_abs() as usize);
            total += w;
            match &mut sum {
                Some(s) => s.iter_mut().zip(x).for_each(|(s, x)| *s += w * x),
                None => sum = Some(x.iter().map(|x| w * x).collect()),
            }
        }
        let mut y = sum.unwrap_or_default();
        y.iter_mut().for_each(|v| *v /= total);
        y
    }

    /// Moves past `done`, dropping frames no later window needs.
    fn advance(&mut self, done: i64) {
        let r = self.kind.radius() as i64;
        self.next = Some(done + 1);
        while self.frames.front().is_some_and(|(k, _)| *k < done + 1 - r) {
            self.frames.pop_front();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Frames 0..n of one value each; the filter's outputs in order.
    fn run(kind: FilterKind, xs: &[f64]) -> Vec<(i64, f64)> {
        let mut f = TemporalFilter::new(kind);
        let mut out: Vec<(i64, f64)> = Vec::new();
        for (k, x) in xs.iter().enumerate() {
            out.extend(f.push(k as i64, vec![*x]).into_iter().map(|(k, y)| (k, y[0])));
        }
        out.extend(f.finish().into_iter().map(|(k, y)| (k, y[0])));
        out
    }

    #[test]
    fn every_frame_comes_back_once_in_order() {
        let xs: Vec<f64> = (0..9).map(|k| (k * k) as f64).collect();
        for kind in [
            FilterKind::None,
            FilterKind::Box { radius: 2 },
            FilterKind::Gaussian { sigma: 1.0 },
            FilterKind::Exponential { alpha: 0.3 },
        ] {
            let frames: Vec<i64> = run(kind, &xs).iter().map(|(k, _)| *k).collect();
            assert_eq!(frames, (0..9).collect::<Vec<_>>(), "{kind:?}");
        }
        assert_eq!(run(FilterKind::None, &xs).iter().map(|(_, y)| *y).collect::<Vec<_>>(), xs);
    }

    #[test]
    fn the_box_averages_its_window_and_renormalises_at_the_ends() {
        let xs = [1.0, 2.0, 6.0, 3.0, 8.0];
        let y = run(FilterKind::Box { radius: 1 }, &xs);
        assert_relative_eq!(y[0].1, 1.5);
        assert_relative_eq!(y[2].1, (2.0 + 6.0 + 3.0) / 3.0);
        assert_relative_eq!(y[4].1, 5.5);
    }

    #[test]
    fn filters_keep_a_constant_and_a_straight_line_inside() {
        // Symmetric weights that sum to one: a constant stays, and a line
        // stays where the window is whole.
        let line: Vec<f64> = (0..20).map(|k| 3.0 + 0.5 * k as f64).collect();
        for kind in [FilterKind::Box { radius: 3 }, FilterKind::Gaussian { sigma: 1.5 }] {
            let r = kind.radius();
            for (k, y) in run(kind, &line) {
                if k as usize >= r && (k as usize) + r < line.len() {
                    assert_relative_eq!(y, line[k as usize], epsilon = 1e-12);
                }
            }
            assert!(run(kind, &[2.0; 7]).iter().all(|(_, y)| (y - 2.0).abs() < 1e-12));
        }
    }

    #[test]
    fn averaging_cuts_the_variance_of_independent_noise() {
        // Var(mean of n independent values) = Var / n: the box of radius 2
        // over ±1 from splitmix64 (Steele, Lea & Flood 2014). Over 4000
        // frames the variance estimate's relative standard error is about
        // sqrt(2 / 800) = 5 %, so 0.2 ± 0.05 is five of them.
        let mut z = 0u64;
        let mut next = || {
            z = z.wrapping_add(0x9e3779b97f4a7c15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d049bb133111eb);
            x ^ (x >> 31)
        };
        let noise: Vec<f64> = (0..4000).map(|_| if next() >> 63 == 0 { 1.0 } else { -1.0 }).collect();
        let y = run(FilterKind::Box { radius: 2 }, &noise);
        let var = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
        let inner: Vec<f64> = y[2..y.len() - 2].iter().map(|(_, y)| *y).collect();
        let ratio = var(&inner) / var(&noise);
        assert!((ratio - 0.2).abs() < 0.05, "variance ratio {ratio}");
    }

    #[test]
    fn the_exponential_filter_is_the_recursion() {
        let y = run(FilterKind::Exponential { alpha: 0.25 }, &[4.0, 0.0, 8.0]);
        assert_relative_eq!(y[0].1, 4.0);
        assert_relative_eq!(y[1].1, 3.0);
        assert_relative_eq!(y[2].1, 0.25 * 8.0 + 0.75 * 3.0);
    }

    #[test]
    fn refuses_parameters_that_are_not_filters() {
        assert!(FilterKind::Gaussian { sigma: 0.0 }.check().is_err());
        assert!(FilterKind::Gaussian { sigma: f64::NAN }.check().is_err());
        assert!(FilterKind::Exponential { alpha: 1.5 }.check().is_err());
        assert!(FilterKind::Box { radius: 1000 }.check().is_err());
        assert!(FilterKind::Box { radius: 2 }.check().is_ok());
    }
}
