//! Tests of the Mitsuba importer: the reference Cornell box against the
//! triangles Mitsuba itself produced, transforms, BSDF mapping, emitters
//! and errors with file:line.

use super::*;
use crate::material::{Distribution, Microfacet};
use crate::scene::cornell_box_mitsuba;
use std::path::PathBuf;

fn reference_xml() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/reference/cornell-box-mitsuba/cornell_box_mitsuba.xml")
}

fn parse(text: &str) -> Result<MitsubaScene, MitsubaError> {
    parse_mitsuba(text, Path::new("scenes/test.xml"))
}

/// A minimal scene around `body`.
fn scene_with(body: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="6"/></film></sensor>
{body}
</scene>"#
    )
}

fn line_of(e: &MitsubaError) -> usize {
    match e {
        MitsubaError::Invalid { line, .. } => *line,
        MitsubaError::Io { .. } => 0,
    }
}

/// Mitsuba's own world-space triangles (cornell-box-mitsuba) and the XML
/// import agree surface by surface: the same area, the same front normal
/// (areas to f32 rounding of Mitsuba's dump, ~1e-6 relative).
#[test]
fn reference_cornell_box_matches_mitsubas_triangles() {
    let imported = load_mitsuba(&reference_xml()).unwrap();
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    assert_eq!(
        (imported.spp, imported.max_depth, imported.filter),
        (Some(64), Some(65), Filter::Gaussian { stddev: 0.5 })
    );
    let (a, b) = (imported.scene, cornell_box_mitsuba());
    assert_eq!(a.mesh().surfaces().len(), b.mesh().surfaces().len());
    for (sa, sb) in a.mesh().surfaces().iter().zip(b.mesh().surfaces()) {
        assert_eq!(sa.name, sb.name);
        assert!((sa.area - sb.area).abs() < 1e-5 * sb.area, "{}: {} vs {}", sa.name, sa.area, sb.area);
    }
    let normal_sum = |s: &Scene, k: usize| -> Vec3 {
        s.mesh().patches().iter().filter(|p| p.surface as usize == k).map(|p| p.normal * p.area).sum()
    };
    for k in 0..a.mesh().surfaces().len() {
        assert!(normal_sum(&a, k).distance(normal_sum(&b, k)) < 1e-5, "surface {k}");
        assert_eq!(a.material_of(k as u32).material, b.material_of(k as u32).material);
    }
    let (ca, cb) = (a.camera(), b.camera());
    assert!(ca.eye().distance(cb.eye()) < 1e-6 && (ca.fov_deg() - cb.fov_deg()).abs() < 1e-9);
    assert!(ca.direction(10.5, 20.5).distance(cb.direction(10.5, 20.5)) < 1e-6);
    assert_eq!(a.emitters(), b.emitters());
}

#[test]
fn defaults_substitute_and_shapes_transform() {
    let text = r#"<scene version="3.0.0">
<default name="w" value="12"/><default name="r" value="2"/>
<sensor type="perspective"><float name="fov" value="30"/><string name="fov_axis" value="y"/>
<transform name="to_world"><translate z="-10"/></transform>
<film type="hdrfilm"><integer name="width" value="$w"/><integer name="height" value="4"/>
<rfilter type="box"/></film></sensor>
<shape type="sphere" id="ball"><float name="radius" value="$r"/><point name="center" x="1" y="0" z="0"/></shape>
<shape type="rectangle"><transform name="to_world"><scale value="2"/><rotate x="1" angle="90"/></transform>
<bsdf type="diffuse"><spectrum name="reflectance" value="0.25"/></bsdf>
<emitter type="area"><rgb name="radiance" value="1, 2, 3"/></emitter></shape>
</scene>"#;
    let s = parse(text).unwrap();
    assert_eq!((s.scene.camera().width(), s.scene.camera().height(), s.filter), (12, 4, Filter::Box));
    // Camera local +z is its view: translated to z = -10 it looks along +z.
    assert!(s.scene.camera().direction(6.0, 2.0).distance(Vec3::Z) < 1e-12);
    let mesh = s.scene.mesh();
    let sphere_area = mesh.surfaces()[0].area;
    let exact = 4.0 * std::f64::consts::PI * 4.0;
    assert!(sphere_area < exact && sphere_area > 0.995 * exact, "{sphere_area} vs {exact}");
    let centre = Vec3::new(1.0, 0.0, 0.0);
    assert!(
        mesh.patches().iter().filter(|p| p.surface == 0).all(|p| p.normal.dot(p.centroid - centre) > 0.0)
    );
    // Rectangle: 4 x 4 after scale 2, +z turned by 90 degrees about x to -y.
    let rect: Vec<_> = mesh.patches().iter().filter(|p| p.surface == 1).collect();
    assert!((mesh.surfaces()[1].area - 16.0).abs() < 1e-9);
    assert!(rect.iter().all(|p| p.normal.distance(-Vec3::Y) < 1e-12));
    assert_eq!(s.scene.material_of(1).material, Material::lambertian(Rgb::splat(0.25)).unwrap());
    assert_eq!(
        s.scene.emitters()[0],
        Emitter::Area { surface: 1, radiance: Rgb::new(1.0, 2.0, 3.0), spectrum: None }
    );
}

#[test]
fn matrix_and_rotate_agree() {
    let with = |t: &str| {
        let s = parse(&scene_with(&format!(
            r#"<shape type="cube"><transform name="to_world">{t}</transform></shape>"#
        )))
        .unwrap();
        s.scene.mesh().patches().iter().map(|p| p.centroid).collect::<Vec<_>>()
    };
    let a = with(r#"<rotate y="1" angle="90"/><translate x="1"/>"#);
    let b = with(r#"<matrix value="0 0 1 1  0 1 0 0  -1 0 0 0  0 0 0 1"/>"#);
    assert!(a.iter().zip(&b).all(|(p, q)| p.distance(*q) < 1e-12));
}

#[test]
fn bsdfs_map_onto_radiant_materials() {
    let body = r#"
<bsdf type="conductor" id="metal"><rgb name="eta" value="0.2 0.4 1.2"/><rgb name="k" value="3 2.5 2"/></bsdf>
<bsdf type="dielectric" id="glass"><string name="int_ior" value="bk7"/><float name="ext_ior" value="1"/></bsdf>
<bsdf type="twosided" id="two"><bsdf type="roughplastic"><float name="alpha" value="0.2"/></bsdf></bsdf>
<bsdf type="roughconductor" id="brushed"><string name="material" value="Au"/><string name="distribution" value="ggx"/>
<float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/></bsdf>
<bsdf type="blendbsdf" id="mix"><float name="weight" value="0.25"/><bsdf type="diffuse"/><bsdf type="thindielectric"/></bsdf>
<bsdf type="mask" id="leaf"><float name="opacity" value="0.3"/><bsdf type="roughdielectric"/></bsdf>
<shape type="rectangle"><ref id="metal"/></shape>"#;
    let s = parse(&scene_with(body)).unwrap();
    let m: Vec<&Material> = s.scene.materials().iter().map(|m| &m.material).collect();
    let Material::Conductor(metal) = m[0] else { panic!("{:?}", m[0]) };
    assert_eq!(
        (metal.eta, metal.k, metal.roughness),
        (Rgb::new(0.2, 0.4, 1.2), Rgb::new(3.0, 2.5, 2.0), None)
    );
    assert_eq!(*m[1], Material::dielectric(1.5046).unwrap());
    let Material::TwoSided(two) = m[2] else { panic!("{:?}", m[2]) };
    let Material::Plastic(p) = &two.front else { panic!() };
    let r = p.roughness().unwrap();
    assert_eq!((r.distribution, r.alpha_x, p.ior()), (Distribution::Beckmann, 0.2, 1.49 / 1.00028));
    assert_eq!(two.front, two.back);
    let Material::Conductor(gold) = m[3] else { panic!() };
    assert_eq!(gold.roughness, Some(Microfacet::new(Distribution::Ggx, 0.05, 0.3).unwrap()));
    assert!(gold.eta.b > 1.0 && gold.k.r > 3.0, "{gold:?}");
    let Material::Blend(mix) = m[4] else { panic!() };
    assert_eq!((mix.weight, &mix.b), (0.25, &Material::thin_dielectric(1.5046 / 1.00028).unwrap()));
    let Material::Mask(leaf) = m[5] else { panic!() };
    assert!(leaf.opacity == 0.3 && matches!(leaf.inner, Material::RoughDielectric(_)));
    let e =
        parse(&scene_with(r#"<bsdf type="conductor" id="x"><string name="material" value="Xx"/></bsdf>"#));
    assert!(e.unwrap_err().to_string().contains("Au"));
}

#[test]
fn point_and_spot_emitters() {
    let body = r#"
<emitter type="point"><point name="position" x="1" y="2" z="3"/><rgb name="intensity" value="5"/></emitter>
<emitter type="spot"><transform name="to_world"><lookat origin="0, 4, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
<float name="cutoff_angle" value="30"/></emitter>
<shape type="disk"/>"#;
    let s = parse(&scene_with(body)).unwrap();
    assert_eq!(
        s.scene.emitters()[0],
        Emitter::Point { position: Vec3::new(1.0, 2.0, 3.0), intensity: Rgb::splat(5.0) }
    );
    let Emitter::Spot { position, direction, cone_angle_deg, falloff_start_deg, .. } =
        s.scene.emitters()[1].clone()
    else {
        panic!()
    };
    assert!(position.distance(Vec3::new(0.0, 4.0, 0.0)) < 1e-12 && direction.distance(-Vec3::Y) < 1e-12);
    assert_eq!((cone_angle_deg, falloff_start_deg), (30.0, 22.5));
}

fn strict(text: &str) -> Result<MitsubaScene, MitsubaError> {
    let options = MitsubaOptions { strict: true, ..MitsubaOptions::default() };
    import(text.to_owned(), Path::new("scenes/test.xml"), &options)
}

/// What radiant cannot render is left out with a warning naming the
/// plugin, the file and the line (an error with --strict); bad values and
/// references are errors either way.
#[test]
fn unsupported_plugins_are_named_and_left_out() {
    let body = "<shape type=\"hair\"/>\n<bsdf type=\"principled\" id=\"p\"/>\n<emitter type=\"skydome\"/>\n<medium type=\"homogeneous\"/>\n<shape type=\"rectangle\"><ref id=\"p\"/></shape>";
    let s = parse(&scene_with(body)).unwrap();
    let w = s.warnings.join("\n");
    for (line, what) in [(5, "\"hair\""), (6, "\"principled\""), (7, "\"skydome\""), (8, "<medium>")] {
        assert!(w.contains(&format!("scenes/test.xml:{line}:")) && w.contains(what), "{w}");
    }
    assert_eq!(s.scene.mesh().surfaces().len(), 1);
    assert_eq!(s.scene.material_of(0).material, Material::lambertian(Rgb::splat(0.5)).unwrap());
    let e = strict(&scene_with(body)).unwrap_err().to_string();
    assert!(e.starts_with("scenes/test.xml:5:") && e.contains("hair") && e.contains("--strict"), "{e}");
}

/// A texture stands in as a uniform value (a checkerboard's mean colour)
/// for colours and floats, with a warning at its line; --strict refuses.
#[test]
fn textures_stand_in_as_their_mean() {
    let body = r#"<shape type="rectangle"><bsdf type="roughconductor">
<texture name="alpha" type="checkerboard"><float name="color0" value="0.1"/><float name="color1" value="0.3"/></texture>
</bsdf></shape>
<shape type="disk"><bsdf type="diffuse"><texture name="reflectance" type="checkerboard"/></bsdf></shape>"#;
    let s = parse(&scene_with(body)).unwrap();
    let w = s.warnings.join("\n");
    assert!(
        w.contains("scenes/test.xml:6: texture \"checkerboard\" for `alpha`")
            && w.contains("(0.2, 0.2, 0.2)"),
        "{w}"
    );
    assert!(!w.contains("scenes/test.xml:8:"), "the diffuse reflectance is textured: {w}");
    let textured: Vec<&Material> =
        s.scene.materials().iter().map(|m| &m.material).filter(|m| m.is_textured()).collect();
    assert!(matches!(textured[..], [Material::Textured(_)]), "only the diffuse one: {textured:?}");
    let e = strict(&scene_with(body)).unwrap_err().to_string();
    assert!(e.starts_with("scenes/test.xml:6:") && e.contains("--strict"), "{e}");
}

#[test]
fn errors_name_the_file_and_the_line() {
    let e = parse(&scene_with(r#"<shape type="serialized"/>"#)).unwrap_err();
    assert!(e.to_string().starts_with("scenes/test.xml:5:") && e.to_string().contains("filename"), "{e}");
    let e = parse(&scene_with(r#"<emitter type="envmap"/>"#)).unwrap_err();
    assert!(e.to_string().contains("envmap needs `filename`"), "{e}");
    let e = parse(&scene_with(r#"<shape type="cube"><ref id="nope"/></shape>"#)).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
    let body = r#"<texture type="bitmap" id="t"/><bsdf type="diffuse" id="d"><ref name="reflectance" id="t"/></bsdf>"#;
    let e = parse(&scene_with(body)).unwrap_err();
    assert!(line_of(&e) == 5 && e.to_string().contains("needs `filename`"), "{e}");
    let e = parse(&scene_with(r#"<texture type="noise" id="t"/><bsdf type="diffuse" id="d"><ref name="reflectance" id="t"/></bsdf>"#))
        .unwrap_err();
    assert!(e.to_string().contains("supported: bitmap, checkerboard"), "{e}");
    let e =
        parse(r#"<scene><sensor type="perspective"><float name="fov" value="$missing"/></sensor></scene>"#)
            .unwrap_err();
    assert!(e.to_string().contains("$missing"), "{e}");
    let e = parse("<scene>\n<sensor type=\"perspective\"><float name=\"fov\" value=\"0\"/></sensor></scene>")
        .unwrap_err();
    assert!(line_of(&e) == 2 && e.to_string().contains("field of view"), "{e}");
    let e = parse(
        "<scene>\n<shape type=\"obj\"><string name=\"filename\" value=\"missing.obj\"/></shape></scene>",
    )
    .unwrap_err();
    assert!(line_of(&e) == 2 && e.to_string().contains("missing.obj"), "{e}");
    assert_eq!(line_of(&parse("<scene>\n<shape type=\"cube\">\n</scene>").unwrap_err()), 3);
    let e = parse(&scene_with("<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"a\"/>"))
        .unwrap_err();
    assert!(line_of(&e) == 6 && e.to_string().contains("defined twice"), "{e}");
}

#[test]
fn emitters_at_infinity() {
    let dir = std::env::temp_dir().join(format!("radiant-envmap-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let image = image::RgbImage::from_raw(4, 2, vec![255; 24]).unwrap();
    image.save(dir.join("sky.png")).unwrap();
    let body = r#"
<emitter type="constant"><rgb name="radiance" value="0.5, 1, 2"/></emitter>
<emitter type="directional"><vector name="direction" x="0" y="-2" z="0"/><rgb name="irradiance" value="3"/></emitter>
<emitter type="envmap"><string name="filename" value="sky.png"/><float name="scale" value="2"/>
<transform name="to_world"><rotate x="1" angle="90"/></transform></emitter>
<shape type="disk"/>"#;
    let s = parse_mitsuba(&scene_with(body), &dir.join("scene.xml")).unwrap();
    let e = s.scene.emitters();
    assert_eq!(e[0], Emitter::Constant { radiance: Rgb::new(0.5, 1.0, 2.0) });
    assert_eq!(
        e[1],
        Emitter::Directional { direction: Vec3::new(0.0, -2.0, 0.0), irradiance: Rgb::splat(3.0) }
    );
    let Emitter::Environment { map } = &e[2] else { panic!("{:?}", e[2]) };
    // White sRGB texels, scale 2; map +y turned to world +z.
    assert!((map.radiance(Vec3::X) - Rgb::splat(2.0)).max_component().abs() < 1e-6);
    assert!(map.uv(Vec3::Z)[1] < 1e-9, "{:?}", map.uv(Vec3::Z));
    let bad = body.replace("sky.png", "none.png");
    let err = parse_mitsuba(&scene_with(&bad), &dir.join("scene.xml")).unwrap_err();
    assert!(line_of(&err) == 8 && err.to_string().contains("none.png"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A file the scene names relative to a folder it does not declare (as
/// Mitsuba's test scenes name `textures/museum.exr`, found through the
/// resolver's search path) is found with a search path (`-a DIR`), after
/// the scene's own folders; without one the error names it.
#[test]
fn search_paths_find_files_after_the_scenes_own_folders() {
    let root = std::env::temp_dir().join(format!("radiant-search-path-test-{}", std::process::id()));
    let (scenes, common) = (root.join("scenes"), root.join("common"));
    std::fs::create_dir_all(common.join("textures")).unwrap();
    std::fs::create_dir_all(&scenes).unwrap();
    let texel = |v: u8| image::RgbImage::from_raw(4, 2, vec![v; 24]).unwrap();
    texel(255).save(common.join("textures/sky.png")).unwrap();
    let body = r#"<emitter type="envmap"><string name="filename" value="textures/sky.png"/></emitter>
<shape type="disk"/>"#;
    let file = scenes.join("scene.xml");
    std::fs::write(&file, scene_with(body)).unwrap();
    let err = load_mitsuba(&file).unwrap_err();
    assert!(err.to_string().contains("textures/sky.png"), "{err}");
    let options = MitsubaOptions { search_paths: vec![common.clone()], ..MitsubaOptions::default() };
    let radiance = |s: MitsubaScene| match &s.scene.emitters()[0] {
        Emitter::Environment { map } => map.radiance(Vec3::X).g,
        other => panic!("{other:?}"),
    };
    assert!((radiance(load_mitsuba_with(&file, &options).unwrap()) - 1.0).abs() < 1e-6);
    // The scene's folder comes first: a copy beside the scene wins.
    std::fs::create_dir_all(scenes.join("textures")).unwrap();
    texel(0).save(scenes.join("textures/sky.png")).unwrap();
    assert_eq!(radiance(load_mitsuba_with(&file, &options).unwrap()), 0.0);
    std::fs::remove_dir_all(&root).unwrap();
}
