// The ENC's filled areas (after enc_common.wgsl): triangles kept on the GPU in the display's
// plane, moved to the screen by the view, coloured by the token each vertex carries, looked up
// in the palette of the time of day.

struct AreaOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(flat) colour: vec4<f32>,
};

@vertex
fn vs_main(@location(0) en: vec2<f32>, @location(1) token: u32) -> AreaOut {
    var o: AreaOut;
    if (token == HIDDEN) {
        // every vertex of a hidden triangle to one point: nothing is drawn
        o.pos = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        o.colour = vec4<f32>(0.0);
        return o;
    }
    o.pos = to_clip(to_screen(en));
    o.colour = u.palette[min(token, 31u)];
    return o;
}

@fragment
fn fs_main(i: AreaOut) -> @location(0) vec4<f32> {
    return i.colour;
}
