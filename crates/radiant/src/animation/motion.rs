//! Motions: what moves (surfaces, a point or spot light, the camera) and
//! the transform it has at a time, relative to the scene as loaded (its
//! rest pose).
//!
//! A motion is a chain of local transforms, outermost first, each fixed or
//! keyed as translation T(t), rotation R(t) and scale S(t) composed
//! T R S (glTF 2.0 spec 3.5.3). Its world transform at time t is
//! M(t) = L_1(t) L_2(t) ... L_n(t) R⁻¹, where R⁻¹ undoes the chain's rest
//! value, so that the loaded positions are where the chain puts them at
//! rest: a glTF node's path from the root (R the rest world transform), or
//! the TOML format's keys about a pivot c, M(t) = Tr(c) T R S Tr(-c)
//! (R = identity: the keys are offsets from the loaded placement).

use super::track::Track;
use crate::geom::SurfaceId;
use glam::{DAffine3, DQuat, DVec3};

/// A translation, rotation and scale, composed T R S.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trs {
    pub translation: DVec3,
    pub rotation: DQuat,
    pub scale: DVec3,
}

impl Trs {
    pub const IDENTITY: Trs = Trs { translation: DVec3::ZERO, rotation: DQuat::IDENTITY, scale: DVec3::ONE };

    /// The affine map p ↦ T + R (S ∘ p).
    pub fn affine(&self) -> DAffine3 {
        DAffine3::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Keyed channels of one local transform; a channel without a track keeps
/// its rest value.
#[derive(Clone, Debug, PartialEq)]
pub struct TrsTracks {
    pub rest: Trs,
    pub translation: Option<Track<DVec3>>,
    pub rotation: Option<Track<DQuat>>,
    pub scale: Option<Track<DVec3>>,
}

impl TrsTracks {
    /// The local transform at time `t` (s).
    pub fn at(&self, t: f64) -> Trs {
        Trs {
            translation: self.translation.as_ref().map_or(self.rest.translation, |k| k.at(t)),
            rotation: self.rotation.as_ref().map_or(self.rest.rotation, |k| k.at(t)),
            scale: self.scale.as_ref().map_or(self.rest.scale, |k| k.at(t)),
        }
    }

    /// The time of the last key of any channel (0 without keys).
    pub fn end(&self) -> f64 {
        let ends = [
            self.translation.as_ref().map(Track::end),
            self.rotation.as_ref().map(Track::end),
            self.scale.as_ref().map(Track::end),
        ];
        ends.into_iter().flatten().fold(0.0, f64::max)
    }
}

/// One link of a motion's chain.
#[derive(Clone, Debug, PartialEq)]
pub enum Local {
    Fixed(DAffine3),
    /// Boxed: tracks are large beside a fixed link.
    Keyed(Box<TrsTracks>),
}

/// A chain of local transforms and the inverse of its rest value (module
/// docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    pub chain: Vec<Local>,
    pub rest_inverse: DAffine3,
}

impl Motion {
    /// The TOML format's motion: `tracks` (offsets from the loaded
    /// placement, rest = identity) about `pivot`.
    pub fn about_pivot(tracks: TrsTracks, pivot: DVec3) -> Motion {
        Motion {
            chain: vec![
                Local::Fixed(DAffine3::from_translation(pivot)),
                Local::Keyed(Box::new(tracks)),
                Local::Fixed(DAffine3::from_translation(-pivot)),
            ],
            rest_inverse: DAffine3::IDENTITY,
        }
    }

    /// M(t): from rest-pose world coordinates to those at time `t` (s).
    pub fn at(&self, t: f64) -> DAffine3 {
        let chain = self.chain.iter().fold(DAffine3::IDENTITY, |m, local| match local {
            Local::Fixed(f) => m * *f,
            Local::Keyed(k) => m * k.at(t).affine(),
        });
        chain * self.rest_inverse
    }

    /// The time of the last key in the chain.
    pub fn end(&self) -> f64 {
        self.chain
            .iter()
            .map(|l| match l {
                Local::Fixed(_) => 0.0,
                Local::Keyed(k) => k.end(),
            })
            .fold(0.0, f64::max)
    }
}

/// What a motion moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// These surfaces (and the area emitters on them).
    Surfaces(Vec<SurfaceId>),
    /// A point or spot light, by its index in the scene's emitters.
    Emitter(usize),
    Camera,
}

/// The moving parts of a scene; everything else stays as loaded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Animation {
    pub motions: Vec<(Target, Motion)>,
}

impl Animation {
    /// The time of the last key (s): where the animation comes to rest.
    pub fn end(&self) -> f64 {
        self.motions.iter().map(|(_, m)| m.end()).fold(0.0, f64::max)
    }

    /// True when nothing is keyed.
    pub fn is_static(&self) -> bool {
        self.motions.is_empty()
    }

    /// The transform of every surface at time `t` (`None`: at rest), for a
    /// mesh of `surfaces` surfaces.
    pub fn surface_transforms(&self, surfaces: usize, t: f64) -> Vec<Option<DAffine3>> {
        let mut out = vec![None; surfaces];
        for (target, motion) in &self.motions {
            if let Target::Surfaces(ids) = target {
                let m = motion.at(t);
                ids.iter().for_each(|&s| out[s as usize] = Some(m));
            }
        }
        out
    }

    /// The transform of the camera at time `t`, if it moves.
    pub fn camera_transform(&self, t: f64) -> Option<DAffine3> {
        self.motions.iter().find(|(target, _)| *target == Target::Camera).map(|(_, m)| m.at(t))
    }

    /// The transform of emitter `k` at time `t`, if it moves.
    pub fn emitter_transform(&self, k: usize, t: f64) -> Option<DAffine3> {
        self.motions.iter().find(|(target, _)| *target == Target::Emitter(k)).map(|(_, m)| m.at(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::track::Interpolation;
    use approx::assert_relative_eq;

    fn keyed_rotation() -> TrsTracks {
        let rotation = Track::new(
            vec![0.0, 1.0],
            vec![DQuat::IDENTITY, DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2)],
            Interpolation::Linear,
        )
        .unwrap();
        TrsTracks { rest: Trs::IDENTITY, translation: None, rotation: Some(rotation), scale: None }
    }

    #[test]
    fn a_pivot_motion_turns_about_its_pivot_and_is_the_identity_at_rest() {
        let pivot = DVec3::new(1.0, 0.0, 1.0);
        let motion = Motion::about_pivot(keyed_rotation(), pivot);
        assert_eq!(motion.at(0.0).transform_point3(DVec3::new(2.0, 3.0, 1.0)), DVec3::new(2.0, 3.0, 1.0));
        let p = motion.at(1.0).transform_point3(DVec3::new(2.0, 3.0, 1.0));
        // A quarter turn about +y through the pivot: +x offset goes to -z.
        assert_relative_eq!(p.x, 1.0, epsilon = 1e-12);
        assert_relative_eq!(p.z, 0.0, epsilon = 1e-12);
        assert_relative_eq!(motion.at(1.0).transform_point3(pivot).distance(pivot), 0.0, epsilon = 1e-12);
        assert_eq!(motion.end(), 1.0);
    }

    #[test]
    fn a_node_chain_is_relative_to_its_rest_pose() {
        // A parent keyed in rotation, a child fixed 2 along +x: at rest the
        // world transform is the rest chain, so M(rest) = identity.
        let child = DAffine3::from_translation(DVec3::new(2.0, 0.0, 0.0));
        let rest = child;
        let motion = Motion {
            chain: vec![Local::Keyed(Box::new(keyed_rotation())), Local::Fixed(child)],
            rest_inverse: rest.inverse(),
        };
        assert_relative_eq!(
            motion.at(0.0).transform_point3(DVec3::new(2.0, 1.0, 0.0)).distance(DVec3::new(2.0, 1.0, 0.0)),
            0.0,
            epsilon = 1e-12
        );
        // After the quarter turn the child's origin is at (0, 0, -2).
        let moved = motion.at(1.0).transform_point3(DVec3::new(2.0, 0.0, 0.0));
        assert_relative_eq!(moved.distance(DVec3::new(0.0, 0.0, -2.0)), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn an_animation_gives_each_target_its_transform() {
        let motion = Motion::about_pivot(keyed_rotation(), DVec3::ZERO);
        let animation = Animation {
            motions: vec![(Target::Surfaces(vec![1, 3]), motion.clone()), (Target::Camera, motion)],
        };
        let transforms = animation.surface_transforms(4, 1.0);
        assert!(transforms[0].is_none() && transforms[2].is_none());
        assert!(transforms[1].is_some() && transforms[3].is_some());
        assert!(animation.camera_transform(0.5).is_some());
        assert!(animation.emitter_transform(0, 0.5).is_none());
        assert_eq!(animation.end(), 1.0);
    }
}
