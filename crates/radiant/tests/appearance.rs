//! Textures and shading normals through the whole renderer, against
//! closed forms:
//!
//! - a checkerboard-textured Lambertian plane open to a uniform sky of
//!   radiance `L` shows `rho(uv) L` in every pixel inside one checker
//!   (the plane sees nothing but sky, so `L_o = rho L` exactly);
//! - a Lambertian quad of albedo `rho` under a directional light of
//!   irradiance `E` along `-z` shows `rho E cos / pi`, the cosine taken
//!   with the interpolated shading normal `n_s` (Phong interpolation of
//!   the corner normals), not the geometric one.
//!
//! Each pixel is compared with its expected value averaged over its
//! footprint (box filter), within 4 standard errors of its sample mean
//! (plus 1e-9 where the estimate has no variance).

use radiant::accel::Bvh;
use radiant::geom::{Mesh, Vec3};
use radiant::material::{Material, Param, Rgb, Texture, UvTransform};
use radiant::render::{Budget, Camera, Filter, Flow, FovAxis, RenderOptions, RenderScene, render};
use radiant::scene::{Emitter, FaceAttributes, NamedMaterial, Scene, VertexAttributes};

const SIZE: u32 = 24;

/// The square `[-1, 1]^2` at `z = 0` facing `+z`, its corners' uv
/// `((x + 1) / 2, (y + 1) / 2)` and normals `normals(corner)`, seen from
/// `(0, 0, 3)`; `material` on it under `emitter`.
fn quad_scene(material: Material, emitter: Emitter, normals: Option<[Vec3; 4]>) -> Scene {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3::new(x, y, 0.0));
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("quad");
    mesh.add_polygon(s, &corners).unwrap();
    let uvs = corners.map(|v| [0.5 * (v.x + 1.0), 0.5 * (v.y + 1.0)]);
    let mut attributes = VertexAttributes::new();
    let data = FaceAttributes { normals: normals.as_ref().map(|n| &n[..]), uvs: Some(&uvs) };
    attributes.add_face(0, mesh.patches(), &corners, data);
    let camera =
        Camera::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, Vec3::Y, 40.0, FovAxis::Smaller, SIZE, SIZE)
            .unwrap();
    let named = NamedMaterial { name: "m".into(), material, spectrum: None };
    Scene::new(mesh, vec![named], vec![0], vec![emitter], camera)
        .unwrap()
        .with_vertex_attributes(attributes)
        .unwrap()
}

/// Where the camera ray through pixel position `(x, y)` meets `z = 0`.
fn on_plane(camera: &Camera, x: f64, y: f64) -> Vec3 {
    let d = camera.direction(x, y);
    let eye = camera.eye();
    eye + d * (-eye.z / d.z)
}

/// Renders `scene` and checks every pixel whose footprint lies on the
/// quad against `expected` (a function of the point on the plane, or None
/// where the pixel is not to be checked) averaged over an 8 x 8 grid of
/// the pixel; returns how many pixels were checked.
fn check_pixels(scene: &Scene, spp: u32, mut expected: impl FnMut(&[Vec3]) -> Option<f64>) -> usize {
    let rs = RenderScene::new(scene);
    let bvh = Bvh::new(rs.triangles());
    let options =
        RenderOptions { budget: Budget::Samples(spp), seed: 7, filter: Filter::Box, ..Default::default() };
    let out = render(&rs, &bvh, &options, &mut |_, _| Flow::Continue).unwrap();
    let pixels = out.film.layer("final").unwrap().pixels();
    let camera = scene.camera();
    let mut checked = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let grid: Vec<Vec3> = (0..64)
                .map(|k| on_plane(camera, x as f64 + (k % 8) as f64 / 7.0, y as f64 + (k / 8) as f64 / 7.0))
                .collect();
            if grid.iter().any(|p| p.x.abs() >= 1.0 || p.y.abs() >= 1.0) {
                continue;
            }
            let Some(want) = expected(&grid) else { continue };
            let p = &pixels[(y * SIZE + x) as usize];
            let (mean, var) = (p.mean(), p.variance() / p.count() as f64);
            for (band, m, v) in [(0, mean.r, var.r), (1, mean.g, var.g), (2, mean.b, var.b)] {
                let tolerance = 4.0 * v.sqrt() + 1e-9;
                assert!(
                    (m - want).abs() <= tolerance,
                    "pixel ({x}, {y}) band {band}: {m} vs {want} (+- {tolerance})"
                );
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn checkerboard_plane_under_a_sky_shows_its_albedo() {
    let (c0, c1) = (0.2, 0.6);
    let checker = Texture::Checkerboard {
        color0: Rgb::splat(c0),
        color1: Rgb::splat(c1),
        to_uv: UvTransform([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]),
    };
    let material = Material::textured(
        Material::lambertian(Rgb::WHITE).unwrap(),
        vec![(Param::Reflectance, checker.clone())],
    )
    .unwrap();
    let scene = quad_scene(material, Emitter::Constant { radiance: Rgb::WHITE }, None);
    let mut seen = [0, 0];
    let checked = check_pixels(&scene, 64, |grid| {
        let colours: Vec<f64> =
            grid.iter().map(|p| checker.eval([0.5 * (p.x + 1.0), 0.5 * (p.y + 1.0)]).r).collect();
        // Only pixels inside one checker.
        let first = colours[0];
        if colours.iter().any(|c| *c != first) {
            return None;
        }
        seen[(first == c1) as usize] += 1;
        Some(first)
    });
    assert!(checked > 100 && seen[0] > 40 && seen[1] > 40, "{checked} {seen:?}");
}

#[test]
fn shading_normals_set_the_cosine_of_direct_light() {
    let (rho, s, c) = (0.5, 0.6, 0.8);
    let light = Emitter::Directional { direction: -Vec3::Z, irradiance: Rgb::splat(std::f64::consts::PI) };
    let lambertian = || Material::lambertian(Rgb::splat(rho)).unwrap();
    // Corner normals tilted along x, opposite on the two sides: the
    // interpolated normal at x is (s x, 0, c) (barycentric interpolation
    // reproduces a linear function), so cos = c / sqrt(s^2 x^2 + c^2).
    let tilted = [-1.0, 1.0, 1.0, -1.0].map(|x: f64| Vec3::new(s * x, 0.0, c).normalize());
    let cos_at = |p: &Vec3| c / (s * s * p.x * p.x + c * c).sqrt();
    let mean = |grid: &[Vec3], f: &dyn Fn(&Vec3) -> f64| grid.iter().map(f).sum::<f64>() / grid.len() as f64;
    let flat = quad_scene(lambertian(), light.clone(), None);
    assert!(check_pixels(&flat, 4, |_| Some(rho)) > 100);
    let up = quad_scene(lambertian(), light.clone(), Some([Vec3::Z; 4]));
    assert!(check_pixels(&up, 4, |_| Some(rho)) > 100);
    let scene = quad_scene(lambertian(), light, Some(tilted));
    let checked = check_pixels(&scene, 64, |grid| Some(rho * mean(grid, &cos_at)));
    assert!(checked > 100, "{checked}");
}

/// A constant normal map tilts the shading normal of a flat quad by the
/// angle it encodes, towards `dp/du` for red and towards image up
/// (decreasing `v`; here `-y`, as the quad's `v` grows with `y`) for
/// green: under a directional light the quad shows `rho E cos / pi` with
/// the cosine of the tilted normal (glTF 2.0 spec 3.9.3).
#[test]
fn a_normal_map_tilts_the_cosine_of_direct_light() {
    use radiant::material::NormalMap;
    let (rho, a) = (0.5, 0.4f64);
    let direction = -Vec3::new(0.3, -0.2, 1.0).normalize();
    let light = Emitter::Directional { direction, irradiance: Rgb::splat(std::f64::consts::PI) };
    let encode = |x: f64| 0.5 * (x + 1.0);
    for (texel, tilted) in [
        (Rgb::new(encode(a.sin()), 0.5, encode(a.cos())), Vec3::new(a.sin(), 0.0, a.cos())),
        (Rgb::new(0.5, encode(a.sin()), encode(a.cos())), Vec3::new(0.0, -a.sin(), a.cos())),
    ] {
        let texture = Texture::Checkerboard { color0: texel, color1: texel, to_uv: UvTransform::default() };
        let map = NormalMap { texture, scale: 1.0 };
        let material = Material::normal_mapped(Material::lambertian(Rgb::splat(rho)).unwrap(), map);
        let cos = tilted.dot(-direction);
        let checked = check_pixels(&quad_scene(material, light.clone(), None), 4, |_| Some(rho * cos));
        assert!(checked > 100, "{checked}");
    }
}
