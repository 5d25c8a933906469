use super::project::Views;
use super::tile::{BAND_ROWS, Buffers, visible};
use super::*;
use crate::geom::{Mesh, Subdivision};
use crate::render::integrator::{Budget, FINAL_LAYER, Flow, RenderOptions};
use crate::render::{FovAxis, RadiosityView, render_radiosity};

/// A quad in the plane `axis` = `at` spanning [lo, hi]² in the other two
/// axes, oriented so its front faces `facing`.
fn quad(axis: usize, at: f64, lo: f64, hi: f64, facing: Vec3) -> Vec<Vec3> {
    let (j, l) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut corners: Vec<Vec3> = [(lo, lo), (hi, lo), (hi, hi), (lo, hi)]
        .iter()
        .map(|&(u, v)| {
            let mut p = [0.0; 3];
            (p[axis], p[j], p[l]) = (at, u, v);
            Vec3::from_array(p)
        })
        .collect();
    if (corners[1] - corners[0]).cross(corners[2] - corners[0]).dot(facing) < 0.0 {
        corners.reverse();
    }
    corners
}

/// The cube [-1, 1]³ seen from inside (six surfaces, inward fronts),
/// optionally with a floating quad, split into `k` x `k` elements each.
fn room(k: u32, occluder: bool) -> CellMesh {
    let mut mesh = Mesh::new();
    for axis in 0..3 {
        for s in [-1.0, 1.0] {
            let surface = mesh.add_surface(format!("wall{axis}{s}"));
            mesh.add_polygon(surface, &quad(axis, s, -1.0, 1.0, Vec3::ZERO - s * Vec3::AXES[axis])).unwrap();
        }
    }
    if occluder {
        let surface = mesh.add_surface("occluder");
        mesh.add_polygon(surface, &quad(2, -0.3, 0.0, 0.6, Vec3::Z)).unwrap();
    }
    CellMesh::welded(&mesh.subdivided(Subdivision { factor: k, max_area: None }))
}

fn inside_camera(width: u32, height: u32) -> Camera {
    let (eye, target) = (Vec3::new(0.1, -0.2, 0.7), Vec3::new(0.5, 0.3, -1.0));
    Camera::new(eye, target, Vec3::Y, 75.0, FovAxis::Y, width, height).unwrap()
}

/// The item buffer of every sample (W k wide, row-major, top first).
fn items(mesh: &GouraudMesh, camera: &Camera, k: u32) -> Vec<u32> {
    let views = Views::new(mesh, camera, k, BackFaces::Black).unwrap();
    let mut buffers = Buffers::new(&views);
    let height = camera.height() as usize;
    (0..views.bins.len())
        .flat_map(|band| {
            let rows = BAND_ROWS.min(height - band * BAND_ROWS) * k as usize;
            visible(&views, band, band * BAND_ROWS * k as usize, rows, &mut buffers).to_vec()
        })
        .collect()
}

/// Equal within 1e-12 per band: barycentrics sum to 1 up to a few ulps of
/// each affine term.
fn close(a: Rgb, b: Rgb) -> bool {
    (a - b).to_array().iter().all(|d| d.abs() < 1e-12)
}

#[test]
fn constant_radiosity_gives_b_over_pi_everywhere() {
    // Closed room, every pixel covered: any crack or gap at a shared edge
    // or at the frustum would show as a darker pixel.
    let cells = room(4, false);
    let b = [PI, 2.0 * PI, 0.5 * PI];
    let cell_b: Vec<f64> = (0..cells.cells.len()).flat_map(|_| b).collect();
    let image = rasterize(&GouraudMesh::new(&cells, 3, &cell_b), &inside_camera(40, 30), 3, BackFaces::Black)
        .unwrap();
    let expected = Rgb::new(1.0, 2.0, 0.5);
    for p in &image.pixels {
        assert!(close(*p, expected), "{p:?}");
    }
}

/// A smooth radiosity per surface, different across surfaces.
fn varied_radiosity(cells: &CellMesh) -> Vec<f64> {
    (cells.cells.iter())
        .flat_map(|c| {
            let centre = c.iter().map(|&p| cells.points[p as usize]).sum::<Vec3>() / c.len() as f64;
            let s = 1.0 + 0.5 * (3.0 * centre.x).sin() * (2.0 * centre.y).cos() + 0.3 * centre.z;
            [s, 0.8 * s + 0.2 * centre.x.abs(), 0.6 * s]
        })
        .collect()
}

#[test]
fn rasterised_and_ray_cast_images_agree() {
    let cells = room(2, true);
    let points = cells.point_average(&varied_radiosity(&cells), 3);
    let camera = inside_camera(80, 60);
    let k = 8;
    let raster =
        rasterize(&GouraudMesh::from_points(&cells, 3, &points), &camera, k, BackFaces::Black).unwrap();
    let options = RenderOptions {
        budget: Budget::Samples(64),
        seed: 11,
        filter: crate::render::Filter::Box,
        ..Default::default()
    };
    let view = RadiosityView::from_points(&cells, 3, &points);
    let film = render_radiosity(&view, &camera, &options, &mut |_, _| Flow::Continue).unwrap().film;
    let (cast, error) = (film.display_image(), film.std_error_image(FINAL_LAYER).unwrap());
    let l_max = raster.pixels.iter().chain(&cast.pixels).fold(0.0f64, |m, p| m.max(p.max_component()));

    // Interior pixels: every sample of the pixel and its neighbours on one
    // surface, where Gouraud shading is continuous (welded vertices) and
    // both images average the same perspective-correct function over the
    // pixel: the grid mean of a (nearly) affine function is its pixel
    // mean, the ray-cast's is within its own standard error; 1e-5 L_max
    // covers the f32 ray-triangle barycentrics.
    let (w, h, kk) = (camera.width() as usize, camera.height() as usize, k as usize);
    let ids = items(&GouraudMesh::from_points(&cells, 3, &points), &camera, k);
    let surfaces = triangle_surfaces(&cells);
    let surface = |x: usize, y: usize| surfaces.get(ids[y * w * kk + x] as usize).copied();
    let interior = |px: usize, py: usize| {
        let (x0, x1) = (px.saturating_sub(1) * kk, ((px + 2).min(w)) * kk);
        let (y0, y1) = (py.saturating_sub(1) * kk, ((py + 2).min(h)) * kk);
        let first = surface(x0, y0);
        first.is_some() && (y0..y1).all(|y| (x0..x1).all(|x| surface(x, y) == first))
    };
    let (mut inner, mut edge, mut sum_diff, mut sum_error) = (0usize, 0usize, 0.0, 0.0);
    for py in 0..h {
        for px in 0..w {
            let q = py * w + px;
            let d = (raster.pixels[q] - cast.pixels[q]).to_array();
            let s = error.pixels[q].to_array();
            sum_diff += d.iter().map(|x| x.abs()).sum::<f64>();
            sum_error += s.iter().sum::<f64>();
            if interior(px, py) {
                inner += 1;
                for (d, s) in d.iter().zip(s) {
                    assert!(d.abs() <= 5.0 * s + 1e-5 * l_max, "pixel ({px}, {py}): {d} vs sigma {s}");
                }
            } else {
                edge += 1;
            }
        }
    }
    assert!(inner > w * h / 2, "only {inner} interior pixels");
    // Everywhere: the ray-cast's error is on average below its standard
    // error (E|mean - I| <= sigma / sqrt(n)), and a k x k grid misjudges
    // at most half a sample per sub-column per edge crossing a pixel (<=
    // 1/(2k) of the pixel for each of up to 3 edges) of a jump <= L_max.
    let mad = sum_diff / (3 * w * h) as f64;
    let bound = 2.0 * sum_error / (3 * w * h) as f64 + edge as f64 / (w * h) as f64 * 1.5 * l_max / k as f64;
    eprintln!("mean |raster - ray cast| {mad:.3e}, bound {bound:.3e}; {inner} interior, {edge} edge pixels");
    assert!(mad <= bound, "mean |raster - ray cast| {mad} above {bound} ({edge} edge pixels)");
}

/// A surface label per fanned triangle: the connected components of the
/// cells' shared points (welded cells share points only within a surface).
fn triangle_surfaces(cells: &CellMesh) -> Vec<usize> {
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut parent: Vec<usize> = (0..cells.points.len()).collect();
    for pair in cells.cells.iter().flat_map(|c| c.windows(2)) {
        let (a, b) = (root(&mut parent, pair[0] as usize), root(&mut parent, pair[1] as usize));
        parent[a] = b;
    }
    let mut labels = Vec::new();
    for c in &cells.cells {
        let r = root(&mut parent, c[0] as usize);
        labels.extend(std::iter::repeat_n(r, c.len().saturating_sub(2)));
    }
    labels
}

const NONE_ID: u32 = crate::formfactor::hemicube::NONE;

/// A camera at the origin looking along +z.
fn axial_camera(fov: f64, size: u32) -> Camera {
    Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, fov, FovAxis::Y, size, size).unwrap()
}

fn flat_mesh(quads: &[(Vec<Vec3>, f64)]) -> GouraudMesh {
    let mut mesh = Mesh::new();
    let mut radiosity = Vec::new();
    for (corners, b) in quads {
        let s = mesh.add_surface("quad");
        mesh.add_polygon(s, corners).unwrap();
        radiosity.extend([b * PI; 3]);
    }
    let cells = CellMesh::welded(&mesh);
    let per_cell: Vec<f64> =
        cells.cells.iter().enumerate().flat_map(|(c, _)| [radiosity[3 * c]; 3]).collect();
    GouraudMesh::new(&cells, 3, &per_cell)
}

#[test]
fn a_near_patch_hides_a_far_one() {
    let camera = axial_camera(60.0, 16);
    let far = (quad(2, 2.0, -3.0, 3.0, -Vec3::Z), 1.0);
    let near = (quad(2, 1.0, -0.2, 0.2, -Vec3::Z), 2.0);
    let back = (quad(2, 1.0, -0.2, 0.2, Vec3::Z), 2.0);
    for scene in [vec![far.clone(), near.clone()], vec![near.clone(), far.clone()]] {
        let image = rasterize(&flat_mesh(&scene), &camera, 1, BackFaces::Black).unwrap();
        for ((x, y), l) in [((8, 8), 2.0), ((7, 7), 2.0), ((0, 0), 1.0), ((15, 9), 1.0)] {
            assert!(close(image.pixel(x, y), Rgb::splat(l)), "({x}, {y})");
        }
    }
    // A back side is drawn, black, and still hides what is behind it.
    let image = rasterize(&flat_mesh(&[far.clone(), back.clone()]), &camera, 1, BackFaces::Black).unwrap();
    assert_eq!(image.pixel(8, 8), Rgb::BLACK);
    assert!(close(image.pixel(0, 0), Rgb::splat(1.0)));
    // Culled, the back side vanishes and the far patch shows through.
    let cutaway = rasterize(&flat_mesh(&[far, back]), &camera, 1, BackFaces::Culled).unwrap();
    for (x, y) in [(8, 8), (7, 7), (0, 0), (15, 9)] {
        assert!(close(cutaway.pixel(x, y), Rgb::splat(1.0)), "({x}, {y})");
    }
}

#[test]
fn shared_edges_are_drawn_once_and_a_full_screen_quad_covers_every_sample() {
    // fov 90: the quad z = 1, |x|, |y| <= 1 fills the view exactly and its
    // fan diagonal runs along the image diagonal, through sample centres;
    // the larger grid is clipped by every frustum plane.
    let camera = axial_camera(90.0, 24);
    let k = 2;
    let exact = flat_mesh(&[(quad(2, 1.0, -1.0, 1.0, -Vec3::Z), 1.0)]);
    let mut grid = Mesh::new();
    let s = grid.add_surface("grid");
    grid.add_polygon(s, &quad(2, 1.0, -1.7, 1.3, -Vec3::Z)).unwrap();
    let cells = CellMesh::welded(&grid.subdivided(Subdivision { factor: 5, max_area: None }));
    let tiled = GouraudMesh::new(&cells, 1, &vec![1.0; cells.cells.len()]);
    let samples = (24 * 24 * k * k) as usize;
    for mesh in [exact, tiled] {
        let covered = items(&mesh, &camera, k).iter().filter(|&&i| i != NONE_ID).count();
        assert_eq!(covered, samples);
        // Each triangle alone: the counts add up to the union, so no
        // sample belongs to two triangles.
        let alone: usize = (0..mesh.len())
            .map(|t| {
                let one =
                    GouraudMesh { triangles: vec![mesh.triangles[t]], radiance: vec![mesh.radiance[t]] };
                items(&one, &camera, k).iter().filter(|&&i| i != NONE_ID).count()
            })
            .sum();
        assert_eq!(alone, samples);
    }
}

#[test]
fn bad_sample_counts_are_errors() {
    let mesh = flat_mesh(&[(quad(2, 1.0, -1.0, 1.0, -Vec3::Z), 1.0)]);
    let camera = axial_camera(90.0, 8);
    assert_eq!(rasterize(&mesh, &camera, 0, BackFaces::Black), Err(RasterError::Samples(0)));
    assert_eq!(
        rasterize(&mesh, &camera, MAX_SAMPLES + 1, BackFaces::Black),
        Err(RasterError::Samples(MAX_SAMPLES + 1))
    );
    let wide = camera.with_size(1 << 17, 1).unwrap();
    assert_eq!(rasterize(&mesh, &wide, 16, BackFaces::Black), Err(RasterError::TooLarge(1 << 17, 1, 16)));
}

/// Times the Cornell box image (default radiosity settings) at 512 x 512:
/// rasterised (4 x 4 samples) against ray-cast (16 spp, the Gaussian pixel
/// filter), as `radiant radiosity` makes it now and made it before.
#[test]
#[ignore = "benchmark: cargo test -p radiant --release raster_vs_ray_cast -- --ignored --nocapture"]
fn raster_vs_ray_cast_cornell_512() {
    use crate::radiosity::{DiffuseOptics, RadiositySettings};
    use crate::radiosity::{HemicubeShooter, ProgressiveRefinement, RadiosityScene};
    use std::time::Instant;
    let scene = crate::scene::cornell_box();
    let settings = RadiositySettings::default();
    let optics = DiffuseOptics::of(&scene);
    let patches = scene.mesh().subdivided(settings.patches);
    let system =
        RadiosityScene::new(patches, settings.elements, &optics.reflectance, &optics.emission).unwrap();
    let shooter = HemicubeShooter::new(&system, settings.hemicube).unwrap();
    let mut prr = ProgressiveRefinement::new(&system, &shooter);
    prr.run(&settings.stop, |_, _| crate::progress::Flow::Continue);
    let cells = CellMesh::welded(system.elements());
    let points = cells.point_average(&prr.display_radiosity(), system.bands());
    let camera = scene.camera().with_size(512, 512).unwrap();

    let start = Instant::now();
    let mesh = GouraudMesh::from_points(&cells, system.bands(), &points);
    let raster = rasterize(&mesh, &camera, 4, BackFaces::Black).unwrap();
    let raster_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let view = RadiosityView::from_points(&cells, system.bands(), &points);
    let options = RenderOptions { budget: Budget::Samples(16), ..Default::default() };
    let film = render_radiosity(&view, &camera, &options, &mut |_, _| Flow::Continue).unwrap().film;
    let cast_s = start.elapsed().as_secs_f64();
    let (a, b) = (raster.mean(), film.display_image().mean());
    eprintln!(
        "{} triangles, {} threads: raster {raster_s:.3} s, ray cast {cast_s:.3} s; image means {a:?} vs {b:?}",
        mesh.len(),
        rayon::current_num_threads()
    );
}
