//! Snapshots of a progressive solution, so an interrupted run can resume and
//! reach the same numbers as an uninterrupted one.
//!
//! Binary layout, format 2 (little endian): the magic `RADPRR02`; the scene
//! fingerprint (u64); the solver options as UTF-8 (u64 length, bytes); band
//! count, shots, element count (u64 each); the initial unshot power (f64);
//! the element mesh, since adaptive subdivision changes it during a run
//! (per element: patch u32, level u8, vertex count u8, then the vertices,
//! 3 f64 each); the radiosity (elements × bands) and unshot (patches ×
//! bands) arrays (f64); and a CRC-32 of everything before it. Bit-exact
//! floats make the resumed run identical; the CRC, the fingerprint and the
//! options make a corrupt or foreign file an error instead of a wrong
//! answer. Format 1 (`RADPRR01`, no element mesh) is refused.

use super::{Element, ProgressiveState, RadiosityScene};
use crate::geom::{Polygon, Vec3};
use thiserror::Error;

const MAGIC: &[u8; 6] = b"RADPRR";
const VERSION: &[u8; 2] = b"02";

/// Why a checkpoint cannot be used.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum CheckpointError {
    #[error("not a radiant radiosity checkpoint (bad magic bytes)")]
    NotACheckpoint,
    #[error(
        "checkpoint format {0} is not supported (this radiant reads format 02, which stores the element mesh); start the run again without --resume"
    )]
    Version(String),
    #[error("the checkpoint is truncated or corrupt (size or checksum mismatch)")]
    Corrupt,
    /// A value that cannot come from a run (NaN or infinity) under a
    /// valid checksum: resuming would never converge.
    #[error("the checkpoint holds a value that is not finite (NaN or infinity); it cannot be resumed")]
    NonFinite,
    #[error("the checkpoint belongs to a different scene (geometry or optics fingerprint mismatch)")]
    OtherScene,
    #[error(
        "the checkpoint was made with different solver options: it has \"{saved}\", this run has \"{now}\"; resume with the options it was made with"
    )]
    OtherOptions { saved: String, now: String },
}

impl ProgressiveState {
    /// The snapshot, with the element mesh of `scene` (the scene it is a
    /// state of), as bytes.
    pub fn to_bytes(&self, scene: &RadiosityScene) -> Vec<u8> {
        let elements = scene.elements().patches().len();
        let mut out =
            Vec::with_capacity(128 + 8 * (self.radiosity.len() + self.unshot.len() + 13 * elements));
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(VERSION);
        out.extend_from_slice(&self.fingerprint.to_le_bytes());
        out.extend_from_slice(&(self.options.len() as u64).to_le_bytes());
        out.extend_from_slice(self.options.as_bytes());
        for count in [scene.bands() as u64, self.shots, elements as u64] {
            out.extend_from_slice(&count.to_le_bytes());
        }
        out.extend_from_slice(&self.initial_unshot_power.to_le_bytes());
        for e in 0..elements {
            let element = scene.element(e);
            out.extend_from_slice(&element.patch.to_le_bytes());
            let vertices = element.polygon.vertices();
            out.extend_from_slice(&[element.level, vertices.len() as u8]);
            for x in vertices.iter().flat_map(|v| [v.x, v.y, v.z]) {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
        for x in self.radiosity.iter().chain(&self.unshot) {
            out.extend_from_slice(&x.to_le_bytes());
        }
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Reads a snapshot made by [`ProgressiveState::to_bytes`] for a run
    /// that started from `base`: the scene with the saved element mesh, and
    /// the state. Solver options are checked by the caller, who knows them
    /// (see [`ProgressiveState::check_options`]).
    pub fn from_bytes(
        bytes: &[u8],
        base: &RadiosityScene,
    ) -> Result<(RadiosityScene, ProgressiveState), CheckpointError> {
        if bytes.len() < MAGIC.len() + VERSION.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        let version = &bytes[MAGIC.len()..MAGIC.len() + VERSION.len()];
        if version != VERSION {
            return Err(CheckpointError::Version(String::from_utf8_lossy(version).into_owned()));
        }
        if bytes.len() < 4 {
            return Err(CheckpointError::Corrupt);
        }
        let (body, crc) = bytes.split_at(bytes.len() - 4);
        if crc32fast::hash(body).to_le_bytes() != crc {
            return Err(CheckpointError::Corrupt);
        }
        let mut r = Reader { bytes: body, at: MAGIC.len() + VERSION.len() };
        let fingerprint = r.u64()?;
        let options_len = r.len(1)?;
        let options =
            String::from_utf8(r.take(options_len)?.to_vec()).map_err(|_| CheckpointError::Corrupt)?;
        let (bands, shots, elements) = (r.u64()? as usize, r.u64()?, r.len(14)?);
        let initial_unshot_power = r.f64()?;
        if fingerprint != base.fingerprint() || bands != base.bands() {
            return Err(CheckpointError::OtherScene);
        }
        let elements = (0..elements).map(|_| r.element()).collect::<Result<Vec<_>, _>>()?;
        let scene = base.with_elements(&elements).map_err(|_| CheckpointError::Corrupt)?;
        let radiosity = r.floats(elements.len() * bands)?;
        let unshot = r.floats(scene.patches().patches().len() * bands)?;
        if r.at != body.len() {
            return Err(CheckpointError::Corrupt);
        }
        if !radiosity.iter().chain(&unshot).chain([&initial_unshot_power]).all(|x| x.is_finite()) {
            return Err(CheckpointError::NonFinite);
        }
        let state = ProgressiveState { shots, radiosity, unshot, initial_unshot_power, fingerprint, options };
        Ok((scene, state))
    }

    /// Refuses a state made with other solver options than `now`.
    pub fn check_options(&self, now: &str) -> Result<(), CheckpointError> {
        if self.options == now {
            return Ok(());
        }
        Err(CheckpointError::OtherOptions { saved: self.options.clone(), now: now.to_string() })
    }
}

/// Reads the little-endian fields of a checkpoint body, any shortfall
/// being corruption.
struct Reader<'b> {
    bytes: &'b [u8],
    at: usize,
}

impl<'b> Reader<'b> {
    fn take(&mut self, n: usize) -> Result<&'b [u8], CheckpointError> {
        let end =
            self.at.checked_add(n).filter(|&end| end <= self.bytes.len()).ok_or(CheckpointError::Corrupt)?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| CheckpointError::Corrupt)?))
    }

    fn f64(&mut self) -> Result<f64, CheckpointError> {
        self.u64().map(f64::from_bits)
    }

    /// A count of items of at least `min_size` bytes each, no more than
    /// the rest of the body can hold (so a corrupt count allocates nothing).
    fn len(&mut self, min_size: usize) -> Result<usize, CheckpointError> {
        let n = self.u64()?;
        let rest = (self.bytes.len() - self.at) / min_size;
        usize::try_from(n).ok().filter(|&n| n <= rest).ok_or(CheckpointError::Corrupt)
    }

    fn floats(&mut self, n: usize) -> Result<Vec<f64>, CheckpointError> {
        let bytes = self.take(n.checked_mul(8).ok_or(CheckpointError::Corrupt)?)?;
        Ok(bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default())).collect())
    }

    fn element(&mut self) -> Result<Element, CheckpointError> {
        let patch = u32::from_le_bytes(self.take(4)?.try_into().map_err(|_| CheckpointError::Corrupt)?);
        let [level, count] = self.take(2)?.try_into().map_err(|_| CheckpointError::Corrupt)?;
        let coordinates = self.floats(3 * count as usize)?;
        let vertices: Vec<Vec3> = coordinates.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
        let polygon = Polygon::new(&vertices).map_err(|_| CheckpointError::Corrupt)?;
        Ok(Element { polygon, patch, level })
    }
}

#[cfg(test)]
mod tests {
    use super::super::system::tests::cube_scene;
    use super::super::tests::DenseShooter;
    use super::super::{ProgressiveRefinement, StopRule};
    use super::*;
    use crate::progress::Flow;

    #[test]
    fn round_trips_bit_exactly_and_refuses_damage() {
        let scene = cube_scene([0.5, 0.25], 2);
        let shooter = DenseShooter::exact_cube(&scene);
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        prr.run(&StopRule { max_shots: Some(5), ..StopRule::default() }, |_, _| Flow::Continue);
        let bytes = prr.state().to_bytes(&scene);
        let (restored, state) = ProgressiveState::from_bytes(&bytes, &scene).unwrap();
        assert_eq!(&state, prr.state());
        assert_eq!(restored.elements(), scene.elements());
        let mut flipped = bytes.clone();
        flipped[70] ^= 1;
        assert_eq!(ProgressiveState::from_bytes(&flipped, &scene).err(), Some(CheckpointError::Corrupt));
        let cut = &bytes[..bytes.len() - 9];
        assert_eq!(ProgressiveState::from_bytes(cut, &scene).err(), Some(CheckpointError::Corrupt));
        let hello = ProgressiveState::from_bytes(b"hello", &scene).err();
        assert_eq!(hello, Some(CheckpointError::NotACheckpoint));
        let other = cube_scene([0.5, 0.26], 2);
        assert_eq!(ProgressiveState::from_bytes(&bytes, &other).err(), Some(CheckpointError::OtherScene));
        let mut old = bytes.clone();
        old[6..8].copy_from_slice(b"01");
        let err = ProgressiveState::from_bytes(&old, &scene).err();
        assert_eq!(err, Some(CheckpointError::Version("01".into())));
        assert!(state.check_options(&state.options).is_ok());
        assert!(matches!(state.check_options("hemicube R=10"), Err(CheckpointError::OtherOptions { .. })));
    }

    /// Row 20 of issue 13: a checkpoint whose checksum is valid but that
    /// holds an unshot value of infinity resumed and never converged; it
    /// is refused.
    #[test]
    fn regression_row20_non_finite_checkpoint_refused() {
        let scene = cube_scene([0.5, 0.25], 2);
        let shooter = DenseShooter::exact_cube(&scene);
        let mut prr = ProgressiveRefinement::new(&scene, &shooter);
        prr.run(&StopRule { max_shots: Some(2), ..StopRule::default() }, |_, _| Flow::Continue);
        for poison in [f64::INFINITY, f64::NAN] {
            let mut state = prr.state().clone();
            state.unshot[1] = poison;
            let bytes = state.to_bytes(&scene);
            assert_eq!(ProgressiveState::from_bytes(&bytes, &scene).err(), Some(CheckpointError::NonFinite));
        }
    }
}
