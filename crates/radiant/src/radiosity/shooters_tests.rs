//! Tests of the source- and receiver-side shooters against exact factors.

use super::*;
use crate::formfactor::analytic::polygon_to_polygon;
use crate::formfactor::hemicube::Coherence;
use crate::geom::{Mesh, Subdivision};
use crate::progress::Flow;
use crate::radiosity::system::tests::cube_scene;
use crate::radiosity::{ProgressiveRefinement, StopRule};

fn options(resolution: u32) -> HemicubeOptions {
    HemicubeOptions { resolution, coherence: Coherence::SW, grid_cells: None }
}

fn square(z: f64, up: bool) -> Vec<Vec3> {
    let mut v =
        vec![Vec3::new(0.0, 0.0, z), Vec3::new(1.0, 0.0, z), Vec3::new(1.0, 1.0, z), Vec3::new(0.0, 1.0, z)];
    if !up {
        v.reverse();
    }
    v
}

/// A unit floor (surface 0, facing up, split into k x k elements) under a
/// unit emitter (surface 1, facing down) at height `h`; one patch each.
fn plates(h: f64, k: u32, blocker: bool) -> RadiosityScene {
    let mut mesh = Mesh::new();
    let floor = mesh.add_surface("floor");
    mesh.add_polygon(floor, &square(0.0, true)).unwrap();
    let light = mesh.add_surface("light");
    mesh.add_polygon(light, &square(h, false)).unwrap();
    let mut rho = vec![vec![0.5], vec![0.0]];
    let mut emission = vec![vec![0.0], vec![1.0]];
    if blocker {
        let b = mesh.add_surface("blocker");
        let c = |x: f64, y: f64| Vec3::new(x, y, 0.5 * h);
        mesh.add_polygon(b, &[c(0.4, 0.4), c(0.6, 0.4), c(0.6, 0.6), c(0.4, 0.6)]).unwrap();
        rho.push(vec![0.0]);
        emission.push(vec![0.0]);
    }
    RadiosityScene::new(mesh, Subdivision { factor: k, max_area: None }, &rho, &emission).unwrap()
}

/// RMS relative error of F_{e→light} over the floor elements, against the
/// exact area-to-area factors.
fn floor_error<S: Shooter>(scene: &RadiosityScene, shooter: &S) -> f64 {
    let mut ws = shooter.workspace();
    let mut row = FormFactorRow::new(scene.elements().patches().len());
    shooter.receiver_factors(scene, 1, &mut ws, &mut row);
    let light = scene.patches().patches()[1].polygon.vertices().to_vec();
    let floor = scene.elements_of(0);
    let sum: f64 = floor
        .clone()
        .map(|e| {
            let exact =
                polygon_to_polygon(scene.elements().patches()[e].polygon.vertices(), &light, 1e-10).value;
            (row.values()[e] / exact - 1.0).powi(2)
        })
        .sum();
    (sum / floor.len() as f64).sqrt()
}

#[test]
fn receiver_side_is_accurate_for_small_near_receivers_where_the_hemicube_is_not() {
    // 32 x 32 elements of side 1/32 at 0.2 below a unit emitter. The
    // hemi-cube sees the elements from the emitter's centroid only, so its
    // F_{p→e} is F_{dA(centroid)→e}: elements under the centre get too much,
    // those under the edges too little (0.885 vs 0.690 in total), and the
    // A_p/A_e scale adds pixel aliasing. The receiver side integrates over
    // the whole emitter exactly and is off by the point-for-area error at
    // the element only, O((1/32 / 0.2)²) ≈ 2 % at the most and far less in
    // the RMS.
    let scene = plates(0.2, 32, false);
    let source = floor_error(&scene, &HemicubeShooter::new(&scene, options(64)).unwrap());
    let by_ray =
        floor_error(&scene, &ReceiverShooter::new(&scene, ReceiverVisibility::Ray, options(64)).unwrap());
    let by_items = floor_error(
        &scene,
        &ReceiverShooter::new(&scene, ReceiverVisibility::ItemBuffer, options(64)).unwrap(),
    );
    eprintln!(
        "RMS relative error of F_e->p: hemi-cube {source:.4}, receiver+ray {by_ray:.5}, receiver+items {by_items:.5}"
    );
    assert!(by_ray < 0.01, "{by_ray}");
    // Item-buffer visibility keeps the exact factor for every element that
    // wins a pixel but drops those that win none (here about 1 %, each an
    // error of 1), so it sits between the two.
    assert!(by_items < 0.1 * source, "{by_items} vs {source}");
    assert!(source > 10.0 * by_ray, "hemi-cube {source} vs receiver {by_ray}");
    // The hemi-cube error is mostly the centroid bias, which resolution
    // does not remove.
    let finer = floor_error(&scene, &HemicubeShooter::new(&scene, options(512)).unwrap());
    assert!(finer > 0.8 * source, "{finer} vs {source}");
}

#[test]
fn both_shooters_see_the_blocker_shadow() {
    let scene = plates(1.0, 20, true);
    // Element under the blocker's centre: (9, 9) of the 20 x 20 floor elements.
    let centre = (0..400)
        .find(|&e| {
            let c = scene.elements().patches()[e].centroid;
            (c.x - 0.475).abs() < 1e-9 && (c.y - 0.475).abs() < 1e-9
        })
        .unwrap();
    let corner = 0;
    let ray = ReceiverShooter::new(&scene, ReceiverVisibility::Ray, options(128)).unwrap();
    let hemi = HemicubeShooter::new(&scene, options(128)).unwrap();
    for received in [factors(&scene, &ray), factors(&scene, &hemi)] {
        assert_eq!(received[centre], 0.0);
        assert!(received[corner] > 0.01);
    }
}

fn factors<S: Shooter>(scene: &RadiosityScene, shooter: &S) -> Vec<f64> {
    let mut row = FormFactorRow::new(scene.elements().patches().len());
    shooter.receiver_factors(scene, 1, &mut shooter.workspace(), &mut row);
    row.values().to_vec()
}

#[test]
fn prr_with_real_shooters_conserves_energy_in_a_closed_cube() {
    // The unit cube: 24 patches split 3 x 3; the exact-factor reference
    // uses F_{e→p} = A_p / (A_total - A_own) only as a conservation check,
    // so compare energy: in a closed enclosure, absorbed = emitted, to the
    // closure error of the factors (hemi-cube at R = 128: ~1e-3;
    // receiver side: the point-for-area error of elements 1/6 wide seen
    // from patches up to a corner away, a few 1e-3).
    let scene = cube_scene([0.5, 0.5], 3);
    let hemi = HemicubeShooter::new(&scene, options(128)).unwrap();
    let ray = ReceiverShooter::new(&scene, ReceiverVisibility::Ray, options(128)).unwrap();
    for imbalance in [energy_imbalance(&scene, &hemi), energy_imbalance(&scene, &ray)] {
        assert!(imbalance < 0.02, "{imbalance}");
    }
}

/// |absorbed + unshot - emitted| / emitted after converging to 1e-6, band 0.
fn energy_imbalance<S: Shooter>(scene: &RadiosityScene, shooter: &S) -> f64 {
    let mut prr = ProgressiveRefinement::new(scene, shooter);
    prr.run(&StopRule { unshot_fraction: 1e-6, ..StopRule::default() }, |_, _| Flow::Continue);
    let elements = scene.elements().patches();
    let emitted: f64 =
        (0..elements.len()).map(|e| elements[e].area * scene.emission(scene.patch_of(e))[0]).sum();
    let absorbed: f64 = (0..elements.len())
        .map(|e| {
            let rho = scene.reflectance(e)[0];
            let reflected = prr.state().radiosity[e * 2] - scene.emission(scene.patch_of(e))[0];
            elements[e].area * reflected * (1.0 - rho) / rho
        })
        .sum();
    (absorbed - emitted).abs() / emitted
}

#[test]
fn hemicube_shots_do_not_depend_on_the_thread_count() {
    // 864 elements: several transform chunks. Run from the test thread the
    // engine draws the faces in parallel on the global pool; run on a
    // worker of a one-thread pool it does everything on that thread.
    let scene = cube_scene([0.6, 0.3], 6);
    let options = HemicubeOptions { resolution: 32, ..HemicubeOptions::default() };
    let shooter = HemicubeShooter::new(&scene, options).unwrap();
    let run = || {
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        let rule = StopRule { unshot_fraction: 0.0, max_shots: Some(30), max_seconds: None };
        prr.run(&rule, |_, _| Flow::Continue);
        prr.into_state()
    };
    let parallel = run();
    assert_eq!(parallel.shots, 30);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    assert_eq!(parallel, pool.install(run));
}
