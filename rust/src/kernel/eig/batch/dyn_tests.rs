//! Tests of the run-time-size batched solver ([`DynBatch`]): against the scalar oracle
//! `eig::hqr::eigvals_dyn` for n = 1..80 (random and badly scaled matrices), and bit for
//! bit against the compile-time instantiation of the same source.

use super::super::hqr::eigvals_dyn;
use super::super::hqr::tests::Rng;
use super::tests::disagreement;
use super::*;

const L: usize = 8;

fn paths() -> Vec<Path> {
    [Path::Portable, Path::Avx2, Path::Avx512]
        .into_iter()
        .filter(|p| p.available())
        .collect()
}

fn random(r: &mut Rng, n: usize) -> Vec<f64> {
    (0..n * n).map(|_| r.f()).collect()
}

/// `D A D^-1` with `D` spanning 1e-`dec`..1e`dec` (same eigenvalues as `A`).
fn badly_scaled(r: &mut Rng, n: usize, dec: f64) -> Vec<f64> {
    let a = random(r, n);
    let d: Vec<f64> = (0..n).map(|_| 10f64.powf(dec * r.f())).collect();
    (0..n * n).map(|k| a[k] * d[k / n] / d[k % n]).collect()
}

fn scalar(a: &[f64], n: usize) -> Option<Vec<(f64, f64)>> {
    let mut b = a.to_vec();
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    eigvals_dyn(&mut b, n, &mut re, &mut im).ok()?;
    Some(re.into_iter().zip(im).collect())
}

type Out = ([Vec<f64>; L], [Vec<f64>; L], [bool; L]);

fn solve(path: Path, n: usize, mats: &[Vec<f64>]) -> Out {
    let mut h = DynBatch::<L>::zeroed(n);
    for (p, m) in mats.iter().enumerate() {
        h.set_lane(p, m);
    }
    let mut re: [Vec<f64>; L] = Default::default();
    let mut im: [Vec<f64>; L] = Default::default();
    let mut ok = [false; L];
    eigvals_dyn_on(path, &mut h, &mut re, &mut im, &mut ok);
    (re, im, ok)
}

/// Every lane of every path against the scalar oracle; returns the worst disagreement.
fn check(n: usize, mats: &[Vec<f64>], tol: f64) -> f64 {
    let mut worst = 0.0f64;
    for path in paths() {
        let (re, im, ok) = solve(path, n, mats);
        for (p, m) in mats.iter().enumerate() {
            let want = scalar(m, n);
            assert_eq!(ok[p], want.is_some(), "{path:?} n = {n} lane {p}: ok flag");
            let Some(w) = want else { continue };
            let got: Vec<(f64, f64)> = re[p].iter().copied().zip(im[p].iter().copied()).collect();
            for k in 0..n {
                if im[p][k] > 0.0 {
                    assert!(k + 1 < n && re[p][k + 1] == re[p][k] && im[p][k + 1] == -im[p][k]);
                }
            }
            let d = disagreement(&w, &got);
            assert!(d <= tol, "{path:?} n = {n} lane {p}: {d:e} > {tol:e}");
            worst = worst.max(d);
        }
        // unused lanes are zero matrices: zero eigenvalues, converged
        for p in mats.len()..L {
            assert!(ok[p] && re[p].iter().chain(&im[p]).all(|&x| x == 0.0));
        }
    }
    worst
}

#[test]
fn agrees_with_scalar_oracle_for_every_size() {
    let mut r = Rng(0xd1a);
    let mut worst = (0.0f64, 0.0f64);
    for n in 1..=80 {
        let mats: Vec<Vec<f64>> = (0..L).map(|_| random(&mut r, n)).collect();
        worst.0 = worst.0.max(check(n, &mats, 1e-9));
        // a partial group, badly scaled (balancing must undo D)
        let mats: Vec<Vec<f64>> = (0..5).map(|_| badly_scaled(&mut r, n, 5.0)).collect();
        worst.1 = worst.1.max(check(n, &mats, 1e-9));
    }
    println!(
        "dyn vs scalar, n = 1..80: random {:e}, badly scaled {:e}",
        worst.0, worst.1
    );
}

/// `S B S^-1` with `S = I + 0.2 (strictly lower random)` (same spectrum up to rounding).
fn similar(r: &mut Rng, b: &[f64], n: usize) -> Vec<f64> {
    let mut s = vec![0.0; n * n];
    for i in 0..n {
        s[i * n + i] = 1.0;
        for j in 0..i {
            s[i * n + j] = 0.2 * r.f() / (n as f64).sqrt();
        }
    }
    // S^-1 column by column (forward substitution)
    let mut si = vec![0.0; n * n];
    for c in 0..n {
        for i in 0..n {
            let mut x = if i == c { 1.0 } else { 0.0 };
            for j in 0..i {
                x -= s[i * n + j] * si[j * n + c];
            }
            si[i * n + c] = x;
        }
    }
    let mul = |x: &[f64], y: &[f64]| {
        let mut z = vec![0.0; n * n];
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    z[i * n + j] += x[i * n + k] * y[k * n + j];
                }
            }
        }
        z
    };
    mul(&mul(&s, b), &si)
}

/// A well-conditioned spectrum hidden by a diagonal similarity spanning 1e-8..1e8: both
/// mixed by a similarity: both solvers balance it back, agree tightly and find the known
/// eigenvalues.
#[test]
fn badly_scaled_known_spectrum() {
    let mut r = Rng(0xbad);
    for n in [3, 10, 24, 40, 80] {
        let (mut mats, mut diags) = (Vec::new(), Vec::new());
        for _ in 0..L {
            let mut t = vec![0.0; n * n];
            let mut diag = Vec::new();
            for i in 0..n {
                t[i * n + i] = (i as f64 + 1.0) * (1.0 + 0.04 * r.f());
                diag.push(t[i * n + i]);
                for j in i + 1..n {
                    t[i * n + j] = 0.1 * r.f();
                }
            }
            let t = similar(&mut r, &t, n);
            let d: Vec<f64> = (0..n).map(|_| 10f64.powf(8.0 * r.f())).collect();
            mats.push((0..n * n).map(|k| t[k] * d[k / n] / d[k % n]).collect());
            diag.sort_by(f64::total_cmp);
            diags.push(diag);
        }
        let w = check(n, &mats, 1e-10);
        for path in paths() {
            let (re, im, ok) = solve(path, n, &mats);
            for p in 0..L {
                assert!(ok[p]);
                let mut got = re[p].clone();
                got.sort_by(f64::total_cmp);
                for (x, y) in got.iter().zip(&diags[p]) {
                    assert!(
                        (x - y).abs() < 1e-10 * n as f64,
                        "{path:?} n = {n}: {x} vs {y}"
                    );
                }
                assert!(im[p].iter().all(|&y| y.abs() < 1e-9 * n as f64));
            }
        }
        println!("known spectrum n = {n}: {w:e}");
    }
}

/// The run-time instantiation runs the compile-time one's operations: same bits.
#[test]
fn same_bits_as_const_instantiation() {
    fn case<const N: usize>(r: &mut Rng) {
        for round in 0..50 {
            let mats: Vec<Vec<f64>> = (0..L)
                .map(|p| {
                    if (round + p) % 3 == 0 {
                        badly_scaled(r, N, 6.0)
                    } else {
                        random(r, N)
                    }
                })
                .collect();
            for path in paths() {
                let (re, im, ok) = solve(path, N, &mats);
                let mut h = SoaBatch::<N, L>::zeroed();
                for (p, m) in mats.iter().enumerate() {
                    h.set_lane(p, m);
                }
                let (mut re2, mut im2, mut ok2) = ([[0.0; N]; L], [[0.0; N]; L], [false; L]);
                eigvals_soa_on(path, &mut h, &mut re2, &mut im2, &mut ok2);
                assert_eq!(ok, ok2);
                for p in 0..L {
                    for k in 0..N {
                        assert_eq!(re[p][k].to_bits(), re2[p][k].to_bits(), "{path:?} N={N}");
                        assert_eq!(im[p][k].to_bits(), im2[p][k].to_bits(), "{path:?} N={N}");
                    }
                }
            }
        }
    }
    let mut r = Rng(0xc0de);
    case::<1>(&mut r);
    case::<2>(&mut r);
    case::<6>(&mut r);
    case::<12>(&mut r);
    case::<24>(&mut r);
}

#[test]
fn bad_lanes_and_sizes() {
    let mut r = Rng(3);
    let n = 20;
    let good = random(&mut r, n);
    let mut nan = random(&mut r, n);
    nan[17] = f64::NAN;
    let mut inf = random(&mut r, n);
    inf[3] = f64::INFINITY;
    let huge: Vec<f64> = random(&mut r, n).iter().map(|x| x * 1e307).collect();
    for path in paths() {
        let alone = solve(path, n, std::slice::from_ref(&good));
        let mixed = solve(
            path,
            n,
            &[good.clone(), nan.clone(), inf.clone(), huge.clone()],
        );
        assert!(alone.2[0] && mixed.2[0] && !mixed.2[1] && !mixed.2[2] && mixed.2[3]);
        assert_eq!(
            alone.0[0], mixed.0[0],
            "a lane must not depend on its neighbours"
        );
        assert_eq!(alone.1[0], mixed.1[0]);
        assert!(mixed.0[3].iter().all(|x| x.is_finite()));
    }
    // n = 0: nothing to do; above DYN_MAX: every lane reported as failed.
    let mut h = DynBatch::<L>::zeroed(0);
    let (mut re, mut im): ([Vec<f64>; L], [Vec<f64>; L]) = Default::default();
    let mut ok = [false; L];
    eigvals_dyn_on(Path::Portable, &mut h, &mut re, &mut im, &mut ok);
    assert!(ok.iter().all(|&x| x));
    let mut h = DynBatch::<L>::zeroed(DYN_MAX + 1);
    eigvals_dyn_on(Path::Portable, &mut h, &mut re, &mut im, &mut ok);
    assert!(ok.iter().all(|&x| !x) && re[0].len() == DYN_MAX + 1);
}
