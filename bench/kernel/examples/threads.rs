//! Thread scaling of the clutch summary sweep without Python.
//!
//! `cargo run --release --manifest-path bench/kernel/Cargo.toml --example threads -- MODE N [POINTS] [REPEAT]`
//! (POINTS: grid size, default 300,000; REPEAT: calls or rounds, default 9; N: threads,
//! used by `rayon` and `split` only). MODE:
//! - `rayon`: median points/s of `sweep::run_summary` on a rayon pool of N threads.
//! - `split`: the same chunks on N plain `std::thread`s, each a fixed share into its own
//!   reused buffers (no rayon, no allocation per chunk).
//! - `pair`: rounds of split and rayon on 1 and 2 threads back to back; medians and the
//!   median of the per-round 2/1 ratios.
//! - `ceiling`: rounds of a register-only multiply-add loop on 1 and 2 threads, then the
//!   sweep: the sweep's 2/1 ratio next to that of work that touches no memory.
//! - `cores`: rounds of (one thread pinned to CPU 0, one pinned to CPU 1, two threads), for
//!   the loop and for the sweep: two-thread rate / (CPU 0 rate + CPU 1 rate), 1 for
//!   perfect scaling even when one vCPU runs slower than the other at the time.
//!
//! Environment: `EEKRS_EXAMPLE_PATH` = `avx2` | `avx512` | `portable` pins the solver path
//! (`clutch_roots_on`) of `split`, `ceiling` and `cores`; `EEKRS_EXAMPLE_PIN2` pins the
//! two-thread pool of `cores` one thread per CPU; `EEKRS_EXAMPLE_CHAINS=64` makes the loop
//! port-bound (64 chains) instead of latency-bound (8); `EEKRS_EXAMPLE_TRACE` prints every
//! call's rate in `rayon` and `split`.

use eekrs::kernel::eig::batch::Path;
use eekrs::kernel::params::ClutchParams;
use eekrs::kernel::params::NPARAM;
use eekrs::kernel::solve::{clutch_roots_many, clutch_roots_on};
use eekrs::kernel::summary::{summarize_chunk, SummaryColumns};
use eekrs::kernel::sweep::{run_summary, Axis, ClutchModel, Grid, PointSource, CHUNK};
use rayon::prelude::*;
use std::time::Instant;

fn base() -> Vec<f64> {
    ClutchParams {
        mu: 0.35,
        k_f: 33.1e6,
        k_c: 27.7e6,
        gamma: 0.9,
        r_i: 0.0733,
        r_o: 0.1295,
        l: 0.00585,
        rho: 7300.0,
        i_x: None,
        i_y: None,
        m_f: None,
        r: None,
        alpha: 0.0,
        beta: 0.0,
    }
    .to_array()
    .to_vec()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map_or("rayon", String::as_str).to_string();
    let threads: usize = args.get(2).map_or(1, |s| s.parse().unwrap());
    let points: usize = args.get(3).map_or(300_000, |s| s.parse().unwrap());
    let repeat: usize = args.get(4).map_or(9, |s| s.parse().unwrap());

    let b = base();
    let n_kf = 300;
    let n_mu = points / n_kf;
    let mu: Vec<f64> = (0..n_mu)
        .map(|i| 0.8 * i as f64 / (n_mu - 1) as f64)
        .collect();
    let kf: Vec<f64> = (0..n_kf)
        .map(|j| 1e7 * 10f64.powf(j as f64 / (n_kf - 1) as f64))
        .collect();
    let grid = Grid::new(
        &b,
        vec![
            Axis {
                slot: 0,
                values: &mu,
            },
            Axis {
                slot: 1,
                values: &kf,
            },
        ],
    )
    .unwrap();
    let n = grid.len() as usize;
    let (mut smax, mut fmax, mut disc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut unst, mut ok) = (vec![false; n], vec![false; n]);

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    if mode == "cores" {
        return cores(
            &grid,
            repeat,
            (&mut smax, &mut fmax, &mut unst, &mut disc, &mut ok),
        );
    }
    if mode == "ceiling" {
        return ceiling(
            &grid,
            repeat,
            (&mut smax, &mut fmax, &mut unst, &mut disc, &mut ok),
        );
    }
    if mode == "pair" {
        return pair(
            &grid,
            repeat,
            (&mut smax, &mut fmax, &mut unst, &mut disc, &mut ok),
        );
    }
    let mut once = || match mode.as_str() {
        "rayon" => pool.install(|| {
            run_summary(
                &ClutchModel,
                &grid,
                0,
                SummaryColumns {
                    sigma_max: &mut smax,
                    f_hz_at_max: &mut fmax,
                    unstable: &mut unst,
                    pair_disc: &mut disc,
                },
                &mut ok,
            )
            .unwrap()
        }),
        "split" => split(
            &grid, threads, &mut smax, &mut fmax, &mut unst, &mut disc, &mut ok,
        ),
        other => panic!("mode {other}: rayon or split"),
    };
    once();
    let mut rates = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let t = Instant::now();
        once();
        rates.push(n as f64 / t.elapsed().as_secs_f64());
    }
    if std::env::var_os("EEKRS_EXAMPLE_TRACE").is_some() {
        let all: Vec<String> = rates.iter().map(|r| format!("{:.0}", r / 1e3)).collect();
        println!("each call [k points/s]: {}", all.join(" "));
    }
    println!(
        "{mode} threads={threads} points={n} median={:.0} k points/s",
        median(rates) / 1e3
    );
}

type Out<'a> = (
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [bool],
    &'a mut [f64],
    &'a mut [bool],
);

/// Rounds of one-thread split, two-thread split, one-thread rayon, two-thread rayon, back to
/// back, so that a slow spell of the machine hits both sides of a ratio; prints the median
/// rate of each and the median of the per-round ratios.
fn pair(grid: &Grid<'_>, rounds: usize, out: Out<'_>) {
    let (smax, fmax, unst, disc, ok) = out;
    let n = ok.len() as f64;
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        })
        .collect();
    let mut rates = vec![Vec::new(); 4];
    for r in 0..=rounds {
        for (k, rate) in rates.iter_mut().enumerate() {
            let t = Instant::now();
            if k < 2 {
                split(grid, k + 1, smax, fmax, unst, disc, ok);
            } else {
                pools[k - 2].install(|| {
                    run_summary(
                        &ClutchModel,
                        grid,
                        0,
                        SummaryColumns {
                            sigma_max: smax,
                            f_hz_at_max: fmax,
                            unstable: unst,
                            pair_disc: disc,
                        },
                        ok,
                    )
                    .unwrap()
                });
            }
            if r > 0 {
                rate.push(n / t.elapsed().as_secs_f64());
            }
        }
    }
    let ratio =
        |a: usize, b: usize| median(rates[b].iter().zip(&rates[a]).map(|(x, y)| x / y).collect());
    println!(
        "pair rounds={rounds}: split 1T {:.0}k 2T {:.0}k (paired {:.3}x), rayon 1T {:.0}k 2T {:.0}k (paired {:.3}x)",
        median(rates[0].clone()) / 1e3,
        median(rates[1].clone()) / 1e3,
        ratio(0, 1),
        median(rates[2].clone()) / 1e3,
        median(rates[3].clone()) / 1e3,
        ratio(2, 3),
    );
}

/// `tasks` independent register-only multiply-add chains on the current rayon pool: work
/// that touches no memory, so its two-thread speed-up is the most this machine's two vCPUs
/// give any compute-bound code at that moment.
fn spin(tasks: usize, iters: usize) -> f64 {
    // 8 chains: latency-bound, half the FP ports busy; 64 (EEKRS_EXAMPLE_CHAINS=64, the
    // same flops over 8x fewer iterations): port-bound, like the eigen solver
    let wide = std::env::var("EEKRS_EXAMPLE_CHAINS").is_ok_and(|v| v == "64");
    (0..tasks)
        .into_par_iter()
        .map(|t| {
            if wide {
                chains::<64>(t, iters / 8)
            } else {
                chains::<8>(t, iters)
            }
        })
        .sum()
}

fn chains<const C: usize>(t: usize, iters: usize) -> f64 {
    let mut acc = [1.0f64 + t as f64 * 1e-9; C];
    let (m, c) = (
        std::hint::black_box(0.999_999_9),
        std::hint::black_box(1e-7),
    );
    for _ in 0..iters {
        for a in &mut acc {
            *a = *a * m + c;
        }
    }
    acc.iter().sum::<f64>()
}

/// Rounds of (spin on 1 thread, spin on 2, the summary sweep on 1, on 2), back to back:
/// the sweep's per-round two-thread speed-up next to the machine's, and their ratio. With
/// A pool of one thread pinned to CPU `cpu`, or (`None`) of two, thread `i` on CPU `i`.
fn pinned_pool(cpu: Option<usize>) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(if cpu.is_some() { 1 } else { 2 })
        .start_handler(move |i| unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu.unwrap_or(i), &mut set);
            assert_eq!(
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set),
                0
            );
        })
        .build()
        .unwrap()
}

/// Rounds of (spin on CPU 0 alone, on CPU 1 alone, on both; the summary sweep the same
/// three ways): each work's two-thread rate over the sum of its two one-CPU rates, which
/// is 1 for perfect scaling even when one vCPU runs slower than the other.
/// `EEKRS_EXAMPLE_PIN2` pins the two-thread pool's threads too, one per CPU.
fn cores(grid: &Grid<'_>, rounds: usize, out: Out<'_>) {
    let (smax, fmax, unst, disc, ok) = out;
    let pinned2 = std::env::var_os("EEKRS_EXAMPLE_PIN2").is_some();
    let pools = [
        pinned_pool(Some(0)),
        pinned_pool(Some(1)),
        if pinned2 {
            pinned_pool(None)
        } else {
            rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap()
        },
    ];
    let mut t = vec![Vec::new(); 6];
    for r in 0..=rounds {
        for (k, times) in t.iter_mut().enumerate() {
            let pool = &pools[k % 3];
            let t0 = Instant::now();
            if k < 3 {
                std::hint::black_box(pool.install(|| spin(64, 2_000_000)));
            } else {
                pool.install(|| sweep_here(grid, smax, fmax, unst, disc, ok));
            }
            if r > 0 {
                times.push(t0.elapsed().as_secs_f64());
            }
        }
    }
    // rate ~ 1 / time: efficiency = (1/t2) / (1/t0 + 1/t1)
    let eff = |b: usize| -> Vec<f64> {
        (0..rounds)
            .map(|i| (1.0 / t[b + 2][i]) / (1.0 / t[b][i] + 1.0 / t[b + 1][i]))
            .collect()
    };
    let asym = |b: usize| -> Vec<f64> { (0..rounds).map(|i| t[b][i] / t[b + 1][i]).collect() };
    println!(
        "cores rounds={rounds}: spin 2T/(cpu0+cpu1) {:.3}, sweep 2T/(cpu0+cpu1) {:.3}; sweep cpu1/cpu0 rate {:.2} (range {:.2}-{:.2})",
        median(eff(0)),
        median(eff(3)),
        median(asym(3)),
        asym(3).iter().cloned().fold(f64::INFINITY, f64::min),
        asym(3).iter().cloned().fold(0.0, f64::max),
    );
}

/// `EEKRS_EXAMPLE_PATH` set, the sweep is `split` on that solver path.
fn ceiling(grid: &Grid<'_>, rounds: usize, out: Out<'_>) {
    let (smax, fmax, unst, disc, ok) = out;
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        })
        .collect();
    // ~ the time of one one-thread sweep of the grid
    let (tasks, iters) = (64, 2_000_000);
    let mut t = vec![Vec::new(); 4];
    for r in 0..=rounds {
        for (k, times) in t.iter_mut().enumerate() {
            let pool = &pools[k % 2];
            let t0 = Instant::now();
            if k < 2 {
                std::hint::black_box(pool.install(|| spin(tasks, iters)));
            } else if pinned().is_some() {
                split(grid, k - 1, smax, fmax, unst, disc, ok);
            } else {
                pool.install(|| {
                    run_summary(
                        &ClutchModel,
                        grid,
                        0,
                        SummaryColumns {
                            sigma_max: smax,
                            f_hz_at_max: fmax,
                            unstable: unst,
                            pair_disc: disc,
                        },
                        ok,
                    )
                    .unwrap()
                });
            }
            if r > 0 {
                times.push(t0.elapsed().as_secs_f64());
            }
        }
    }
    let up =
        |a: usize, b: usize| -> Vec<f64> { t[a].iter().zip(&t[b]).map(|(x, y)| x / y).collect() };
    let (spin_up, sweep_up) = (up(0, 1), up(2, 3));
    let rel: Vec<f64> = sweep_up.iter().zip(&spin_up).map(|(a, b)| a / b).collect();
    println!(
        "ceiling rounds={rounds}: spin 2T/1T {:.3}x, sweep 2T/1T {:.3}x, sweep/spin {:.3} (spin 1T {:.0} ms, sweep 1T {:.0} ms)",
        median(spin_up),
        median(sweep_up),
        median(rel),
        median(t[0].clone()) * 1e3,
        median(t[2].clone()) * 1e3,
    );
}

/// The summary sweep on the current pool: `run_summary` as sweeps run it, or with
/// `EEKRS_EXAMPLE_PATH` set, in the same chunks on that solver path (`clutch_roots_on`).
fn sweep_here(
    grid: &Grid<'_>,
    smax: &mut [f64],
    fmax: &mut [f64],
    unst: &mut [bool],
    disc: &mut [f64],
    ok: &mut [bool],
) {
    let Some(path) = pinned() else {
        let cols = SummaryColumns {
            sigma_max: smax,
            f_hz_at_max: fmax,
            unstable: unst,
            pair_disc: disc,
        };
        return run_summary(&ClutchModel, grid, 0, cols, ok).unwrap();
    };
    smax.par_chunks_mut(CHUNK)
        .zip(fmax.par_chunks_mut(CHUNK))
        .zip(unst.par_chunks_mut(CHUNK))
        .zip(disc.par_chunks_mut(CHUNK))
        .zip(ok.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(c, ((((smax, fmax), unst), disc), ok))| {
            let k = ok.len();
            let mut ps = Vec::with_capacity(k * NPARAM);
            grid.fill_many((c * CHUNK) as u64, k, &mut ps);
            let cp: Vec<ClutchParams> = ps
                .chunks_exact(NPARAM)
                .map(|v| ClutchParams::from_array_unchecked(v.try_into().unwrap()))
                .collect();
            let (mut f, mut s) = (vec![0.0; k * 6], vec![0.0; k * 6]);
            clutch_roots_on(path, &cp, &mut f, &mut s, ok);
            let cols = SummaryColumns {
                sigma_max: smax,
                f_hz_at_max: fmax,
                unstable: unst,
                pair_disc: disc,
            };
            summarize_chunk(6, &f, &s, cols);
        });
}

/// `EEKRS_EXAMPLE_PATH` = `avx2`, `avx512` or `portable` pins the solver path of `split`
/// (through `clutch_roots_on`); unset, `split` uses the dispatch of sweeps.
fn pinned() -> Option<Path> {
    match std::env::var("EEKRS_EXAMPLE_PATH").ok()?.as_str() {
        "avx2" => Some(Path::Avx2),
        "avx512" => Some(Path::Avx512),
        "portable" => Some(Path::Portable),
        other => panic!("EEKRS_EXAMPLE_PATH={other}: avx2, avx512 or portable"),
    }
}

/// Thread `t` of `threads` takes chunks `t, t + threads, ...`; buffers are the thread's own.
fn split(
    grid: &Grid<'_>,
    threads: usize,
    smax: &mut [f64],
    fmax: &mut [f64],
    unst: &mut [bool],
    disc: &mut [f64],
    ok: &mut [bool],
) {
    let np = grid.base().len();
    let mut jobs: Vec<Vec<_>> = (0..threads).map(|_| Vec::new()).collect();
    let it = smax
        .chunks_mut(CHUNK)
        .zip(fmax.chunks_mut(CHUNK))
        .zip(unst.chunks_mut(CHUNK))
        .zip(disc.chunks_mut(CHUNK))
        .zip(ok.chunks_mut(CHUNK))
        .enumerate();
    for (c, job) in it {
        jobs[c % threads].push((c, job));
    }
    std::thread::scope(|sc| {
        for mine in jobs {
            sc.spawn(move || {
                let mut ps = Vec::with_capacity(CHUNK * np);
                let (mut f, mut s) = (vec![0.0; CHUNK * 6], vec![0.0; CHUNK * 6]);
                for (c, ((((smax, fmax), unst), disc), ok)) in mine {
                    let k = ok.len();
                    ps.clear();
                    grid.fill_many((c * CHUNK) as u64, k, &mut ps);
                    match pinned() {
                        None => clutch_roots_many(&ps, &mut f[..k * 6], &mut s[..k * 6], ok),
                        Some(path) => {
                            let cp: Vec<ClutchParams> = ps
                                .chunks_exact(NPARAM)
                                .map(|v| ClutchParams::from_array_unchecked(v.try_into().unwrap()))
                                .collect();
                            clutch_roots_on(path, &cp, &mut f[..k * 6], &mut s[..k * 6], ok);
                        }
                    }
                    summarize_chunk(
                        6,
                        &f[..k * 6],
                        &s[..k * 6],
                        SummaryColumns {
                            sigma_max: smax,
                            f_hz_at_max: fmax,
                            unstable: unst,
                            pair_disc: disc,
                        },
                    );
                }
            });
        }
    });
}
