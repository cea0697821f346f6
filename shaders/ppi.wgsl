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
    threshold: f32,           // 0..1, echoes below are not shown
    spokes: f32,
    cells: f32,
    max_age_s: f32,           // rows older than this are not shown (stale after a range change)
    up_rad: f32,              // frame bearing at the top of the screen (head up, course up)
    _pad: f32,
    colour: vec4<f32>,        // echo colour, straight alpha
};

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var echo_tex: texture_2d<f32>;
@group(0) @binding(2) var age_tex: texture_2d<f32>;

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
    let n_spokes = i32(u.spokes);
    let row = (i32(floor(b / TAU * u.spokes + 0.5))) % n_spokes;
    let cell = min(i32(r / u.range_m * u.cells), i32(u.cells) - 1);
    let v = textureLoad(echo_tex, vec2<i32>(cell, row), 0).r;
    let t = textureLoad(age_tex, vec2<i32>(row, 0), 0).r;
    let age = u.now_s - t;
    if (age < -0.5 || age > u.max_age_s) {
        discard;
    }
    let fade = exp(-max(age, 0.0) / u.afterglow_s);
    let strength = clamp((v - u.threshold) / (1.0 - u.threshold), 0.0, 1.0);
    let a = u.colour.a * fade * min(1.0, strength * 1.6);
    if (a <= 0.004) {
        discard;
    }
    return vec4<f32>(u.colour.rgb * a, a);
}
