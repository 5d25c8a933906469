//! `radiant render --checkpoint/--resume`: reading and writing render
//! checkpoints ([`radiant::render::checkpoint`]) as the CLI needs them:
//! any problem with a file to resume is bad input (exit 2) naming it, and
//! a checkpoint is verified by reading it back before it replaces a file.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::render::checkpoint::{Checkpoint, options_key, scene_fingerprint};
use radiant::render::{Film, Position, RenderOptions, RenderScene, RenderState};
use std::path::Path;

/// Checkpoint written on an interrupt when no --checkpoint was given.
pub const DEFAULT_CHECKPOINT: &str = "render.ckpt";

/// Says that a checkpoint could not be written and that the run goes on
/// (render and radiosity alike: a full disk must not cost the run).
pub fn warn_unsaved(error: &anyhow::Error) {
    eprintln!("radiant: warning: {}; the run goes on without it", crate::failure::describe(error));
}

/// What ties a checkpoint to a render: the scene's fingerprint and the
/// options key.
pub struct Key {
    scene: u64,
    options: String,
}

impl Key {
    pub fn new(scene: &RenderScene, options: &RenderOptions) -> Key {
        Key { scene: scene_fingerprint(scene), options: options_key(options) }
    }

    /// Reads the state in `path`, refusing one of another render.
    pub fn read(&self, path: &Path) -> Result<RenderState> {
        let bad = |e: &dyn std::fmt::Display| bad_input_msg(format!("{}: {e}", path.display()));
        let bytes = radiant::io::input::read(path).map_err(|e| bad(&format!("cannot read: {e}")))?;
        let checkpoint = Checkpoint::decode(&bytes).map_err(|e| bad(&e))?;
        checkpoint.check(self.scene, &self.options).map_err(|e| bad(&e))?;
        Ok(checkpoint.state)
    }

    /// Writes `film` at `position` to `path` atomically, after checking
    /// that the bytes decode to the same state, so a good file is never
    /// replaced by a broken one.
    pub fn write(&self, path: &Path, film: &Film, position: Position) -> Result<()> {
        let bytes = Checkpoint::encode(self.scene, &self.options, film, position);
        let same = |bytes: &[u8]| {
            Checkpoint::decode(bytes).is_ok_and(|c| c.state.position == position && c.state.film == *film)
        };
        Ok(radiant::io::write_verified(path, &bytes, same)?)
    }
}
