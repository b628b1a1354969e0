//! The scenes as effect files: every file under `assets/effects/` builds exactly the state of
//! its Rust constructor.

use std::path::Path;

use bevy_ips::effects::{EffectPlace, effect_to_ron, parse_effect, parse_effect_bytes};

use super::*;

#[test]
fn every_effect_file_is_its_scene() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects");
    let mut checked = Vec::new();
    for name in scene_names() {
        let path = dir.join(format!("{name}.ips.ron"));
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("every scene ships as a file: {}: {e}", path.display()));
        let file =
            parse_effect(&path.display().to_string(), &text).unwrap_or_else(|e| panic!("{e}"));
        let scene = EffectSpec::by_name(name, SceneParams::default()).unwrap();
        let method = scene.default_method();
        let from_code = run_scene_hash(scene, method, 4, 300);
        assert_eq!(run_scene_hash(file, method, 4, 300), from_code, "{name}");
        checked.push(name);
    }
    assert_eq!(checked.len(), scene_names().count());
}

/// Every file in `tests/bad_effects/`, the place its error must name (a `line:column`, or the
/// field) and words the message must have (the value, or the name that is wrong).
const BAD_FILES: &[(&str, &str, &str)] = &[
    ("curve_without_stops", "221:59", "SizeOverLife"),
    ("duplicate_system", "systems", "fire"),
    ("empty", "1:1", "empty"),
    ("kernel_too_far", "KernelTap::offset", "2147483647"),
    ("nan_rate", "Emitter::rate", "NaN"),
    ("negative_capacity", "13:24", "-5"),
    ("negative_rate", "Emitter::rate", "-3"),
    ("not_utf8", "241:25", "UTF-8"),
    ("string_for_number", "13:22", "many"),
    ("truncated", "241:25", "Unexpected end"),
    ("unknown_blend", "224:20", "Glow"),
    ("unknown_field", "13:13", "capacty"),
    ("unknown_system", "rule 'fire+rain'", "fyre"),
    ("wrap_in_contact_rule", "EdgeBehavior::Wrap", "seam"),
    ("zero_capacity", "ParticlePool::capacity", "0"),
    ("zero_cell", "cell_size", "0"),
];

#[test]
fn every_bad_file_is_refused_with_its_file_place_and_value() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_effects");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let listed: Vec<String> = BAD_FILES
        .iter()
        .map(|(f, ..)| format!("{f}.ips.ron"))
        .collect();
    assert_eq!(files, listed, "every bad file has its expectation");
    for (name, place, words) in BAD_FILES {
        let path = dir.join(format!("{name}.ips.ron"));
        let file = path.display().to_string();
        let bytes = std::fs::read(&path).unwrap();
        let e = parse_effect_bytes(&file, bytes).unwrap_err();
        let line = e.to_string();
        println!("{name}: {line}");
        assert!(!line.contains('\n'), "one line: {line}");
        assert!(line.starts_with(&file), "names the file: {line}");
        let at = match &e.place {
            EffectPlace::At { line, column } => format!("{line}:{column}"),
            EffectPlace::Field(f) => f.clone(),
            other => panic!("a place this test does not know: {other:?}"),
        };
        if name != &"truncated" {
            assert_eq!(&at, place, "{line}");
        } else {
            assert!(matches!(e.place, EffectPlace::At { .. }), "{line}");
        }
        assert!(line.contains(words), "{line} (wants '{words}')");
    }
}

#[test]
fn every_scene_reads_back_as_itself() {
    for name in scene_names() {
        let scene = EffectSpec::by_name(name, SceneParams::default()).unwrap();
        let text = effect_to_ron(&scene);
        let back = parse_effect(name, &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(effect_to_ron(&back), text, "{name}");
    }
}

#[test]
fn bad_files_name_the_file_and_the_place() {
    let good =
        effect_to_ron(&EffectSpec::by_name("fire_and_snow", SceneParams::default()).unwrap());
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
