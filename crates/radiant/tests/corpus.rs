//! The scene-file corpus (`tests/corpus/`): it is exactly what its
//! generator writes, the room reads the same from every mesh format, and
//! each scene loads with the warnings its features call for.
//!
//! `RADIANT_WRITE_CORPUS=1 cargo test --release -p radiant --test corpus`
//! rewrites the corpus after a change to the generator.

#[path = "corpus/generate.rs"]
mod generate;

use radiant::geom::{Mesh, Vec3};
use radiant::render::Filter;
use radiant::scene::{self, Format, LoadOptions, SurfaceMode};
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/corpus")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files(&path));
        } else if path.file_name().is_some_and(|n| n != "README.md") {
            out.push(path);
        }
    }
    out.sort();
    out
}

#[test]
fn the_corpus_is_what_its_generator_writes() {
    if std::env::var_os("RADIANT_WRITE_CORPUS").is_some() {
        generate::write_corpus(&corpus()).unwrap();
    }
    let fresh = Path::new(env!("CARGO_TARGET_TMPDIR")).join("corpus");
    let _ = std::fs::remove_dir_all(&fresh);
    generate::write_corpus(&fresh).unwrap();
    let rel = |root: &Path| -> Vec<PathBuf> {
        files(root).into_iter().map(|p| p.strip_prefix(root).unwrap().to_path_buf()).collect()
    };
    assert_eq!(rel(&corpus()), rel(&fresh), "the committed corpus and the generator's differ in files");
    for name in rel(&fresh) {
        let (a, b) =
            (std::fs::read(corpus().join(&name)).unwrap(), std::fs::read(fresh.join(&name)).unwrap());
        assert!(a == b, "{} differs from the generator's output", name.display());
    }
}

/// Total area and area-weighted normal of a mesh.
fn measures(mesh: &Mesh) -> (f64, Vec3) {
    let area = mesh.surfaces().iter().map(|s| s.area).sum();
    (area, mesh.patches().iter().map(|p| p.area * p.normal).sum())
}

/// OBJ, PLY (ASCII, both binary orders), STL (ASCII, binary) and the
/// room mesh of the `serialized` file hold one room: the same area and the
/// same area-weighted normal (to f32 rounding for the binary formats).
#[test]
fn the_room_reads_the_same_in_every_mesh_format() {
    let options = LoadOptions::default();
    let (area, normal) =
        measures(&scene::load_mesh(&corpus().join("room.obj"), SurfaceMode::Groups, &options).unwrap().mesh);
    let names = ["room_ascii.ply", "room_le.ply", "room_be.ply", "room_ascii.stl", "room_binary.stl"];
    for name in
        names.iter().map(|n| corpus().join(n)).chain([corpus().join("mitsuba/meshes/meshes.serialized")])
    {
        let loaded = scene::load_mesh(&name, SurfaceMode::Groups, &options).unwrap();
        let mut mesh = loaded.mesh;
        if loaded.format == Format::Serialized {
            // The file's second mesh is a cube: keep the room's surface.
            let mut room = Mesh::new();
            let s = room.add_surface("room");
            mesh.patches()
                .iter()
                .filter(|p| p.surface == 0)
                .for_each(|p| room.add_polygon(s, p.polygon.vertices()).unwrap());
            mesh = room;
        }
        let (a, n) = measures(&mesh);
        assert!((a - area).abs() < 1e-6 * area, "{}: area {a} vs {area}", name.display());
        assert!(n.distance(normal) < 1e-6, "{}: {n} vs {normal}", name.display());
    }
    let stl = scene::load_mesh(&corpus().join("room_ascii.stl"), SurfaceMode::Groups, &options).unwrap();
    let groups: Vec<&str> = stl.mesh.surfaces().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(groups, ["floor", "ceiling", "back", "left", "right", "light", "rug", "box"]);
}

fn load(name: &str) -> scene::LoadedScene {
    scene::load(&corpus().join(name), &LoadOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn warned(loaded: &scene::LoadedScene, what: &[&str]) {
    let all = loaded.warnings.join("\n");
    for w in what {
        assert!(all.contains(w), "expected a warning with {w:?} in:\n{all}");
    }
}

#[test]
fn obj_scenes_split_faces_and_survive_a_missing_mtl() {
    let room = load("room.obj");
    warned(&room, &["1 face is not planar (up to", "line ", "1 non-convex face triangulated"]);
    assert_eq!(room.scene.emitters().len(), 1);
    let missing = load("room_missing_mtl.obj");
    warned(&missing, &["absent.mtl", "grey"]);
    assert!(missing.scene.emitters().is_empty());
}

#[test]
fn mitsuba_scenes_use_every_feature() {
    let s = load("mitsuba/scene.xml");
    let expected = ["spot falloff", "twosided", "not planar", "non-convex"];
    assert!(s.warnings.iter().all(|w| expected.iter().any(|e| w.contains(e))), "{:?}", s.warnings);
    warned(&s, &["shape wedge at ", "fragments/room.xml:"]);
    assert_eq!(
        (s.hints.spp, s.hints.max_depth, s.hints.filter),
        (Some(16), Some(8), Some(Filter::Tent { radius: 1.0 }))
    );
    let names: Vec<&str> = s.scene.mesh().surfaces().iter().map(|x| x.name.as_str()).collect();
    for name in ["room", "room_ply_copy", "wedge", "lamp", "pedestal", "shape9", "shape10"] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    assert_eq!(s.scene.emitters().len(), 3, "lamp, point, spot");
    // `$wall` reached the included material the room refers to by alias.
    assert_eq!(s.scene.material_of(0).name, "white");
    let lens = load("mitsuba/thinlens_crop.xml");
    let camera = lens.scene.camera();
    assert_eq!((camera.width(), camera.height(), camera.full_size()), (32, 32, (64, 48)));
    assert!(camera.lens().is_some_and(|l| l.aperture_radius == 0.02 && l.focus_distance == 1.9));
    assert_eq!(lens.hints.filter, Some(Filter::Mitchell { b: 1.0 / 3.0, c: 1.0 / 3.0 }));
    let legacy = load("mitsuba/legacy.xml");
    assert_eq!((legacy.hints.spp, legacy.hints.max_depth), (Some(8), Some(6)));
    assert_eq!(legacy.scene.material_of(0).material.split().weak, radiant::material::Rgb::splat(0.6));
    let unsupported = load("mitsuba/unsupported.xml");
    warned(&unsupported, &["\"linearcurve\"", "\"hair\"", "\"projector\"", "<medium>"]);
    let strict = LoadOptions { strict: true, ..LoadOptions::default() };
    let e = scene::load(&corpus().join("mitsuba/unsupported.xml"), &strict).unwrap_err().to_string();
    assert!(e.contains("unsupported.xml:18:") && e.contains("--strict"), "{e}");
    let defined = LoadOptions { defines: vec![("spp".into(), "3".into())], ..LoadOptions::default() };
    assert_eq!(scene::load(&corpus().join("mitsuba/scene.xml"), &defined).unwrap().hints.spp, Some(3));
}

#[test]
fn toml_scenes_take_any_mesh_format() {
    // PLY and binary STL have no groups (one part), ASCII STL's solids are 8.
    for (name, parts) in [
        ("room_ascii_ply.toml", 1),
        ("room_le_ply.toml", 1),
        ("room_be_ply.toml", 1),
        ("room_ascii_stl.toml", 8),
        ("room_binary_stl.toml", 1),
    ] {
        let s = load(name);
        assert_eq!(s.scene.mesh().surfaces().len(), parts + 1, "{name}: the room's parts and the lamp");
        assert_eq!(s.scene.emitters().len(), 1);
    }
}
