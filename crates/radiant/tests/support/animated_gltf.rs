//! Writes the animated glTF scene of the glTF animation tests: a floor, an
//! emissive ceiling and a square card under a keyed rig node, with a point
//! light and the camera on the rig (module of `tests/gltf_animation.rs`,
//! also used by radiant-cli's `tests/animate_cli.rs`).
//!
//! Nodes: 0 `rig` (root; translation keyed LINEAR from (0, 0, 0) at 0 s to
//! (2, 0, 0) at 2 s) with children 1 `card` (translation (0, 0.5, 0) at
//! rest; rotation keyed STEP: identity at 0 s, 90° about +y at 1 s; scale
//! keyed CUBICSPLINE at 0 s and 2 s, see [`CARD_SCALE`]), 3 `lamp` (a point
//! light at (0, 1.5, 0) from the rig) and 4 `eye` (the camera at (0, 1, 4)
//! from the rig); roots 2 `floor` and 5 `ceiling` (emissive, with a
//! morph-weights channel and a skin, which must be warned about and
//! ignored).

use serde_json::{Value, json};

/// The card's scale keys: (in-tangent, value, out-tangent) at 0 s and 2 s
/// (per second; uniform in x, y, z).
pub const CARD_SCALE: [(f32, f32, f32); 2] = [(0.0, 1.0, 0.5), (0.0, 2.0, 0.0)];

/// The glTF JSON and its binary buffer.
pub struct Gltf {
    pub json: Value,
    pub bin: Vec<u8>,
}

#[derive(Default)]
struct Buffers {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Buffers {
    /// Adds `bytes` as a view and an accessor of `count` `kind` values of
    /// `component`; returns the accessor's index.
    fn add(&mut self, bytes: &[u8], component: u32, kind: &str, count: usize, extra: Value) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}));
        let mut accessor = json!({
            "bufferView": self.views.len() - 1, "componentType": component, "type": kind, "count": count
        });
        if let (Value::Object(a), Value::Object(e)) = (&mut accessor, extra) {
            a.extend(e);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], kind: &str, width: usize) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.add(&bytes, 5126, kind, values.len() / width, json!({}))
    }

    /// A square mesh's POSITION and indices accessors, corners given
    /// counter-clockwise seen from the front.
    fn square(&mut self, corners: [[f32; 3]; 4]) -> Value {
        let flat: Vec<f32> = corners.iter().flatten().copied().collect();
        let (mut min, mut max) = ([f32::MAX; 3], [f32::MIN; 3]);
        for c in &corners {
            for k in 0..3 {
                min[k] = min[k].min(c[k]);
                max[k] = max[k].max(c[k]);
            }
        }
        let bytes: Vec<u8> = flat.iter().flat_map(|v| v.to_le_bytes()).collect();
        let position = self.add(&bytes, 5126, "VEC3", 4, json!({"min": min, "max": max}));
        let indices: Vec<u8> = [0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()).collect();
        let indices = self.add(&indices, 5123, "SCALAR", 6, json!({}));
        json!({"attributes": {"POSITION": position}, "indices": indices})
    }
}

/// The scene (module docs).
pub fn animated_scene() -> Gltf {
    let mut b = Buffers::default();
    // The card: a 0.5 m square in its node's xz plane, facing +y.
    let card = b.square([[-0.25, 0.0, -0.25], [-0.25, 0.0, 0.25], [0.25, 0.0, 0.25], [0.25, 0.0, -0.25]]);
    let floor = b.square([[-3.0, 0.0, -3.0], [-3.0, 0.0, 3.0], [3.0, 0.0, 3.0], [3.0, 0.0, -3.0]]);
    let ceiling = b.square([[-1.0, 2.0, -1.0], [1.0, 2.0, -1.0], [1.0, 2.0, 1.0], [-1.0, 2.0, 1.0]]);
    let two_keys = b.floats(&[0.0, 2.0], "SCALAR", 1);
    let step_keys = b.floats(&[0.0, 1.0], "SCALAR", 1);
    let slide = b.floats(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0], "VEC3", 3);
    let quarter = std::f32::consts::FRAC_1_SQRT_2;
    let turn = b.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, quarter, 0.0, quarter], "VEC4", 4);
    let scale: Vec<f32> = CARD_SCALE.iter().flat_map(|&(a, v, o)| [a, a, a, v, v, v, o, o, o]).collect();
    let scale = b.floats(&scale, "VEC3", 3);
    let weights = b.floats(&[0.0, 1.0], "SCALAR", 1);
    let json = json!({
        "asset": {"version": "2.0", "generator": "radiant tests/support/animated_gltf.rs"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 10.0}
        ]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 2, 5]}],
        "nodes": [
            {"name": "rig", "children": [1, 3, 4]},
            {"name": "card", "mesh": 0, "translation": [0.0, 0.5, 0.0]},
            {"name": "floor", "mesh": 1},
            {"name": "lamp", "translation": [0.0, 1.5, 0.0],
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "eye", "camera": 0, "translation": [0.0, 1.0, 4.0]},
            {"name": "ceiling", "mesh": 2, "skin": 0}
        ],
        "skins": [{"joints": [5]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.01}}],
        "meshes": [
            {"name": "card", "primitives": [{"attributes": card["attributes"], "indices": card["indices"], "material": 0}]},
            {"name": "floor", "primitives": [{"attributes": floor["attributes"], "indices": floor["indices"], "material": 0}]},
            {"name": "ceiling", "primitives": [{"attributes": ceiling["attributes"], "indices": ceiling["indices"], "material": 1}]}
        ],
        "materials": [
            {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}},
            {"name": "lamp", "emissiveFactor": [1.0, 1.0, 1.0],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2000.0}},
             "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0}}
        ],
        "animations": [{
            "name": "move",
            "samplers": [
                {"input": two_keys, "output": slide, "interpolation": "LINEAR"},
                {"input": step_keys, "output": turn, "interpolation": "STEP"},
                {"input": two_keys, "output": scale, "interpolation": "CUBICSPLINE"},
                {"input": two_keys, "output": weights, "interpolation": "LINEAR"}
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "translation"}},
                {"sampler": 1, "target": {"node": 1, "path": "rotation"}},
                {"sampler": 2, "target": {"node": 1, "path": "scale"}},
                {"sampler": 3, "target": {"node": 5, "path": "weights"}}
            ]
        }],
        "buffers": [{"byteLength": b.bin.len()}],
        "bufferViews": b.views,
        "accessors": b.accessors,
    });
    Gltf { json, bin: b.bin }
}

impl Gltf {
    /// The scene as a `.glb` (JSON and BIN chunks).
    pub fn glb(&self) -> Vec<u8> {
        let mut text = serde_json::to_vec(&self.json).unwrap();
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + text.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    /// Writes `name.gltf` and `name.bin` into `dir`; returns the .gltf path.
    pub fn write_gltf(&self, dir: &std::path::Path, name: &str) -> std::path::PathBuf {
        let mut json = self.json.clone();
        json["buffers"][0]["uri"] = Value::from(format!("{name}.bin"));
        std::fs::write(dir.join(format!("{name}.bin")), &self.bin).unwrap();
        let path = dir.join(format!("{name}.gltf"));
        std::fs::write(&path, serde_json::to_vec_pretty(&json).unwrap()).unwrap();
        path
    }
}
