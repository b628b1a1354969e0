//! The chemistry of the thesis scenes as reaction rules: annihilation between every pair of
//! systems, and the fire-and-snow rules (with extra heat sources for the demo).

use crate::config::MethodKind;
use crate::rules::{Kernel, LifeLoss, Outcome, ReactionRule};

/// Every pair of different systems in `names` annihilates. Exact: one consuming rule per pair of
/// systems (`"a+b"`, both die, matched one-to-one). Probabilistic: one rule per system, dying with
/// `P = others / total` in its own cell.
pub(super) fn annihilate_all(names: &[&str]) -> Vec<ReactionRule> {
    let mut rules = Vec::new();
    for (k, a) in names.iter().enumerate() {
        for b in &names[k + 1..] {
            rules.push(ReactionRule::annihilate(a, b).only_for(MethodKind::Exact));
        }
    }
    for a in names {
        let weighted: Vec<(&str, f32)> = names
            .iter()
            .filter(|o| *o != a)
            .map(|o| (*o, 1.0))
            .collect();
        rules.push(
            ReactionRule::probabilistic(
                format!("{a} dies"),
                *a,
                &weighted,
                Kernel::own_cell(),
                Outcome::Die,
            )
            .only_for(MethodKind::Probabilistic),
        );
    }
    rules
}

/// The chemistry of the thesis's fire-and-snow scene. Probabilistic, with own-cell counts `F, R, St,
/// Sn` and `T = F + R + St + Sn`:
/// - fire dies with `P = (R + Sn) / T`;
/// - rain, with `P = F / T`, loses `P · lifetime` of life and turns into steam at 0;
/// - steam turns into rain with `P = Sn / T`;
/// - snow turns into rain with `P = eff / effT` over the own cell and the 4 × 9 cells below
///   (fire weighted `1/r²`, steam `1/(2r²)`).
///
/// Exact: fire dies on touching rain or snow; rain touching fire loses half its lifetime and turns
/// into steam at 0; steam touching snow turns into rain; snow touching fire or steam turns into
/// rain.
pub fn fire_and_snow_rules() -> Vec<ReactionRule> {
    fire_and_snow_chemistry(&[])
}

/// [`fire_and_snow_rules`] with more heat sources: the systems in `heat` boil rain and melt snow
/// like fire does (weight 1) but are not put out themselves (the demo's torch).
pub fn fire_and_snow_chemistry(heat: &[&str]) -> Vec<ReactionRule> {
    use MethodKind::{Exact, Probabilistic};
    let hot: Vec<&str> = core::iter::once("fire")
        .chain(heat.iter().copied())
        .collect();
    let weighted = |extra: &[(&'static str, f32)]| -> Vec<(&str, f32)> {
        hot.iter()
            .map(|h| (*h, 1.0))
            .chain(extra.iter().copied())
            .collect()
    };
    let melts_snow: Vec<&str> = hot.iter().copied().chain(["steam"]).collect();
    let own = Kernel::own_cell;
    let to = |s: &str| Outcome::TurnInto(s.to_string());
    let boil = |amount| Outcome::LoseLife {
        amount,
        then: Some("steam".into()),
    };
    vec![
        ReactionRule::probabilistic(
            "fire dies",
            "fire",
            &[("rain", 1.0), ("snow", 1.0)],
            own(),
            Outcome::Die,
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "rain evaporates",
            "rain",
            &weighted(&[]),
            own(),
            boil(LifeLoss::ProbabilityTimesLifetime),
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "steam condenses",
            "steam",
            &[("snow", 1.0)],
            own(),
            to("rain"),
        )
        .only_for(Probabilistic),
        ReactionRule::probabilistic(
            "snow melts",
            "snow",
            &weighted(&[("steam", 0.5)]),
            Kernel::below(4, 4),
            to("rain"),
        )
        .only_for(Probabilistic),
        ReactionRule::on_contact("fire dies", "fire", &["rain", "snow"], Outcome::Die)
            .only_for(Exact),
        ReactionRule::on_contact(
            "rain evaporates",
            "rain",
            &hot,
            boil(LifeLoss::FractionOfLifetime(0.5)),
        )
        .only_for(Exact),
        ReactionRule::on_contact("steam condenses", "steam", &["snow"], to("rain")).only_for(Exact),
        ReactionRule::on_contact("snow melts", "snow", &melts_snow, to("rain")).only_for(Exact),
    ]
}
