//! Interactions: exact methods agree with naive, probabilities match their formulas, reactions
//! apply once and balance, user rules, rule errors, every scene is deterministic, and results
//! depend only on the seed (not the method, the thread count, the SIMD paths or the tick rate).

#[path = "../common/mod.rs"]
mod common;

mod cell_keys;
mod exact;
mod probabilistic;
mod properties;
mod reactions;
mod scenes;
mod semantics;

use std::collections::BTreeSet;

use bevy::prelude::*;
use bevy_ips::detect::{AdaptiveCells, ContactRequests, ContactSet, ParticleGrid, find_contacts};
use bevy_ips::math::rng::stream_rng;
use bevy_ips::prelude::*;
use bevy_ips::rules::{Kernel, Outcome, ReactionBuffer, ReactionRule, ReactionRules, RuleSystems};
use bevy_ips::scenes::{Scene, SceneParams, scene_names};
use bevy_ips::{IpsError, THESIS_BOUNDS, headless_app};
use common::*;
use rand::RngExt;
