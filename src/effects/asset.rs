//! [`IpsEffectAsset`] and its [`AssetLoader`]: `*.ips.ron` files read by Bevy's asset server.

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;

use crate::scenes::Scene;
use crate::scenes::effect::{EXTENSION, EffectError, EffectPlace, parse_effect};

/// An effect file as loaded: the [`Scene`] it describes, already checked
/// ([`Scene::validate`]). Spawn it with an [`IpsEffect`](super::IpsEffect).
#[derive(Asset, TypePath, Debug, Clone)]
pub struct IpsEffectAsset(pub Scene);

/// Reads `*.ips.ron` files into [`IpsEffectAsset`]s; registered by
/// [`IpsEffectsPlugin`](super::IpsEffectsPlugin). A file that does not read, parse or check is
/// refused with one [`EffectError`] (the file, the line and column or the field, the value), and
/// an effect already running on an earlier version of it keeps that version.
#[derive(Debug, Default, TypePath)]
pub struct IpsEffectLoader;

impl AssetLoader for IpsEffectLoader {
    type Asset = IpsEffectAsset;
    type Settings = ();
    type Error = EffectError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        context: &mut LoadContext<'_>,
    ) -> Result<IpsEffectAsset, EffectError> {
        let file = context.path().to_string();
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .await
            .map_err(|e| EffectError {
                file: file.clone(),
                place: EffectPlace::At { line: 1, column: 1 },
                message: format!("cannot read the file: {e}"),
            })?;
        let text = text_of(&file, bytes)?;
        parse_effect(&file, &text).map(IpsEffectAsset)
    }

    fn extensions(&self) -> &[&str] {
        &[EXTENSION]
    }
}

/// The file's text, or an error at the first byte that is not UTF-8.
pub(crate) fn text_of(file: &str, bytes: Vec<u8>) -> Result<String, EffectError> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|b| **b == b'\n').count() + 1;
        let column = good.iter().rev().take_while(|b| **b != b'\n').count() + 1;
        EffectError {
            file: file.to_string(),
            place: EffectPlace::At { line, column },
            message: "the file is not UTF-8 text".into(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_binary_file_is_refused_at_its_first_bad_byte() {
        let e = text_of("x.ips.ron", b"(\n  name: \xff".to_vec()).unwrap_err();
        assert_eq!(e.to_string(), "x.ips.ron:2:9: the file is not UTF-8 text");
    }
}
