use super::*;
use crate::heat::validation::area_mesh;

const FILE: &str = "cases/duct.toml";

fn mesh() -> Mesh {
    area_mesh(&[("hot", &[1.0]), ("cold", &[2.0]), ("wall", &[1.0, 1.0])])
}

fn parse(text: &str) -> Result<HeatCase, CaseError> {
    HeatCase::parse(text, Path::new(FILE))
}

/// The error for `text` (parse or build), as "line: message".
fn error(text: &str) -> String {
    let err = parse(text).and_then(|c| c.problem(&mesh()).map(|_| ())).unwrap_err();
    let shown = err.to_string();
    assert!(shown.starts_with(FILE), "{shown}");
    format!("{}: {}", err.line().unwrap_or(0), shown.splitn(3, ':').nth(2).unwrap_or("").trim())
}

const GOOD: &str = r#"mesh = "duct.obj"
ambient_temperature = 300
[defaults]
emissivity = 0.8
heat_flux = 0.0
[[surface]]
name = "hot"
emissivity = 1
temperature = 1000.0
[[surface]]
name = "cold"
temperature = 300.0
"#;

#[test]
fn parses_the_example_and_keeps_lines() {
    let case = parse(GOOD).unwrap();
    assert_eq!(case.mesh.value, Path::new("cases/duct.obj"));
    assert_eq!(case.mesh.line, 1);
    assert_eq!(case.ambient_temperature, 300.0);
    assert_eq!(case.openings, Openings::Allowed);
    assert_eq!(case.surfaces[1].name, Located { value: "cold".to_string(), line: 11 });
    assert_eq!(case.surfaces[0].properties.boundary.as_ref().map(|b| b.line), Some(9));
    let problem = case.problem(&mesh()).unwrap();
    let conditions: Vec<(&str, Emissivity, Boundary)> =
        problem.surfaces.iter().map(|s| (s.name.as_str(), s.emissivity.clone(), s.boundary)).collect();
    assert_eq!(
        conditions,
        vec![
            ("hot", Emissivity::Gray(1.0), Boundary::Temperature(1000.0)),
            ("cold", Emissivity::Gray(0.8), Boundary::Temperature(300.0)),
            ("wall", Emissivity::Gray(0.8), Boundary::HeatFlux(0.0)),
        ]
    );
}

#[test]
fn parses_bands_and_closure() {
    let text = r#"mesh = "m.obj"
require_closed = true
closure_tolerance = 1e-6
bands = [3.0, 8.0]
[defaults]
emissivity = [0.2, 0.5, 0.9]
temperature = 500
"#;
    let problem = parse(text).unwrap().problem(&mesh()).unwrap();
    assert_eq!(problem.openings, Openings::RequireClosed { tolerance: 1e-6 });
    assert_eq!(problem.band_count(), 3);
    assert_eq!(problem.surfaces[2].emissivity, Emissivity::Banded(vec![0.2, 0.5, 0.9]));
}

#[test]
fn errors_name_file_line_and_cause() {
    let cases = [
        (
            GOOD.replace("name = \"cold\"", "name = \"cool\""),
            "11: surface \"cool\" is not in the mesh; its surfaces are: hot, cold, wall",
        ),
        (GOOD.replace("emissivity = 1\n", "emissivity = 1.5\n"), "8: emissivity 1.5 is outside (0, 1]"),
        (GOOD.replace("emissivity = 0.8", "emissivity = 0"), "4: emissivity 0 is outside (0, 1]"),
        (
            GOOD.replace("= 300.0", "= -4.0"),
            "12: temperature -4 K: give a finite temperature from 0 to 1e6 K",
        ),
        (
            GOOD.replace("= 300.0", "= 1e100"),
            "12: temperature 1e100 K: give a finite temperature from 0 to 1e6 K",
        ),
        (GOOD.replace("= 300.0", "= nan"), "12: surface.temperature = nan: give a finite number"),
        (
            GOOD.replace("emissivity = 1\n", "emissivity = \"high\"\n"),
            "8: invalid type: string \"high\", expected an emissivity: a number in (0, 1], or a list of one number per band",
        ),
        (
            GOOD.replace("temperature = 1000.0", "temperature = 1000.0\nheat_flux = 5"),
            "10: give either temperature or heat_flux, not both",
        ),
        (
            GOOD.replace("heat_flux = 0.0\n", ""),
            "1: mesh surfaces not in the case, and [defaults] gives no temperature or heat_flux: wall",
        ),
        (
            GOOD.replace("emissivity = 1\n", "emissivity = [0.5, 0.5]\n"),
            "8: a list of emissivities needs `bands = [...]` (edges in micrometres)",
        ),
        (
            GOOD.replace("name = \"cold\"", "name = \"hot\""),
            "11: surface \"hot\" is given twice (first on line 7)",
        ),
        (
            GOOD.replace("ambient_temperature", "ambient_temprature"),
            "2: unknown field `ambient_temprature`, expected one of `mesh`, `ambient_temperature`, `require_closed`, `closure_tolerance`, `bands`, `defaults`, `surface`",
        ),
        (
            GOOD.replace("mesh = \"duct.obj\"\n", "mesh = \"duct.obj\"\nbands = [5.0, 2.0]\n"),
            "2: bands: band edges must increase strictly: 5 µm then 2 µm",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(error(&text), expected);
    }
}

#[test]
fn surfaces_without_emissivity_or_condition_are_named() {
    let no_emissivity = GOOD.replace("emissivity = 0.8\n", "");
    assert_eq!(error(&no_emissivity), "9: surface \"cold\" has no emissivity, and [defaults] gives none");
    let neither = GOOD.replace("heat_flux = 0.0\n", "").replace("temperature = 1000.0\n", "")
        + "[[surface]]\nname = \"wall\"\nheat_flux = 0\n";
    assert_eq!(
        error(&neither),
        "5: surface \"hot\" has no temperature or heat_flux, and [defaults] gives none"
    );
}

#[test]
fn band_count_must_match() {
    let text = "mesh = \"m.obj\"\nbands = [4.0]\n[defaults]\nemissivity = [0.1, 0.2, 0.3]\nheat_flux = 0\n";
    assert_eq!(error(text), "4: 3 band emissivities given, but 1 edges make 2 bands");
}

#[test]
fn specular_fractions_come_from_the_surface_or_the_defaults() {
    let text = GOOD
        .replace("heat_flux = 0.0\n", "heat_flux = 0.0\nspecular_fraction = 0.25\n")
        .replace("name = \"hot\"\n", "name = \"hot\"\nspecular_fraction = 1\n");
    let problem = parse(&text).unwrap().problem(&mesh()).unwrap();
    let fractions: Vec<f64> = problem.surfaces.iter().map(|s| s.specular_fraction).collect();
    assert_eq!(fractions, vec![1.0, 0.25, 0.25]);
    // Without the field every surface is diffuse, as before.
    let diffuse = parse(GOOD).unwrap().problem(&mesh()).unwrap();
    assert!(diffuse.surfaces.iter().all(|s| s.specular_fraction == 0.0));
    assert_eq!(diffuse.surfaces[2].specular_reflectance(0), 0.0);
    assert!((problem.surfaces[2].specular_reflectance(0) - 0.25 * 0.2).abs() < 1e-15);
}

#[test]
fn bad_specular_fractions_name_file_and_line() {
    let with = |value: &str| {
        GOOD.replace("name = \"cold\"\n", &format!("name = \"cold\"\nspecular_fraction = {value}\n"))
    };
    let outside = "(the mirror-like share of the reflectivity 1 - emissivity)";
    assert_eq!(error(&with("-0.1")), format!("12: specular_fraction -0.1 is outside [0, 1] {outside}"));
    assert_eq!(error(&with("1.5")), format!("12: specular_fraction 1.5 is outside [0, 1] {outside}"));
    assert_eq!(error(&with("nan")), "12: surface.specular_fraction = nan: give a finite number");
    assert_eq!(error(&with("\"mirror\"")), "12: invalid type: string \"mirror\", expected f64");
    let banded = "mesh = \"m.obj\"\nbands = [4.0]\n[defaults]\nemissivity = [0.1, 0.2]\nheat_flux = 0\nspecular_fraction = 0.5\n";
    let message = error(banded);
    assert!(
        message
            .starts_with("6: surface \"hot\": specular_fraction > 0 with band emissivities is not supported"),
        "{message}"
    );
}
