//! `radiant heat --serve`: the solution shown on the geometry while it
//! converges, as Rushmeier, Baum & Hall (1991) propose for the
//! row-at-a-time Gauss-Seidel solution ("the solution can be displayed
//! ... the solutions could be stopped before convergence"), in the
//! preview server of `radiant radiosity --serve`.
//!
//! After every sweep the page gets the residual (plotted against the
//! sweep) and, at most four times a second, a frame: the heat flux of the
//! current iterate, q = J - H at every node, and for gray problems the
//! temperature (known, or from σT⁴ = J + q (1 - ε) / ε at known-flux
//! nodes), drawn in false colour through the `--image` cutaway camera on
//! the server's worker thread. Pause blocks the solver after the sweep;
//! "stop and save" ends it there and the command writes what it has.

use super::image::{false_colour, finite_range, value_image};
use crate::serve::{Gate, Picture, PictureJob, Preview, ServeArgs};
use anyhow::Result;
use radiant::geom::Mesh;
use radiant::heat::{self, Boundary, HeatProblem, HeatSolution, Nodes, STEFAN_BOLTZMANN};
use radiant::io::CellMesh;
use radiant::render::Camera;
use std::sync::Arc;

/// Preview picture size (pixels).
pub const WIDTH: u32 = 480;
pub const HEIGHT: u32 = 360;

/// The solver's side of the heat preview.
pub struct HeatPreview {
    preview: Preview,
    cells: Arc<CellMesh>,
    camera: Camera,
    /// The node of each patch.
    node_of_patch: Vec<usize>,
    /// Per node: boundary condition, gray emissivity and specular
    /// reflectance (band 0).
    conditions: Vec<(Boundary, f64, f64)>,
}

/// Per-node fields of one iterate: temperature (K; gray problems only)
/// and net heat flux leaving (W/m²).
struct Fields {
    temperature: Option<Vec<f64>>,
    heat_flux: Vec<f64>,
}

impl HeatPreview {
    /// Starts the server when `--serve` was given.
    pub fn start(
        serve: &ServeArgs,
        patches: &Mesh,
        problem: &HeatProblem,
        nodes: Nodes,
        camera: Camera,
        tolerance: f64,
    ) -> Result<Option<HeatPreview>> {
        let Some(preview) = Preview::start(serve, None)? else { return Ok(None) };
        preview.begin_heat(tolerance);
        let surface_of_patch = patches.patches().iter().map(|p| p.surface as usize);
        let (node_of_patch, surface_of_node): (Vec<usize>, Vec<usize>) = match nodes {
            Nodes::Surfaces => (surface_of_patch.collect(), (0..patches.surfaces().len()).collect()),
            Nodes::Patches => ((0..patches.patches().len()).collect(), surface_of_patch.collect()),
        };
        let condition = |s: usize| {
            let c = &problem.surfaces[s];
            (c.boundary, c.emissivity.in_band(0), c.specular_reflectance(0))
        };
        Ok(Some(HeatPreview {
            preview,
            cells: Arc::new(CellMesh::welded(patches)),
            camera,
            node_of_patch,
            conditions: surface_of_node.into_iter().map(condition).collect(),
        }))
    }

    /// Records a sweep and, when a frame is due, draws its iterate.
    pub fn sweep(&self, p: &heat::Progress) -> Gate {
        self.preview.sweep(p.iteration as u64, p.residual, || {
            let fields = iterate(&self.conditions, p.radiosity, p.irradiance, p.band_count == 1);
            self.job(fields)
        })
    }

    /// True when the user stopped the run from the page.
    pub fn ended_by_user(&self) -> bool {
        self.preview.ended_by_user()
    }

    /// Shows the solution (every node's temperature and heat flux) and
    /// "done".
    pub fn finish(&self, solution: &HeatSolution) {
        let node = |f: fn(&heat::NodeResult) -> f64| solution.node_results.iter().map(f).collect();
        let fields = Fields { temperature: Some(node(|r| r.temperature)), heat_flux: node(|r| r.heat_flux) };
        self.preview.picture(self.job(fields));
        self.preview.finish();
    }

    /// The drawing of `fields` per patch, for the worker.
    fn job(&self, fields: Fields) -> PictureJob {
        let per_patch =
            |node: Vec<f64>| -> Vec<f64> { self.node_of_patch.iter().map(|&k| node[k]).collect() };
        let mut named = Vec::new();
        if let Some(t) = fields.temperature {
            named.push(("temperature", "K", per_patch(t)));
        }
        named.push(("heat_flux", "W/m²", per_patch(fields.heat_flux)));
        let (cells, camera) = (self.cells.clone(), self.camera);
        Box::new(move || draw(&cells, &camera, named))
    }
}

/// The fields of an iterate from one band's J and H per node and the
/// nodes' (boundary, gray emissivity, specular reflectance): q of
/// [`heat::net_flux`], and with `gray` the temperature of
/// [`heat::known_flux_emissive_power`] at known-flux nodes.
fn iterate(conditions: &[(Boundary, f64, f64)], radiosity: &[f64], irradiance: &[f64], gray: bool) -> Fields {
    let heat_flux: Vec<f64> = conditions
        .iter()
        .zip(radiosity.iter().zip(irradiance))
        .map(|(&(_, _, rho), (&j, &h))| heat::net_flux(j, h, rho))
        .collect();
    let temperature = gray.then(|| {
        conditions
            .iter()
            .zip(radiosity)
            .map(|(&(boundary, e, rho), &j)| match boundary {
                Boundary::Temperature(t) => t,
                Boundary::HeatFlux(q) => {
                    (heat::known_flux_emissive_power(j, q, e, rho).max(0.0) / STEFAN_BOLTZMANN).powf(0.25)
                }
            })
            .collect()
    });
    Fields { temperature, heat_flux }
}

/// False-colour and value layers of each named per-cell field.
fn draw(
    cells: &CellMesh,
    camera: &Camera,
    named: Vec<(&'static str, &'static str, Vec<f64>)>,
) -> Option<Picture> {
    let mut picture = Picture { layers: Vec::new(), values: Vec::new(), legend: Vec::new() };
    for (name, unit, values) in named {
        let (low, high) = finite_range(&values);
        picture.layers.push((name.to_string(), false_colour(cells, &values, low, high, camera).ok()?));
        picture.values.push((format!("{name} ({unit})"), value_image(cells, &values, camera).ok()?));
        picture.legend.push(format!("{name}: {low:.6e} {unit} (dark) to {high:.6e} {unit} (bright)"));
    }
    Some(picture)
}

#[cfg(test)]
mod tests {
    use super::*;
    use radiant::formfactor::hemicube::{HemicubeEngine, HemicubeOptions};
    use radiant::heat::{Emissivity, Method, Openings, SolveOptions, SurfaceCondition};
    use radiant::progress::Flow;

    /// The unit cube: floor 1000 K (ε 0.8), ceiling 300 K (ε 0.6), the
    /// walls with given fluxes (ε 0.5; one of them heated).
    fn problem(mesh: &Mesh) -> HeatProblem {
        let condition = |(k, s): (usize, &radiant::geom::Surface)| {
            let (e, boundary) = match k {
                0 => (0.8, Boundary::Temperature(1000.0)),
                1 => (0.6, Boundary::Temperature(300.0)),
                2 => (0.5, Boundary::HeatFlux(2000.0)),
                _ => (0.5, Boundary::HeatFlux(0.0)),
            };
            SurfaceCondition {
                name: s.name.clone(),
                emissivity: Emissivity::Gray(e),
                boundary,
                specular_fraction: 0.0,
            }
        };
        let surfaces = mesh.surfaces().iter().enumerate().map(condition).collect();
        HeatProblem { surfaces, bands: None, ambient_temperature: 0.0, openings: Openings::Allowed }
    }

    #[test]
    fn the_last_sweeps_fields_are_the_solutions() {
        let mesh = radiant::scene::cube(radiant::scene::SurfaceMode::Groups);
        let problem = problem(&mesh);
        let engine =
            HemicubeEngine::new(&mesh, HemicubeOptions { resolution: 20, ..Default::default() }).unwrap();
        let options =
            SolveOptions { method: Method::GaussSeidel, tolerance: 1e-13, ..SolveOptions::default() };
        let mut last = (Vec::new(), Vec::new());
        let solution = heat::solve(&problem, &engine, &options, &mut |p| {
            last = (p.radiosity.to_vec(), p.irradiance.to_vec());
            Flow::Continue
        })
        .unwrap();
        let conditions: Vec<(Boundary, f64, f64)> =
            problem.surfaces.iter().map(|s| (s.boundary, s.emissivity.in_band(0), 0.0)).collect();
        let fields = iterate(&conditions, &last.0, &last.1, true);
        let temperature = fields.temperature.unwrap_or_default();
        for (k, r) in solution.node_results.iter().enumerate() {
            assert!((temperature[k] - r.temperature).abs() <= 1e-9 * r.temperature, "node {k}");
            assert!(
                (fields.heat_flux[k] - r.heat_flux).abs() <= 1e-7 * 1e4,
                "node {k}: {} vs {}",
                fields.heat_flux[k],
                r.heat_flux
            );
        }
        // The heated wall is hotter than the adiabatic ones.
        assert!(temperature[2] > temperature[3] && temperature[3] > 300.0);
        assert!(iterate(&conditions, &last.0, &last.1, false).temperature.is_none());
    }
}
