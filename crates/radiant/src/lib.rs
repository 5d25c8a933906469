//! radiant: progressive radiant energy transfer.
//!
//! The library behind the `radiant` program: planar polygon geometry,
//! hemi-cube and independent radiation form factors, and (in later modules)
//! radiosity, radiation heat transfer and image synthesis. It reads and writes
//! files only in `scene` (loaders) and `io` (writers); solvers never touch
//! the file system.

pub mod accel;
pub mod animation;
pub mod fit;
pub mod formfactor;
pub mod geom;
pub mod heat;
pub mod io;
pub mod limits;
pub mod material;
pub mod progress;
pub mod radiosity;
pub mod render;
pub mod scene;
