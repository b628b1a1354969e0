//! One section per reaction rule: on/off, partner weights, `within`, the outcome's target system
//! and the live reaction count.

use bevy::prelude::*;
use bevy_egui::egui;

use super::panel::PanelState;
use super::widgets;
use crate::config::DetectionMethod;
use crate::rules::{LifeLoss, Outcome, ReactionRule, ReactionRules, Trigger};
use crate::sim::ParticleSystem;
use crate::stats::IpsStats;

/// The rules, in rank order, under one collapsing heading.
pub(super) fn rule_sections(ui: &mut egui::Ui, world: &mut World, state: &mut PanelState) {
    let Some(rules) = world.get_resource::<ReactionRules>() else {
        return;
    };
    let list = rules.rules().to_vec();
    let mut systems: Vec<String> = world
        .query::<&ParticleSystem>()
        .iter(world)
        .map(|s| s.name.to_string())
        .collect();
    systems.sort();
    let kind = world
        .get_resource::<DetectionMethod>()
        .and_then(|m| m.kind());
    let heading = format!("Rules ({})", list.len());
    egui::CollapsingHeader::new(heading)
        .id_salt("ips-rules")
        .show(ui, |ui| {
            for (index, rule) in list.into_iter().enumerate() {
                let (last, total) = counts(world, &rule.name);
                let runs = rule.enabled && ReactionRules::runs_under(&rule, kind);
                let status = if runs { "" } else { " · idle" };
                let heading = format!("{} — {total} ({last} last tick){status}", rule.name);
                egui::CollapsingHeader::new(heading)
                    .id_salt(("ips-rule", index, &rule.name))
                    .show(ui, |ui| {
                        let mut edited = rule.clone();
                        if rule_controls(ui, &mut edited, &systems, index) {
                            let result = world.resource_mut::<ReactionRules>().set(index, edited);
                            state.check(result);
                        }
                    });
            }
        });
}

/// Reactions of the rule called `name` in the last tick and since start.
fn counts(world: &World, name: &str) -> (u64, u64) {
    world
        .get_resource::<IpsStats>()
        .and_then(|s| s.reactions.iter().find(|r| r.name == name))
        .map_or((0, 0), |r| (r.last, r.total))
}

/// The rule's editable fields; returns whether any changed.
fn rule_controls(
    ui: &mut egui::Ui,
    rule: &mut ReactionRule,
    systems: &[String],
    index: usize,
) -> bool {
    let mut changed = ui.checkbox(&mut rule.enabled, "enabled").changed();
    ui.label(format!("subject: {}", rule.subject));
    if let Some(kind) = rule.only_for {
        ui.label(format!("only under {kind:?} methods").to_lowercase());
    }
    for (partner, weight) in &mut rule.partners {
        let name = format!("weight of {partner}");
        changed |= widgets::number(ui, &name, weight, 0.0..=1000.0, 0.01);
    }
    changed |= trigger_controls(ui, &mut rule.trigger);
    changed |= outcome_controls(ui, &mut rule.outcome, systems, (index, "subject"));
    if let Some(partner) = &mut rule.partner_outcome {
        ui.label("the partner (consuming: one-to-one):");
        changed |= outcome_controls(ui, partner, systems, (index, "partner"));
    }
    changed
}

/// `within` for contact triggers; the kernel's size for probabilistic ones.
fn trigger_controls(ui: &mut egui::Ui, trigger: &mut Trigger) -> bool {
    match trigger {
        Trigger::Contact { within } => {
            let mut on = within.is_some();
            let mut distance = within.unwrap_or(0.01);
            let toggled = ui
                .checkbox(&mut on, "only within a centre distance")
                .changed();
            let edited = on && widgets::number(ui, "within", &mut distance, 1e-6..=1e6, 0.001);
            if toggled || edited {
                *within = on.then_some(distance);
            }
            toggled || edited
        }
        Trigger::Field {
            field,
            above,
            below,
            per_second,
            by_value,
        } => {
            let window = match (above, below) {
                (Some(a), Some(b)) => format!("between {a} and {b}"),
                (Some(a), None) => format!("above {a}"),
                (None, Some(b)) => format!("below {b}"),
                (None, None) => "anywhere".into(),
            };
            ui.label(format!("where field '{field}' is {window}"));
            if let Some(curve) = by_value {
                let stops: Vec<String> = curve.stops().map(|(v, f)| format!("{v}: ×{f}")).collect();
                ui.label(format!("rate × curve of the value ({})", stops.join(", ")));
                if !curve.eases().is_empty() {
                    ui.label(format!("eased {:?}", curve.eases()));
                }
            }
            widgets::number(ui, "per second", per_second, 0.0..=1e6, 0.01)
        }
        Trigger::Probability {
            kernel,
            reference_hz,
        } => {
            ui.label(format!(
                "probabilistic, kernel of {} cells",
                kernel.taps.len()
            ));
            widgets::number(ui, "P per tick at Hz", reference_hz, 1.0..=1e6, 1.0)
        }
    }
}

/// The outcome, and its target system where it has one.
fn outcome_controls(
    ui: &mut egui::Ui,
    outcome: &mut Outcome,
    systems: &[String],
    salt: (usize, &'static str),
) -> bool {
    match outcome {
        Outcome::Detect => {
            ui.label("outcome: detect only");
            false
        }
        Outcome::Die => {
            ui.label("outcome: dies");
            false
        }
        Outcome::TurnInto(target) => {
            target_choice(ui, ("ips-into", salt), "turns into", target, systems)
        }
        Outcome::LoseLife { amount, then } => {
            let mut changed = match amount {
                LifeLoss::Seconds(s) => widgets::number(ui, "loses seconds", s, 0.0..=3600.0, 0.01),
                LifeLoss::FractionOfLifetime(f) => {
                    widgets::number(ui, "loses fraction of life", f, 0.0..=1.0, 0.005)
                }
                LifeLoss::ProbabilityTimesLifetime => {
                    ui.label("loses P × lifetime");
                    false
                }
            };
            let mut target = then.clone().unwrap_or_default();
            let mut options = vec![String::new()];
            options.extend(systems.iter().cloned());
            if target_choice(
                ui,
                ("ips-then", salt),
                "at zero life turns into",
                &mut target,
                &options,
            ) {
                *then = (!target.is_empty()).then_some(target);
                changed = true;
            }
            changed
        }
    }
}

/// A drop-down of system names (an empty name reads "nothing").
fn target_choice(
    ui: &mut egui::Ui,
    id: impl core::hash::Hash + core::fmt::Debug,
    name: &str,
    target: &mut String,
    options: &[String],
) -> bool {
    let mut options = options.to_vec();
    if !options.contains(target) {
        options.push(target.clone());
    }
    let mut index = options.iter().position(|o| o == target).unwrap_or(0);
    let picks: Vec<usize> = (0..options.len()).collect();
    let label = |i: usize| match options[i].as_str() {
        "" => "nothing".to_string(),
        s => s.to_string(),
    };
    if widgets::choice(ui, id, name, &mut index, &picks, label) {
        *target = options[index].clone();
        return true;
    }
    false
}
