// Item-buffer rasterisation of one hemi-cube face (see raster.rs).
//
// Clip coordinates for face coordinates (a, b, d) of a vertex:
//   top:  (a, -b, near, d)       -> x/w = a/d, y/w = -b/d     in [-1, 1]
//   side: (a, d - 2b, near, d)   -> x/w = a/d, y/w = 1 - 2b/d, b/d in [0, 1]
// so framebuffer row r (y down) holds b/d = -1 + (r + 1/2) 2/R on the top
// and (r + 1/2) 2/R on a side (viewport R x R/2), the CPU convention; and
// z/w = near/d, affine in screen space, larger = nearer, 0 <= z <= w is
// the near plane d >= near.

struct View {
    eye: vec4<f32>,
    a: vec4<f32>,
    b: vec4<f32>,
    d: vec4<f32>,
    shooter: u32,
    side: u32,
    near: f32,
    tolerance: f32,
}

struct PatchPlane {
    centroid: vec4<f32>,
    normal: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> views: array<View>;
@group(0) @binding(1) var<storage, read> planes: array<PatchPlane>;

struct Varyings {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
}

@vertex
fn vertex_main(
    @location(0) position: vec3<f32>,
    @location(1) id: u32,
    @builtin(instance_index) view_index: u32,
) -> Varyings {
    let view = views[view_index];
    let plane = planes[id];
    var out: Varyings;
    out.id = id;
    // Back-face elimination (seed line ~310), the same for the three
    // corners of a triangle: a rejected one lands wholly behind z = 0.
    let front = dot(view.eye.xyz - plane.centroid.xyz, plane.normal.xyz) > view.tolerance;
    if (!front || id == view.shooter) {
        out.position = vec4<f32>(0.0, 0.0, -1.0, 1.0);
        return out;
    }
    let r = position - view.eye.xyz;
    let a = dot(r, view.a.xyz);
    let b = dot(r, view.b.xyz);
    let d = dot(r, view.d.xyz);
    let y = select(-b, d - 2.0 * b, view.side == 1u);
    out.position = vec4<f32>(a, y, view.near, d);
    return out;
}

@fragment
fn fragment_main(in: Varyings) -> @location(0) u32 {
    return in.id;
}
