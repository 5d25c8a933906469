//! OBJ loading: surfaces from groups and faces, every error naming the file
//! and the line, the built-in geometry 2 against the reference mesh, and the
//! OBJ writer's round trip.

use radiant::geom::{Mesh, Vec3};
use radiant::io::write_obj;
use radiant::scene::{
    LoadOptions, SurfaceMode, builtin_mesh, geometry1, geometry2, load, load_mesh, load_obj,
};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// The reference mesh (data/reference/viewfactors, in the repository): the
/// test fails if it is missing.
fn reference_mesh() -> PathBuf {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/viewfactors/geometry2_n4.obj");
    assert!(path.is_file(), "reference mesh missing: {}", path.display());
    path
}

fn temp_file(name: &str, text: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("obj_loading");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn names(mesh: &Mesh) -> Vec<&str> {
    mesh.surfaces().iter().map(|s| s.name.as_str()).collect()
}

#[test]
fn groups_are_surfaces_and_ungrouped_faces_are_numbered() {
    let mesh = load_obj(fixture("groups.obj"), SurfaceMode::Groups).unwrap();
    // Faces in file order: 1 ungrouped, 2 floor, 3 roof (pentagon), 4 after a
    // bare `g` (ungrouped), 5 floor again.
    assert_eq!(names(&mesh), ["face1", "floor", "roof", "face4"]);
    assert_eq!(mesh.patch_counts(), [1, 2, 3, 1], "the pentagon is fanned into 3 triangles");
    let areas: Vec<f64> = mesh.surfaces().iter().map(|s| s.area).collect();
    assert_eq!(areas, [0.5, 2.0, 1.25, 0.5]);
    assert!(mesh.patches().iter().all(|p| p.normal == Vec3::Z), "counter-clockwise from +z is the front");

    let faces = load_obj(fixture("groups.obj"), SurfaceMode::Faces).unwrap();
    assert_eq!(names(&faces), ["face1", "face2", "face3", "face4", "face5"]);
}

/// Loads `text` and returns the error message.
fn error_of(name: &str, text: &str) -> String {
    let path = temp_file(name, text.as_bytes());
    load_obj(&path, SurfaceMode::Groups).unwrap_err().to_string()
}

fn assert_names(message: &str, file_and_line: &str, what: &str) {
    assert!(message.contains(file_and_line), "{message:?} should name {file_and_line:?}");
    assert!(message.contains(what), "{message:?} should say {what:?}");
}

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

#[test]
fn syntax_errors_name_the_line() {
    let cases = [
        ("number.obj", "v 0 0 0\nv 1 0 0.5.1\nv 0 1 0\nf 1 2 3\n", ":2: ", "malformed vertex"),
        ("short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", ":2: ", "malformed vertex"),
        ("index.obj", &format!("{SQUARE}g a\nf 1 2 3\nf 1 2 x\n"), ":7: ", "malformed face"),
        ("missing.obj", &format!("{SQUARE}f 1 2 3\n\nf 1 2\n"), ":7: ", "at least 3 vertex indices, got 2"),
        (
            "bounds.obj",
            &format!("{SQUARE}f 1 2 3\nf 1 2 9\ng b\nf 1 2 3\n"),
            ":6: ",
            "refers to vertex 9, which is not defined",
        ),
    ];
    for (name, text, line, what) in cases {
        assert_names(&error_of(name, text), &format!("{name}{line}"), what);
    }
}

#[test]
fn geometric_errors_name_the_face_and_its_line() {
    let nan = "v 0 0 0\nv NaN 0 0\nv 0 1 0\nv 0 0 1\nv inf 0 0\nf 1 3 4\nf 1 2 3\nf 5 3 4\n";
    assert_names(&error_of("nan.obj", nan), "nan.obj:7: face 2", "non-finite");
    let clash = format!("{SQUARE}f 1 2 3\ng face1\nf 1 3 4\n");
    assert_names(&error_of("clash.obj", &clash), "clash.obj:7: face 2", "used both by a group");
}

/// Faces of zero area (downloaded meshes have them) are left out with one
/// counted warning, in every bare mesh format and for every command's
/// loader; a file of only such faces is an error naming the file.
#[test]
fn faces_of_zero_area_are_left_out_with_a_warning() {
    let obj = format!("{SQUARE}f 1 2 3\ng sliver\nf 1 2 2\nf 1 3 3\ng\nf 1 3 4\nf 2 2 2\n");
    let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 3\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 1 1\n3 0 2 3\n";
    let stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid s\n";
    let options = LoadOptions::default();
    for (name, text, left_out, first, surfaces, area) in [
        ("slivers.obj", obj.as_str(), 3, "line 7", 2, 1.0),
        ("slivers.ply", ply, 1, "line 15", 2, 1.0),
        ("slivers.stl", stl, 1, "line 9", 1, 0.5),
    ] {
        let path = temp_file(name, text.as_bytes());
        let expected = format!("{}: {left_out} face", path.display());
        let loaded = load_mesh(&path, SurfaceMode::Groups, &options).unwrap();
        let w = loaded.warnings.join("\n");
        assert!(w.contains(&expected) && w.contains(&format!("{first}) left out")), "{name}: {w}");
        assert_eq!(loaded.mesh.surfaces().len(), surfaces, "{name}");
        assert!((loaded.mesh.surfaces().iter().map(|s| s.area).sum::<f64>() - area).abs() < 1e-12);
        let rendered = load(&path, &options).unwrap();
        assert!(rendered.warnings.join("\n").contains(&expected), "{name}: {:?}", rendered.warnings);
    }
    // The group of only slivers is gone, and said to be.
    let path = temp_file("slivers.obj", obj.as_bytes());
    let loaded = load_mesh(&path, SurfaceMode::Groups, &options).unwrap();
    assert_eq!(names(&loaded.mesh), ["face1", "face4"]);
    assert!(loaded.warnings.iter().any(|w| w.contains("surface \"sliver\" had only faces of zero area")));
    let faces = load_mesh(&path, SurfaceMode::Faces, &options).unwrap();
    assert_eq!(names(&faces.mesh), ["face1", "face4"]);
    let path = temp_file("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n");
    let message = load_mesh(&path, SurfaceMode::Groups, &options).unwrap_err().to_string();
    assert_names(&message, &path.display().to_string(), "all 2 faces of the file have zero area");
}

/// Faces off their plane and non-convex faces are triangulated, not
/// refused: the surfaces keep the faces' areas.
#[test]
fn warped_and_notched_faces_are_triangulated() {
    let warped = format!("{SQUARE}v 1 1 0.5\ng wall\nf 1 2 3 4\nf 1 2 5 4\n");
    let mesh = load_obj(temp_file("warped.obj", warped.as_bytes()), SurfaceMode::Groups).unwrap();
    // The warped quad as two triangles of its vertices: split along the
    // diagonal 2-4 (areas 1/2 + sqrt(1.5)/2) or 1-3 (2 sqrt(1.25)/2).
    assert_eq!(mesh.patch_counts(), [3]);
    let warped_area = mesh.surfaces()[0].area - 1.0;
    let splits = [0.5 + 1.5f64.sqrt() / 2.0, 1.25f64.sqrt()];
    assert!(splits.iter().any(|a| (warped_area - a).abs() < 1e-12), "{warped_area}");
    // A pentagon with a notch (area 4 - 1.5 = 2.5): ear clipping, not a fan.
    let notched = "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 0.5 0\nv 0 2 0\nf 1 2 3 4 5\n";
    let mesh = load_obj(temp_file("notched.obj", notched.as_bytes()), SurfaceMode::Groups).unwrap();
    assert_eq!(mesh.patch_counts(), [3]);
    assert!((mesh.surfaces()[0].area - 2.5).abs() < 1e-12, "{}", mesh.surfaces()[0].area);
    assert!(mesh.patches().iter().all(|p| p.normal == Vec3::Z));
}

#[test]
fn unreadable_and_empty_files_are_named() {
    assert_names(&error_of("empty.obj", SQUARE), "empty.obj", "no faces");
    // Latin-1 bytes (a comment, a group name) are read lossily.
    let latin1 = temp_file("latin1.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# caf\xe9\ng caf\xe9\nf 1 2 3\n");
    let mesh = load_obj(&latin1, SurfaceMode::Groups).unwrap();
    assert_eq!(names(&mesh), ["caf\u{fffd}"]);
    let err = load_obj(fixture("no-such-file.obj"), SurfaceMode::Groups).unwrap_err().to_string();
    assert_names(&err, "no-such-file.obj", "cannot read");
}

/// Geometry 2 is built exactly as View3D's reference mesh: same faces in
/// the same order, vertices equal to the reference's 10 printed decimals.
#[test]
fn geometry2_matches_the_reference_mesh_face_for_face() {
    let reference = load_obj(reference_mesh(), SurfaceMode::Faces).unwrap();
    let built = geometry2(4, SurfaceMode::Faces);
    assert_eq!(names(&built), names(&reference));
    assert_eq!(built.patches().len(), 376);
    for (k, (a, b)) in built.patches().iter().zip(reference.patches()).enumerate() {
        assert_eq!(a.polygon.vertices().len(), b.polygon.vertices().len(), "face {}", k + 1);
        for (u, v) in a.polygon.vertices().iter().zip(b.polygon.vertices()) {
            assert!((*u - *v).abs().max_element() < 1e-9, "face {}: {u} vs {v}", k + 1);
        }
    }
    let grouped = load_obj(reference_mesh(), SurfaceMode::Groups).unwrap();
    let built = builtin_mesh("geometry2-n4", SurfaceMode::Groups).unwrap();
    assert_eq!(names(&built), names(&grouped), "interleaved cap groups are one surface each");
    assert_eq!(built.patch_counts(), [16, 16, 16, 16, 16, 16, 120, 10, 10, 120, 10, 10]);
}

/// The paper's cylinder: 140 polygons whose side area is that of the
/// inscribed 20-gon prism, 2 r sin(pi/20) * 20 * h.
#[test]
fn geometry2_cylinders_have_the_paper_dimensions() {
    let mesh = geometry2(1, SurfaceMode::Groups);
    assert_eq!(mesh.patches().len(), 6 + 2 * 140);
    let area = |name: &str| mesh.surfaces().iter().find(|s| s.name == name).unwrap().area;
    let prism = |r: f64, h: f64| 40.0 * r * (std::f64::consts::PI / 20.0).sin() * h;
    let cap = |r: f64| 10.0 * r * r * (std::f64::consts::PI / 10.0).sin();
    assert!((area("cyl1_side") - prism(0.1, 0.3)).abs() < 1e-14);
    assert!((area("cyl2_side") - prism(0.2, 0.4)).abs() < 1e-14);
    assert!((area("cyl1_cap_top") - cap(0.1)).abs() < 1e-15);
    assert!((area("cyl2_cap_bot") - cap(0.2)).abs() < 1e-15);
}

#[test]
fn written_meshes_load_back_the_same() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("obj_loading");
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = geometry1(SurfaceMode::Groups);
    let path = dir.join("geometry1.obj");
    write_obj(&path, &mesh).unwrap();
    assert_eq!(load_obj(&path, SurfaceMode::Groups).unwrap(), mesh);

    // Interleaved surfaces come back grouped by surface, each surface's
    // patches in their order.
    let mesh = geometry2(4, SurfaceMode::Groups);
    let path = dir.join("geometry2.obj");
    write_obj(&path, &mesh).unwrap();
    let back = load_obj(&path, SurfaceMode::Groups).unwrap();
    assert_eq!(back.surfaces(), mesh.surfaces());
    let of = |m: &Mesh, s: u32| m.patches().iter().filter(|p| p.surface == s).copied().collect::<Vec<_>>();
    for s in 0..mesh.surfaces().len() as u32 {
        assert_eq!(of(&back, s), of(&mesh, s));
    }
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 382, "shared vertices are written once");

    // Names with inner spaces survive; names the loader would change are refused.
    let mut mesh = Mesh::new();
    let s = mesh.add_surface("left wall");
    mesh.add_polygon(s, &[Vec3::ZERO, Vec3::X, Vec3::Y]).unwrap();
    let path = dir.join("spaced.obj");
    write_obj(&path, &mesh).unwrap();
    assert_eq!(load_obj(&path, SurfaceMode::Groups).unwrap(), mesh);
    mesh.add_surface(" padded");
    let err = write_obj(&dir.join("padded.obj"), &mesh).unwrap_err().to_string();
    assert!(err.contains("padded.obj") && err.contains("whitespace"), "{err}");
    assert!(!dir.join("padded.obj").exists());
}
