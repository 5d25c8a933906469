//! The checks every command runs before its work: outputs that can be
//! written, and sizes within [`radiant::limits`] (refused with exit code
//! 2 before anything large is allocated).

use crate::failure::{bad_input, bad_input_msg};
use anyhow::Result;
use radiant::geom::{Mesh, Subdivision};
use radiant::limits::Limits;
use std::path::Path;

/// Fails (exit 2) when any of `paths` could not be written, naming it:
/// a temporary file is created beside each and removed.
pub fn writable<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<()> {
    for path in paths {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            let why = format!("{}: the directory {} does not exist", path.display(), dir.display());
            return Err(bad_input_msg(why));
        }
        radiant::io::check_writable(path).map_err(bad_input)?;
    }
    Ok(())
}

/// Refuses a subdivision of `mesh` into too many patches, or into
/// patches split into too many elements (`elements` x `elements` each).
pub fn subdivision(mesh: &Mesh, patches: Subdivision, elements: u32, flags: &str) -> Result<()> {
    let count = mesh.subdivided_count(patches);
    let hint = format!("give coarser {flags}");
    let limits = Limits::default();
    limits.patches(count, &hint).map_err(bad_input)?;
    let elements = count.saturating_mul(u128::from(elements).pow(2));
    limits.patches(elements, &hint).map_err(|e| bad_input_msg(format!("receiving elements: {e}")))
}

/// Refuses a dense n x n surface matrix that would not fit (the Python
/// bindings' dense view factors; the CLI streams a .npz instead).
pub fn dense_matrix(n: usize) -> Result<()> {
    Limits::default().dense_matrix(n, "give fewer surfaces (surfaces=\"groups\")").map_err(bad_input)
}

/// Refuses an image of `width` x `height` pixels and `layers` film layers
/// that would not fit.
pub fn image(width: u32, height: u32, layers: usize) -> Result<()> {
    Limits::default().image(width, height, layers).map_err(bad_input)
}
