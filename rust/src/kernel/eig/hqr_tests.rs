//! Tests of the Francis QR solver against nalgebra, faer, closed forms and invariants.

use super::*;

/// xorshift64*: deterministic, dependency-free test data (also the batch tests').
pub(in crate::kernel::eig) struct Rng(pub u64);
impl Rng {
    fn u(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545F4914F6CDD1D)
    }
    /// uniform in [-1, 1)
    pub fn f(&mut self) -> f64 {
        (self.u() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn mat<const N: usize>(&mut self) -> [[f64; N]; N] {
        let mut a = [[0.0; N]; N];
        for row in a.iter_mut() {
            for x in row.iter_mut() {
                *x = self.f();
            }
        }
        a
    }
}

type C = (f64, f64);

fn ours<const N: usize>(a: &[[f64; N]; N]) -> Vec<C> {
    let mut b = *a;
    let (mut re, mut im) = ([0.0; N], [0.0; N]);
    eigvals(&mut b, &mut re, &mut im).expect("converged");
    re.iter().zip(im.iter()).map(|(&r, &i)| (r, i)).collect()
}

fn nalgebra_eigs<const N: usize>(a: &[[f64; N]; N]) -> Vec<C> {
    let m = nalgebra::DMatrix::<f64>::from_fn(N, N, |i, j| a[i][j]);
    m.complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect()
}

fn faer_eigs<const N: usize>(a: &[[f64; N]; N]) -> Vec<C> {
    let m = faer::Mat::<f64>::from_fn(N, N, |i, j| a[i][j]);
    m.eigenvalues()
        .expect("faer converged")
        .iter()
        .map(|z| (z.re, z.im))
        .collect()
}

/// Max distance after greedy nearest matching (each reference value takes the
/// closest unused computed value, references processed from the most isolated
/// first so clusters do not steal each other's partners).
fn match_err(x: &[C], y: &[C]) -> f64 {
    assert_eq!(x.len(), y.len());
    let n = x.len();
    let dist = |a: C, b: C| (a.0 - b.0).hypot(a.1 - b.1);
    let mut order: Vec<usize> = (0..n).collect();
    let iso = |k: usize| {
        y.iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, &b)| dist(y[k], b))
            .fold(f64::INFINITY, f64::min)
    };
    order.sort_by(|&a, &b| iso(b).total_cmp(&iso(a)));
    let mut used = vec![false; n];
    let mut worst = 0.0f64;
    for &k in &order {
        let (mut best, mut bi) = (f64::INFINITY, usize::MAX);
        for j in 0..n {
            if !used[j] && dist(x[j], y[k]) < best {
                best = dist(x[j], y[k]);
                bi = j;
            }
        }
        used[bi] = true;
        worst = worst.max(best);
    }
    worst
}

fn max_mod(x: &[C]) -> f64 {
    x.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max)
}

fn check_pairs(e: &[C]) {
    let mut k = 0;
    while k < e.len() {
        if e[k].1 != 0.0 {
            assert!(k + 1 < e.len(), "unpaired complex eigenvalue");
            assert_eq!(e[k].0.to_bits(), e[k + 1].0.to_bits(), "pair re differs");
            assert_eq!(e[k].1, -e[k + 1].1, "pair im not opposite");
            assert!(e[k].1 > 0.0);
            k += 2;
        } else {
            k += 1;
        }
    }
}

fn random_vs_refs<const N: usize>(count: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng(seed);
    let (mut wn, mut wf) = (0.0f64, 0.0f64);
    for _ in 0..count {
        let a: [[f64; N]; N] = rng.mat();
        let e = ours(&a);
        check_pairs(&e);
        let en = nalgebra_eigs(&a);
        let ef = faer_eigs(&a);
        let scale = max_mod(&ef);
        let rn = match_err(&e, &en) / scale;
        let rf = match_err(&e, &ef) / scale;
        // Skip the rare ill-conditioned draws where the references disagree
        // with each other as much as with us.
        let rnf = match_err(&en, &ef) / scale;
        if rnf > 1e-11 {
            continue;
        }
        assert!(rn < 1e-10 && rf < 1e-10, "N={N} rn={rn} rf={rf} a={a:?}");
        wn = wn.max(rn);
        wf = wf.max(rf);
    }
    eprintln!("N={N}: worst rel err vs nalgebra {wn:.2e}, vs faer {wf:.2e}");
    (wn, wf)
}

#[test]
fn random_vs_nalgebra_and_faer() {
    random_vs_refs::<2>(3000, 1);
    random_vs_refs::<3>(3000, 2);
    random_vs_refs::<4>(3000, 3);
    random_vs_refs::<6>(3000, 4);
    random_vs_refs::<12>(1500, 5);
}

#[test]
fn dyn_matches_const() {
    let mut rng = Rng(77);
    for _ in 0..500 {
        let a: [[f64; 7]; 7] = rng.mat();
        let e = ours(&a);
        let mut flat: Vec<f64> = a.iter().flatten().copied().collect();
        let (mut re, mut im) = (vec![0.0; 7], vec![0.0; 7]);
        eigvals_dyn(&mut flat, 7, &mut re, &mut im).unwrap();
        let ed: Vec<C> = re.iter().zip(&im).map(|(&r, &i)| (r, i)).collect();
        // Same algorithm, same operations except the skipped scale bookkeeping.
        assert!(match_err(&e, &ed) <= 1e-14 * max_mod(&e));
    }
    assert_eq!(
        eigvals_dyn(&mut [1.0; 3], 2, &mut [0.0; 2], &mut [0.0; 2]),
        Err(NoConvergence)
    );
    assert_eq!(eigvals_dyn(&mut [], 0, &mut [], &mut []), Ok(()));
}

#[test]
fn badly_scaled_balancing_helps() {
    let mut rng = Rng(12345);
    let mut worst_bal = 0.0f64;
    let mut worst_unbal = 0.0f64;
    for _ in 0..200 {
        let a0: [[f64; 6]; 6] = rng.mat();
        let d = [1e-5, 1e-3, 1e-1, 1e1, 1e3, 1e5];
        let mut a = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] = d[i] * a0[i][j] / d[j];
            }
        }
        let e0 = ours(&a0);
        let scale = max_mod(&e0);
        let e = ours(&a);
        let mut b = a;
        let (mut re, mut im) = ([0.0; 6], [0.0; 6]);
        eigvals_unbalanced(&mut b, &mut re, &mut im).unwrap();
        let eu: Vec<C> = re.iter().zip(&im).map(|(&r, &i)| (r, i)).collect();
        // Reference accuracy itself: compare against faer on A0.
        let ef = faer_eigs(&a0);
        if match_err(&e0, &ef) / scale > 1e-12 {
            continue; // ill-conditioned draw
        }
        worst_bal = worst_bal.max(match_err(&e, &e0) / scale);
        worst_unbal = worst_unbal.max(match_err(&eu, &e0) / scale);
    }
    // Typical output: balanced ~1e-15, unbalanced ~1e-7 (error ~ eps*||A|| ~ eps*1e10).
    eprintln!("badly scaled: balanced worst {worst_bal:.2e}, unbalanced worst {worst_unbal:.2e}");
    assert!(worst_bal < 1e-12, "{worst_bal}");
    assert!(worst_unbal > 1e3 * worst_bal);
}

fn assert_close(e: &[C], want: &[C], tol: f64) {
    let err = match_err(e, want) / max_mod(want).max(f64::MIN_POSITIVE);
    assert!(err <= tol, "err {err:e}\n got  {e:?}\n want {want:?}");
}

#[test]
fn companion_matrix_known_roots() {
    // (x-1)(x+2)(x-3)(x^2+2x+5)(x^2-x+1): roots 1,-2,3,-1±2i,0.5±(sqrt3/2)i
    let roots: [C; 7] = [
        (1.0, 0.0),
        (-2.0, 0.0),
        (3.0, 0.0),
        (-1.0, 2.0),
        (-1.0, -2.0),
        (0.5, 0.75f64.sqrt()),
        (0.5, -(0.75f64.sqrt())),
    ];
    // Multiply out the monic polynomial with complex arithmetic.
    let mut c: Vec<C> = vec![(1.0, 0.0)];
    for &r in &roots {
        let mut nc = vec![(0.0, 0.0); c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            nc[k].0 += ck.0;
            nc[k].1 += ck.1;
            nc[k + 1].0 -= ck.0 * r.0 - ck.1 * r.1;
            nc[k + 1].1 -= ck.0 * r.1 + ck.1 * r.0;
        }
        c = nc;
    }
    let mut a = [[0.0; 7]; 7];
    for j in 0..7 {
        a[0][j] = -c[j + 1].0;
    }
    for i in 1..7 {
        a[i][i - 1] = 1.0;
    }
    let e = ours(&a);
    check_pairs(&e);
    assert_close(&e, &roots, 1e-13);
}

#[test]
fn diagonal_and_triangular() {
    let mut a = [[0.0; 5]; 5];
    let dg = [3.0, -1.0, 0.0, 7.5, -1e-3];
    for i in 0..5 {
        a[i][i] = dg[i];
    }
    let want: Vec<C> = dg.iter().map(|&x| (x, 0.0)).collect();
    assert_eq!(match_err(&ours(&a), &want), 0.0);
    let mut rng = Rng(9);
    for i in 0..5 {
        for j in i + 1..5 {
            a[i][j] = rng.f() * 10.0;
        }
    }
    assert_close(&ours(&a), &want, 1e-15);
    // lower triangular
    let mut t = [[0.0; 5]; 5];
    for i in 0..5 {
        for j in 0..5 {
            t[i][j] = a[j][i];
        }
    }
    // Not 1e-14: without dgebal's permutation step a dense lower triangle is
    // genuinely reduced and these eigenvalues have condition numbers ~1e3.
    assert_close(&ours(&t), &want, 1e-11);
}

#[test]
fn rotation_blocks() {
    let mut a = [[0.0; 6]; 6];
    let mut want = vec![];
    for (b, th) in [0.3f64, 1.2, 2.9].iter().enumerate() {
        let (s, c) = th.sin_cos();
        let r = 1.0 + b as f64;
        a[2 * b][2 * b] = r * c;
        a[2 * b][2 * b + 1] = -r * s;
        a[2 * b + 1][2 * b] = r * s;
        a[2 * b + 1][2 * b + 1] = r * c;
        want.push((r * c, r * s));
        want.push((r * c, -r * s));
    }
    let e = ours(&a);
    check_pairs(&e);
    assert_close(&e, &want, 1e-15);
    // hidden by an orthogonal-ish similarity
    let mut rng = Rng(4);
    let mut q = [[0.0; 6]; 6];
    for i in 0..6 {
        q[i][i] = 1.0;
        for j in 0..6 {
            q[i][j] += 0.3 * rng.f();
        }
    }
    let qa = conj_by(&q, &a);
    let e = ours(&qa);
    check_pairs(&e);
    assert_close(&e, &want, 1e-12);
}

/// Q A Q^-1 via Gauss-Jordan (test helper only).
fn conj_by<const N: usize>(q: &[[f64; N]; N], a: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut m = *q;
    let mut inv = [[0.0; N]; N];
    for i in 0..N {
        inv[i][i] = 1.0;
    }
    for c in 0..N {
        let p = (c..N)
            .max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))
            .unwrap();
        m.swap(c, p);
        inv.swap(c, p);
        let d = m[c][c];
        for j in 0..N {
            m[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..N {
            if r != c {
                let f = m[r][c];
                for j in 0..N {
                    m[r][j] -= f * m[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    let mut qa = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            for k in 0..N {
                qa[i][j] += q[i][k] * a[k][j];
            }
        }
    }
    let mut out = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            for k in 0..N {
                out[i][j] += qa[i][k] * inv[k][j];
            }
        }
    }
    out
}

#[test]
fn repeated_complex_pair_6x6() {
    // Two copies of the pair 1±2i (non-derogatory blocks) plus 3 and -0.5,
    // hidden by a similarity.
    let mut a = [[0.0; 6]; 6];
    a[0][0] = 1.0;
    a[0][1] = -2.0;
    a[1][0] = 2.0;
    a[1][1] = 1.0;
    a[2][2] = 1.0;
    a[2][3] = -4.0;
    a[3][2] = 1.0;
    a[3][3] = 1.0;
    a[4][4] = 3.0;
    a[5][5] = -0.5;
    let mut rng = Rng(31);
    let mut q = [[0.0; 6]; 6];
    for i in 0..6 {
        q[i][i] = 2.0;
        for j in 0..6 {
            q[i][j] += rng.f();
        }
    }
    let want = [
        (1.0, 2.0),
        (1.0, -2.0),
        (1.0, 2.0),
        (1.0, -2.0),
        (3.0, 0.0),
        (-0.5, 0.0),
    ];
    let e = ours(&conj_by(&q, &a));
    check_pairs(&e);
    // Semisimple double eigenvalue: still ~eps-accurate times conditioning.
    assert_close(&e, &want, 1e-11);
}

#[test]
fn jordan_block() {
    const K: usize = 4;
    let mut a = [[0.0; K]; K];
    for i in 0..K {
        a[i][i] = 2.0;
        if i + 1 < K {
            a[i][i + 1] = 1.0;
        }
    }
    let mut rng = Rng(5);
    let mut q = [[0.0; K]; K];
    for i in 0..K {
        q[i][i] = 2.0;
        for j in 0..K {
            q[i][j] += 0.5 * rng.f();
        }
    }
    let b = conj_by(&q, &a);
    let e = ours(&b);
    check_pairs(&e);
    let want = [(2.0, 0.0); K];
    // eps^(1/4) ~ 1.2e-4; allow a constant factor.
    assert_close(&e, &want, 1e-3);
    // Sum is still exact to working precision.
    let s: f64 = e.iter().map(|z| z.0).sum();
    assert!((s - 8.0).abs() < 1e-12);
}

#[test]
fn zero_and_tiny_sizes() {
    let mut z = [[0.0; 6]; 6];
    let (mut re, mut im) = ([1.0; 6], [1.0; 6]);
    eigvals(&mut z, &mut re, &mut im).unwrap();
    assert_eq!((re, im), ([0.0; 6], [0.0; 6]));
    let mut one = [[-4.5]];
    let (mut r1, mut i1) = ([0.0], [0.0]);
    eigvals(&mut one, &mut r1, &mut i1).unwrap();
    assert_eq!((r1, i1), ([-4.5], [0.0]));
    let mut e: [[f64; 0]; 0] = [];
    eigvals(&mut e, &mut [], &mut []).unwrap();
    let two = [[0.0, -1.0], [1.0, 0.0]];
    assert_eq!(ours(&two), vec![(0.0, 1.0), (0.0, -1.0)]);
}

#[test]
fn extreme_magnitudes() {
    // Representable eigenvalues near both ends of the exponent range.
    let big = [
        [1e300, 2e300, 0.0],
        [-3e300, 1e300, 1e299],
        [0.0, 1e299, 5e299],
    ];
    let e = ours(&big);
    assert!(e.iter().all(|z| z.0.is_finite() && z.1.is_finite()));
    let scaled: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| big[i][j] * 1e-300));
    let want: Vec<C> = ours(&scaled)
        .iter()
        .map(|z| (z.0 * 1e300, z.1 * 1e300))
        .collect();
    assert_close(&e, &want, 1e-14);

    let tiny: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| scaled[i][j] * 1e-300));
    let e = ours(&tiny);
    let want: Vec<C> = ours(&scaled)
        .iter()
        .map(|z| (z.0 * 1e-300, z.1 * 1e-300))
        .collect();
    assert_close(&e, &want, 1e-14);

    // Mixed 1e-300 / 1e300 entries: a diagonal similarity of a modest matrix.
    let d = [1e-150, 1.0, 1e150];
    let a0 = [[1.0, 2.0, 3.0], [-1.0, 0.5, 2.0], [4.0, -2.0, 1.0]];
    let a: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| d[i] * a0[i][j] / d[j]));
    assert_close(&ours(&a), &ours(&a0), 1e-14);

    // Largest finite entries: eigenvalues ~ 2*MAX overflow -> reported as Err,
    // moderate combination stays finite.
    let m = f64::MAX;
    let mut h = [[m, -m], [m, m]]; // eigenvalues MAX(1 ± i): representable
    let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
    eigvals(&mut h, &mut re, &mut im).unwrap();
    assert_eq!(re, [m, m]);
    assert!((im[0].abs() - m).abs() <= 4.0 * f64::EPSILON * m);
    let mut h = [[m, m], [m, m]]; // eigenvalue 2*MAX: not representable
    assert_eq!(eigvals(&mut h, &mut re, &mut im), Err(NoConvergence));

    // Subnormal entries
    let s = 4.9e-324;
    let e = ours(&[[s, 0.0], [0.0, -2.0 * s]]);
    assert_close(&e, &[(s, 0.0), (-2.0 * s, 0.0)], 0.0);
}

/// `A * 10^e` for every e in -300..=300: converges, and its eigenvalues are those of `A`
/// times 10^e (scale invariance; `A` itself is checked against nalgebra and faer above).
fn every_scale<const N: usize>(count: usize, seed: u64) -> f64 {
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..count {
        let a: [[f64; N]; N] = rng.mat();
        let want = ours(&a);
        for e in -300..=300 {
            let sc = 10f64.powi(e);
            let b: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] * sc));
            let (mut m, mut re, mut im) = (b, [0.0; N], [0.0; N]);
            assert_eq!(
                eigvals(&mut m, &mut re, &mut im),
                Ok(()),
                "N={N} scale 1e{e}"
            );
            let mut flat: Vec<f64> = b.iter().flatten().copied().collect();
            let (mut re_d, mut im_d) = (vec![0.0; N], vec![0.0; N]);
            assert_eq!(
                eigvals_dyn(&mut flat, N, &mut re_d, &mut im_d),
                Ok(()),
                "dyn 1e{e}"
            );
            for (r, i) in [(&re[..], &im[..]), (&re_d[..], &im_d[..])] {
                let got: Vec<C> = r.iter().zip(i).map(|(&x, &y)| (x / sc, y / sc)).collect();
                check_pairs(&got);
                let d = match_err(&got, &want) / max_mod(&want);
                assert!(d < 1e-11, "N={N} scale 1e{e}: {d:e}");
                worst = worst.max(d);
            }
        }
    }
    worst
}

#[test]
fn every_scale_converges_to_scaled_eigenvalues() {
    // The closed-form next bulge once overflowed (|u|^4 |B|) for entries of 1e34-1e45 and
    // over 1e62 at N >= 4, so that nearly every such matrix gave NoConvergence.
    let w = [
        every_scale::<4>(3, 11),
        every_scale::<6>(3, 12),
        every_scale::<7>(2, 13),
        every_scale::<12>(2, 14),
    ];
    eprintln!(
        "every scale: worst rel err N=4/6/7/12 {:.1e} {:.1e} {:.1e} {:.1e}",
        w[0], w[1], w[2], w[3]
    );
}

#[test]
fn trace_and_determinant_invariants() {
    let mut rng = Rng(2024);
    for _ in 0..2000 {
        let a: [[f64; 4]; 4] = rng.mat();
        let e = ours(&a);
        check_pairs(&e);
        let tr: f64 = (0..4).map(|i| a[i][i]).sum();
        let s: f64 = e.iter().map(|z| z.0).sum();
        let si: f64 = e.iter().map(|z| z.1).sum();
        let scale = max_mod(&e);
        assert!((s - tr).abs() <= 1e-12 * scale.max(1.0), "{s} vs {tr}");
        assert_eq!(si, 0.0, "conjugate pairs cancel exactly");
        // product of eigenvalues
        let (mut pr, mut pi) = (1.0, 0.0);
        for &(r, i) in &e {
            (pr, pi) = (pr * r - pi * i, pr * i + pi * r);
        }
        let det = det4(&a);
        assert!(
            (pr - det).abs() <= 1e-12 * scale.powi(4).max(1.0),
            "{pr} vs {det}"
        );
        assert!(pi.abs() <= 1e-12 * scale.powi(4).max(1.0));
    }
}

fn det4(a: &[[f64; 4]; 4]) -> f64 {
    let m3 = |r: [usize; 3], c: [usize; 3]| {
        a[r[0]][c[0]] * (a[r[1]][c[1]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[1]])
            - a[r[0]][c[1]] * (a[r[1]][c[0]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[0]])
            + a[r[0]][c[2]] * (a[r[1]][c[0]] * a[r[2]][c[1]] - a[r[1]][c[1]] * a[r[2]][c[0]])
    };
    let cols = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    (0..4)
        .map(|j| if j % 2 == 0 { 1.0 } else { -1.0 } * a[0][j] * m3([1, 2, 3], cols[j]))
        .sum()
}

#[test]
fn non_finite_input_is_rejected() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for pos in 0..36 {
            let mut a = [[1.0; 6]; 6];
            a[pos / 6][pos % 6] = bad;
            let (mut re, mut im) = ([0.0; 6], [0.0; 6]);
            assert_eq!(eigvals(&mut a, &mut re, &mut im), Err(NoConvergence));
            let mut a = [[1.0; 6]; 6];
            a[pos / 6][pos % 6] = bad;
            assert_eq!(
                eigvals_unbalanced(&mut a, &mut re, &mut im),
                Err(NoConvergence)
            );
        }
    }
}

#[test]
fn iteration_budget_is_respected_on_hard_cases() {
    // Cyclic permutation matrices: all eigenvalues on the unit circle, a classic
    // stall for unshifted/standard shifts; exceptional shifts must rescue them.
    fn cyc<const N: usize>() -> [[f64; N]; N] {
        let mut a = [[0.0; N]; N];
        for i in 0..N {
            a[(i + 1) % N][i] = 1.0;
        }
        a
    }
    for e in [ours(&cyc::<6>()), ours(&cyc::<12>())] {
        let n = e.len();
        check_pairs(&e);
        let want: Vec<C> = (0..n)
            .map(|k| {
                let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                (t.cos(), t.sin())
            })
            .collect();
        assert_close(&e, &want, 1e-13);
    }
}

pub(crate) mod prop {
    use super::super::*;
    use proptest::prelude::*;

    /// Matrix entries of every scale: mostly in (-1, 1), some times 10^(-300..300), zeros.
    pub(crate) fn scaled_entry() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => -1.0f64..1.0,
            2 => (-1.0f64..1.0, -300i32..300).prop_map(|(m, e)| m * 10f64.powi(e)),
            1 => Just(0.0),
        ]
    }

    /// [`scaled_entry`] and any finite value (normal, subnormal, zero).
    fn entry() -> impl Strategy<Value = f64> {
        prop_oneof![
            7 => scaled_entry(),
            1 => proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
        ]
    }

    fn run<const N: usize>(v: &[f64]) {
        let mut a = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = v[i * N + j];
            }
        }
        let (mut re, mut im) = ([0.0; N], [0.0; N]);
        let mut b = a;
        if eigvals(&mut b, &mut re, &mut im).is_ok() {
            assert!(re.iter().chain(im.iter()).all(|x| x.is_finite()));
        }
        let mut b = a;
        if eigvals_unbalanced(&mut b, &mut re, &mut im).is_ok() {
            assert!(re.iter().chain(im.iter()).all(|x| x.is_finite()));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn never_panics_3(v in proptest::collection::vec(entry(), 9)) { run::<3>(&v); }
        #[test]
        fn never_panics_6(v in proptest::collection::vec(entry(), 36)) { run::<6>(&v); }
        #[test]
        fn never_panics_12(v in proptest::collection::vec(entry(), 144)) { run::<12>(&v); }
    }
}
