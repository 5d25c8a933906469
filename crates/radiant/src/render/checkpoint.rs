//! Render checkpoints: a film and the driver's [`Position`] on disk, so an
//! interrupted render resumes to the bit-identical image of an
//! uninterrupted one.
//!
//! Binary layout, format 2 (little endian): the magic `RADRND02`; the
//! scene fingerprint (u64, [`scene_fingerprint`]); the render options as
//! UTF-8 ([`options_key`]; u64 length, bytes); width, height (u32); the
//! position (pass u32, prepared u8, the pre-pass steps of each of the
//! [`MAX_PASSES`] passes u64, then waves, wave size, bands done: u32;
//! elapsed ns: u64); the layer count (u32) and per layer its name (u32
//! length, bytes), its kind (u8: 0 camera, 1 light) and light paths (u64),
//! then per pixel the Welford statistics (count u32; mean, M2: 3 f64 each)
//! and the splat sums (sum: 3 f64; weight: f64); the develop terms (u32
//! count; per term the layer index u32 and the superseding layer index
//! plus one, 0 for none, u32); and a CRC-32 of everything before it.
//! Floats are stored bit-exactly. The CRC makes a damaged file an error,
//! the fingerprint and the options key a file of another render one.
//! Both keys are spelled out field by field, never from a type's debug
//! text, so renaming a type does not orphan a checkpoint.

use super::film::{Film, FilmLayout, LayerKind, PixelStats, Splat, Term};
use super::filter::Filter;
use super::geometry::RenderScene;
use super::integrator::{Budget, MAX_PASSES, Position, RenderOptions, RenderState};
use crate::material::{Material, Rgb};
use std::time::Duration;
use thiserror::Error;

const MAGIC: &[u8; 6] = b"RADRND";
const VERSION: &[u8; 2] = b"02";

/// Bytes per pixel per layer: count, mean, M2, splat sum and weight.
const PIXEL_BYTES: usize = 4 + 6 * 8 + 4 * 8;

/// Why a render checkpoint cannot be used.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum CheckpointError {
    #[error("not a radiant render checkpoint (bad magic bytes)")]
    NotACheckpoint,
    #[error("render checkpoint format {0} is not supported (this radiant reads format 02)")]
    Version(String),
    #[error("the checkpoint is truncated or corrupt (size or checksum mismatch)")]
    Corrupt,
    /// A value that cannot come from a run (NaN or infinity) under a
    /// valid checksum: resuming would never converge.
    #[error("the checkpoint holds a value that is not finite (NaN or infinity); it cannot be resumed")]
    NonFinite,
    #[error("the checkpoint belongs to a different scene or camera (fingerprint mismatch)")]
    OtherScene,
    #[error(
        "the checkpoint was made with different render options: it has \"{saved}\", this run has \"{now}\"; resume with the options it was made with"
    )]
    OtherOptions { saved: String, now: String },
}

/// A decoded checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// [`scene_fingerprint`] of the scene rendered.
    pub scene: u64,
    /// [`options_key`] of the options it was rendered with.
    pub options: String,
    pub state: RenderState,
}

/// FNV-1a (64 bit) over a byte stream.
struct Fnv(u64);

impl Fnv {
    fn feed(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// A fingerprint of what the image depends on in `scene`: the triangles
/// (f32 vertices), each one's material and emission, the materials and
/// the camera (resolution included), FNV-1a over their exact bits.
pub fn scene_fingerprint(scene: &RenderScene) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for (t, triangle) in scene.triangles().iter().enumerate() {
        triangle.iter().flat_map(|v| v.to_array()).for_each(|x| h.feed(&x.to_le_bytes()));
        let info = scene.triangle(t as u32);
        h.feed(&info.material.to_le_bytes());
        info.emission.to_array().iter().for_each(|x| h.feed(&x.to_le_bytes()));
    }
    for m in scene.materials() {
        let (name, numbers) = material_numbers(m);
        h.feed(name.as_bytes());
        numbers.iter().for_each(|x| h.feed(&x.to_le_bytes()));
    }
    let c = scene.camera();
    h.feed(c.fov_axis().name().as_bytes());
    let numbers = [c.eye().to_array(), c.target().to_array(), c.up().to_array()].concat();
    numbers.iter().chain(&[c.fov_deg()]).for_each(|x| h.feed(&x.to_le_bytes()));
    h.feed(&c.width().to_le_bytes());
    h.feed(&c.height().to_le_bytes());
    h.0
}

/// A material's model name and parameters (reflectances band by band).
fn material_numbers(m: &Material) -> (&'static str, Vec<f64>) {
    match m {
        Material::Lambertian(l) => ("lambertian", l.reflectance.to_array().to_vec()),
        Material::Mirror(r) => ("mirror", r.reflectance.to_array().to_vec()),
        Material::Dielectric(d) => ("dielectric", vec![d.ior]),
        Material::Phong(p) => {
            ("phong", [p.kd().to_array(), p.ks().to_array(), [p.exponent(), 0.0, 0.0]].concat())
        }
        Material::Ward(w) => {
            let (ax, ay) = w.alpha();
            ("ward", [w.rho_d().to_array(), w.rho_s().to_array(), [ax, ay, 0.0]].concat())
        }
        Material::SandfordRobertson(m) => (
            "sandford-robertson",
            [m.rho_d().to_array(), m.epsilon().to_array(), [m.b(), m.e(), 0.0]].concat(),
        ),
        // Microfacet, composite and textured models: every parameter is in
        // their debug text (a bitmap by its file name).
        other => ("material", format!("{other:?}").bytes().map(f64::from).collect()),
    }
}

/// The render options the image depends on, as text: the integrator's
/// key, the seed, the filter and the kind of budget (with the adaptive
/// criterion). A sample or time budget's amount is not part of it: a
/// resumed render may go on to more samples or for more time.
pub fn options_key(options: &RenderOptions) -> String {
    let budget = match options.budget {
        Budget::Samples(_) => "samples".to_string(),
        Budget::Time(_) => "time".to_string(),
        Budget::Adaptive(a) => format!("adaptive {} {}..{}", a.accuracy, a.min_samples, a.max_samples),
    };
    let filter = match options.filter {
        Filter::Box => "box".to_string(),
        Filter::Gaussian { stddev } => format!("gaussian {stddev}"),
        Filter::Tent { radius } => format!("tent {radius}"),
        Filter::Mitchell { b, c } => format!("mitchell {b} {c}"),
        Filter::Lanczos { lobes } => format!("lanczos {lobes}"),
    };
    format!("{} seed {} filter {filter} {budget}", options.integrator.key(), options.seed)
}

impl Checkpoint {
    /// The checkpoint bytes of `film` at `position`, for the scene and
    /// options keyed `scene` and `options`.
    pub fn encode(scene: u64, options: &str, film: &Film, position: Position) -> Vec<u8> {
        let pixels = film.width() as usize * film.height() as usize;
        let mut out =
            Vec::with_capacity(64 + options.len() + film.layers().len() * (16 + pixels * PIXEL_BYTES));
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(VERSION);
        out.extend_from_slice(&scene.to_le_bytes());
        out.extend_from_slice(&(options.len() as u64).to_le_bytes());
        out.extend_from_slice(options.as_bytes());
        for x in [film.width(), film.height(), position.pass] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.push(position.prepared as u8);
        position.prepass.iter().for_each(|n| out.extend_from_slice(&n.to_le_bytes()));
        for x in [position.waves, position.wave_size, position.bands_done] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        let nanos = u64::try_from(position.elapsed.as_nanos()).unwrap_or(u64::MAX);
        out.extend_from_slice(&nanos.to_le_bytes());
        out.extend_from_slice(&(film.layers().len() as u32).to_le_bytes());
        for layer in film.layers() {
            out.extend_from_slice(&(layer.name().len() as u32).to_le_bytes());
            out.extend_from_slice(layer.name().as_bytes());
            out.push(match layer.kind() {
                LayerKind::Camera => 0,
                LayerKind::Light => 1,
            });
            out.extend_from_slice(&layer.light_paths().to_le_bytes());
            for (p, s) in layer.pixels().iter().zip(layer.splats()) {
                out.extend_from_slice(&p.count().to_le_bytes());
                let rgb = [p.mean(), p.m2(), s.sum].into_iter().flat_map(|c| c.to_array());
                for x in rgb.chain([s.weight]) {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        let layout = film.layout();
        let index = |name: &str| layout.layers.iter().position(|(n, _)| n == name).unwrap_or(0) as u32;
        out.extend_from_slice(&(layout.develop.len() as u32).to_le_bytes());
        for t in &layout.develop {
            out.extend_from_slice(&index(&t.layer).to_le_bytes());
            out.extend_from_slice(&t.unless.as_ref().map_or(0, |u| index(u) + 1).to_le_bytes());
        }
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// Reads bytes made by [`Checkpoint::encode`].
    pub fn decode(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let head = MAGIC.len() + VERSION.len();
        if bytes.len() < head || &bytes[..MAGIC.len()] != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        if &bytes[MAGIC.len()..head] != VERSION {
            return Err(CheckpointError::Version(String::from_utf8_lossy(&bytes[MAGIC.len()..head]).into()));
        }
        let body = bytes.len().checked_sub(4).filter(|&n| n >= head).ok_or(CheckpointError::Corrupt)?;
        let (body, crc) = bytes.split_at(body);
        if crc32fast::hash(body).to_le_bytes() != crc {
            return Err(CheckpointError::Corrupt);
        }
        let mut r = Reader { bytes: body, at: head };
        let scene = r.u64()?;
        let options_len = usize::try_from(r.u64()?).map_err(|_| CheckpointError::Corrupt)?;
        let options = r.text(options_len)?;
        let [width, height, pass] = [r.u32()?, r.u32()?, r.u32()?];
        let prepared = match r.take::<1>()? {
            [0] => false,
            [1] => true,
            _ => return Err(CheckpointError::Corrupt),
        };
        let mut prepass = [0u64; MAX_PASSES];
        for n in &mut prepass {
            *n = r.u64()?;
        }
        let [waves, wave_size, bands_done] = [r.u32()?, r.u32()?, r.u32()?];
        let elapsed = Duration::from_nanos(r.u64()?);
        let position = Position { pass, prepared, prepass, waves, wave_size, bands_done, elapsed };
        let film = r.film(width, height)?;
        if r.at != body.len() {
            return Err(CheckpointError::Corrupt);
        }
        Ok(Checkpoint { scene, options, state: RenderState { film, position } })
    }

    /// Refuses a checkpoint of another scene or other options.
    pub fn check(&self, scene: u64, options: &str) -> Result<(), CheckpointError> {
        if self.scene != scene {
            return Err(CheckpointError::OtherScene);
        }
        if self.options != options {
            return Err(CheckpointError::OtherOptions { saved: self.options.clone(), now: options.into() });
        }
        Ok(())
    }
}

/// Reads the little-endian fields of a checkpoint body, any shortfall
/// being corruption.
struct Reader<'b> {
    bytes: &'b [u8],
    at: usize,
}

impl<'b> Reader<'b> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], CheckpointError> {
        let end =
            self.at.checked_add(N).filter(|&e| e <= self.bytes.len()).ok_or(CheckpointError::Corrupt)?;
        let out = self.bytes[self.at..end].try_into().map_err(|_| CheckpointError::Corrupt)?;
        self.at = end;
        Ok(out)
    }

    fn u32(&mut self) -> Result<u32, CheckpointError> {
        self.take().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, CheckpointError> {
        self.take().map(u64::from_le_bytes)
    }

    fn rgb(&mut self) -> Result<Rgb, CheckpointError> {
        let [r, g, b] = [self.u64()?, self.u64()?, self.u64()?].map(f64::from_bits);
        Ok(Rgb { r, g, b })
    }

    fn text(&mut self, n: usize) -> Result<String, CheckpointError> {
        let end =
            self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or(CheckpointError::Corrupt)?;
        let text = std::str::from_utf8(&self.bytes[self.at..end]).map_err(|_| CheckpointError::Corrupt)?;
        self.at = end;
        Ok(text.to_string())
    }

    /// The layers of a `width` x `height` film and its develop terms;
    /// sizes are checked against the bytes left before anything is
    /// allocated.
    fn film(&mut self, width: u32, height: u32) -> Result<Film, CheckpointError> {
        let pixels = (width as usize).checked_mul(height as usize).ok_or(CheckpointError::Corrupt)?;
        let count = self.u32()? as usize;
        let left = self.bytes.len() - self.at;
        let layer_bytes = pixels.checked_mul(PIXEL_BYTES).and_then(|n| n.checked_add(13));
        if layer_bytes.and_then(|n| n.checked_mul(count)).is_none_or(|n| n > left) {
            return Err(CheckpointError::Corrupt);
        }
        let mut layers = Vec::with_capacity(count);
        for _ in 0..count {
            let name_len = self.u32()? as usize;
            let name = self.text(name_len)?;
            let kind = match self.take::<1>()? {
                [0] => LayerKind::Camera,
                [1] => LayerKind::Light,
                _ => return Err(CheckpointError::Corrupt),
            };
            let paths = self.u64()?;
            let mut data = Vec::with_capacity(pixels);
            for _ in 0..pixels {
                let count = self.u32()?;
                let (mean, m2, sum) = (self.rgb()?, self.rgb()?, self.rgb()?);
                let weight = f64::from_bits(self.u64()?);
                let values = [mean, m2, sum].into_iter().flat_map(|c| c.to_array()).chain([weight]);
                if !values.into_iter().all(f64::is_finite) {
                    return Err(CheckpointError::NonFinite);
                }
                data.push((PixelStats::from_parts(count, mean, m2), Splat { sum, weight }));
            }
            layers.push((name, kind, paths, data));
        }
        let terms = self.u32()? as usize;
        if terms.checked_mul(8).is_none_or(|n| n > self.bytes.len() - self.at) {
            return Err(CheckpointError::Corrupt);
        }
        let name = |k: u32| layers.get(k as usize).map(|l| l.0.clone()).ok_or(CheckpointError::Corrupt);
        let mut develop = Vec::with_capacity(terms);
        for _ in 0..terms {
            let (layer, unless) = (self.u32()?, self.u32()?);
            let unless = if unless == 0 { None } else { Some(name(unless - 1)?) };
            develop.push(Term { layer: name(layer)?, unless });
        }
        let layout =
            FilmLayout { layers: layers.iter().map(|(n, kind, _, _)| (n.clone(), *kind)).collect(), develop };
        let mut film = Film::with_layout(width, height, &layout).map_err(|_| CheckpointError::Corrupt)?;
        for (name, _, paths, data) in &layers {
            let layer = film.layer_mut(name).ok_or(CheckpointError::Corrupt)?;
            layer.add_light_paths(*paths);
            for (k, (p, s)) in data.iter().enumerate() {
                layer.pixels_mut()[k] = *p;
                layer.splats_mut()[k] = *s;
            }
        }
        Ok(film)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::accel::Bvh;
    use crate::render::{Flow, Start, render_from};

    /// The built-in Cornell box at `w` x `h` (an odd height leaves a
    /// half band at the bottom).
    pub(crate) fn small_box(w: u32, h: u32) -> RenderScene {
        let scene = crate::scene::builtin_scene("cornell-box").unwrap();
        let camera = scene.camera().with_size(w, h).unwrap();
        RenderScene::new(&scene.with_camera(camera))
    }

    fn options(spp: u32) -> RenderOptions {
        RenderOptions { budget: Budget::Samples(spp), seed: 3, ..RenderOptions::default() }
    }

    /// Renders `scene` in a pool of `threads` from `start`, stopping at
    /// report `stop_at` (never when 0).
    fn run(
        scene: &RenderScene,
        opts: &RenderOptions,
        threads: usize,
        start: Start,
        stop_at: usize,
    ) -> RenderState {
        let bvh = Bvh::new(scene.triangles());
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut reports = 0;
        let mut stop = |_: &crate::render::Progress, _: &Film| {
            reports += 1;
            if reports == stop_at { Flow::Stop } else { Flow::Continue }
        };
        let out = pool.install(|| render_from(scene, &bvh, opts, start, &mut stop)).unwrap();
        RenderState { film: out.film, position: out.position }
    }

    /// Stopped inside a wave (every chunk reports), written, read back and
    /// resumed on another thread count, a render ends bit-identical to an
    /// uninterrupted one: same samples per pixel in the same order, same
    /// splat additions in the same band order.
    #[test]
    fn resumed_render_is_bit_identical_to_an_uninterrupted_one() {
        let scene = small_box(24, 21);
        let opts = options(12);
        let whole = run(&scene, &opts, 2, Start::default(), 0);
        let every_chunk = Start { from: None, report_every: Duration::ZERO, ..Start::default() };
        let cut = run(&scene, &opts, 2, every_chunk, 9);
        assert!(cut.position.bands_done > 0, "stopped between waves: {:?}", cut.position);
        assert_ne!(cut.film, whole.film);
        let (key, fp) = (options_key(&opts), scene_fingerprint(&scene));
        let bytes = Checkpoint::encode(fp, &key, &cut.film, cut.position);
        let read = Checkpoint::decode(&bytes).unwrap();
        assert_eq!(read.state, cut);
        read.check(fp, &key).unwrap();
        let resumed = run(&scene, &opts, 1, Start { from: Some(read.state), ..Start::default() }, 0);
        assert_eq!(resumed.film, whole.film);
        assert_eq!(resumed.position.waves, whole.position.waves);
    }

    #[test]
    fn damaged_or_foreign_checkpoints_are_refused() {
        let scene = small_box(8, 6);
        let opts = options(2);
        let state = run(&scene, &opts, 1, Start::default(), 0);
        let (key, fp) = (options_key(&opts), scene_fingerprint(&scene));
        let bytes = Checkpoint::encode(fp, &key, &state.film, state.position);
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 4;
        assert_eq!(Checkpoint::decode(&flipped).err(), Some(CheckpointError::Corrupt));
        assert_eq!(Checkpoint::decode(&bytes[..bytes.len() - 7]).err(), Some(CheckpointError::Corrupt));
        assert_eq!(Checkpoint::decode(&bytes[..9]).err(), Some(CheckpointError::Corrupt));
        assert_eq!(Checkpoint::decode(b"hello").err(), Some(CheckpointError::NotACheckpoint));
        let mut other_version = bytes.clone();
        other_version[6..8].copy_from_slice(b"07");
        assert_eq!(Checkpoint::decode(&other_version).err(), Some(CheckpointError::Version("07".into())));
        let read = Checkpoint::decode(&bytes).unwrap();
        // More samples are the same render; another seed or size is not.
        assert_eq!(options_key(&options(50)), key);
        let reseeded = options_key(&RenderOptions { seed: 4, ..opts });
        assert!(matches!(read.check(fp, &reseeded), Err(CheckpointError::OtherOptions { .. })));
        let wider = scene_fingerprint(&small_box(9, 6));
        assert_eq!(read.check(wider, &key).err(), Some(CheckpointError::OtherScene));
    }

    /// Row 20 of issue 13 (render side): a value that is not finite under
    /// a valid checksum is refused, not resumed.
    #[test]
    fn regression_row20_non_finite_checkpoint_refused() {
        let scene = small_box(4, 3);
        let opts = options(2);
        let mut state = run(&scene, &opts, 1, Start::default(), 0);
        let layer = state.film.layer_mut(crate::render::FINAL_LAYER).unwrap();
        layer.splats_mut()[5].sum.g = f64::INFINITY;
        let bytes = Checkpoint::encode(1, "k", &state.film, state.position);
        assert_eq!(Checkpoint::decode(&bytes).err(), Some(CheckpointError::NonFinite));
    }
}
