// What the ENC's two shaders share (each is this file followed by its own): the view, the
// palette, and the plane-to-screen transform of `ui::view::ChartView`.

struct Uniforms {
    rect_centre_pt: vec2<f32>,  // the chart rectangle's centre, points
    rect_min_pt: vec2<f32>,     // callback rectangle, points
    rect_size_pt: vec2<f32>,
    view_centre_m: vec2<f32>,   // the plane point at the rectangle's centre, metres
    points_per_metre: f32,
    up_rad: f32,                // the frame bearing at the top of the screen
    _pad: vec2<f32>,
    palette: array<vec4<f32>, 32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

// a style of this value: the feature is not shown (display category, SCAMIN)
const HIDDEN: u32 = 0xffffffffu;

// a plane vector (east, north) turned to the screen (x right, y down), not scaled
fn to_screen_vec(d: vec2<f32>) -> vec2<f32> {
    let s = sin(u.up_rad);
    let c = cos(u.up_rad);
    return vec2<f32>(d.x * c - d.y * s, -(d.x * s + d.y * c));
}

// a plane point (metres) on the screen (points)
fn to_screen(en: vec2<f32>) -> vec2<f32> {
    return u.rect_centre_pt + to_screen_vec(en - u.view_centre_m) * u.points_per_metre;
}

// a screen point (points) in clip space, the viewport being the callback rectangle
fn to_clip(screen: vec2<f32>) -> vec4<f32> {
    let ndc = (screen - u.rect_min_pt) / u.rect_size_pt * 2.0 - 1.0;
    return vec4<f32>(ndc.x, -ndc.y, 0.0, 1.0);
}
