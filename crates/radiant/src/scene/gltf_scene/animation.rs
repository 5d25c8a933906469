//! glTF animations as radiant's keyframed rigid motions
//! ([`crate::animation::Motion`]): the node TRS channels (`translation`,
//! `rotation`, `scale`) of every animation in the file, played together
//! from t = 0 s.
//!
//! - Samplers: `STEP`, `LINEAR` (rotations by spherical linear
//!   interpolation) and `CUBICSPLINE` (each key's in-tangent, value and
//!   out-tangent; glTF 2.0 spec, appendix C) map to the tracks of
//!   [`crate::animation::Track`]; key times are seconds, values hold before
//!   the first key and after the last. Rotations may be floats or
//!   normalised integers (spec 3.11.2).
//! - Motions: every mesh node, point or spot light and the camera whose
//!   path from the scene root has an animated node moves by that chain of
//!   local transforms (keyed where a channel targets the node, its own
//!   rest transform elsewhere) times the inverse of its rest world
//!   transform, so the rest pose is the file's static node transforms.
//! - Not rigid, so not read: morph target `weights` channels and skins
//!   (joints follow nothing); each is a warning naming it. Channels of
//!   nodes outside the scene, and animated directional lights (radiant's
//!   directional light has no node to follow), are warned and ignored.
//!
//! Errors name the animation and channel ("animation 0 channel 2: ...").

use super::ElementError;
use crate::animation::{Animation, Interpolation, Local, Motion, Target, Track, Trs, TrsTracks};
use crate::geom::SurfaceId;
use glam::{DAffine3, DMat4, DQuat, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::animation::Property;
use gltf::animation::util::ReadOutputs;
use std::collections::BTreeMap;

/// What the node walk placed, by node: what an animation can move.
#[derive(Default)]
pub(super) struct Placed {
    /// Each node's parent in the scene's tree (`None`: a root or not in
    /// the scene), and whether it is in the scene.
    pub(super) parents: Vec<Option<usize>>,
    pub(super) in_scene: Vec<bool>,
    /// Each node's local transform.
    pub(super) locals: Vec<DMat4>,
    /// The surfaces each mesh node made.
    pub(super) surfaces: Vec<(usize, Vec<SurfaceId>)>,
    /// Point and spot lights: (node, emitter index); directional lights
    /// by node.
    pub(super) lights: Vec<(usize, usize)>,
    pub(super) directional: Vec<usize>,
    pub(super) camera: Option<usize>,
}

/// The keyed nodes of a file: node index to its tracks.
type Keyed = BTreeMap<usize, TrsTracks>;

/// The animation of a glTF file and its warnings (module docs).
pub(super) fn read_animation(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    placed: &Placed,
) -> Result<(Animation, Vec<String>), ElementError> {
    let mut warnings = Vec::new();
    for node in document.nodes().filter(|n| n.skin().is_some()) {
        warnings.push(format!(
            "node {}: skins are not rigid motions; the skin is ignored (rest pose)",
            node.index()
        ));
    }
    let count = document.animations().count();
    if count > 1 {
        warnings.push(format!("the file has {count} animations; they play together from t = 0"));
    }
    let mut keyed = Keyed::new();
    for animation in document.animations() {
        for channel in animation.channels() {
            let element = format!("animation {} channel {}", animation.index(), channel.index());
            let node = channel.target().node();
            let property = channel.target().property();
            if property == Property::MorphTargetWeights {
                warnings.push(format!(
                    "{element}: morph target weights of node {} are not a rigid motion; ignored",
                    node.index()
                ));
                continue;
            }
            if !placed.in_scene.get(node.index()).copied().unwrap_or(false) {
                warnings.push(format!("{element}: node {} is not in the scene; ignored", node.index()));
                continue;
            }
            let tracks = keyed.entry(node.index()).or_insert_with(|| TrsTracks {
                rest: rest_trs(placed.locals[node.index()]),
                translation: None,
                rotation: None,
                scale: None,
            });
            read_channel(&channel, buffers, tracks).map_err(|e| (element, e))?;
        }
    }
    let animation = motions(placed, &keyed, &mut warnings);
    Ok((animation, warnings))
}

/// A node's rest transform as translation, rotation and scale.
fn rest_trs(local: DMat4) -> Trs {
    let (scale, rotation, translation) = local.to_scale_rotation_translation();
    Trs { translation, rotation, scale }
}

/// Refuses accessors the gltf crate's reader would misread or panic on.
fn check_accessors(channel: &gltf::animation::Channel) -> Result<(), String> {
    let sampler = channel.sampler();
    let (input, output) = (sampler.input(), sampler.output());
    if (input.dimensions(), input.data_type()) != (Dimensions::Scalar, DataType::F32) {
        return Err(format!("input accessor {} must be Scalar F32 key times", input.index()));
    }
    let ok = match channel.target().property() {
        Property::Translation | Property::Scale => {
            (output.dimensions(), output.data_type()) == (Dimensions::Vec3, DataType::F32)
        }
        Property::Rotation => {
            output.dimensions() == Dimensions::Vec4
                && (output.data_type() == DataType::F32
                    || (output.normalized()
                        && matches!(
                            output.data_type(),
                            DataType::I8 | DataType::U8 | DataType::I16 | DataType::U16
                        )))
        }
        Property::MorphTargetWeights => true,
    };
    if !ok {
        return Err(format!(
            "output accessor {} is {:?} {:?}, not what a {:?} channel holds",
            output.index(),
            output.dimensions(),
            output.data_type(),
            channel.target().property()
        ));
    }
    Ok(())
}

/// Reads one TRS channel into its node's tracks.
fn read_channel(
    channel: &gltf::animation::Channel,
    buffers: &[gltf::buffer::Data],
    tracks: &mut TrsTracks,
) -> Result<(), String> {
    check_accessors(channel)?;
    let reader = channel.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
    let outside = "an accessor lies outside its buffer";
    let times: Vec<f64> = reader.read_inputs().ok_or(outside)?.map(f64::from).collect();
    let interpolation = channel.sampler().interpolation();
    let vec3 = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
    match reader.read_outputs().ok_or(outside)? {
        ReadOutputs::Translations(values) => {
            tracks.translation = Some(track(times, values.map(vec3).collect(), interpolation)?);
        }
        ReadOutputs::Scales(values) => {
            tracks.scale = Some(track(times, values.map(vec3).collect(), interpolation)?);
        }
        ReadOutputs::Rotations(values) => {
            let quat = |q: [f32; 4]| DQuat::from_array(q.map(f64::from));
            tracks.rotation = Some(track(times, values.into_f32().map(quat).collect(), interpolation)?);
        }
        ReadOutputs::MorphTargetWeights(_) => unreachable!("weights channels are skipped before"),
    }
    Ok(())
}

/// A track of `values` at `times` by a glTF sampler's interpolation; a
/// cubic spline's values come as (in-tangent, value, out-tangent) triples.
fn track<V: crate::animation::track::Keyed>(
    times: Vec<f64>,
    values: Vec<V>,
    interpolation: gltf::animation::Interpolation,
) -> Result<Track<V>, String> {
    use gltf::animation::Interpolation as G;
    let result = match interpolation {
        G::Step => Track::new(times, values, Interpolation::Step),
        G::Linear => Track::new(times, values, Interpolation::Linear),
        G::CubicSpline => {
            if values.len() != 3 * times.len() {
                return Err(format!(
                    "a CUBICSPLINE sampler needs 3 outputs per key: {} for {} keys",
                    values.len(),
                    times.len()
                ));
            }
            let keys = values.chunks_exact(3).map(|k| (k[0], k[1], k[2])).collect();
            Track::cubic_spline(times, keys)
        }
    };
    result.map_err(|e| e.to_string())
}

/// The chain of local transforms from the root to `node`, or `None` when
/// no node on it is keyed.
fn chain(placed: &Placed, keyed: &Keyed, node: usize) -> Option<Motion> {
    let mut path = vec![node];
    let mut current = node;
    // At most one step per node: the walk that recorded the parents
    // refuses cycles, and the bound keeps it so.
    while let Some(parent) = placed.parents[current].filter(|_| path.len() <= placed.parents.len()) {
        path.push(parent);
        current = parent;
    }
    path.reverse();
    if !path.iter().any(|n| keyed.contains_key(n)) {
        return None;
    }
    let rest = path.iter().fold(DMat4::IDENTITY, |m, &n| m * placed.locals[n]);
    let chain = path
        .iter()
        .map(|n| match keyed.get(n) {
            Some(tracks) => Local::Keyed(Box::new(tracks.clone())),
            None => Local::Fixed(DAffine3::from_mat4(placed.locals[*n])),
        })
        .collect();
    Some(Motion { chain, rest_inverse: DAffine3::from_mat4(rest).inverse() })
}

/// The motions of everything placed below a keyed node.
fn motions(placed: &Placed, keyed: &Keyed, warnings: &mut Vec<String>) -> Animation {
    let mut motions = Vec::new();
    for (node, surfaces) in &placed.surfaces {
        if let Some(motion) = chain(placed, keyed, *node) {
            motions.push((Target::Surfaces(surfaces.clone()), motion));
        }
    }
    for &(node, emitter) in &placed.lights {
        if let Some(motion) = chain(placed, keyed, node) {
            motions.push((Target::Emitter(emitter), motion));
        }
    }
    for &node in &placed.directional {
        if chain(placed, keyed, node).is_some() {
            warnings
                .push(format!("node {node}: an animated directional light does not move (not supported)"));
        }
    }
    if let Some(motion) = placed.camera.and_then(|node| chain(placed, keyed, node)) {
        motions.push((Target::Camera, motion));
    }
    Animation { motions }
}
