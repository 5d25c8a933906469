//! `radiant render --shard I/N`: a render split by image rows. The image
//! is cut at band boundaries ([`BAND_ROWS`] rows, the unit the renderer
//! schedules) into N blocks of about equal pixel count; shard I renders
//! the bands that reach its block (its own and those within the pixel
//! filter's radius, whose splats land in it), with the seeds and sample
//! indices of the whole render (every sample's stream is a function of
//! seed, pixel and sample index), merged in the same band order, so its
//! rows come out bit-identical to the whole render's. The part holds the
//! film in the checkpoint encoding; the merge takes each part's rows and
//! writes the images from the joined film.
//!
//! Only deterministic budgets shard: `--spp` and `--accuracy` (not
//! `--time`), and techniques without light paths (they splat anywhere).

use crate::failure::{InputContext, Stopped, bad_input_msg};
use crate::render::{Args, Plan};
use crate::render_output::Outputs;
use crate::render_watch::Watch;
use crate::shard::{Fnv, Header, Part, PartWriter, Shard, balanced_range};
use anyhow::Result;
use radiant::render::checkpoint::{Checkpoint, options_key, scene_fingerprint};
use radiant::render::{BAND_ROWS, Film, RenderScene, Start, render_scene};
use std::path::{Path, PathBuf};

/// The shard and its part path, after refusing what cannot be sharded.
pub fn target(args: &Args) -> Result<Option<(Shard, &Path)>> {
    let Some(shard) = args.shard.shard else { return Ok(None) };
    let refuse = |what: &str| Err(bad_input_msg(format!("--shard with {what}")));
    if args.time.is_some() {
        return refuse("--time: a time budget is not reproducible; give --spp");
    }
    if args.checkpoint.is_some() || args.resume.is_some() {
        return refuse("--checkpoint/--resume: rerun a failed shard with --shard-resume");
    }
    if args.stddev.is_some() || args.progress_every.is_some() || args.serve.serve.is_some() {
        return refuse("--stddev, --progress-every or --serve: a shard writes only its part");
    }
    match args.output.as_slice() {
        [path] => Ok(Some((shard, path.as_path()))),
        _ => refuse("several --output: give one, the part's path"),
    }
}

/// The image rows of shard `shard` of an image `height` rows high.
fn rows_of(height: u32, shard: Shard) -> std::ops::Range<u32> {
    let bands = (height as usize).div_ceil(BAND_ROWS);
    let block = balanced_range(&vec![1; bands], shard);
    let row = |band: usize| (band * BAND_ROWS).min(height as usize) as u32;
    row(block.start)..row(block.end)
}

/// Renders shard `shard` of `plan` into the part at `path`.
pub fn run(args: &Args, plan: &Plan, (shard, path): (Shard, &Path)) -> Result<()> {
    let scene = RenderScene::new(&plan.scene);
    let (fingerprint, key) = (scene_fingerprint(&scene), options_key(&plan.options));
    let options = format!("{key} budget {:?} exposure {}", plan.options.budget, args.exposure);
    let mut h = Fnv::default();
    h.text(concat!("radiant render ", env!("CARGO_PKG_VERSION")));
    if let Some(file) = &args.scene {
        h.file(file)?;
    }
    h.feed(&fingerprint.to_le_bytes()).text(&options);
    let height = plan.scene.camera().height();
    let rows = rows_of(height, shard);
    let header = Header {
        command: "render".into(),
        fingerprint: h.hex(),
        options,
        shard: shard.index,
        count: shard.count,
        start: rows.start as u64,
        end: rows.end as u64,
        total: height as u64,
        units: "image rows".into(),
    };
    if args.shard.shard_resume && crate::shard::already_done(path, &header, args.common.quiet) {
        return Ok(());
    }
    let no_images = Outputs::default();
    let view = (*plan.scene.camera(), plan.options.filter);
    let mut watch = Watch::new(args.common.quiet, None, &no_images, view);
    let start = Start { rows: Some(rows), ..Start::default() };
    let result = render_scene(&plan.scene, &plan.options, start, &mut watch);
    watch.finish();
    let output = result.input()?;
    if output.stopped {
        return Err(Stopped("interrupted: no part was written (run the shard again)".into()).into());
    }
    let mut part = PartWriter::create(path, &header)?;
    part.f64(args.exposure)?;
    part.write(&Checkpoint::encode(fingerprint, &key, &output.film, output.position))?;
    part.finish()?;
    crate::shard::report(&header, path, args.common.json, args.common.quiet)
}

/// Joins `parts` (sorted, complete) into one film and writes its images
/// at `out` (.exr, .png, .npy, or both .exr and .png for a name without
/// extension), as `radiant render -o OUT` would.
pub fn merge(parts: &[Part], out: &Path) -> Result<String> {
    let outputs = Outputs::for_paths(&[PathBuf::from(out)], None)?;
    let mut exposure = 0.0;
    let mut film: Option<Film> = None;
    for part in parts {
        let mut r = part.reader();
        exposure = r.f64()?;
        let checkpoint = Checkpoint::decode(r.rest())
            .map_err(|e| bad_input_msg(format!("{}: its film: {e}", part.path.display())))?;
        let piece = checkpoint.state.film;
        let whole = film.get_or_insert_with(|| piece.clone());
        if (whole.width(), whole.height(), whole.layout()) != (piece.width(), piece.height(), piece.layout())
        {
            return Err(bad_input_msg(format!(
                "{}: its film differs in size or layers",
                part.path.display()
            )));
        }
        let w = piece.width() as usize;
        let pixels = part.header.start as usize * w..part.header.end as usize * w;
        for layer in piece.layers() {
            let target = whole.layer_mut(layer.name()).ok_or_else(|| bad_input_msg("layers differ"))?;
            target.pixels_mut()[pixels.clone()].copy_from_slice(&layer.pixels()[pixels.clone()]);
            target.splats_mut()[pixels.clone()].copy_from_slice(&layer.splats()[pixels.clone()]);
        }
    }
    let film = film.ok_or_else(|| bad_input_msg("no parts"))?;
    outputs.write(&film, exposure)?;
    let names: Vec<String> = outputs.all().map(|p| p.display().to_string()).collect();
    Ok(format!("the {} x {} image {}", film.width(), film.height(), names.join(", ")))
}
