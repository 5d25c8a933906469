//! Animated scenes and their progressive solutions (Rushmeier 1990's
//! progress report: "progressive refinement solutions can also be generated
//! for animated sequences"; temporal filtering lets each frame use a
//! coarser spatial sampling).
//!
//! - [`track`], [`motion`]: keyframed transforms of surfaces, point and
//!   spot lights and the camera; [`keys`]: their TOML format;
//! - [`pose`]: a scene and its radiosity system at a time;
//! - [`update`], [`rows`], [`window`]: each frame's solution from the
//!   previous one by shooting only the change; [`sequence`]: frames solved in turn;
//! - [`filter`]: temporal filters of element radiosities or pixels;
//! - [`slide`]: the `cornell-slide` built-in.

pub mod filter;
pub mod keys;
pub mod motion;
pub mod pose;
pub mod rows;
pub mod sequence;
pub mod slide;
pub mod track;
pub mod update;
pub mod window;

pub use filter::{FilterKind, TemporalFilter};
pub use keys::{load_animated, load_animated_scene, parse_animated_scene};
pub use motion::{Animation, Local, Motion, Target, Trs, TrsTracks};
pub use pose::{AnimatedScene, PoseError, PosedSystem};
pub use rows::{CachedShooter, RowCache};
pub use sequence::{FrameReport, Sequence, SequenceError, SequenceOptions, Start};
pub use slide::{BUILTIN_ANIMATIONS, builtin_animation, cornell_slide};
pub use track::{Interpolation, Track, TrackError};
pub use update::{
    CachedSystem, UpdateReport, carry_over, carry_over_windowed, changed_rows, emitted_power, shot_radiosity,
};
pub use window::Window;
