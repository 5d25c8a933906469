//! Cross-checks of the three casters: watertightness on closed meshes, the
//! fast casters against the brute-force twin, and edge cases.

use super::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn random_point(rng: &mut impl Rng, scale: f32) -> Vec3f {
    Vec3f::new(rng.random(), rng.random(), rng.random()) * scale
}

fn random_direction(rng: &mut impl Rng) -> Vec3f {
    loop {
        let d = random_point(rng, 2.0) - Vec3f::ONE;
        if d.length_squared() > 1e-4 && d.length_squared() <= 1.0 {
            return d;
        }
    }
}

/// Random triangles of size ~`size` in the unit cube, a few of them flat
/// along an axis and a few degenerate.
fn soup(rng: &mut impl Rng, n: usize, size: f32) -> Vec<[Vec3f; 3]> {
    (0..n)
        .map(|k| {
            let a = random_point(rng, 1.0);
            let mut t = [a, a + random_direction(rng) * size, a + random_direction(rng) * size];
            match k % 17 {
                0 => t.iter_mut().for_each(|p| p.z = a.z),
                1 => t[2] = t[1],
                _ => {}
            }
            t
        })
        .collect()
}

/// A UV sphere of radius 1 with `n` bands: closed, every vertex and edge shared.
fn sphere(n: usize) -> Vec<[Vec3f; 3]> {
    let point = |i: usize, j: usize| {
        let (theta, phi) =
            (std::f32::consts::PI * i as f32 / n as f32, std::f32::consts::TAU * j as f32 / n as f32);
        let (st, ct) = theta.sin_cos();
        let (sp, cp) = phi.sin_cos();
        if i == 0 || i == n { Vec3f::new(0.0, 0.0, ct) } else { Vec3f::new(st * cp, st * sp, ct) }
    };
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let j1 = (j + 1) % n;
            let (a, b, c, d) = (point(i, j), point(i + 1, j), point(i + 1, j1), point(i, j1));
            out.push([a, b, c]);
            out.push([a, c, d]);
        }
    }
    out
}

fn casters(triangles: &[[Vec3f; 3]]) -> Vec<(&'static str, Box<dyn RayCaster>)> {
    vec![
        ("brute", Box::new(BruteForce::new(triangles))),
        ("bvh", Box::new(Bvh::new(triangles))),
        ("grid", Box::new(UniformGrid::new(triangles, GSII_RESOLUTION))),
    ]
}

#[test]
fn rays_through_shared_vertices_and_edges_never_escape_a_closed_sphere() {
    let tris = sphere(24);
    let mut rng = Pcg64::seed_from_u64(1);
    let mut targets: Vec<Vec3f> =
        tris.iter().flat_map(|t| [t[0], 0.5 * (t[0] + t[1]), 0.5 * (t[1] + t[2])]).collect();
    targets.truncate(1500);
    for (name, caster) in casters(&tris) {
        for &target in &targets {
            // From a random inside point through the vertex or edge point.
            let origin = random_direction(&mut rng) * 0.5;
            let ray = Ray::new(origin, target - origin);
            assert!(caster.intersect(&ray).is_some(), "{name}: ray to {target} escaped");
            assert!(caster.occluded(&ray), "{name}: occluded missed {target}");
        }
    }
}

/// t depends on the triangle and the ray only, so it must agree exactly;
/// the triangle may differ only at an exact tie (a shared edge), and then
/// the fast caster's triangle must be hit at the same t with the same (u, v).
fn assert_same_hit(name: &str, tris: &[[Vec3f; 3]], fast: Option<Hit>, slow: Option<Hit>, ray: &Ray) {
    match (fast, slow) {
        (None, None) => {}
        (Some(f), Some(s)) => {
            assert_eq!(f.t, s.t, "{name}: t differs for {ray:?}");
            let own = intersect_triangle(ray, &tris[f.triangle as usize]).map(|h| (h.t, h.u, h.v));
            assert_eq!(own, Some((f.t, f.u, f.v)), "{name}: hit does not match its triangle");
        }
        _ => panic!("{name}: {fast:?} vs brute force {slow:?} for {ray:?}"),
    }
}

#[test]
fn bvh_and_grid_agree_with_brute_force_on_random_soups() {
    let mut rng = Pcg64::seed_from_u64(7);
    for (n, size) in [(1, 0.5), (10, 0.3), (300, 0.1), (3000, 0.03)] {
        let tris = soup(&mut rng, n, size);
        let brute = BruteForce::new(&tris);
        let all = casters(&tris);
        for _ in 0..2000 {
            let origin = random_point(&mut rng, 1.4) - Vec3f::splat(0.2);
            let mut ray = Ray::new(origin, random_direction(&mut rng));
            if rng.random::<f32>() < 0.3 {
                ray.t_min = rng.random::<f32>() * 0.3;
                ray.t_max = ray.t_min + rng.random::<f32>();
            }
            let slow = brute.intersect(&ray);
            for (name, caster) in &all[1..] {
                assert_same_hit(name, &tris, caster.intersect(&ray), slow, &ray);
                assert_eq!(caster.occluded(&ray), slow.is_some(), "{name}: occluded for {ray:?}");
            }
        }
    }
}

/// An axis-aligned floor of `k x k` squares (2 triangles each) at z = 0.
fn flat_floor(k: usize) -> Vec<[Vec3f; 3]> {
    let mut out = Vec::new();
    for i in 0..k {
        for j in 0..k {
            let p = |di: usize, dj: usize| Vec3f::new((i + di) as f32, (j + dj) as f32, 0.0) / k as f32;
            out.push([p(0, 0), p(1, 0), p(1, 1)]);
            out.push([p(0, 0), p(1, 1), p(0, 1)]);
        }
    }
    out
}

#[test]
fn flat_axis_aligned_scene_is_split_and_hit() {
    let tris = flat_floor(64);
    let bvh = Bvh::new(&tris);
    let stats = bvh.stats();
    assert!(stats.max_depth < 30, "flat boxes must split: depth {}", stats.max_depth);
    assert!(stats.leaves >= tris.len() / sah::MAX_LEAF);
    let brute = BruteForce::new(&tris);
    let grid = UniformGrid::new(&tris, [8, 8, 1]);
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..3000 {
        let origin = Vec3f::new(rng.random(), rng.random(), 0.5);
        let ray = Ray::new(origin, -random_direction(&mut rng).abs().with_x(rng.random::<f32>() - 0.5));
        assert_same_hit("bvh", &tris, bvh.intersect(&ray), brute.intersect(&ray), &ray);
        assert_same_hit("grid", &tris, grid.intersect(&ray), brute.intersect(&ray), &ray);
    }
}

#[test]
fn edge_cases_hit_nothing_or_respect_the_range() {
    let empty: Vec<[Vec3f; 3]> = Vec::new();
    let ray = Ray::new(Vec3f::ZERO, Vec3f::X);
    for (name, caster) in casters(&empty) {
        assert!(caster.intersect(&ray).is_none() && !caster.occluded(&ray), "{name}: empty scene");
    }
    let floor = flat_floor(4);
    for (name, caster) in casters(&floor) {
        // Parallel to the faces, in their plane and above it.
        for z in [0.0, 0.1] {
            let along = Ray::new(Vec3f::new(-1.0, 0.3, z), Vec3f::X);
            assert!(caster.intersect(&along).is_none(), "{name}: parallel ray at z = {z} hit");
        }
        let down = Ray::new(Vec3f::new(0.3, 0.3, 1.0), -Vec3f::Z);
        assert_eq!(caster.intersect(&down).map(|h| h.t), Some(1.0), "{name}");
        assert!(!caster.occluded(&Ray { t_max: 1.0, ..down }), "{name}: t_max exclusive");
        assert!(caster.intersect(&Ray { t_min: 1.0, ..down }).is_none(), "{name}: t_min exclusive");
        let zero = Ray::new(Vec3f::new(0.3, 0.3, 0.0), Vec3f::ZERO);
        assert!(caster.intersect(&zero).is_none() && !caster.occluded(&zero), "{name}: zero direction");
    }
    let degenerate = vec![[Vec3f::ZERO, Vec3f::X, 2.0 * Vec3f::X], [Vec3f::ONE; 3]];
    for (name, caster) in casters(&degenerate) {
        let ray = Ray::new(Vec3f::new(0.5, 0.0, 1.0), -Vec3f::Z);
        assert!(caster.intersect(&ray).is_none(), "{name}: degenerate triangle hit");
    }
}

#[test]
fn coincident_triangles_split_by_count() {
    // Every centroid equal: no SAH split exists, the builder splits by count
    // (also above the parallel threshold) and leaves stay small.
    let tri = [Vec3f::ZERO, Vec3f::X, Vec3f::Y];
    let tris = vec![tri; 5000];
    let bvh = Bvh::new(&tris);
    assert!(bvh.stats().max_depth <= 16, "depth {}", bvh.stats().max_depth);
    let ray = Ray::new(Vec3f::new(0.2, 0.2, 1.0), -Vec3f::Z);
    let hit = bvh.intersect(&ray).unwrap();
    assert_eq!(hit.t, 1.0);
    assert!((hit.triangle as usize) < tris.len());
    assert!(bvh.occluded(&ray));
}

#[test]
fn bvh_build_does_not_depend_on_the_thread_count() {
    let mut rng = Pcg64::seed_from_u64(11);
    let tris = soup(&mut rng, 20_000, 0.02);
    let build = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| Bvh::new(&tris))
    };
    let (one, two) = (build(1), build(4));
    assert!(one == two, "the trees differ");
}

/// A soup whose vertices are snapped to a 1/8 grid when `snap`, so that
/// rays from grid points pass exactly through vertices and edges (the
/// ties the block test hands to the f64 path).
fn snapped_soup(rng: &mut impl Rng, n: usize, size: f32, snap: bool) -> Vec<[Vec3f; 3]> {
    let mut tris = soup(rng, n, size);
    if snap {
        tris.iter_mut().flatten().for_each(|p| *p = (*p * 8.0).round() / 8.0);
    }
    tris
}

/// Rays from random (or grid) points, a third of them segments.
fn random_rays(rng: &mut impl Rng, n: usize, snap: bool) -> Vec<Ray> {
    (0..n)
        .map(|_| {
            let mut origin = random_point(rng, 1.4) - Vec3f::splat(0.2);
            if snap {
                origin = (origin * 8.0).round() / 8.0;
            }
            let mut ray = Ray::new(origin, random_direction(rng));
            if rng.random::<f32>() < 0.3 {
                ray.t_min = rng.random::<f32>() * 0.3;
                ray.t_max = ray.t_min + rng.random::<f32>();
            }
            ray
        })
        .collect()
}

/// Every query of `bvh` against its twins: the dispatched kernels (AVX2
/// here when the CPU has it) give the portable kernels' bits, the stream
/// queries give the single-ray answers, and all agree with brute force.
fn assert_queries_match_twins(tris: &[[Vec3f; 3]], bvh: &Bvh, rays: &[Ray]) {
    use super::kernels::Portable;
    use super::traverse::{Any, Closest};
    let brute = BruteForce::new(tris);
    let mut hits = vec![None; rays.len()];
    let mut occluded = vec![false; rays.len()];
    bvh.intersect_many(rays, &mut hits);
    bvh.occluded_many(rays, &mut occluded);
    let mut portable_hits = vec![None; rays.len()];
    bvh.query_many::<_, Closest>(Portable, rays, &mut portable_hits);
    assert_eq!(hits, portable_hits, "stream: dispatched and portable kernels differ");
    for (k, ray) in rays.iter().enumerate() {
        let hit = bvh.intersect(ray);
        assert_eq!(hit, bvh.query::<_, Closest>(Portable, ray), "dispatched vs portable for {ray:?}");
        assert_eq!(
            bvh.occluded(ray),
            bvh.query::<_, Any>(Portable, ray),
            "dispatched vs portable for {ray:?}"
        );
        assert_eq!(hits[k], hit, "stream vs single ray for {ray:?}");
        assert_eq!(occluded[k], bvh.occluded(ray), "stream vs single ray for {ray:?}");
        assert_same_hit("bvh", tris, hit, brute.intersect(ray), ray);
        assert_eq!(occluded[k], brute.occluded(ray), "occluded vs brute force for {ray:?}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(16),
        ..proptest::prelude::ProptestConfig::default()
    })]

    #[test]
    fn bvh_queries_match_their_twins_on_random_soups(
        seed in proptest::prelude::any::<u64>(),
        n in 1usize..600,
        size in 0.02f32..0.5,
        snap in proptest::prelude::any::<bool>(),
    ) {
        let mut rng = Pcg64::seed_from_u64(seed);
        let tris = snapped_soup(&mut rng, n, size, snap);
        let rays = random_rays(&mut rng, 200, snap);
        assert_queries_match_twins(&tris, &Bvh::new(&tris), &rays);
    }
}

/// A tree above the interleaving threshold, so that the stream queries
/// really walk eight rays at once.
#[test]
fn interleaved_stream_queries_match_their_twins() {
    let mut rng = Pcg64::seed_from_u64(21);
    let tris = snapped_soup(&mut rng, 30_000, 0.01, false);
    let bvh = Bvh::new(&tris);
    assert!(bvh.stats().memory_bytes > 1 << 20, "the tree must exceed the interleaving threshold");
    let rays = random_rays(&mut rng, 3000, false);
    assert_queries_match_twins(&tris, &bvh, &rays);
}
