//! The frames of `radiant animate`: which ones (`--frames A..B`), their
//! file names (`frames/%04d.png`) and the sequence's checkpoint.

use crate::failure::bad_input_msg;
use anyhow::Result;
use radiant::animation::{AnimatedScene, PosedSystem, Sequence};
use radiant::radiosity::{ProgressiveState, RadiosityScene};
use std::path::{Path, PathBuf};

/// Most frames one run may make.
const MAX_FRAMES: i64 = 1_000_000;

/// Frames `first..=last`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: i64,
    pub last: i64,
}

impl FrameRange {
    /// "A..B" (both included, 0 <= A <= B).
    pub fn parse(text: &str) -> Result<FrameRange> {
        let bad = || bad_input_msg(format!("--frames {text:?}: give A..B, whole numbers 0 <= A <= B"));
        let (a, b) = text.split_once("..").ok_or_else(bad)?;
        let (first, last) =
            (a.trim().parse::<i64>().map_err(|_| bad())?, b.trim().parse::<i64>().map_err(|_| bad())?);
        if first < 0 || last < first {
            return Err(bad());
        }
        if last - first >= MAX_FRAMES {
            return Err(bad_input_msg(format!("--frames {text:?}: at most {MAX_FRAMES} frames")));
        }
        Ok(FrameRange { first, last })
    }

    /// Frame 0 to the first frame at or after `end` seconds.
    pub fn until(end: f64, fps: f64) -> FrameRange {
        FrameRange { first: 0, last: ((end * fps - 1e-9).ceil().max(0.0) as i64).min(MAX_FRAMES - 1) }
    }
}

/// A frame file name with one `%d` or `%0Nd`.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePattern {
    prefix: String,
    width: usize,
    suffix: String,
}

impl FramePattern {
    /// The pattern of `path`; it must be a .png or .exr file name.
    pub fn parse(path: &Path) -> Result<FramePattern> {
        let text = path.to_str().ok_or_else(|| bad_input_msg(format!("{}: not UTF-8", path.display())))?;
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("png" | "exr")) {
            return Err(bad_input_msg(format!("-o {text}: frames are .png or .exr files")));
        }
        let bad = || {
            bad_input_msg(format!("-o {text}: give one %d or %0Nd for the frame number (frames/%04d.png)"))
        };
        let at = text.find('%').ok_or_else(bad)?;
        let rest = &text[at + 1..];
        let digits = rest.find('d').ok_or_else(bad)?;
        let spec = &rest[..digits];
        let width = match spec {
            "" => 0,
            _ if spec.starts_with('0') && spec.len() > 1 => spec[1..].parse::<usize>().map_err(|_| bad())?,
            _ => return Err(bad()),
        };
        let suffix = &rest[digits + 1..];
        if suffix.contains('%') || width > 12 {
            return Err(bad());
        }
        Ok(FramePattern { prefix: text[..at].to_owned(), width, suffix: suffix.to_owned() })
    }

    /// The file of frame `frame`.
    pub fn path(&self, frame: i64) -> PathBuf {
        PathBuf::from(format!("{}{frame:0width$}{}", self.prefix, self.suffix, width = self.width))
    }

    /// A file called `name` in the frames' directory.
    pub fn beside(&self, name: &str) -> PathBuf {
        let dir = self.path(0).parent().map(Path::to_path_buf).unwrap_or_default();
        dir.join(name)
    }
}

const MAGIC: &[u8; 8] = b"RADANIM1";

/// The sequence's checkpoint: the last frame written and its solution.
pub struct Checkpoint {
    pub path: PathBuf,
    pub fps: f64,
}

impl Checkpoint {
    fn bytes(&self, frame: i64, system: &RadiosityScene, state: &ProgressiveState) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&frame.to_le_bytes());
        out.extend_from_slice(&self.fps.to_le_bytes());
        out.extend_from_slice(&state.to_bytes(system));
        out
    }

    /// The frame and state bytes of a checkpoint file's contents.
    fn split(bytes: &[u8]) -> Option<(i64, f64, &[u8])> {
        let rest = bytes.strip_prefix(MAGIC.as_slice())?;
        let (frame, rest) = rest.split_first_chunk::<8>()?;
        let (fps, rest) = rest.split_first_chunk::<8>()?;
        Some((i64::from_le_bytes(*frame), f64::from_le_bytes(*fps), rest))
    }

    /// Writes frame `frame`'s solution, verified by reading it back; a
    /// failure is a warning (the sequence goes on).
    pub fn write(&self, frame: i64, system: &RadiosityScene, state: &ProgressiveState) {
        let verify = |bytes: &[u8]| {
            Checkpoint::split(bytes).is_some_and(|(f, _, rest)| {
                f == frame && ProgressiveState::from_bytes(rest, system).is_ok_and(|(_, s)| &s == state)
            })
        };
        if let Err(e) = radiant::io::write_verified(&self.path, &self.bytes(frame, system, state), verify) {
            crate::render_checkpoint::warn_unsaved(&e.into());
        }
    }

    /// Puts `sequence` after the checkpoint's frame and returns the first
    /// frame to make; any problem with the file is bad input naming it.
    pub fn resume(
        &self,
        sequence: &mut Sequence,
        posed: &PosedSystem,
        animated: &AnimatedScene,
        range: FrameRange,
    ) -> Result<i64> {
        let name = self.path.display();
        let bytes = radiant::io::input::read(&self.path)
            .map_err(|e| bad_input_msg(format!("{name}: cannot read the checkpoint to resume: {e}")))?;
        let (frame, fps, state) = Checkpoint::split(&bytes)
            .ok_or_else(|| bad_input_msg(format!("{name}: not a radiant animate checkpoint")))?;
        if fps != self.fps {
            return Err(bad_input_msg(format!("{name}: made with --fps {fps}, this run has {}", self.fps)));
        }
        if !(range.first..=range.last).contains(&(frame + 1)) {
            return Err(bad_input_msg(format!(
                "{name}: frame {frame} was the last written; nothing of --frames {}..{} follows it",
                range.first, range.last
            )));
        }
        let time = frame as f64 / fps;
        let system =
            posed.at(&animated.animation, time).map_err(|e| bad_input_msg(format!("{name}: {e}")))?;
        let (_, state) = ProgressiveState::from_bytes(state, &system)
            .map_err(|e| bad_input_msg(format!("{name}: {e} (frame {frame})")))?;
        state.check_options(&sequence.options_key()).map_err(|e| bad_input_msg(format!("{name}: {e}")))?;
        sequence.resume(time, state).map_err(|e| bad_input_msg(format!("{name}: {e}")))?;
        Ok(frame + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_and_ranges() {
        let p = FramePattern::parse(Path::new("out/f%04d.png")).unwrap();
        assert_eq!(p.path(7), PathBuf::from("out/f0007.png"));
        assert_eq!(p.beside("animate.ckpt"), PathBuf::from("out/animate.ckpt"));
        assert_eq!(FramePattern::parse(Path::new("%d.exr")).unwrap().path(12), PathBuf::from("12.exr"));
        for bad in ["f.png", "f%4d.png", "f%d%d.png", "f%04d.jpg", "f%0d.png"] {
            assert!(FramePattern::parse(Path::new(bad)).is_err(), "{bad}");
        }
        assert_eq!(FrameRange::parse("3..5").unwrap(), FrameRange { first: 3, last: 5 });
        for bad in ["5..3", "-1..2", "1", "a..b"] {
            assert!(FrameRange::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(FrameRange::until(2.0, 24.0), FrameRange { first: 0, last: 48 });
        assert_eq!(FrameRange::until(0.0, 24.0), FrameRange { first: 0, last: 0 });
    }
}
