// Item buffers -> per-patch fixed-point form factors (see reduce.rs).
// One invocation per scan line of one face tile of the atlas: it walks the line,
// and for every maximal run of one id adds E[end] - E[start] of the face's
// exclusive fixed-point prefix table to sums[shooter * patches + id].

struct Params {
    resolution: u32,
    patches: u32,
    layers: u32,
    side_offset: u32,
    columns: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var items: texture_2d<u32>;
@group(0) @binding(1) var<storage, read> prefix: array<u32>;
@group(0) @binding(2) var<storage, read_write> sums: array<atomic<u32>>;
@group(0) @binding(3) var<uniform> params: Params;

const NONE: u32 = 0xffffffffu;

fn flush(id: u32, shooter: u32, base: u32, start: u32, end: u32) {
    if (id != NONE && end > start) {
        atomicAdd(&sums[shooter * params.patches + id], prefix[base + end] - prefix[base + start]);
    }
}

@compute @workgroup_size(64)
fn reduce_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = params.resolution;
    let layer = gid.x / r;
    let row = gid.x % r;
    if (layer >= params.layers) {
        return;
    }
    let face = layer % 5u;
    let shooter = layer / 5u;
    let side = face != 0u;
    if (side && row >= r / 2u) {
        return;
    }
    let base = select(0u, params.side_offset, side) + row * r;
    let origin = vec2<u32>(layer % params.columns, layer / params.columns) * r;
    var run_id = NONE;
    var run_start = 0u;
    for (var c = 0u; c < r; c++) {
        let id = textureLoad(items, origin + vec2<u32>(c, row), 0).r;
        if (id != run_id) {
            flush(run_id, shooter, base, run_start, c);
            run_id = id;
            run_start = c;
        }
    }
    flush(run_id, shooter, base, run_start, r);
}
