// bevy_ips: every particle of every system in one instanced draw, read from storage buffers.
//
// One triangle per particle (three vertices, half the vertex work and triangle setup of a quad)
// covering the particle's square; fragments outside the square are discarded. Colours leave the
// fragment shader premultiplied, so alpha and additive systems share one blend state (ONE,
// ONE_MINUS_SRC_ALPHA): an additive particle writes alpha 0.
#import bevy_render::view::View

@group(0) @binding(0) var<uniform> view: View;
// Every layer: the built-in masks, then the game's images and sheet frames.
@group(1) @binding(0) var masks: texture_2d_array<f32>;
@group(1) @binding(1) var masks_sampler: sampler;

// The particles in pool order as the last tick left them, five words each: x, y (f32 bits);
// velocity (two f16); size and age in seconds (two f16); sRGB colour (8 bits a channel,
// alpha = opacity).
@group(2) @binding(0) var<storage, read> particles: array<u32>;
// For each drawn slot (the instance index), the particle drawn there: spawn order per system.
@group(2) @binding(1) var<storage, read> order: array<u32>;
// x: how far behind the simulation the frame is drawn, seconds (f32 bits: the interpolation's
// lag); y: the number of entries in `systems`.
@group(2) @binding(2) var<uniform> frame: vec4<u32>;
// Per drawn system, in pool order, two words: the index of its first particle, and its look:
// mask layer (bits 0-7), additive (bit 8), whose particles have turns (bit 9).
@group(2) @binding(3) var<storage, read> systems: array<u32>;
// Per particle of a system with turns: texture layer (bits 0-7) and angle (a fraction of a
// turn, bits 16-31).
@group(2) @binding(4) var<storage, read> turns: array<u32>;

struct Instance {
    position: vec2<f32>,
    size: f32,
    // Bits 0-7: texture layer; bit 8: additive; bits 16-31: angle.
    look: u32,
    color: vec4<f32>,
};

// The look of the system particle `index` belongs to: that of the last entry in `systems`
// starting at or before it.
fn look_of(index: u32) -> u32 {
    var lo = 0u;
    var hi = frame.y;
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (systems[2u * mid] <= index) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return systems[2u * lo + 1u];
}

fn instance_at(slot: u32) -> Instance {
    let index = order[slot];
    let base = index * 5u;
    var out: Instance;
    let at_tick = vec2<f32>(bitcast<f32>(particles[base]), bitcast<f32>(particles[base + 1u]));
    let velocity = unpack2x16float(particles[base + 2u]);
    let size_age = unpack2x16float(particles[base + 3u]);
    out.size = size_age.x;
    out.color = unpack4x8unorm(particles[base + 4u]);
    // Drawn `lag` back along its velocity, or at its birth place if it is younger.
    let lag = bitcast<f32>(frame.x);
    out.position = at_tick - velocity * max(min(lag, size_age.y), 0.0);
    let look = look_of(index);
    out.look = look & 0x1ffu;
    if ((look & 0x200u) != 0u) {
        let turn = turns[index];
        out.look = (look & 0x100u) | (turn & 0xffff00ffu);
    }
    return out;
}

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    // The particle's square is uv in 0..1; the triangle reaches 2.
    @location(0) uv: vec2<f32>,
    // Linear colour and opacity (one per particle: flat, nothing to interpolate).
    @location(1) @interpolate(flat) color: vec4<f32>,
    // The texture layer, or -1 for the procedural soft circle (layer 0).
    @location(2) @interpolate(flat) layer: i32,
    // 1 for alpha blending, 0 for additive.
    @location(3) @interpolate(flat) keep_alpha: f32,
};

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

@vertex
fn vertex(
    @builtin(vertex_index) vertex_index: u32,
    @builtin(instance_index) slot: u32,
) -> VertexOutput {
    let instance = instance_at(slot);
    let layer = i32(instance.look & 0xffu);
    // In square units (the particle's square is 0..1): for a texture, a right triangle with legs
    // of twice the side, corners (0,0) (2,0) (0,2); for the procedural circle, the equilateral
    // triangle around the circle (35% less area to rasterise), corners 1 from the centre.
    var corner = vec2<f32>(f32(vertex_index == 1u) * 2.0, f32(vertex_index == 2u) * 2.0);
    if (layer == 0) {
        var cx = array<f32, 3>(0.5, -0.3660254, 1.3660254);
        var cy = array<f32, 3>(1.5, 0.0, 0.0);
        corner = vec2<f32>(cx[vertex_index], cy[vertex_index]);
    }
    let size = instance.size;
    let angle = f32(instance.look >> 16u) * (6.283185307 / 65536.0);
    let c = cos(angle);
    let s = sin(angle);
    let local = (corner - vec2<f32>(0.5)) * size;
    let world = instance.position + vec2<f32>(c * local.x - s * local.y, s * local.x + c * local.y);
    var out: VertexOutput;
    out.clip_position = view.clip_from_world * vec4<f32>(world, 0.0, 1.0);
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    out.color = vec4<f32>(srgb_to_linear(instance.color.rgb), instance.color.a);
    out.layer = select(layer, -1, layer == 0);
    out.keep_alpha = f32(((instance.look >> 8u) & 1u) == 0u);
    return out;
}

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    var texel = vec4<f32>(1.0);
    if (in.layer < 0) {
        // The soft circle: smoothstep of 1 - r, the committed mask's formula.
        let r = length(in.uv * 2.0 - vec2<f32>(1.0));
        if (r >= 1.0) {
            discard;
        }
        let t = 1.0 - r;
        texel.a = t * t * (3.0 - 2.0 * t);
    } else {
        if (any(in.uv > vec2<f32>(1.0)) || any(in.uv < vec2<f32>(0.0))) {
            discard;
        }
        // Level 0 (the array has no mips): no derivatives, so fine after a discard. Masks are
        // white; a game image's colours multiply the particle's.
        texel = textureSampleLevel(masks, masks_sampler, in.uv, in.layer, 0.0);
    }
    let a = in.color.a * texel.a;
    return vec4<f32>(in.color.rgb * texel.rgb * a, a * in.keep_alpha);
}
