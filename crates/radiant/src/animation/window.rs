//! The rows of a still patch that the moved objects can change, found on
//! its hemi-cube (Chen 1990, "Incremental radiosity": only the pixels the
//! moved objects cover before and after can change).
//!
//! Let W be the hemi-cube pixels of a still patch p that a moved element
//! covers in the old or the new pose. Outside W no moved element is
//! drawn in either pose and every still element stays where it was, so
//! each pixel there has the same winner before and after. Inside W the
//! winner is an element whose projection meets W. So with C = the moved
//! elements and the still elements whose projections can meet W, the
//! rows among C alone, F_C (old) and F'_C (new), give the change of p's
//! row pixel by pixel: F' - F = F'_C - F_C (exactly, up to the rounding
//! of the sums). Taking back S_p through F_C and delivering it through
//! F'_C is then the update of [`super::update`] with far fewer elements
//! rasterised.
//!
//! C is found with cones from the hemi-cube's eye: the moved elements lie
//! in a bounding sphere before and one after, each still element in its
//! own; an element is in C when its sphere's cone meets either moved cone,
//! widened by two pixels' angle on each side (a pixel is 2 / R wide in
//! the face's tangent plane, at most 2 / R radians) so that a partly
//! covered pixel cannot be missed.

use crate::formfactor::hemicube::{
    HemicubeEngine, HemicubeError, HemicubeFrame, HemicubeOptions, HemicubeWorkspace,
};
use crate::formfactor::{FormFactorEngine, FormFactorRow};
use crate::geom::{Aabb, Vec3};
use crate::radiosity::RadiosityScene;

/// A bounding sphere (centre, radius in length units).
#[derive(Clone, Copy, Debug)]
struct Sphere {
    centre: Vec3,
    radius: f64,
}

impl Sphere {
    fn of(bounds: &Aabb) -> Sphere {
        Sphere { centre: bounds.center(), radius: 0.5 * bounds.extent().length() }
    }

    /// The cone from `eye` holding the sphere: its axis and half angle
    /// (`None`: the eye is inside, every direction).
    fn cone(&self, eye: Vec3) -> Option<(Vec3, f64)> {
        let d = self.centre - eye;
        let distance = d.length();
        if distance <= self.radius * (1.0 + 1e-9) {
            return None;
        }
        Some((d / distance, (self.radius / distance).asin()))
    }
}

/// Whether two cones share a direction, with `margin` radians to spare.
fn cones_meet(a: Option<(Vec3, f64)>, b: Option<(Vec3, f64)>, margin: f64) -> bool {
    match (a, b) {
        (Some((u, alpha)), Some((v, beta))) => u.dot(v).clamp(-1.0, 1.0).acos() <= alpha + beta + margin,
        _ => true,
    }
}

/// Hemi-cubes of the old and new systems restricted to what the motion
/// can change (module docs).
pub struct Window<'s> {
    old: (&'s RadiosityScene, HemicubeEngine<'s>),
    new: (&'s RadiosityScene, HemicubeEngine<'s>),
    moved_elements: Vec<bool>,
    /// The moved elements' spheres, before and after.
    moved: [Sphere; 2],
    /// Every element's sphere in the new system.
    spheres: Vec<Sphere>,
    /// Radians added to the cones' sum (module docs).
    margin: f64,
}

/// Scratch of a [`Window`].
pub struct WindowWorkspace {
    old: HemicubeWorkspace,
    new: HemicubeWorkspace,
    row: FormFactorRow,
}

impl<'s> Window<'s> {
    /// The window of a motion from `old` to `new` (the same elements)
    /// where `moved_patches` marks the patches that moved.
    pub fn new(
        old: &'s RadiosityScene,
        new: &'s RadiosityScene,
        moved_patches: &[bool],
        options: HemicubeOptions,
    ) -> Result<Window<'s>, HemicubeError> {
        let elements = new.elements().patches();
        let moved_elements: Vec<bool> = (0..elements.len()).map(|e| moved_patches[new.patch_of(e)]).collect();
        let bounds = |system: &RadiosityScene| {
            let elements = system.elements().patches();
            (0..elements.len())
                .filter(|&e| moved_elements[e])
                .fold(Aabb::EMPTY, |b, e| b.union(elements[e].polygon.bounds()))
        };
        let moved = [Sphere::of(&bounds(old)), Sphere::of(&bounds(new))];
        let spheres = elements.iter().map(|e| Sphere::of(&e.polygon.bounds())).collect();
        Ok(Window {
            old: (old, HemicubeEngine::new(old.elements(), options)?),
            new: (new, HemicubeEngine::new(new.elements(), options)?),
            moved_elements,
            moved,
            spheres,
            margin: 8.0 / f64::from(options.resolution),
        })
    }

    pub fn workspace(&self) -> WindowWorkspace {
        let n = self.moved_elements.len();
        WindowWorkspace {
            old: self.old.1.workspace(),
            new: self.new.1.workspace(),
            row: FormFactorRow::new(n),
        }
    }

    /// The elements (ascending) that can win a pixel a moved element
    /// covers, before or after, seen from `eye`.
    pub fn candidates(&self, eye: Vec3) -> Vec<u32> {
        let moved = self.moved.map(|s| s.cone(eye));
        (0..self.spheres.len())
            .filter(|&e| {
                self.moved_elements[e] || {
                    let cone = self.spheres[e].cone(eye);
                    moved.iter().any(|m| cones_meet(cone, *m, self.margin))
                }
            })
            .map(|e| e as u32)
            .collect()
    }

    /// The receiver-factor rows F_{e→p} of the still patch `patch` among
    /// its candidates, before and after; returns how many candidates.
    pub fn rows(
        &self,
        patch: usize,
        ws: &mut WindowWorkspace,
        before: &mut FormFactorRow,
        after: &mut FormFactorRow,
    ) -> usize {
        let frame = HemicubeFrame::from_patch(&self.new.0.patches().patches()[patch]);
        let ids = self.candidates(frame.eye);
        self.old.1.view_row_among(&frame, &ids, &mut ws.old, &mut ws.row);
        self.old.0.receive_by_reciprocity(patch, &mut ws.row, before);
        self.new.1.view_row_among(&frame, &ids, &mut ws.new, &mut ws.row);
        self.new.0.receive_by_reciprocity(patch, &mut ws.row, after);
        ids.len()
    }
}
