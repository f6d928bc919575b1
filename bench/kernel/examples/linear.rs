//! Per-point cost of `LinearModel` eigenvalues: the batched solver at run-time size
//! (`eig::batch::DynBatch`, what `LinearModel` sweeps use) against the scalar solver
//! (`eig::hqr::eigvals_dyn`, what they used before; and the compile-time scalar / batched
//! instantiations where one exists), on the matrices of a friction-coupled chain.
//!
//! Models: `n` masses in a chain (masses 1..2, springs 1..2 to the ground and between
//! neighbours) with a circulatory (friction-like) coupling `mu (e_i e_{i+1}^T - e_{i+1} e_i^T)`
//! that makes `K` nonsymmetric, mass-normalised as `LinearModel` does for a diagonal `M`.
//! Undamped: the `n x n` `Kt`; damped (`--first-order` sizes): the `2n x 2n`
//! `[[0, I], [-Kt, -beta Kt_s]]`. `POINTS` points per size, `mu` swept over [0, 0.5].
//!
//! ```sh
//! cargo run --release --manifest-path bench/kernel/Cargo.toml --example linear [-- --dump DIR]
//! ```
//!
//! Prints ns per point (median of 5 runs, each over all points) for every available SIMD
//! path; `--dump DIR` also writes each size's matrices as raw little-endian f64
//! (`DIR/lm_<d>.f64`, `POINTS x d x d`, row-major) for the NumPy reference.

use std::hint::black_box;
use std::time::Instant;

use eekrs::kernel::eig::batch::{eigvals_dyn_on, eigvals_soa_on, DynBatch, Path, SoaBatch};
use eekrs::kernel::eig::hqr;
use eekrs::kernel::linear::LinearModel;
use eekrs::kernel::sweep::Model;
use eekrs_kernel_bench::Rng;

const POINTS: usize = 2048;
const RUNS: usize = 5;

/// `(M, K0, dK/dmu, Ks)` of the chain, row-major `n x n` (masses and springs in [1, 3)).
fn chain(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut r = Rng(seed);
    let mut m = vec![0.0; n * n];
    let mut k = vec![0.0; n * n];
    let mut dk = vec![0.0; n * n];
    for i in 0..n {
        m[i * n + i] = 2.0 + r.f();
        k[i * n + i] += 2.0 + r.f();
        if i + 1 < n {
            let s = 2.0 + r.f();
            k[i * n + i] += s;
            k[(i + 1) * n + i + 1] += s;
            k[i * n + i + 1] -= s;
            k[(i + 1) * n + i] -= s;
            dk[i * n + i + 1] += 1.0;
            dk[(i + 1) * n + i] -= 1.0;
        }
    }
    (m, k, dk)
}

/// The eigenproblem matrices of `POINTS` points (`mu` over [0, 0.5]), as `LinearModel`
/// builds them for a diagonal `M`.
fn matrices(n: usize, damped: bool) -> (usize, Vec<Vec<f64>>) {
    let (m, k, dk) = chain(n, 0x11 + n as u64);
    let s: Vec<f64> = (0..n).map(|i| 1.0 / m[i * n + i].sqrt()).collect();
    let beta = 1e-2;
    let d = if damped { 2 * n } else { n };
    let mats = (0..POINTS)
        .map(|q| {
            let mu = 0.5 * q as f64 / (POINTS - 1) as f64;
            let kt: Vec<f64> = (0..n * n)
                .map(|e| (k[e] + mu * dk[e]) * s[e / n] * s[e % n])
                .collect();
            if !damped {
                return kt;
            }
            let mut a = vec![0.0; d * d];
            for i in 0..n {
                a[i * d + n + i] = 1.0;
                for j in 0..n {
                    a[(n + i) * d + j] = -kt[i * n + j];
                    a[(n + i) * d + n + j] = -beta * k[i * n + j] * s[i] * s[j];
                }
            }
            a
        })
        .collect();
    (d, mats)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// ns per point of `f` (which solves all points), median of `RUNS`.
fn time(mut f: impl FnMut() -> usize) -> (f64, usize) {
    let mut bad = f();
    let mut t = Vec::new();
    for _ in 0..RUNS {
        let t0 = Instant::now();
        bad = black_box(f());
        t.push(t0.elapsed().as_secs_f64() * 1e9 / POINTS as f64);
    }
    (median(t), bad)
}

fn scalar_dyn(d: usize, mats: &[Vec<f64>]) -> usize {
    let (mut re, mut im, mut a) = (vec![0.0; d], vec![0.0; d], vec![0.0; d * d]);
    let mut bad = 0;
    for m in mats {
        a.copy_from_slice(m);
        bad += usize::from(hqr::eigvals_dyn(&mut a, d, &mut re, &mut im).is_err());
        black_box((&re, &im));
    }
    bad
}

fn scalar_const<const N: usize>(mats: &[Vec<f64>]) -> usize {
    let mut bad = 0;
    for m in mats {
        let mut a = [[0.0; N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            row.copy_from_slice(&m[i * N..(i + 1) * N]);
        }
        let (mut re, mut im) = ([0.0; N], [0.0; N]);
        bad += usize::from(hqr::eigvals(&mut a, &mut re, &mut im).is_err());
        black_box((&re, &im));
    }
    bad
}

fn batched_dyn<const L: usize>(path: Path, d: usize, mats: &[Vec<f64>]) -> usize {
    let mut h = DynBatch::<L>::zeroed(d);
    let mut re: [Vec<f64>; L] = std::array::from_fn(|_| Vec::new());
    let mut im: [Vec<f64>; L] = std::array::from_fn(|_| Vec::new());
    let mut bad = 0;
    for g in mats.chunks(L) {
        h.reset(d);
        for (p, m) in g.iter().enumerate() {
            h.set_lane(p, m);
        }
        let mut ok = [false; L];
        eigvals_dyn_on(path, &mut h, &mut re, &mut im, &mut ok);
        bad += ok[..g.len()].iter().filter(|&&x| !x).count();
        black_box((&re, &im));
    }
    bad
}

fn batched_const<const N: usize, const L: usize>(path: Path, mats: &[Vec<f64>]) -> usize {
    let mut bad = 0;
    for g in mats.chunks(L) {
        let mut h = SoaBatch::<N, L>::zeroed();
        for (p, m) in g.iter().enumerate() {
            h.set_lane(p, m);
        }
        let (mut re, mut im, mut ok) = ([[0.0; N]; L], [[0.0; N]; L], [false; L]);
        eigvals_soa_on(path, &mut h, &mut re, &mut im, &mut ok);
        bad += ok[..g.len()].iter().filter(|&&x| !x).count();
        black_box((&re, &im));
    }
    bad
}

/// The whole `LinearModel::roots_many` (assembly, Cholesky, congruence, solve, report).
fn model_roots(n: usize, damped: bool) -> (f64, usize) {
    let (m, k, dk) = chain(n, 0x11 + n as u64);
    let c = damped.then(|| k.iter().map(|x| 1e-2 * x).collect::<Vec<_>>());
    let Ok(lm) = LinearModel::new(n, m, k, c, vec![None], vec![Some(dk)], vec![None]) else {
        return (f64::NAN, POINTS);
    };
    let ps: Vec<f64> = (0..POINTS)
        .map(|q| 0.5 * q as f64 / (POINTS - 1) as f64)
        .collect();
    let (mut f, mut s, mut ok) = (
        vec![0.0; n * POINTS],
        vec![0.0; n * POINTS],
        vec![false; POINTS],
    );
    time(|| {
        lm.roots_many(&ps, &mut f, &mut s, &mut ok);
        ok.iter().filter(|&&x| !x).count()
    })
}

fn main() {
    let dump = std::env::args().skip_while(|a| a != "--dump").nth(1);
    let paths: Vec<Path> = [Path::Portable, Path::Avx2, Path::Avx512]
        .into_iter()
        .filter(|p| p.available())
        .collect();
    println!(
        "ns per point, median of {RUNS} runs over {POINTS} points (failed points in brackets); engine path: {}",
        eekrs::kernel::simd::simd_path()
    );
    let sizes = [
        (6, false),
        (12, false),
        (24, false),
        (40, false),
        (10, true),
        (20, true),
        (40, true),
    ];
    for (n, damped) in sizes {
        let (d, mats) = matrices(n, damped);
        if let Some(dir) = &dump {
            let bytes: Vec<u8> = mats
                .iter()
                .flatten()
                .flat_map(|x| x.to_le_bytes())
                .collect();
            let _ = std::fs::write(format!("{dir}/lm_{d}.f64"), bytes);
        }
        let kind = if damped { "first-order" } else { "undamped" };
        let mut row = format!("n = {n:2} {kind:11} d = {d:2}:");
        let (t, b) = time(|| scalar_dyn(d, &mats));
        row += &format!(" scalar_dyn {t:9.0} [{b}]");
        let konst = match d {
            6 => Some(time(|| scalar_const::<6>(&mats))),
            12 => Some(time(|| scalar_const::<12>(&mats))),
            24 => Some(time(|| scalar_const::<24>(&mats))),
            _ => None,
        };
        if let Some((t, b)) = konst {
            row += &format!(" scalar_const {t:9.0} [{b}]");
        }
        for &path in &paths {
            let name = path.name();
            let (t, b) = time(|| batched_dyn::<8>(path, d, &mats));
            row += &format!(" | {name}: dyn/L8 {t:8.0} [{b}]");
            let (t, b) = time(|| batched_dyn::<16>(path, d, &mats));
            row += &format!(" dyn/L16 {t:8.0} [{b}]");
            let konst = match d {
                6 => Some(time(|| batched_const::<6, 8>(path, &mats))),
                12 => Some(time(|| batched_const::<12, 8>(path, &mats))),
                24 => Some(time(|| batched_const::<24, 8>(path, &mats))),
                _ => None,
            };
            if let Some((t, b)) = konst {
                row += &format!(" const/L8 {t:8.0} [{b}]");
            }
        }
        let (t, b) = model_roots(n, damped);
        row += &format!(" | LinearModel.roots_many {t:8.0} [{b}]");
        println!("{row}");
    }
}
