//! What the bench measures: the cases, from the thesis's tables and beyond, filtered by the
//! command line.

use bevy_ips::config::THESIS_CELL_SIZE;
use bevy_ips::prelude::*;

use super::Args;

/// Soup sizes of tables 3.1/3.2, and beyond.
pub const SOUP_N: [usize; 8] = [100, 200, 500, 1000, 2000, 5000, 10000, 20000];
pub const SOUP_BEYOND: [usize; 2] = [100_000, 1_000_000];
/// Random-emission sizes of table 3.3.
pub const RANDOM_N: [usize; 6] = [100, 500, 1000, 2000, 5000, 10000];
/// Dense soups: the thesis world (no density scaling) with many particles per cell, and the
/// world scale of each size (1M in a world 3.16 times wider: about 4.4M contacts a tick).
pub const DENSE: [(usize, f32); 3] = [(10_000, 1.0), (100_000, 1.0), (1_000_000, 3.16)];
/// The dense soups' cells: the thesis's, and the particles' diameter.
pub const DENSE_CELLS: [f32; 2] = [THESIS_CELL_SIZE, 0.01];

#[derive(Clone, Debug)]
pub struct Case {
    pub scene: &'static str,
    pub systems: usize,
    pub n: usize,
    pub scale: f32,
    pub world_scale: f32,
    pub method: DetectionMethod,
    pub warmup: u64,
    pub steps: u64,
    /// The grid cell.
    pub cell: f32,
    /// A dense soup (not on the constant-density curve).
    pub dense: bool,
}

/// The soup world scale that keeps the thesis's density at N = 10000.
pub fn soup_world_scale(n: usize) -> f32 {
    if n > 20_000 {
        (n as f32 / 10_000.0).sqrt()
    } else {
        1.0
    }
}

/// A soup measurement at constant density.
pub fn soup_case(
    scene: &'static str,
    systems: usize,
    n: usize,
    method: DetectionMethod,
    steps: u64,
) -> Case {
    Case {
        scene,
        systems,
        n,
        scale: 1.0,
        world_scale: soup_world_scale(n),
        method,
        warmup: 2,
        steps,
        cell: THESIS_CELL_SIZE,
        dense: false,
    }
}

pub fn cases(a: &Args) -> Vec<Case> {
    let mut out = Vec::new();
    let all_methods = [
        DetectionMethod::Independent,
        DetectionMethod::Naive,
        DetectionMethod::Grid,
        DetectionMethod::Adaptive,
        DetectionMethod::Probabilistic,
    ];
    // Enough steps for a steady median on a noisy machine, within a second or so a case.
    let soup_steps = |n: usize| match n {
        1_000_000.. => 20,
        100_000.. => 60,
        _ => 30,
    };
    let (soup_n, random_n, scales): (Vec<usize>, Vec<usize>, Vec<f32>) = if a.quick {
        (vec![100, 1000, 5000], vec![1000], vec![1.0])
    } else {
        (
            SOUP_N.iter().chain(&SOUP_BEYOND).copied().collect(),
            RANDOM_N.to_vec(),
            vec![1.0, 10.0, 100.0],
        )
    };
    for systems in [2, 3] {
        let scene = if systems == 2 { "soup2" } else { "soup3" };
        for &n in &soup_n {
            if systems == 3 && n > 20_000 {
                continue;
            }
            for m in all_methods {
                let steps = if a.quick { 10 } else { soup_steps(n) };
                out.push(soup_case(scene, systems, n, m, steps));
            }
        }
    }
    for &n in &random_n {
        for m in all_methods {
            out.push(Case {
                scene: "random_emissions",
                systems: 2,
                n,
                scale: 1.0,
                world_scale: 1.0,
                method: m,
                warmup: if a.quick { 60 } else { 300 },
                steps: if a.quick { 60 } else { 300 },
                cell: THESIS_CELL_SIZE,
                dense: false,
            });
        }
    }
    for scene in ["fire_and_rain", "fire_and_snow"] {
        for &scale in &scales {
            for m in all_methods {
                out.push(Case {
                    scene,
                    systems: if scene == "fire_and_rain" { 2 } else { 4 },
                    n: 0,
                    scale,
                    world_scale: 1.0,
                    method: m,
                    warmup: if a.quick { 120 } else { 600 },
                    steps: if a.quick { 30 } else { 120 },
                    cell: THESIS_CELL_SIZE,
                    dense: false,
                });
            }
        }
    }
    if !a.quick {
        out.extend(dense_cases(&all_methods, &soup_steps));
    }
    out.retain(|c| {
        (!a.dense || c.dense)
            // A world scale asked for is for the constant-density cases; the dense soups are
            // dense only in their own worlds (unless `--dense` asks for them in this one).
            && (a.dense || a.world_scale.is_none() || !c.dense)
            && a.scene.as_ref().is_none_or(|s| s == c.scene)
            && a.method.is_none_or(|m| m == c.method)
            && a.n.is_none_or(|n| n == c.n || c.n == 0)
            && a.scale.is_none_or(|s| s == c.scale)
    });
    // A size asked for that the sweep does not have: measure it too.
    if let Some(n) = a.n
        && !out.iter().any(|c| c.n == n)
    {
        for systems in [2, 3] {
            let scene = if systems == 2 { "soup2" } else { "soup3" };
            if a.scene.as_ref().is_some_and(|s| s != scene) || (a.scene.is_none() && systems == 3) {
                continue;
            }
            for m in all_methods {
                if a.method.is_some_and(|x| x != m) {
                    continue;
                }
                out.push(soup_case(scene, systems, n, m, soup_steps(n)));
            }
        }
    }
    for c in &mut out {
        if let Some(s) = a.steps {
            c.steps = s;
        }
        if let Some(w) = a.world_scale {
            c.world_scale = w;
        }
        if let Some(cell) = a.cell {
            c.cell = cell;
        }
    }
    // `--cell` makes the dense cases of the two cells the same: keep one of each.
    let mut seen = Vec::new();
    out.retain(|c| {
        let key = format!("{c:?}");
        let new = !seen.contains(&key);
        seen.push(key);
        new
    });
    out
}

/// The dense soups, 2 and 3 systems, with each of [`DENSE_CELLS`].
fn dense_cases(methods: &[DetectionMethod], steps: &dyn Fn(usize) -> u64) -> Vec<Case> {
    let mut out = Vec::new();
    for systems in [2, 3] {
        let scene = if systems == 2 { "soup2" } else { "soup3" };
        for (n, world_scale) in DENSE {
            for cell in DENSE_CELLS {
                for &method in methods {
                    out.push(Case {
                        world_scale,
                        cell,
                        dense: true,
                        ..soup_case(scene, systems, n, method, steps(n))
                    });
                }
            }
        }
    }
    out
}
