//! The built-in rooms of the multi-pass paper: each builds, and the
//! Mitsuba 3 XML files in `examples/pmm/` are exactly what the recipes
//! write. The files whose shapes the Mitsuba reader takes today load into
//! the same scene (same emitters, the same area per material); rooms with
//! cylinders wait for the reader's `cylinder` shape ([`NEEDS_CYLINDER`]).

use radiant::scene::{PMM_ROOMS, Scene, builtin_scene, parse_mitsuba, pmm_recipe};
use std::path::Path;

/// Rooms whose XML needs the Mitsuba reader's `cylinder` shape.
const NEEDS_CYLINDER: &[&str] = &["pmm-room", "pmm-spot-wall"];

fn example(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/pmm").join(format!("{name}.xml"))
}

/// Total area per material name, sorted.
fn areas(scene: &Scene) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for (s, surface) in scene.mesh().surfaces().iter().enumerate() {
        let name = scene.material_of(s as u32).name.clone();
        match out.iter_mut().find(|(n, _)| *n == name) {
            Some((_, a)) => *a += surface.area,
            None => out.push((name, surface.area)),
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn every_room_builds_and_its_xml_is_the_recipes() {
    for name in PMM_ROOMS {
        let scene = builtin_scene(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!scene.emitters().is_empty(), "{name} has lights");
        let recipe = pmm_recipe(name).unwrap();
        let written = std::fs::read_to_string(example(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            written,
            recipe.mitsuba_xml(64),
            "examples/pmm/{name}.xml is stale: rewrite it with radiant render --builtin {name} --write-mitsuba"
        );
        assert_eq!(recipe.needs_cylinders(), NEEDS_CYLINDER.contains(name), "{name}");
    }
}

#[test]
fn the_readable_xml_files_load_into_the_same_rooms() {
    for name in PMM_ROOMS.iter().filter(|n| !NEEDS_CYLINDER.contains(n)) {
        let path = example(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let loaded = parse_mitsuba(&text, &path).unwrap_or_else(|e| panic!("{name}: {e}")).scene;
        let built = builtin_scene(name).unwrap();
        assert_eq!(loaded.emitters().len(), built.emitters().len(), "{name}");
        let (a, b) = (areas(&loaded), areas(&built));
        assert_eq!(a.len(), b.len(), "{name}: {a:?} vs {b:?}");
        for ((na, aa), (nb, ab)) in a.iter().zip(&b) {
            assert!(na == nb && (aa - ab).abs() < 1e-6 * ab.max(1.0), "{name}: {na} {aa} vs {nb} {ab}");
        }
        assert_eq!(loaded.camera().width(), built.camera().width());
    }
}
