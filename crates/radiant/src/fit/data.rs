//! Measured BRDF samples and the CSV reader.
//!
//! CSV layout: a header naming the columns, then one sample per line:
//! `theta_i,phi_i,theta_o,phi_o` (radians, polar angles in `[0, pi/2)`)
//! and either `value` (one band) or `r,g,b` (BRDF in 1/sr, `>= 0`), with
//! an optional `weight` (`>= 0`, default 1). Column order is free; blank
//! lines and lines starting with `#` are skipped. Every error names the
//! file and line.

use super::FitError;
use crate::geom::Vec3;
use crate::material::spherical;
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

/// One measured BRDF value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfSample {
    /// Direction towards the light (local frame, `z` = normal).
    pub wi: Vec3,
    /// Direction towards the detector.
    pub wo: Vec3,
    /// BRDF per band (1/sr); only the first `bands` entries are used.
    pub value: [f64; 3],
    /// Weight in the point-wise criteria.
    pub weight: f64,
}

impl BrdfSample {
    /// A sample from the four angles (radians).
    pub fn from_angles(angles: [f64; 4], value: [f64; 3], weight: f64) -> BrdfSample {
        let [ti, pi, to, po] = angles;
        BrdfSample { wi: spherical(ti.cos(), pi), wo: spherical(to.cos(), po), value, weight }
    }
}

/// A set of measurements in one or three bands.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    /// 1 (`value`) or 3 (`r,g,b`).
    pub bands: usize,
    pub samples: Vec<BrdfSample>,
    /// In-plane scans for the lobe criterion, when the data has them
    /// explicitly (tabulated data); otherwise they are found among
    /// `samples` (see [`super::lobe::find_scans`]).
    pub scans: Option<Vec<super::Scan>>,
}

/// Where the columns are.
struct Columns {
    angles: [usize; 4],
    values: Vec<usize>,
    weight: Option<usize>,
    count: usize,
}

const ANGLE_NAMES: [&str; 4] = ["theta_i", "phi_i", "theta_o", "phi_o"];

fn columns(header: &str, at: &dyn Fn(String) -> FitError) -> Result<Columns, FitError> {
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_ascii_lowercase()).collect();
    let find = |name: &str| names.iter().position(|n| n == name);
    for (k, n) in names.iter().enumerate() {
        let known =
            ANGLE_NAMES.contains(&n.as_str()) || ["value", "r", "g", "b", "weight"].contains(&n.as_str());
        if !known {
            return Err(at(format!(
                "unknown column {n:?} (column {}); expected theta_i,phi_i,theta_o,phi_o, then value or r,g,b, \
                 and optionally weight",
                k + 1
            )));
        }
        if names[..k].contains(n) {
            return Err(at(format!("column {n:?} appears twice")));
        }
    }
    let mut angles = [0; 4];
    for (slot, name) in angles.iter_mut().zip(ANGLE_NAMES) {
        *slot = find(name).ok_or_else(|| at(format!("missing column {name:?}")))?;
    }
    let values = match (find("value"), find("r"), find("g"), find("b")) {
        (Some(v), None, None, None) => vec![v],
        (None, Some(r), Some(g), Some(b)) => vec![r, g, b],
        (None, None, None, None) => {
            return Err(at("missing the BRDF column: give `value` or `r,g,b`".into()));
        }
        _ => return Err(at("give either `value` or all of `r,g,b`, not a mix".into())),
    };
    Ok(Columns { angles, values, weight: find("weight"), count: names.len() })
}

fn parse_row(line: &str, cols: &Columns, at: &dyn Fn(String) -> FitError) -> Result<BrdfSample, FitError> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != cols.count {
        return Err(at(format!("{} fields, the header has {}", fields.len(), cols.count)));
    }
    let number = |k: usize, what: &str| -> Result<f64, FitError> {
        let v: f64 = fields[k].parse().map_err(|_| at(format!("{what}: {:?} is not a number", fields[k])))?;
        if v.is_finite() { Ok(v) } else { Err(at(format!("{what} is {v}, not a finite number"))) }
    };
    let mut angles = [0.0; 4];
    for (k, name) in ANGLE_NAMES.iter().enumerate() {
        angles[k] = number(cols.angles[k], name)?;
    }
    for (k, name) in [(0, "theta_i"), (2, "theta_o")] {
        if !(0.0..FRAC_PI_2).contains(&angles[k]) {
            return Err(at(format!(
                "{name} = {} rad is not in [0, pi/2) (angles are in radians)",
                angles[k]
            )));
        }
    }
    let mut value = [0.0; 3];
    for (b, &k) in cols.values.iter().enumerate() {
        value[b] = number(k, "BRDF value")?;
        if value[b] < 0.0 {
            return Err(at(format!("negative BRDF value {}", value[b])));
        }
    }
    if cols.values.len() == 1 {
        value = [value[0]; 3];
    }
    let weight = match cols.weight {
        Some(k) => number(k, "weight")?,
        None => 1.0,
    };
    if weight < 0.0 {
        return Err(at(format!("negative weight {weight}")));
    }
    Ok(BrdfSample::from_angles(angles, value, weight))
}

/// Parses CSV text; `path` only names the file in errors.
pub fn parse_csv(text: &str, path: &Path) -> Result<Measurements, FitError> {
    let mut lines =
        text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (header_index, header) =
        lines.next().ok_or_else(|| FitError::at(path, 1, "empty file: expected a header and samples"))?;
    let cols = columns(header, &|m| FitError::at(path, header_index + 1, m))?;
    let mut samples = Vec::new();
    for (index, line) in lines {
        samples.push(parse_row(line, &cols, &|m| FitError::at(path, index + 1, m))?);
    }
    if samples.is_empty() {
        return Err(FitError::at(path, header_index + 1, "no samples after the header"));
    }
    if samples.iter().all(|s| s.weight == 0.0) {
        return Err(FitError::at(path, header_index + 1, "every sample has weight 0"));
    }
    Ok(Measurements { bands: cols.values.len(), samples, scans: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Measurements, FitError> {
        parse_csv(text, Path::new("m.csv"))
    }

    fn message(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn reads_one_and_three_bands_in_any_column_order() {
        let m =
            parse("# comment\ntheta_i,phi_i,theta_o,phi_o,value\n0.1,0,0.2,3.14,0.5\n\n0.3,0,0.3,3.1,2\n")
                .unwrap();
        assert_eq!((m.bands, m.samples.len()), (1, 2));
        assert!((m.samples[0].wi.z - 0.1f64.cos()).abs() < 1e-15 && m.samples[1].value == [2.0; 3]);
        let m = parse("weight,b,g,r,phi_o,theta_o,phi_i,theta_i\n2,0.3,0.2,0.1,0,0.5,0,0.4\n").unwrap();
        assert_eq!((m.bands, m.samples[0].value, m.samples[0].weight), (3, [0.1, 0.2, 0.3], 2.0));
        assert!((m.samples[0].wo.z - 0.5f64.cos()).abs() < 1e-15);
    }

    #[test]
    fn bad_input_names_file_and_line() {
        let h = "theta_i,phi_i,theta_o,phi_o,value\n";
        assert_eq!(message(""), "m.csv:1: empty file: expected a header and samples");
        assert_eq!(message(h), "m.csv:1: no samples after the header");
        assert!(message(&format!("{h}0.1,0,0.2,0,NaN\n")).starts_with("m.csv:2: BRDF value is NaN"));
        assert!(
            message(&format!("{h}0.1,0,0.2,0,1\n0.1,0,0.2,0,-1\n"))
                .starts_with("m.csv:3: negative BRDF value")
        );
        assert!(message(&format!("{h}0.1,0,0.2,0\n")).starts_with("m.csv:2: 4 fields, the header has 5"));
        assert!(message(&format!("{h}0.1,0,x,0,1\n")).contains("m.csv:2: theta_o: \"x\" is not a number"));
        assert!(
            message(&format!("{h}45,0,0.2,0,1\n")).contains("m.csv:2: theta_i = 45 rad is not in [0, pi/2)")
        );
        assert!(message("theta_i,phi_i,theta_o,value\n").starts_with("m.csv:1: missing column \"phi_o\""));
        assert!(message("theta_i,phi_i,theta_o,phi_o\n").contains("missing the BRDF column"));
        assert!(message("theta_i,phi_i,theta_o,phi_o,r,g\n").contains("not a mix"));
        assert!(message("theta_i,phi_i,theta_o,phi_o,value,deg\n").contains("unknown column \"deg\""));
        assert!(
            message(&format!("{}1,0,1,0,1,0\n", h.trim_end().to_owned() + ",weight\n")).contains("weight 0")
        );
    }
}
