//! The office of the GSII paper (Rushmeier, Patterson & Veerasamy 1993,
//! section 5) as a generated built-in: a 4 x 2.7 x 3.5 m room lit by two
//! ceiling panels, a desk with a keyboard (108 keys), pens, a cork board
//! with thumb tacks, a potted plant of 4,800 two-sided leaves and shelves
//! of books; 10,936 surfaces. The small objects' polygons are surfaces
//! of their own named `<object>/<part>` (the paper's surfaces are
//! polygons; the name's group is the object, a cluster for GSII).
//!
//! `office` and `office-bright` are the paper's two reflectance settings:
//! the area-weighted mean reflectance (luminance) of all surfaces is 0.41
//! and 0.56, set by the wall reflectance alone. The layout is drawn from
//! a fixed-seed generator: the same scene every time.

use super::model::{Emitter, NamedMaterial, Scene, SceneError};
use super::recipe::Shape;
use crate::geom::{Mesh, Vec3};
use crate::material::{Material, Rgb};
use crate::render::{Camera, FovAxis, Sampler};

/// The built-in offices and their mean reflectances.
pub const OFFICES: &[(&str, f64)] = &[("office", 0.41), ("office-bright", 0.56)];

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

/// Surfaces by material, before the walls' reflectance is known.
struct Builder {
    mesh: Mesh,
    assign: Vec<usize>,
    materials: Vec<(&'static str, Rgb)>,
    emitters: Vec<Emitter>,
}

impl Builder {
    fn material(&mut self, name: &'static str, rho: Rgb) -> usize {
        self.materials.push((name, rho));
        self.materials.len() - 1
    }

    /// One surface of all of `polygons`.
    fn surface(&mut self, name: String, material: usize, polygons: &[Vec<Vec3>]) -> Result<u32, SceneError> {
        let s = self.mesh.add_surface(name);
        self.assign.push(material);
        for p in polygons {
            self.mesh.add_polygon(s, p)?;
        }
        Ok(s)
    }

    /// One surface per polygon, `<name>_<k>`.
    fn each(&mut self, name: &str, material: usize, polygons: &[Vec<Vec3>]) -> Result<(), SceneError> {
        for (k, p) in polygons.iter().enumerate() {
            self.surface(format!("{name}_{k}"), material, std::slice::from_ref(p))?;
        }
        Ok(())
    }
}

fn cuboid(lo: Vec3, hi: Vec3) -> Vec<Vec<Vec3>> {
    Shape::Cuboid { lo, hi, inward: false }.polygons()
}

/// The office with mean reflectance `mean` (see the module docs).
pub fn office(mean: f64) -> Result<Scene, SceneError> {
    let mut b =
        Builder { mesh: Mesh::new(), assign: Vec::new(), materials: Vec::new(), emitters: Vec::new() };
    let (w, h, d) = (4.0, 2.7, 3.5);
    let walls = b.material("walls", Rgb::splat(0.5));
    let floor = b.material("floor", Rgb::new(0.3, 0.25, 0.2));
    let ceiling = b.material("ceiling", Rgb::splat(0.8));
    let light = b.material("light", Rgb::BLACK);
    let room = Shape::Cuboid { lo: Vec3::ZERO, hi: v(w, h, d), inward: true }.polygons();
    // The inward cuboid's faces: -x, +x, -y (floor), +y (ceiling), -z, +z.
    for (k, name) in
        ["wall_left", "wall_right", "floor", "ceiling", "wall_back", "wall_front"].iter().enumerate()
    {
        let m = match k {
            2 => floor,
            3 => ceiling,
            _ => walls,
        };
        b.surface((*name).into(), m, std::slice::from_ref(&room[k]))?;
    }
    // Facing down: u x v = -y.
    for (k, x) in [1.3, 2.7].iter().enumerate() {
        let panel =
            Shape::Rectangle { centre: v(*x, h - 0.005, 1.6), u: v(0.3, 0.0, 0.0), v: v(0.0, 0.0, 0.3) };
        let s = b.surface(format!("light_{k}"), light, &panel.polygons())?;
        b.emitters.push(Emitter::Area { surface: s, radiance: Rgb::new(9.0, 8.6, 8.0), spectrum: None });
    }
    desk(&mut b)?;
    board(&mut b)?;
    plant(&mut b)?;
    shelves(&mut b)?;
    finish(b, walls, mean)
}

/// Desk, keyboard and pens.
fn desk(b: &mut Builder) -> Result<(), SceneError> {
    let wood = b.material("desk", Rgb::new(0.55, 0.4, 0.25));
    let (x0, x1, z0, z1, top) = (1.0, 2.6, 0.3, 1.1, 0.74);
    b.surface("desk_top".into(), wood, &cuboid(v(x0, top - 0.03, z0), v(x1, top, z1)))?;
    for (k, (x, z)) in [(x0, z0), (x1 - 0.05, z0), (x0, z1 - 0.05), (x1 - 0.05, z1 - 0.05)].iter().enumerate()
    {
        b.surface(format!("desk_leg_{k}"), wood, &cuboid(v(*x, 0.0, *z), v(x + 0.05, top - 0.03, z + 0.05)))?;
    }
    let base = b.material("keyboard", Rgb::splat(0.35));
    let keys = b.material("keys", Rgb::splat(0.75));
    let (kx, kz) = (1.45, 0.75);
    b.surface("keyboard/base".into(), base, &cuboid(v(kx, top, kz), v(kx + 0.45, top + 0.02, kz + 0.16)))?;
    for row in 0..6 {
        for col in 0..18 {
            let lo = v(kx + 0.008 + col as f64 * 0.0243, top + 0.02, kz + 0.01 + row as f64 * 0.0243);
            b.each(&format!("keyboard/key_{row}_{col}"), keys, &cuboid(lo, lo + v(0.019, 0.012, 0.019)))?;
        }
    }
    let inks = [Rgb::new(0.1, 0.1, 0.6), Rgb::new(0.6, 0.1, 0.1), Rgb::splat(0.1), Rgb::new(0.1, 0.5, 0.1)];
    let pens: Vec<usize> = ["pen_blue", "pen_red", "pen_black", "pen_green"]
        .iter()
        .zip(inks)
        .map(|(name, rho)| b.material(name, rho))
        .collect();
    for k in 0..8 {
        let p0 = v(2.05 + 0.035 * k as f64, top + 0.006, 0.55 + 0.01 * k as f64);
        let shape = Shape::Cylinder { p0, p1: p0 + v(0.03, 0.0, 0.14), radius: 0.005 };
        b.each(&format!("pens/pen_{k}"), pens[k % 4], &shape.polygons())?;
    }
    Ok(())
}

/// A cork board on the back wall with 80 thumb tacks.
fn board(b: &mut Builder) -> Result<(), SceneError> {
    let cork = b.material("cork", Rgb::new(0.5, 0.38, 0.25));
    let tack = b.material("tacks", Rgb::new(0.7, 0.15, 0.1));
    let (x0, y0) = (1.2, 1.2);
    b.surface("cork_board".into(), cork, &cuboid(v(x0, y0, 0.0), v(x0 + 1.2, y0 + 0.8, 0.015)))?;
    let mut s = Sampler::new(0x0ff1ce, 1, 0);
    for k in 0..80 {
        let [u, w] = s.next_2d();
        let lo = v(x0 + 0.05 + 1.1 * u, y0 + 0.05 + 0.7 * w, 0.015);
        b.each(&format!("tacks/tack_{k}"), tack, &cuboid(lo, lo + v(0.012, 0.012, 0.006)))?;
    }
    Ok(())
}

/// A pot of soil and 4,800 leaves (each a quad on both sides) on stems.
fn plant(b: &mut Builder) -> Result<(), SceneError> {
    let pot = b.material("pot", Rgb::new(0.45, 0.25, 0.15));
    let leaf = b.material("leaves", Rgb::new(0.08, 0.3, 0.06));
    let c = v(3.3, 0.0, 0.7);
    b.surface("pot".into(), pot, &cuboid(c - v(0.15, 0.0, 0.15), c + v(0.15, 0.3, 0.15)))?;
    let mut s = Sampler::new(0x0ff1ce, 2, 0);
    for k in 0..4800 {
        let [a, z] = s.next_2d();
        let [r, t] = s.next_2d();
        // Points of a crown: a spheroid above the pot.
        let phi = std::f64::consts::TAU * a;
        let cos = 2.0 * z - 1.0;
        let sin = (1.0 - cos * cos).sqrt();
        let radius = 0.38 * r.cbrt();
        let p = c + v(0.0, 0.85, 0.0) + radius * v(sin * phi.cos(), 0.9 * cos, sin * phi.sin());
        let out = v(phi.cos(), 0.3 + t, phi.sin()).normalize();
        let along = v(0.0, 1.0, 0.0).cross(out).normalize();
        let across = out.cross(along).normalize();
        let (l, wd) = (0.035 * along, 0.0125 * across);
        let front = vec![p - l - wd, p + l - wd, p + l + wd, p - l + wd];
        // The back a little behind the front (coplanar faces would hide
        // each other at random).
        let n = (front[1] - front[0]).cross(front[2] - front[0]).normalize();
        let mut back: Vec<Vec3> = front.iter().map(|&q| q - 0.0008 * n).collect();
        back.reverse();
        b.each(&format!("plant/leaf_{k}"), leaf, &[front, back])?;
    }
    Ok(())
}

/// Shelves on the right wall with 90 books.
fn shelves(b: &mut Builder) -> Result<(), SceneError> {
    let shelf = b.material("shelf", Rgb::splat(0.55));
    let covers = [
        Rgb::new(0.6, 0.1, 0.1),
        Rgb::new(0.1, 0.2, 0.5),
        Rgb::new(0.7, 0.65, 0.5),
        Rgb::new(0.15, 0.4, 0.2),
    ];
    let books: Vec<usize> = ["book_red", "book_blue", "book_cream", "book_green"]
        .iter()
        .zip(covers)
        .map(|(n, r)| b.material(n, r))
        .collect();
    let (x0, z0, z1) = (3.7, 1.8, 3.2);
    for k in 0..2 {
        let z = if k == 0 { z0 - 0.02 } else { z1 };
        b.surface(format!("shelf_side_{k}"), shelf, &cuboid(v(x0, 0.0, z), v(4.0, 2.0, z + 0.02)))?;
    }
    let mut s = Sampler::new(0x0ff1ce, 3, 0);
    for level in 0..3 {
        let y = 0.5 + 0.6 * level as f64;
        b.surface(format!("shelf_{level}"), shelf, &cuboid(v(x0, y - 0.02, z0), v(4.0, y, z1)))?;
        let mut z = z0 + 0.01;
        for k in 0..30 {
            let [t, hh] = s.next_2d();
            let thick = 0.03 + 0.015 * t;
            let lo = v(x0 + 0.04, y, z);
            b.surface(
                format!("book_{level}_{k}"),
                books[(k + level) % 4],
                &cuboid(lo, lo + v(0.22, 0.2 + 0.1 * hh, thick)),
            )?;
            z += thick + 0.001;
        }
    }
    Ok(())
}

/// Sets the walls' reflectance for the mean and builds the scene.
fn finish(b: Builder, walls: usize, mean: f64) -> Result<Scene, SceneError> {
    let surfaces = b.mesh.surfaces();
    let (mut wall_area, mut other) = (0.0, 0.0);
    for (s, &m) in surfaces.iter().zip(&b.assign) {
        if m == walls {
            wall_area += s.area;
        } else {
            other += s.area * b.materials[m].1.luminance();
        }
    }
    let total: f64 = surfaces.iter().map(|s| s.area).sum();
    let rho = ((mean * total - other) / wall_area).clamp(0.0, 0.95);
    let materials = b
        .materials
        .iter()
        .enumerate()
        .map(|(k, (name, r))| NamedMaterial {
            name: (*name).into(),
            material: Material::lambertian(if k == walls { Rgb::splat(rho) } else { *r })
                .expect("the office's reflectances are in [0, 1]"),
            spectrum: None,
        })
        .collect();
    let camera = Camera::new(v(0.6, 1.55, 3.3), v(2.3, 0.9, 0.6), Vec3::Y, 62.0, FovAxis::X, 320, 240)
        .map_err(|e| SceneError::Emitter { index: 0, message: format!("camera: {e}") })?;
    Scene::new(b.mesh, materials, b.assign, b.emitters, camera)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offices_have_the_papers_size_and_mean_reflectances() {
        for &(name, mean) in OFFICES {
            let scene = office(mean).unwrap();
            let surfaces = scene.mesh().surfaces();
            assert!((10_500..11_500).contains(&surfaces.len()), "{} surfaces", surfaces.len());
            let total: f64 = surfaces.iter().map(|s| s.area).sum();
            let weighted: f64 = (0..surfaces.len())
                .map(|s| surfaces[s].area * scene.material_of(s as u32).material.split().weak.luminance())
                .sum();
            // Rgb::splat(x).luminance() is x up to the rounding of the luminance weights.
            assert!((weighted / total - mean).abs() < 1e-6, "{name}: mean {}", weighted / total);
        }
        assert_eq!(office(0.41).unwrap(), office(0.41).unwrap());
    }
}
