// bevy_ips: every `EaseFunction` of bevy_math 0.19, as a curve over life's stops use them. An
// ease is two words: its kind (the variant's place in `EaseFunction`, bits 0-7; for `Steps` the
// `JumpAt` in bits 8-15) and its parameter (f32 bits: the step count, or `Elastic`'s omega).
#define_import_path bevy_ips::ease

const PI: f32 = 3.14159265358979;
const LOG2_1023: f32 = 9.998590429745328;
const FRAC_1_1023: f32 = 0.0009775171065493646;

fn bounce_out(t: f32) -> f32 {
    if (t < 4.0 / 11.0) {
        return (121.0 * t * t) / 16.0;
    } else if (t < 8.0 / 11.0) {
        return (363.0 / 40.0 * t * t) - (99.0 / 10.0 * t) + 17.0 / 5.0;
    } else if (t < 9.0 / 10.0) {
        return (4356.0 / 361.0 * t * t) - (35442.0 / 1805.0 * t) + 16061.0 / 1805.0;
    }
    return (54.0 / 5.0 * t * t) - (513.0 / 25.0 * t) + 268.0 / 25.0;
}

fn steps(n: f32, jump: u32, t: f32) -> f32 {
    var a = 0.0;
    var b = 0.0;
    if (jump == 0u) {
        a = 1.0;
    } else if (jump == 2u) {
        b = -1.0;
    } else if (jump == 3u) {
        a = 1.0;
        b = 1.0;
    }
    return clamp((floor(t * n) + a) / max(n + b, 1.0), 0.0, 1.0);
}

fn p4(x: f32) -> f32 {
    return x * x * x * x;
}

fn p5(x: f32) -> f32 {
    return x * x * x * x * x;
}

// The ease `kind` (with its `param`) at `t` in 0..1.
fn ease(kind: u32, param: f32, t: f32) -> f32 {
    let u = 1.0 - t;
    let w = -2.0 * t + 2.0;
    let low = t < 0.5;
    switch (kind & 0xffu) {
        case 0u: { return t; }
        case 1u: { return t * t; }
        case 2u: { return 1.0 - u * u; }
        case 3u: { return select(1.0 - w * w / 2.0, 2.0 * t * t, low); }
        case 4u: { return t * t * t; }
        case 5u: { return 1.0 - u * u * u; }
        case 6u: { return select(1.0 - w * w * w / 2.0, 4.0 * t * t * t, low); }
        case 7u: { return p4(t); }
        case 8u: { return 1.0 - p4(u); }
        case 9u: { return select(1.0 - p4(w) / 2.0, 8.0 * p4(t), low); }
        case 10u: { return p5(t); }
        case 11u: { return 1.0 - p5(u); }
        case 12u: { return select(1.0 - p5(w) / 2.0, 16.0 * p5(t), low); }
        case 13u: { return ((1.5 - 0.5 * t) * t) * t; }
        case 14u: { return (1.5 + (-0.5 * t) * t) * t; }
        case 15u: { return ((3.0 - 2.0 * t) * t) * t; }
        case 16u: { return (((2.5 + (-1.875 + 0.375 * t) * t) * t) * t) * t; }
        case 17u: { return (1.875 + ((-1.25 + (0.375 * t) * t) * t) * t) * t; }
        case 18u: { return (((10.0 + (-15.0 + 6.0 * t) * t) * t) * t) * t; }
        case 19u: { return 1.0 - cos(t * PI / 2.0); }
        case 20u: { return sin(t * PI / 2.0); }
        case 21u: { return -(cos(PI * t) - 1.0) / 2.0; }
        case 22u: { return 1.0 - sqrt(max(1.0 - t * t, 0.0)); }
        case 23u: { return sqrt(max(1.0 - (t - 1.0) * (t - 1.0), 0.0)); }
        case 24u: {
            let d = 2.0 * t;
            return select(
                (sqrt(max(1.0 - w * w, 0.0)) + 1.0) / 2.0,
                (1.0 - sqrt(max(1.0 - d * d, 0.0))) / 2.0,
                low,
            );
        }
        case 25u: { return exp2(10.0 * t - LOG2_1023) - FRAC_1_1023; }
        case 26u: { return (FRAC_1_1023 + 1.0) - exp2(-10.0 * t - (LOG2_1023 - 10.0)); }
        case 27u: {
            return select(
                (FRAC_1_1023 / 2.0 + 1.0) - exp2(-20.0 * t - (LOG2_1023 - 19.0)),
                exp2(20.0 * t - (LOG2_1023 + 1.0)) - FRAC_1_1023 / 2.0,
                low,
            );
        }
        case 28u: { return -exp2(10.0 * t - 10.0) * sin((t * 10.0 - 10.75) * 2.0 * PI / 3.0); }
        case 29u: { return exp2(-10.0 * t) * sin((t * 10.0 - 0.75) * 2.0 * PI / 3.0) + 1.0; }
        case 30u: {
            let c = (2.0 * PI) / 4.5;
            let s = sin((t * 20.0 - 11.125) * c);
            return select(
                exp2(-20.0 * t + 10.0) * s / 2.0 + 1.0,
                -exp2(20.0 * t - 10.0) * s / 2.0,
                low,
            );
        }
        case 31u: {
            let c = 1.70158;
            return (c + 1.0) * t * t * t - c * t * t;
        }
        case 32u: {
            let c = 1.70158;
            let v = t - 1.0;
            return 1.0 + (c + 1.0) * v * v * v + c * v * v;
        }
        case 33u: {
            let c2 = 1.70158 + 1.525;
            let d = 2.0 * t;
            let e = 2.0 * t - 2.0;
            return select(
                (e * e * ((c2 + 1.0) * e + c2) + 2.0) / 2.0,
                d * d * ((c2 + 1.0) * d - c2) / 2.0,
                low,
            );
        }
        case 34u: { return 1.0 - bounce_out(1.0 - t); }
        case 35u: { return bounce_out(t); }
        case 36u: {
            return select(
                (1.0 + bounce_out(2.0 * t - 1.0)) / 2.0,
                (1.0 - bounce_out(1.0 - 2.0 * t)) / 2.0,
                low,
            );
        }
        case 37u: { return steps(param, (kind >> 8u) & 0xffu, t); }
        case 38u: {
            return 1.0 - u * u * (2.0 * sin(param * t) / param + cos(param * t));
        }
        default: { return t; }
    }
}
