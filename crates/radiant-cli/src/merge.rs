//! `radiant merge PARTS... -o OUT`: joins the parts of a sharded run
//! (`--shard I/N` of viewfactors, heat or render) into exactly the file
//! one machine would have written, after checking that they are the N
//! shards of one run: same command, inputs and options (the fingerprint),
//! same N, every index once.

use crate::Common;
use crate::failure::bad_input_msg;
use crate::shard::Part;
use anyhow::Result;
use std::path::PathBuf;

pub const EXAMPLES: &str = "Examples:
  radiant viewfactors mesh.obj --shard 0/2 -o part0.vfs      # on one machine
  radiant viewfactors mesh.obj --shard 1/2 -o part1.vfs      # on another
  radiant merge part0.vfs part1.vfs -o F.npy                 # = radiant viewfactors mesh.obj -o F.npy
  radiant heat case.toml --shard 0/4 -o hf0.part             # ... 1/4, 2/4, 3/4
  radiant merge hf*.part -o .vfcache && radiant heat case.toml --cache .vfcache -o results.csv
  radiant render --spp 256 --shard 0/8 -o r0.part            # ... 7/8
  radiant merge r*.part -o box                               # box.exr + box.png";

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The partial files, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// What one machine would have written: viewfactors' matrix (.csv,
    /// .npy, .txt, .npz, by extension), heat's factor cache directory (as
    /// given to --cache), render's image(s) (.exr, .png, .npy, or a name
    /// without extension for both .exr and .png).
    #[arg(long, short)]
    pub output: PathBuf,
    #[command(flatten)]
    pub common: Common,
}

pub fn run(args: Args) -> Result<()> {
    let mut parts = args.parts.iter().map(|p| Part::read(p)).collect::<Result<Vec<_>>>()?;
    check_complete(&mut parts)?;
    let first = &parts[0].header;
    let what = match first.command.as_str() {
        "viewfactors" => {
            crate::preflight::writable([args.output.as_path()])?;
            crate::viewfactors::shard::merge(&parts, &args.output)?
        }
        "heat" => crate::heat::shard::merge(&parts, &args.output)?,
        "render" => crate::render_shard::merge(&parts, &args.output)?,
        other => {
            return Err(bad_input_msg(format!(
                "{}: parts of an unknown command {other:?}",
                parts[0].path.display()
            )));
        }
    };
    if args.common.json {
        println!(
            "{}",
            serde_json::json!({"command": first.command, "parts": parts.len(), "fingerprint": first.fingerprint, "wrote": what})
        );
    }
    if !args.common.quiet {
        eprintln!(
            "merged {} shards of {} (inputs {}): wrote {what}",
            parts.len(),
            first.command,
            first.fingerprint
        );
    }
    Ok(())
}

/// Refuses parts that are not the N shards of one run (exit code 2, naming
/// the files) and sorts them by index.
fn check_complete(parts: &mut [Part]) -> Result<()> {
    same_run(parts)?;
    let count = parts[0].header.count;
    parts.sort_by_key(|p| p.header.shard);
    if let Some(w) = parts.windows(2).find(|w| w[0].header.shard == w[1].header.shard) {
        return Err(bad_input_msg(format!(
            "duplicate shard: {} and {} are both shard {}/{count}",
            w[0].path.display(),
            w[1].path.display(),
            w[0].header.shard,
        )));
    }
    if parts.len() as u32 != count {
        let have: Vec<u32> = parts.iter().map(|p| p.header.shard).collect();
        let missing: Vec<String> =
            (0..count).filter(|k| !have.contains(k)).take(20).map(|k| k.to_string()).collect();
        return Err(bad_input_msg(format!(
            "missing shard(s) {} of {count}: got {} of the {count} parts",
            missing.join(", "),
            parts.len()
        )));
    }
    contiguous(parts)
}

/// Refuses parts of different commands, inputs, options or shard counts.
fn same_run(parts: &[Part]) -> Result<()> {
    let (first, rest) = parts.split_first().ok_or_else(|| bad_input_msg("no parts given"))?;
    let h = &first.header;
    for p in rest {
        let o = &p.header;
        if o.command != h.command || o.fingerprint != h.fingerprint {
            return Err(bad_input_msg(format!(
                "{} and {} are shards of different runs (inputs or options differ): {} {} [{}] vs {} {} [{}]",
                first.path.display(),
                p.path.display(),
                h.command,
                h.fingerprint,
                h.options,
                o.command,
                o.fingerprint,
                o.options
            )));
        }
        if o.count != h.count {
            return Err(bad_input_msg(format!(
                "mismatched shard counts: {} is shard {}/{}, {} is shard {}/{}",
                first.path.display(),
                h.shard,
                h.count,
                p.path.display(),
                o.shard,
                o.count
            )));
        }
    }
    Ok(())
}

/// Refuses sorted parts whose ranges do not tile their units.
fn contiguous(parts: &[Part]) -> Result<()> {
    let total = parts[0].header.total;
    let mut at = 0;
    for p in parts.iter() {
        if p.header.start != at || p.header.end < p.header.start || p.header.total != total {
            return Err(bad_input_msg(format!(
                "{}: its {} {}..{} of {} do not follow the previous shard's (which end at {at})",
                p.path.display(),
                p.header.units,
                p.header.start,
                p.header.end,
                p.header.total
            )));
        }
        at = p.header.end;
    }
    if at != total {
        return Err(bad_input_msg(format!("the parts cover {} {at} of {total}", parts[0].header.units)));
    }
    Ok(())
}
