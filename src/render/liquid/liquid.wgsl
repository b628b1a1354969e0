// bevy_ips: a liquid layer's surface, from the sum of its particles' soft disks.
//
// The sum texture (the layer's offscreen camera, the same area as this view at half its
// resolution) holds in rgb each disk's linear colour times its weight, and the weight in alpha.
// Where the weight reaches the threshold the liquid is drawn in the average colour (rgb over
// alpha), with a soft edge and a lighter rim just inside the surface.
#import bevy_render::view::View

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var sum: texture_2d<f32>;
@group(1) @binding(1) var sum_sampler: sampler;
// x: the threshold.
@group(1) @binding(2) var<uniform> params: vec4<f32>;

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vertex(@builtin(vertex_index) i: u32) -> VertexOutput {
    // One triangle over the whole view: (-1,-1) (3,-1) (-1,3).
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - vec2<f32>(1.0);
    // The depth of the particles' plane (world z = 0), so opaque 2D items in front still hide it.
    let plane = view.clip_from_world * vec4<f32>(0.0, 0.0, 0.0, 1.0);
    var out: VertexOutput;
    out.clip_position = vec4<f32>(xy, plane.z / plane.w, 1.0);
    out.uv = vec2<f32>(xy.x * 0.5 + 0.5, 0.5 - xy.y * 0.5);
    return out;
}

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    let s = textureSampleLevel(sum, sum_sampler, in.uv, 0.0);
    let t = params.x;
    if (s.a < 0.8 * t) {
        discard;
    }
    let colour = s.rgb / max(s.a, 1e-5);
    let a = smoothstep(0.8 * t, 1.1 * t, s.a);
    let rim = 1.0 - smoothstep(t, 1.6 * t, s.a);
    let c = colour + (vec3<f32>(1.0) - colour) * (0.35 * rim);
    return vec4<f32>(c * a, a);
}
