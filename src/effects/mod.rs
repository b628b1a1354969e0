//! Effects as assets: `*.ips.ron` files ([`IpsEffectAsset`], read by [`IpsEffectLoader`]) that
//! a game spawns with an [`IpsEffect`] component, that change in place when the file changes
//! (hot reload, with the crate's `file_watcher` feature) and that the panel saves back
//! ([`save_effect`]).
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

mod apply;
mod asset;
mod capture;
mod instance;

pub use asset::{IpsEffectAsset, IpsEffectLoader};
pub use capture::{capture_effect, save_effect};
pub use instance::{
    EffectParts, EffectState, EffectStats, IpsEffect, PartOfEffect, restart_effects,
    warn_without_assets,
};

use bevy::prelude::*;

/// Registers the effect asset and its loader, and spawns, reloads and removes [`IpsEffect`]s
/// (in `PreUpdate`, after the asset server has handled its events). [`IpsPlugin`](crate::IpsPlugin)
/// adds it when the app has an `AssetPlugin` (a headless app without one reads effect files
/// with [`parse_effect`](crate::scenes::effect::parse_effect) instead).
pub struct IpsEffectsPlugin;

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
