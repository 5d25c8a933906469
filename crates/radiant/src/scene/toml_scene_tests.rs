//! Tests of the TOML scene format: building, errors with file:line, and
//! write-then-read round trips.

use super::*;
use crate::material::{Material, WardNormalisation};
use crate::scene::{cornell_box, cornell_box_mitsuba};

const EXAMPLE: &str = r#"
[camera]
eye = [0, 1, -4]
target = [0, 1, 0]
fov = 40
fov_axis = "smaller"
width = 32
height = 24

[materials.white]
type = "diffuse"
reflectance = [0.7, 0.7, 0.7]

[materials.glossy]
type = "ward"
rho_d = [0.2, 0.2, 0.2]
rho_s = [0.5, 0.5, 0.5]
alpha_x = 0.1

[[shape]]
name = "floor"
type = "rectangle"
material = "white"
corner = [-1, 0, -1]
edge1 = [0, 0, 2]
edge2 = [2, 0, 0]

[[shape]]
name = "crate"
type = "box"
material = "glossy"
min = [-0.5, 0, -0.5]
max = [0.5, 1, 0.5]
scale = 0.5
rotate = [0, 1, 0, 30]
translate = [0, 0.01, 0]

[[emitter]]
type = "spot"
position = [0, 2, 0]
direction = [0, -1, 0]
intensity = [5, 5, 5]
cone_angle = 30
falloff_start = 20
"#;

fn parse(text: &str) -> Result<Scene, TomlSceneError> {
    parse_scene(text, Path::new("scenes/test.toml"))
}

#[test]
fn builds_the_example() {
    let s = parse(EXAMPLE).unwrap();
    assert_eq!(s.mesh().surfaces().len(), 2);
    assert_eq!(s.mesh().patches().len(), 1 + 6);
    assert!(s.mesh().patches()[0].normal.y > 0.999, "floor faces up");
    // The box scaled by 0.5: each face 0.25 units^2.
    assert!((s.mesh().surfaces()[1].area - 6.0 * 0.25).abs() < 1e-12);
    assert!(matches!(s.emitters()[0], Emitter::Spot { .. }));
    assert_eq!(s.camera().width(), 32);
}

fn error_line(text: &str) -> (usize, String) {
    match parse(text) {
        Err(TomlSceneError::Invalid { file, line, message }) => {
            assert_eq!(file, Path::new("scenes/test.toml"));
            (line, message)
        }
        other => panic!("expected an error, got {other:?}"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle")].matches('\n').count() + 1
}

#[test]
fn errors_name_file_and_line() {
    let cases = [
        (
            EXAMPLE.replace("type = \"ward\"", "type = \"velvet\""),
            "[materials.glossy]",
            "unknown material type",
        ),
        (
            EXAMPLE.replace("material = \"glossy\"", "material = \"steel\""),
            "name = \"crate\"",
            "unknown material \"steel\"",
        ),
        (EXAMPLE.replace("type = \"spot\"", "type = \"laser\""), "[[emitter]]", "unknown emitter type"),
        (EXAMPLE.replace("fov = 40", "fov = 0"), "[camera]", "field of view"),
        (EXAMPLE.replace("target = [0, 1, 0]", "target = [0, 5, -4]"), "[camera]", "up vector"),
        (EXAMPLE.replace("width = 32", "width = 0"), "[camera]", "empty"),
        (EXAMPLE.replace("cone_angle = 30", "cone_angle = 120"), "[[emitter]]", "cone angle"),
        (
            EXAMPLE.replace("type = \"rectangle\"", "type = \"obj\"\nfile = \"missing.obj\""),
            "name = \"floor\"",
            "missing.obj",
        ),
    ];
    for (text, anchor, expected) in cases {
        let (line, message) = error_line(&text);
        // Spans start at the item's table header or first key.
        let anchor_line = line_of(&text, anchor);
        assert!(
            line == anchor_line || line + 1 == anchor_line,
            "{message}: line {line}, item at {anchor_line}"
        );
        assert!(message.contains(expected), "{message:?} should mention {expected:?}");
    }
    let (line, _) = error_line("[camera]\neye = [0, 0]\n");
    assert_eq!(line, 2, "syntax and type errors carry the toml crate's position");
}

#[test]
fn loads_obj_meshes_relative_to_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("radiant-toml-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("quad.obj"), "o tile\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 4 3 2\n").unwrap();
    let text = EXAMPLE.replace("type = \"rectangle\"", "type = \"obj\"\nfile = \"quad.obj\"\nscale = 2");
    std::fs::write(dir.join("scene.toml"), &text).unwrap();
    let s = load_scene(&dir.join("scene.toml")).unwrap();
    assert!((s.mesh().surfaces()[0].area - 4.0).abs() < 1e-12);
    assert!(s.mesh().patches()[0].normal.y > 0.999);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Scenes equal up to the order of materials (the format keys them by
/// name).
fn assert_same_scene(a: &Scene, b: &Scene) {
    assert_eq!(a.mesh(), b.mesh());
    assert_eq!(a.emitters(), b.emitters());
    assert_eq!(a.camera(), b.camera());
    for s in 0..a.mesh().surfaces().len() as u32 {
        assert_eq!(a.material_of(s), b.material_of(s));
    }
}

#[test]
fn writing_then_reading_gives_the_same_scene() {
    for scene in [cornell_box(), cornell_box_mitsuba(), parse(EXAMPLE).unwrap()] {
        let text = write_scene(&scene);
        let back = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_same_scene(&scene, &back);
    }
}

/// Lights at infinity in the TOML format, and their round trip.
#[test]
fn constant_directional_and_envmap_emitters_round_trip() {
    let dir = std::env::temp_dir().join(format!("radiant-toml-envmap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    image::RgbImage::from_raw(4, 2, vec![128; 24]).unwrap().save(dir.join("sky.png")).unwrap();
    let text = format!(
        "{EXAMPLE}\n{}",
        r#"
[[emitter]]
type = "constant"
radiance = [0.1, 0.2, 0.3]

[[emitter]]
type = "directional"
direction = [0, -1, 0.5]
irradiance = [2, 2, 2]

[[emitter]]
type = "envmap"
file = "sky.png"
scale = 3
rotate = [1, 0, 0, -90]
"#
    );
    let file = dir.join("scene.toml");
    let scene = parse_scene(&text, &file).unwrap();
    let at_infinity = |s: &Scene| -> Vec<Emitter> {
        let far = |e: &&Emitter| {
            matches!(e, Emitter::Constant { .. } | Emitter::Directional { .. } | Emitter::Environment { .. })
        };
        s.emitters().iter().filter(far).cloned().collect()
    };
    let infinite = at_infinity(&scene);
    assert_eq!(infinite.len(), 3, "{infinite:?}");
    assert_eq!(infinite[0], Emitter::Constant { radiance: Rgb::new(0.1, 0.2, 0.3) });
    let Emitter::Environment { map } = &infinite[2] else { panic!() };
    assert_eq!(map.scale(), 3.0);
    let again = parse_scene(&write_scene(&scene), &file).unwrap();
    let back = at_infinity(&again);
    let Emitter::Environment { map: back_map } = &back[2] else { panic!("{back:?}") };
    assert!(
        (back_map.world_from_map() - map.world_from_map()).to_cols_array().iter().all(|x| x.abs() < 1e-12)
    );
    assert_eq!(back[..2], infinite[..2]);
    let err = parse_scene(&text.replace("sky.png", "none.png"), &file).unwrap_err();
    assert!(err.to_string().contains("none.png"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every microfacet and composite material survives a write and a read.
#[test]
fn microfacet_and_composite_materials_round_trip() {
    let materials = r#"
[materials.gold]
type = "conductor"
metal = "Au"
distribution = "beckmann"
alpha_x = 0.05
alpha_y = 0.3

[materials.frosted]
type = "rough_dielectric"
ior = 1.5
alpha_x = 0.2

[materials.pane]
type = "thin_dielectric"
ior = 1.33

[materials.shiny]
type = "plastic"
diffuse = [0.2, 0.5, 0.7]
alpha_x = 0.1
nonlinear = true

[materials.sheet]
type = "twosided"
front = { type = "plastic" }
back = { type = "diffuse", reflectance = [0.1, 0.1, 0.1] }

[materials.mix]
type = "blend"
weight = 0.3
a = { type = "conductor", eta = [0.2, 0.4, 1.2], k = [3, 2.5, 2] }
b = { type = "mask", opacity = 0.5, inner = { type = "diffuse", reflectance = [0.5, 0.5, 0.5] } }
"#;
    let text = EXAMPLE.replacen("[[shape]]", &format!("{materials}\n[[shape]]"), 1);
    let scene = parse(&text).unwrap();
    assert_eq!(scene.materials().len(), 8);
    let back = parse(&write_scene(&scene)).unwrap();
    for m in scene.materials() {
        let other = back.materials().iter().find(|b| b.name == m.name).unwrap();
        assert_eq!(m, other);
    }
    let bad = text.replace("metal = \"Au\"", "metal = \"Xx\"");
    assert!(parse(&bad).unwrap_err().to_string().contains("Xx"));
}

#[test]
fn fitted_reflectance_models_load_and_round_trip() {
    let text = EXAMPLE.replace(
        "alpha_x = 0.1\n",
        "alpha_x = 0.1\nnormalisation = \"ward1992\"\n\n[materials.paint]\ntype = \"sandford-robertson\"\n\
         rho_d = [0.2, 0.1, 0.05]\nepsilon = [0.3, 0.3, 0.3]\nb = 0.8\ne = 0.2\n",
    )
    .replace("material = \"white\"", "material = \"paint\"");
    let scene = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let Material::Ward(w) = &scene.material_of(1).material else { panic!("{:?}", scene.material_of(1)) };
    assert_eq!(w.normalisation(), WardNormalisation::Ward1992);
    let Material::SandfordRobertson(sr) = &scene.material_of(0).material else {
        panic!("{:?}", scene.material_of(0))
    };
    assert_eq!((sr.b(), sr.e(), sr.epsilon()), (0.8, 0.2, Rgb::splat(0.3)));
    assert_same_scene(&scene, &parse(&write_scene(&scene)).unwrap());
    let bad = text.replace("normalisation = \"ward1992\"", "normalisation = \"ward1993\"");
    assert!(parse(&bad).unwrap_err().to_string().contains("unknown Ward normalisation \"ward1993\""));
}
