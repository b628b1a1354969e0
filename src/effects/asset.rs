//! [`IpsEffectAsset`] and its [`AssetLoader`]: `*.ips.ron` files read by Bevy's asset server.

use bevy::asset::io::Reader;
use bevy::asset::{AssetLoader, LoadContext};
use bevy::prelude::*;

use crate::effects::EffectSpec;
use crate::effects::{EXTENSION, EffectError, EffectPlace, parse_effect_bytes};

/// An effect file as loaded: the [`EffectSpec`] it describes, already checked
/// ([`EffectSpec::validate`]). Spawn it with an [`IpsEffect`](super::IpsEffect).
#[derive(Asset, TypePath, Debug, Clone)]
pub struct IpsEffectAsset(pub EffectSpec);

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
        parse_effect_bytes(&file, bytes).map(IpsEffectAsset)
    }

    fn extensions(&self) -> &[&str] {
        &[EXTENSION]
    }
}
