//! Effect files (`*.ips.ron`): a whole interdependent effect — its particle systems with their
//! emitters, looks and curves, its reaction rules, its colliders and their rules, and its world
//! (bounds, cell) — as one [`Scene`] written in RON. Reading checks everything a spawn would
//! (every range, every rule's systems) and reports the first problem with the file, the line and
//! column or the field, and the value; nothing is half-read.

use core::fmt;

use ron::ser::PrettyConfig;

use super::Scene;
use crate::error::IpsError;
use crate::rules::{Outcome, Trigger};
use crate::sim::EdgeBehavior;

/// The extension of effect files.
pub const EXTENSION: &str = "ips.ron";

/// Where in an effect file a problem is.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EffectPlace {
    /// A syntax or type error at this line and column (from 1).
    At {
        /// Line.
        line: usize,
        /// Column.
        column: usize,
    },
    /// An invalid value in this field (the message names it too).
    Field(String),
}

/// Why an effect file was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectError {
    /// The file, as given.
    pub file: String,
    /// Where.
    pub place: EffectPlace,
    /// What is wrong, with the value.
    pub message: String,
}

impl fmt::Display for EffectError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.place {
            EffectPlace::At { line, column } => {
                write!(f, "{}:{line}:{column}: {}", self.file, self.message)
            }
            EffectPlace::Field(_) => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for EffectError {}

/// Reads the effect in `text` (the contents of `file`, named in errors).
pub fn parse_effect(file: &str, text: &str) -> Result<Scene, EffectError> {
    let error = |place: EffectPlace, message: String| EffectError {
        file: file.to_string(),
        place,
        message,
    };
    if text.trim().is_empty() {
        let start = EffectPlace::At { line: 1, column: 1 };
        return Err(error(start, "the file is empty".into()));
    }
    let scene: Scene = ron::Options::default().from_str(text).map_err(|e| {
        let (line, column) = (e.span.start.line, e.span.start.col);
        let code = e.code.to_string();
        // A value refused on the way in (a curve, say) carries the crate's own error.
        let mut message = code.strip_prefix("bevy_ips: ").unwrap_or(&code).to_string();
        if let Some(found) = token_at(text, line, column).filter(|t| !message.contains(t)) {
            message.push_str(&format!(" (found '{found}')"));
        }
        error(EffectPlace::At { line, column }, message)
    })?;
    scene.validate().map_err(|e| {
        let text = e.to_string();
        let message = text.strip_prefix("bevy_ips: ").unwrap_or(&text).to_string();
        error(EffectPlace::Field(field_of(&e)), message)
    })?;
    Ok(scene)
}

/// Reads the effect in the bytes of `file`: [`parse_effect`] after checking that they are UTF-8
/// text (if not, the error is at the first byte that is not).
pub fn parse_effect_bytes(file: &str, bytes: Vec<u8>) -> Result<Scene, EffectError> {
    let text = String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|b| **b == b'\n').count() + 1;
        let column = good.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        EffectError {
            file: file.to_string(),
            place: EffectPlace::At { line, column },
            message: "the file is not UTF-8 text".into(),
        }
    })?;
    parse_effect(file, &text)
}

/// The word of `text` around `line:column` (from 1): what a syntax or type error found there.
fn token_at(text: &str, line: usize, column: usize) -> Option<String> {
    let chars: Vec<char> = text.lines().nth(line.checked_sub(1)?)?.chars().collect();
    let mut at = column.checked_sub(1)?.min(chars.len());
    // An error just before a value (a type error) points at the space before it.
    while chars.get(at).is_some_and(|c| c.is_whitespace()) {
        at += 1;
    }
    let part = |c: &char| !c.is_whitespace() && !",()[]{}:".contains(*c);
    let start = at - chars[..at].iter().rev().take_while(|c| part(c)).count();
    let end = at + chars[at..].iter().take_while(|c| part(c)).count();
    let word: String = chars[start..end].iter().collect();
    (!word.is_empty()).then_some(word)
}

/// The field an invalid value is in, as the error names it.
fn field_of(e: &IpsError) -> String {
    match e {
        IpsError::NotPositive { field, .. }
        | IpsError::Negative { field, .. }
        | IpsError::NotFinite { field, .. }
        | IpsError::TooLarge { field, .. }
        | IpsError::OutOfMemory { field, .. }
        | IpsError::Unsupported { field, .. }
        | IpsError::EmptyRange { field, .. } => field.to_string(),
        IpsError::EmptyBounds => "bounds".into(),
        IpsError::TooManyCells { .. } => "cell_size".into(),
        IpsError::UnknownSystem { context, .. } => context.clone(),
        IpsError::UnknownRule { .. } => "rules".into(),
        IpsError::DuplicateSystem { .. } => "systems".into(),
    }
}

/// The effect as a formatted `.ips.ron` file (comments of a file it was read from are not kept).
pub fn effect_to_ron(scene: &Scene) -> String {
    let config = PrettyConfig::default().struct_names(false);
    let mut text =
        ron::ser::to_string_pretty(scene, config).expect("every field of a scene serialises");
    text.push('\n');
    text
}

impl Scene {
    /// Checks everything a spawn would, without spawning: each system's settings and unique
    /// name, each rule and the systems it names, each collider rule, the bounds and the cell.
    pub fn validate(&self) -> Result<(), IpsError> {
        let b = self.bounds;
        let finite = [b.min.x, b.min.y, b.max.x, b.max.y]
            .iter()
            .all(|v| v.is_finite());
        if !finite || b.min.x >= b.max.x || b.min.y >= b.max.y {
            return Err(IpsError::EmptyBounds);
        }
        if let Some(c) = self.cell_size {
            crate::error::positive("cell_size", c as f64)?;
        }
        let counts = [
            ("systems", self.systems.len(), MAX_SYSTEMS),
            ("rules", self.rules.len(), MAX_RULES),
            ("colliders", self.colliders.len(), MAX_COLLIDERS),
            ("collider_rules", self.collider_rules.len(), MAX_RULES),
            ("uses", self.uses.len(), MAX_SYSTEMS),
        ];
        for (field, n, max) in counts {
            crate::error::at_most(field, n as f64, max as f64)?;
        }
        let mut names: Vec<&str> = Vec::new();
        for p in &self.systems {
            p.validate()?;
            let name = &*p.system.name;
            if names.contains(&name) {
                return Err(IpsError::DuplicateSystem { name: name.into() });
            }
            names.push(name);
        }
        names.extend(self.uses.iter().map(|u| &**u));
        let known = |context: &str, name: &str| {
            if names.contains(&name) {
                Ok(())
            } else {
                Err(IpsError::UnknownSystem {
                    context: context.to_string(),
                    name: name.to_string(),
                })
            }
        };
        for r in &self.rules {
            r.validate()?;
            let context = format!("rule '{}'", r.name);
            known(&context, &r.subject)?;
            for (partner, _) in &r.partners {
                known(&context, partner)?;
            }
            for outcome in [Some(&r.outcome), r.partner_outcome.as_ref()]
                .into_iter()
                .flatten()
            {
                if let Some(target) = target_of(outcome) {
                    known(&context, target)?;
                }
            }
        }
        for r in &self.collider_rules {
            r.validate()?;
            known(&format!("collider rule '{}'", r.name), &r.subject)?;
        }
        self.check_wrap()
    }

    /// Contacts are not detected across the seam of a wrapping world, so a system that wraps
    /// cannot take part in a contact rule (it would miss every contact across the edge).
    fn check_wrap(&self) -> Result<(), IpsError> {
        let wraps = |name: &str| {
            self.systems
                .iter()
                .any(|p| p.system.name == name && p.edge == EdgeBehavior::Wrap)
        };
        for r in &self.rules {
            let contact = matches!(r.trigger, Trigger::Contact { .. });
            let mut names = core::iter::once(&r.subject).chain(r.partners.iter().map(|p| &p.0));
            if contact && names.any(|n| wraps(n)) {
                return Err(IpsError::Unsupported {
                    field: "EdgeBehavior::Wrap",
                    reason: "is on a system of a contact rule: contacts are not detected across \
                             the wrap seam (use Bounce or Keep, or a probabilistic trigger)",
                });
            }
        }
        Ok(())
    }
}

/// The most particle systems an effect file may have.
pub const MAX_SYSTEMS: usize = 1024;

/// The most reaction rules (and collider rules) an effect file may have: rule ids are 16 bits
/// and shared by every effect and the game's rules.
pub const MAX_RULES: usize = 4096;

/// The most colliders an effect file may have.
pub const MAX_COLLIDERS: usize = 65_536;

/// The system an outcome turns particles into, if any.
fn target_of(outcome: &Outcome) -> Option<&str> {
    match outcome {
        Outcome::TurnInto(t) => Some(t),
        Outcome::LoseLife { then: Some(t), .. } => Some(t),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{SceneParams, scene_names};

    #[test]
    fn every_scene_reads_back_as_itself() {
        for name in scene_names() {
            let scene = Scene::by_name(name, SceneParams::default()).unwrap();
            let text = effect_to_ron(&scene);
            let back = parse_effect(name, &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(effect_to_ron(&back), text, "{name}");
        }
    }

    #[test]
    fn a_binary_file_is_refused_at_its_first_bad_byte() {
        let e = parse_effect_bytes("x.ips.ron", b"(\n  name: \xff".to_vec()).unwrap_err();
        assert_eq!(e.to_string(), "x.ips.ron:2:9: the file is not UTF-8 text");
    }

    #[test]
    fn bad_files_name_the_file_and_the_place() {
        let good = effect_to_ron(&Scene::by_name("fire_and_snow", SceneParams::default()).unwrap());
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
        let e =
            parse_effect("e.ips.ron", &good.replacen("rate: 400.0", "rate: NaN", 1)).unwrap_err();
        assert_eq!(e.place, EffectPlace::Field("Emitter::rate".into()));
        assert_eq!(
            e.to_string(),
            "e.ips.ron: Emitter::rate must be finite, got NaN"
        );
    }
}
