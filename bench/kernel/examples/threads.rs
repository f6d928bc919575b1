//! Thread scaling of the clutch summary sweep without Python: points per second of
//! `sweep::run_summary` on a rayon pool of N threads, and of N plain `std::thread`s that
//! each solve a fixed share of the chunks into their own reused buffers (no rayon, no
//! allocation per chunk). Run one process, or two side by side, to tell an in-process
//! loss from a machine one.
//!
//! `cargo run --release --manifest-path bench/kernel/Cargo.toml --example threads -- MODE N [POINTS] [REPEAT]`
//! with MODE `rayon` or `split` (median of REPEAT sweeps on N threads), or `pair` (N is
//! ignored; REPEAT rounds of 1 and 2 threads back to back, both ways, with the median of
//! the per-round ratios). POINTS defaults to 300,000, REPEAT to 9.

use eekrs::kernel::params::ClutchParams;
use eekrs::kernel::solve::clutch_roots_many;
use eekrs::kernel::summary::{summarize_chunk, SummaryColumns};
use eekrs::kernel::sweep::{run_summary, Axis, ClutchModel, Grid, PointSource, CHUNK};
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
                    clutch_roots_many(&ps, &mut f[..k * 6], &mut s[..k * 6], ok);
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
