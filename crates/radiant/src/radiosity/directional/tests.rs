//! Whole-solver tests of the directional group against the diffuse solver
//! (its slow twin), closed forms and the energy books.

use super::*;
use crate::formfactor::closed_form::parallel_rectangles_offset;
use crate::formfactor::hemicube::HemicubeOptions;
use crate::geom::{Mesh, Subdivision, SurfaceId};
use crate::material::{Phong, Rgb};
use crate::progress::Flow;
use crate::radiosity::system::tests::box_scene;
use crate::radiosity::{HemicubeShooter, ProgressiveRefinement, RadiosityScene, StopRule};

fn options(resolution: u32) -> HemicubeOptions {
    HemicubeOptions { resolution, ..HemicubeOptions::default() }
}

fn converge(fraction: f64) -> StopRule {
    StopRule { unshot_fraction: fraction, ..StopRule::default() }
}

/// Adds the rectangle `origin + s u + t v` (s, t in [0, 1]) as n_u × n_v
/// patches of `surface`, front side along u × v.
fn grid(mesh: &mut Mesh, surface: SurfaceId, origin: Vec3, u: Vec3, v: Vec3, n: [usize; 2]) {
    for i in 0..n[0] {
        for j in 0..n[1] {
            let at =
                |a: usize, b: usize| origin + u * (a as f64 / n[0] as f64) + v * (b as f64 / n[1] as f64);
            mesh.add_polygon(surface, &[at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]).unwrap();
        }
    }
}

fn lambertian(n: usize) -> Vec<SurfaceOptics> {
    vec![SurfaceOptics::LAMBERTIAN; n]
}

#[test]
fn without_a_group_it_is_the_diffuse_solver_bit_for_bit() {
    let scene = box_scene(Vec3::new(1.0, 2.0, 1.5), [0.6, 0.3], 2);
    let rule = converge(1e-4);
    let shooter = HemicubeShooter::new(&scene, options(32)).unwrap();
    let mut diffuse = ProgressiveRefinement::new(&scene, &shooter);
    diffuse.run(&rule, |_, _| Flow::Continue);
    let system = DirectionalSystem::new(&scene, lambertian(6), options(32), 4).unwrap();
    let mut directional = system.refinement();
    directional.run(&rule, |_, _| Flow::Continue);
    assert_eq!(directional.progressive().state(), diffuse.state());
}

#[test]
fn an_isotropic_member_reproduces_the_lambertian_solution() {
    // Elements are the patches, so both paths solve the same linear system.
    let scene = box_scene(Vec3::new(1.0, 2.0, 1.5), [0.6, 0.3], 1);
    let shooter = HemicubeShooter::new(&scene, options(32)).unwrap();
    let mut diffuse = ProgressiveRefinement::new(&scene, &shooter);
    diffuse.run(&converge(1e-13), |_, _| Flow::Continue);
    let mut optics = lambertian(6);
    optics[1].reflection = Reflection::Isotropic;
    optics[3].reflection = Reflection::Isotropic;
    // The reciprocal rule: the group receives exactly what the shooters' hemi-cubes send.
    let system = DirectionalSystem::new(&scene, optics, options(32), 4)
        .unwrap()
        .with_incident_rule(IncidentRule::Reciprocal);
    let mut directional = system.refinement();
    directional.run(&converge(1e-13), |_, _| Flow::Continue);
    assert!(directional.group_shots() > 3);
    for (a, b) in directional.radiosity().iter().zip(&diffuse.state().radiosity) {
        assert!((a - b).abs() <= 1e-10 * (1.0 + b.abs()), "{a} vs {b}");
    }
}

/// An open scene: a Lambertian floor lit by a spotlight and a Lambertian
/// panel, a mirror wall and a glossy (Phong) wall; no ceiling.
fn mixed_scene() -> (RadiosityScene, Vec<SurfaceOptics>) {
    let mut mesh = Mesh::new();
    let floor = mesh.add_surface("floor");
    grid(&mut mesh, floor, Vec3::ZERO, Vec3::X * 2.0, Vec3::Y * 2.0, [4, 4]);
    let mirror = mesh.add_surface("mirror");
    grid(&mut mesh, mirror, Vec3::ZERO, Vec3::Y * 2.0, Vec3::Z, [4, 2]);
    let glossy = mesh.add_surface("glossy");
    grid(&mut mesh, glossy, Vec3::new(2.0, 0.0, 0.0), Vec3::Z, Vec3::Y * 2.0, [2, 4]);
    let light = mesh.add_surface("light");
    grid(&mut mesh, light, Vec3::new(0.8, 0.8, 1.5), Vec3::Y * 0.4, Vec3::X * 0.4, [1, 1]);
    let spot = mesh.add_surface("spot");
    grid(&mut mesh, spot, Vec3::new(1.5, 1.7, 1.2), Vec3::Y * 0.1, Vec3::X * 0.1, [1, 1]);
    let rho = vec![vec![0.5, 0.4, 0.3], vec![0.9, 0.8, 0.7], vec![0.5, 0.5, 0.5], vec![0.2; 3], vec![0.0; 3]];
    let emission = vec![vec![0.0; 3], vec![0.0; 3], vec![0.0; 3], vec![2.0, 1.0, 0.5], vec![0.0; 3]];
    let scene =
        RadiosityScene::new(mesh, Subdivision { factor: 2, max_area: None }, &rho, &emission).unwrap();
    let phong = Material::Phong(Phong::new(Rgb::splat(0.1), Rgb::splat(0.4), 10.0).unwrap());
    let axis = Vec3::new(-0.5, -0.5, -1.0).normalize();
    let optics = vec![
        SurfaceOptics::LAMBERTIAN,
        SurfaceOptics { reflection: Reflection::Mirror, spot: None },
        SurfaceOptics {
            reflection: Reflection::general(&phong, HemisphereResolution::default()).unwrap(),
            spot: None,
        },
        SurfaceOptics::LAMBERTIAN,
        SurfaceOptics {
            reflection: Reflection::Isotropic,
            spot: Some(SpotEmission {
                radiance: vec![50.0, 0.0, 80.0],
                axis,
                exponent: 4.0,
                cos_cutoff: 0.8,
            }),
        },
    ];
    (scene, optics)
}

#[test]
fn the_energy_books_close_after_every_step() {
    for rule in [IncidentRule::Gathered, IncidentRule::Reciprocal] {
        let (scene, optics) = mixed_scene();
        let system = DirectionalSystem::new(&scene, optics, options(48), 4).unwrap().with_incident_rule(rule);
        let mut solver = system.refinement();
        let emitted = solver.energy().emitted;
        assert!(emitted > 0.0);
        for _ in 0..40 {
            solver.step();
            let e = solver.energy();
            assert!(e.residual().abs() < 1e-10 * emitted, "{e:?}");
            assert!(e.absorbed_directional >= -1e-12 * emitted, "{e:?}");
        }
        solver.run(&converge(1e-6), |_, _| Flow::Continue);
        let e = solver.energy();
        assert!(solver.group_shots() >= 2);
        // Converged: what was emitted (and, gathered, the hemi-cubes' reciprocity term) is absorbed or escaped.
        let settled = e.absorbed_lambertian + e.absorbed_directional + e.escaped;
        assert!((settled - emitted - e.reciprocity).abs() < 2e-6 * emitted, "{e:?}");
        assert!(e.escaped > 0.1 * emitted);
        match rule {
            IncidentRule::Reciprocal => assert!(e.reciprocity.abs() < 1e-12 * emitted, "{e:?}"),
            IncidentRule::Gathered => assert!(e.reciprocity.abs() < 0.02 * emitted, "{e:?}"),
        }
    }
}

#[test]
fn the_group_shoots_when_its_unshot_power_is_the_largest() {
    let (scene, optics) = mixed_scene();
    let system = DirectionalSystem::new(&scene, optics, options(32), 4).unwrap();
    let mut solver = system.refinement();
    // The spotlight is a member: its emission makes the group the largest at first?
    let lambertian_best = solver.progressive().next_shooter().map(|p| solver.progressive().unshot_power(p));
    let first = solver.step().unwrap();
    assert_eq!(first.is_none(), solver.group_shots() == 1);
    assert_eq!(
        first.is_none(),
        lambertian_best.is_none_or(|b| b <= solver.energy().emitted - scene_diffuse_power(&scene))
    );
}

fn scene_diffuse_power(scene: &RadiosityScene) -> f64 {
    let patches = scene.patches().patches();
    (0..patches.len()).map(|p| patches[p].area * scene.emission(p).iter().sum::<f64>()).sum()
}

/// Emitter S and receiver R facing down at height h over a plane mirror:
/// R sees S only in the mirror, through the image S' at depth h, and its
/// own image R'. With uniform radiosity on R,
/// B_R = ρ_R ρ_s E F_{R→S'} / (1 - ρ_R ρ_s F_{R→R'}), F of parallel
/// rectangles 2h apart (Gross, Spindler & Hahne 1981).
fn mirror_case(n: usize, resolution: u32, rule: IncidentRule) -> (f64, f64) {
    let (rho_s, rho_r, e, h) = (0.8, 0.3, 1.0, 1.13);
    let (sx, sy, rx, ry) = ([-1.3, -0.7], [-0.22, 0.22], [0.65, 1.2], [-0.3, 0.25]);
    let rectangle = |mesh: &mut Mesh, s, x: [f64; 2], y: [f64; 2]| {
        let (u, v) = (Vec3::Y * (y[1] - y[0]), Vec3::X * (x[1] - x[0]));
        grid(mesh, s, Vec3::new(x[0], y[0], h), u, v, [4, 4]);
    };
    let mut mesh = Mesh::new();
    let mirror = mesh.add_surface("mirror");
    grid(&mut mesh, mirror, Vec3::new(-1.55, -0.8, 0.0), Vec3::X * 3.0, Vec3::Y * 1.5, [2 * n, n]);
    let source = mesh.add_surface("source");
    rectangle(&mut mesh, source, sx, sy);
    let receiver = mesh.add_surface("receiver");
    rectangle(&mut mesh, receiver, rx, ry);
    let rho = [vec![rho_s], vec![0.0], vec![rho_r]];
    let emission = [vec![0.0], vec![e], vec![0.0]];
    let scene = RadiosityScene::new(mesh, Subdivision::default(), &rho, &emission).unwrap();
    let optics = vec![
        SurfaceOptics { reflection: Reflection::Mirror, spot: None },
        SurfaceOptics::LAMBERTIAN,
        SurfaceOptics::LAMBERTIAN,
    ];
    let system =
        DirectionalSystem::new(&scene, optics, options(resolution), 4).unwrap().with_incident_rule(rule);
    let mut solver = system.refinement();
    solver.run(&converge(1e-9), |_, _| Flow::Continue);
    let elements = scene.elements().patches();
    let (mut power, mut area) = (0.0, 0.0);
    for (k, x) in elements.iter().enumerate() {
        if x.surface == receiver {
            power += x.area * solver.radiosity()[k];
            area += x.area;
        }
    }
    let f_image = parallel_rectangles_offset(rx, ry, sx, sy, 2.0 * h);
    let f_self = parallel_rectangles_offset(rx, ry, rx, ry, 2.0 * h);
    let exact = rho_r * rho_s * e * f_image / (1.0 - rho_r * rho_s * f_self);
    (power / area, exact)
}

#[test]
fn a_plane_mirror_adds_the_image_source_once_its_mesh_is_fine_enough() {
    // Hall & Rushmeier's Fig. 2: a coarse mirror leaves gaps in the reflected light.
    let (coarse, exact) = mirror_case(4, 64, IncidentRule::Gathered);
    assert!((coarse - exact).abs() > 0.2 * exact, "{coarse} vs {exact}");
    let (fine, exact) = mirror_case(12, 64, IncidentRule::Gathered);
    assert!((fine - exact).abs() < 0.03 * exact, "{fine} vs {exact}");
}

/// A floor lit by a panel through a glossy wall; the floor's radiosity
/// with `reflection` on the wall.
fn glossy_case(reflection: Reflection, wall_rho: f64) -> Vec<f64> {
    let mut mesh = Mesh::new();
    let floor = mesh.add_surface("floor");
    grid(&mut mesh, floor, Vec3::ZERO, Vec3::X * 2.0, Vec3::Y, [4, 2]);
    let wall = mesh.add_surface("wall");
    grid(&mut mesh, wall, Vec3::new(2.0, 0.0, 0.0), Vec3::Z, Vec3::Y, [2, 2]);
    let light = mesh.add_surface("light");
    grid(&mut mesh, light, Vec3::new(0.0, 0.0, 0.5), Vec3::Y, Vec3::Z * 0.5, [1, 1]);
    let rho = [vec![0.5; 3], vec![wall_rho; 3], vec![0.0; 3]];
    let emission = [vec![0.0; 3], vec![0.0; 3], vec![1.0, 0.5, 0.25]];
    let scene = RadiosityScene::new(mesh, Subdivision::default(), &rho, &emission).unwrap();
    let optics =
        vec![SurfaceOptics::LAMBERTIAN, SurfaceOptics { reflection, spot: None }, SurfaceOptics::LAMBERTIAN];
    let system = DirectionalSystem::new(&scene, optics, options(16), 2).unwrap();
    let mut solver = system.refinement();
    solver.run(&converge(1e-9), |_, _| Flow::Continue);
    solver.radiosity()[..8 * 3].to_vec()
}

#[test]
fn the_reflectance_hemisphere_converges_to_direct_evaluation() {
    let phong = Material::Phong(Phong::new(Rgb::splat(0.1), Rgb::splat(0.6), 12.0).unwrap());
    let direct = match Reflection::general(&phong, HemisphereResolution::default()).unwrap() {
        Reflection::General { hemisphere, material, .. } => {
            glossy_case(Reflection::General { hemisphere, material, direct: true }, 0.7)
        }
        _ => unreachable!(),
    };
    let unlit = glossy_case(Reflection::Lambertian, 0.0);
    let error = |r: HemisphereResolution| {
        let got = glossy_case(Reflection::general(&phong, r).unwrap(), 0.7);
        // Relative to what the wall adds to the floor.
        let norm: f64 = direct.iter().zip(&unlit).map(|(a, b)| a - b).sum();
        got.iter().zip(&direct).map(|(a, b)| (a - b).abs()).sum::<f64>() / norm
    };
    let coarse = error(HemisphereResolution { rings: 3, sectors: 8, incidence: 4 });
    let fine = error(HemisphereResolution { rings: 16, sectors: 64, incidence: 32 });
    eprintln!("hemisphere vs Eq. 9: coarse {coarse:.4}, fine {fine:.4}");
    assert!(fine < 0.5 * coarse && fine < 0.03, "coarse {coarse}, fine {fine}");
    assert!(direct.iter().zip(&unlit).all(|(a, b)| a > b));
}

#[test]
#[ignore]
fn print_mirror_convergence() {
    for n in [4, 8, 12, 16, 24] {
        for r in [32, 48, 64] {
            for rule in [IncidentRule::Gathered, IncidentRule::Reciprocal] {
                let t = std::time::Instant::now();
                let (got, exact) = mirror_case(n, r, rule);
                eprintln!(
                    "n={n} R={r} {rule:?}: {got:.6} exact {exact:.6} err {:+.4} ({:.2}s)",
                    (got - exact) / exact,
                    t.elapsed().as_secs_f64()
                );
            }
        }
    }
}
