//! Writes synthetic BRDF measurements as CSV for `radiant fit-brdf`:
//! a gonioreflectometer-like layout ([`radiant::fit::Layout`]) sampled from
//! a known model, with optional multiplicative noise.
//!
//! ```text
//! cargo run --release -p radiant --example brdf_samples -- KIND OUT.csv [NOISE] [SEED]
//! ```
//!
//! KIND: `ward`, `sandford-robertson` (known parameters, printed), or
//! `plastic` / `metal`: the reference GGX microfacet BRDF
//! ([`radiant::fit::ReferenceMicrofacet`]) that neither model fits exactly.

use radiant::fit::{Layout, ModelParams, ReferenceMicrofacet, synthesize};
use radiant::geom::Vec3;
use radiant::material::Rgb;
use std::fmt::Write;

/// A BRDF `f(w_i, w_o)` per band (1/sr).
type Brdf = Box<dyn Fn(Vec3, Vec3) -> [f64; 3]>;

fn brdf(kind: &str) -> Option<Brdf> {
    let model = |p: ModelParams| -> Option<Brdf> {
        eprintln!("{kind}: {p:?}");
        let m = p.material().ok()?;
        Some(Box::new(move |wi, wo| m.eval(wo, wi).to_array()))
    };
    let microfacet = |m: ReferenceMicrofacet| -> Option<Brdf> {
        eprintln!("{kind}: {m:?}");
        Some(Box::new(move |wi, wo| m.eval(wi, wo).to_array()))
    };
    match kind {
        "ward" => model(ModelParams::Ward {
            rho_d: Rgb::new(0.3, 0.2, 0.1),
            rho_s: Rgb::splat(0.15),
            alpha_x: 0.12,
            alpha_y: 0.12,
        }),
        "sandford-robertson" => model(ModelParams::SandfordRobertson {
            rho_d: Rgb::new(0.25, 0.15, 0.1),
            epsilon: Rgb::new(0.2, 0.3, 0.35),
            b: 0.6,
            e: 0.15,
        }),
        "plastic" => microfacet(ReferenceMicrofacet { kd: Rgb::new(0.5, 0.15, 0.08), f0: 0.04, alpha: 0.15 }),
        "metal" => microfacet(ReferenceMicrofacet { kd: Rgb::BLACK, f0: 0.9, alpha: 0.3 }),
        _ => None,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: brdf_samples ward|sandford-robertson|plastic|metal OUT.csv [NOISE] [SEED]";
    let (Some(kind), Some(out)) = (args.first(), args.get(1)) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let noise: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let Some(f) = brdf(kind) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let data = synthesize(f, 3, &Layout::default(), noise, seed);
    let mut text = String::from("theta_i,phi_i,theta_o,phi_o,r,g,b\n");
    let angles = |w: Vec3| (w.z.clamp(-1.0, 1.0).acos(), w.y.atan2(w.x));
    for s in &data.samples {
        let ((ti, pi), (to, po)) = (angles(s.wi), angles(s.wo));
        let _ = writeln!(text, "{ti},{pi},{to},{po},{},{},{}", s.value[0], s.value[1], s.value[2]);
    }
    if let Err(e) = std::fs::write(out, text) {
        eprintln!("{out}: {e}");
        std::process::exit(1);
    }
}
