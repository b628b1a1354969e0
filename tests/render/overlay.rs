//! The field overlay: the smoke example draws its heat under the particles, warm downwind of
//! the fire where no particle is, and nothing there with the overlay off.

use super::{Shot, run_example};

/// The mean colour of the patch `x0..x1 × y0..y1` of a screenshot of the smoke example run
/// with `--overlay overlay`, three ticks a frame (7.5 s of the game after 150 frames, however
/// fast the machine draws: at one tick a frame the first puff of smoke is still over the patch).
fn smoke_patch(overlay: &str, (x0, x1, y0, y1): (u32, u32, u32, u32)) -> Result<[f64; 3], String> {
    let path = std::env::temp_dir().join(format!("ips_smoke_{overlay}_{}.png", std::process::id()));
    let args = [
        "--frames",
        "150",
        "--ticks-per-frame",
        "3",
        "--overlay",
        overlay,
        "--screenshot",
        path.to_str().unwrap(),
    ];
    run_example("smoke", &args)?;
    let shot = Shot::load(&path)?;
    let _ = std::fs::remove_file(&path);
    let mut sum = [0.0f64; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let c = shot.px(x, y);
            for k in 0..3 {
                sum[k] += c[k] as f64;
            }
        }
    }
    let n = ((x1 - x0) * (y1 - y0)) as f64;
    Ok(sum.map(|s| s / n))
}

/// The heat overlay is on by default in the smoke example: a patch downwind of the fire and
/// below the smoke (x −0.5 to −0.3 of ±16/9, y −0.78 to −0.56 of ±1: the wind carries heat
/// there, no particle reaches it) is warm with it and the clear colour without it.
pub fn the_heat_overlay_shows_the_heat_where_no_particle_is() -> Result<(), String> {
    let patch = (470, 540, 560, 640);
    let on = smoke_patch("heat", patch)?;
    let off = smoke_patch("off", patch)?;
    let report = format!("mean colour with the overlay {on:.1?}, without {off:.1?}");
    if off.iter().any(|&v| !(20.0..=34.0).contains(&v)) {
        return Err(format!(
            "without the overlay the patch is not the background: {report}"
        ));
    }
    if on[0] < off[0] + 12.0 || on[1] > on[0] || on[2] > on[0] {
        return Err(format!("the overlay does not warm the patch: {report}"));
    }
    println!("    {report}");
    Ok(())
}
