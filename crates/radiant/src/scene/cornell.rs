//! Built-in scenes: the original measured Cornell box and Mitsuba 3's
//! `cornell_box()`.
//!
//! `cornell-box` is the Cornell Program of Computer Graphics' measured box
//! ("Cornell Box Data", graphics.cornell.edu/online/box/data.html; in mm,
//! y up, camera at (278, 273, -800) looking along +z, fov 39.3077 deg). Its
//! Lambertian reflectance spectra (400-700 nm, 4 nm) are converted to linear
//! sRGB under an equal-energy illuminant ([`SampledSpectrum::to_linear_srgb`])
//! and kept on the materials; the light's relative emission spectrum is
//! converted likewise and used unscaled as radiance (about (20.7, 10.9,
//! 2.8)), which with the light's 130 x 105 mm size gives the same
//! brightness as Mitsuba's box. The ceiling has a hole that the light fills,
//! so the two never overlap.
//!
//! `cornell-box-mitsuba` is rebuilt from the world-space triangles,
//! reflectances, emitter radiance and camera that Mitsuba 3.9.1's
//! `mitsuba.cornell_box()` produced (reference images beside it in
//! `data/reference/cornell-box-mitsuba/`).

use super::model::{Emitter, NamedMaterial, Scene, SceneError};
use crate::geom::{Mesh, MeshError, Polygon, PolygonError, SurfaceId, Vec3};
use crate::material::{Material, Rgb, SampledSpectrum};
use crate::render::{Camera, FovAxis};
use serde::Deserialize;

/// Names accepted by [`builtin`].
pub const BUILTIN_SCENES: &[&str] = &[
    "cornell-box",
    "cornell-box-mitsuba",
    "pmm-room",
    "pmm-spot-wall",
    "pmm-mirror-caustic",
    "pmm-window-spot",
    "office",
    "office-bright",
];

/// A built-in scene by name.
pub fn builtin_scene(name: &str) -> Result<Scene, SceneError> {
    match name {
        "cornell-box" => Ok(cornell_box()),
        "cornell-box-mitsuba" => Ok(cornell_box_mitsuba()),
        "office" => super::office::office(0.41),
        "office-bright" => super::office::office(0.56),
        _ => super::pmm_rooms::pmm_room(name).unwrap_or_else(|| Err(SceneError::UnknownBuiltin(name.into()))),
    }
}

#[derive(Deserialize)]
struct Spectra {
    wavelengths_nm: Vec<f64>,
    white: Vec<f64>,
    green: Vec<f64>,
    red: Vec<f64>,
    light_wavelengths_nm: Vec<f64>,
    light_emission: Vec<f64>,
}

type Quad = [[f64; 3]; 4];

const FLOOR: Quad = [[552.8, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 559.2], [549.6, 0.0, 559.2]];
const BACK: Quad = [[549.6, 0.0, 559.2], [0.0, 0.0, 559.2], [0.0, 548.8, 559.2], [556.0, 548.8, 559.2]];
const RIGHT_GREEN: Quad = [[0.0, 0.0, 559.2], [0.0, 0.0, 0.0], [0.0, 548.8, 0.0], [0.0, 548.8, 559.2]];
const LEFT_RED: Quad = [[552.8, 0.0, 0.0], [549.6, 0.0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0.0]];
const LIGHT: Quad =
    [[343.0, 548.8, 227.0], [343.0, 548.8, 332.0], [213.0, 548.8, 332.0], [213.0, 548.8, 227.0]];
const SHORT_BLOCK: [Quad; 5] = [
    [[130.0, 165.0, 65.0], [82.0, 165.0, 225.0], [240.0, 165.0, 272.0], [290.0, 165.0, 114.0]],
    [[290.0, 0.0, 114.0], [290.0, 165.0, 114.0], [240.0, 165.0, 272.0], [240.0, 0.0, 272.0]],
    [[130.0, 0.0, 65.0], [130.0, 165.0, 65.0], [290.0, 165.0, 114.0], [290.0, 0.0, 114.0]],
    [[82.0, 0.0, 225.0], [82.0, 165.0, 225.0], [130.0, 165.0, 65.0], [130.0, 0.0, 65.0]],
    [[240.0, 0.0, 272.0], [240.0, 165.0, 272.0], [82.0, 165.0, 225.0], [82.0, 0.0, 225.0]],
];
const TALL_BLOCK: [Quad; 5] = [
    [[423.0, 330.0, 247.0], [265.0, 330.0, 296.0], [314.0, 330.0, 456.0], [472.0, 330.0, 406.0]],
    [[423.0, 0.0, 247.0], [423.0, 330.0, 247.0], [472.0, 330.0, 406.0], [472.0, 0.0, 406.0]],
    [[472.0, 0.0, 406.0], [472.0, 330.0, 406.0], [314.0, 330.0, 456.0], [314.0, 0.0, 456.0]],
    [[314.0, 0.0, 456.0], [314.0, 330.0, 456.0], [265.0, 330.0, 296.0], [265.0, 0.0, 296.0]],
    [[265.0, 0.0, 296.0], [265.0, 330.0, 296.0], [423.0, 330.0, 247.0], [423.0, 0.0, 247.0]],
];

/// The ceiling (y = 548.8, x 0-556, z 0-559.2) minus the light's hole
/// (x 213-343, z 227-332), as four rectangles given by (x0, x1, z0, z1).
const CEILING_PARTS: [[f64; 4]; 4] = [
    [0.0, 556.0, 0.0, 227.0],
    [0.0, 556.0, 332.0, 559.2],
    [0.0, 213.0, 227.0, 332.0],
    [343.0, 556.0, 227.0, 332.0],
];

/// Adds a quad so its front faces `toward`; the measured walls are not all
/// exactly planar, and those become two triangles.
fn add_facing(mesh: &mut Mesh, s: SurfaceId, quad: &Quad, toward: Vec3) -> Result<(), MeshError> {
    let mut v: Vec<Vec3> = quad.iter().map(|p| Vec3::from_array(*p)).collect();
    let centre = v.iter().sum::<Vec3>() / 4.0;
    let normal = (v[1] - v[0]).cross(v[2] - v[0]) + (v[2] - v[0]).cross(v[3] - v[0]);
    if normal.dot(toward - centre) < 0.0 {
        v.reverse();
    }
    match Polygon::new(&v) {
        Err(PolygonError::NonPlanar { .. }) => {
            mesh.add_polygon(s, &[v[0], v[1], v[2]])?;
            mesh.add_polygon(s, &[v[0], v[2], v[3]])
        }
        _ => mesh.add_polygon(s, &v),
    }
}

fn spectrum(wavelengths: &[f64], values: &[f64]) -> SampledSpectrum {
    SampledSpectrum::new(wavelengths.to_vec(), values.to_vec()).expect("the bundled spectra are valid")
}

fn diffuse(name: &str, s: SampledSpectrum) -> NamedMaterial {
    let material = Material::lambertian(s.to_linear_srgb()).expect("measured reflectances are in [0, 1]");
    NamedMaterial { name: name.into(), material, spectrum: Some(s) }
}

/// The original measured Cornell box (module docs).
///
/// # Panics
/// Never for the bundled data (checked by the tests).
pub fn cornell_box() -> Scene {
    let data: Spectra =
        serde_json::from_str(include_str!("data/spectra.json")).expect("the bundled spectra.json parses");
    let materials = vec![
        diffuse("white", spectrum(&data.wavelengths_nm, &data.white)),
        diffuse("green", spectrum(&data.wavelengths_nm, &data.green)),
        diffuse("red", spectrum(&data.wavelengths_nm, &data.red)),
    ];
    let light_spectrum = spectrum(&data.light_wavelengths_nm, &data.light_emission);
    let mut mesh = Mesh::new();
    let room = Vec3::new(278.0, 274.4, 279.6);
    let mut assign = Vec::new();
    let mut walls = |mesh: &mut Mesh, name: &str, material: usize, quads: &[Quad]| {
        let s = mesh.add_surface(name);
        assign.push(material);
        for q in quads {
            add_facing(mesh, s, q, room).expect("the Cornell walls are valid polygons");
        }
        s
    };
    let light = walls(&mut mesh, "light", 0, &[LIGHT]);
    walls(&mut mesh, "floor", 0, &[FLOOR]);
    let ceiling: Vec<Quad> = CEILING_PARTS
        .iter()
        .map(|[x0, x1, z0, z1]| [[*x0, 548.8, *z0], [*x1, 548.8, *z0], [*x1, 548.8, *z1], [*x0, 548.8, *z1]])
        .collect();
    walls(&mut mesh, "ceiling", 0, &ceiling);
    walls(&mut mesh, "back", 0, &[BACK]);
    walls(&mut mesh, "right", 1, &[RIGHT_GREEN]);
    walls(&mut mesh, "left", 2, &[LEFT_RED]);
    for (name, block) in [("short_block", &SHORT_BLOCK), ("tall_block", &TALL_BLOCK)] {
        let s = mesh.add_surface(name);
        assign.push(0);
        let points: Vec<Vec3> = block.iter().flatten().map(|p| Vec3::from_array(*p)).collect();
        let centre = points.iter().sum::<Vec3>() / points.len() as f64;
        for q in block.iter() {
            let face = q.iter().map(|p| Vec3::from_array(*p)).sum::<Vec3>() / 4.0;
            add_facing(&mut mesh, s, q, 2.0 * face - centre).expect("the Cornell blocks are valid polygons");
        }
    }
    let emitter = Emitter::Area {
        surface: light,
        radiance: light_spectrum.to_linear_srgb(),
        spectrum: Some(light_spectrum),
    };
    let camera = Camera::new(
        Vec3::new(278.0, 273.0, -800.0),
        Vec3::new(278.0, 273.0, 0.0),
        Vec3::Y,
        39.3077,
        FovAxis::Smaller,
        256,
        256,
    )
    .expect("the Cornell camera is valid");
    Scene::new(mesh, materials, assign, vec![emitter], camera).expect("the Cornell box is consistent")
}

#[derive(Deserialize)]
struct MitsubaScene {
    camera: MitsubaCamera,
    bsdfs: std::collections::BTreeMap<String, MitsubaBsdf>,
    shapes: Vec<MitsubaShape>,
}

#[derive(Deserialize)]
struct MitsubaCamera {
    origin: [f64; 3],
    forward: [f64; 3],
    up: [f64; 3],
    fov_deg: f64,
}

#[derive(Deserialize)]
struct MitsubaBsdf {
    reflectance_rgb: [f64; 3],
}

#[derive(Deserialize)]
struct MitsubaShape {
    name: String,
    bsdf: String,
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
    emitter: Option<MitsubaEmitter>,
}

#[derive(Deserialize)]
struct MitsubaEmitter {
    radiance_rgb: [f64; 3],
}

/// Mitsuba 3's `cornell_box()` (module docs), 256 x 256.
///
/// # Panics
/// Never for the bundled data (checked by the tests).
pub fn cornell_box_mitsuba() -> Scene {
    let data: MitsubaScene = serde_json::from_str(include_str!("data/cornell_box_scene.json"))
        .expect("the bundled scene JSON parses");
    let names: Vec<&String> = data.bsdfs.keys().collect();
    let materials = data
        .bsdfs
        .iter()
        .map(|(name, b)| NamedMaterial {
            name: name.clone(),
            material: Material::lambertian(Rgb::from_array(b.reflectance_rgb))
                .expect("Mitsuba albedos are in [0, 1]"),
            spectrum: None,
        })
        .collect();
    let (mut mesh, mut assign, mut emitters) = (Mesh::new(), Vec::new(), Vec::new());
    for shape in &data.shapes {
        let s = mesh.add_surface(shape.name.as_str());
        assign.push(names.iter().position(|n| **n == shape.bsdf).expect("every shape's BSDF is defined"));
        for t in &shape.triangles {
            let v = t.map(|k| Vec3::from_array(shape.vertices[k]));
            mesh.add_polygon(s, &v).expect("Mitsuba's triangles are valid");
        }
        if let Some(e) = &shape.emitter {
            emitters.push(Emitter::Area {
                surface: s,
                radiance: Rgb::from_array(e.radiance_rgb),
                spectrum: None,
            });
        }
    }
    let c = &data.camera;
    let eye = Vec3::from_array(c.origin);
    let camera = Camera::new(
        eye,
        eye + Vec3::from_array(c.forward),
        Vec3::from_array(c.up),
        c.fov_deg,
        FovAxis::Smaller,
        256,
        256,
    )
    .expect("Mitsuba's camera is valid");
    Scene::new(mesh, materials, assign, emitters, camera).expect("the Mitsuba Cornell box is consistent")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn original_box_colours_match_mitsubas_conversion() {
        // Mitsuba's albedos are these spectra under illuminant E with the
        // tabulated CIE 1931 functions; the analytic fit differs from them
        // by up to ~1 % of a peak, which moves the RGB by < 5e-3.
        let original = cornell_box();
        let mitsuba = cornell_box_mitsuba();
        for name in ["white", "green", "red"] {
            let find = |s: &Scene| s.materials().iter().find(|m| m.name == name).map(|m| m.material.clone());
            let (Some(Material::Lambertian(a)), Some(Material::Lambertian(b))) =
                (find(&original), find(&mitsuba))
            else {
                panic!("{name} missing");
            };
            let diff = (a.reflectance - b.reflectance).map(f64::abs).max_component();
            assert!(diff < 5e-3, "{name}: {:?} vs Mitsuba {:?}", a.reflectance, b.reflectance);
        }
        let Emitter::Area { radiance, .. } = &original.emitters()[0] else { panic!() };
        // Mitsuba's spectrum_list_to_srgb of the emission: (20.71, 10.85, 2.77).
        assert!(
            (*radiance - Rgb::new(20.7108, 10.8546, 2.7712)).map(f64::abs).max_component() < 0.1,
            "{radiance:?}"
        );
    }

    #[test]
    fn original_box_is_closed_except_the_front() {
        let s = cornell_box();
        let m = s.mesh();
        let area = |name: &str| m.surfaces().iter().find(|x| x.name == name).unwrap().area;
        assert!((area("light") - 130.0 * 105.0).abs() < 1e-6);
        assert!((area("ceiling") + area("light") - 556.0 * 559.2).abs() < 1e-6);
        // Every wall faces the room's centre; block faces face outwards.
        let room = Vec3::new(278.0, 274.4, 279.6);
        for p in m.patches() {
            let name = &m.surfaces()[p.surface as usize].name;
            if !name.ends_with("block") {
                assert!(p.normal.dot(room - p.centroid) > 0.0, "{name}");
            }
        }
        assert_eq!(builtin_scene("nope"), Err(SceneError::UnknownBuiltin("nope".into())));
    }

    #[test]
    fn mitsuba_box_has_its_36_triangles() {
        let s = cornell_box_mitsuba();
        assert_eq!(s.mesh().patches().len(), 36);
        let light = s.mesh().surfaces().iter().position(|x| x.name == "light").unwrap();
        let n = s.mesh().patches().iter().find(|p| p.surface as usize == light).unwrap().normal;
        assert!(n.y < -0.999, "the light faces down");
    }
}
