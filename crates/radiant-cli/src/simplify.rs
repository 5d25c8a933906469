//! `radiant simplify`: a scene's simplified version for indirect
//! illumination (Rushmeier, Patterson & Veerasamy 1993): normal surfaces
//! kept, clusters of complex surfaces replaced by boxes, isolated complex
//! surfaces dropped; written as OBJ (geometry, one group per surface) or
//! radiant TOML (with materials, emitters and camera), with a report.

use crate::Common;
use crate::failure::{InputContext, bad_input_msg};
use crate::render_gsii::SimplifyArgs;
use crate::render_output::{writable_dir, write_text};
use crate::scene_args::{SceneArgs, print_warnings};
use anyhow::Result;
use radiant::render::gsii::{SimplifyReport, simplify};
use radiant::scene;
use std::path::PathBuf;

pub const EXAMPLES: &str = "Examples:
  radiant simplify --builtin office -o office-simple.toml     # the simplified office, and its report
  radiant simplify scene.obj -o simple.obj --alpha 0.05 --json  # finer detail; the report as JSON";

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene file (any format `render` reads).
    pub scene: Option<PathBuf>,
    /// A built-in scene instead (see `render --builtin`).
    #[arg(long, conflicts_with = "scene")]
    pub builtin: Option<String>,
    /// The simplified scene: .obj (geometry) or .toml (radiant scene).
    #[arg(long, short)]
    pub output: PathBuf,
    #[command(flatten)]
    pub simplify: SimplifyArgs,
    #[command(flatten)]
    pub scene_args: SceneArgs,
    #[command(flatten)]
    pub common: Common,
}

pub fn run(args: Args) -> Result<()> {
    args.common.thread_pool()?;
    let options = args.simplify.options()?;
    let extension = args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let toml = match extension.as_deref() {
        Some("toml") => true,
        Some("obj") => false,
        _ => {
            return Err(bad_input_msg(format!(
                "-o {}: give a .obj or .toml file name",
                args.output.display()
            )));
        }
    };
    writable_dir(&args.output)?;
    let detailed = match (&args.scene, &args.builtin) {
        (Some(path), _) => {
            let loaded = scene::load(path, &args.scene_args.options()).input()?;
            print_warnings(&loaded.warnings, args.common.quiet);
            loaded.scene
        }
        (None, Some(name)) => scene::builtin_scene(name).input()?,
        (None, None) => return Err(bad_input_msg("give a scene file or --builtin NAME")),
    };
    let simplified = simplify(&detailed, &options).input()?;
    if toml {
        write_text(&args.output, &scene::write_scene(&simplified.scene))?;
    } else {
        radiant::io::write_obj(&args.output, simplified.scene.mesh()).input()?;
    }
    let report = simplified.report(&detailed);
    if args.common.json {
        println!("{}", serde_json::to_string(&report)?);
    } else if !args.common.quiet {
        print_report(&report);
        eprintln!("wrote {}", args.output.display());
    }
    Ok(())
}

fn print_report(r: &SimplifyReport) {
    eprintln!("L {:.4}  r_close {:.4}  A_min {:.4e}", r.length, r.r_close, r.a_min);
    eprintln!(
        "surfaces {}: normal {} ({:.4} area), complex {} ({:.4} area; {} dropped, {:.4} area), simple {} (box faces)",
        r.surfaces,
        r.normal_surfaces,
        r.normal_area,
        r.complex_surfaces,
        r.complex_area,
        r.dropped_surfaces,
        r.dropped_area,
        r.simple_surfaces
    );
    eprintln!("polygons: detailed {}, simplified {}", r.detailed_polygons, r.simplified_polygons);
    eprintln!(
        "{:<24} {:>6} {:>5} {:>10} {:>10} {:>6} {:>6}",
        "cluster", "group", "surf", "area", "box area", "rho", "box"
    );
    for c in &r.clusters {
        eprintln!(
            "{:<24} {:>6} {:>5} {:>10.4} {:>10.4} {:>6.3} {:>6.3}",
            c.name, c.from_group, c.surfaces, c.area, c.box_area, c.rho, c.box_rho
        );
    }
}
