// bevy_ips: every particle of every system in one instanced draw.
#import bevy_render::view::View

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var masks: texture_2d_array<f32>;
@group(1) @binding(1) var masks_sampler: sampler;

struct Instance {
    // Centre in world units.
    @location(0) position: vec2<f32>,
    // Low half: size (f16); high half: texture layer (f16).
    @location(1) size_layer: u32,
    // sRGB colour, alpha = opacity.
    @location(2) color: vec4<f32>,
};

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
    @location(2) @interpolate(flat) layer: i32,
};

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

@vertex
fn vertex(@builtin(vertex_index) vertex_index: u32, instance: Instance) -> VertexOutput {
    // Two triangles from the vertex index: corners (0,0) (1,0) (1,1) (0,0) (1,1) (0,1).
    var xs = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var ys = array<f32, 6>(0.0, 0.0, 1.0, 0.0, 1.0, 1.0);
    let corner = vec2<f32>(xs[vertex_index], ys[vertex_index]);
    let size_layer = unpack2x16float(instance.size_layer);
    let world = instance.position + (corner - vec2<f32>(0.5)) * size_layer.x;
    var out: VertexOutput;
    out.clip_position = view.clip_from_world * vec4<f32>(world, 0.0, 1.0);
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    out.color = vec4<f32>(srgb_to_linear(instance.color.rgb), instance.color.a);
    out.layer = i32(size_layer.y + 0.5);
    return out;
}

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    // The texture is an alpha mask: RGB from the particle, alpha = mask × opacity.
    let mask = textureSample(masks, masks_sampler, in.uv, in.layer).a;
    return vec4<f32>(in.color.rgb, in.color.a * mask);
}
