//! OBJ + MTL render scenes: every MTL material kind maps onto the right
//! radiant material, `Ke` becomes an area emitter, the default camera
//! frames the bounds, and bad input names the file and the line.

use radiant::accel::Bvh;
use radiant::geom::Vec3;
use radiant::material::{Material, Rgb};
use radiant::render::{Budget, Flow, RenderOptions, RenderScene, render};
use radiant::scene::{Emitter, Scene, load_obj_scene};
use std::path::{Path, PathBuf};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/obj_mtl/room.obj")
}

fn material_of(scene: &Scene, surface: &str) -> Material {
    let s = scene.mesh().surfaces().iter().position(|x| x.name == surface).expect("surface exists");
    scene.material_of(s as u32).material.clone()
}

#[test]
fn mtl_materials_map_onto_radiant_materials() {
    let scene = load_obj_scene(fixture(), None).expect("fixture loads");
    let names: Vec<&str> = scene.mesh().surfaces().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["white", "mirror", "lamp", "glass", "glossy"]);
    assert!(matches!(material_of(&scene, "white"), Material::Lambertian(_)));
    assert_eq!(material_of(&scene, "white").split().weak, Rgb::splat(0.7));
    assert!(matches!(material_of(&scene, "mirror"), Material::Mirror(_)));
    assert_eq!(material_of(&scene, "mirror").split().strong, Rgb::splat(0.9));
    assert!(matches!(material_of(&scene, "glass"), Material::Dielectric(_)));
    let glossy = material_of(&scene, "glossy");
    assert!(matches!(glossy, Material::Phong(_)));
    assert_eq!((glossy.split().weak, glossy.split().strong), (Rgb::new(0.4, 0.3, 0.2), Rgb::splat(0.3)));
    let lamp = scene.mesh().surfaces().iter().position(|s| s.name == "lamp").expect("lamp") as u32;
    assert_eq!(
        scene.emitters(),
        [Emitter::Area { surface: lamp, radiance: Rgb::new(10.0, 9.0, 8.0), spectrum: None }]
    );
}

#[test]
fn default_camera_frames_the_bounds_and_sees_the_scene() {
    let scene = load_obj_scene(fixture(), None).expect("fixture loads");
    let c = scene.camera().with_size(24, 24).expect("valid size");
    let (min, max) = (scene.mesh().bounds().min, scene.mesh().bounds().max);
    assert!((c.target() - 0.5 * (min + max)).length() < 1e-12, "looks at the centre");
    // The bounding sphere (radius r) must fit the field of view: the eye is
    // at least r / sin(fov / 2) from the centre.
    let r = 0.5 * (max - min).length();
    let fits = r / (0.5 * c.fov_deg()).to_radians().sin();
    assert!((c.eye() - c.target()).length() >= fits * (1.0 - 1e-12));
    let scene = scene.with_camera(c);
    let rs = RenderScene::new(&scene);
    let bvh = Bvh::new(rs.triangles());
    let options = RenderOptions { budget: Budget::Samples(4), ..RenderOptions::default() };
    let out = render(&rs, &bvh, &options, &mut |_, _| Flow::Continue).expect("renders");
    let mean = out.film.display_image().mean();
    assert!(mean.is_finite() && mean.luminance() > 0.0, "the lit floor is in view: {mean:?}");
}

/// Writes an OBJ (and an MTL beside it) into a fresh directory.
fn write_pair(test: &str, obj: &str, mtl: Option<&str>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-obj-scene-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    if let Some(mtl) = mtl {
        std::fs::write(dir.join("m.mtl"), mtl).expect("write mtl");
    }
    let path = dir.join("s.obj");
    std::fs::write(&path, obj).expect("write obj");
    path
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

fn error(path: &Path) -> String {
    load_obj_scene(path, None).expect_err("bad input").to_string()
}

/// The warnings `radiant::scene::load` gives for an OBJ.
fn warnings(path: &Path) -> Vec<String> {
    radiant::scene::load(path, &Default::default()).expect("loads").warnings
}

#[test]
fn unknown_material_warns_at_the_obj_line_and_is_grey() {
    let path =
        write_pair("usemtl", &format!("mtllib m.mtl\n{QUAD}usemtl nope\nf 1 2 3 4\n"), Some("newmtl a\n"));
    let w = warnings(&path).join("\n");
    assert!(w.contains(&format!("{}:6:", path.display())) && w.contains("nope") && w.contains("grey"), "{w}");
    let scene = load_obj_scene(&path, None).expect("loads");
    assert_eq!(scene.material_of(0).material.split().weak, Rgb::splat(0.8));
}

#[test]
fn missing_mtllib_warns_at_the_obj_line() {
    let path = write_pair("mtllib", &format!("{QUAD}mtllib gone.mtl\nf 1 2 3 4\n"), None);
    let w = warnings(&path).join("\n");
    assert!(w.contains(&format!("{}:5:", path.display())) && w.contains("gone.mtl"), "{w}");
}

#[test]
fn bad_mtl_values_name_the_mtl_line() {
    let obj = format!("mtllib m.mtl\n{QUAD}usemtl hot\nf 1 2 3 4\n");
    let path =
        write_pair("albedo", &obj, Some("# c\nnewmtl ok\nKd 0.5 0.5 0.5\nnewmtl hot\nKd 1.5 0.5 0.5\n"));
    let mtl = path.with_file_name("m.mtl");
    let e = error(&path);
    assert!(e.contains(&format!("{}:4:", mtl.display())) && e.contains("hot"), "{e}");
    let path = write_pair("syntax", &obj, Some("newmtl hot\nKd 0.5 0.5 0.5\nNs lots\n"));
    let e = error(&path);
    assert!(e.contains(&format!("{}:3:", path.with_file_name("m.mtl").display())), "{e}");
}

#[test]
fn faces_without_material_are_grey() {
    let path = write_pair("grey", &format!("{QUAD}f 1 2 3 4\n"), None);
    let scene = load_obj_scene(&path, None).expect("loads");
    assert_eq!(scene.material_of(0).material.split().weak, Rgb::splat(0.8));
    assert!(scene.emitters().is_empty());
    assert!(scene.camera().eye().z > 0.0 && scene.camera().up() == Vec3::Y);
}

/// A TOML scene with the fixture as an `obj` shape, `materials = "mtl"`.
fn toml_with_obj(test: &str, shape_extra: &str) -> PathBuf {
    let toml = format!(
        r#"
[camera]
eye = [1, 1, 5]
target = [1, 1, 0]
fov = 50
width = 16
height = 16

[materials.white]
type = "diffuse"
reflectance = [0.5, 0.5, 0.5]

[[shape]]
name = "room"
type = "obj"
file = {file:?}
{shape_extra}
"#,
        file = fixture().display().to_string()
    );
    let path = write_pair(test, "", None).with_file_name("scene.toml");
    std::fs::write(&path, toml).expect("write toml");
    path
}

#[test]
fn toml_obj_shape_takes_its_mtl_materials_and_emitters() {
    let scene = radiant::scene::load_scene(&toml_with_obj("toml-mtl", "materials = \"mtl\"")).expect("loads");
    assert!(matches!(material_of(&scene, "room/mirror"), Material::Mirror(_)));
    assert!(matches!(material_of(&scene, "room/glass"), Material::Dielectric(_)));
    assert_eq!(scene.material_of(0).name, "room/white");
    let lamp = scene.mesh().surfaces().iter().position(|s| s.name == "room/lamp").expect("lamp") as u32;
    assert_eq!(
        scene.emitters(),
        [Emitter::Area { surface: lamp, radiance: Rgb::new(10.0, 9.0, 8.0), spectrum: None }]
    );
    // Without `materials = "mtl"` the shape's one material is used and the
    // MTL is not read: no emitters.
    let plain =
        radiant::scene::load_scene(&toml_with_obj("toml-plain", "material = \"white\"")).expect("loads");
    assert!(plain.emitters().is_empty());
    assert!(matches!(plain.material_of(1).material, Material::Lambertian(_)));
    let e = radiant::scene::load_scene(&toml_with_obj("toml-bad", "materials = \"usd\"")).expect_err("bad");
    assert!(e.to_string().contains(":13:") && e.to_string().contains("\"mtl\""), "{e}");
}

/// Found by `tests/fuzz_readers.rs`: tobj 4.0 panicked on a colour line
/// with fewer than three numbers; it is an error naming the MTL line.
#[test]
fn fuzz_found_short_colour_is_an_error_not_a_panic() {
    let obj = format!("mtllib m.mtl\n{QUAD}usemtl a\nf 1 2 3 4\n");
    for short in ["Kd", "Kd 0.5", "Ke 1 1"] {
        let path = write_pair("short-colour", &obj, Some(&format!("newmtl a\n{short}\n")));
        let e = error(&path);
        assert!(e.contains(&format!("{}:2:", path.with_file_name("m.mtl").display())), "{short}: {e}");
    }
}
