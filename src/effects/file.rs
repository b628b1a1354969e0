//! Effect files (`*.ips.ron`): a whole interdependent effect — its particle systems with their
//! emitters, looks and curves, its reaction rules, its colliders and their rules, and its world
//! (bounds, cell) — as one [`EffectSpec`] written in RON. Reading checks everything a spawn would
//! (every range, every rule's systems) and reports the first problem with the file, the line and
//! column or the field, and the value; nothing is half-read.

use core::fmt;

use ron::ser::PrettyConfig;

use super::EffectSpec;
use crate::error::IpsError;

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
pub fn parse_effect(file: &str, text: &str) -> Result<EffectSpec, EffectError> {
    let error = |place: EffectPlace, message: String| EffectError {
        file: file.to_string(),
        place,
        message,
    };
    if text.trim().is_empty() {
        let start = EffectPlace::At { line: 1, column: 1 };
        return Err(error(start, "the file is empty".into()));
    }
    let spec: EffectSpec = ron::Options::default().from_str(text).map_err(|e| {
        let (line, column) = (e.span.start.line, e.span.start.col);
        let code = e.code.to_string();
        // A value refused on the way in (a curve, say) carries the crate's own error.
        let mut message = code.strip_prefix("bevy_ips: ").unwrap_or(&code).to_string();
        if let Some(found) = token_at(text, line, column).filter(|t| !message.contains(t)) {
            message.push_str(&format!(" (found '{found}')"));
        }
        error(EffectPlace::At { line, column }, message)
    })?;
    spec.validate().map_err(|e| {
        let text = e.to_string();
        let message = text.strip_prefix("bevy_ips: ").unwrap_or(&text).to_string();
        error(EffectPlace::Field(field_of(&e)), message)
    })?;
    Ok(spec)
}

/// Reads the effect in the bytes of `file`: [`parse_effect`] after checking that they are UTF-8
/// text (if not, the error is at the first byte that is not).
pub fn parse_effect_bytes(file: &str, bytes: Vec<u8>) -> Result<EffectSpec, EffectError> {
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
        IpsError::InField { name, error } => format!("field '{name}': {}", field_of(error)),
    }
}

/// The effect as a formatted `.ips.ron` file (comments of a file it was read from are not kept).
pub fn effect_to_ron(spec: &EffectSpec) -> String {
    let config = PrettyConfig::default().struct_names(false);
    let mut text =
        ron::ser::to_string_pretty(spec, config).expect("every field of a spec serialises");
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_binary_file_is_refused_at_its_first_bad_byte() {
        let e = parse_effect_bytes("x.ips.ron", b"(\n  name: \xff".to_vec()).unwrap_err();
        assert_eq!(e.to_string(), "x.ips.ron:2:9: the file is not UTF-8 text");
    }
}
