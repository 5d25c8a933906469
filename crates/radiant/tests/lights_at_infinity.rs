//! Lights at infinity against closed forms: a diffuse plane open to the
//! whole upper hemisphere reflects `L_o = rho / pi * integral L cos dw`,
//! which is `rho L` under a uniform environment, `rho E cos(theta) / pi`
//! under a directional light, and a quadrature of the map under an
//! environment map (importance-sampled and MIS-weighted against BSDF
//! sampling in the path tracer). Tolerances are 4 standard errors of the
//! image mean plus the quadrature's error.

use glam::DMat3;
use radiant::accel::Bvh;
use radiant::geom::{Mesh, Vec3};
use radiant::material::{Bitmap, Material, Rgb};
use radiant::render::{
    Budget, Camera, EnvironmentMap, Film, Flow, FovAxis, RenderOptions, RenderScene, render,
};
use radiant::scene::{Emitter, NamedMaterial, Scene};
use std::f64::consts::PI;
use std::sync::Arc;

const ALBEDO: f64 = 0.6;

/// A large diffuse plane at z = 0 facing +z, seen from above.
fn plane(emitters: Vec<Emitter>) -> Scene {
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("ground");
    let v = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    mesh.add_polygon(s, &[v(-50.0, -50.0), v(50.0, -50.0), v(50.0, 50.0), v(-50.0, 50.0)]).unwrap();
    let material = Material::lambertian(Rgb::splat(ALBEDO)).unwrap();
    let materials = vec![NamedMaterial { name: "grey".into(), material, spectrum: None }];
    let camera =
        Camera::new(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 20.0, FovAxis::Y, 16, 16).unwrap();
    Scene::new(mesh, materials, vec![0], emitters, camera).unwrap()
}

/// The image mean and 4 standard errors of it (max over bands).
fn render_mean(scene: &Scene, spp: u32) -> (Rgb, f64) {
    let rs = RenderScene::new(scene);
    let bvh = Bvh::new(rs.triangles());
    let options = RenderOptions { budget: Budget::Samples(spp), ..RenderOptions::default() };
    let out =
        render(&rs, &bvh, &options, &mut |_: &radiant::render::Progress, _: &Film| Flow::Continue).unwrap();
    let pixels = out.film.layer("final").unwrap().pixels();
    let n = pixels.len() as f64;
    let mean = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.mean()) / n;
    let var = pixels.iter().fold(Rgb::BLACK, |a, p| a + p.variance() / p.count() as f64) / (n * n);
    (mean, 4.0 * var.max_component().sqrt())
}

fn assert_close(got: Rgb, expected: Rgb, tolerance: f64) {
    let diff = (got - expected).map(f64::abs).max_component();
    assert!(diff <= tolerance, "got {got:?}, expected {expected:?} (tolerance {tolerance:.2e})");
}

#[test]
fn uniform_environment_gives_albedo_times_radiance() {
    let radiance = Rgb::new(1.0, 0.5, 0.25);
    let (mean, tol) = render_mean(&plane(vec![Emitter::Constant { radiance }]), 16);
    assert_close(mean, radiance * ALBEDO, tol + 1e-9);
}

#[test]
fn default_light_is_added_only_without_emitters() {
    let (lit, warning) = plane(vec![]).with_default_light();
    assert!(warning.is_some_and(|w| w.contains("--no-default-light")));
    let (mean, tol) = render_mean(&lit, 16);
    assert_close(mean, Rgb::splat(ALBEDO), tol + 1e-9);
    let point = Emitter::Point { position: Vec3::new(0.0, 0.0, 3.0), intensity: Rgb::WHITE };
    let (kept, warning) = plane(vec![point.clone()]).with_default_light();
    assert!(warning.is_none() && kept.emitters() == [point]);
}

#[test]
fn directional_light_gives_lambert_cosine() {
    let theta = 30f64.to_radians();
    let direction = Vec3::new(theta.sin(), 0.0, -theta.cos());
    let irradiance = Rgb::new(3.0, 2.0, 1.0);
    let (mean, tol) = render_mean(&plane(vec![Emitter::Directional { direction, irradiance }]), 4);
    assert_close(mean, irradiance * (ALBEDO / PI * theta.cos()), tol + 1e-9);
}

/// A map with a bright sun-like spot and a sky gradient, rotated.
fn sky() -> EnvironmentMap {
    let (w, h) = (64, 32);
    let texels = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            let sun = if (i as i64 - 20).abs() <= 1 && (j as i64 - 9).abs() <= 1 { 200.0 } else { 0.0 };
            Rgb::new(0.3 + sun, 0.5 + 0.02 * j as f64 + sun, 1.0 - 0.01 * i as f64 + 0.5 * sun)
        })
        .collect();
    let bitmap = Arc::new(Bitmap::new(w, h, texels, "sky").unwrap());
    // Map +y (the top row) towards world +z, as a z-up scene would have it.
    let rotation = DMat3::from_rotation_x(90f64.to_radians()) * DMat3::from_rotation_y(0.4);
    EnvironmentMap::new(bitmap, 1.5, rotation).unwrap()
}

/// `rho / pi * integral over the upper hemisphere of L cos dw` by a
/// midpoint rule in (cos theta, phi): 800 x 1600 cells resolve the
/// 3-texel sun (about 0.3 rad across) to well under 1e-3.
fn reflected(map: &EnvironmentMap) -> Rgb {
    let (nc, np) = (800, 1600);
    let mut sum = Rgb::BLACK;
    for a in 0..nc {
        let c = (a as f64 + 0.5) / nc as f64;
        let s = (1.0 - c * c).sqrt();
        for b in 0..np {
            let phi = 2.0 * PI * (b as f64 + 0.5) / np as f64;
            sum += map.radiance(Vec3::new(s * phi.cos(), s * phi.sin(), c)) * c;
        }
    }
    sum * (2.0 * PI / (nc * np) as f64) * (ALBEDO / PI)
}

#[test]
fn environment_map_is_sampled_without_bias() {
    let map = sky();
    let expected = reflected(&map);
    let (mean, tol) = render_mean(&plane(vec![Emitter::Environment { map }]), 64);
    assert_close(mean, expected, tol + 2e-3 * expected.max_component());
}
