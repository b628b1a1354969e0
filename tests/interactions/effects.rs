//! The effect files: every shipped file is a scene the runner knows (the files are the scenes'
//! one source), bad files are refused with their place and value, and what is saved reads back.

use std::path::Path;

use bevy_ips::effects::{EffectPlace, effect_to_ron, parse_effect, parse_effect_bytes};

use super::*;

#[test]
fn every_shipped_effect_file_is_a_scene_the_runner_knows() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".ips.ron").map(String::from)
        })
        // The minimal example's effect is in pixels for a game, not a scene of the runner.
        .filter(|name| name != "minimal")
        .collect();
    files.sort();
    let mut scenes: Vec<String> = scene_names().map(String::from).collect();
    scenes.sort();
    assert_eq!(files, scenes);
    for name in scene_names() {
        let text = std::fs::read_to_string(dir.join(format!("{name}.ips.ron"))).unwrap();
        let file = parse_effect(name, &text).unwrap_or_else(|e| panic!("{e}"));
        let scene = bevy_ips::scenes::scene(name, SceneParams::default()).unwrap();
        assert_eq!(
            effect_to_ron(&scene),
            effect_to_ron(&file),
            "{name} is its file"
        );
    }
}

/// A bad file made from a shipped one: `(name, base file, change, the place its error must name
/// (a `line:column`, or the field), words the message must have)`.
type BadFile = (
    &'static str,
    &'static str,
    Change,
    &'static str,
    &'static str,
);

/// How a shipped file is spoilt.
#[derive(Clone, Copy)]
enum Change {
    /// On this line (1-based), this text replaced by that; the line must have it.
    Line(usize, &'static str, &'static str),
    /// These bytes inserted after this text on this line.
    Bytes(usize, &'static str, &'static [u8]),
    /// Only the first lines.
    FirstLines(usize),
    /// Nothing at all.
    Empty,
}

const BAD_FILES: &[BadFile] = &[
    (
        "curve_without_stops",
        "fire",
        Change::Line(
            221,
            "size_over_life: None",
            "size_over_life: Some(((times: [], samples: [])))",
        ),
        "221:59",
        "SizeOverLife",
    ),
    (
        "ease_omega_zero",
        "fire",
        Change::Line(
            221,
            "size_over_life: None",
            "size_over_life: Some(((times: [0.0, 1.0], samples: [1.0, 2.0], eases: [Elastic(0.0)])))",
        ),
        "221:98",
        "SizeOverLife",
    ),
    (
        "ease_unknown",
        "fire",
        Change::Line(
            221,
            "size_over_life: None",
            "size_over_life: Some(((times: [0.0, 1.0], samples: [1.0, 2.0], eases: [Wobbly])))",
        ),
        "221:84",
        "Wobbly",
    ),
    (
        "duplicate_system",
        "fire_and_rain",
        Change::Line(241, "\"rain\"", "\"fire\""),
        "systems",
        "fire",
    ),
    ("empty", "fire", Change::Empty, "1:1", "empty"),
    (
        "kernel_too_far",
        "fire_and_snow",
        Change::Line(392, "offset: (0, 0)", "offset: (2147483647, 0)"),
        "KernelTap::offset",
        "2147483647",
    ),
    (
        "nan_rate",
        "fire_and_rain",
        Change::Line(228, "rate: 400.0", "rate: NaN"),
        "Emitter::rate",
        "NaN",
    ),
    (
        "negative_capacity",
        "fire_and_rain",
        Change::Line(13, "capacity: 5000", "capacity: -5"),
        "13:24",
        "-5",
    ),
    (
        "negative_rate",
        "fire_and_rain",
        Change::Line(228, "rate: 400.0", "rate: -3.0"),
        "Emitter::rate",
        "-3",
    ),
    (
        "not_utf8",
        "fire_and_rain",
        Change::Bytes(241, "\"r", &[0xFF]),
        "241:25",
        "UTF-8",
    ),
    (
        "string_for_number",
        "fire_and_rain",
        Change::Line(13, "capacity: 5000", "capacity: \"many\""),
        "13:22",
        "many",
    ),
    (
        "truncated",
        "fire_and_rain",
        Change::FirstLines(175),
        "175:37",
        "Unexpected end",
    ),
    (
        "unknown_blend",
        "fire_and_rain",
        Change::Line(224, "blend: Alpha", "blend: Glow"),
        "224:20",
        "Glow",
    ),
    (
        "unknown_field",
        "fire_and_rain",
        Change::Line(13, "capacity:", "capacty:"),
        "13:13",
        "capacty",
    ),
    (
        "unknown_system",
        "fire_and_rain",
        Change::Line(297, "subject: \"fire\"", "subject: \"fyre\""),
        "rule 'fire+rain'",
        "fyre",
    ),
    (
        "wrap_in_contact_rule",
        "fire_and_rain",
        Change::Line(222, "edge: Die", "edge: Wrap"),
        "EdgeBehavior::Wrap",
        "seam",
    ),
    (
        "negative_stiffness",
        "dam_break",
        Change::Line(34, "stiffness: 8000.0", "stiffness: -1.0"),
        "Pressure::stiffness",
        "-1",
    ),
    (
        "negative_liquid_threshold",
        "dam_break",
        Change::Line(22, "threshold: 0.6", "threshold: -0.5"),
        "ParticleLiquid::threshold",
        "-0.5",
    ),
    (
        "ribbon_taper_past_half",
        "fireworks",
        Change::Line(48, "taper: 0.1", "taper: 0.75"),
        "ParticleRibbon::taper",
        "0.75",
    ),
    (
        "nan_force_radius",
        "sandpile",
        Change::Line(33, "radius: 6.0", "radius: NaN"),
        "ForceRule::radius",
        "NaN",
    ),
    (
        "unknown_force_system",
        "lava_and_water",
        Change::Line(119, "(\"stone\", \"lava\")", "(\"stone\", \"lavva\")"),
        "force rule 'stone on lava'",
        "lavva",
    ),
    (
        "separation_past_one",
        "sandpile",
        Change::Line(34, "separation: 0.5", "separation: 2.0"),
        "ForceRule::separation",
        "2",
    ),
    (
        "zero_capacity",
        "fire_and_rain",
        Change::Line(13, "capacity: 5000", "capacity: 0"),
        "ParticlePool::capacity",
        "0",
    ),
    (
        "zero_cell",
        "fire_and_rain",
        Change::Line(361, "cell_size: Some(0.041666668)", "cell_size: Some(0.0)"),
        "cell_size",
        "0",
    ),
];

/// The bytes of `base` spoilt by `change`; a change whose line does not have its text fails,
/// so a shipped file that moves on cannot leave a case testing nothing.
fn spoil(name: &str, base: &str, change: Change) -> Vec<u8> {
    let mut lines: Vec<Vec<u8>> = base.split('\n').map(|l| l.as_bytes().to_vec()).collect();
    let at = |line: usize, text: &str| -> (usize, usize) {
        let l = String::from_utf8(lines[line - 1].clone()).unwrap();
        let col = l
            .find(text)
            .unwrap_or_else(|| panic!("{name}: line {line} has no '{text}': {l}"));
        (line - 1, col)
    };
    match change {
        Change::Line(line, from, to) => {
            let (i, col) = at(line, from);
            lines[i].splice(col..col + from.len(), to.bytes());
        }
        Change::Bytes(line, after, bytes) => {
            let (i, col) = at(line, after);
            let end = col + after.len();
            lines[i].splice(end..end, bytes.iter().copied());
        }
        Change::FirstLines(n) => lines.truncate(n),
        Change::Empty => return Vec::new(),
    }
    lines.join(&b'\n')
}

#[test]
fn every_bad_file_is_refused_with_its_file_place_and_value() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects");
    for &(name, base, change, place, words) in BAD_FILES {
        let text = std::fs::read_to_string(dir.join(format!("{base}.ips.ron"))).unwrap();
        let file = format!("{name}.ips.ron");
        let e = parse_effect_bytes(&file, spoil(name, &text, change)).unwrap_err();
        let line = e.to_string();
        println!("{name}: {line}");
        assert!(!line.contains('\n'), "one line: {line}");
        assert!(line.starts_with(&file), "names the file: {line}");
        let at = match &e.place {
            EffectPlace::At { line, column } => format!("{line}:{column}"),
            EffectPlace::Field(f) => f.clone(),
            other => panic!("a place this test does not know: {other:?}"),
        };
        assert_eq!(at, place, "{line}");
        assert!(line.contains(words), "{line} (wants '{words}')");
    }
}

#[test]
fn every_scene_reads_back_as_itself() {
    for name in scene_names() {
        let scene = bevy_ips::scenes::scene(name, SceneParams::default()).unwrap();
        let text = effect_to_ron(&scene);
        let back = parse_effect(name, &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(effect_to_ron(&back), text, "{name}");
    }
}

#[test]
fn bad_files_name_the_file_and_the_place() {
    let good =
        effect_to_ron(&bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap());
    let cases = [
        ("", "e.ips.ron:1:1: the file is empty"),
        ("   \n", "e.ips.ron:1:1: the file is empty"),
    ];
    for (text, want) in cases {
        assert_eq!(
            parse_effect("e.ips.ron", text).unwrap_err().to_string(),
            want
        );
    }
    // Truncated: a syntax error with its line and column.
    let cut = &good[..good.len() / 2];
    let e = parse_effect("e.ips.ron", cut).unwrap_err();
    assert!(matches!(e.place, EffectPlace::At { .. }), "{e}");
    // An unknown field.
    let e = parse_effect("e.ips.ron", &good.replacen("capacity:", "capacty:", 1)).unwrap_err();
    assert!(e.message.contains("capacty"), "{e}");
    // A string where a number belongs.
    let e = parse_effect(
        "e.ips.ron",
        &good.replacen("capacity: 1000", "capacity: \"many\"", 1),
    )
    .unwrap_err();
    assert!(matches!(e.place, EffectPlace::At { .. }), "{e}");
    assert!(e.to_string().starts_with("e.ips.ron:"), "{e}");
    // A rule naming a system that exists nowhere.
    let e = parse_effect(
        "e.ips.ron",
        &good.replacen("Some(\"steam\")", "Some(\"stem\")", 1),
    )
    .unwrap_err();
    assert!(e.message.contains("stem"), "{e}");
    assert_eq!(e.place, EffectPlace::Field("rule 'rain evaporates'".into()));
    // An invalid value: the field and the value.
    let e = parse_effect("e.ips.ron", &good.replacen("rate: 400.0", "rate: NaN", 1)).unwrap_err();
    assert_eq!(e.place, EffectPlace::Field("Emitter::rate".into()));
    assert_eq!(
        e.to_string(),
        "e.ips.ron: Emitter::rate must be finite, got NaN"
    );
}

#[test]
fn every_ease_of_bevy_math_is_written_and_read_back() {
    use bevy::math::curve::easing::EaseFunction;
    let mut spec = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    let eases = every_ease();
    let n = eases.len() + 1;
    let stops = (0..n).map(|k| (k as f32 / (n - 1) as f32, 1.0 + k as f32));
    let size = SizeOverLife::new(stops)
        .and_then(|s| s.with_eases(eases.clone()))
        .unwrap();
    spec.systems[0].size_over_life = Some(size.clone());
    let text = effect_to_ron(&spec);
    for words in ["eases: [", "BounceInOut", "Steps(4, Both)", "Elastic(12.0)"] {
        assert!(text.contains(words), "{words} not in the file");
    }
    let back = parse_effect("e.ips.ron", &text).unwrap();
    let got = back.systems[0].size_over_life.as_ref().unwrap();
    assert_eq!(got.1, eases);
    assert_eq!(*got, size);
    // Sampled as bevy_math eases: half way along the third way between two stops, whose ease
    // is the third of the list (QuadraticOut).
    let (t0, t1) = (2.0 / (n - 1) as f32, 3.0 / (n - 1) as f32);
    let want = 3.0 + EaseFunction::QuadraticOut.sample_clamped(0.5);
    assert!((got.at(0.5 * (t0 + t1)) - want).abs() < 1e-5);
    // A curve without eases writes none.
    let plain =
        effect_to_ron(&bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap());
    assert!(!plain.contains("eases"));
}

#[test]
fn emitter_motion_settings_are_written_and_read_back() {
    let mut spec = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    let (emitter, _) = spec.systems[0].emitter.as_mut().unwrap();
    let before = emitter.clone();
    emitter.shape = EmitterShape::Arc {
        radius: 0.2,
        start: 0.5,
        sweep: -1.5,
    };
    emitter.direction = EmitDirection::Outward;
    emitter.inherit_velocity = 0.5;
    emitter.per_distance = 12.0;
    emitter.space = SimulationSpace::Local;
    let edited = emitter.clone();
    let text = effect_to_ron(&spec);
    for words in [
        "Arc(",
        "space: Local",
        "direction: Outward",
        "inherit_velocity: 0.5",
        "per_distance: 12.0",
    ] {
        assert!(text.contains(words), "{words} not in the file");
    }
    let back = parse_effect("e.ips.ron", &text).unwrap();
    assert!(
        back.systems[0]
            .emitter
            .as_ref()
            .unwrap()
            .0
            .same_settings(&edited)
    );
    // An emitter at the defaults writes none of them.
    let plain = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    let text = effect_to_ron(&plain);
    assert!(
        !text.contains("per_distance") && !text.contains("direction:") && !text.contains("space:"),
        "{text}"
    );
    assert!(before.same_settings(&plain.systems[0].emitter.as_ref().unwrap().0));
    let bad = text.replacen("rate: 400.0", "rate: 400.0, per_distance: -2.0", 1);
    let e = parse_effect("e.ips.ron", &bad).unwrap_err();
    assert_eq!(
        e.place,
        EffectPlace::Field("Emitter::per_distance".into()),
        "{e}"
    );
}

#[test]
fn spawn_rules_are_written_read_back_and_checked() {
    use bevy_ips::rules::spawns::SpawnRule;
    let mut spec = bevy_ips::scenes::scene("fire_and_snow", SceneParams::default()).unwrap();
    let rule = SpawnRule::on_death("embers", "fire", "steam", 3)
        .on_causes([DeathCause::Age, DeathCause::Reaction])
        .inheriting(0.5, true);
    spec.spawns.push(rule.clone());
    let trail = SpawnRule::on_death("trail", "fire", "steam", 1).while_alive();
    spec.spawns.push(trail.clone());
    spec.systems[1].ribbon = Some(bevy_ips::sim::ParticleRibbon { taper: 0.3 });
    let text = effect_to_ron(&spec);
    assert!(
        text.contains("spawns:") && text.contains("on: Alive"),
        "{text}"
    );
    assert!(
        text.contains("ribbon: Some(") && text.contains("taper: 0.3"),
        "{text}"
    );
    let back = parse_effect("e.ips.ron", &text).unwrap();
    assert_eq!(back.spawns, [rule, trail]);
    assert_eq!(back.systems[1].ribbon, spec.systems[1].ribbon);
    let e = parse_effect("e.ips.ron", &text.replacen("count: 3", "count: 1000000", 1)).unwrap_err();
    assert_eq!(
        e.place,
        EffectPlace::Field("SpawnRule::count".into()),
        "{e}"
    );
    let e = parse_effect(
        "e.ips.ron",
        &text.replacen("emit: \"steam\"", "emit: \"stem\"", 1),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("spawn rule 'embers'") && e.to_string().contains("stem"),
        "{e}"
    );
}
