//! The heat case file (TOML): parsed into a plain description that keeps
//! the line of every item, then matched against a mesh to build a
//! [`HeatProblem`]. The format is documented in docs/heat-case-format.md.
//!
//! ```toml
//! mesh = "enclosure.obj"        # relative to this file
//! ambient_temperature = 300.0   # K, seen through openings (default 0)
//! [defaults]
//! emissivity = 0.8
//! [[surface]]
//! name = "hot"
//! temperature = 1000.0
//! [[surface]]
//! name = "insulated"
//! heat_flux = 0.0
//! specular_fraction = 1.0     # a mirror-like reflector (default 0: diffuse)
//! ```

use super::banded::Bands;
use super::problem::{
    Boundary, Emissivity, HeatProblem, Openings, SPECULAR_BANDED, SurfaceCondition, check_band_emissivities,
    check_emissivity, check_heat_flux, check_specular_fraction, check_temperature,
};
use crate::geom::Mesh;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::Spanned;

/// Closure tolerance used by `require_closed` unless the case gives one:
/// largest |1 - Σ_j F_ij| accepted as closed.
pub const DEFAULT_CLOSURE_TOLERANCE: f64 = 1e-3;

/// A value with the 1-based line of the case file it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    pub value: T,
    pub line: usize,
}

/// Emissivity and known quantity given in one table (`[defaults]` or a
/// `[[surface]]`), each optional.
#[derive(Clone, Debug, PartialEq)]
pub struct Properties {
    /// Line of the table.
    pub line: usize,
    pub emissivity: Option<Located<Emissivity>>,
    pub boundary: Option<Located<Boundary>>,
    /// The mirror-like share of the reflectivity, in [0, 1].
    pub specular_fraction: Option<Located<f64>>,
}

/// One `[[surface]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceEntry {
    pub name: Located<String>,
    pub properties: Properties,
}

/// A parsed heat case: every value checked on its own, not yet against a
/// mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatCase {
    /// The case file (as given), named in every error.
    pub file: PathBuf,
    /// Mesh path, resolved against the case file's directory.
    pub mesh: Located<PathBuf>,
    /// Temperature (K) of black surroundings seen through openings.
    pub ambient_temperature: f64,
    pub openings: Openings,
    pub bands: Option<Located<Bands>>,
    pub defaults: Properties,
    pub surfaces: Vec<SurfaceEntry>,
}

/// A case file that cannot be read, parsed or matched with its mesh.
#[derive(Debug, Error)]
pub enum CaseError {
    #[error("{}: cannot read the case file: {source}", file.display())]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: {message}", file.display())]
    At { file: PathBuf, line: usize, message: String },
}

impl CaseError {
    /// The 1-based line the error points at (none for read errors).
    pub fn line(&self) -> Option<usize> {
        match self {
            CaseError::Read { .. } => None,
            CaseError::At { line, .. } => Some(*line),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    mesh: Spanned<String>,
    ambient_temperature: Option<Spanned<f64>>,
    require_closed: Option<Spanned<bool>>,
    closure_tolerance: Option<Spanned<f64>>,
    bands: Option<Spanned<Vec<f64>>>,
    defaults: Option<Spanned<RawProperties>>,
    #[serde(default)]
    surface: Vec<Spanned<RawSurface>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProperties {
    emissivity: Option<Spanned<RawEmissivity>>,
    temperature: Option<Spanned<f64>>,
    heat_flux: Option<Spanned<f64>>,
    specular_fraction: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSurface {
    name: Spanned<String>,
    emissivity: Option<Spanned<RawEmissivity>>,
    temperature: Option<Spanned<f64>>,
    heat_flux: Option<Spanned<f64>>,
    specular_fraction: Option<Spanned<f64>>,
}

enum RawEmissivity {
    Gray(f64),
    Banded(Vec<f64>),
}

/// A number or a list of numbers, with a message that says so (serde's
/// untagged enums say only "did not match any variant of untagged enum").
impl<'de> Deserialize<'de> for RawEmissivity {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = RawEmissivity;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an emissivity: a number in (0, 1], or a list of one number per band")
            }
            fn visit_f64<E>(self, v: f64) -> Result<RawEmissivity, E> {
                Ok(RawEmissivity::Gray(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<RawEmissivity, E> {
                Ok(RawEmissivity::Gray(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<RawEmissivity, E> {
                Ok(RawEmissivity::Gray(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<RawEmissivity, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                Ok(RawEmissivity::Banded(values))
            }
        }
        d.deserialize_any(Visitor)
    }
}

/// Parsing state: the text (for byte offset -> line) and the file name.
struct Source<'a> {
    file: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    fn line(&self, offset: usize) -> usize {
        1 + self.text.as_bytes()[..offset.min(self.text.len())].iter().filter(|&&b| b == b'\n').count()
    }

    fn line_of<T>(&self, item: &Spanned<T>) -> usize {
        self.line(item.span().start)
    }

    fn error(&self, line: usize, message: impl Into<String>) -> CaseError {
        CaseError::At { file: self.file.to_path_buf(), line, message: message.into() }
    }

    /// Checks a spanned value with `check`, locating the error.
    fn checked<T: Clone>(
        &self,
        item: &Spanned<T>,
        check: impl Fn(&T) -> Result<(), String>,
    ) -> Result<Located<T>, CaseError> {
        let line = self.line_of(item);
        check(item.get_ref()).map_err(|m| self.error(line, m))?;
        Ok(Located { value: item.get_ref().clone(), line })
    }
}

impl HeatCase {
    /// Reads and parses the case file at `file`.
    pub fn read(file: &Path) -> Result<HeatCase, CaseError> {
        let text = crate::io::input::read_to_string(file)
            .map_err(|source| CaseError::Read { file: file.to_path_buf(), source })?;
        HeatCase::parse(&text, file)
    }

    /// Parses case text; `file` names the case in errors and anchors the
    /// relative mesh path.
    pub fn parse(text: &str, file: &Path) -> Result<HeatCase, CaseError> {
        let source = Source { file, text };
        if let Some((offset, key, value)) = crate::scene::toml_finite::first_non_finite(text) {
            return Err(source.error(source.line(offset), format!("{key} = {value}: give a finite number")));
        }
        let raw: RawCase = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(1, |s| source.line(s.start));
            source.error(line, e.message().trim_end().to_string())
        })?;
        raw.into_case(&source)
    }

    /// Builds the problem for `mesh`: every case surface must be in the
    /// mesh, and every mesh surface needs an emissivity and a known
    /// quantity, from its entry or from `[defaults]`.
    pub fn problem(&self, mesh: &Mesh) -> Result<HeatProblem, CaseError> {
        let error = |line, message: String| CaseError::At { file: self.file.clone(), line, message };
        let known: Vec<&str> = mesh.surfaces().iter().map(|s| s.name.as_str()).collect();
        if let Some(entry) = self.surfaces.iter().find(|e| !known.contains(&e.name.value.as_str())) {
            let message = format!(
                "surface {:?} is not in the mesh; its surfaces are: {}",
                entry.name.value,
                known.join(", ")
            );
            return Err(error(entry.name.line, message));
        }
        let missing: Vec<&str> = known
            .iter()
            .copied()
            .filter(|name| self.entry(name).is_none() && self.defaults.boundary.is_none())
            .collect();
        if !missing.is_empty() {
            let message = format!(
                "mesh surfaces not in the case, and [defaults] gives no temperature or heat_flux: {}",
                missing.join(", ")
            );
            return Err(error(self.mesh.line, message));
        }
        let surfaces = known.iter().map(|name| self.condition(name)).collect::<Result<Vec<_>, _>>()?;
        Ok(HeatProblem {
            surfaces,
            bands: self.bands.as_ref().map(|b| b.value.clone()),
            ambient_temperature: self.ambient_temperature,
            openings: self.openings,
        })
    }

    fn entry(&self, name: &str) -> Option<&SurfaceEntry> {
        self.surfaces.iter().find(|e| e.name.value == name)
    }

    /// The condition of mesh surface `name`: its entry over the defaults.
    fn condition(&self, name: &str) -> Result<SurfaceCondition, CaseError> {
        let own = self.entry(name).map(|e| &e.properties);
        let line = own.map_or(self.defaults.line, |p| p.line);
        let pick = |f: fn(&Properties) -> bool| own.filter(|p| f(p)).unwrap_or(&self.defaults);
        let emissivity = pick(|p| p.emissivity.is_some()).emissivity.as_ref();
        let boundary = pick(|p| p.boundary.is_some()).boundary.as_ref();
        let specular = pick(|p| p.specular_fraction.is_some()).specular_fraction.as_ref();
        let missing = |what: &str| CaseError::At {
            file: self.file.clone(),
            line,
            message: format!("surface {name:?} has no {what}, and [defaults] gives none"),
        };
        let emissivity = emissivity.ok_or_else(|| missing("emissivity"))?.value.clone();
        let specular_fraction = specular.map_or(0.0, |s| s.value);
        if let (Some(s), Emissivity::Banded(_)) = (specular, &emissivity)
            && s.value > 0.0
        {
            let message = format!("surface {name:?}: {SPECULAR_BANDED}");
            return Err(CaseError::At { file: self.file.clone(), line: s.line, message });
        }
        Ok(SurfaceCondition {
            name: name.to_string(),
            emissivity,
            boundary: boundary.ok_or_else(|| missing("temperature or heat_flux"))?.value,
            specular_fraction,
        })
    }
}

impl RawCase {
    fn into_case(self, source: &Source) -> Result<HeatCase, CaseError> {
        let bands = self
            .bands
            .as_ref()
            .map(|b| {
                let line = source.line_of(b);
                Bands::new(b.get_ref().clone())
                    .map(|value| Located { value, line })
                    .map_err(|e| source.error(line, format!("bands: {e}")))
            })
            .transpose()?;
        let band_ref = bands.as_ref().map(|b| &b.value);
        let defaults = match &self.defaults {
            Some(d) => properties(source, source.line_of(d), &d.get_ref().as_fields(), band_ref)?,
            None => Properties { line: 1, emissivity: None, boundary: None, specular_fraction: None },
        };
        let surfaces = self.surfaces(source, band_ref)?;
        Ok(HeatCase {
            file: source.file.to_path_buf(),
            mesh: mesh_path(source, &self.mesh),
            ambient_temperature: match &self.ambient_temperature {
                Some(t) => source.checked(t, |t| check_temperature(*t))?.value,
                None => 0.0,
            },
            openings: self.openings(source)?,
            bands,
            defaults,
            surfaces,
        })
    }

    fn surfaces(&self, source: &Source, bands: Option<&Bands>) -> Result<Vec<SurfaceEntry>, CaseError> {
        let mut entries: Vec<SurfaceEntry> = Vec::with_capacity(self.surface.len());
        for s in &self.surface {
            let table = s.get_ref();
            let name = Located { value: table.name.get_ref().clone(), line: source.line_of(&table.name) };
            if let Some(first) = entries.iter().find(|e| e.name.value == name.value) {
                let message =
                    format!("surface {:?} is given twice (first on line {})", name.value, first.name.line);
                return Err(source.error(name.line, message));
            }
            let fields = Fields {
                emissivity: &table.emissivity,
                temperature: &table.temperature,
                heat_flux: &table.heat_flux,
                specular_fraction: &table.specular_fraction,
            };
            let properties = properties(source, source.line_of(s), &fields, bands)?;
            entries.push(SurfaceEntry { name, properties });
        }
        Ok(entries)
    }

    fn openings(&self, source: &Source) -> Result<Openings, CaseError> {
        let tolerance = match &self.closure_tolerance {
            Some(t) => {
                let check = |t: &f64| {
                    if *t >= 0.0 { Ok(()) } else { Err(format!("closure_tolerance {t} is not >= 0")) }
                };
                source.checked(t, check)?.value
            }
            None => DEFAULT_CLOSURE_TOLERANCE,
        };
        let closed = self.require_closed.as_ref().is_some_and(|c| *c.get_ref());
        Ok(if closed { Openings::RequireClosed { tolerance } } else { Openings::Allowed })
    }
}

/// The property fields shared by `[defaults]` and `[[surface]]`.
struct Fields<'a> {
    emissivity: &'a Option<Spanned<RawEmissivity>>,
    temperature: &'a Option<Spanned<f64>>,
    heat_flux: &'a Option<Spanned<f64>>,
    specular_fraction: &'a Option<Spanned<f64>>,
}

impl RawProperties {
    fn as_fields(&self) -> Fields<'_> {
        Fields {
            emissivity: &self.emissivity,
            temperature: &self.temperature,
            heat_flux: &self.heat_flux,
            specular_fraction: &self.specular_fraction,
        }
    }
}

fn properties(
    source: &Source,
    line: usize,
    f: &Fields,
    bands: Option<&Bands>,
) -> Result<Properties, CaseError> {
    let emissivity = f.emissivity.as_ref().map(|e| emissivity(source, e, bands)).transpose()?;
    let boundary = match (f.temperature, f.heat_flux) {
        (Some(_), Some(q)) => {
            return Err(source.error(source.line_of(q), "give either temperature or heat_flux, not both"));
        }
        (Some(t), None) => Some(source.checked(t, |t| check_temperature(*t))?),
        (None, Some(q)) => Some(source.checked(q, |q| check_heat_flux(*q))?),
        (None, None) => None,
    };
    let boundary = boundary.map(|b| Located {
        line: b.line,
        value: if f.temperature.is_some() {
            Boundary::Temperature(b.value)
        } else {
            Boundary::HeatFlux(b.value)
        },
    });
    let specular_fraction = f
        .specular_fraction
        .as_ref()
        .map(|s| source.checked(s, |s| check_specular_fraction(*s)))
        .transpose()?;
    Ok(Properties { line, emissivity, boundary, specular_fraction })
}

fn emissivity(
    source: &Source,
    e: &Spanned<RawEmissivity>,
    bands: Option<&Bands>,
) -> Result<Located<Emissivity>, CaseError> {
    let line = source.line_of(e);
    let value = match e.get_ref() {
        RawEmissivity::Gray(v) => check_emissivity(*v).map(|_| Emissivity::Gray(*v)),
        RawEmissivity::Banded(v) => check_band_emissivities(v, bands).map(|_| Emissivity::Banded(v.clone())),
    };
    value.map(|value| Located { value, line }).map_err(|m| source.error(line, m))
}

fn mesh_path(source: &Source, mesh: &Spanned<String>) -> Located<PathBuf> {
    let dir = source.file.parent().unwrap_or(Path::new(""));
    Located { value: dir.join(mesh.get_ref()), line: source.line_of(mesh) }
}

#[cfg(test)]
#[path = "case_tests.rs"]
mod tests;
