//! Fuzzing effect files: every shipped `assets/effects/*.ips.ron`, mutated at random in its
//! structure (numbers replaced by 0, −1, NaN, ±inf, huge and tiny values; lists emptied or
//! lengthened; names swapped or misspelt; fields dropped or duplicated; the text truncated).
//! Each case is either refused with one line naming the file and the place, or accepted, and
//! then it runs 60 ticks headless and one render extraction (every curve sampled) without a
//! panic, with balanced accounting and every position, velocity and field value finite. One
//! case in four is also reloaded over a running twin of the file it was made from: refused
//! with the world exactly as it was, or applied and run on. Failing cases are kept by proptest
//! in `fuzz.proptest-regressions` beside this file and tried first on every run.

use std::path::Path;

use bevy_ips::effects::{effect_to_ron, parse_effect};
use bevy_ips::testing::{DrawOrderScratch, ExtractedParticles, extract_particles_from};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

use super::*;

/// The file name errors must start with.
const FILE: &str = "fuzz.ips.ron";

/// Values a number is replaced by.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "NaN",
    "inf",
    "-inf",
    "1e30",
    "-1e30",
    "1e-30",
    "4294967296",
    "65536",
    "1e9",
    "0.0",
    "-0.0",
    "2.5",
];

/// A piece of the text.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Number,
    Ident,
    Str,
    Open,
    Close,
    Comma,
    Colon,
}

#[derive(Debug, Clone, Copy)]
struct Token {
    kind: Kind,
    start: usize,
    end: usize,
}

/// The tokens of RON `text` (comments and white space skipped).
fn lex(text: &str) -> Vec<Token> {
    let b = text.as_bytes();
    let (mut out, mut i) = (Vec::new(), 0);
    while i < b.len() {
        let c = b[i];
        let start = i;
        let kind = match c {
            b' ' | b'\n' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    i += if b[i] == b'\\' { 2 } else { 1 };
                }
                i = (i + 1).min(b.len());
                Kind::Str
            }
            b'(' | b'[' | b'{' => {
                i += 1;
                Kind::Open
            }
            b')' | b']' | b'}' => {
                i += 1;
                Kind::Close
            }
            b',' => {
                i += 1;
                Kind::Comma
            }
            b':' => {
                i += 1;
                Kind::Colon
            }
            b'0'..=b'9' | b'-' | b'+' | b'.' => {
                i += 1;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i])) {
                    i += 1;
                }
                Kind::Number
            }
            _ if c.is_ascii_alphabetic() || c == b'_' => {
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                Kind::Ident
            }
            _ => {
                i += 1;
                continue;
            }
        };
        out.push(Token {
            kind,
            start,
            end: i,
        });
    }
    out
}

/// The index of the token that closes the one opened at `open`.
fn closing(tokens: &[Token], open: usize) -> usize {
    let mut depth = 0usize;
    for (k, t) in tokens.iter().enumerate().skip(open) {
        match t.kind {
            Kind::Open => depth += 1,
            Kind::Close => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    tokens.len() - 1
}

/// The byte ranges of the top-level elements between the brackets opened at `open`.
fn elements(text: &str, tokens: &[Token], open: usize) -> Vec<(usize, usize)> {
    // An earlier mutation may have cut the file right after the bracket: nothing inside.
    let close = closing(tokens, open).max(open + 1);
    let (mut out, mut depth) = (Vec::new(), 0usize);
    let mut first = None;
    for t in &tokens[open + 1..close] {
        match t.kind {
            Kind::Open => depth += 1,
            Kind::Close => depth = depth.saturating_sub(1),
            Kind::Comma if depth == 0 => {
                if let Some(s) = first.take() {
                    out.push((s, t.start));
                }
                continue;
            }
            _ => {}
        }
        first.get_or_insert(t.start);
    }
    if let Some(s) = first {
        out.push((s, tokens[close].start));
    }
    let _ = text;
    out
}

/// The field starting at token `k` (an identifier followed by a colon): its byte range up to and
/// including the comma after its value, if any.
fn field_range(tokens: &[Token], k: usize) -> (usize, usize) {
    let mut depth = 0usize;
    for t in &tokens[k + 2..] {
        match t.kind {
            Kind::Open => depth += 1,
            Kind::Close if depth == 0 => return (tokens[k].start, t.start),
            Kind::Close => depth -= 1,
            Kind::Comma if depth == 0 => return (tokens[k].start, t.end),
            _ => {}
        }
    }
    (tokens[k].start, tokens.last().map_or(0, |t| t.end))
}

/// One structured change of the text, its targets picked by the three numbers.
fn mutate(text: &str, (op, a, b): (u8, usize, usize)) -> String {
    let tokens = lex(text);
    let of = |kind: Kind| -> Vec<usize> {
        (0..tokens.len())
            .filter(|&k| tokens[k].kind == kind)
            .collect()
    };
    let replace =
        |(s, e): (usize, usize), with: &str| format!("{}{with}{}", &text[..s], &text[e..]);
    let span = |k: usize| (tokens[k].start, tokens[k].end);
    match op % 9 {
        0 | 1 => {
            let nums = of(Kind::Number);
            if nums.is_empty() {
                return text.to_string();
            }
            replace(span(nums[a % nums.len()]), NUMBERS[b % NUMBERS.len()])
        }
        2 | 3 => {
            // A list emptied, or one of its elements repeated.
            let lists: Vec<usize> = of(Kind::Open)
                .into_iter()
                .filter(|&k| text.as_bytes()[tokens[k].start] == b'[')
                .collect();
            if lists.is_empty() {
                return text.to_string();
            }
            let open = lists[a % lists.len()];
            let items = elements(text, &tokens, open);
            if items.is_empty() {
                return text.to_string();
            }
            let (first, last) = (items[0].0, items[items.len() - 1].1);
            if op % 9 == 2 {
                replace((first, last), "")
            } else {
                let (s, e) = items[b % items.len()];
                let item = text[s..e].trim_end().trim_end_matches(',');
                let copies = 1 + b % 40;
                let extra = format!(", {item}").repeat(copies);
                let end = text[..last].trim_end().trim_end_matches(',').len();
                format!("{}{extra}{}", &text[..end], &text[end..])
            }
        }
        4 => {
            // Two strings swapped, or one misspelt.
            let strs = of(Kind::Str);
            if strs.len() < 2 {
                return text.to_string();
            }
            let (x, y) = (strs[a % strs.len()], strs[b % strs.len()]);
            if x == y {
                let (s, e) = span(x);
                let word = &text[s..e];
                let cut = word.len().saturating_sub(2).max(1);
                return replace((s, e), &format!("{}\"", &word[..cut]));
            }
            let (x, y) = (x.min(y), x.max(y));
            let (sx, sy) = (span(x), span(y));
            format!(
                "{}{}{}{}{}",
                &text[..sx.0],
                &text[sy.0..sy.1],
                &text[sx.1..sy.0],
                &text[sx.0..sx.1],
                &text[sy.1..]
            )
        }
        5 | 6 => {
            // A field dropped, or written twice.
            let fields: Vec<usize> = (0..tokens.len().saturating_sub(2))
                .filter(|&k| tokens[k].kind == Kind::Ident && tokens[k + 1].kind == Kind::Colon)
                .collect();
            if fields.is_empty() {
                return text.to_string();
            }
            let (s, e) = field_range(&tokens, fields[a % fields.len()]);
            if op % 9 == 5 {
                replace((s, e), "")
            } else {
                let field = text[s..e].trim_end_matches(',');
                format!("{}{field}, {}", &text[..s], &text[s..])
            }
        }
        7 => {
            // An identifier (a variant, a field name) swapped for another or misspelt.
            let idents = of(Kind::Ident);
            if idents.is_empty() {
                return text.to_string();
            }
            let (s, e) = span(idents[a % idents.len()]);
            let other = idents[b % idents.len()];
            if other == idents[a % idents.len()] {
                return replace((s, e), &format!("{}x", &text[s..e]));
            }
            let (os, oe) = span(other);
            replace((s, e), &text[os..oe])
        }
        _ => {
            let mut cut = a % text.len().max(1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

/// The shipped effect files, with their text.
fn shipped() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/effects");
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let path = e.ok()?.path();
            let name = path.file_name()?.to_str()?.to_string();
            name.ends_with(".ips.ron")
                .then(|| (name, std::fs::read_to_string(&path).unwrap()))
        })
        .collect();
    files.sort();
    assert!(files.len() >= 10, "the shipped effects: {files:?}");
    files
}

/// What became of one case.
#[derive(Debug, PartialEq)]
enum Outcome {
    Refused,
    Ran,
}

/// Reads `text`; if it is accepted, runs it 60 ticks and extracts it once, checking the
/// accounting. Errors are one line starting with the file name.
fn run_case(text: &str) -> Result<Outcome, TestCaseError> {
    let refused = |line: String| -> Result<Outcome, TestCaseError> {
        prop_assert!(
            !line.contains('\n'),
            "an error of more than one line: {line}"
        );
        prop_assert!(
            line.starts_with(FILE),
            "an error that does not name the file: {line}"
        );
        Ok(Outcome::Refused)
    };
    let scene = match parse_effect(FILE, text) {
        Ok(scene) => scene,
        Err(e) => return refused(e.to_string()),
    };
    // What a save writes reads back as the same effect.
    let written = effect_to_ron(&scene);
    let back = parse_effect(FILE, &written).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(effect_to_ron(&back), written);
    let config = scene.config(IpsConfig {
        seed: 3,
        ..IpsConfig::thesis()
    });
    if let Err(e) = config.validate() {
        return refused(format!("{FILE}: {e}"));
    }
    let mut app = app_with(config);
    if let Err(e) = scene.try_spawn_in(app.world_mut()) {
        return refused(format!("{FILE}: {e}"));
    }
    tick(&mut app, 60);
    let (mut out, mut scratch) = (ExtractedParticles::default(), DrawOrderScratch::default());
    extract_particles_from(app.world_mut(), &mut out, &mut scratch);
    let world = app.world();
    let registry = world.resource::<ParticleSystemRegistry>();
    let mut alive = 0;
    for entry in registry.entries() {
        let pool = world.get::<ParticlePool>(entry.entity).unwrap();
        let c = pool.counters();
        prop_assert_eq!(
            c.spawned,
            pool.len() as u64 + c.died_total(),
            "the accounting of '{}' does not balance",
            entry.name
        );
        alive += pool.len();
    }
    prop_assert_eq!(out.instances.len(), alive, "every live particle extracted");
    prop_assert!(out.instances.iter().all(|i| i.position[0].is_finite()));
    all_finite(app.world_mut())?;
    // Every particle as the vertex shader draws it, from the table's records: finite.
    for i in 0..alive {
        let d = out.drawn(i).expect("every live particle is drawn");
        let c = d.color;
        let finite = [d.size, d.angle, c.red, c.green, c.blue, c.alpha];
        prop_assert!(finite.iter().all(|v| v.is_finite()), "particle {i}: {d:?}");
    }
    Ok(Outcome::Ran)
}

/// Every live particle's position and velocity and every field's value are finite.
fn all_finite(world: &mut World) -> Result<(), TestCaseError> {
    let registry = world.resource::<ParticleSystemRegistry>();
    for entry in registry.entries() {
        let pool = world.get::<ParticlePool>(entry.entity).unwrap();
        let moving = pool.positions().iter().chain(pool.velocities());
        prop_assert!(
            moving.clone().all(|v| v.is_finite()),
            "'{}' has a particle that is not finite",
            entry.name
        );
    }
    if let Some(fields) = world.get_resource::<bevy_ips::fields::Fields>() {
        for f in fields.iter() {
            prop_assert!(
                f.values().iter().all(|v| v.is_finite()),
                "field '{}' has a value that is not finite",
                f.name()
            );
        }
    }
    Ok(())
}

/// Reloads `text` over a running effect of the file `original`: refused (the loader's error,
/// or the apply's) with the world exactly as it was, or applied, and then it runs on finite.
fn reload_case(original: &str, text: &str) -> Result<Reload, TestCaseError> {
    use bevy::time::TimeUpdateStrategy;
    use bevy_ips::effects::{EffectState, EffectStats, IpsEffectAsset};
    let base = parse_effect(FILE, original).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let Ok(new) = parse_effect(FILE, text) else {
        // The loader refuses it: the running asset is never touched.
        return Ok(Reload::NotRead);
    };
    let config = base.config(IpsConfig {
        seed: 3,
        ..IpsConfig::thesis()
    });
    let mut app = asset_app(config, None);
    let (effect, handle) = spawn_added(&mut app, base);
    go(&mut app);
    tick(&mut app, 20);
    // The clock stops while the reload is tried, so a refusal must change nothing at all.
    let stop = TimeUpdateStrategy::ManualDuration(core::time::Duration::ZERO);
    app.insert_resource(stop);
    app.update();
    let before = bevy_ips::sim::state_hash(app.world_mut());
    let applied = |app: &App| {
        let state = app.world().get::<EffectState>(effect);
        state.and_then(|s| s.applied()).map(effect_to_ron)
    };
    let (was, failures) = (
        applied(&app),
        app.world().resource::<EffectStats>().failures,
    );
    let _ = app
        .world_mut()
        .resource_mut::<Assets<IpsEffectAsset>>()
        .insert(handle.id(), IpsEffectAsset(new));
    for _ in 0..3 {
        app.update();
    }
    if app.world().resource::<EffectStats>().failures > failures {
        prop_assert_eq!(
            applied(&app),
            was,
            "a refused reload changed the applied file"
        );
        let after = bevy_ips::sim::state_hash(app.world_mut());
        prop_assert_eq!(after, before, "a refused reload changed the world");
        return Ok(Reload::Refused);
    }
    go(&mut app);
    tick(&mut app, 30);
    all_finite(app.world_mut())?;
    Ok(Reload::Applied)
}

/// What became of a reload.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reload {
    NotRead,
    Refused,
    Applied,
}

/// Cases a CI run tries (the environment variable `IPS_FUZZ_CASES` sets another number).
fn cases() -> u32 {
    std::env::var("IPS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

#[test]
fn mutated_effect_files_are_refused_in_one_line_or_run() {
    let files = shipped();
    let config = Config {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "proptest-regressions",
        ))),
        ..Config::default()
    };
    let mutation = (any::<u8>(), any::<usize>(), any::<usize>());
    let reload = prop::bool::weighted(0.25);
    let strategy = (
        0..files.len(),
        prop::collection::vec(mutation, 1..4),
        reload,
    );
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let reloads = std::sync::Mutex::new([0u32; 3]);
    proptest!(config, |((file, changes, reload) in strategy)| {
        let mut text = files[file].1.clone();
        for change in changes {
            text = mutate(&text, change);
        }
        if run_case(&text)? == Outcome::Ran {
            ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        if reload {
            let r = reload_case(&files[file].1, &text)?;
            reloads.lock().unwrap()[r as usize] += 1;
        }
    });
    let [not_read, refused, applied] = reloads.into_inner().unwrap();
    println!("reloads: {not_read} not read, {refused} refused by the apply, {applied} applied");
    assert!(
        applied > 0 && refused + applied > 0,
        "reloads reach the running effect"
    );
    // The mutations are not all refused: many cases reach the simulation and the renderer.
    let ran = ran.into_inner();
    println!("{} cases: {ran} ran, the rest were refused", cases());
    assert!(
        ran as u32 >= cases() / 10,
        "only {ran} of {} cases ran",
        cases()
    );
}

#[test]
fn the_mutator_makes_what_it_says() {
    let text = "(a: [1, 2, 3], b: \"x\", c: Die)";
    assert_eq!(
        mutate(text, (0, 1, 2)),
        "(a: [1, NaN, 3], b: \"x\", c: Die)"
    );
    assert_eq!(mutate(text, (2, 0, 0)), "(a: [], b: \"x\", c: Die)");
    assert_eq!(
        mutate(text, (3, 0, 1)),
        "(a: [1, 2, 3, 2, 2], b: \"x\", c: Die)"
    );
    assert_eq!(mutate(text, (5, 1, 0)), "(a: [1, 2, 3],  c: Die)");
    assert_eq!(
        mutate(text, (6, 2, 0)),
        "(a: [1, 2, 3], b: \"x\", c: Die, c: Die)"
    );
    assert_eq!(mutate(text, (8, 5, 0)), "(a: [");
    // Every shipped file is accepted as it is.
    for (name, text) in shipped() {
        assert_eq!(run_case(&text).unwrap(), Outcome::Ran, "{name}");
    }
}

/// The text of the shipped file `name`.
fn shipped_text(name: &str) -> String {
    shipped().into_iter().find(|(n, _)| n == name).unwrap().1
}

/// Cases of the kinds that got through before they were checked, kept as plain tests: each must
/// be refused (a curve that panicked in the renderer, a kernel that reached out of the grid, a
/// wrap seam no method detects across), or run (a drag that made velocities grow without bound,
/// a full pool replacing its oldest at a high rate).
#[test]
fn found_cases_are_refused_or_run() {
    let fire = shipped_text("fire.ips.ron");
    let snow = shipped_text("fire_and_snow.ips.ron");
    let rain = shipped_text("fire_and_rain.ips.ron");
    let curve = |c: &str| fire.replacen("size_over_life: None", &format!("size_over_life: {c}"), 1);
    // Each with the field its error must name.
    let refused = [
        (curve("Some(((times: [], samples: [])))"), "SizeOverLife"),
        // One pair of brackets short: refused where the stops should start.
        (curve("Some((times: [], samples: []))"), "UnevenCore"),
        (
            curve("Some(((times: [0.0, NaN], samples: [1.0, 2.0])))"),
            "SizeOverLife",
        ),
        (
            curve("Some(((times: [0.0, 1.0], samples: [1.0])))"),
            "SizeOverLife",
        ),
        (
            curve("Some(((times: [1.0, 0.0], samples: [1.0, 2.0])))"),
            "SizeOverLife",
        ),
        (
            curve("Some(((times: [0.0, 2.0], samples: [1.0, 2.0])))"),
            "SizeOverLife",
        ),
        (
            snow.replacen("offset: (0, 0)", "offset: (2147483647, 0)", 1),
            "KernelTap::offset",
        ),
        (rain.replacen("edge: Die", "edge: Wrap", 1), "Wrap"),
    ];
    for (text, field) in &refused {
        assert_ne!(text, &fire);
        let error = parse_effect(FILE, text).unwrap_err().to_string();
        assert!(error.contains(field), "{error}");
        assert_eq!(run_case(text).unwrap(), Outcome::Refused, "{text}");
    }
    let ran = [
        fire.replacen("young: (2.0, 0.0)", "young: (1e30, 1e30)", 1),
        fire.replacen("overflow: DropNew", "overflow: ReplaceOldest", 1)
            .replacen("rate: 400.0", "rate: 1e6", 1),
    ];
    for text in &ran {
        assert_ne!(text, &fire);
        assert_eq!(run_case(text).unwrap(), Outcome::Ran, "{text}");
    }
}
