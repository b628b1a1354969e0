//! Ribbons, as a user sees them.

use super::{field, run_for_shot};

/// `ribbons`, 120 ticks (2 s): the left wand's ribbon streams left from x = −160, the right
/// one's right from x = +160, both in one draw. Had the two wands' particles been joined to each
/// other (they are made in turns, into one system), segments would cross the middle between
/// the wands: it stays dark. And each ribbon is one unbroken strip: every column of pixels along
/// its length has some of it.
pub fn ribbons_of_two_emitters_never_share_a_segment() -> Result<(), String> {
    let args = ["--ticks-per-frame", "1", "--frames", "120"];
    let (line, shot) = run_for_shot("ribbons", "ribbons", &args)?;
    if field(&line, "draws") != Some(1.0) {
        return Err(format!("expected the ribbons in one draw: {line}"));
    }
    let (w, h) = shot.size();
    let lit = |c: [u8; 3]| c[0] > 60 && c[0] >= c[2];
    // The wands are 160 px either side of the middle: 20 px inside them, nothing.
    let middle = shot.count(w / 2 - 140, w / 2 + 140, 0, h, &lit);
    let gaps: Vec<u32> = (1..=8)
        .flat_map(|k| [w / 2 - 160 - 50 * k, w / 2 + 160 + 50 * k])
        .filter(|&x| shot.count(x, x + 1, 0, h, &lit) == 0)
        .collect();
    if middle > 0 || !gaps.is_empty() {
        return Err(format!(
            "{middle} lit px between the wands (want 0); unlit columns along the ribbons: {gaps:?}"
        ));
    }
    Ok(())
}
