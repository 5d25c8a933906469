//! The two ways a patch shoots to the elements: from the source side
//! through a hemi-cube at the patch (Cohen, Chen, Wallace & Greenberg 1988)
//! and from the receiver side with an analytic factor at each element
//! (Hall & Rushmeier 1993; Wallace, Elmquist & Haines 1989; Baum et al. 1989).
//!
//! The hemi-cube gives F_{p→e} from the patch centroid; the factor an
//! element receives with is its reciprocal F_{e→p} = F_{p→e} A_p / A_e.
//! Two errors make this the known weakness for small or near receivers:
//! the whole patch is seen from its centroid (for a receiver close to a
//! large patch F_{dA(centroid)→e} is far from F_{p→e}), and a small element
//! covers few (or no) pixels, so F_{p→e} is aliased and the A_p / A_e scale
//! magnifies the error. The receiver side avoids both:
//! F_{e→p} is the exact differential-area-to-polygon factor from the
//! element's centre to the shooting patch (the contour integral, exact for
//! an unoccluded pair up to the point-for-area error of order
//! (element size / distance)²), times a visibility taken from the item
//! buffer of p's hemi-cube or from a ray between the two centres.

use super::{RadiosityScene, Shooter};
use crate::accel::{Bvh, Ray, RayCaster};
use crate::formfactor::analytic::point_to_polygon;
use crate::formfactor::hemicube::{
    HemicubeEngine, HemicubeError, HemicubeFrame, HemicubeOptions, HemicubeWorkspace,
};
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::Vec3;
use rayon::prelude::*;

/// Shadow-ray end points are moved this fraction of the scene diagonal off
/// their surfaces, well above f32 rounding (~1e-7 of the coordinates).
const RAY_OFFSET: f64 = 1e-5;

/// Elements per parallel work item of the receiver side (a fixed split, so
/// results do not depend on the thread count).
const CHUNK: usize = 256;

/// Source-side shooting: a hemi-cube at the patch centroid over the
/// element mesh, F_{e→p} = F_{p→e} A_p / A_e.
pub struct HemicubeShooter<'s> {
    engine: HemicubeEngine<'s>,
}

/// Scratch of a [`HemicubeShooter`].
pub struct HemicubeShooterWorkspace {
    hemicube: HemicubeWorkspace,
    row: FormFactorRow,
}

impl<'s> HemicubeShooter<'s> {
    /// A hemi-cube over the elements of `scene`.
    pub fn new(scene: &'s RadiosityScene, options: HemicubeOptions) -> Result<Self, HemicubeError> {
        Ok(HemicubeShooter { engine: HemicubeEngine::new(scene.elements(), options)? })
    }
}

impl Shooter for HemicubeShooter<'_> {
    type Workspace = HemicubeShooterWorkspace;

    fn workspace(&self) -> HemicubeShooterWorkspace {
        let n = self.engine.mesh().patches().len();
        HemicubeShooterWorkspace { hemicube: self.engine.workspace(), row: FormFactorRow::new(n) }
    }

    fn options(&self) -> String {
        ShooterKind::Hemicube(*self.engine.options()).to_string()
    }

    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        ws: &mut HemicubeShooterWorkspace,
        received: &mut FormFactorRow,
    ) {
        let frame = HemicubeFrame::from_patch(&scene.patches().patches()[patch]);
        self.engine.view_row(&frame, None, &mut ws.hemicube, &mut ws.row, None);
        scene.receive_by_reciprocity(patch, &mut ws.row, received);
    }
}

/// Where a [`ReceiverShooter`] takes visibility from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReceiverVisibility {
    /// The element is visible when it wins at least one pixel of the
    /// hemi-cube at the shooting patch's centroid (cheap; small elements
    /// that win no pixel are still missed).
    ItemBuffer,
    /// One shadow ray between the element centre and the patch centroid
    /// (binary visibility; never misses a small element).
    Ray,
}

/// Receiver-side shooting: F_{e→p} = F_{dA_e→A_p} V(e, p), the analytic
/// point-to-polygon factor from the element centre with its normal.
pub struct ReceiverShooter<'s> {
    visibility: Visibility<'s>,
    /// The options it was built with.
    hemicube: HemicubeOptions,
}

enum Visibility<'s> {
    /// Boxed: the engine is several times the size of the ray variant.
    ItemBuffer(Box<HemicubeEngine<'s>>),
    Ray {
        bvh: Bvh,
        offset: f64,
    },
}

/// Scratch of a [`ReceiverShooter`].
pub struct ReceiverWorkspace {
    hemicube: Option<HemicubeWorkspace>,
    row: FormFactorRow,
    values: Vec<f64>,
}

impl<'s> ReceiverShooter<'s> {
    /// Builds the visibility structure over the elements of `scene`
    /// (`hemicube` options are used by [`ReceiverVisibility::ItemBuffer`]).
    pub fn new(
        scene: &'s RadiosityScene,
        visibility: ReceiverVisibility,
        hemicube: HemicubeOptions,
    ) -> Result<Self, HemicubeError> {
        let elements = scene.elements();
        let visibility = match visibility {
            ReceiverVisibility::ItemBuffer => {
                Visibility::ItemBuffer(Box::new(HemicubeEngine::new(elements, hemicube)?))
            }
            ReceiverVisibility::Ray => {
                let triangles: Vec<_> = elements
                    .patches()
                    .iter()
                    .flat_map(|p| p.polygon.triangles())
                    .map(|t| t.map(|v| v.as_vec3()))
                    .collect();
                let offset = RAY_OFFSET * elements.bounds().extent().length();
                Visibility::Ray { bvh: Bvh::new(&triangles), offset }
            }
        };
        Ok(ReceiverShooter { visibility, hemicube })
    }

    /// True when the segment between the two (offset) centres is clear.
    fn ray_visible(bvh: &Bvh, offset: f64, a: (Vec3, Vec3), b: (Vec3, Vec3)) -> bool {
        let from = (a.0 + offset * a.1).as_vec3();
        let to = (b.0 + offset * b.1).as_vec3();
        !bvh.occluded(&Ray::segment(from, to, 1e-4))
    }
}

impl Shooter for ReceiverShooter<'_> {
    type Workspace = ReceiverWorkspace;

    fn workspace(&self) -> ReceiverWorkspace {
        let hemicube = match &self.visibility {
            Visibility::ItemBuffer(engine) => Some(engine.workspace()),
            Visibility::Ray { .. } => None,
        };
        ReceiverWorkspace { hemicube, row: FormFactorRow::new(0), values: Vec::new() }
    }

    fn options(&self) -> String {
        let visibility = match self.visibility {
            Visibility::ItemBuffer(_) => ReceiverVisibility::ItemBuffer,
            Visibility::Ray { .. } => ReceiverVisibility::Ray,
        };
        ShooterKind::Receiver(visibility, self.hemicube).to_string()
    }

    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        ws: &mut ReceiverWorkspace,
        received: &mut FormFactorRow,
    ) {
        received.clear();
        let shooter = &scene.patches().patches()[patch];
        let elements = scene.elements().patches();
        if let (Visibility::ItemBuffer(engine), Some(hemicube)) = (&self.visibility, ws.hemicube.as_mut()) {
            if ws.row.len() != elements.len() {
                ws.row = FormFactorRow::new(elements.len());
            }
            engine.view_row(&HemicubeFrame::from_patch(shooter), None, hemicube, &mut ws.row, None);
        }
        let seen = ws.row.values();
        ws.values.resize(elements.len(), 0.0);
        ws.values.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
            for (k, value) in out.iter_mut().enumerate() {
                let e = c * CHUNK + k;
                let x = &elements[e];
                *value = 0.0;
                if scene.patch_of(e) == patch {
                    continue;
                }
                let f = point_to_polygon(x.centroid, x.normal, shooter.polygon.vertices());
                let visible = f > 0.0
                    && match &self.visibility {
                        Visibility::ItemBuffer(_) => seen[e] > 0.0,
                        Visibility::Ray { bvh, offset } => Self::ray_visible(
                            bvh,
                            *offset,
                            (x.centroid, x.normal),
                            (shooter.centroid, shooter.normal),
                        ),
                    };
                if visible {
                    *value = f;
                }
            }
        });
        for (e, &f) in ws.values.iter().enumerate() {
            received.add(e, f);
        }
    }
}

/// Which shooter to build: the closed set a run chooses from, so a driver
/// can rebuild it over a changed element mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShooterKind {
    Hemicube(HemicubeOptions),
    Receiver(ReceiverVisibility, HemicubeOptions),
}

impl std::fmt::Display for ShooterKind {
    /// The options that change the numbers, e.g. "hemicube R=150".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShooterKind::Hemicube(o) => {
                write!(f, "hemicube R={}", o.resolution)
            }
            ShooterKind::Receiver(ReceiverVisibility::Ray, _) => write!(f, "receiver-side, ray visibility"),
            ShooterKind::Receiver(ReceiverVisibility::ItemBuffer, o) => {
                write!(f, "receiver-side, item-buffer visibility R={}", o.resolution)
            }
        }
    }
}

impl ShooterKind {
    /// Builds the shooter over the elements of `scene`.
    pub fn build<'s>(&self, scene: &'s RadiosityScene) -> Result<AnyShooter<'s>, HemicubeError> {
        Ok(match *self {
            ShooterKind::Hemicube(o) => AnyShooter::Hemicube(HemicubeShooter::new(scene, o)?),
            ShooterKind::Receiver(v, o) => AnyShooter::Receiver(ReceiverShooter::new(scene, v, o)?),
        })
    }
}

/// One of the shooters, chosen at run time.
pub enum AnyShooter<'s> {
    Hemicube(HemicubeShooter<'s>),
    Receiver(ReceiverShooter<'s>),
}

/// Scratch of an [`AnyShooter`].
pub enum AnyShooterWorkspace {
    Hemicube(HemicubeShooterWorkspace),
    Receiver(ReceiverWorkspace),
}

impl Shooter for AnyShooter<'_> {
    type Workspace = AnyShooterWorkspace;

    fn workspace(&self) -> AnyShooterWorkspace {
        match self {
            AnyShooter::Hemicube(s) => AnyShooterWorkspace::Hemicube(s.workspace()),
            AnyShooter::Receiver(s) => AnyShooterWorkspace::Receiver(s.workspace()),
        }
    }

    fn options(&self) -> String {
        match self {
            AnyShooter::Hemicube(s) => s.options(),
            AnyShooter::Receiver(s) => s.options(),
        }
    }

    fn receiver_factors(
        &self,
        scene: &RadiosityScene,
        patch: usize,
        ws: &mut AnyShooterWorkspace,
        received: &mut FormFactorRow,
    ) {
        match (self, ws) {
            (AnyShooter::Hemicube(s), AnyShooterWorkspace::Hemicube(w)) => {
                s.receiver_factors(scene, patch, w, received)
            }
            (AnyShooter::Receiver(s), AnyShooterWorkspace::Receiver(w)) => {
                s.receiver_factors(scene, patch, w, received)
            }
            // A workspace of the other kind: make the right one (never
            // happens through `workspace()`).
            (s, w) => {
                *w = s.workspace();
                s.receiver_factors(scene, patch, w, received)
            }
        }
    }
}

#[cfg(test)]
#[path = "shooters_tests.rs"]
mod tests;
