//! The scenes as effect files: every file under `assets/effects/` builds exactly the state of
//! its Rust constructor.

use std::path::Path;

use bevy_ips::scenes::effect::parse_effect;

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
        let scene = Scene::by_name(name, SceneParams::default()).unwrap();
        let method = scene.default_method();
        let from_code = run_scene_hash(scene, method, 4, 300);
        assert_eq!(run_scene_hash(file, method, 4, 300), from_code, "{name}");
        checked.push(name);
    }
    assert_eq!(checked.len(), scene_names().count());
}
