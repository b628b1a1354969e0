// bevy_ips: every particle of every system in one instanced draw, read from storage buffers.
//
// One triangle per particle (three vertices, half the vertex work and triangle setup of a quad)
// covering the particle's square; fragments outside the square are discarded. Colours leave the
// fragment shader premultiplied, so alpha and additive systems share one blend state (ONE,
// ONE_MINUS_SRC_ALPHA): an additive particle writes alpha 0.
#import bevy_render::view::View
#import bevy_ips::ease::ease

@group(0) @binding(0) var<uniform> view: View;
// Every layer: the built-in masks, then the game's images and sheet frames.
@group(1) @binding(0) var masks: texture_2d_array<f32>;
@group(1) @binding(1) var masks_sampler: sampler;

// The particles in pool order as the last tick left them, five words each: x, y (f32 bits);
// velocity (two f16); size and age in seconds (two f16); sRGB colour (8 bits a channel,
// alpha = opacity, or the own alpha for a system with life words).
@group(2) @binding(0) var<storage, read> particles: array<u32>;
// For each drawn slot (the instance index), the particle drawn there: spawn order per system
// (a ribbon system's by strand). Then the ribbon systems' chain words, one per slot of theirs:
// how many slots of its strand are before it (bits 0-15) and after it (bits 16-31).
@group(2) @binding(1) var<storage, read> order: array<u32>;
// x: how far behind the simulation the frame is drawn, seconds (f32 bits: the interpolation's
// lag); y: the number of entries in `systems`; z: the number of drawn slots (where the chain
// words start).
@group(2) @binding(2) var<uniform> frame: vec4<u32>;
// Per drawn system, in pool order, four words: the index of its first particle; its look
// (mask layer in bits 0-7, then the flags below; for ribbons the taper in bits 16-31); the
// offset of its record from the first record word (which follows the last entry); for a
// liquid, its spread (f32 bits), for ribbons where their chain words start. Then the
// records: in flag order, the rotation's draws (angle min and span, spin min and span, then
// the two draws' multiplier and mask), the flipbook (first layer, frames, cycles) and each
// curve (its stop count n, its n times, then its n stops' values: five for colour, tint rgba
// and base, one for the others; then the ease of each of the n - 1 ways between two stops, two
// words each: see `bevy_ips::ease`).
@group(2) @binding(3) var<storage, read> systems: array<u32>;
// Per particle of a system with life words: its age fraction (unorm, bits 0-15) and its
// rotation key (bits 16-31).
@group(2) @binding(4) var<storage, read> lives: array<u32>;

const ADDITIVE: u32 = 0x100u;
const LIFE_WORDS: u32 = 0x200u;
const ROTATION: u32 = 0x400u;
const FLIPBOOK: u32 = 0x800u;
const COLOR: u32 = 0x1000u;
const OPACITY: u32 = 0x2000u;
const SIZE: u32 = 0x4000u;
const RIBBON: u32 = 0x8000u;

struct Instance {
    position: vec2<f32>,
    size: f32,
    // Linear colour, alpha the opacity.
    color: vec4<f32>,
    layer: u32,
    additive: bool,
    angle: f32,
};

// The table entry of the system particle `index` belongs to: the last one starting at or
// before it.
fn entry_of(index: u32) -> u32 {
    var lo = 0u;
    var hi = frame.y;
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (systems[4u * mid] <= index) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 4u * lo;
}

fn word(at: u32) -> f32 {
    return bitcast<f32>(systems[at]);
}

// Where a curve (its words from `at`) is at `t`: the stop before and the fraction to the next,
// clamped to the first and last stops.
struct Between {
    lo: u32,
    hi: u32,
    f: f32,
};

// `width`: the values a stop has. The fraction is eased by the way's ease.
fn between(at: u32, t: f32, width: u32) -> Between {
    let n = systems[at];
    var out = Between(0u, 0u, 0.0);
    if (t <= word(at + 1u)) {
        return out;
    }
    if (t >= word(at + n)) {
        out.lo = n - 1u;
        out.hi = n - 1u;
        return out;
    }
    var lo = 0u;
    var hi = n - 1u;
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (word(at + 1u + mid) <= t) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t0 = word(at + 1u + lo);
    out.lo = lo;
    out.hi = hi;
    let eases = at + 1u + n * (1u + width);
    let f = (t - t0) / (word(at + 1u + hi) - t0);
    out.f = ease(systems[eases + 2u * lo], word(eases + 2u * lo + 1u), f);
    return out;
}

fn scalar_at(at: u32, t: f32) -> f32 {
    let b = between(at, t, 1u);
    let values = at + 1u + systems[at];
    let a = word(values + b.lo);
    return a + (word(values + b.hi) - a) * b.f;
}

// The colour curve at `t` applied to the own colour (linear): tint + own * base.
fn color_at(at: u32, t: f32, own: vec4<f32>) -> vec4<f32> {
    let b = between(at, t, 5u);
    let values = at + 1u + systems[at];
    let p = values + 5u * b.lo;
    let q = values + 5u * b.hi;
    let tint0 = vec4<f32>(word(p), word(p + 1u), word(p + 2u), word(p + 3u));
    let tint1 = vec4<f32>(word(q), word(q + 1u), word(q + 2u), word(q + 3u));
    let base0 = word(p + 4u);
    let tint = tint0 + (tint1 - tint0) * b.f;
    let base = base0 + (word(q + 4u) - base0) * b.f;
    return clamp(tint + own * base, vec4<f32>(0.0), vec4<f32>(1.0));
}

fn curve_words(at: u32, width: u32) -> u32 {
    let n = systems[at];
    return 1u + n * (1u + width) + 2u * max(n, 1u) - 2u;
}

// A counter draw in 0..1 (24 bits) of the key: lowbias32 of key * mul ^ xor.
fn uniform_draw(key: u32, mul: u32, xor: u32) -> f32 {
    var x = (key * mul) ^ xor;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return f32(x >> 8u) * (1.0 / 16777216.0);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// What a system with life words adds: angle, flipbook frame, curves (the record from `at`).
fn apply_life(out: ptr<function, Instance>, look: u32, at_record: u32, life: u32, age: f32) {
    let t = f32(life & 0xffffu) / 65535.0;
    let key = life >> 16u;
    var at = at_record;
    if ((look & ROTATION) != 0u) {
        let angle = word(at) + word(at + 1u) * uniform_draw(key, systems[at + 4u], systems[at + 5u]);
        let spin = word(at + 2u) + word(at + 3u) * uniform_draw(key, systems[at + 6u], systems[at + 7u]);
        (*out).angle = angle + spin * age;
        at += 8u;
    }
    if ((look & FLIPBOOK) != 0u) {
        let frames = systems[at + 1u];
        let cycles = word(at + 2u);
        let k = u32(clamp(t, 0.0, 1.0) * cycles * f32(frames));
        (*out).layer = systems[at] + select(k % frames, min(k, frames - 1u), cycles <= 1.0);
        at += 3u;
    }
    var opacity = 1.0 - t;
    if ((look & COLOR) != 0u) {
        (*out).color = color_at(at, t, (*out).color);
        at += curve_words(at, 5u);
    }
    if ((look & OPACITY) != 0u) {
        opacity = scalar_at(at, t);
        at += curve_words(at, 1u);
    }
    (*out).color.a *= clamp(opacity, 0.0, 1.0);
    if ((look & SIZE) != 0u) {
        (*out).size *= scalar_at(at, t);
    }
}

// Where particle `index` is drawn: `lag` back along its velocity, or at its birth place if it
// is younger.
fn position_of(index: u32) -> vec2<f32> {
    let base = index * 5u;
    let at_tick = vec2<f32>(bitcast<f32>(particles[base]), bitcast<f32>(particles[base + 1u]));
    let velocity = unpack2x16float(particles[base + 2u]);
    let age = unpack2x16float(particles[base + 3u]).y;
    let lag = bitcast<f32>(frame.x);
    return at_tick - velocity * max(min(lag, age), 0.0);
}

fn instance_at(slot: u32) -> Instance {
    let index = order[slot];
    let base = index * 5u;
    var out: Instance;
    let size_age = unpack2x16float(particles[base + 3u]);
    out.size = size_age.x;
    let c = unpack4x8unorm(particles[base + 4u]);
    out.color = vec4<f32>(srgb_to_linear(c.rgb), c.a);
    out.position = position_of(index);
    let entry = entry_of(index);
    let look = systems[entry + 1u];
    out.layer = look & 0xffu;
    out.additive = (look & ADDITIVE) != 0u;
    out.angle = 0.0;
#ifdef LIQUID
    // The liquid's soft disk: the procedural circle, `spread` (the entry's last word) times
    // the size across.
    out.layer = 0u;
    out.size *= word(entry + 3u);
#endif
    // Compiled in only when a drawn system has life words (the pipeline's key).
#ifdef ANY_LIFE_WORDS
    if ((look & LIFE_WORDS) != 0u) {
        let record = 4u * frame.y + systems[entry + 2u];
        apply_life(&out, look, record, lives[index], size_age.y);
    }
#endif
    return out;
}

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    // The particle's square is uv in 0..1; the triangle reaches 2. A ribbon's: u across, v
    // along (0 at its oldest end, 1 at its newest).
    @location(0) uv: vec2<f32>,
    // Linear colour and opacity (one per particle: flat, nothing to interpolate; a ribbon's
    // blends from one particle's to the next).
#ifdef RIBBON
    @location(1) color: vec4<f32>,
#else
    @location(1) @interpolate(flat) color: vec4<f32>,
#endif
    // The texture layer, or -1 for the procedural soft circle (layer 0).
    @location(2) @interpolate(flat) layer: i32,
    // 1 for alpha blending, 0 for additive.
    @location(3) @interpolate(flat) keep_alpha: f32,
};

#ifdef RIBBON
// The chain word of `slot`: how many slots of its strand are before it (x) and after it (y).
fn chain_of(slot: u32) -> vec2<u32> {
    let entry = entry_of(order[slot]);
    let w = order[frame.z + systems[entry + 3u] + slot - systems[entry]];
    return vec2<u32>(w & 0xffffu, w >> 16u);
}

// A ribbon's segment from the particle of `slot` to the next of its strand: two triangles
// (vertices 0-2 and 3-5), each end as wide as its particle, across the strip's direction there
// (from the point before to the point after), narrowed toward the strip's ends by the taper.
// The last slot of a strand joins nothing: its vertices are all outside the view.
@vertex
fn vertex(
    @builtin(vertex_index) vertex_index: u32,
    @builtin(instance_index) slot: u32,
) -> VertexOutput {
    var out: VertexOutput;
    let first = chain_of(slot);
    if (first.y == 0u) {
        out.clip_position = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    var ends = array<u32, 6>(0u, 0u, 1u, 1u, 0u, 1u);
    var sides = array<f32, 6>(-1.0, 1.0, -1.0, -1.0, 1.0, 1.0);
    let at = slot + ends[vertex_index];
    let chain = select(first, chain_of(at), at != slot);
    let instance = instance_at(at);
    let before = position_of(order[at - select(0u, 1u, chain.x > 0u)]);
    let after = position_of(order[at + select(0u, 1u, chain.y > 0u)]);
    let d = after - before;
    let dir = select(vec2<f32>(1.0, 0.0), normalize(d), dot(d, d) > 1e-20);
    let look = systems[entry_of(order[at]) + 1u];
    let taper = f32(look >> 16u) / 65535.0 * 0.5;
    let span = f32(chain.x + chain.y);
    let from_end = f32(min(chain.x, chain.y));
    let narrow = select(1.0, clamp(from_end / (span * taper), 0.0, 1.0), span * taper > 0.0);
    let side = sides[vertex_index];
    let world = instance.position + vec2<f32>(-dir.y, dir.x) * side * 0.5 * instance.size * narrow;
    out.clip_position = view.clip_from_world * vec4<f32>(world, 0.0, 1.0);
    out.uv = vec2<f32>(side * 0.5 + 0.5, f32(chain.x) / max(span, 1.0));
    out.color = instance.color;
    let layer = i32(instance.layer);
    out.layer = select(layer, -1, layer == 0);
    out.keep_alpha = select(1.0, 0.0, instance.additive);
    return out;
}
#else
@vertex
fn vertex(
    @builtin(vertex_index) vertex_index: u32,
    @builtin(instance_index) slot: u32,
) -> VertexOutput {
    let instance = instance_at(slot);
    let layer = i32(instance.layer);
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
    let c = cos(instance.angle);
    let s = sin(instance.angle);
    let local = (corner - vec2<f32>(0.5)) * size;
    let world = instance.position + vec2<f32>(c * local.x - s * local.y, s * local.x + c * local.y);
    var out: VertexOutput;
    out.clip_position = view.clip_from_world * vec4<f32>(world, 0.0, 1.0);
    out.uv = vec2<f32>(corner.x, 1.0 - corner.y);
    out.color = instance.color;
    out.layer = select(layer, -1, layer == 0);
    out.keep_alpha = select(1.0, 0.0, instance.additive);
    return out;
}
#endif

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
#ifdef LIQUID
    // A disk's weight (1 − r²)², its opacity included; the colour weighted by it (added).
    let p = in.uv * 2.0 - vec2<f32>(1.0);
    let k = 1.0 - dot(p, p);
    if (k <= 0.0) {
        discard;
    }
    let w = k * k * in.color.a;
    return vec4<f32>(in.color.rgb * w, w);
#else
#ifdef RIBBON
    // Across the strip: the soft edge of the procedural circle's profile, or the texture.
    var texel = vec4<f32>(1.0);
    if (in.layer < 0) {
        let t = 1.0 - abs(in.uv.x * 2.0 - 1.0);
        texel.a = t * t * (3.0 - 2.0 * t);
    } else {
        texel = textureSampleLevel(masks, masks_sampler, in.uv, in.layer, 0.0);
    }
#else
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
#endif
    let a = in.color.a * texel.a;
    return vec4<f32>(in.color.rgb * texel.rgb * a, a * in.keep_alpha);
#endif
}
