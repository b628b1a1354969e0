//! Effects: the format ([`EffectSpec`], its checks and its spawning, always built), effect files
//! (`*.ips.ron`: [`parse_effect`], [`effect_to_ron`]) and effects as assets ([`IpsEffectAsset`],
//! read by [`IpsEffectLoader`]) that a game spawns with an [`IpsEffect`] component, that change
//! in place when the file changes (hot reload, with the crate's `file_watcher` feature) and that
//! the panel saves back ([`save_effect`]); those last three need the `effects` feature.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_ips::effects::IpsEffect;
//!
//! fn setup(mut commands: Commands, assets: Res<AssetServer>) {
//!     // A campfire at (0, -100): its emitters and colliders are children of the entity.
//!     let handle = assets.load("effects/fire_and_snow.ips.ron");
//!     commands.spawn((IpsEffect::new(handle), Transform::from_xyz(0.0, -100.0, 0.0)));
//! }
//! ```

mod active;
#[cfg(feature = "effects")]
mod apply;
#[cfg(feature = "effects")]
mod asset;
#[cfg(feature = "effects")]
mod capture;
#[cfg(feature = "effects")]
mod file;
#[cfg(feature = "effects")]
mod instance;
mod spawn;
mod spec;
#[cfg(feature = "effects")]
mod update;

pub use active::{ActiveSpec, reset_active_spec};
#[cfg(feature = "effects")]
pub use asset::{IpsEffectAsset, IpsEffectLoader};
#[cfg(feature = "effects")]
pub use capture::{SavesPlace, capture_effect, save_effect};
#[cfg(feature = "effects")]
pub use file::{
    EXTENSION, EffectError, EffectPlace, effect_to_ron, parse_effect, parse_effect_bytes,
};
#[cfg(feature = "effects")]
pub use instance::{
    EffectParts, EffectState, EffectStats, IpsEffect, PartOfEffect, restart_effects,
    warn_without_assets,
};
pub use spawn::SpecEntity;
pub use spec::{EffectSpec, MAX_COLLIDERS, MAX_RULES, MAX_SYSTEMS};

#[cfg(feature = "effects")]
use bevy::prelude::*;

#[cfg(feature = "effects")]
/// Registers the effect asset and its loader, and spawns, reloads and removes [`IpsEffect`]s
/// (in `PreUpdate`, after the asset server has handled its events). [`IpsPlugin`](crate::IpsPlugin)
/// adds it when the app has an `AssetPlugin` (a headless app without one reads effect files
/// with [`parse_effect`] instead).
pub struct IpsEffectsPlugin;

#[cfg(feature = "effects")]
impl Plugin for IpsEffectsPlugin {
    fn build(&self, app: &mut App) {
        if app.world().contains_resource::<Assets<IpsEffectAsset>>() {
            return;
        }
        app.init_asset::<IpsEffectAsset>()
            .init_asset_loader::<IpsEffectLoader>()
            .init_resource::<EffectStats>()
            .register_type::<IpsEffect>()
            .register_type::<EffectStats>()
            .add_observer(instance::on_effect_removed)
            .add_systems(
                PreUpdate,
                (instance::note_asset_events, instance::apply_effects)
                    .chain()
                    .after(bevy::asset::AssetTrackingSystems),
            );
    }
}
