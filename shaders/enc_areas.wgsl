// The ENC's filled areas: triangles kept on the GPU in the display's plane (metres east and
// north of the plane's origin), moved to the screen here by the view, coloured by the colour
// token each vertex carries, looked up in the palette of the time of day.

struct Uniforms {
    rect_centre_pt: vec2<f32>,   // the chart rectangle's centre, points
    rect_min_pt: vec2<f32>,      // callback rectangle, points
    rect_size_pt: vec2<f32>,
    view_centre_m: vec2<f32>,   // the plane point at the rectangle's centre, metres
    points_per_metre: f32,
    up_rad: f32,              // the frame bearing at the top of the screen
    _pad: vec2<f32>,
    palette: array<vec4<f32>, 32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

// a token of this value: the feature is not shown (display category, SCAMIN)
const HIDDEN: u32 = 0xffffffffu;

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec4<f32>,
};

@vertex
fn vs_main(@location(0) en: vec2<f32>, @location(1) token: u32) -> VsOut {
    var o: VsOut;
    if (token == HIDDEN) {
        // every vertex of a hidden triangle to one point: nothing is drawn
        o.pos = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        o.colour = vec4<f32>(0.0);
        return o;
    }
    let d = en - u.view_centre_m;
    let s = sin(u.up_rad);
    let c = cos(u.up_rad);
    let x = (d.x * c - d.y * s) * u.points_per_metre;
    let up = (d.x * s + d.y * c) * u.points_per_metre;
    let screen = u.rect_centre_pt + vec2<f32>(x, -up);
    let ndc = (screen - u.rect_min_pt) / u.rect_size_pt * 2.0 - 1.0;
    o.pos = vec4<f32>(ndc.x, -ndc.y, 0.0, 1.0);
    o.colour = u.palette[min(token, 31u)];
    return o;
}

@fragment
fn fs_main(i: VsOut) -> @location(0) vec4<f32> {
    return i.colour;
}
