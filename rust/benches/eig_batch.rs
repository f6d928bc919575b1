//! Throughput of eigenvalues-only solves: scalar `hqr::eigvals` vs `batch::eigvals_batch`.
//! Prints the median (over repetitions) ns per matrix. `cargo bench --bench eig_batch`.
use eekrs::kernel::eig::batch::{eigvals_batch, eigvals_batch_portable};
use eekrs::kernel::eig::hqr::eigvals;
use std::hint::black_box;
use std::time::Instant;

struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

const POOL: usize = 2048;
const REPS: usize = 31;

fn pool<const N: usize>(seed: u64) -> Vec<[[f64; N]; N]> {
    let mut r = Rng(seed);
    (0..POOL)
        .map(|_| {
            let mut a = [[0.0; N]; N];
            for row in a.iter_mut() {
                for x in row.iter_mut() {
                    *x = r.f();
                }
            }
            a
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn time(mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..REPS)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_nanos() as f64 / POOL as f64
            })
            .collect(),
    )
}

fn scalar<const N: usize>(mats: &[[[f64; N]; N]]) -> f64 {
    time(|| {
        for m in mats {
            let mut a = *m;
            let (mut re, mut im) = ([0.0; N], [0.0; N]);
            let r = eigvals(&mut a, &mut re, &mut im).is_ok();
            black_box((r, &re, &im));
        }
    })
}

fn batch<const N: usize, const L: usize>(mats: &[[[f64; N]; N]], portable: bool) -> f64 {
    time(|| {
        for c in mats.chunks_exact(L) {
            let mut a: [[[f64; N]; N]; L] = c.try_into().unwrap();
            let (mut re, mut im, mut ok) = ([[0.0; N]; L], [[0.0; N]; L], [false; L]);
            if portable {
                eigvals_batch_portable(&mut a, &mut re, &mut im, &mut ok);
            } else {
                eigvals_batch(&mut a, &mut re, &mut im, &mut ok);
            }
            black_box((&re, &im, &ok));
        }
    })
}

fn run<const N: usize>() {
    let mats = pool::<N>(0x1234_5678 + N as u64);
    let s = scalar(&mats);
    println!("N={N:2} scalar eigvals          {s:8.1} ns/matrix");
    for (name, t) in [
        ("batch L=2", batch::<N, 2>(&mats, false)),
        ("batch L=4", batch::<N, 4>(&mats, false)),
        ("batch L=8", batch::<N, 8>(&mats, false)),
        ("batch L=16", batch::<N, 16>(&mats, false)),
        ("batch L=4 portable", batch::<N, 4>(&mats, true)),
        ("batch L=8 portable", batch::<N, 8>(&mats, true)),
    ] {
        println!(
            "N={N:2} {name:22} {t:8.1} ns/matrix   speed-up x{:.2}",
            s / t
        );
    }
}

fn main() {
    run::<6>();
    run::<12>();
}
