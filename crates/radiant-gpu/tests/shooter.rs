//! The GPU shooter against radiant's CPU `HemicubeShooter`: per-element
//! receiver factors within the moved-pixel bound, a short progressive run
//! within the bound those factor differences imply, and closure in a
//! closed cube. Device handling: `common` (RADIANT_SKIP_GPU_TESTS=1 skips).

mod common;

use common::context;
use radiant::formfactor::FormFactorRow;
use radiant::formfactor::hemicube::{Coherence, DeltaFormFactors, Face, HemicubeOptions};
use radiant::geom::Subdivision;
use radiant::radiosity::DiffuseOptics;
use radiant::radiosity::{HemicubeShooter, ProgressiveRefinement, RadiosityScene, Shooter};
use radiant::scene::{SurfaceMode, builtin_mesh, builtin_scene};
use radiant_gpu::{FIXED_POINT_SCALE, GpuContext, GpuMode, GpuOptions, GpuShooter};

const R: u32 = 32;

/// The Cornell box, one patch per polygon, each split into 2 x 2 elements.
fn cornell() -> RadiosityScene {
    let scene = builtin_scene("cornell-box").unwrap();
    let optics = DiffuseOptics::of(&scene);
    let elements = Subdivision { factor: 2, max_area: None };
    RadiosityScene::new(scene.mesh().clone(), elements, &optics.reflectance, &optics.emission).unwrap()
}

/// The CLI's hemi-cube options at resolution R.
fn cpu_shooter(scene: &RadiosityScene) -> HemicubeShooter<'_> {
    let options = HemicubeOptions { resolution: R, coherence: Coherence::ALL_ON, grid_cells: None };
    HemicubeShooter::new(scene, options).unwrap()
}

fn gpu_shooter<'s>(scene: &'s RadiosityScene, ctx: &GpuContext, mode: GpuMode) -> GpuShooter<'s> {
    GpuShooter::new(scene, ctx.clone(), GpuOptions { resolution: R, mode, batch: None }).unwrap()
}

/// The bound on |F_{p→e}(GPU) - F_{p→e}(CPU)| of the GPU engine's tests: a
/// differing pixel (centre within the hardware's sub-pixel precision of an
/// edge) moves its delta factor between two entries, at most two edges of R
/// pixels per row, plus the batched reduction's fixed-point rounding (one
/// 2^-31 per run end, at most one per pixel of 3 R²).
fn row_bound() -> f64 {
    let delta = DeltaFormFactors::new(R).unwrap();
    let largest = Face::ALL.iter().flat_map(|&f| delta.face(f)).copied().fold(0.0, f64::max);
    2.0 * R as f64 * largest + 3.0 * (R * R) as f64 / FIXED_POINT_SCALE
}

/// F_{e→p} of every element for `patch`.
fn received<S: Shooter>(
    scene: &RadiosityScene,
    shooter: &S,
    ws: &mut S::Workspace,
    patch: usize,
) -> Vec<f64> {
    let mut row = FormFactorRow::new(scene.elements().patches().len());
    shooter.receiver_factors(scene, patch, ws, &mut row);
    row.values().to_vec()
}

/// Σ_e |ΔF_{p→e}| = Σ_e A_e |ΔF_{e→p}| / A_p: the fraction of p's shot
/// the two shooters place differently.
fn misplaced(scene: &RadiosityScene, patch: usize, a: &[f64], b: &[f64]) -> f64 {
    let elements = scene.elements().patches();
    let a_p = scene.patches().patches()[patch].area;
    a.iter().zip(b).zip(elements).map(|((x, y), e)| e.area * (x - y).abs() / a_p).sum()
}

#[test]
fn receiver_factors_match_the_cpu_shooter_within_the_edge_bound() {
    let Some(ctx) = context() else { return };
    let scene = cornell();
    let cpu = cpu_shooter(&scene);
    let mut cws = cpu.workspace();
    let bound = row_bound();
    let elements = scene.elements().patches();
    for mode in [GpuMode::Batched, GpuMode::Hw] {
        let gpu = gpu_shooter(&scene, &ctx, mode);
        let mut gws = gpu.workspace();
        for p in 0..scene.patches().patches().len() {
            let (c, g) = (received(&scene, &cpu, &mut cws, p), received(&scene, &gpu, &mut gws, p));
            let a_p = scene.patches().patches()[p].area;
            for (e, (x, y)) in c.iter().zip(&g).enumerate() {
                // F_{e→p} = F_{p→e} A_p / A_e scales the row bound.
                let limit = bound * a_p / elements[e].area;
                assert!((x - y).abs() <= limit, "{mode:?} patch {p}, element {e}: {x} vs {y} (> {limit:e})");
            }
        }
    }
}

#[test]
fn options_name_the_gpu_mode_and_resolution() {
    let Some(ctx) = context() else { return };
    let scene = cornell();
    assert_eq!(gpu_shooter(&scene, &ctx, GpuMode::Batched).options(), "gpu hemicube R=32, batched");
    assert_eq!(gpu_shooter(&scene, &ctx, GpuMode::HwSpatial).options(), "gpu hemicube R=32, hw-sc");
}

#[test]
fn progressive_run_matches_the_cpu_shooter_within_the_misplaced_power() {
    let Some(ctx) = context() else { return };
    let scene = cornell();
    let (cpu, gpu) = (cpu_shooter(&scene), gpu_shooter(&scene, &ctx, GpuMode::Batched));
    let (mut a, mut b) = (ProgressiveRefinement::new(&scene, &cpu), ProgressiveRefinement::new(&scene, &gpu));
    let (mut cws, mut gws) = (cpu.workspace(), gpu.workspace());
    let patches = scene.patches().patches();
    // Both shoot the CPU's choice of patch, so the runs differ only by the
    // factors. Shot k places a fraction d_k of its power P_k differently;
    // what is misplaced is reflected on at most ρ_max per bounce, so
    // Σ_e A_e |ΔB_e| ≤ ρ_max Σ_k P_k d_k / (1 - ρ_max) (all bands).
    let rho_max =
        (0..scene.elements().patches().len()).flat_map(|e| scene.reflectance(e).to_vec()).fold(0.0, f64::max);
    let mut misplaced_power = 0.0;
    for _ in 0..50 {
        let p = a.next_shooter().unwrap();
        let shot: f64 = a.shoot(p).iter().sum::<f64>() * patches[p].area;
        b.shoot(p);
        let (c, g) = (received(&scene, &cpu, &mut cws, p), received(&scene, &gpu, &mut gws, p));
        misplaced_power += shot * misplaced(&scene, p, &c, &g);
    }
    let bound = rho_max * misplaced_power / (1.0 - rho_max);
    let bands = scene.bands();
    let (ra, rb) = (&a.state().radiosity, &b.state().radiosity);
    let difference: f64 = scene
        .elements()
        .patches()
        .iter()
        .enumerate()
        .map(|(e, x)| x.area * (0..bands).map(|k| (ra[e * bands + k] - rb[e * bands + k]).abs()).sum::<f64>())
        .sum();
    let total: f64 = scene
        .elements()
        .patches()
        .iter()
        .enumerate()
        .map(|(e, x)| x.area * ra[e * bands..][..bands].iter().sum::<f64>())
        .sum();
    eprintln!("Σ A|ΔB| = {difference:e} W of Σ A B = {total:e} W; bound {bound:e} W");
    assert!(misplaced_power > 0.0 || difference == 0.0);
    assert!(difference <= bound, "Σ A|ΔB| = {difference:e} > {bound:e}");
}

#[test]
fn receiver_factors_close_in_a_closed_cube() {
    let Some(ctx) = context() else { return };
    let mesh = builtin_mesh("cube", SurfaceMode::Groups)
        .unwrap()
        .subdivided(Subdivision { factor: 2, max_area: None });
    let surfaces = mesh.surfaces().len();
    let (rho, emission) = (vec![vec![0.5]; surfaces], vec![vec![1.0]; surfaces]);
    let elements = Subdivision { factor: 2, max_area: None };
    let scene = RadiosityScene::new(mesh, elements, &rho, &emission).unwrap();
    for mode in [GpuMode::Batched, GpuMode::HwSpatial] {
        let gpu = gpu_shooter(&scene, &ctx, mode);
        let mut ws = gpu.workspace();
        for p in 0..scene.patches().patches().len() {
            let f = received(&scene, &gpu, &mut ws, p);
            let a_p = scene.patches().patches()[p].area;
            // Σ_e A_e F_{e→p} / A_p = Σ_e F_{p→e}: every pixel sees a
            // wall, so 1 up to rounding (fixed point: < 1e-9 for 3 R²
            // pixels; f64: ~1e-13).
            let sum: f64 = f.iter().zip(scene.elements().patches()).map(|(x, e)| x * e.area / a_p).sum();
            assert!((sum - 1.0).abs() < 1e-9, "{mode:?} patch {p}: Σ = {sum}");
        }
    }
}
