// The ENC's lines (after enc_common.wgsl): one quadrangle a segment kept on the GPU in the
// display's plane. Each vertex is pushed out from its segment by half the line's width (plus a
// point for the edge's anti-aliasing) across the segment as the screen shows it, so the width
// stays in screen points at every scale; dashes and dots are cut by the distance along the
// line in points.

struct LineOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec4<f32>,
    // points across the line from its centre, and its half width
    @location(1) across: f32,
    @location(2) @interpolate(flat) half_width: f32,
    @location(3) along_pt: f32,
    @location(4) @interpolate(flat) dash: u32,
};

@vertex
fn vs_main(
    @location(0) en: vec2<f32>,
    @location(1) normal: vec2<f32>,
    @location(2) side_along: vec2<f32>,
    @location(3) style: u32,
) -> LineOut {
    var o: LineOut;
    if (style == HIDDEN) {
        o.pos = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        o.colour = vec4<f32>(0.0);
        return o;
    }
    let token = style & 0xffu;
    let width = f32((style >> 8u) & 0xffu) / 4.0;
    let half_width = width * 0.5;
    let reach = half_width + 1.0;
    let across_dir = normalize(to_screen_vec(normal));
    o.pos = to_clip(to_screen(en) + across_dir * (side_along.x * reach));
    o.colour = u.palette[min(token, 31u)];
    o.across = side_along.x * reach;
    o.half_width = half_width;
    o.along_pt = side_along.y * u.points_per_metre;
    o.dash = (style >> 16u) & 3u;
    return o;
}

@fragment
fn fs_main(i: LineOut) -> @location(0) vec4<f32> {
    // dashed: 8 points on, 5 off; dotted: dots 4 points apart
    if (i.dash == 1u && fract(i.along_pt / 13.0) > 8.0 / 13.0) {
        discard;
    }
    if (i.dash == 2u && fract(i.along_pt / 4.0) > 0.4) {
        discard;
    }
    // full inside the width, fading to nothing over a point centred a quarter point outside
    // it: as much ink as egui's feathered strokes on the CPU path give (tests/ui.rs compares)
    let coverage = clamp(i.half_width + 0.75 - abs(i.across), 0.0, 1.0);
    return i.colour * coverage;
}
