//! What `radiant render --json` reports per phase of a render (each
//! pre-pass stage and each camera pass: wall and CPU seconds) and per
//! trial layer (the mean relative standard error), for the tables of the
//! multi-pass papers (Rushmeier, Patterson & Veerasamy 1993, Tables 2-3:
//! the time of each pass and its mean `I_dev / I`).

use radiant::render::Film;
use std::time::Instant;

/// CPU seconds (user + system, all threads) of this process so far, from
/// /proc/self/stat (clock ticks of 1/100 s); 0 where unreadable.
pub fn process_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the command name (which may hold spaces): utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let ticks: f64 = rest.split_whitespace().skip(11).take(2).filter_map(|t| t.parse::<f64>().ok()).sum();
    ticks / 100.0
}

/// One phase: a pre-pass stage ("radiosity", "sources") or a camera pass
/// ("pass high frequency"), with the seconds it took.
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct Phase {
    pub name: String,
    pub wall_s: f64,
    pub cpu_s: f64,
}

/// The phases so far: each [`Timeline::mark`] ends the running phase and
/// begins the next.
#[derive(Debug, Default)]
pub struct Timeline {
    phases: Vec<Phase>,
    running: Option<(String, Instant, f64)>,
}

impl Timeline {
    /// Ends the running phase and starts `name`.
    pub fn mark(&mut self, name: String) {
        self.close();
        self.running = Some((name, Instant::now(), process_cpu_seconds()));
    }

    /// Ends the running phase (if any).
    pub fn close(&mut self) {
        if let Some((name, start, cpu)) = self.running.take() {
            let (wall_s, cpu_s) = (start.elapsed().as_secs_f64(), process_cpu_seconds() - cpu);
            self.phases.push(Phase { name, wall_s, cpu_s });
        }
    }

    /// The finished phases.
    pub fn phases(&self) -> &[Phase] {
        &self.phases
    }
}

/// A camera layer's trials: how many, and the mean over the pixels of
/// `I_dev / I`, the standard error of the layer's mean (luminance) over
/// the layer's own value and over the displayed image's.
#[derive(serde::Serialize, Clone, Debug, PartialEq)]
pub struct TrialError {
    pub layer: String,
    pub samples: u64,
    pub mean_rel_error: Option<f64>,
    pub mean_rel_error_display: Option<f64>,
}

/// The [`TrialError`] of every layer with trials (pixels with at least
/// two trials and a positive value count).
pub fn trial_errors(film: &Film) -> Vec<TrialError> {
    let display = film.display_image();
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    film.layers()
        .iter()
        .filter(|l| l.pixels().iter().any(|p| p.count() >= 2))
        .map(|l| {
            let (mut own, mut shown) = (Vec::new(), Vec::new());
            for (p, d) in l.pixels().iter().zip(&display.pixels) {
                if p.count() < 2 {
                    continue;
                }
                let se = p.std_error().luminance();
                if p.mean().luminance() > 0.0 {
                    own.push(se / p.mean().luminance());
                }
                if d.luminance() > 0.0 {
                    shown.push(se / d.luminance());
                }
            }
            TrialError {
                layer: l.name().to_string(),
                samples: l.pixels().iter().map(|p| p.count() as u64).sum(),
                mean_rel_error: mean(own),
                mean_rel_error_display: mean(shown),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_follow_the_marks_and_cpu_time_grows() {
        let mut t = Timeline::default();
        t.mark("a".into());
        let start = process_cpu_seconds();
        let mut x = 0u64;
        while process_cpu_seconds() - start < 0.05 {
            x = x.wrapping_add(std::hint::black_box(1));
        }
        t.mark("b".into());
        t.close();
        let names: Vec<&str> = t.phases().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert!(t.phases()[0].cpu_s >= 0.05 && x > 0, "{:?}", t.phases());
        assert!(t.phases()[0].wall_s >= t.phases()[1].wall_s);
    }
}
