//! Fuzzing every reader (a proptest-driven stand-in for `cargo fuzz`,
//! which needs a nightly toolchain that CI does not have): each target is
//! fed arbitrary bytes and structure-aware mutations of a valid file
//! (spans deleted, duplicated or swapped, tokens of the format inserted,
//! numbers replaced by extreme values; checkpoints with their checksum
//! fixed up so the decoder goes past it). The property: the reader returns
//! `Ok` or `Err`, never panics. `RADIANT_FUZZ_CASES=N` sets the cases per
//! target (default 64, a few seconds in all); the long runs and what they
//! found are in docs/RELIABILITY.md.
//!
//! Readers still to come (PLY, STL: the `loaders` branch) join with one
//! line each in `text_targets` (or a function beside `gltf_target` for
//! binary formats).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use radiant::geom::Subdivision;
use radiant::radiosity::DiffuseOptics;
use radiant::radiosity::{AdaptiveRefinement, ProgressiveState, RadiosityScene, ShooterKind, StopRule};
use radiant::render::checkpoint::Checkpoint;
use radiant::render::{Film, Position};
use radiant::scene::SurfaceMode;
use std::path::{Path, PathBuf};

fn config() -> Config {
    let cases = std::env::var("RADIANT_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64);
    Config { cases, rng_seed: RngSeed::Fixed(0x0013_f022), failure_persistence: None, ..Config::default() }
}

fn fixture(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(path)
}

/// Values that break naive parsers.
const EXTREMES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "-0",
    "0",
    "-1",
    "4294967295",
    "4294967296",
    "18446744073709551616",
    "1e400",
    "0x10",
    "",
    "9999999999999999999999",
];

/// One change to a text.
#[derive(Clone, Debug)]
enum Mutation {
    Delete { at: f64, len: usize },
    Duplicate { at: f64, len: usize },
    Insert { at: f64, token: usize },
    Number { nth: usize, value: usize },
    SwapLines { a: usize, b: usize },
    Truncate { at: f64 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), 0..64usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (at.clone(), 0..256usize).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (at.clone(), any::<usize>()).prop_map(|(at, token)| Mutation::Insert { at, token }),
        (any::<usize>(), any::<usize>()).prop_map(|(nth, value)| Mutation::Number { nth, value }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        at.prop_map(|at| Mutation::Truncate { at }),
    ]
}

/// The char boundary at fraction `at` of `text`.
fn boundary(text: &str, at: f64) -> usize {
    let mut k = ((text.len() as f64) * at) as usize;
    while k < text.len() && !text.is_char_boundary(k) {
        k += 1;
    }
    k.min(text.len())
}

/// The byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k].is_ascii_digit() {
            let start = k;
            while k < bytes.len() && (bytes[k].is_ascii_alphanumeric() || b".+-".contains(&bytes[k])) {
                k += 1;
            }
            out.push((start, k));
        } else {
            k += 1;
        }
    }
    out
}

fn apply(seed: &str, mutations: &[Mutation], tokens: &[&str]) -> String {
    let mut text = seed.to_string();
    for m in mutations {
        match *m {
            Mutation::Delete { at, len } => {
                let start = boundary(&text, at);
                let end = boundary(&text, ((start + len) as f64 / text.len().max(1) as f64).min(1.0));
                text.replace_range(start..end.max(start), "");
            }
            Mutation::Duplicate { at, len } => {
                let start = boundary(&text, at);
                let end = boundary(&text, ((start + len) as f64 / text.len().max(1) as f64).min(1.0));
                let span = text[start..end.max(start)].to_string();
                text.insert_str(start, &span);
            }
            Mutation::Insert { at, token } => {
                let k = boundary(&text, at);
                let all: Vec<&str> = tokens.iter().chain(EXTREMES).copied().collect();
                text.insert_str(k, all[token % all.len()]);
            }
            Mutation::Number { nth, value } => {
                let found = numbers(&text);
                if !found.is_empty() {
                    let (a, b) = found[nth % found.len()];
                    text.replace_range(a..b, EXTREMES[value % EXTREMES.len()]);
                }
            }
            Mutation::SwapLines { a, b } => {
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let n = lines.len();
                    lines.swap(a % n, b % n);
                    text = lines.join("\n");
                }
            }
            Mutation::Truncate { at } => text.truncate(boundary(&text, at)),
        }
    }
    text
}

/// Runs `parse` on mutations of `seed` and on arbitrary text.
fn fuzz_text(seed: &str, tokens: &[&str], parse: impl Fn(&str)) {
    let inputs = prop_oneof![
        4 => prop::collection::vec(mutation(), 1..8).prop_map(|m| apply(seed, &m, tokens)),
        1 => prop::collection::vec(any::<u8>(), 0..512).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ];
    TestRunner::new(config())
        .run(&inputs, |text| {
            parse(&text);
            Ok(())
        })
        .unwrap();
}

/// A scratch directory for readers that take paths.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const OBJ_TOKENS: &[&str] = &[
    "v ",
    "f ",
    "vn ",
    "vt ",
    "l ",
    "g ",
    "o ",
    "s ",
    "usemtl ",
    "mtllib ",
    "#",
    "/",
    "//",
    "\n",
    " ",
    "\\\n",
    "f 1 2 3\n",
    "f -1 -2 -3\n",
    "f 1/1/1 2/2/2 3/3/3\n",
    "v 1e400 0 0\n",
    "f 1 1 1\n",
    "f 0 0 0\n",
];

#[test]
fn fuzz_obj() {
    let seed = std::fs::read_to_string(fixture("obj_mtl/room.obj")).unwrap();
    fuzz_text(&seed, OBJ_TOKENS, |text| {
        let path = Path::new("fuzz.obj");
        let _ = radiant::scene::parse_obj(text, path, SurfaceMode::Groups);
        let _ = radiant::scene::parse_obj(text, path, SurfaceMode::Faces);
        let _ = radiant::scene::parse_obj_by_material(text, path);
    });
}

/// OBJ + MTL files together (the MTL mutated, read through `mtllib`).
#[test]
fn fuzz_obj_with_mtl() {
    let dir = scratch("mtl");
    std::fs::copy(fixture("obj_mtl/room.obj"), dir.join("room.obj")).unwrap();
    let seed = std::fs::read_to_string(fixture("obj_mtl/room.mtl")).unwrap();
    let tokens = ["newmtl ", "Kd ", "Ks ", "Ke ", "Ni ", "Ns ", "d ", "illum ", "map_Kd ", "\n", " "];
    fuzz_text(&seed, &tokens, |text| {
        std::fs::write(dir.join("room.mtl"), text).unwrap();
        let _ = radiant::scene::load_obj_scene(dir.join("room.obj"), None);
    });
    std::fs::remove_dir_all(&dir).unwrap();
}

const TOML_TOKENS: &[&str] = &[
    "[camera]\n",
    "[[shape]]\n",
    "[[emitter]]\n",
    "[materials.x]\n",
    "type = \"obj\"\n",
    "type = \"box\"\n",
    "=",
    "[",
    "]",
    "{",
    "}",
    "\"",
    ",",
    "\n",
    "width = 0\n",
    "fov = 180\n",
    "flip = true\n",
    "scale = [0, 1, 1]\n",
    "polygons = [[[0, 0, 0]]]\n",
    "file = \"/dev/zero\"\n",
    "material = \"nope\"\n",
];

#[test]
fn fuzz_toml_scene() {
    let seed = radiant::scene::write_scene(&radiant::scene::builtin_scene("cornell-box").unwrap());
    fuzz_text(&seed, TOML_TOKENS, |text| {
        let _ = radiant::scene::parse_scene(text, Path::new("fuzz/scene.toml"));
    });
}

#[test]
fn fuzz_heat_case() {
    let seed = std::fs::read_to_string(fixture("../../../radiant-cli/tests/fixtures/box.toml")).unwrap();
    let tokens = [
        "[[surface]]\n",
        "[defaults]\n",
        "emissivity = ",
        "temperature = ",
        "heat_flux = ",
        "bands = [1, 2]\n",
        "[0.5, 0.5]",
        "name = \"hot\"\n",
        "require_closed = true\n",
        "closure_tolerance = ",
        "=",
        "\n",
    ];
    let mesh =
        radiant::scene::load_obj(fixture("../../../radiant-cli/tests/fixtures/box.obj"), SurfaceMode::Groups)
            .unwrap();
    fuzz_text(&seed, &tokens, |text| {
        if let Ok(case) = radiant::heat::HeatCase::parse(text, Path::new("fuzz/case.toml")) {
            let _ = case.problem(&mesh);
        }
    });
}

#[test]
fn fuzz_mitsuba_xml() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/reference/cornell-box-mitsuba/cornell_box_mitsuba.xml");
    let seed = std::fs::read_to_string(path).unwrap();
    let tokens = [
        "<shape type=\"rectangle\">",
        "<shape type=\"sphere\">",
        "<shape type=\"obj\">",
        "</shape>",
        "<bsdf type=\"diffuse\">",
        "</bsdf>",
        "<ref id=\"",
        "<float name=\"fov\" value=\"",
        "<integer name=\"width\" value=\"",
        "\"/>",
        "<",
        ">",
        "/>",
        "&amp;",
        "&#0;",
        "version=\"3.0.0\"",
        "$x",
        "<default name=\"x\" value=\"1\"/>",
        "<transform name=\"to_world\">",
        "</transform>",
        "<matrix value=\"",
        "<scale value=\"0\"/>",
        "<rgb name=\"reflectance\" value=\"",
    ];
    fuzz_text(&seed, &tokens, |text| {
        let _ = radiant::scene::parse_mitsuba(text, Path::new("fuzz/scene.xml"));
    });
}

/// A change to a JSON document.
fn mutate_json(value: &mut serde_json::Value, path: &[usize], replacement: usize) {
    let extremes = [
        serde_json::json!(-1),
        serde_json::json!(7),
        serde_json::json!(4294967295u64),
        serde_json::json!(1e300),
        serde_json::json!("x"),
        serde_json::Value::Null,
        serde_json::json!([]),
        serde_json::json!({}),
        serde_json::json!("MAT4"),
        serde_json::json!("data:application/octet-stream;base64,AAAA"),
        serde_json::json!("../../../../../../etc/hostname"),
    ];
    let Some((&k, rest)) = path.split_first() else {
        *value = extremes[replacement % extremes.len()].clone();
        return;
    };
    match value {
        serde_json::Value::Array(items) if !items.is_empty() => {
            let n = items.len();
            mutate_json(&mut items[k % n], rest, replacement);
        }
        serde_json::Value::Object(map) if !map.is_empty() => {
            let key = map.keys().nth(k % map.len()).cloned().unwrap_or_default();
            match map.get_mut(&key) {
                Some(_) if k % 7 == 0 => drop(map.remove(&key)),
                Some(child) => mutate_json(child, rest, replacement),
                None => {}
            }
        }
        _ => *value = extremes[replacement % extremes.len()].clone(),
    }
}

#[test]
fn fuzz_gltf() {
    let dir = scratch("gltf");
    std::fs::copy(fixture("gltf/scene.bin"), dir.join("scene.bin")).unwrap();
    let seed: serde_json::Value =
        serde_json::from_slice(&std::fs::read(fixture("gltf/scene.gltf")).unwrap()).unwrap();
    let glb = std::fs::read(fixture("gltf/scene.glb")).unwrap();
    let edits = prop::collection::vec((prop::collection::vec(any::<usize>(), 1..6), any::<usize>()), 1..5);
    let inputs = prop_oneof![
        3 => edits.prop_map(move |edits| {
            let mut doc = seed.clone();
            edits.iter().for_each(|(path, r)| mutate_json(&mut doc, path, *r));
            doc.to_string().into_bytes()
        }),
        1 => prop::collection::vec((any::<usize>(), any::<u8>()), 1..16).prop_map(move |flips| {
            let mut bytes = glb.clone();
            let n = bytes.len();
            flips.iter().for_each(|(k, b)| bytes[k % n] = *b);
            bytes
        }),
        1 => prop::collection::vec(any::<u8>(), 0..512),
    ];
    let file = dir.join("fuzz.gltf");
    TestRunner::new(config())
        .run(&inputs, |bytes| {
            std::fs::write(&file, &bytes).unwrap();
            let _ = radiant::scene::load_gltf(&file);
            Ok(())
        })
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Changes to a binary file: bytes overwritten, little-endian u64 fields
/// set to extreme values, the file cut; then the trailing CRC-32 is made
/// to match again (with `fix_crc`), so the decoder reads past it.
fn mutate_binary(bytes: &[u8], edits: &[(usize, u8, bool)], cut: Option<usize>, fix_crc: bool) -> Vec<u8> {
    let mut out = bytes.to_vec();
    if out.len() > 4 {
        out.truncate(out.len() - 4);
    }
    let n = out.len().max(1);
    for &(k, value, wide) in edits {
        let at = k % n;
        if wide && at + 8 <= out.len() {
            let big = [u64::MAX, 1 << 40, f64::INFINITY.to_bits(), f64::NAN.to_bits(), 0][value as usize % 5];
            out[at..at + 8].copy_from_slice(&big.to_le_bytes());
        } else if at < out.len() {
            out[at] = value;
        }
    }
    if let Some(c) = cut {
        out.truncate(c % (out.len() + 1));
    }
    let crc = if fix_crc { crc32fast::hash(&out) } else { 0 };
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

fn binary_inputs(valid: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let edit = (any::<usize>(), any::<u8>(), any::<bool>());
    prop_oneof![
        4 => (prop::collection::vec(edit, 0..6), prop::option::weighted(0.2, any::<usize>()), any::<bool>())
            .prop_map(move |(edits, cut, fix)| mutate_binary(&valid, &edits, cut, fix)),
        1 => prop::collection::vec(any::<u8>(), 0..256),
    ]
}

#[test]
fn fuzz_radiosity_checkpoint() {
    let scene = radiant::scene::builtin_scene("cornell-box").unwrap();
    let optics = DiffuseOptics::of(&scene);
    let patches = scene.mesh().subdivided(Subdivision::default());
    let system =
        RadiosityScene::new(patches, Subdivision::default(), &optics.reflectance, &optics.emission).unwrap();
    let options = radiant::formfactor::hemicube::HemicubeOptions {
        resolution: 16,
        ..radiant::formfactor::hemicube::HemicubeOptions::default()
    };
    let mut prr = AdaptiveRefinement::new(system.clone(), ShooterKind::Hemicube(options), None);
    let rule = StopRule { max_shots: Some(3), ..StopRule::default() };
    prr.run(&rule, |_, _, _| radiant::progress::Flow::Continue).unwrap();
    let valid = prr.state().to_bytes(prr.scene());
    assert!(ProgressiveState::from_bytes(&valid, &system).is_ok());
    TestRunner::new(config())
        .run(&binary_inputs(valid), |bytes| {
            let _ = ProgressiveState::from_bytes(&bytes, &system);
            Ok(())
        })
        .unwrap();
}

#[test]
fn fuzz_render_checkpoint() {
    let mut film = Film::new(5, 3, &["final", "extra"]);
    for (k, p) in film.layer_mut("final").unwrap().pixels_mut().iter_mut().enumerate() {
        p.add(radiant::material::Rgb::splat(k as f64));
    }
    let position = Position {
        pass: 1,
        prepared: true,
        waves: 2,
        wave_size: 4,
        bands_done: 1,
        elapsed: std::time::Duration::from_millis(5),
        ..Position::default()
    };
    let valid = Checkpoint::encode(7, "path seed 0", &film, position);
    assert!(Checkpoint::decode(&valid).is_ok());
    TestRunner::new(config())
        .run(&binary_inputs(valid), |bytes| {
            let _ = Checkpoint::decode(&bytes);
            Ok(())
        })
        .unwrap();
}
