//! glTF 2.0 scenes written by other tools (trimesh + pygltflib, see
//! fixtures/gltf/make_fixtures.py), checked against the values the
//! generator computed: triangle counts, vertex positions through a node
//! hierarchy of a matrix and a TRS node, base colours (factors and a
//! texture), emitter radiance, punctual lights and the camera; and broken
//! files, which must give an error naming the file, never a panic.
//!
//! Positions, colours and angles are stored as f32 in glTF, so values are
//! compared to a relative 1e-6 (f32's epsilon is 1.2e-7; a few products of
//! f32-rounded factors stay well inside 1e-6).

use radiant::geom::Vec3;
use radiant::material::{Material, Rgb};
use radiant::scene::{Emitter, GltfScene, LUMENS_PER_WATT, Scene, load_gltf};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/gltf").join(name)
}

fn expected() -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture("expected.json")).unwrap()).unwrap()
}

fn load(name: &str) -> GltfScene {
    load_gltf(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs().max(1.0)
}

fn vec3(v: &Value) -> Vec3 {
    let c: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    Vec3::new(c[0], c[1], c[2])
}

fn rgb(v: &Value) -> Rgb {
    let c = vec3(v);
    Rgb::new(c.x, c.y, c.z)
}

fn close_rgb(a: Rgb, b: Rgb) -> bool {
    a.to_array().iter().zip(b.to_array()).all(|(x, y)| close(*x, y))
}

/// The surfaces (ids) placed by the node named `node`.
fn surfaces_of(scene: &Scene, node: &str) -> Vec<u32> {
    let prefix = format!("{node}/");
    let surfaces = scene.mesh().surfaces().iter().enumerate();
    surfaces.filter(|(_, s)| s.name.starts_with(&prefix)).map(|(k, _)| k as u32).collect()
}

fn patches_of<'a>(scene: &'a Scene, node: &str) -> impl Iterator<Item = &'a radiant::geom::Patch> {
    let ids = surfaces_of(scene, node);
    scene.mesh().patches().iter().filter(move |p| ids.contains(&p.surface))
}

#[test]
fn glb_external_and_embedded_buffers_load_the_same_scene() {
    let glb = load("scene.glb").scene;
    assert_eq!(load("scene.gltf").scene, glb);
    assert_eq!(load("scene_embedded.gltf").scene, glb);
}

#[test]
fn triangle_counts_per_node() {
    let scene = load("scene.glb").scene;
    let want = expected();
    for (node, count) in want["triangles"].as_object().unwrap() {
        assert_eq!(patches_of(&scene, node).count() as u64, count.as_u64().unwrap(), "{node}");
    }
    assert_eq!(scene.mesh().patches().len(), 30);
}

/// The cube's mesh node has a matrix (scale 0.5, lift 0.25); its parent a
/// TRS (90 degrees about +y, y scaled by 2, moved): every loaded vertex is
/// one of the generator's eight world corners, and every corner is used.
#[test]
fn cube_vertices_follow_the_matrix_and_trs_node_hierarchy() {
    let scene = load("scene.glb").scene;
    let corners: Vec<Vec3> = expected()["cube_corners"].as_array().unwrap().iter().map(vec3).collect();
    let mut used = vec![false; corners.len()];
    for v in patches_of(&scene, "cube").flat_map(|p| p.polygon.vertices().to_vec()) {
        let k = corners
            .iter()
            .position(|c| (v - *c).length() < 1e-6)
            .unwrap_or_else(|| panic!("{v} is no corner"));
        used[k] = true;
    }
    assert!(used.iter().all(|u| *u), "all eight corners appear");
}

/// Front sides: the cube's faces point out of it, the inverted room's
/// into it; then a mirroring parent (negative x scale) must not turn the
/// cube inside out (glTF reverses the winding of mirrored nodes).
#[test]
fn faces_keep_their_front_side_even_under_a_mirroring_node() {
    let check = |scene: &Scene| {
        let centre = |node| {
            let ps: Vec<_> = patches_of(scene, node).map(|p| p.centroid).collect();
            ps.iter().copied().sum::<Vec3>() / ps.len() as f64
        };
        let (cube, room) = (centre("cube"), centre("room"));
        assert!(patches_of(scene, "cube").all(|p| p.normal.dot(p.centroid - cube) > 0.0), "cube faces out");
        assert!(patches_of(scene, "room").all(|p| p.normal.dot(room - p.centroid) > 0.0), "room faces in");
    };
    check(&load("scene.glb").scene);
    let dir = scratch("mirrored");
    let mut json = gltf_json();
    // The cube (centred on its mesh origin) gets its positions as NORMAL:
    // mapped by the inverse transpose of any node transform M, the normal
    // n' = M^-T n keeps n'.(M p - M 0) = n.p > 0 on every face (checked
    // below, through the mirror).
    let cube = json["meshes"].as_array_mut().unwrap().iter_mut().find(|m| m["name"] == "cube").unwrap();
    let position = cube["primitives"][0]["attributes"]["POSITION"].clone();
    cube["primitives"][0]["attributes"]["NORMAL"] = position;
    let parent =
        json["nodes"].as_array_mut().unwrap().iter_mut().find(|n| n["name"] == "cube_parent").unwrap();
    parent["scale"] = serde_json::json!([-1.0, 2.0, 1.0]);
    let path = write_gltf(&dir, &json, true);
    let scene = load_gltf(&path).unwrap().scene;
    check(&scene);
    let ids = surfaces_of(&scene, "cube");
    let cubes: Vec<_> =
        scene.mesh().patches().iter().enumerate().filter(|(_, p)| ids.contains(&p.surface)).collect();
    let centre = cubes.iter().map(|(_, p)| p.centroid).sum::<Vec3>() / cubes.len() as f64;
    for (k, p) in cubes {
        let normals = scene.vertex_attributes().normals(k).expect("NORMAL gives shading normals");
        for n in &normals[..3] {
            assert!(
                (n.length() - 1.0).abs() < 1e-12 && n.dot(p.centroid - centre) > 0.0,
                "{n} at {}",
                p.centroid
            );
        }
    }
    let room = surfaces_of(&scene, "room");
    let mut room_patches =
        scene.mesh().patches().iter().enumerate().filter(|(_, p)| room.contains(&p.surface));
    assert!(
        room_patches.all(|(k, _)| scene.vertex_attributes().normals(k).is_none()),
        "the room has no NORMAL"
    );
}

fn material_named<'a>(scene: &'a Scene, node: &str) -> Vec<&'a Material> {
    surfaces_of(scene, node).into_iter().map(|s| &scene.material_of(s).material).collect()
}

#[test]
fn base_colours_from_factors_and_the_texture() {
    let scene = load("scene.glb").scene;
    let want = expected();
    for node in ["room", "cube"] {
        let albedo = rgb(&want["albedo"][node]);
        match material_named(&scene, node)[..] {
            [Material::Lambertian(m)] => {
                assert!(close_rgb(m.reflectance, albedo), "{node}: {m:?} vs {albedo:?}")
            }
            ref other => panic!("{node}: {other:?}"),
        }
    }
    match material_named(&scene, "mirror")[..] {
        [Material::Mirror(m)] => assert!(close_rgb(m.reflectance, rgb(&want["albedo"]["mirror"]))),
        ref other => panic!("metallic 1, roughness 0 should be a mirror: {other:?}"),
    }
    // The tile is one surface whose texture is looked up at each hit: at
    // the texel holding each triangle's uv centroid (its uvs from the
    // file), the two sRGB texels the generator found there.
    let [tile] = surfaces_of(&scene, "tile")[..] else { panic!("one tile surface") };
    let textured = &scene.material_of(tile).material;
    assert!(textured.is_textured(), "{textured:?}");
    let mut colours = Vec::new();
    for (k, p) in scene.mesh().patches().iter().enumerate().filter(|(_, p)| p.surface == tile) {
        let uv = scene.vertex_attributes().uvs(k).expect("the tile has uvs");
        let n = p.polygon.vertices().len() as f64;
        let centroid = [0, 1].map(|i| uv[..p.polygon.vertices().len()].iter().map(|c| c[i]).sum::<f64>() / n);
        // The centre of the 2 x 2 texture's texel holding it.
        let centre = centroid.map(|c| ((c * 2.0).floor().clamp(0.0, 1.0) + 0.5) / 2.0);
        match textured.at(centre).into_owned() {
            Material::Lambertian(l) => colours.push(l.reflectance),
            other => panic!("tile: {other:?}"),
        }
    }
    colours.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
    let want_tile: Vec<Rgb> = want["tile_albedo"].as_array().unwrap().iter().map(rgb).collect();
    assert_eq!(colours.len(), 2);
    assert!(colours.iter().zip(&want_tile).all(|(a, b)| close_rgb(*a, *b)), "{colours:?} vs {want_tile:?}");
}

/// emissive (1, 0.9, 0.8) x strength 1000 cd/m² / 683 lm/W.
#[test]
fn emissive_strength_gives_the_lamp_radiance() {
    let scene = load("scene.glb").scene;
    let lamp = surfaces_of(&scene, "lamp");
    let areas: Vec<_> = scene.emitters().iter().filter(|e| matches!(e, Emitter::Area { .. })).collect();
    match areas[..] {
        [Emitter::Area { surface, radiance, .. }] => {
            assert_eq!(vec![*surface], lamp);
            assert!(close_rgb(*radiance, rgb(&expected()["lamp_radiance"])), "{radiance:?}");
        }
        ref other => panic!("one area emitter expected: {other:?}"),
    }
}

#[test]
fn point_and_spot_lights_in_watts_per_steradian_and_directional_in_watts_per_square_metre() {
    let GltfScene { scene, .. } = load("scene.glb");
    let want = expected();
    let (point, spot) = (&want["point"], &want["spot"]);
    let lights: Vec<_> = scene.emitters().iter().filter(|e| !matches!(e, Emitter::Area { .. })).collect();
    let [
        Emitter::Point { position, intensity },
        Emitter::Spot { position: p, direction, intensity: i, cone_angle_deg, falloff_start_deg },
        Emitter::Directional { direction: sun, irradiance },
    ] = lights[..]
    else {
        panic!("a point, a spot and a directional light expected: {lights:?}");
    };
    // The sun node has no transform: light along -z, 3 lux / 683 lm/W.
    assert!((*sun - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
    assert!(close_rgb(*irradiance, Rgb::splat(3.0 / LUMENS_PER_WATT)), "{irradiance:?}");
    assert!((*position - vec3(&point["position"])).length() < 1e-6);
    assert!(close_rgb(*intensity, rgb(&point["intensity"])), "{intensity:?}");
    assert!((*p - vec3(&spot["position"])).length() < 1e-6);
    assert!((*direction - vec3(&spot["direction"])).length() < 1e-6, "{direction}");
    assert!(close_rgb(*i, rgb(&spot["intensity"])));
    assert!(close(*cone_angle_deg, spot["cone_angle_deg"].as_f64().unwrap()));
    assert!(close(*falloff_start_deg, spot["falloff_start_deg"].as_f64().unwrap()));
}

#[test]
fn first_camera_gives_eye_direction_fov_and_aspect() {
    let scene = load("scene.glb").scene;
    let (c, want) = (scene.camera(), &expected()["camera"]);
    assert!((c.eye() - vec3(&want["eye"])).length() < 1e-6);
    assert!((c.target() - vec3(&want["target"])).length() < 1e-6);
    assert!(close(c.fov_deg(), want["fov_deg"].as_f64().unwrap()), "{}", c.fov_deg());
    assert_eq!(
        (c.width() as u64, c.height() as u64),
        (want["width"].as_u64().unwrap(), want["height"].as_u64().unwrap())
    );
}

// ---- broken files ------------------------------------------------------

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("radiant-gltf-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn gltf_json() -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture("scene.gltf")).unwrap()).unwrap()
}

/// Writes `json` as s.gltf in `dir`, with the fixture's buffer beside it
/// when `with_buffer`.
fn write_gltf(dir: &Path, json: &Value, with_buffer: bool) -> PathBuf {
    if with_buffer {
        std::fs::copy(fixture("scene.bin"), dir.join("scene.bin")).unwrap();
    }
    let path = dir.join("s.gltf");
    std::fs::write(&path, serde_json::to_string(json).unwrap()).unwrap();
    path
}

fn error_of(path: &Path) -> String {
    let message = load_gltf(path).expect_err("broken input").to_string();
    assert!(message.starts_with(&path.display().to_string()), "names the file: {message}");
    message
}

#[test]
fn truncated_glb_is_an_error_naming_the_file() {
    let dir = scratch("truncated");
    let bytes = std::fs::read(fixture("scene.glb")).unwrap();
    for cut in [0, 11, 20, bytes.len() / 2, bytes.len() - 1] {
        let path = dir.join("t.glb");
        std::fs::write(&path, &bytes[..cut]).unwrap();
        error_of(&path);
    }
}

#[test]
fn missing_buffer_names_the_buffer() {
    let dir = scratch("missing-buffer");
    let message = error_of(&write_gltf(&dir, &gltf_json(), false));
    assert!(message.contains("buffer 0"), "{message}");
}

#[test]
fn short_buffer_and_bad_uri_are_errors() {
    let dir = scratch("short-buffer");
    let mut json = gltf_json();
    json["buffers"][0]["byteLength"] = serde_json::json!(100_000);
    assert!(
        error_of(&write_gltf(&dir, &json, true))
            .contains("buffer 0: 760 bytes, but the file declares 100000")
    );
    json["buffers"][0]["uri"] = serde_json::json!("%FF%FE.bin");
    assert!(error_of(&write_gltf(&dir, &json, true)).contains("UTF-8"));
}

#[test]
fn lines_primitive_is_an_error_naming_mesh_primitive_and_mode() {
    let dir = scratch("lines");
    let mut json = gltf_json();
    json["meshes"][1]["primitives"][0]["mode"] = serde_json::json!(1);
    let message = error_of(&write_gltf(&dir, &json, true));
    assert!(message.contains("mesh 1 primitive 0: mode Lines is not supported"), "{message}");
}

#[test]
fn index_beyond_the_vertices_is_an_error_not_a_panic() {
    let dir = scratch("index");
    let mut json = gltf_json();
    // Point the cube's indices at the room's positions accessor's count
    // by shrinking its own positions accessor to 2 vertices.
    let positions = json["meshes"][1]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize;
    json["accessors"][positions]["count"] = serde_json::json!(2);
    let message = error_of(&write_gltf(&dir, &json, true));
    assert!(
        message.contains("mesh 1 primitive 0: index") && message.contains("beyond the 2 vertices"),
        "{message}"
    );
}

#[test]
fn spot_cone_beyond_ninety_degrees_names_the_light() {
    let dir = scratch("spot");
    let mut json = gltf_json();
    json["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["outerConeAngle"] = serde_json::json!(2.0);
    json["extensions"]["KHR_lights_punctual"]["lights"][1]["spot"]["innerConeAngle"] = serde_json::json!(1.8);
    let message = error_of(&write_gltf(&dir, &json, true));
    assert!(message.contains("light 1 (node 7): cone angle must be in (0, 90] degrees"), "{message}");
}

/// Found by `tests/fuzz_readers.rs` (20,000 cases): the gltf crate panics
/// on a material's texture image with neither a uri nor a bufferView; it
/// is an error naming the image.
#[test]
fn fuzz_found_image_without_source_is_an_error_not_a_panic() {
    let mut doc: Value =
        serde_json::from_slice(&std::fs::read(fixture("scene_embedded.gltf")).unwrap()).unwrap();
    doc["images"] = serde_json::json!([{}]);
    doc["textures"] = serde_json::json!([{"source": 0}]);
    doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({"index": 0});
    let dir = std::env::temp_dir().join(format!("radiant-gltf-nosource-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("nosource.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let err = load_gltf(&path).unwrap_err().to_string();
    assert!(err.contains("image 0 has neither a uri nor a bufferView"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- normal maps -------------------------------------------------------

/// Writes a glTF file (ours, generated here) of the square `[-1, 1]^2` at
/// `z = 0` facing `+z`, with glTF's uv convention (`v = 0` at the image's
/// top: `u = (x + 1) / 2`, `v = (1 - y) / 2`) and a normal texture of one
/// colour `texel` (8-bit PNG) with `scale`; returns its path.
fn write_normal_mapped_quad(dir: &Path, texel: [u8; 3], scale: f64) -> PathBuf {
    let corners = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let mut bin = Vec::new();
    for (x, y) in corners {
        bin.extend([x, y, 0.0].iter().flat_map(|c| c.to_le_bytes()));
    }
    for _ in corners {
        bin.extend([0.0f32, 0.0, 1.0].iter().flat_map(|c| c.to_le_bytes()));
    }
    for (x, y) in corners {
        bin.extend([0.5 * (x + 1.0), 0.5 * (1.0 - y)].iter().flat_map(|c| c.to_le_bytes()));
    }
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    image::RgbImage::from_pixel(2, 2, image::Rgb(texel)).save(dir.join("normal.png")).unwrap();
    let view = |offset: usize, length: usize| serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": length});
    let accessor = |view: usize, kind: &str, component: u32, count: usize| serde_json::json!({"bufferView": view, "type": kind, "componentType": component, "count": count});
    let mut position = accessor(0, "VEC3", 5126, 4);
    position["min"] = serde_json::json!([-1.0, -1.0, 0.0]);
    position["max"] = serde_json::json!([1.0, 1.0, 0.0]);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "quad"}],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
            "indices": 3,
            "material": 0
        }]}],
        "materials": [{
            "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "normalTexture": {"index": 0, "scale": scale}
        }],
        "textures": [{"source": 0}],
        "images": [{"uri": "normal.png"}],
        "accessors": [position, accessor(1, "VEC3", 5126, 4), accessor(2, "VEC2", 5126, 4), accessor(3, "SCALAR", 5123, 6)],
        "bufferViews": [view(0, 48), view(48, 48), view(96, 32), view(128, 12)],
        "buffers": [{"uri": "quad.bin", "byteLength": bin.len()}]
    });
    let path = dir.join("quad.gltf");
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    path
}

/// The normal texture is read as linear data (128/255 stays 0.502, not
/// sRGB-decoded to 0.216), with its scale, and tilts the shading normal
/// of the render scene the way the spec's convention says: red towards
/// `+u` (here `+x`), green towards image up, which is `+y` for this
/// layout (decreasing `v`).
#[test]
fn normal_texture_tilts_shading_normals_in_the_spec_convention() {
    use radiant::render::RenderScene;
    let dir = scratch("normal-map");
    let encode = |x: f64| (255.0 * 0.5 * (x + 1.0)).round() as u8;
    let a = 0.5f64;
    for (texel, scale, expected) in [
        ([128, 128, 255], 1.0, Vec3::Z),
        ([encode(a.sin()), 128, encode(a.cos())], 1.0, Vec3::new(a.sin(), 0.0, a.cos())),
        ([128, encode(a.sin()), encode(a.cos())], 1.0, Vec3::new(0.0, a.sin(), a.cos())),
        ([128, encode(a.sin()), encode(a.cos())], 2.0, Vec3::new(0.0, 2.0 * a.sin(), a.cos()).normalize()),
    ] {
        let scene = load_gltf(write_normal_mapped_quad(&dir, texel, scale)).unwrap().scene;
        let map = scene.materials()[0].material.normal_map().expect("a normal map");
        assert_eq!(map.scale, scale);
        let decoded = map.texture.eval([0.5, 0.5]);
        assert!((decoded.r - f64::from(texel[0]) / 255.0).abs() < 1e-6, "linear, not sRGB: {decoded:?}");
        let rs = RenderScene::new(&scene);
        for t in 0..2 {
            let (frame, _) = rs.shading(t, [0.3, 0.3]);
            // 8-bit texels: the encoded angle is off by up to ~1/255.
            assert!(frame.n.distance(expected) < 1e-2, "texel {texel:?}: {} vs {expected}", frame.n);
        }
    }
}
