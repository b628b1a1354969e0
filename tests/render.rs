//! Rendering, run as a plain program (`harness = false`): windows need the main thread. Needs a
//! display: run under `xvfb-run` (Mesa's software Vulkan gives Bevy an adapter).
//!
//! - the committed particle masks are exactly what the project's generator makes
//!   (`IPS_WRITE_TEXTURES=1` rewrites them);
//! - every example runs 120 frames and exits cleanly, printing its JSON line;
//! - a screenshot of `fire_and_snow` shows orange-to-red fire near the bottom centre, white snow
//!   in the upper half and the background elsewhere, with exactly one particle draw call;
//! - ribbons of two emitters are never joined, and each is unbroken;
//! - the smoke example's heat overlay warms the air beside the fire, and is gone when off;
//! - `DefaultPlugins`, `IpsPlugin::default()`, a `Camera2d` and `presets::fire()` show fire, and
//!   `rules_in_code`'s rain puts flames out.

use std::path::{Path, PathBuf};
use std::process::Command;

use bevy::asset::RenderAssetUsages;
use bevy::image::{CompressedImageFormats, Image, ImageSampler, ImageType};
use bevy_ips::testing::masks::{self as textures, MASK_SIZE};

/// Every windowed example (and the thesis example once a scene), with its arguments.
const EXAMPLES: &[(&str, &[&str])] = &[
    ("thesis", &["--scene", "soup3"]),
    ("thesis", &["--scene", "random_emissions"]),
    ("thesis", &["--scene", "fire_and_rain"]),
    ("thesis", &["--scene", "fire_and_snow"]),
    ("demo", &[]),
    ("shelter", &[]),
    ("stress", &[]),
    ("smoke", &[]),
    ("ribbons", &[]),
];

#[path = "render/defaults.rs"]
mod defaults;
#[path = "render/eases.rs"]
mod eases;
#[path = "render/overlay.rs"]
mod overlay;
#[path = "render/ribbons.rs"]
mod ribbons;

fn main() {
    let mut passed = 0;
    let mut failed = 0;
    // As libtest: `cargo test --test render -- NAME` runs only the tests whose names contain
    // NAME.
    let filter = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let mut check = |name: &str, test: &dyn Fn() -> Result<(), String>| match filter {
        Some(ref f) if !name.contains(f.as_str()) => {}
        _ => {
            // Each test starts a window and Bevy's renderer in software: the seconds say where
            // CI's time goes.
            let started = std::time::Instant::now();
            let result = test();
            let secs = started.elapsed().as_secs_f32();
            match result {
                Ok(()) => {
                    println!("test {name} ... ok ({secs:.1} s)");
                    passed += 1;
                }
                Err(e) => {
                    println!("test {name} ... FAILED ({secs:.1} s)\n    {e}");
                    failed += 1;
                }
            }
        }
    };
    check("masks_match_the_generator", &masks_match_the_generator);
    if std::env::var_os("DISPLAY").is_none() {
        check("display", &|| {
            Err("no DISPLAY: run the render tests under xvfb-run (see README)".into())
        });
    } else {
        for (name, args) in EXAMPLES {
            let label = args
                .last()
                .map_or(name.to_string(), |s| format!("{name}_{s}"));
            check(&format!("example_{label}_runs_120_frames"), &|| {
                example_runs(name, args)
            });
        }
        check("fire_and_snow_screenshot", &fire_and_snow_screenshot);
        check(
            "the_heat_overlay_shows_the_heat_where_no_particle_is",
            &overlay::the_heat_overlay_shows_the_heat_where_no_particle_is,
        );
        check("shelter_hears_its_reactions", &shelter_hears_its_reactions);
        check(
            "ribbons_of_two_emitters_never_share_a_segment",
            &ribbons::ribbons_of_two_emitters_never_share_a_segment,
        );
        check(
            "rockets_burst_into_sparks_where_they_burn_out",
            &rockets_burst_into_sparks_where_they_burn_out,
        );
        check(
            "the_demo_is_lost_idle_and_held_twice_as_long_by_the_torch",
            &the_demo_is_lost_idle_and_held_twice_as_long_by_the_torch,
        );
        check(
            "the_dam_breaks_and_the_water_runs_along_the_floor",
            &the_dam_breaks_and_the_water_runs_along_the_floor,
        );
        check(
            "a_sprite_between_two_particle_layers",
            &a_sprite_between_two_particle_layers,
        );
        check(
            "additive_adds_light_and_multiply_tints",
            &additive_adds_light_and_multiply_tints,
        );
        check(
            "a_game_image_colours_the_particles",
            &a_game_image_colours_the_particles,
        );
        check(
            "a_colour_curve_colours_its_system_only",
            &a_colour_curve_colours_its_system_only,
        );
        check(
            "rules_in_code_puts_out_flames",
            &defaults::rules_in_code_puts_out_flames,
        );
        check(
            "the_shaders_eases_are_bevy_maths_read_back_from_the_gpu",
            &eases::the_shaders_eases_are_bevy_maths_read_back_from_the_gpu,
        );
        // Last: it runs a window in this process, and a process makes one event loop.
        check(
            "the_default_plugin_shows_a_preset_in_a_plain_camera2d",
            &defaults::the_default_plugin_shows_a_preset_in_a_plain_camera2d,
        );
    }
    println!("\n{passed} passed, {failed} failed");
    if failed > 0 {
        std::process::exit(1);
    }
}

fn write_png(path: &Path, rgba: &[u8], size: u32) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), size, size);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(|e| e.to_string())?;
    w.write_image_data(rgba).map_err(|e| e.to_string())
}

fn masks_match_the_generator() -> Result<(), String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/textures");
    let generated = [
        (
            "soft_circle.png",
            textures::soft_circle(MASK_SIZE),
            textures::SOFT_CIRCLE_PNG,
        ),
        (
            "snowflake.png",
            textures::snowflake(MASK_SIZE),
            textures::SNOWFLAKE_PNG,
        ),
    ];
    for (file, pixels, committed) in &generated {
        if std::env::var_os("IPS_WRITE_TEXTURES").is_some() {
            write_png(&dir.join(file), pixels, MASK_SIZE)?;
            continue;
        }
        if textures::decode(committed) != *pixels {
            return Err(format!(
                "assets/textures/{file} differs from the generator: rerun with IPS_WRITE_TEXTURES=1 and rebuild"
            ));
        }
    }
    // The masks are masks: the soft circle is opaque in the middle and clear in the corners, the
    // snowflake has gaps between its arms.
    let circle = textures::soft_circle(MASK_SIZE);
    let alpha = |m: &[u8], x: u32, y: u32| m[((y * MASK_SIZE + x) * 4 + 3) as usize];
    if alpha(&circle, 32, 32) < 250 || alpha(&circle, 0, 0) != 0 {
        return Err("soft circle is not a soft circle".into());
    }
    let flake = textures::snowflake(MASK_SIZE);
    let coverage =
        flake.chunks(4).filter(|p| p[3] > 128).count() as f32 / (MASK_SIZE * MASK_SIZE) as f32;
    if !(0.05..0.5).contains(&coverage) {
        return Err(format!("snowflake covers {coverage:.2} of its square"));
    }
    Ok(())
}

/// The example binaries are built by `cargo test` beside this test's own binary.
fn example_path(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe.parent().and_then(Path::parent).expect("target dir");
    dir.join("examples").join(name)
}

fn run_example(name: &str, args: &[&str]) -> Result<String, String> {
    let path = example_path(name);
    // Assets (the game images some runs use) from the crate's `assets/`, as under `cargo run`.
    let out = Command::new(&path)
        .args(args)
        .env("BEVY_ASSET_ROOT", env!("CARGO_MANIFEST_DIR"))
        .output()
        .map_err(|e| format!("cannot run {}: {e}", path.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    if !out.status.success() {
        return Err(format!(
            "{name} exited with {}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .rev()
                .take(8)
                .collect::<Vec<_>>()
                .join(" | ")
        ));
    }
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .ok_or_else(|| format!("{name} printed no JSON line"))?;
    Ok(line.to_string())
}

/// Runs example `name` with `args` and a screenshot to a temporary file named after `tag`: its
/// JSON line and the picture (the file is removed).
fn run_for_shot(name: &str, tag: &str, args: &[&str]) -> Result<(String, Shot), String> {
    let path = std::env::temp_dir().join(format!("ips_{tag}_{}.png", std::process::id()));
    let mut args = args.to_vec();
    args.extend(["--screenshot", path.to_str().unwrap()]);
    let line = run_example(name, &args)?;
    let shot = Shot::load(&path);
    let _ = std::fs::remove_file(&path);
    Ok((line, shot?))
}

fn field(json: &str, key: &str) -> Option<f64> {
    let at = json.find(&format!("\"{key}\":"))? + key.len() + 3;
    let rest = &json[at..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim().parse().ok()
}

fn example_runs(name: &str, args: &[&str]) -> Result<(), String> {
    let mut args = args.to_vec();
    args.extend(["--frames", "120"]);
    let line = run_example(name, &args)?;
    if !line.contains(&format!("\"example\":\"{name}\"")) || field(&line, "frames") != Some(120.0) {
        return Err(format!("unexpected summary: {line}"));
    }
    if field(&line, "draws") != Some(1.0) {
        return Err(format!("{name}: expected one particle draw call: {line}"));
    }
    Ok(())
}

/// The shelter's JSON line: the gameplay messages it heard and the collider hits.
fn shelter_hears_its_reactions() -> Result<(), String> {
    let line = run_example("shelter", &["--frames", "240"])?;
    let (messages, hits) = (field(&line, "messages"), field(&line, "collider_hits"));
    if !messages.is_some_and(|m| m > 0.0) || !hits.is_some_and(|h| h > 0.0) {
        return Err(format!("no messages or no collider hits: {line}"));
    }
    Ok(())
}

/// `fireworks`, 150 ticks (2.5 s): the first rockets have burnt out and burst (300 sparks
/// each, a spawn rule), and the sparks light the upper half of the sky, not the ground.
fn rockets_burst_into_sparks_where_they_burn_out() -> Result<(), String> {
    let args = ["--ticks-per-frame", "1", "--frames", "150"];
    let (line, shot) = run_for_shot("fireworks", "fireworks", &args)?;
    let at = line.find("\"spark\":").ok_or("no spark count")? + 8;
    let sparks: f64 = line[at..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .ok_or("no spark count")?;
    let (w, h) = shot.size();
    let lit = |c: [u8; 3]| c.iter().map(|&v| v as u32).sum::<u32>() > 240;
    // The panel covers the top-left corner: the rest of the upper half, and the lower third.
    let (sky, ground) = (
        shot.count(w / 3, w, 0, h / 2, &lit),
        shot.count(w / 3, w, 2 * h / 3, h, &lit),
    );
    if sparks < 300.0 || sky < 300 || sky < 10 * ground.max(1) {
        return Err(format!(
            "{sparks} sparks, {sky} lit px in the sky, {ground} low: {line}"
        ));
    }
    Ok(())
}

/// `demo --autoplay idle` (the torch parked in a corner) loses between 30 and 40 s of play
/// (600 frames of four ticks, 1/15 s); `--autoplay guard` still burns after twice the idle
/// run's time.
fn the_demo_is_lost_idle_and_held_twice_as_long_by_the_torch() -> Result<(), String> {
    let idle = run_example("demo", &["--autoplay", "idle", "--frames", "600"])?;
    let lost = field(&idle, "survived_s").unwrap_or(f64::NAN);
    if !(field(&idle, "heat") == Some(0.0) && (30.0..=40.0).contains(&lost)) {
        return Err(format!("idle: not lost between 30 and 40 s: {idle}"));
    }
    let frames = ((2.0 * lost + 1.0) * 15.0).ceil().to_string();
    let guard = run_example("demo", &["--autoplay", "guard", "--frames", &frames])?;
    let held = field(&guard, "survived_s").unwrap_or(0.0);
    if !(field(&guard, "heat").is_some_and(|h| h > 0.0) && held >= 2.0 * lost) {
        return Err(format!("guard: out before {:.1} s: {guard}", 2.0 * lost));
    }
    Ok(())
}

/// `liquids --scene dam_break`, 90 ticks (1.5 s): the block of water in the bottom-left corner
/// has fallen and run along the floor past the middle; nothing is left up where it stood; it
/// is drawn as one surface.
fn the_dam_breaks_and_the_water_runs_along_the_floor() -> Result<(), String> {
    let args = [
        "--scene",
        "dam_break",
        "--ticks-per-frame",
        "1",
        "--frames",
        "90",
    ];
    let (_, shot) = run_for_shot("liquids", "dam_break", &args)?;
    let (w, h) = shot.size();
    let water = |c: [u8; 3]| c[2] > 150 && c[0] < 120;
    // The right half of the floor (the lowest tenth), and above the block's old top.
    let floor_right = shot.count(w / 2, w, h - h / 10, h, &water);
    let high = shot.count(w / 3, w, 0, h / 3, &water);
    if floor_right < 2000 || high > 0 {
        return Err(format!(
            "water on the right half of the floor {floor_right} px (want 2000+), high up {high}"
        ));
    }
    // Drawn as a liquid (the file's `liquid`): deep in the pool there are no gaps between the
    // drops (drawn as dots, about half of it is background).
    let (x0, x1, y0, y1) = (w / 100, w / 5, h * 92 / 100, h * 99 / 100);
    let filled = shot.count(x0, x1, y0, y1, &water) as f32 / ((x1 - x0) * (y1 - y0)) as f32;
    if filled < 0.95 {
        return Err(format!("the pool is {filled:.2} water, not one surface"));
    }
    Ok(())
}

/// `stress --layers`: red particles at z = −1, a grey sprite at z = 0 over the middle, yellow
/// particles at z = +1. Over the sprite only yellow shows; beside it both do; two draws.
fn a_sprite_between_two_particle_layers() -> Result<(), String> {
    let args = ["--n", "20000", "--layers", "--frames", "90"];
    let (line, shot) = run_for_shot("stress", "layers", &args)?;
    if field(&line, "draws") != Some(2.0) {
        return Err(format!("expected one draw per layer, two: {line}"));
    }
    let (w, h) = shot.size();
    let red = |c: [u8; 3]| c[0] > 180 && c[1] < 70 && c[2] < 70;
    let yellow = |c: [u8; 3]| c[0] > 180 && c[1] > 180 && c[2] < 90;
    let count = |x0, x1, y0, y1, f: &dyn Fn([u8; 3]) -> bool| shot.count(x0, x1, y0, y1, f);
    // The sprite covers the middle 432 × 252 pixels of 1280 × 720; look inside it with a margin.
    let (cx, cy) = (w / 2, h / 2);
    let inside = |f: &dyn Fn([u8; 3]) -> bool| count(cx - 200, cx + 200, cy - 110, cy + 110, f);
    let beside = |f: &dyn Fn([u8; 3]) -> bool| count(0, cx - 240, 0, h, f);
    let report = format!(
        "inside: red {}, yellow {}; beside: red {}, yellow {}",
        inside(&red),
        inside(&yellow),
        beside(&red),
        beside(&yellow)
    );
    if inside(&red) > 0 || inside(&yellow) < 100 || beside(&red) < 100 || beside(&yellow) < 100 {
        return Err(format!("the sprite is not between the layers ({report})"));
    }
    Ok(())
}

/// `stress --layers --blend additive` and `--blend multiply`: the yellow particles over the grey
/// sprite (sRGB 0.5). Additive adds light: no channel of any pixel there goes below the grey
/// (blue stays the grey's, since yellow has none) and many get brighter. Multiply tints: no
/// channel goes above the grey, and blue falls where particles are. Alpha blending (the layers
/// test) darkens blue and brightens red, which neither of these allows. Both still draw two
/// layers, each in one draw.
fn additive_adds_light_and_multiply_tints() -> Result<(), String> {
    let shot = |blend: &str| -> Result<Shot, String> {
        let args = [
            "--n", "20000", "--layers", "--blend", blend, "--frames", "90",
        ];
        let (line, shot) = run_for_shot("stress", blend, &args)?;
        if field(&line, "draws") != Some(2.0) {
            return Err(format!("{blend}: expected two draws: {line}"));
        }
        Ok(shot)
    };
    let additive = shot("additive")?;
    let (w, h) = additive.size();
    let (cx, cy) = (w / 2, h / 2);
    // The sprite's sRGB 0.5, as read back (within 3 levels).
    let grey = 127;
    let inside = |s: &Shot, f: &dyn Fn([i32; 3]) -> bool| {
        s.count(cx - 200, cx + 200, cy - 110, cy + 110, &|c| {
            f(c.map(i32::from))
        })
    };
    let darker = |c: [i32; 3]| c.iter().any(|&v| v + 3 < grey);
    let brighter = |c: [i32; 3]| c[0] > grey + 40 && c[1] > grey + 40;
    let (dark, bright) = (inside(&additive, &darker), inside(&additive, &brighter));
    if dark > 0 || bright < 100 {
        return Err(format!(
            "additive: over grey {grey}, {dark} pixels darker (want 0), {bright} brighter (want >= 100)"
        ));
    }
    let multiply = shot("multiply")?;
    let lighter = |c: [i32; 3]| c.iter().any(|&v| v > grey + 3);
    let tinted = |c: [i32; 3]| c[2] + 30 < grey && c[0] + 3 >= grey;
    let (light, tint) = (inside(&multiply, &lighter), inside(&multiply, &tinted));
    if light > 0 || tint < 100 {
        return Err(format!(
            "multiply: over grey {grey}, {light} pixels lighter (want 0), {tint} tinted yellow (want >= 100)"
        ));
    }
    Ok(())
}

/// `stress --image textures/ember_sheet.png --sheet 4x1`: white particles drawn with the game's
/// star sheet show its first frame's pale yellow (255, 240, 180), young as they are; none shows
/// the systems' own red or yellow (whose blue is 0), so no system fell back to its mask. Still
/// one draw: the frames are layers of the one texture array.
fn a_game_image_colours_the_particles() -> Result<(), String> {
    let args = [
        "--n",
        "20000",
        "--image",
        "textures/ember_sheet.png",
        "--sheet",
        "4x1",
        "--spin",
        "2",
        "--frames",
        "60",
    ];
    let (line, shot) = run_for_shot("stress", "image", &args)?;
    if field(&line, "draws") != Some(1.0) {
        return Err(format!("expected one draw: {line}"));
    }
    let (w, h) = shot.size();
    // Warm: blue well under red, which no grey (a white particle drawn with its mask) has.
    let pale = |c: [u8; 3]| {
        c[0] > 200 && c[1] > 185 && (120..230).contains(&c[2]) && c[0] >= c[2].saturating_add(30)
    };
    let unimaged = |c: [u8; 3]| c[0] > 150 && c[2] < 60;
    // Right of the panel.
    let (pale, unimaged) = (
        shot.count(360, w, 0, h, &pale),
        shot.count(360, w, 0, h, &unimaged),
    );
    if pale < 100 || unimaged > 0 {
        return Err(format!(
            "{pale} pixels in the sheet's first colour (want >= 100), {unimaged} in the systems' own (want 0)"
        ));
    }
    Ok(())
}

/// `stress --curve`: the red system has a colour curve to blue, the yellow one has none, and
/// both are one draw. The vertex shader evaluates the curve from the red system's record, so
/// blue is drawn, red is not, and yellow still is (each particle reads its own system's entry).
fn a_colour_curve_colours_its_system_only() -> Result<(), String> {
    let args = ["--n", "20000", "--curve", "--frames", "60"];
    let (line, shot) = run_for_shot("stress", "curve", &args)?;
    if field(&line, "draws") != Some(1.0) {
        return Err(format!("expected one draw: {line}"));
    }
    let (w, h) = shot.size();
    let blue = |c: [u8; 3]| c[2] > 180 && c[0] < 60 && (40..140).contains(&c[1]);
    let red = |c: [u8; 3]| c[0] > 180 && c[1] < 70 && c[2] < 70;
    let yellow = |c: [u8; 3]| c[0] > 180 && c[1] > 180 && c[2] < 90;
    let [blue, red, yellow] =
        [&blue as &dyn Fn([u8; 3]) -> bool, &red, &yellow].map(|f| shot.count(0, w, 0, h, f));
    if blue < 100 || red > 0 || yellow < 100 {
        return Err(format!(
            "{blue} blue pixels (want >= 100), {red} red (want 0), {yellow} yellow (want >= 100)"
        ));
    }
    Ok(())
}

/// A screenshot, read by pixel.
struct Shot(Image);

impl Shot {
    /// The PNG at `path`.
    fn load(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("no screenshot: {e}"))?;
        Image::from_buffer(
            &bytes,
            ImageType::Extension("png"),
            CompressedImageFormats::NONE,
            true,
            ImageSampler::Default,
            RenderAssetUsages::MAIN_WORLD,
        )
        .map(Shot)
        .map_err(|e| e.to_string())
    }

    /// Width and height.
    fn size(&self) -> (u32, u32) {
        (self.0.width(), self.0.height())
    }

    /// The sRGB colour at `(x, y)`, 8 bits a channel.
    fn px(&self, x: u32, y: u32) -> [u8; 3] {
        let c = self.0.get_color_at(x, y).expect("pixel").to_srgba();
        [
            (c.red * 255.0) as u8,
            (c.green * 255.0) as u8,
            (c.blue * 255.0) as u8,
        ]
    }

    /// The pixels of `x0..x1` × `y0..y1` for which `f` holds.
    fn count(&self, x0: u32, x1: u32, y0: u32, y1: u32, f: &dyn Fn([u8; 3]) -> bool) -> u32 {
        let mut n = 0;
        for y in y0..y1 {
            for x in x0..x1 {
                n += f(self.px(x, y)) as u32;
            }
        }
        n
    }
}

fn fire_and_snow_screenshot() -> Result<(), String> {
    let args = ["--scene", "fire_and_snow", "--frames", "300"];
    let (line, shot) = run_for_shot("thesis", "fire_and_snow", &args)?;
    if field(&line, "draws") != Some(1.0) {
        return Err(format!("expected exactly one particle draw call: {line}"));
    }
    let (w, h) = shot.size();
    let fire_like = |c: [u8; 3]| c[0] > 150 && c[2] < 80 && c[1] < c[0];
    let snow_like = |c: [u8; 3]| c.iter().all(|&v| v > 200);
    let background = |c: [u8; 3]| c.iter().all(|&v| (20..=32).contains(&v));
    let count = |x0, x1, y0, y1, f: &dyn Fn([u8; 3]) -> bool| shot.count(x0, x1, y0, y1, f);
    // Fire: orange-to-red near the bottom centre (the fire sits at y = -0.8 of ±1).
    let fire = count(w / 2 - 120, w / 2 + 120, h * 3 / 5, h * 19 / 20, &fire_like);
    let reds = count(w / 2 - 120, w / 2 + 120, h / 3, h * 19 / 20, &|c| {
        c[0] > 120 && c[1] < 60 && c[2] < 50
    });
    // Snow: white in the upper half.
    let snow = count(0, w, 0, h / 2, &snow_like);
    // Background elsewhere: the clear colour (0.1, 0.1, 0.1) covers most of the frame.
    let bg = count(0, w, 0, h, &background);
    let total = w * h;
    let report = format!("{w}x{h}: fire {fire}, red {reds}, snow {snow}, background {bg}/{total}");
    if fire < 500 {
        return Err(format!("no orange fire at the bottom centre ({report})"));
    }
    if reds < 50 {
        return Err(format!("the fire does not redden as it ages ({report})"));
    }
    if snow < 500 {
        return Err(format!("no white snow in the upper half ({report})"));
    }
    if bg < total / 2 {
        return Err(format!(
            "the background is not the clear colour elsewhere ({report})"
        ));
    }
    // And the fire is not everywhere: the bottom corners are background.
    let corners = count(0, 100, h - 100, h, &fire_like) + count(w - 100, w, h - 100, h, &fire_like);
    if corners > 0 {
        return Err(format!("fire pixels in the bottom corners ({report})"));
    }
    Ok(())
}
