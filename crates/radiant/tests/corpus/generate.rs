//! Writes the scene-file test corpus (`tests/corpus/` at the repository
//! root): one room, in every mesh format radiant reads, and scenes that
//! use each loader feature. Everything here is generated; nothing is
//! copied from other projects.
//!
//! The room is the unit box seen from inside (walls facing in), with a
//! square light under the ceiling, a box on the floor, a back wall whose
//! top-right corner sits 2e-3 off its plane (the kind of face McGuire's
//! Cornell box has) and an L-shaped rug (a non-convex face).

use radiant::geom::Vec3;
use radiant::scene::{Corner, MeshData, Place, write_serialized};
use std::fmt::Write as _;
use std::path::Path;

/// A face of the room: group, material and vertices (counter-clockwise
/// seen from the front).
struct Face {
    group: &'static str,
    material: &'static str,
    vertices: Vec<Vec3>,
}

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

/// The room's faces; see the module docs.
fn room() -> Vec<Face> {
    let face = |group, material, vertices: Vec<Vec3>| Face { group, material, vertices };
    let mut faces = vec![
        face("floor", "white", vec![v(0., 0., 0.), v(0., 0., 1.), v(1., 0., 1.), v(1., 0., 0.)]),
        face("ceiling", "white", vec![v(0., 1., 0.), v(1., 1., 0.), v(1., 1., 1.), v(0., 1., 1.)]),
        // Top-right corner 2e-3 off the plane z = 0.
        face("back", "white", vec![v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.002), v(0., 1., 0.)]),
        face("left", "red", vec![v(0., 0., 0.), v(0., 1., 0.), v(0., 1., 1.), v(0., 0., 1.)]),
        face("right", "green", vec![v(1., 0., 0.), v(1., 0., 1.), v(1., 1., 1.), v(1., 1., 0.)]),
        face(
            "light",
            "light",
            vec![v(0.4, 0.99, 0.4), v(0.6, 0.99, 0.4), v(0.6, 0.99, 0.6), v(0.4, 0.99, 0.6)],
        ),
        // An L-shaped rug just above the floor, facing up.
        face(
            "rug",
            "white",
            vec![
                v(0.1, 0.001, 0.9),
                v(0.5, 0.001, 0.9),
                v(0.5, 0.001, 0.7),
                v(0.3, 0.001, 0.7),
                v(0.3, 0.001, 0.5),
                v(0.1, 0.001, 0.5),
            ],
        ),
    ];
    // A box on the floor, facing out (no bottom).
    let (lo, hi) = (v(0.55, 0.0, 0.3), v(0.8, 0.4, 0.55));
    let c = |x: usize, y: usize, z: usize| v([lo.x, hi.x][x], [lo.y, hi.y][y], [lo.z, hi.z][z]);
    for quad in [
        [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
        [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
    ] {
        faces.push(face("box", "white", quad.to_vec()));
    }
    faces
}

/// Linear sRGB reflectances and the light's radiance (W/(m^2 sr)).
const MATERIALS: [(&str, [f64; 3]); 3] =
    [("white", [0.75; 3]), ("red", [0.65, 0.06, 0.05]), ("green", [0.12, 0.45, 0.09])];
const LIGHT: [f64; 3] = [12.0, 11.0, 9.0];

/// The room as indexed mesh data (shared vertices, per-vertex normals of
/// each face's plane and planar uvs), one group per face group.
fn room_data() -> MeshData {
    let mut m = MeshData::default();
    for f in room() {
        let n = radiant::geom::newell(&f.vertices).normalize();
        let first = m.positions.len() as u32;
        for p in &f.vertices {
            m.positions.push(*p);
            m.normals.push(n);
            m.uvs.push([p.x, p.z + p.y]);
        }
        let corners: Vec<Corner> =
            (first..first + f.vertices.len() as u32).map(|i| Corner::shared(i, true, true)).collect();
        let g = m.name_index(f.group);
        m.push_face(&corners, Some(g), None, Place::Index(0));
    }
    m
}

fn num(x: f64) -> String {
    format!("{x}")
}

fn obj(faces: &[Face], mtl: &str) -> String {
    let mut s = format!("# radiant test corpus: the room (see tests/corpus/README.md)\nmtllib {mtl}\n");
    let mut base = 0;
    for (k, f) in faces.iter().enumerate() {
        let face = k + 1;
        let _ = writeln!(s, "g {}\nusemtl {}", f.group, f.material);
        for p in &f.vertices {
            let _ = writeln!(s, "v {} {} {}", num(p.x), num(p.y), num(p.z));
        }
        let n = radiant::geom::newell(&f.vertices).normalize();
        let _ = writeln!(s, "vn {} {} {}\nvt 0 0", num(n.x), num(n.y), num(n.z));
        // Negative (relative) indices for the box, absolute ones elsewhere.
        let n = f.vertices.len() as i64;
        let corners: Vec<String> = (0..n)
            .map(|k| match f.group {
                "box" => format!("{}/-1/-1", k - n),
                _ => format!("{}/{face}/{face}", base + k + 1),
            })
            .collect();
        let _ = writeln!(s, "f {}", corners.join(" "));
        base += n;
    }
    s
}

fn mtl() -> String {
    let mut s = String::from("# radiant test corpus\n");
    for (name, [r, g, b]) in MATERIALS {
        let _ = writeln!(s, "newmtl {name}\nKd {r} {g} {b}\n");
    }
    let [r, g, b] = LIGHT;
    let _ = writeln!(s, "newmtl light\nKd 0 0 0\nKe {r} {g} {b}");
    s
}

/// PLY of `m`: ASCII, or binary of either byte order (doubles and uints
/// in big-endian, floats and ints in little-endian).
fn ply(m: &MeshData, encoding: &str) -> Vec<u8> {
    let big = encoding == "binary_big_endian";
    let (real, int) = if big { ("double", "uint") } else { ("float", "int") };
    let mut out = format!(
        "ply\nformat {encoding} 1.0\ncomment radiant test corpus: the room\nelement vertex {}\n\
property {real} x\nproperty {real} y\nproperty {real} z\nproperty {real} nx\nproperty {real} ny\nproperty {real} nz\n\
property {real} u\nproperty {real} v\nelement face {}\nproperty list uchar {int} vertex_indices\nend_header\n",
        m.positions.len(),
        m.faces.len()
    )
    .into_bytes();
    for k in 0..m.positions.len() {
        let (p, n, uv) = (m.positions[k], m.normals[k], m.uvs[k]);
        let values = [p.x, p.y, p.z, n.x, n.y, n.z, uv[0], uv[1]];
        match encoding {
            "ascii" => out.extend(format!("{}\n", values.map(num).join(" ")).into_bytes()),
            _ if big => values.iter().for_each(|x| out.extend(x.to_be_bytes())),
            _ => values.iter().for_each(|x| out.extend((*x as f32).to_le_bytes())),
        }
    }
    for f in &m.faces {
        let ids: Vec<u32> = m.corners_of(f).iter().map(|c| c.position).collect();
        match encoding {
            "ascii" => out.extend(
                format!("{} {}\n", ids.len(), ids.iter().map(u32::to_string).collect::<Vec<_>>().join(" "))
                    .into_bytes(),
            ),
            _ => {
                out.push(ids.len() as u8);
                ids.iter()
                    .for_each(|i| out.extend(if big { i.to_be_bytes() } else { (*i as i32).to_le_bytes() }));
            }
        }
    }
    out
}

/// Fan triangles of every face (STL holds triangles only).
fn triangles(faces: &[Face]) -> Vec<(&'static str, [Vec3; 3])> {
    let mut out = Vec::new();
    for f in faces {
        for t in radiant::geom::ear_clip(&f.vertices) {
            let t = t.map(|i| f.vertices[i]);
            // Ear clipping may leave a degenerate triangle; STL gets none.
            if (t[1] - t[0]).cross(t[2] - t[0]).length() > 1e-12 {
                out.push((f.group, t));
            }
        }
    }
    out
}

fn stl_ascii(faces: &[Face]) -> String {
    let mut s = String::new();
    let tris = triangles(faces);
    let mut groups: Vec<&str> = tris.iter().map(|(g, _)| *g).collect();
    groups.dedup();
    for g in groups {
        let _ = writeln!(s, "solid {g}");
        for (_, t) in tris.iter().filter(|(h, _)| *h == g) {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            let _ = writeln!(s, "  facet normal {} {} {}\n    outer loop", num(n.x), num(n.y), num(n.z));
            for p in t {
                let _ = writeln!(s, "      vertex {} {} {}", num(p.x), num(p.y), num(p.z));
            }
            let _ = writeln!(s, "    endloop\n  endfacet");
        }
        let _ = writeln!(s, "endsolid {g}");
    }
    s
}

fn stl_binary(faces: &[Face]) -> Vec<u8> {
    let tris = triangles(faces);
    let mut out = b"binary STL: radiant test corpus, the room".to_vec();
    out.resize(80, b' ');
    out.extend((tris.len() as u32).to_le_bytes());
    for (_, t) in &tris {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        for p in std::iter::once(n).chain(t.iter().copied()) {
            [p.x, p.y, p.z].iter().for_each(|x| out.extend((*x as f32).to_le_bytes()));
        }
        out.extend([0, 0]);
    }
    out
}

/// A unit cube `[-1, 1]^3` facing out, as mesh data (for `serialized`).
fn cube_data() -> MeshData {
    let mut m = MeshData::default();
    let c = |x: usize, y: usize, z: usize| v([-1., 1.][x], [-1., 1.][y], [-1., 1.][z]);
    for q in [
        [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],
        [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],
        [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],
        [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],
    ] {
        let first = m.positions.len() as u32;
        m.positions.extend(q);
        for t in [[0, 1, 2], [0, 2, 3]] {
            m.push_face(&t.map(|k| Corner::shared(first + k, false, false)), None, None, Place::Index(0));
        }
    }
    m
}

/// The room as triangles (serialized holds triangles only).
fn room_triangles() -> MeshData {
    let mut m = MeshData::default();
    for (_, t) in triangles(&room()) {
        let first = m.positions.len() as u32;
        m.positions.extend(t);
        m.push_face(&[0, 1, 2].map(|k| Corner::shared(first + k, false, false)), None, None, Place::Index(0));
    }
    m
}

fn toml_mesh_scene(file: &str) -> String {
    let [r, g, b] = LIGHT;
    format!(
        "# radiant test corpus: the room from {file} as a `mesh` shape, lit by a rectangle.\n\
[camera]\neye = [0.5, 0.5, 2.2]\ntarget = [0.5, 0.5, 0]\nfov = 40\nwidth = 64\nheight = 48\n\n\
[materials.white]\ntype = \"diffuse\"\nreflectance = [0.75, 0.75, 0.75]\n\n\
[materials.black]\ntype = \"diffuse\"\nreflectance = [0, 0, 0]\n\n\
[[shape]]\ntype = \"mesh\"\nname = \"room\"\nfile = \"{file}\"\nmaterial = \"white\"\n\n\
[[shape]]\ntype = \"rectangle\"\nname = \"lamp\"\ncorner = [0.4, 0.985, 0.4]\nedge1 = [0.2, 0, 0]\nedge2 = [0, 0, 0.2]\nmaterial = \"black\"\n\n\
[[emitter]]\ntype = \"area\"\nsurface = \"lamp\"\nradiance = [{r}, {g}, {b}]\n"
    )
}

const MATERIALS_XML: &str = r#"<scene version="3.0.0">
    <!-- Included by the corpus scenes: BSDFs they refer to by id. -->
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="$wall"/></bsdf>
    <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.65, 0.06, 0.05"/></bsdf>
    <bsdf type="twosided" id="green"><bsdf type="diffuse"><rgb name="reflectance" value="0.12, 0.45, 0.09"/></bsdf></bsdf>
    <bsdf type="conductor" id="metal"><string name="material" value="Al"/></bsdf>
    <bsdf type="dielectric" id="glass"><string name="int_ior" value="bk7"/></bsdf>
    <alias id="white" as="wall_material"/>
</scene>
"#;

fn room_xml() -> String {
    r#"<scene version="3.0.0">
    <!-- The room and its objects, shared by the corpus's Mitsuba scenes. -->
    <shape type="serialized" id="room">
        <string name="filename" value="meshes.serialized"/>
        <integer name="shape_index" value="0"/>
        <ref id="wall_material"/>
    </shape>
    <shape type="ply" id="room_ply_copy">
        <string name="filename" value="../../room_le.ply"/>
        <transform name="to_world"><scale value="0.2"/><translate x="0.05" y="0.01" z="0.05"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="obj" id="wedge">
        <string name="filename" value="wedge.obj"/>
        <transform name="to_world"><translate x="0.25" y="0" z="0.55"/></transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle" id="lamp">
        <transform name="to_world"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
        <emitter type="area"><rgb name="radiance" value="$lamp"/></emitter>
    </shape>
    <shape type="sphere"><point name="center" x="0.3" y="0.12" z="0.3"/><float name="radius" value="0.12"/><ref id="metal"/></shape>
    <shape type="cylinder">
        <point name="p0" x="0.85" y="0" z="0.8"/><point name="p1" x="0.85" y="0.3" z="0.8"/>
        <float name="radius" value="0.06"/><ref id="white"/>
    </shape>
    <shape type="disk"><transform name="to_world"><scale value="0.06"/><rotate x="1" angle="-90"/><translate x="0.85" y="0.3" z="0.8"/></transform><ref id="red"/></shape>
    <shape type="cube" id="pedestal"><transform name="to_world"><scale x="0.08" y="0.05" z="0.08"/><translate x="0.68" y="0.45" z="0.42"/></transform><ref id="glass"/></shape>
    <shape type="shapegroup" id="post">
        <shape type="cube"><transform name="to_world"><scale x="0.01" y="0.1" z="0.01"/><translate y="0.1"/></transform><ref id="white"/></shape>
    </shape>
    <shape type="instance"><ref id="post"/><transform name="to_world"><translate x="0.15" z="0.15"/></transform></shape>
    <shape type="instance"><ref id="post"/><transform name="to_world"><translate x="0.9" z="0.15"/></transform></shape>
    <emitter type="point"><point name="position" x="0.2" y="0.8" z="0.7"/><rgb name="intensity" value="0.05"/></emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="0.9, 0.9, 0.9" target="0.3, 0.12, 0.3"/></transform>
        <rgb name="intensity" value="0.4"/><float name="cutoff_angle" value="15"/>
    </emitter>
</scene>
"#
    .into()
}

/// The corpus's main Mitsuba scene: its sensor, and `<include>`s of the
/// materials and the room.
fn scene_xml(sensor: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="utf-8"?>
<scene version="3.0.0">
    <!-- radiant test corpus: parameters, search paths, includes, references. -->
    <default name="spp" value="16"/>
    <default name="wall" value="0.75"/>
    <default name="lamp" value="12, 11, 9"/>
    <path value="meshes"/>
    <integrator type="path"><integer name="max_depth" value="8"/></integrator>
{sensor}
    <include filename="fragments/materials.xml"/>
    <include filename="fragments/room.xml"/>
</scene>
"#
    )
}

fn sensor(kind: &str, extra: &str, film_extra: &str, rfilter: &str) -> String {
    format!(
        r#"    <sensor type="{kind}">
        <float name="fov" value="50"/><string name="fov_axis" value="diagonal"/>{extra}
        <transform name="to_world"><lookat origin="0.5, 0.5, 2.3" target="0.5, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/>{film_extra}
            <rfilter type="{rfilter}"/></film>
    </sensor>"#
    )
}

const LEGACY_XML: &str = r#"<?xml version="1.0"?>
<!-- radiant test corpus: a scene for Mitsuba 0.6 (camelCase names). -->
<scene version="0.6.0">
    <integrator type="path"><integer name="maxDepth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/><string name="fovAxis" value="y"/>
        <transform name="toWorld"><lookat origin="0.5, 0.5, 2.2" target="0.5, 0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="ldsampler"><integer name="sampleCount" value="8"/></sampler>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/></film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="../room_ascii.ply"/>
        <bsdf type="diffuse"><rgb name="diffuseReflectance" value="0.6, 0.6, 0.6"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="toWorld"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="12, 11, 9"/></emitter>
    </shape>
</scene>
"#;

const UNSUPPORTED_XML: &str = r#"<scene version="3.0.0">
    <!-- radiant test corpus: plugins radiant cannot render, left out with warnings. -->
    <default name="spp" value="8"/>
    <default name="wall" value="0.75"/>
    <default name="lamp" value="12, 11, 9"/>
    <path value="meshes"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0.5, 0.5, 2.2" target="0.5, 0.5, 0" up="0, 1, 0"/></transform>
        <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="48"/></film>
    </sensor>
    <include filename="fragments/materials.xml"/>
    <shape type="serialized"><string name="filename" value="meshes.serialized"/><ref id="white"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.1"/><rotate x="1" angle="90"/><translate x="0.5" y="0.985" z="0.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="$lamp"/></emitter>
    </shape>
    <shape type="linearcurve"><string name="filename" value="hair.txt"/></shape>
    <shape type="sphere"><float name="radius" value="0.1"/><bsdf type="hair"/></shape>
    <emitter type="projector"><float name="fov" value="20"/></emitter>
    <medium type="homogeneous" id="fog"/>
</scene>
"#;

const WEDGE_OBJ: &str = "# radiant test corpus: a wedge (a non-planar quad on top)\n\
v 0 0 0\nv 0.2 0 0\nv 0.2 0 0.2\nv 0 0 0.2\nv 0 0.15 0\nv 0.2 0.08 0\nv 0.2 0.05 0.2\nv 0 0.1 0.2\n\
f 5 8 7 6\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

/// Writes the corpus into `dir` (created if needed).
pub fn write_corpus(dir: &Path) -> std::io::Result<()> {
    let write = |name: &str, bytes: &[u8]| -> std::io::Result<()> {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().expect("a file in a folder"))?;
        std::fs::write(path, bytes)
    };
    let faces = room();
    let data = room_data();
    write("room.obj", obj(&faces, "room.mtl").as_bytes())?;
    write("room.mtl", mtl().as_bytes())?;
    write("room_missing_mtl.obj", obj(&faces, "absent.mtl").as_bytes())?;
    write("room_ascii.ply", &ply(&data, "ascii"))?;
    write("room_le.ply", &ply(&data, "binary_little_endian"))?;
    write("room_be.ply", &ply(&data, "binary_big_endian"))?;
    write("room_ascii.stl", stl_ascii(&faces).as_bytes())?;
    write("room_binary.stl", &stl_binary(&faces))?;
    for file in ["room_ascii.ply", "room_le.ply", "room_be.ply", "room_ascii.stl", "room_binary.stl"] {
        let name = format!("{}.toml", file.replace('.', "_"));
        write(&name, toml_mesh_scene(file).as_bytes())?;
    }
    write("mitsuba/meshes/meshes.serialized", &write_serialized(&[&room_triangles(), &cube_data()]))?;
    write("mitsuba/meshes/wedge.obj", WEDGE_OBJ.as_bytes())?;
    write("mitsuba/fragments/materials.xml", MATERIALS_XML.as_bytes())?;
    write("mitsuba/fragments/room.xml", room_xml().as_bytes())?;
    write("mitsuba/scene.xml", scene_xml(&sensor("perspective", "", "", "tent")).as_bytes())?;
    let lens = "\n        <float name=\"aperture_radius\" value=\"0.02\"/><float name=\"focus_distance\" value=\"1.9\"/>";
    let crop = "\n            <integer name=\"crop_offset_x\" value=\"16\"/><integer name=\"crop_offset_y\" value=\"8\"/>\
\n            <integer name=\"crop_width\" value=\"32\"/><integer name=\"crop_height\" value=\"32\"/>";
    write("mitsuba/thinlens_crop.xml", scene_xml(&sensor("thinlens", lens, crop, "mitchell")).as_bytes())?;
    write("mitsuba/legacy.xml", LEGACY_XML.as_bytes())?;
    write("mitsuba/unsupported.xml", UNSUPPORTED_XML.as_bytes())?;
    Ok(())
}
