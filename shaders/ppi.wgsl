// The radar sweep: polar echo texture (cells x spokes, north-up) mapped to the screen.
//
// Each fragment is turned into east/north metres from the antenna, then into range and true
// bearing, which pick one texel of the echo texture. The row's last write time gives the age
// since the sweep passed, which fades the echo (afterglow). Output is premultiplied alpha,
// transparent where there is no echo, so the chart shows through.

struct Uniforms {
    rect_min: vec2<f32>,      // callback rectangle, points
    rect_size: vec2<f32>,
    antenna: vec2<f32>,       // antenna position, points
    metres_per_point: f32,
    range_m: f32,
    now_s: f32,               // seconds since the drill's epoch
    afterglow_s: f32,         // e-folding time of the afterglow
    rain_cells: f32,          // rain differentiation: cells back it looks (0 = off)
    spokes: f32,
    cells: f32,
    max_age_s: f32,           // rows older than this are not shown (stale after a range change)
    up_rad: f32,              // frame bearing at the top of the screen (head up, course up)
    _pad: f32,
    colour: vec4<f32>,        // echo colour, straight alpha
    trail_offset: vec2<f32>,  // echo trails' grid centre from the antenna, metres (east, north)
    trail_cell_m: f32,
    trail_cells: f32,
    trail_now_s: f32,         // seconds since the trails' epoch
    trail_span_s: f32,        // how long trails last; 0 = off
    _pad2: vec2<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var echo_tex: texture_2d<f32>;
@group(0) @binding(2) var age_tex: texture_2d<f32>;
@group(0) @binding(3) var trail_tex: texture_2d<u32>;
@group(0) @binding(4) var threshold_tex: texture_2d<f32>;  // 0..1 per range cell: gain and sea

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    // one triangle covering the viewport, which egui sets to the callback rectangle
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var o: VsOut;
    o.pos = vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
    o.uv = vec2<f32>(p.x, 1.0 - p.y);
    return o;
}

const TAU: f32 = 6.283185307179586;

// The echo trail at a point of the frame (metres from the antenna): its opacity, fading with
// age over the trail's span; 0 where no echo was in that span.
fn trail_alpha(east: f32, north: f32) -> f32 {
    if (u.trail_span_s <= 0.0) {
        return 0.0;
    }
    let p = vec2<f32>(east, north) - u.trail_offset;
    let half = u.trail_cells * 0.5;
    let x = floor(p.x / u.trail_cell_m + half);
    let y = floor(half - p.y / u.trail_cell_m);
    if (x < 0.0 || y < 0.0 || x >= u.trail_cells || y >= u.trail_cells) {
        return 0.0;
    }
    let s = textureLoad(trail_tex, vec2<i32>(i32(x), i32(y)), 0).r;
    if (s == 0u) {
        return 0.0;
    }
    let age = u.trail_now_s - f32(s - 1u);
    if (age < 0.0 || age > u.trail_span_s) {
        return 0.0;
    }
    return 0.4 * (1.0 - 0.6 * min(age / u.trail_span_s, 1.0));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let pt = u.rect_min + in.uv * u.rect_size;
    let d = (pt - u.antenna) * u.metres_per_point;
    // the screen turned back to the frame: right and up by the bearing at the top
    let c = cos(u.up_rad);
    let s = sin(u.up_rad);
    let up = -d.y;
    let east = d.x * c + up * s;
    let north = -d.x * s + up * c;
    let r = length(vec2<f32>(east, north));
    if (r >= u.range_m) {
        discard;
    }
    var b = atan2(east, north);
    if (b < 0.0) {
        b = b + TAU;
    }
    let trail = trail_alpha(east, north);
    let n_spokes = i32(u.spokes);
    let row = (i32(floor(b / TAU * u.spokes + 0.5))) % n_spokes;
    let cell = min(i32(r / u.range_m * u.cells), i32(u.cells) - 1);
    var v = textureLoad(echo_tex, vec2<i32>(cell, row), 0).r;
    // rain (differentiation, display side): what rises above the cells just before it
    let k = i32(u.rain_cells);
    if (k > 0 && cell > 0) {
        var sum = 0.0;
        let lo = max(cell - k, 0);
        for (var j = lo; j < cell; j = j + 1) {
            sum = sum + textureLoad(echo_tex, vec2<i32>(j, row), 0).r;
        }
        v = max(v - sum / f32(cell - lo), 0.0) * 1.5;
    }
    let threshold = textureLoad(threshold_tex, vec2<i32>(cell, 0), 0).r;
    let t = textureLoad(age_tex, vec2<i32>(row, 0), 0).r;
    let age = u.now_s - t;
    var a = 0.0;
    // rows older than max_age (stale after a range change) show no echo, but their trails
    if (age >= -0.5 && age <= u.max_age_s) {
        let fade = exp(-max(age, 0.0) / u.afterglow_s);
        let strength = clamp((v - threshold) / max(1.0 - threshold, 0.01), 0.0, 1.0);
        a = u.colour.a * fade * min(1.0, strength * 1.6);
    }
    a = max(a, u.colour.a * trail);
    if (a <= 0.004) {
        discard;
    }
    return vec4<f32>(u.colour.rgb * a, a);
}
