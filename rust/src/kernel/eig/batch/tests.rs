//! Tests of the batched solver against the scalar one, nalgebra and adversarial cases.

use super::super::hqr::eigvals;
use super::super::hqr::tests::Rng;
use super::*;

type C = (f64, f64);

/// Greedy matching of two eigenvalue lists: the largest distance of matched pairs,
/// relative to the spectral radius of `a` (absolute when that is 0).
pub(super) fn disagreement(a: &[C], b: &[C]) -> f64 {
    let scale = a.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let mut best = (f64::INFINITY, 0);
        for (j, y) in b.iter().enumerate() {
            let d = (x.0 - y.0).hypot(x.1 - y.1);
            if !used[j] && d < best.0 {
                best = (d, j);
            }
        }
        used[best.1] = true;
        worst = worst.max(best.0);
    }
    if scale == 0.0 {
        worst
    } else {
        worst / scale
    }
}

static SCALAR_FAILED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn reference<const N: usize>(a: &[[f64; N]; N]) -> Vec<C> {
    let m = nalgebra::DMatrix::from_fn(N, N, |i, j| a[i][j]);
    m.complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect()
}

fn scalar<const N: usize>(a: &[[f64; N]; N]) -> Option<Vec<C>> {
    let mut b = *a;
    let (mut re, mut im) = ([0.0; N], [0.0; N]);
    eigvals(&mut b, &mut re, &mut im).ok()?;
    Some(re.iter().zip(im.iter()).map(|(&r, &i)| (r, i)).collect())
}

/// Every code path this CPU can run, the portable one first.
fn paths() -> Vec<Path> {
    [Path::Portable, Path::Avx2, Path::Avx512]
        .into_iter()
        .filter(|p| p.available())
        .collect()
}

/// Runs `mats` through the batch solver in groups of `L` on every available code path
/// and compares every lane with the scalar solver (and the paths with each other: AVX2
/// and AVX-512 run the same FMA arithmetic, so they must agree bit for bit). Returns the
/// worst disagreement with the scalar solver.
fn compare<const N: usize, const L: usize>(mats: &[[[f64; N]; N]], tol: f64) -> f64 {
    let mut worst = 0.0f64;
    for chunk in mats.chunks(L) {
        let mut a0 = [[[0.0; N]; N]; L];
        for (p, m) in chunk.iter().enumerate() {
            a0[p] = *m;
        }
        let runs: Vec<_> = paths()
            .into_iter()
            .map(|path| {
                let mut a = a0;
                let (mut re, mut im, mut ok) = ([[0.0; N]; L], [[0.0; N]; L], [false; L]);
                eigvals_batch_on(path, &mut a, &mut re, &mut im, &mut ok);
                // the SoA entry gives the same bits
                let mut h = SoaBatch::<N, L>::zeroed();
                for p in 0..L {
                    for i in 0..N {
                        for j in 0..N {
                            h.0[i][j][p] = a0[p][i][j];
                        }
                    }
                }
                let (mut re2, mut im2, mut ok2) = ([[0.0; N]; L], [[0.0; N]; L], [false; L]);
                eigvals_soa_on(path, &mut h, &mut re2, &mut im2, &mut ok2);
                let bits = |x: &[[f64; N]; L]| x.map(|r| r.map(f64::to_bits));
                assert_eq!(ok, ok2, "{path:?}: SoA entry");
                for p in 0..L {
                    if ok[p] {
                        assert_eq!(bits(&re)[p], bits(&re2)[p], "{path:?}: SoA entry");
                        assert_eq!(bits(&im)[p], bits(&im2)[p], "{path:?}: SoA entry");
                    }
                }
                (path, re, im, ok)
            })
            .collect();
        let (_, re2, im2, ok2) = runs[0];
        for &(path, re, im, ok) in &runs[1..] {
            assert_eq!(ok, ok2, "{path:?}");
            for p in 0..chunk.len() {
                if ok[p] {
                    let x: Vec<C> = (0..N).map(|k| (re[p][k], im[p][k])).collect();
                    let y: Vec<C> = (0..N).map(|k| (re2[p][k], im2[p][k])).collect();
                    let d = disagreement(&x, &y);
                    assert!(d <= tol, "{path:?} and portable paths differ by {d:e}");
                }
            }
        }
        if let [.., (_, re_a, im_a, _), (Path::Avx512, re_b, im_b, _)] = runs.as_slice() {
            let bits = |x: &[[f64; N]; L]| x.map(|r| r.map(f64::to_bits));
            assert_eq!(bits(re_a), bits(re_b), "AVX2 and AVX-512 differ");
            assert_eq!(bits(im_a), bits(im_b), "AVX2 and AVX-512 differ");
        }
        for &(path, re, im, ok) in &runs {
            for p in 0..chunk.len() {
                check_lane(&chunk[p], path, &re[p], &im[p], ok[p], tol, &mut worst);
            }
        }
    }
    worst
}

/// One lane of one path against the scalar solver (nalgebra where the scalar one fails).
fn check_lane<const N: usize>(
    a: &[[f64; N]; N],
    path: Path,
    re: &[f64; N],
    im: &[f64; N],
    ok: bool,
    tol: f64,
    worst: &mut f64,
) {
    let mut want = scalar(a);
    if want.is_none() && ok {
        // The scalar path gave up (its iteration budget; the overflow that once
        // failed it on entries of 1e34-1e45 is fixed): check against nalgebra.
        want = Some(reference(a));
        SCALAR_FAILED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    assert_eq!(ok, want.is_some(), "{path:?}: ok flag differs for {a:?}");
    if let Some(w) = want {
        let got: Vec<C> = (0..N).map(|k| (re[k], im[k])).collect();
        assert!(got.iter().all(|z| z.0.is_finite() && z.1.is_finite()));
        // conjugate pairs exact, as in the scalar path
        for k in 0..N {
            if im[k] > 0.0 {
                assert!(k + 1 < N && re[k + 1] == re[k] && im[k + 1] == -im[k]);
            }
        }
        let d = disagreement(&w, &got);
        assert!(
            d <= tol,
            "{path:?}: disagreement {d:e} > {tol:e} for {a:?}\n{w:?}\n{got:?}"
        );
        *worst = worst.max(d);
    }
}

fn random<const N: usize>(r: &mut Rng, n: usize) -> Vec<[[f64; N]; N]> {
    (0..n).map(|_| r.mat()).collect()
}

/// Random similarity `S B S^-1` with `S` = random unit lower triangular (exact
/// inverse by substitution is not needed: we build `B S^-1` implicitly by
/// solving), so the spectrum of `B` is kept up to rounding.
fn similar<const N: usize>(r: &mut Rng, b: &[[f64; N]; N]) -> [[f64; N]; N] {
    // S = I + strictly lower random (entries 0.5 scale); S^-1 by forward substitution.
    let mut s = [[0.0; N]; N];
    for i in 0..N {
        s[i][i] = 1.0;
        for j in 0..i {
            s[i][j] = 0.5 * r.f();
        }
    }
    let mut si = [[0.0; N]; N];
    for c in 0..N {
        for i in 0..N {
            let mut x = if i == c { 1.0 } else { 0.0 };
            for j in 0..i {
                x -= s[i][j] * si[j][c];
            }
            si[i][c] = x;
        }
    }
    let mul = |x: &[[f64; N]; N], y: &[[f64; N]; N]| {
        let mut z = [[0.0; N]; N];
        for i in 0..N {
            for k in 0..N {
                for j in 0..N {
                    z[i][j] += x[i][k] * y[k][j];
                }
            }
        }
        z
    };
    mul(&mul(&s, b), &si)
}

fn adversarial<const N: usize>(r: &mut Rng) -> Vec<[[f64; N]; N]> {
    let mut v = Vec::new();
    for t in 0..400 {
        // Repeated roots: diagonal with few distinct values (+ some Jordan coupling).
        let mut b = [[0.0; N]; N];
        let vals = [r.f(), r.f()];
        for i in 0..N {
            b[i][i] = vals[i % 2];
            if t % 2 == 0 && i + 2 < N && i % 3 == 0 {
                b[i][i + 2] = 1.0; // same eigenvalue -> Jordan block
            }
        }
        v.push(similar(r, &b));
        // Near-coalescing conjugate pairs: [[a, b], [-c, a]] with b*c tiny.
        let mut b = [[0.0; N]; N];
        for k in 0..N / 2 {
            let a = r.f();
            let e = 10f64.powi(-(2 + (t % 14) as i32));
            let (bb, cc) = (r.f().abs() + 0.1, e * (r.f().abs() + 0.1));
            b[2 * k][2 * k] = a;
            b[2 * k + 1][2 * k + 1] = a;
            b[2 * k][2 * k + 1] = bb;
            b[2 * k + 1][2 * k] = if t % 3 == 0 { cc } else { -cc };
            if 2 * k + 2 < N {
                b[2 * k][2 * k + 2] = r.f();
            }
        }
        v.push(if t % 4 == 0 { b } else { similar(r, &b) });
        // Diagonal similarity scaled 1e-5..1e5 (eigenvalues unchanged).
        let a: [[f64; N]; N] = r.mat();
        let d: Vec<f64> = (0..N).map(|_| 10f64.powf(5.0 * r.f())).collect();
        let mut b = a;
        for i in 0..N {
            for j in 0..N {
                b[i][j] = a[i][j] * d[i] / d[j];
            }
        }
        v.push(b);
        // Sparse / structured: permutation-like, triangular, tiny and huge scales.
        let mut b = [[0.0; N]; N];
        for i in 0..N {
            b[(i + 1 + t % (N - 1)) % N][i] = 1.0;
        }
        v.push(b);
        let mut b: [[f64; N]; N] = r.mat();
        for i in 0..N {
            for j in 0..i {
                b[i][j] = 0.0;
            }
        }
        v.push(b);
        let mut b: [[f64; N]; N] = r.mat();
        let sc = 10f64.powi((t as i32 % 600) - 300);
        for row in b.iter_mut() {
            for x in row.iter_mut() {
                *x *= sc;
            }
        }
        v.push(b);
    }
    v
}

#[test]
fn agrees_with_scalar_random() {
    let mut r = Rng(0x5eed);
    let w6 = compare::<6, 4>(&random::<6>(&mut r, 4000), 1e-11);
    let w6b = compare::<6, 8>(&random::<6>(&mut r, 2000), 1e-11);
    let w6c = compare::<6, 2>(&random::<6>(&mut r, 1000), 1e-11);
    let w6d = compare::<6, 16>(&random::<6>(&mut r, 2000), 1e-11);
    let w12b = compare::<12, 16>(&random::<12>(&mut r, 1000), 1e-11);
    let w6e = compare::<6, 32>(&random::<6>(&mut r, 2000), 1e-11);
    let w12c = compare::<12, 32>(&random::<12>(&mut r, 640), 1e-11);
    let w12 = compare::<12, 4>(&random::<12>(&mut r, 2000), 1e-11);
    let w3 = compare::<3, 4>(&random::<3>(&mut r, 1000), 1e-11);
    let w1 = compare::<1, 4>(&random::<1>(&mut r, 100), 0.0);
    let w2 = compare::<2, 4>(&random::<2>(&mut r, 100), 0.0);
    println!("random: max rel disagreement N=6 {w6:e} {w6b:e} {w6c:e} {w6d:e} {w6e:e}, N=12 {w12:e} {w12b:e} {w12c:e}, N=3 {w3:e} {w1} {w2}; paths {:?}", paths());
}

#[test]
fn agrees_with_scalar_adversarial() {
    let mut r = Rng(0xad7e);
    // Defective / coalescing eigenvalues are only determined to ~eps^(1/k):
    // both solvers are backward stable, so they agree to that order.
    let w6 = compare::<6, 4>(&adversarial::<6>(&mut r), 1e-4);
    let w12 = compare::<12, 4>(&adversarial::<12>(&mut r), 1e-4);
    let w6b = compare::<6, 16>(&adversarial::<6>(&mut r), 1e-4);
    let w12b = compare::<12, 16>(&adversarial::<12>(&mut r), 1e-4);
    let w6c = compare::<6, 32>(&adversarial::<6>(&mut r), 1e-4);
    let w12c = compare::<12, 32>(&adversarial::<12>(&mut r), 1e-4);
    println!(
        "adversarial: max rel disagreement N=6 {w6:e} {w6b:e} {w6c:e}, N=12 {w12:e} {w12b:e} {w12c:e}; scalar failures checked against nalgebra: {}",
        SCALAR_FAILED.load(std::sync::atomic::Ordering::Relaxed)
    );
}

#[test]
fn diagonal_scaling_well_conditioned() {
    // Well-separated spectrum under diagonal similarity 1e-5..1e5: tight agreement.
    let mut r = Rng(77);
    let mut v: Vec<[[f64; 6]; 6]> = Vec::new();
    for _ in 0..2000 {
        let mut b = [[0.0; 6]; 6];
        for i in 0..6 {
            b[i][i] = (i as f64 + 1.0) * (1.0 + 0.1 * r.f());
            for j in i + 1..6 {
                b[i][j] = r.f();
            }
        }
        let a = similar(&mut r, &b);
        let d: Vec<f64> = (0..6).map(|_| 10f64.powf(5.0 * r.f())).collect();
        let mut c = a;
        for i in 0..6 {
            for j in 0..6 {
                c[i][j] = a[i][j] * d[i] / d[j];
            }
        }
        v.push(c);
    }
    let w = compare::<6, 4>(&v, 1e-10);
    println!("diag-scaled: max rel disagreement {w:e}");
}

#[test]
fn lanes_are_independent() {
    let mut r = Rng(99);
    let bad: [[[f64; 6]; 6]; 6] = {
        let mut nan = [[1.0; 6]; 6];
        nan[3][2] = f64::NAN;
        let mut inf = r.mat();
        inf[0][5] = f64::NEG_INFINITY;
        let mut huge: [[f64; 6]; 6] = r.mat();
        for x in huge.iter_mut().flatten() {
            *x *= f64::MAX;
        }
        let mut tiny: [[f64; 6]; 6] = r.mat();
        for x in tiny.iter_mut().flatten() {
            *x *= 1e-310;
        }
        let mut perm = [[0.0; 6]; 6];
        for i in 0..6 {
            perm[(i + 1) % 6][i] = 1.0;
        }
        [nan, inf, [[0.0; 6]; 6], huge, tiny, perm]
    };
    for _ in 0..300 {
        let m: [[f64; 6]; 6] = r.mat();
        let mut a = [[[0.0; 6]; 6]; 4];
        a[0] = m;
        let (mut re0, mut im0, mut ok0) = ([[0.0; 6]; 4], [[0.0; 6]; 4], [false; 4]);
        eigvals_batch(&mut a.clone(), &mut re0, &mut im0, &mut ok0);
        assert!(ok0[0]);
        for q in 0..bad.len() {
            let mut b = [
                m,
                bad[q],
                bad[(q + 1) % bad.len()],
                bad[(q + 2) % bad.len()],
            ];
            let (mut re, mut im, mut ok) = ([[0.0; 6]; 4], [[0.0; 6]; 4], [false; 4]);
            eigvals_batch(&mut b, &mut re, &mut im, &mut ok);
            assert!(ok[0]);
            assert_eq!(re[0], re0[0], "lane 0 must not depend on its neighbours");
            assert_eq!(im[0], im0[0]);
            for p in 1..4 {
                let want = scalar(&bad[(q + p - 1) % bad.len()]);
                assert_eq!(ok[p], want.is_some());
            }
        }
    }
    // zero lane gives zeros, NaN lane reports failure
    let mut b = [bad[2], bad[0]];
    let (mut re, mut im, mut ok) = ([[9.0; 6]; 2], [[9.0; 6]; 2], [false; 2]);
    eigvals_batch(&mut b, &mut re, &mut im, &mut ok);
    assert_eq!(ok, [true, false]);
    assert_eq!((re[0], im[0]), ([0.0; 6], [0.0; 6]));
}

mod prop {
    use super::super::super::hqr::tests::prop::scaled_entry;
    use super::super::*;
    use proptest::prelude::*;

    /// The scalar solver's entries ([`scaled_entry`]), NaN and any bit pattern.
    fn entry() -> impl Strategy<Value = f64> {
        prop_oneof![
            7 => scaled_entry(),
            1 => Just(f64::NAN),
            1 => proptest::num::f64::ANY,
        ]
    }

    fn run<const N: usize>(v: &[f64]) {
        let mut a = [[[0.0; N]; N]; 4];
        for p in 0..4 {
            for i in 0..N {
                for j in 0..N {
                    a[p][i][j] = v[(p * N + i) * N + j];
                }
            }
        }
        let (mut re, mut im, mut ok) = ([[0.0; N]; 4], [[0.0; N]; 4], [false; 4]);
        eigvals_batch(&mut a, &mut re, &mut im, &mut ok);
        for p in 0..4 {
            if ok[p] {
                assert!(re[p].iter().chain(im[p].iter()).all(|x| x.is_finite()));
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn never_panics_6(v in proptest::collection::vec(entry(), 4 * 36)) { run::<6>(&v); }
        #[test]
        fn never_panics_12(v in proptest::collection::vec(entry(), 4 * 144)) { run::<12>(&v); }
    }
}

#[test]
fn budget_bounds_every_lane() {
    // Cyclic permutations (need exceptional shifts) next to easy lanes.
    let mut c = [[0.0; 12]; 12];
    for i in 0..12 {
        c[(i + 1) % 12][i] = 1.0;
    }
    let mut r = Rng(5);
    let mats = [c, r.mat(), c, r.mat(), r.mat(), c, c, c];
    compare::<12, 4>(&mats, 1e-12);
}
