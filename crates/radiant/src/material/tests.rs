//! Physics tests for every reflectance model: energy conservation,
//! reciprocity, pdf normalisation, sample weights consistent with
//! `eval / pdf`, and a chi-square test of the sampler against its pdf.

use super::*;
use crate::geom::Vec3;
use rand::RngExt;
use rand_pcg::Pcg64Mcg;
use std::f64::consts::PI;

fn rng(seed: u128) -> Pcg64Mcg {
    Pcg64Mcg::new(seed | 1)
}

fn u3(r: &mut Pcg64Mcg) -> [f64; 3] {
    [r.random(), r.random(), r.random()]
}

/// The non-delta models with a spread of parameters.
fn glossy_models() -> Vec<(&'static str, Material)> {
    let c = Rgb::new;
    vec![
        ("lambertian", Material::lambertian(c(0.8, 0.5, 0.2)).unwrap()),
        ("phong n=1", Material::Phong(Phong::new(c(0.5, 0.4, 0.3), c(0.5, 0.5, 0.6), 1.0).unwrap())),
        ("phong n=20", Material::Phong(Phong::new(c(0.2, 0.2, 0.2), c(0.8, 0.7, 0.6), 20.0).unwrap())),
        ("phong n=500", Material::Phong(Phong::new(c(0.0, 0.0, 0.0), c(1.0, 1.0, 1.0), 500.0).unwrap())),
        ("ward iso 0.1", Material::Ward(Ward::new(c(0.3, 0.3, 0.3), c(0.7, 0.6, 0.5), 0.1, 0.1).unwrap())),
        ("ward iso 0.5", Material::Ward(Ward::new(c(0.0, 0.0, 0.0), c(1.0, 1.0, 1.0), 0.5, 0.5).unwrap())),
        ("ward aniso", Material::Ward(Ward::new(c(0.1, 0.2, 0.1), c(0.9, 0.8, 0.9), 0.05, 0.3).unwrap())),
        ("ward1992 iso 0.1", Material::Ward(ward1992(c(0.3, 0.3, 0.3), c(0.5, 0.4, 0.3), 0.1, 0.1))),
        ("ward1992 aniso", Material::Ward(ward1992(c(0.1, 0.2, 0.1), c(0.5, 0.5, 0.5), 0.05, 0.2))),
        ("sandford-robertson e=0.1", sandford_robertson(c(0.2, 0.1, 0.05), c(0.1, 0.2, 0.3), 0.5, 0.1)),
        ("sandford-robertson e=0.5", sandford_robertson(c(0.2, 0.25, 0.2), c(0.1, 0.0, 0.15), 1.5, 0.5)),
        ("sandford-robertson b=0", sandford_robertson(c(0.5, 0.4, 0.3), c(0.3, 0.3, 0.3), 0.0, 0.3)),
        ("roughconductor beckmann 0.3", rough_metal(Distribution::Beckmann, 0.3, 0.3)),
        ("roughconductor ggx aniso", rough_metal(Distribution::Ggx, 0.05, 0.4)),
        ("roughplastic beckmann 0.1", rough_plastic(Distribution::Beckmann, 0.1)),
        ("roughplastic ggx 0.5", rough_plastic(Distribution::Ggx, 0.5)),
        ("plastic", plastic(None)),
        (
            "blend",
            Material::blend(
                0.3,
                rough_metal(Distribution::Ggx, 0.2, 0.2),
                rough_plastic(Distribution::Ggx, 0.3),
            )
            .unwrap(),
        ),
        (
            "textured roughplastic",
            Material::textured(
                rough_plastic(Distribution::Ggx, 0.2),
                vec![(
                    Param::DiffuseReflectance,
                    Texture::Checkerboard {
                        color0: Rgb::new(0.9, 0.1, 0.1),
                        color1: Rgb::new(0.1, 0.1, 0.9),
                        to_uv: UvTransform::default(),
                    },
                )],
            )
            .unwrap(),
        ),
        (
            "twosided",
            Material::two_sided(
                rough_plastic(Distribution::Ggx, 0.3),
                rough_metal(Distribution::Ggx, 0.1, 0.1),
            )
            .unwrap(),
        ),
    ]
}

fn microfacet(d: Distribution, ax: f64, ay: f64) -> Microfacet {
    Microfacet::new(d, ax, ay).unwrap()
}

/// Gold-like complex index.
fn rough_metal(d: Distribution, ax: f64, ay: f64) -> Material {
    let (eta, k) = (Rgb::new(0.14, 0.38, 1.44), Rgb::new(3.98, 2.39, 1.60));
    Material::conductor(eta, k, Rgb::WHITE, Some(microfacet(d, ax, ay))).unwrap()
}

fn plastic(roughness: Option<Microfacet>) -> Material {
    Material::Plastic(Plastic::new(Rgb::new(0.7, 0.4, 0.1), Rgb::WHITE, 1.5, false, roughness).unwrap())
}

fn rough_plastic(d: Distribution, alpha: f64) -> Material {
    plastic(Some(microfacet(d, alpha, alpha)))
}

/// Models that transmit: their directions cover the whole sphere.
fn transmissive_models() -> Vec<(&'static str, Material)> {
    vec![
        (
            "roughdielectric beckmann 0.1",
            Material::rough_dielectric(1.5, microfacet(Distribution::Beckmann, 0.1, 0.1)).unwrap(),
        ),
        (
            "roughdielectric ggx 0.4",
            Material::rough_dielectric(1.33, microfacet(Distribution::Ggx, 0.4, 0.4)).unwrap(),
        ),
        (
            "roughdielectric ggx aniso",
            Material::rough_dielectric(1.5, microfacet(Distribution::Ggx, 0.1, 0.5)).unwrap(),
        ),
        ("mask", Material::mask(0.6, rough_plastic(Distribution::Ggx, 0.3)).unwrap()),
    ]
}

fn ward1992(rho_d: Rgb, rho_s: Rgb, ax: f64, ay: f64) -> Ward {
    Ward::new(rho_d, rho_s, ax, ay).unwrap().with_normalisation(WardNormalisation::Ward1992)
}

fn sandford_robertson(rho_d: Rgb, epsilon: Rgb, b: f64, e: f64) -> Material {
    Material::SandfordRobertson(SandfordRobertson::new(rho_d, epsilon, b, e).unwrap())
}

/// Sandford-Robertson normalises the lobe per incidence direction, which
/// breaks reciprocity (see its module documentation).
fn is_reciprocal(name: &str) -> bool {
    !name.starts_with("sandford-robertson")
}

/// Lobes too narrow for the uniform-sampling albedo to be precise.
const NARROW_LOBES: [&str; 9] = [
    "phong n=500",
    "ward aniso",
    "ward iso 0.1",
    "ward1992 iso 0.1",
    "ward1992 aniso",
    "sandford-robertson e=0.1",
    "roughconductor ggx aniso",
    "roughplastic beckmann 0.1",
    "plastic",
];

fn outgoing(cos_theta: f64) -> Vec3 {
    spherical(cos_theta, 0.7)
}

/// Directional albedo `integral f cos dw` by uniform hemisphere sampling
/// (non-delta lobes only, so not for the smooth plastic):
/// independent of each model's own sampler.
fn albedo_uniform(m: &Material, wo: Vec3, n: usize, r: &mut Pcg64Mcg) -> Rgb {
    let sum = (0..n).fold(Rgb::BLACK, |acc, _| {
        let wi = frame::uniform_hemisphere([r.random(), r.random()]);
        acc + m.eval(wo, wi) * (wi.z * 2.0 * PI)
    });
    sum / n as f64
}

/// The albedo for light arriving from `wi` (the largest band), `integral
/// f(w_o, w_i) cos(theta_o) dw_o`, by uniform sampling, with its standard
/// error.
fn forward_albedo_uniform(m: &Material, wi: Vec3, n: usize, r: &mut Pcg64Mcg) -> (f64, f64) {
    let (mut sum, mut sum2) = (0.0, 0.0);
    for _ in 0..n {
        let wo = frame::uniform_hemisphere([r.random(), r.random()]);
        let v = m.eval(wo, wi).max_component() * wo.z * 2.0 * PI;
        (sum, sum2) = (sum + v, sum2 + v * v);
    }
    let mean = sum / n as f64;
    (mean, ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt())
}

/// The same albedo from the model's importance sampler.
fn albedo_sampled(m: &Material, wo: Vec3, n: usize, r: &mut Pcg64Mcg) -> Rgb {
    let sum = (0..n).fold(Rgb::BLACK, |acc, _| acc + m.sample(wo, u3(r)).map_or(Rgb::BLACK, |s| s.weight));
    sum / n as f64
}

#[test]
fn albedo_is_at_most_one_and_samplers_agree() {
    let mut r = rng(11);
    for (name, m) in glossy_models() {
        for cos_o in [1.0, 0.8, 0.5, 0.2, 0.05] {
            let wo = outgoing(cos_o);
            let sampled = albedo_sampled(&m, wo, 40_000, &mut r);
            if is_reciprocal(name) {
                // Importance-sampled weights are bounded (<= ~1), so their
                // mean has a standard error below 1/sqrt(n) = 0.005; 4 sigma.
                assert!(sampled.max_component() <= 1.0 + 0.02, "{name} cos {cos_o}: albedo {sampled:?}");
            } else {
                // Without reciprocity the energy balance is over the viewing
                // directions for light from a fixed direction (here `wo`).
                let (forward, se) = forward_albedo_uniform(&m, wo, 200_000, &mut r);
                assert!(forward <= 1.0 + 4.0 * se, "{name} cos {cos_o}: albedo {forward} +- {se}");
            }
            if !NARROW_LOBES.contains(&name) {
                // Uniform sampling of a peaked lobe has a large variance; only
                // compare on the broad ones (std error < 0.01 there).
                let uniform = albedo_uniform(&m, wo, 200_000, &mut r);
                let diff = (uniform - sampled).map(f64::abs).max_component();
                assert!(diff < 0.03, "{name} cos {cos_o}: sampled {sampled:?} vs uniform {uniform:?}");
            }
        }
    }
}

#[test]
fn lambertian_and_phong_albedo_closed_forms() {
    let mut r = rng(12);
    let white = Material::lambertian(Rgb::splat(0.6)).unwrap();
    let a = albedo_sampled(&white, outgoing(0.3), 1000, &mut r);
    assert!((a - Rgb::splat(0.6)).max_component().abs() < 1e-12, "cosine sampling is exact");
    // Modified Phong lobe at normal incidence: (n+2)/(2pi) int cos^(n+1) = 1.
    let phong = Material::Phong(Phong::new(Rgb::BLACK, Rgb::WHITE, 10.0).unwrap());
    let a = albedo_sampled(&phong, Vec3::Z, 100_000, &mut r);
    assert!((a.r - 1.0).abs() < 0.01, "{a:?}");
}

#[test]
fn brdfs_are_reciprocal() {
    let mut r = rng(13);
    for (name, m) in glossy_models().into_iter().filter(|(name, _)| is_reciprocal(name)) {
        for _ in 0..500 {
            let a = frame::uniform_hemisphere([r.random(), r.random()]);
            let b = frame::uniform_hemisphere([r.random(), r.random()]);
            let (fab, fba) = (m.eval(a, b), m.eval(b, a));
            assert!(
                (fab - fba).map(f64::abs).max_component() <= 1e-12 * fab.max_component().max(1.0),
                "{name}"
            );
        }
    }
}

#[test]
fn sample_weights_equal_eval_over_pdf() {
    let mut r = rng(14);
    for (name, m) in glossy_models().into_iter().chain(transmissive_models()) {
        for k in 0..2000 {
            let cos = r.random::<f64>().max(0.01);
            let wo = outgoing(if m.is_two_sided() && k % 2 == 1 { -cos } else { cos });
            let Some(s) = m.sample(wo, u3(&mut r)).filter(|s| !s.delta) else { continue };
            assert!((s.pdf - m.pdf(wo, s.wi)).abs() <= 1e-9 * s.pdf, "{name}");
            let expected = m.eval(wo, s.wi) * (s.wi.z.abs() / s.pdf);
            assert!((s.weight - expected).map(f64::abs).max_component() < 1e-9, "{name}");
        }
    }
}

/// Integral of `pdf` over a cell `[c0, c1] x [p0, p1]` of (cos theta, phi)
/// by a `K x K` midpoint rule (`dw = dcos dphi`); `K = 16` resolves the
/// narrowest lobe tested (Phong n = 500, angular width ~0.045 rad) in the
/// 16 x 32 chi-square cells to well under the counting noise.
fn cell_integral(m: &Material, wo: Vec3, c: (f64, f64), p: (f64, f64)) -> f64 {
    const K: usize = 16;
    let (dc, dp) = ((c.1 - c.0) / K as f64, (p.1 - p.0) / K as f64);
    let mut sum = 0.0;
    for i in 0..K {
        for j in 0..K {
            let w = spherical(c.0 + (i as f64 + 0.5) * dc, p.0 + (j as f64 + 0.5) * dp);
            sum += m.pdf(wo, w);
        }
    }
    sum * dc * dp
}

/// Upper tail of the chi-square distribution by the Wilson-Hilferty cube
/// root normal approximation (good to ~1e-3 in p for dof >= 10).
fn chi_square_p_value(chi2: f64, dof: f64) -> f64 {
    let z = ((chi2 / dof).cbrt() - (1.0 - 2.0 / (9.0 * dof))) / (2.0 / (9.0 * dof)).sqrt();
    0.5 * (1.0 - special::erf(z / 2f64.sqrt()))
}

/// Histogram of samples in a (cos theta, phi) grid against the integrated
/// pdf; cells expecting fewer than 5 are pooled, as are rejected samples
/// (expected: the pdf mass missing from the hemisphere).
fn chi_square(m: &Material, wo: Vec3, r: &mut Pcg64Mcg) -> f64 {
    const NP: usize = 32;
    const N: usize = 200_000;
    // Cells of 1/16 in cos(theta) over the hemisphere, or the sphere for
    // models that transmit; delta samples are pooled with the rejected.
    let (lo, nc) = if m.is_two_sided() { (-1.0, 32) } else { (0.0, 16) };
    let cell = (1.0 - lo) / nc as f64;
    let mut observed = vec![0.0; nc * NP + 1];
    for _ in 0..N {
        match m.sample(wo, u3(r)).filter(|s| !s.delta) {
            Some(s) => {
                let ci = (((s.wi.z - lo) / cell) as usize).min(nc - 1);
                let phi = s.wi.y.atan2(s.wi.x).rem_euclid(2.0 * PI);
                let pi = ((phi / (2.0 * PI) * NP as f64) as usize).min(NP - 1);
                observed[ci * NP + pi] += 1.0;
            }
            None => observed[nc * NP] += 1.0,
        }
    }
    let mut expected = vec![0.0; nc * NP + 1];
    for ci in 0..nc {
        for pi in 0..NP {
            let c = (lo + ci as f64 * cell, lo + (ci + 1) as f64 * cell);
            let p = (2.0 * PI * pi as f64 / NP as f64, 2.0 * PI * (pi + 1) as f64 / NP as f64);
            expected[ci * NP + pi] = N as f64 * cell_integral(m, wo, c, p);
        }
    }
    let mass: f64 = expected.iter().sum();
    expected[nc * NP] = (N as f64 - mass).max(0.0);
    let (mut chi2, mut cells, mut pool_o, mut pool_e) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e < 5.0 {
            (pool_o, pool_e) = (pool_o + o, pool_e + e);
        } else {
            chi2 += (o - e) * (o - e) / e;
            cells += 1;
        }
    }
    if pool_e > 5.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        cells += 1;
    }
    chi_square_p_value(chi2, (cells - 1) as f64)
}

#[test]
fn samplers_match_their_pdf_chi_square() {
    let mut r = rng(15);
    let models: Vec<_> = glossy_models().into_iter().chain(transmissive_models()).collect();
    let incidences = [0.95, 0.5, 0.15, -0.6];
    // Significance 1 % over all tests (Bonferroni), as in pbrt's and
    // Mitsuba's chi-square tests.
    let alpha = 0.01 / (models.len() * incidences.len()) as f64;
    for (name, m) in &models {
        for cos_o in incidences.into_iter().filter(|c| *c > 0.0 || m.is_two_sided()) {
            let p = chi_square(m, outgoing(cos_o), &mut r);
            assert!(p > alpha, "{name} at cos {cos_o}: chi-square p = {p:.2e}");
        }
    }
}

#[test]
fn pdfs_integrate_to_the_accepted_fraction() {
    let mut r = rng(16);
    for (name, m) in glossy_models().into_iter().chain(transmissive_models()) {
        let wo = outgoing(0.6);
        let (lo, nc, np) = if m.is_two_sided() { (-1.0, 64, 64) } else { (0.0, 32, 64) };
        let cell = (1.0 - lo) / nc as f64;
        let mut total = 0.0;
        for ci in 0..nc {
            for pi in 0..np {
                let c = (lo + ci as f64 * cell, lo + (ci + 1) as f64 * cell);
                let p = (2.0 * PI * pi as f64 / np as f64, 2.0 * PI * (pi + 1) as f64 / np as f64);
                total += cell_integral(&m, wo, c, p);
            }
        }
        let n = 100_000;
        let accepted =
            (0..n).filter(|_| m.sample(wo, u3(&mut r)).is_some_and(|s| !s.delta)).count() as f64 / n as f64;
        // Binomial standard error < 0.5/sqrt(n) = 0.0016; quadrature error
        // of the peaked lobes ~1e-3.
        assert!(total <= 1.0 + 3e-3, "{name}: pdf integrates to {total}");
        assert!((total - accepted).abs() < 0.008, "{name}: pdf mass {total} vs accepted {accepted}");
        if name == "lambertian" {
            assert!((total - 1.0).abs() < 1e-3);
        }
    }
}

#[test]
fn delta_models_conserve_energy() {
    let mut r = rng(17);
    let mirror = Material::mirror(Rgb::splat(0.9)).unwrap();
    let s = mirror.sample(outgoing(0.3), [0.5; 3]).unwrap();
    assert!(
        s.delta && (s.wi - frame::reflect_z(outgoing(0.3))).length() < 1e-15 && s.weight == Rgb::splat(0.9)
    );
    let glass = Material::dielectric(1.5).unwrap();
    for cos_o in [1.0, 0.5, 0.1, -0.5, -0.9] {
        let wo = outgoing(cos_o);
        let n = 20_000;
        let reflected = (0..n).filter(|_| glass.sample(wo, u3(&mut r)).unwrap().wi.z * wo.z > 0.0).count();
        let f = fresnel_dielectric(cos_o.abs(), if cos_o > 0.0 { 1.5 } else { 1.0 / 1.5 });
        // Binomial: sd <= 0.5 / sqrt(n) = 0.0035; 4 sd.
        assert!((reflected as f64 / n as f64 - f).abs() < 0.014, "cos {cos_o}: {reflected} vs F {f}");
    }
}

#[test]
fn split_adds_up_and_rejects_energy_creation() {
    let p = Phong::new(Rgb::splat(0.3), Rgb::splat(0.5), 10.0).unwrap();
    let s = Material::Phong(p).split();
    assert_eq!((s.weak, s.strong), (Rgb::splat(0.3), Rgb::splat(0.5)));
    assert!(Phong::new(Rgb::splat(0.6), Rgb::splat(0.5), 10.0).is_err());
    assert!(Ward::new(Rgb::splat(0.2), Rgb::splat(0.2), 0.0, 0.1).is_err());
    assert!(Material::lambertian(Rgb::new(1.1, 0.0, 0.0)).is_err());
}

/// Energy of the microfacet interfaces: a white rough conductor (a
/// perfect reflector) and a rough dielectric (reflection plus transmission
/// with the radiance change undone) keep all energy except what Smith's
/// single-scattering model loses to multiple bounces between microfacets:
/// 1-7 % at alpha 0.1 (GGX's long tail sends more below the horizon,
/// most at grazing incidence) and up to about a third at alpha 0.5 for
/// GGX with the separable Smith term (0.688 at normal incidence by an
/// independent quadrature; Heitz et al. 2016, "Multiple-scattering
/// microfacet BSDFs with the Smith model", fig. 1, shows losses of this
/// size). The bounds guard against gross loss; the metal's albedo is also
/// checked against a quadrature independent of its sampler.
#[test]
fn microfacet_energy_loss_is_only_multiple_scattering() {
    let mut r = rng(18);
    let n = 40_000;
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for (alpha, least) in [(0.1, 0.9), (0.5, 0.6)] {
            let white = Material::conductor(
                Rgb::BLACK,
                Rgb::splat(1e6),
                Rgb::WHITE,
                Some(microfacet(d, alpha, alpha)),
            )
            .unwrap();
            let glass = RoughDielectric { ior: 1.5, roughness: microfacet(d, alpha, alpha) };
            for cos_o in [1.0, 0.6, 0.3] {
                let wo = outgoing(cos_o);
                let metal = albedo_sampled(&white, wo, n, &mut r).r;
                // The sampler's mean against a quadrature of f cos over
                // half vectors (dw_i = 4 (wo.h) dh), independent of it.
                let quadrature = half_vector_albedo(&white, wo);
                assert!((metal - quadrature).abs() < 0.01, "{d:?} {alpha} {cos_o}: {metal} vs {quadrature}");
                let flux = (0..n).fold(0.0, |acc, _| {
                    let Some(s) = glass.sample(wo, u3(&mut r)) else { return acc };
                    acc + s.weight.r * if s.wi.z < 0.0 { 2.25 } else { 1.0 }
                }) / n as f64;
                for (what, e) in [("metal", metal), ("glass", flux)] {
                    assert!(e <= 1.0 + 0.01 && e >= least, "{d:?} alpha {alpha} cos {cos_o} {what}: {e}");
                }
            }
        }
    }
}

/// `integral f cos dw_i` of a reflection model by the midpoint rule over
/// the half vector's (cos theta, phi), 800 x 800 cells.
fn half_vector_albedo(m: &Material, wo: Vec3) -> f64 {
    let n = 800;
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let h = spherical((a as f64 + 0.5) / n as f64, 2.0 * PI * (b as f64 + 0.5) / n as f64);
            let wi = 2.0 * wo.dot(h) * h - wo;
            if wi.z > 0.0 && wo.dot(h) > 0.0 {
                sum += m.eval(wo, wi).r * wi.z * 4.0 * wo.dot(h);
            }
        }
    }
    sum * 2.0 * PI / (n * n) as f64
}

#[test]
fn thin_sheet_and_mask_split_light_as_stated() {
    let mut r = rng(19);
    let n = 20_000;
    let sheet = Material::thin_dielectric(1.5).unwrap();
    let wo = outgoing(0.5);
    let reflected = (0..n).filter(|_| sheet.sample(wo, u3(&mut r)).unwrap().wi.z > 0.0).count();
    let f = fresnel_dielectric(0.5, 1.5);
    // Binomial: 4 sd < 0.015.
    assert!((reflected as f64 / n as f64 - 2.0 * f / (1.0 + f)).abs() < 0.015);
    let through = sheet.sample(wo, [0.99, 0.5, 0.5]).unwrap();
    assert!(through.delta && (through.wi + wo).length() < 1e-15);
    let mask = Material::mask(0.25, Material::lambertian(Rgb::splat(0.5)).unwrap()).unwrap();
    let passed = (0..n).filter(|_| mask.sample(wo, u3(&mut r)).is_some_and(|s| s.wi == -wo)).count();
    assert!((passed as f64 / n as f64 - 0.75).abs() < 0.015);
    let split = mask.split();
    assert!((split.weak.r - 0.125).abs() < 1e-12 && (split.strong.r - 0.75).abs() < 1e-12);
}

/// The plastics' split: the coat's share is its normal-incidence Fresnel
/// reflectance, the substrate's never more than what enters.
#[test]
fn plastic_split_is_coat_fresnel_and_substrate() {
    for m in [plastic(None), rough_plastic(Distribution::Ggx, 0.2)] {
        let s = m.split();
        assert!((s.strong.r - 0.04).abs() < 0.01, "{s:?}");
        assert!(s.weak.r > 0.5 && s.weak.r + s.strong.r <= 1.0, "{s:?}");
    }
    let metal = rough_metal(Distribution::Ggx, 0.2, 0.2).split();
    assert!(metal.weak.is_black() && metal.strong.r > 0.9 && metal.strong.b < 0.5, "{metal:?}");
}
