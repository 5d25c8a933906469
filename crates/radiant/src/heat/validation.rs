//! Closed-form net-radiation results and the geometry to check solvers
//! against them.
//!
//! Two uses: exact surface factor matrices fed through
//! [`crate::formfactor::DenseEngine`] (the meshes of [`area_mesh`] carry
//! only the right areas), and meshed geometry ([`concentric_spheres`]) to
//! run with a computed engine (hemi-cube, ray-cast) whose factor error then
//! shows in the heat flux.

use super::STEFAN_BOLTZMANN;
use super::problem::{Boundary, Emissivity, HeatProblem, Openings, SurfaceCondition};
use super::result::HeatSolution;
use crate::formfactor::closed_form::parallel_rectangles;
use crate::geom::{Mesh, Vec3};

/// Net flux (W/m²) leaving surface 1 of a two-surface enclosure where 1
/// sees only 2 (F_12 = 1): q_1 = σ(T₁⁴ - T₂⁴) / (1/ε₁ + (A₁/A₂)(1/ε₂ - 1))
/// (Siegel & Howell; concentric spheres and long cylinders). Infinite
/// parallel plates are `area_ratio` = 1: 1/ε₁ + 1/ε₂ - 1.
pub fn two_surface_heat_flux(t1: f64, t2: f64, e1: f64, e2: f64, area_ratio: f64) -> f64 {
    STEFAN_BOLTZMANN * (t1.powi(4) - t2.powi(4)) / (1.0 / e1 + area_ratio * (1.0 / e2 - 1.0))
}

/// Surface factors (row-major 2 x 2) of an inner convex body of area a1
/// inside an outer shell of area a2: F_12 = 1, F_21 = a1/a2 (reciprocity),
/// F_22 = 1 - a1/a2 (concentric spheres: a1/a2 = (r₁/r₂)²; long
/// cylinders: r₁/r₂).
pub fn nested_factors(area_ratio: f64) -> Vec<f64> {
    vec![0.0, 1.0, area_ratio, 1.0 - area_ratio]
}

/// Result of the long duct whose cross-section is an equilateral
/// triangle, sides 1 and 2 at known temperatures and side 3 re-radiating
/// (F_ij = 1/2 for i ≠ j, equal areas): the flux (W/m²) leaving side 1 and
/// the temperature (K) of side 3, from the network of Incropera & DeWitt
/// (re-radiating surface, eq. 13.30): resistances (1-ε)/ε per side, 1/F₁₂
/// between 1 and 2 in parallel with 1/F₁₃ + 1/F₃₂; J₃ = (J₁ + J₂)/2 = σT₃⁴.
pub fn triangular_duct(t1: f64, t2: f64, e1: f64, e2: f64) -> (f64, f64) {
    let f = 0.5;
    let space = 1.0 / (f + 1.0 / (1.0 / f + 1.0 / f));
    let (eb1, eb2) = (STEFAN_BOLTZMANN * t1.powi(4), STEFAN_BOLTZMANN * t2.powi(4));
    let q1 = (eb1 - eb2) / ((1.0 - e1) / e1 + space + (1.0 - e2) / e2);
    let j1 = eb1 - q1 * (1.0 - e1) / e1;
    let j2 = eb2 + q1 * (1.0 - e2) / e2;
    (q1, (0.5 * (j1 + j2) / STEFAN_BOLTZMANN).powf(0.25))
}

/// Surface factors of the equilateral triangular duct: 0 on the diagonal
/// (flat sides), 1/2 elsewhere.
pub fn triangular_duct_factors() -> Vec<f64> {
    (0..9).map(|k| if k % 4 == 0 { 0.0 } else { 0.5 }).collect()
}

/// A mesh of named surfaces made of separate squares with the given
/// areas (m²): the geometry means nothing, only names and areas do, for
/// feeding known factor matrices through a dense engine.
pub fn area_mesh(surfaces: &[(&str, &[f64])]) -> Mesh {
    let mut mesh = Mesh::new();
    let mut offset = 0.0;
    for (name, areas) in surfaces {
        let id = mesh.add_surface(*name);
        for &a in areas.iter() {
            let s = a.sqrt();
            let corner = Vec3::new(offset, 0.0, 0.0);
            let square = [corner, corner + Vec3::X * s, corner + Vec3::new(s, s, 0.0), corner + Vec3::Y * s];
            // Sides of positive finite squares are valid polygons.
            if mesh.add_polygon(id, &square).is_ok() {
                offset += s + 1.0;
            }
        }
    }
    mesh
}

/// A gray surface condition.
pub fn gray(name: &str, emissivity: f64, boundary: Boundary) -> SurfaceCondition {
    SurfaceCondition {
        name: name.to_string(),
        emissivity: Emissivity::Gray(emissivity),
        boundary,
        specular_fraction: 0.0,
    }
}

/// A closed gray problem over `surfaces`.
pub fn closed_problem(surfaces: Vec<SurfaceCondition>) -> HeatProblem {
    HeatProblem { surfaces, bands: None, ambient_temperature: 0.0, openings: Openings::Allowed }
}

/// A meshed case with its closed-form answer.
#[derive(Clone, Debug)]
pub struct ValidationCase {
    pub mesh: Mesh,
    pub problem: HeatProblem,
    /// (surface, expected heat flux W/m²).
    pub expected_heat_flux: Vec<(String, f64)>,
}

impl ValidationCase {
    /// Largest |q - q_expected| / |q_expected| over the expected surfaces
    /// (infinite when a surface is missing from the solution).
    pub fn max_relative_error(&self, solution: &HeatSolution) -> f64 {
        self.expected_heat_flux
            .iter()
            .map(|(name, q)| solution.surface(name).map_or(f64::INFINITY, |r| ((r.heat_flux - q) / q).abs()))
            .fold(0.0, f64::max)
    }
}

/// Concentric spheres of radii r1 < r2, each an octahedron split
/// `level` times per edge and pushed onto the sphere: "inner" (normals
/// out, T1, ε1) and "outer" (normals in, T2, ε2). The expected flux uses
/// the meshed areas, so it holds exactly for exact factors of the mesh
/// (the inner polyhedron is convex: F_inner,outer = 1).
pub fn concentric_spheres(
    r1: f64,
    r2: f64,
    level: u32,
    (t1, e1): (f64, f64),
    (t2, e2): (f64, f64),
) -> ValidationCase {
    let mut mesh = Mesh::new();
    let inner = mesh.add_surface("inner");
    let outer = mesh.add_surface("outer");
    for tri in sphere_triangles(level) {
        let out = tri.map(|v| v * r1);
        let inward = [tri[0] * r2, tri[2] * r2, tri[1] * r2];
        // Triangles of a subdivided octahedron are never degenerate.
        let _ = mesh.add_polygon(inner, &out);
        let _ = mesh.add_polygon(outer, &inward);
    }
    let ratio = mesh.surfaces()[0].area / mesh.surfaces()[1].area;
    let problem = closed_problem(vec![
        gray("inner", e1, Boundary::Temperature(t1)),
        gray("outer", e2, Boundary::Temperature(t2)),
    ]);
    let q1 = two_surface_heat_flux(t1, t2, e1, e2, ratio);
    let expected_heat_flux = vec![("inner".to_string(), q1), ("outer".to_string(), -q1 * ratio)];
    ValidationCase { mesh, problem, expected_heat_flux }
}

/// A gray surface of known temperature for the specular cases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraySurface {
    /// K.
    pub temperature: f64,
    pub emissivity: f64,
    /// Mirror-like share of the reflectivity, in [0, 1].
    pub specular_fraction: f64,
}

impl GraySurface {
    /// Specular and diffuse reflectance (ρˢ, ρᵈ).
    pub fn reflectances(&self) -> (f64, f64) {
        let rho = 1.0 - self.emissivity;
        (self.specular_fraction * rho, (1.0 - self.specular_fraction) * rho)
    }

    fn condition(&self, name: &str) -> SurfaceCondition {
        SurfaceCondition {
            specular_fraction: self.specular_fraction,
            ..gray(name, self.emissivity, Boundary::Temperature(self.temperature))
        }
    }

    fn emissive_power(&self) -> f64 {
        STEFAN_BOLTZMANN * self.temperature.powi(4)
    }
}

/// Specular exchange factors (row-major 2 x 2) of a convex body inside a
/// concentric sphere or long cylinder with specular reflectances ρˢ₁,
/// ρˢ₂ and area ratio a = A₁/A₂. A ray leaving the inner body keeps its
/// distance from the centre (or axis) through mirror reflections on
/// either surface, so it returns to the body after every reflection at
/// the shell: E₁₂ = 1/(1 - ρˢ₁ρˢ₂), E₁₁ = ρˢ₂ E₁₂; E₂₁ = a E₁₂ by
/// reciprocity and E₂₂ = (1 - (1 - ρˢ₁) E₂₁)/(1 - ρˢ₂) by closure
/// Σ_j (1 - ρˢ_j) E_ij = 1 (Modest, Radiative Heat Transfer, §6.3).
pub fn nested_specular_factors(rho1: f64, rho2: f64, area_ratio: f64) -> [f64; 4] {
    let e12 = 1.0 / (1.0 - rho1 * rho2);
    let e21 = area_ratio * e12;
    [rho2 * e12, e12, e21, (1.0 - (1.0 - rho1) * e21) / (1.0 - rho2)]
}

/// Net flux (W/m²) leaving the inner surface of a nested two-surface
/// enclosure (concentric spheres, long concentric cylinders) whose
/// surfaces reflect partly specularly: the net-radiation equations with
/// the factors of [`nested_specular_factors`] solve to
///
/// q₁ = σ(T₁⁴ - T₂⁴) / (1/ε₁ + (a ρᵈ₂ + ε₂ ρˢ₂) / (ε₂ (1 - ρˢ₂))),
///
/// independent of the inner surface's specularity. Its limits are the
/// textbook ones (Siegel & Howell; Modest §6.3): a diffuse shell gives
/// 1/ε₁ + a (1/ε₂ - 1) ([`two_surface_heat_flux`]), a specular one
/// 1/ε₁ + 1/ε₂ - 1 whatever a.
pub fn nested_specular_heat_flux(inner: GraySurface, outer: GraySurface, area_ratio: f64) -> f64 {
    let (e1, e2) = (inner.emissivity, outer.emissivity);
    let (rho_s, rho_d) = outer.reflectances();
    (inner.emissive_power() - outer.emissive_power())
        / (1.0 / e1 + (area_ratio * rho_d + e2 * rho_s) / (e2 * (1.0 - rho_s)))
}

/// Net fluxes (W/m²) leaving two surfaces of known temperature that
/// exchange through specular exchange factors `e` (row-major 2 x 2) and
/// with black surroundings at 0 K: J_i = ε_i E_bi + ρᵈ_i Σ_j E_ij J_j
/// solved by Cramer's rule, q_i = ε_i (E_bi - H_i).
pub fn two_surface_specular_fluxes(s: [GraySurface; 2], e: [f64; 4]) -> [f64; 2] {
    let rd = [s[0].reflectances().1, s[1].reflectances().1];
    let b = [s[0].emissivity * s[0].emissive_power(), s[1].emissivity * s[1].emissive_power()];
    let m = [1.0 - rd[0] * e[0], -rd[0] * e[1], -rd[1] * e[2], 1.0 - rd[1] * e[3]];
    let det = m[0] * m[3] - m[1] * m[2];
    let j = [(b[0] * m[3] - m[1] * b[1]) / det, (m[0] * b[1] - m[2] * b[0]) / det];
    let h = [e[0] * j[0] + e[1] * j[1], e[2] * j[0] + e[3] * j[1]];
    [s[0].emissivity * (s[0].emissive_power() - h[0]), s[1].emissivity * (s[1].emissive_power() - h[1])]
}

/// Specular exchange factors of two coaxial parallel squares of side
/// `side` at distance `d`, open to the surroundings, by the image method
/// (Siegel & Howell, specular view factors): a path reflected n times
/// sees the other plate, or itself, as an image n·d further away,
/// E₁₂ = Σ_n (ρˢ₁ρˢ₂)ⁿ F((2n+1) d), E₁₁ = ρˢ₂ Σ_n (ρˢ₁ρˢ₂)ⁿ F((2n+2) d)
/// (F of [`parallel_rectangles`]); `terms` images of each kind.
pub fn parallel_plates_specular_factors(side: f64, d: f64, rho1: f64, rho2: f64, terms: usize) -> [f64; 4] {
    let f = |k: usize| parallel_rectangles(side, side, k as f64 * d);
    let series =
        |first: usize| (0..terms).map(|n| (rho1 * rho2).powi(n as i32) * f(2 * n + first)).sum::<f64>();
    let (direct, back) = (series(1), series(2));
    [rho2 * back, direct, direct, rho1 * back]
}

/// Two parallel squares of side `side` at distance `d`, split `cells` x
/// `cells`, facing each other ("one" at z = 0, "two" at z = d), open to
/// black surroundings at 0 K, with the image-method answer.
pub fn specular_parallel_plates(side: f64, d: f64, cells: u32, s: [GraySurface; 2]) -> ValidationCase {
    let mut mesh = Mesh::new();
    let one = mesh.add_surface("one");
    let two = mesh.add_surface("two");
    add_grid(&mut mesh, one, cells, |u, v| Vec3::new(u * side, v * side, 0.0), false);
    add_grid(&mut mesh, two, cells, |u, v| Vec3::new(u * side, v * side, d), true);
    let e = parallel_plates_specular_factors(side, d, s[0].reflectances().0, s[1].reflectances().0, 200);
    let q = two_surface_specular_fluxes(s, e);
    let problem = closed_problem(vec![s[0].condition("one"), s[1].condition("two")]);
    let expected_heat_flux = vec![("one".to_string(), q[0]), ("two".to_string(), q[1])];
    ValidationCase { mesh, problem, expected_heat_flux }
}

/// Mirror walls of the specular cases: insulated, emissivity
/// [`MIRROR_EMISSIVITY`], all of their reflection specular.
fn mirror(name: &str) -> SurfaceCondition {
    SurfaceCondition { specular_fraction: 1.0, ..gray(name, MIRROR_EMISSIVITY, Boundary::HeatFlux(0.0)) }
}

/// Emissivity of the mirror walls that stand in for infinite extent: what
/// they absorb they re-emit diffusely, a share of about 1e-6 of the
/// exchange.
pub const MIRROR_EMISSIVITY: f64 = 1e-6;

/// Two parallel squares of side `side` at distance `d` (split `cells` x
/// `cells`), closed by four insulated mirror walls ("walls"), which make
/// them infinite parallel plates: q₁ = σ(T₁⁴ - T₂⁴)/(1/ε₁ + 1/ε₂ - 1)
/// whatever their own specularity.
pub fn plates_in_mirror_box(side: f64, d: f64, cells: u32, s: [GraySurface; 2]) -> ValidationCase {
    let mut case = specular_parallel_plates(side, d, cells, s);
    let walls = case.mesh.add_surface("walls");
    let p = |x: f64, y: f64, z: f64| Vec3::new(x * side, y * side, z * d);
    // Counter-clockwise seen from inside the box.
    let faces = [
        [p(0., 0., 0.), p(0., 0., 1.), p(1., 0., 1.), p(1., 0., 0.)],
        [p(1., 1., 0.), p(1., 1., 1.), p(0., 1., 1.), p(0., 1., 0.)],
        [p(0., 1., 0.), p(0., 1., 1.), p(0., 0., 1.), p(0., 0., 0.)],
        [p(1., 0., 0.), p(1., 0., 1.), p(1., 1., 1.), p(1., 1., 0.)],
    ];
    for face in faces {
        let _ = case.mesh.add_polygon(walls, &face);
    }
    case.problem.surfaces.push(mirror("walls"));
    let q1 = two_surface_heat_flux(s[0].temperature, s[1].temperature, s[0].emissivity, s[1].emissivity, 1.0);
    case.expected_heat_flux = vec![("one".to_string(), q1), ("two".to_string(), -q1)];
    case
}

/// Concentric spheres (as [`concentric_spheres`]) whose surfaces reflect
/// partly specularly, with the answer of [`nested_specular_heat_flux`].
pub fn specular_concentric_spheres(
    r1: f64,
    r2: f64,
    level: u32,
    inner: GraySurface,
    outer: GraySurface,
) -> ValidationCase {
    let case = concentric_spheres(
        r1,
        r2,
        level,
        (inner.temperature, inner.emissivity),
        (outer.temperature, outer.emissivity),
    );
    nested_specular(case.mesh, inner, outer, vec![])
}

/// Long concentric cylinders of radii r1 < r2 and length `length`, as
/// prisms of `segments` sides split in `rings` along the axis, closed at
/// both ends by insulated mirror annuli ("ends"), which make them
/// infinitely long; the answer of [`nested_specular_heat_flux`] with
/// a = r1/r2 (exact for the prisms: equal side counts).
pub fn specular_concentric_cylinders(
    (r1, r2, length): (f64, f64, f64),
    (segments, rings): (u32, u32),
    inner: GraySurface,
    outer: GraySurface,
) -> ValidationCase {
    let mut mesh = Mesh::new();
    let ids = [mesh.add_surface("inner"), mesh.add_surface("outer"), mesh.add_surface("ends")];
    let at = |r: f64, k: u32, z: f64| {
        let phi = std::f64::consts::TAU * k as f64 / segments as f64;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    for k in 0..segments {
        for ring in 0..rings {
            let (z0, z1) = (length * ring as f64 / rings as f64, length * (ring + 1) as f64 / rings as f64);
            let _ = mesh
                .add_polygon(ids[0], &[at(r1, k, z0), at(r1, k + 1, z0), at(r1, k + 1, z1), at(r1, k, z1)]);
            let _ = mesh
                .add_polygon(ids[1], &[at(r2, k, z0), at(r2, k, z1), at(r2, k + 1, z1), at(r2, k + 1, z0)]);
        }
        // The end annuli face into the gap: +z at z = 0, -z at z = length.
        let _ = mesh
            .add_polygon(ids[2], &[at(r1, k, 0.0), at(r2, k, 0.0), at(r2, k + 1, 0.0), at(r1, k + 1, 0.0)]);
        let l = length;
        let _ = mesh.add_polygon(ids[2], &[at(r1, k, l), at(r1, k + 1, l), at(r2, k + 1, l), at(r2, k, l)]);
    }
    nested_specular(mesh, inner, outer, vec![mirror("ends")])
}

/// The nested case over `mesh` ("inner", "outer", then `others`).
fn nested_specular(
    mesh: Mesh,
    inner: GraySurface,
    outer: GraySurface,
    others: Vec<SurfaceCondition>,
) -> ValidationCase {
    let ratio = mesh.surfaces()[0].area / mesh.surfaces()[1].area;
    let mut surfaces = vec![inner.condition("inner"), outer.condition("outer")];
    surfaces.extend(others);
    let q1 = nested_specular_heat_flux(inner, outer, ratio);
    let expected_heat_flux = vec![("inner".to_string(), q1), ("outer".to_string(), -q1 * ratio)];
    ValidationCase { mesh, problem: closed_problem(surfaces), expected_heat_flux }
}

/// Adds a `cells` x `cells` grid of quadrilaterals over the map
/// `at(u, v)` of the unit square (counter-clockwise in (u, v), or
/// reversed when `flip`).
fn add_grid(mesh: &mut Mesh, surface: u32, cells: u32, at: impl Fn(f64, f64) -> Vec3, flip: bool) {
    let n = cells.max(1);
    let g = |i: u32, j: u32| at(i as f64 / n as f64, j as f64 / n as f64);
    for i in 0..n {
        for j in 0..n {
            let mut quad = vec![g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)];
            if flip {
                quad.reverse();
            }
            let _ = mesh.add_polygon(surface, &quad);
        }
    }
}

/// Unit-sphere triangles, counter-clockwise seen from outside: the eight
/// octahedron faces, each split into level² triangles.
fn sphere_triangles(level: u32) -> Vec<[Vec3; 3]> {
    let k = level.max(1);
    let mut out = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let (a, b, c) = (Vec3::X * sx, Vec3::Y * sy, Vec3::Z * sz);
                let flip = sx * sy * sz < 0.0;
                let (b, c) = if flip { (c, b) } else { (b, c) };
                let p = |i: u32, j: u32| {
                    (a + (b - a) * (i as f64 / k as f64) + (c - a) * (j as f64 / k as f64)).normalize()
                };
                for i in 0..k {
                    for j in 0..k - i {
                        out.push([p(i, j), p(i + 1, j), p(i, j + 1)]);
                        if i + j + 1 < k {
                            out.push([p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
                        }
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_meshes_face_the_gap() {
        let case = concentric_spheres(1.0, 2.0, 4, (1000.0, 0.5), (300.0, 0.5));
        let counts = case.mesh.patch_counts();
        assert_eq!(counts, vec![8 * 16, 8 * 16]);
        for p in case.mesh.patches() {
            let outward = p.normal.dot(p.centroid.normalize());
            let expected = if p.surface == 0 { 1.0 } else { -1.0 };
            assert!((outward - expected).abs() < 0.05, "patch faces the wrong way: {outward}");
        }
        // Inscribed polyhedra: areas a little under 4πr², ratio close to (r₁/r₂)².
        let a = case.mesh.surfaces()[0].area;
        assert!(a < 4.0 * std::f64::consts::PI && a > 0.95 * 4.0 * std::f64::consts::PI);
        assert!((a / case.mesh.surfaces()[1].area - 0.25).abs() < 1e-12);
    }

    #[test]
    fn duct_closed_form_is_a_consistent_network() {
        // Black sides 1 and 2: q1 = Eb1 - Eb2 over the space resistance only,
        // and side 3 sits at (T1⁴ + T2⁴)/2.
        let (q1, t3) = triangular_duct(1000.0, 500.0, 1.0, 1.0);
        let eb = |t: f64| STEFAN_BOLTZMANN * t.powi(4);
        assert!((q1 - (eb(1000.0) - eb(500.0)) * 0.75).abs() < 1e-9 * q1);
        assert!((t3.powi(4) - 0.5 * (1000f64.powi(4) + 500f64.powi(4))).abs() < 1e-9 * t3.powi(4));
    }
}
