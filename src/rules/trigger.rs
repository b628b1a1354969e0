//! When a rule fires: [`Trigger`] (a contact, or a probability from a [`Kernel`] of partner
//! counts) and the limits on both.

use bevy::prelude::*;

use super::rate_curve::RateCurve;
use crate::error::{IpsError, at_most, non_negative};

/// The tick rate the thesis's probabilities are given for (60 Hz): the default
/// `reference_hz` of [`Trigger::Probability`].
pub const THESIS_HZ: f32 = 60.0;

/// The highest `reference_hz` accepted (a probability per microsecond).
pub(crate) const MAX_REFERENCE_HZ: f64 = 1e6;

/// The most taps a kernel may have: every particle of the subject reads each tap every tick.
pub const MAX_KERNEL_TAPS: usize = 1024;

/// The farthest a kernel tap may reach from the particle's cell, in cells on each axis.
pub const MAX_KERNEL_OFFSET: i32 = 64;

/// The most partner systems a rule may name.
pub const MAX_PARTNERS: usize = 256;

/// A cell of a probabilistic kernel: an offset from the particle's cell and two weights.
#[derive(Debug, Clone, Copy, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct KernelTap {
    /// Offset in cells (x right, y up).
    pub offset: IVec2,
    /// Weight of the partners' counts in this cell.
    pub partner_weight: f32,
    /// Weight of the total count (all systems) in this cell.
    pub total_weight: f32,
}

/// The cells a probabilistic trigger reads:
/// `P = Σ_taps partner_weight · Σ_partners w_p · count_p / Σ_taps total_weight · count_all`.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub struct Kernel {
    /// The taps.
    pub taps: Vec<KernelTap>,
}

impl Kernel {
    /// Checks the taps: at most [`MAX_KERNEL_TAPS`], each within [`MAX_KERNEL_OFFSET`] cells of
    /// the particle's on both axes, with finite weights `>= 0`.
    pub fn validate(&self) -> Result<(), IpsError> {
        let taps = self.taps.len() as f64;
        at_most("Kernel::taps", taps, MAX_KERNEL_TAPS as f64)?;
        for tap in &self.taps {
            let reach = tap.offset.x.unsigned_abs().max(tap.offset.y.unsigned_abs());
            at_most("KernelTap::offset", reach as f64, MAX_KERNEL_OFFSET as f64)?;
            non_negative("KernelTap::partner_weight", tap.partner_weight)?;
            non_negative("KernelTap::total_weight", tap.total_weight)?;
        }
        Ok(())
    }

    /// Only the particle's own cell, both weights 1 (the thesis's `count / total`).
    pub fn own_cell() -> Self {
        Self {
            taps: vec![KernelTap {
                offset: IVec2::ZERO,
                partner_weight: 1.0,
                total_weight: 1.0,
            }],
        }
    }

    /// The thesis's snow kernel: the own cell plus the `rows` rows below and `2·half_width + 1`
    /// columns around it, partners weighted `1 / r²` for the row `r` below, totals unweighted
    /// (the thesis's fire and snow: heat rises, so fire below melts snow).
    pub fn below(rows: i32, half_width: i32) -> Self {
        let mut k = Self::own_cell();
        for r in 1..=rows {
            for s in -half_width..=half_width {
                k.taps.push(KernelTap {
                    offset: IVec2::new(s, -r),
                    partner_weight: 1.0 / (r * r) as f32,
                    total_weight: 1.0,
                });
            }
        }
        k
    }
}

/// When a rule fires for a particle of its subject system.
#[derive(Debug, Clone, PartialEq, Reflect)]
#[cfg_attr(feature = "effects", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "effects", serde(deny_unknown_fields))]
pub enum Trigger {
    /// Exact: the particle touches a particle of a partner system (circles of radius size/2).
    /// With `within`, the centres must also be at most that far apart (a deeper contact).
    /// Needs an exact detection method.
    Contact {
        /// Optional maximum centre distance.
        within: Option<f32>,
    },
    /// Probabilistic: fires with probability `P` from the cell counts over `kernel`
    /// (see [`Kernel`]). Works under every method (counts are always available).
    ///
    /// `P` is a probability **per tick of a `reference_hz` clock** (the thesis's 60 Hz by
    /// default), so the chemistry runs at the same pace per simulated second whatever the fixed
    /// rate: at a timestep `dt` a particle fires with `1 − (1 − P)^(reference_hz · dt)`, the
    /// probability of at least one firing in the `reference_hz · dt` reference ticks the step
    /// spans. At `dt = 1 / reference_hz` that is exactly `P`, so the thesis scenes behave as in
    /// the thesis at 60 Hz; a thesis probability `p` per tick at rate `f` maps to `P = p`,
    /// `reference_hz = f`.
    Probability {
        /// The cells read and their weights.
        kernel: Kernel,
        /// The tick rate `P` is given for, in Hz (`> 0`).
        reference_hz: f32,
    },
    /// From a [field](crate::fields): while the value of `field` at the particle is above
    /// `above` and below `below` (each when set), the rule fires at `per_second` (times
    /// `by_value` at the value, when set), a probability of `1 − e^(−rate · dt)` a tick, drawn by spawn serial like the probabilistic
    /// trigger. Works under every method; has no partners.
    Field {
        /// The field's name.
        field: String,
        /// Fires only where the value is above this.
        above: Option<f32>,
        /// Fires only where the value is below this.
        below: Option<f32>,
        /// The rate of firing where the condition holds, per second (`>= 0`).
        per_second: f32,
        /// When set, the rate at a particle is `per_second` times this curve at the field's
        /// value there: a chance that grows with the heat. `None`: `per_second` wherever the
        /// condition holds.
        #[cfg_attr(feature = "effects", serde(default))]
        by_value: Option<RateCurve>,
    },
}
