//! CPU vs GPU hemi-cube: item buffers pixel for pixel (but ties on edges),
//! matrices within the bounds the differences imply, closure in a closed
//! cube.
//!
//! These need a graphics adapter (see `common`: without one they fail,
//! unless RADIANT_SKIP_GPU_TESTS=1).

mod common;

use common::context;
use radiant::formfactor::hemicube::{
    Coherence, DeltaFormFactors, Face, HemicubeEngine, HemicubeOptions, NONE,
};
use radiant::formfactor::{FormFactorEngine, FormFactorRow, surface_matrix};
use radiant::geom::{Mesh, Subdivision};
use radiant::progress::Silent;
use radiant::scene::{SurfaceMode, builtin_mesh};
use radiant_gpu::{FIXED_POINT_SCALE, GpuContext, GpuHemicubeEngine, GpuMode, GpuOptions};

fn mesh(name: &str, factor: u32) -> Mesh {
    builtin_mesh(name, SurfaceMode::Groups).unwrap().subdivided(Subdivision { factor, max_area: None })
}

fn cpu_engine(mesh: &Mesh, resolution: u32) -> HemicubeEngine<'_> {
    let options = HemicubeOptions { resolution, coherence: Coherence::SW, grid_cells: None };
    HemicubeEngine::new(mesh, options).unwrap()
}

fn gpu_engine<'m>(mesh: &'m Mesh, ctx: &GpuContext, resolution: u32, mode: GpuMode) -> GpuHemicubeEngine<'m> {
    GpuHemicubeEngine::new(mesh, ctx.clone(), GpuOptions { resolution, mode, batch: Some(7) }).unwrap()
}

/// Face pixel ranges in the flat item-buffer layout.
fn faces(r: usize) -> impl Iterator<Item = (Face, std::ops::Range<usize>)> {
    Face::ALL.into_iter().scan(0, move |start, f| {
        let range = *start..*start + r * f.rows(r);
        *start = range.end;
        Some((f, range))
    })
}

/// How two item buffers of one row differ.
struct Differences {
    pixels: usize,
    /// Every differing pixel has a 4-neighbour showing the other buffer's
    /// id: it lies on the border between the two patches.
    all_at_edges: bool,
    /// Per patch, the delta factors of the pixels where one buffer shows
    /// it and the other does not: a bound on |F_ij(GPU) - F_ij(CPU)|.
    moved: Vec<f64>,
}

fn differences(cpu: &[u32], gpu: &[u32], delta: &DeltaFormFactors, patches: usize) -> Differences {
    let r = delta.resolution() as usize;
    let mut d = Differences { pixels: 0, all_at_edges: true, moved: vec![0.0; patches] };
    for (face, range) in faces(r) {
        let (rows, c, g) = (face.rows(r), &cpu[range.clone()], &gpu[range]);
        for q in (0..c.len()).filter(|&q| c[q] != g[q]) {
            d.pixels += 1;
            for id in [c[q], g[q]].into_iter().filter(|&id| id != NONE) {
                d.moved[id as usize] += delta.face(face)[q];
            }
            let (x, y) = (q % r, q / r);
            let neighbours = [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)];
            d.all_at_edges &= neighbours
                .iter()
                .filter(|&&(nx, ny)| nx < r && ny < rows)
                .any(|&(nx, ny)| c[ny * r + nx] == g[q] || g[ny * r + nx] == c[q]);
        }
    }
    d
}

/// Item buffers and rows of about 23 shooters, CPU without coherence (the
/// depth-buffer slow twin) against GPU HW; returns the most pixels that
/// differed in one row.
fn compare_rows(ctx: &GpuContext, mesh: &Mesh, r: u32) -> usize {
    let (cpu, gpu) = (cpu_engine(mesh, r), gpu_engine(mesh, ctx, r, GpuMode::Hw));
    let (mut cws, mut gws) = (cpu.workspace(), gpu.workspace());
    let n = mesh.patches().len();
    let (mut crow, mut grow) = (FormFactorRow::new(n), FormFactorRow::new(n));
    let mut worst = 0;
    for shooter in (0..n).step_by(n / 23 + 1) {
        cpu.row(shooter, &mut cws, &mut crow);
        gpu.row(shooter, &mut gws, &mut grow);
        let cpu_items: Vec<u32> =
            Face::ALL.iter().flat_map(|&f| cws.item_buffer().items(f).to_vec()).collect();
        assert!(cpu_items.iter().any(|&i| i != NONE));
        let d = differences(&cpu_items, gws.items().unwrap(), cpu.delta_form_factors(), n);
        assert!(d.all_at_edges, "shooter {shooter}: a differing pixel away from any edge");
        for (j, (x, y)) in crow.values().iter().zip(grow.values()).enumerate() {
            // Both sum the same factors per pixel, in different orders
            // (a few ε per pixel, far below 1e-12).
            assert!((x - y).abs() <= d.moved[j] + 1e-12, "shooter {shooter}, patch {j}: {x} vs {y}");
        }
        worst = worst.max(d.pixels);
    }
    worst
}

#[test]
fn item_buffers_match_the_cpu_in_general_position() {
    let Some(ctx) = context() else { return };
    // Geometry 2 puts no edge through a pixel centre by symmetry; a centre
    // then falls within the hardware's 1/256-pixel vertex snapping of an
    // edge with probability ~ 2/256 per edge crossing of a scan line: a
    // pixel or so per hemi-cube.
    let worst = compare_rows(&ctx, &mesh("geometry2", 1), 32);
    assert!(worst <= 3, "{worst} pixels differ in one row");
}

#[test]
fn item_buffers_match_the_cpu_but_on_edges_through_pixel_centres() {
    let Some(ctx) = context() else { return };
    // In symmetric scenes whole projected edges pass exactly through pixel
    // centres (e.g. the diagonals x + y = R/2 of a side face seen from a
    // wall's centre); such ties are decided by rounding (f32 and 1/256-
    // pixel snapping on the GPU, f64 on the CPU), so every centre on such
    // an edge, at most R per edge, may flip. Seen: at most 33 of
    // 3 R² = 3072 pixels at R = 32; the bound allows two full edges.
    for (name, factor) in [("geometry1", 1), ("cube", 3)] {
        let worst = compare_rows(&ctx, &mesh(name, factor), 32);
        assert!(worst <= 2 * 32, "{name}: {worst} pixels differ in one row");
    }
}

/// max_ij |a_ij - b_ij| and max_i |Σ_j a_ij - Σ_j b_ij| over the patch rows.
fn max_row_difference<A: FormFactorEngine, B: FormFactorEngine>(a: &A, b: &B) -> (f64, f64) {
    let n = a.mesh().patches().len();
    let (mut wa, mut wb) = (a.workspace(), b.workspace());
    let (mut ra, mut rb) = (FormFactorRow::new(n), FormFactorRow::new(n));
    let (mut worst, mut worst_sum) = (0.0f64, 0.0f64);
    for i in 0..n {
        a.row(i, &mut wa, &mut ra);
        b.row(i, &mut wb, &mut rb);
        for (x, y) in ra.values().iter().zip(rb.values()) {
            worst = worst.max((x - y).abs());
        }
        worst_sum = worst_sum.max((ra.sum() - rb.sum()).abs());
    }
    (worst, worst_sum)
}

#[test]
fn matrices_agree_with_the_cpu_within_the_edge_and_rounding_bounds() {
    let Some(ctx) = context() else { return };
    let r = 24u32;
    let mesh = mesh("geometry1", 1);
    let cpu = cpu_engine(&mesh, r);
    let delta = cpu.delta_form_factors();
    let largest = Face::ALL.iter().flat_map(|&f| delta.face(f)).copied().fold(0.0, f64::max);
    // A differing pixel moves its delta factor between two entries; at most
    // two edges of R pixels differ per row (the item-buffer tests), and a
    // surface entry is an area-weighted mean of patch entries.
    let edge_bound = 2.0 * r as f64 * largest;
    let hw = gpu_engine(&mesh, &ctx, r, GpuMode::Hw);
    let (a, b) = (surface_matrix(&cpu, &Silent).unwrap(), surface_matrix(&hw, &Silent).unwrap());
    let worst = a.values().iter().zip(b.values()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst <= edge_bound, "HW vs CPU: {worst:e} > {edge_bound:e}");
    // The GPU variants see the same item buffers: HW+SC culls only what
    // cannot be seen, PC sums the same pixels by runs (a few ε each), the
    // batched reduction rounds each run end to 2^-31 (at most one run per
    // pixel, 3 R² pixels).
    let pc = gpu_engine(&mesh, &ctx, r, GpuMode::HwSpatialPixel);
    let (worst, _) = max_row_difference(&hw, &pc);
    assert!(worst <= 1e-13, "HW+SC+PC vs HW: {worst:e}");
    let batched = gpu_engine(&mesh, &ctx, r, GpuMode::Batched);
    let (worst, worst_sum) = max_row_difference(&hw, &batched);
    let fixed = 3.0 * (r * r) as f64 / FIXED_POINT_SCALE;
    assert!(worst <= fixed && worst_sum <= fixed, "batched vs HW: {worst:e}, sums {worst_sum:e} > {fixed:e}");
}

#[test]
fn hw_sc_sends_the_polygons_of_the_cpus_sc_and_draws_what_hw_draws() {
    let Some(ctx) = context() else { return };
    let r = 32;
    for name in ["geometry1", "geometry2"] {
        let mesh = mesh(name, 1);
        let n = mesh.patches().len();
        let options = HemicubeOptions { resolution: r, coherence: Coherence::SC, grid_cells: None };
        let cpu = HemicubeEngine::new(&mesh, options).unwrap();
        let (hw, sc) =
            (gpu_engine(&mesh, &ctx, r, GpuMode::Hw), gpu_engine(&mesh, &ctx, r, GpuMode::HwSpatial));
        let (mut cws, mut hws, mut sws) = (cpu.workspace(), hw.workspace(), sc.workspace());
        let (mut crow, mut hrow, mut srow) =
            (FormFactorRow::new(n), FormFactorRow::new(n), FormFactorRow::new(n));
        let mut culled = 0;
        for shooter in (0..n).step_by(3) {
            cpu.row(shooter, &mut cws, &mut crow);
            hw.row(shooter, &mut hws, &mut hrow);
            sc.row(shooter, &mut sws, &mut srow);
            let sent = sc.sent_patches(&sws).unwrap();
            assert_eq!(
                sent,
                cws.candidates(),
                "{name}, shooter {shooter}: HW+SC and the CPU's SC send different polygons"
            );
            culled += n - sent.len();
            // The same triangles but those behind the shooter, drawn by the
            // same pipeline: the same item buffer, the same sums.
            assert!(
                hws.items() == sws.items(),
                "{name}, shooter {shooter}: HW+SC draws other pixels than HW"
            );
            assert_eq!(hrow.values(), srow.values(), "{name}, shooter {shooter}");
        }
        assert!(culled > n, "{name}: the grid culled {culled} polygons over all rows");
        assert_eq!(hw.sent_patches(&hws), None);
    }
}

#[test]
fn rows_sum_to_one_in_a_closed_cube() {
    let Some(ctx) = context() else { return };
    let mesh = mesh("cube", 4);
    for mode in [GpuMode::Hw, GpuMode::HwSpatial, GpuMode::Batched] {
        let engine = gpu_engine(&mesh, &ctx, 40, mode);
        let mut ws = engine.workspace();
        let mut row = FormFactorRow::new(mesh.patches().len());
        for i in 0..mesh.patches().len() {
            engine.row(i, &mut ws, &mut row);
            // Every pixel sees a wall: the row is the sum of all delta
            // factors, 1 up to rounding (f64: ~1e-13; fixed point: one
            // rounding of 2^-32 per run end, < 1e-9 for 3 x 40² pixels).
            assert!((row.sum() - 1.0).abs() < 1e-9, "{mode:?} row {i}: sum {}", row.sum());
        }
    }
}
