//! Cost of the continuous plate per point (build + solve + report) by basis size, on one
//! thread, for a `mu` sweep of a plate G-like plate on the points cushion: undamped
//! (`n x n`), damped (plate and cushion loss factors, the physical presets' case: `2n`
//! first order) and spinning (damped, `omega = 100 rad/s`):
//!   cargo run --release --manifest-path bench/kernel/Cargo.toml --example plate
//! One case only (for callgrind), `KIND` = undamped | damped | spin:
//!   .../examples/plate N_RADIAL N_DIAM KIND [POINTS [REPEATS]]

use std::time::Instant;

use eekrs::kernel::plate::{PlateModel, PLATE_NPARAM};
use eekrs::kernel::sweep::Model;

const KINDS: [&str; 3] = ["undamped", "damped", "spin"];

fn point(mu: f64, kind: &str) -> Vec<f64> {
    let mut v = vec![0.0; PLATE_NPARAM];
    let vals = [
        mu,
        30e6,
        0.9,
        0.075,
        0.11,
        0.008,
        7200.0,
        1.1e11,
        0.26,
        f64::NAN,
        f64::NAN,
        f64::NAN,
    ];
    v[..12].copy_from_slice(&vals);
    v[13] = 1.0;
    if kind != "undamped" {
        v[17] = 5e-3;
        v[18] = 0.05;
    }
    if kind == "spin" {
        v[12] = 100.0;
    }
    v
}

/// Best of `reps` timings of one `roots_many` over `pts` points, ns per point.
fn ns_per_point(m: &PlateModel, kind: &str, pts: usize, reps: usize) -> f64 {
    let n = m.n();
    let ps: Vec<f64> = (0..pts)
        .flat_map(|i| point(0.6 * i as f64 / pts as f64, kind))
        .collect();
    let (mut f, mut s, mut ok) = (vec![0.0; pts * n], vec![0.0; pts * n], vec![false; pts]);
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        m.roots_many(&ps, &mut f, &mut s, &mut ok);
        best = best.min(t.elapsed().as_secs_f64());
        assert!(ok.iter().all(|&x| x), "a point did not converge");
    }
    best / pts as f64 * 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() >= 3 {
        let num = |i: usize, d: usize| args.get(i).map_or(d, |s| s.parse().expect("a count"));
        let (nr, nd, kind) = (num(0, 4), num(1, 3), args[2].as_str());
        assert!(KINDS.contains(&kind), "KIND is one of {KINDS:?}");
        let m = PlateModel::new(nd, nr, "points").expect("a valid basis");
        let t = ns_per_point(&m, kind, num(3, 64), num(4, 1));
        println!("{nr} x {nd} ({} DOF) {kind}: {t:.0} ns/point", m.n());
        return;
    }
    println!("| n_radial x n_diam | n_dof | undamped ns/pt | damped ns/pt | spinning ns/pt |");
    println!("|---|---:|---:|---:|---:|");
    for (nr, nd) in [(3, 2), (4, 3), (4, 5), (6, 5)] {
        let m = PlateModel::new(nd, nr, "points").expect("a valid basis");
        let t: Vec<f64> = KINDS
            .iter()
            .map(|k| ns_per_point(&m, k, 512, 3))
            .collect();
        println!(
            "| {nr} x {nd} | {} | {:.0} | {:.0} | {:.0} |",
            m.n(),
            t[0],
            t[1],
            t[2]
        );
    }
}
