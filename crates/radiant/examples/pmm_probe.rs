use radiant::render::pmm::PmmSettings;
use radiant::render::*;
use radiant::scene::builtin_scene;
use radiant::geom::Subdivision;
fn main() {
    let name = std::env::args().nth(1).unwrap_or("cornell-box".into());
    let size: u32 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(32);
    let scene = builtin_scene(&name).unwrap();
    let scene = scene.clone().with_camera(scene.camera().with_size(size, size).unwrap());
    let side = scene.mesh().bounds().extent().length() / 16.0;
    let mut settings = PmmSettings::default();
    settings.radiosity.patches = Subdivision { factor: 1, max_area: Some(side * side) };
    settings.final_fraction = 1e-4; settings.high.min_samples = 16; let el: u32 = std::env::args().nth(3).map(|s| s.parse().unwrap()).unwrap_or(2); settings.radiosity.elements = Subdivision { factor: el, max_area: None }; settings.radiosity.hemicube.resolution = std::env::args().nth(4).map(|s| s.parse().unwrap()).unwrap_or(150);
    let opt = RenderOptions { integrator: Integrator::Pmm(settings), budget: Budget::Samples(1), ..RenderOptions::default() };
    let t = std::time::Instant::now();
    let out = render_scene(&scene, &opt, Start::default(), &mut |_: &Progress, _: &Film| Flow::Continue).unwrap();
    println!("pmm {:.2}s", t.elapsed().as_secs_f64());
    for l in out.film.layers() { println!("{:14} {:?}", l.name(), out.film.mean_image(l.name()).unwrap().mean()); }
    println!("display {:?}", out.film.display_image().mean());
    for depth in [2, 65] {
        let p = RenderOptions { integrator: Integrator::Path(PathTracer { max_depth: depth, ..PathTracer::default() }), budget: Budget::Samples(256), filter: Filter::Box, ..RenderOptions::default() };
        let o = render_scene(&scene, &p, Start::default(), &mut |_: &Progress, _: &Film| Flow::Continue).unwrap();
        println!("path depth {depth}: {:?}", o.film.display_image().mean());
        if depth == 1 {
            let a = o.film.display_image(); let b = out.film.mean_image("emission").unwrap();
            for k in 0..a.pixels.len() { if (a.pixels[k].r - b.pixels[k].r).abs() > 0.5 { println!("px {k} path {:.3} pmm {:.3} n {}", a.pixels[k].r, b.pixels[k].r, out.film.layer("hf").unwrap().pixels()[k].count()); } }
        }
    }
}
#[allow(dead_code)]
fn unused() {}
