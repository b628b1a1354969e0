// bevy_ips: a field drawn as a colour map over its rectangle of the world.
//
// The texture holds the field's values (one texel a cell, row 0 the lowest); the colour runs
// from transparent at the bottom of the range through red and orange to a pale yellow at the
// top, premultiplied, its opacity rising with the value.
#import bevy_render::view::View

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var field: texture_2d<f32>;
@group(1) @binding(1) var field_sampler: sampler;

struct Overlay {
    // min x, min y, max x, max y of the field's rectangle.
    rect: vec4<f32>,
    // The values drawn transparent and at full colour, then the opacity at the top.
    range_opacity: vec4<f32>,
};
@group(1) @binding(2) var<uniform> overlay: Overlay;

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vertex(@builtin(vertex_index) i: u32) -> VertexOutput {
    // Two triangles: (0,0) (1,0) (0,1), (0,1) (1,0) (1,1).
    var xs = array<f32, 6>(0.0, 1.0, 0.0, 0.0, 1.0, 1.0);
    var ys = array<f32, 6>(0.0, 0.0, 1.0, 1.0, 0.0, 1.0);
    let c = vec2<f32>(xs[i], ys[i]);
    let world = mix(overlay.rect.xy, overlay.rect.zw, c);
    var out: VertexOutput;
    out.clip_position = view.clip_from_world * vec4<f32>(world, 0.0, 1.0);
    out.uv = c;
    return out;
}

// The map in linear colour: dark red, red, orange, pale yellow.
fn ramp(t: f32) -> vec3<f32> {
    let a = vec3<f32>(0.25, 0.0, 0.02);
    let b = vec3<f32>(0.9, 0.05, 0.02);
    let c = vec3<f32>(1.0, 0.45, 0.02);
    let d = vec3<f32>(1.0, 0.95, 0.6);
    if (t < 0.33) {
        return mix(a, b, t / 0.33);
    }
    if (t < 0.66) {
        return mix(b, c, (t - 0.33) / 0.33);
    }
    return mix(c, d, (t - 0.66) / 0.34);
}

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    let v = textureSampleLevel(field, field_sampler, in.uv, 0.0).r;
    let lo = overlay.range_opacity.x;
    let hi = overlay.range_opacity.y;
    let t = clamp((v - lo) / (hi - lo), 0.0, 1.0);
    let a = overlay.range_opacity.z * t;
    return vec4<f32>(ramp(t) * a, a);
}
