//! Eigenvalues of small dense nonsymmetric real matrices.
//!
//! Pipeline (all in place, no allocation):
//! 1. reject non-finite input (`Err(NoConvergence)`, O(N^2), before any iteration);
//! 2. Parlett-Reinsch balancing ([`super::balance`]) — skipped by [`eigvals_unbalanced`];
//! 3. exact power-of-two rescaling so the largest entry lies in
//!    `[2^-300, 2^300]` (as LAPACK `dgeev` does), which keeps every product
//!    formed below away from overflow/underflow; eigenvalues are scaled back at the end;
//! 4. Householder reduction to upper Hessenberg form;
//! 5. Francis implicit double-shift QR on the Hessenberg matrix in the style of
//!    EISPACK `hqr` / LAPACK `dlahqr` (eigenvalues only, so every sweep is
//!    restricted to the active unreduced window), with the `dlahqr` refinements:
//!    overflow-safe shift/first-column formulas, the Ahues–Tisseur deflation test,
//!    exceptional shifts after 10 and 20 sweeps without deflation, and the
//!    `dlanv2` standardisation of every 2x2 block.
//!
//! Accuracy: the whole pipeline is backward stable, i.e. the computed eigenvalues are
//! exact for `A + E` with `||E|| ~ c(N) * eps * ||B||`, `B` the balanced matrix; the
//! error in an eigenvalue is that times its condition number (well-conditioned random
//! matrices: ~1e-15 relative to `max |lambda|`). Defective eigenvalues of multiplicity
//! `k` are only determined to ~`eps^(1/k)`. Complex eigenvalues are returned as exact
//! conjugate pairs (`re` equal bit for bit, `im` exact negatives) in adjacent slots.
//!
//! Iteration bound: at most `30 * N` QR sweeps in total (EISPACK's budget; typical
//! random matrices need about 2 per eigenvalue), after which `Err(NoConvergence)`
//! is returned. Output order is unspecified (it is the order in which the QR
//! iteration deflates, from the bottom up).

use super::balance::{balance_core, DynMat, SqMat};

/// The QR iteration did not converge within its sweep budget, or the input /
/// result contained NaN or infinity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoConvergence;

impl std::fmt::Display for NoConvergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("eigenvalue QR iteration did not converge (or input was not finite)")
    }
}

impl std::error::Error for NoConvergence {}

/// QR sweeps allowed per matrix dimension (EISPACK hqr uses 30*n in total).
pub(super) const SWEEPS_PER_N: usize = 30;

pub(super) const ULP: f64 = f64::EPSILON;
/// Unscaled first-column / reflector quantities inside these bounds are used
/// as is: no overflow has occurred and underflow cannot have cost relative accuracy.
pub(super) const V_LO: f64 = f64::from_bits((1023u64 - 500) << 52); // 2^-500
pub(super) const V_HI: f64 = f64::from_bits((1023u64 + 500) << 52); // 2^500
pub(super) const SS_LO: f64 = f64::from_bits((1023u64 - 960) << 52); // 2^-960
pub(super) const SS_HI: f64 = f64::from_bits((1023u64 + 960) << 52); // 2^960
/// Rescale the (balanced) matrix if its largest entry leaves [SMALL, BIG]:
/// within that range products of two entries and sums of N of them stay finite
/// and normal, so the unguarded arithmetic of the QR sweep is safe.
pub(super) const BIG: f64 = f64::from_bits((1023u64 + 300) << 52); // 2^300
pub(super) const SMALL: f64 = f64::from_bits((1023u64 - 300) << 52); // 2^-300

/// Range of |(p, q, r)|^2 in which the closed-form next bulge of the QR sweep runs on `u`
/// as it is: its |u|^4 |B| intermediate then stays between 2^-400 |B| and 2^600 |B|, normal
/// and finite for every |B| the range scaling leaves (<= ~2^302).
const AN_LO: f64 = f64::from_bits((1023u64 - 200) << 52); // 2^-200
const AN_HI: f64 = f64::from_bits((1023u64 + 300) << 52); // 2^300

/// The reflector `I - beta u u^T`, u = (ps, q, r) with |(p, q, r)|^2 = ss (normal), written
/// with u taken down and beta up by exact powers of two so that |u|^2 lies in [2, 16): the
/// same reflector, and the same roundings wherever nothing over- or underflows. Kept out of
/// line: it is rare, and inline it would lengthen the sweep's serial dependency chain.
#[cold]
#[inline(never)]
fn unit_reflector(ss: f64, ps: f64, q: f64, r: f64, beta: f64) -> (f64, f64, f64, f64) {
    let half = (((ss.to_bits() >> 52) & 0x7ff) as i32 - 1023).div_euclid(2);
    let down = pow2(-half);
    (ps * down, q * down, r * down, beta * pow2(2 * half))
}

/// Eigenvalues of a general real N x N matrix (row-major a[i][j]); destroys `a`.
///
/// Balances, reduces to Hessenberg form and runs the Francis double-shift QR
/// iteration. Writes real and imaginary parts; complex eigenvalues come as exact
/// conjugate pairs (re, +im), (re, -im) in adjacent slots. Order of output is
/// unspecified. Returns `Err(NoConvergence)` if an entry is NaN/inf or the QR
/// iteration exceeds `30*N` sweeps; `re`/`im` are then unspecified.
pub fn eigvals<const N: usize>(
    a: &mut [[f64; N]; N],
    re: &mut [f64; N],
    im: &mut [f64; N],
) -> Result<(), NoConvergence> {
    let mut d = [1.0; N];
    eig_core(a, Some(&mut d[..]), true, &mut re[..], &mut im[..])
}

/// Same as [`eigvals`] but without the balancing step (for benchmarks / callers who
/// pre-scale). Accuracy is then relative to the norm of `a` itself, which can be far
/// worse for badly scaled matrices.
pub fn eigvals_unbalanced<const N: usize>(
    a: &mut [[f64; N]; N],
    re: &mut [f64; N],
    im: &mut [f64; N],
) -> Result<(), NoConvergence> {
    eig_core(a, None, false, &mut re[..], &mut im[..])
}

/// Dynamic-size variant of [`eigvals`]: `a` is row-major `n x n` (destroyed),
/// `re`/`im` receive `n` values. Same algorithm and guarantees; it does not
/// allocate (balancing then skips only the bookkeeping of the scale vector).
/// Returns `Err(NoConvergence)` also if a slice is shorter than required.
pub fn eigvals_dyn(
    a: &mut [f64],
    n: usize,
    re: &mut [f64],
    im: &mut [f64],
) -> Result<(), NoConvergence> {
    let nn = n.checked_mul(n).ok_or(NoConvergence)?;
    if a.len() < nn || re.len() < n || im.len() < n {
        return Err(NoConvergence);
    }
    let mut m = DynMat { a: &mut a[..nn], n };
    eig_core(&mut m, None, true, &mut re[..n], &mut im[..n])
}

/// 2^k for |k| <= 1000 (normal range), exact.
#[inline]
pub(super) fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// Largest |a_ij|, or None if some entry is NaN/inf.
#[inline(always)]
fn max_abs<M: SqMat>(a: &M) -> Option<f64> {
    let n = a.dim();
    let mut m = 0.0f64;
    let mut ok = true;
    for i in 0..n {
        for j in 0..n {
            let v = a.at(i, j).abs();
            // `v <= MAX` is false for NaN and inf.
            ok &= v <= f64::MAX;
            m = m.max(v);
        }
    }
    if ok {
        Some(m)
    } else {
        None
    }
}

#[inline(always)]
fn scale_all<M: SqMat>(a: &mut M, s: f64) {
    let n = a.dim();
    for i in 0..n {
        for j in 0..n {
            a.set(i, j, a.at(i, j) * s);
        }
    }
}

/// Power-of-two factor `f` such that `amax * f` lies in [SMALL, BIG]
/// (1 when it already does, or when amax == 0).
#[inline]
pub(super) fn range_factor(amax: f64) -> f64 {
    if amax > BIG {
        // exponent of amax is at most 1023, so 2^(300 - e) >= 2^-723 is normal.
        let e = ((amax.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        pow2(300 - e)
    } else if amax < SMALL && amax > 0.0 {
        let e = if amax < f64::MIN_POSITIVE {
            -1023 // subnormal: 2^(-300+1023) = 2^723 keeps the factor normal
        } else {
            ((amax.to_bits() >> 52) & 0x7ff) as i32 - 1023
        };
        // One factor of at most 2^723 brings every normal amax to >= 2^-300 and
        // a subnormal one at least into the normal range, which is enough for the
        // QR iteration to make progress.
        pow2(-300 - e)
    } else {
        1.0
    }
}

#[inline(always)]
fn eig_core<M: SqMat>(
    a: &mut M,
    d: Option<&mut [f64]>,
    bal: bool,
    re: &mut [f64],
    im: &mut [f64],
) -> Result<(), NoConvergence> {
    let n = a.dim();
    if n == 0 {
        return Ok(());
    }
    let amax = max_abs(a).ok_or(NoConvergence)?;
    if amax == 0.0 {
        for k in 0..n {
            re[k] = 0.0;
            im[k] = 0.0;
        }
        return Ok(());
    }
    // Every eigenvalue is divided by `unscale1 * unscale2` at the end; kept as
    // two factors so neither has to leave the normal range.
    let mut unscale1 = 1.0;
    if bal && amax > f64::MAX / (2 * n) as f64 {
        // Only to keep balancing's row+column sums finite; the smallest shift that
        // does so, because it pushes tiny entries towards the subnormal range.
        let k = (usize::BITS - (4 * n).leading_zeros()) as i32;
        scale_all(a, pow2(-k));
        unscale1 = pow2(k);
    }
    let amax = if bal {
        balance_core(a, d);
        max_abs(a).ok_or(NoConvergence)?
    } else {
        amax
    };
    let f = range_factor(amax);
    if f != 1.0 {
        scale_all(a, f);
    }
    let unscale2 = 1.0 / f;

    hessenberg_householder(a);
    hqr(a, re, im)?;

    let mut ok = true;
    for k in 0..n {
        let (r, i) = (re[k] * unscale2 * unscale1, im[k] * unscale2 * unscale1);
        re[k] = r;
        im[k] = i;
        ok &= r.abs() <= f64::MAX && i.abs() <= f64::MAX;
    }
    // NaN can only arise from overflow of an eigenvalue that is not representable
    // (or pathological underflow in a reflector); report it instead of returning garbage.
    if ok {
        Ok(())
    } else {
        Err(NoConvergence)
    }
}

/// Applies `P = I - u u^T / h` (`u` the entries `m..n` of column `col`, `hinv = 1/h`) to
/// the vectors `o in outer` of `a`, each with entries `at(o, k)` for `k in m..n`: a column
/// (`P A`, from the left) or a row (`A P`, from the right).
#[inline(always)]
fn reflect<M: SqMat>(
    a: &mut M,
    col: usize,
    m: usize,
    hinv: f64,
    outer: std::ops::Range<usize>,
    at: impl Fn(usize, usize) -> (usize, usize),
) {
    let n = a.dim();
    for o in outer {
        let mut f = 0.0;
        for k in m..n {
            let (i, j) = at(o, k);
            f += a.at(k, col) * a.at(i, j);
        }
        let f = f * hinv;
        for k in m..n {
            let (i, j) = at(o, k);
            a.set(i, j, a.at(i, j) - f * a.at(k, col));
        }
    }
}

/// Householder reduction to upper Hessenberg form, `Q^T A Q`.
///
/// Householder rather than stabilised elementary transformations (EISPACK `elmhes`):
/// it is unconditionally backward stable (no 2^(N-1) worst-case growth, no pivot
/// dependence), and at these sizes its extra ~N^3 flops and N-2 square roots are a
/// small fraction of the QR iteration's cost (Hessenberg reduction is ~8% of
/// `eigvals::<6>` time; the QR sweeps are ~80%).
/// The Householder vector lives in the column being annihilated, so no scratch
/// storage is needed; entries below the subdiagonal are left exactly zero, which the
/// QR sweep relies on.
#[inline(always)]
fn hessenberg_householder<M: SqMat>(a: &mut M) {
    let n = a.dim();
    if n < 3 {
        return;
    }
    for m in 1..n - 1 {
        let col = m - 1;
        let mut scale = 0.0;
        for i in m..n {
            scale += a.at(i, col).abs();
        }
        // Column already zero below the subdiagonal, or only the subdiagonal
        // is nonzero: nothing to annihilate.
        let mut tail = 0.0;
        for i in m + 1..n {
            tail += a.at(i, col).abs();
        }
        if tail == 0.0 {
            continue;
        }
        // Scaling by the 1-norm keeps the sum of squares from under/overflowing.
        let inv = 1.0 / scale;
        let mut h = 0.0;
        for i in m..n {
            let v = a.at(i, col) * inv;
            a.set(i, col, v);
            h += v * v;
        }
        let um = a.at(m, col);
        let g = -h.sqrt().copysign(um);
        h -= um * g; // h = |u|^2 / 2, P = I - u u^T / h
        a.set(m, col, um - g);
        let hinv = 1.0 / h;
        // Left: rows m..n, columns m..n (column `col` is set explicitly below).
        reflect(a, col, m, hinv, m..n, |j, i| (i, j));
        // Right: all rows, columns m..n.
        reflect(a, col, m, hinv, 0..n, |i, j| (i, j));
        a.set(m, col, scale * g);
        for i in m + 1..n {
            a.set(i, col, 0.0);
        }
    }
}

/// Eigenvalues of the real 2x2 block `[a b; c d]` via its standardised Schur form
/// (LAPACK `dlanv2` logic): avoids the cancellation of the textbook
/// `tr/2 ± sqrt(tr^2/4 - det)` and returns complex pairs with bitwise-equal real
/// parts and exactly opposite imaginary parts.
#[inline(always)]
pub(super) fn lanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> (f64, f64, f64, f64) {
    const MULTPL: f64 = 4.0;
    if c == 0.0 {
        // already upper triangular
    } else if b == 0.0 {
        // lower triangular: swap rows/cols
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && (b < 0.0) != (c < 0.0) {
        // already standard complex form
    } else {
        let temp = a - d;
        let p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let sgn = if (b < 0.0) != (c < 0.0) { -1.0 } else { 1.0 };
        let bcmis = b.abs().min(c.abs()) * sgn;
        let scale = p.abs().max(bcmax);
        let z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * ULP {
            // Real eigenvalues; z chosen to avoid cancellation.
            let z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            c = 0.0;
        } else {
            // Complex or nearly equal real eigenvalues: rotate to equal diagonal.
            let sigma = b + c;
            let big = sigma.abs().max(temp.abs());
            let tau = if big > SMALL && big < BIG {
                (sigma * sigma + temp * temp).sqrt()
            } else {
                sigma.hypot(temp)
            };
            let cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            let sn = -(p / (tau * cs)) * if sigma < 0.0 { -1.0 } else { 1.0 };
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            let temp = 0.5 * ((aa * cs + cc * sn) + (-bb * sn + dd * cs));
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if (b < 0.0) == (c < 0.0) {
                        // Real after all.
                        let p = (b.abs().sqrt() * c.abs().sqrt()).copysign(c);
                        a = temp + p;
                        d = temp - p;
                        c = 0.0;
                    }
                } else {
                    c = 0.0;
                }
            }
        }
    }
    if c == 0.0 {
        (a, 0.0, d, 0.0)
    } else {
        let w = b.abs().sqrt() * c.abs().sqrt();
        (a, w, d, -w)
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix (entries below the
/// subdiagonal must be zero), eigenvalues only. Destroys `h`.
#[inline(always)]
fn hqr<M: SqMat>(h: &mut M, re: &mut [f64], im: &mut [f64]) -> Result<(), NoConvergence> {
    let n = h.dim();
    // Below this a subdiagonal entry is treated as zero regardless of its
    // neighbours (dlahqr's SMLNUM): protects the relative tests from underflow.
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ULP);
    let mut budget = SWEEPS_PER_N * n;
    // Active block is rows/cols l..=i; everything below/right of i is converged.
    let mut hi = n;
    while hi > 0 {
        let i = hi - 1;
        let mut l = 0usize;
        // Sweeps since the last deflation, for the exceptional-shift schedule.
        let mut kdefl = 0usize;
        loop {
            // Look for a negligible subdiagonal entry, bottom up.
            let mut k = i;
            while k > l {
                let hkk1 = h.at(k, k - 1).abs();
                if hkk1 <= smlnum {
                    break;
                }
                let hkk = h.at(k, k).abs();
                let hk1k1 = h.at(k - 1, k - 1).abs();
                let mut tst = hk1k1 + hkk;
                if tst == 0.0 {
                    if k >= l + 2 {
                        tst += h.at(k - 1, k - 2).abs();
                    }
                    if k < i {
                        tst += h.at(k + 1, k).abs();
                    }
                }
                if hkk1 <= ULP * tst {
                    // Ahues & Tisseur (LAWN 122): only deflate if it perturbs the
                    // eigenvalues of the 2x2 window by O(ulp) relatively, which
                    // gives better relative accuracy for small eigenvalues.
                    let hk1k = h.at(k - 1, k).abs();
                    let ab = hkk1.max(hk1k);
                    let ba = hkk1.min(hk1k);
                    let dif = (h.at(k - 1, k - 1) - h.at(k, k)).abs();
                    let aa = hkk.max(dif);
                    let bb = hkk.min(dif);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ULP * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h.set(l, l - 1, 0.0);
            }
            if l + 1 >= i {
                break; // 1x1 or 2x2 block split off
            }
            if budget == 0 {
                return Err(NoConvergence);
            }
            budget -= 1;
            kdefl += 1;

            // Shifts: eigenvalues of the trailing 2x2 (or an exceptional pair).
            let (h11, h12, h21, h22) = if kdefl.is_multiple_of(20) {
                let s = h.at(i, i - 1).abs() + h.at(i - 1, i - 2).abs();
                let t = 0.75 * s + h.at(i, i);
                (t, -0.4375 * s, s, t)
            } else if kdefl.is_multiple_of(10) {
                let s = h.at(l + 1, l).abs() + h.at(l + 2, l + 1).abs();
                let t = 0.75 * s + h.at(l, l);
                (t, -0.4375 * s, s, t)
            } else {
                (
                    h.at(i - 1, i - 1),
                    h.at(i - 1, i),
                    h.at(i, i - 1),
                    h.at(i, i),
                )
            };
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i) = if s == 0.0 {
                (0.0, 0.0, 0.0, 0.0)
            } else {
                // dlahqr normalises by s against over/underflow in det; inside the
                // range-scaled band that cannot happen, and skipping it takes a
                // division off every sweep's critical path.
                let si = if (SMALL..=BIG).contains(&s) {
                    1.0
                } else {
                    1.0 / s
                };
                let s = if si == 1.0 { 1.0 } else { s };
                let (h11, h12, h21, h22) = (h11 * si, h12 * si, h21 * si, h22 * si);
                let tr = 0.5 * (h11 + h22);
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    (tr * s, rtdisc * s, tr * s, -rtdisc * s)
                } else {
                    // Real pair: use the one closer to h22 twice (dlahqr).
                    let r1 = tr + rtdisc;
                    let r2 = tr - rtdisc;
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
                        r1
                    } else {
                        r2
                    } * s;
                    (r, 0.0, r, 0.0)
                }
            };

            // Find where to start the bulge: the lowest m at which the implicit
            // first column would create negligible fill at (m+1..m+2, m-1).
            // The test is scale invariant, so it is first made on the unscaled
            // column (no divisions); it can only err towards "not negligible"
            // (overflow -> inf on the left), which merely starts the bulge lower.
            // A "negligible" verdict, and the column finally used, are re-derived
            // with dlahqr's overflow-safe scaled formula whenever the cheap
            // column is not safely inside the normal range.
            let mut m = i - 2;
            let (v1, v2, v3) = loop {
                let hmm = h.at(m, m);
                let h21 = h.at(m + 1, m);
                let h22 = h.at(m + 1, m + 1);
                let h12 = h.at(m, m + 1);
                let h32 = h.at(m + 2, m + 1);
                let mut v1 = h21 * h12 + (hmm - rt1r) * (hmm - rt2r) - rt1i * rt2i;
                let mut v2 = h21 * (hmm + h22 - rt1r - rt2r);
                let mut v3 = h21 * h32;
                let sv = v1.abs() + v2.abs() + v3.abs();
                let safe = (V_LO..=V_HI).contains(&sv);
                if !safe {
                    let s = (hmm - rt2r).abs() + rt2i.abs() + h21.abs();
                    let si = 1.0 / s;
                    let h21s = h21 * si;
                    v1 = h21s * h12 + (hmm - rt1r) * ((hmm - rt2r) * si) - rt1i * (rt2i * si);
                    v2 = h21s * (hmm + h22 - rt1r - rt2r);
                    v3 = h21s * h32;
                    let si = 1.0 / (v1.abs() + v2.abs() + v3.abs());
                    v1 *= si;
                    v2 *= si;
                    v3 *= si;
                }
                if m == l {
                    break (v1, v2, v3);
                }
                let h00 = h.at(m, m - 1).abs() * (v2.abs() + v3.abs());
                let h01 = v1.abs() * (h.at(m - 1, m - 1).abs() + hmm.abs() + h22.abs());
                if h00 <= ULP * h01 {
                    break (v1, v2, v3);
                }
                m -= 1;
            };

            // Chase the bulge from m to i with 3x3 (last: 2x2) reflectors
            // P = I - beta u u^T, u = (p+s, q, r), s = sign(p)|(p,q,r)|,
            // beta = 1/(s(p+s)), so that P (p,q,r)^T = (-s, 0, 0)^T. Writing it
            // with u itself (not EISPACK's u/(p+s)) lets the dot products u.h run
            // while the single division is still in flight.
            // `next`: the following step's bulge, when it was derived in closed form.
            let mut next: Option<(f64, f64, f64)> = None;
            for k in m..i {
                let three = k + 2 <= i;
                let (mut p, mut q, mut r) = if k == m {
                    (v1, v2, v3)
                } else if let Some(b) = next.take() {
                    b
                } else {
                    (
                        h.at(k, k - 1),
                        h.at(k + 1, k - 1),
                        if three { h.at(k + 2, k - 1) } else { 0.0 },
                    )
                };
                let mut ss = p * p + q * q + r * r;
                // Sum of squares outside [SS_LO, SS_HI] (or NaN): normalise first
                // so it neither underflows nor overflows.
                let mut xs = 1.0;
                if !(SS_LO..=SS_HI).contains(&ss) {
                    let x = p.abs() + q.abs() + r.abs();
                    if x == 0.0 {
                        continue; // nothing to annihilate (bulge vanished)
                    }
                    let xi = 1.0 / x;
                    p *= xi;
                    q *= xi;
                    r *= xi;
                    ss = p * p + q * q + r * r;
                    xs = x;
                }
                let s = ss.sqrt().copysign(p);
                let ps = p + s;
                // s(p+s) = ss + p s with p s >= 0: no cancellation.
                let beta = 1.0 / (ss + p * s);
                if k == m {
                    if l != m && !M::FIXED {
                        // (P)_{11} = -p/s times the old entry; its fill is negligible
                        // by the choice of m. (Full-width updates below do this.)
                        h.set(k, k - 1, -h.at(k, k - 1) * (p / s));
                    }
                } else if !M::FIXED {
                    h.set(k, k - 1, -s * xs);
                    h.set(k + 1, k - 1, 0.0);
                    if three {
                        h.set(k + 2, k - 1, 0.0);
                    }
                }
                // Fixed size: update whole rows/columns. Outside the active window the
                // touched entries are either exact zeros of the Hessenberg structure
                // (t == 0 leaves them zero) or lie in the converged upper-right part
                // that eigenvalue-only QR never reads again; column k-1 is fixed up below.
                let jmax = if k + 3 < i { k + 3 } else { i };
                let (c0, c1) = if M::FIXED { (0, n) } else { (k, i + 1) };
                let (r0, r1) = if M::FIXED { (0, n) } else { (l, jmax + 1) };
                let (bp, bq) = (beta * ps, beta * q);
                if three {
                    let br = beta * r;
                    // Next bulge, column k rows k+1..k+3 of P B P, in closed form:
                    // (PBP)_{a0} = B_a0 - beta (u_a (u^T B)_0 + (Bu)_a u_0 - beta u_a u_0 u^T B u).
                    // Everything but the last few operations is independent of beta,
                    // so the division overlaps the dot products and the next reflector
                    // no longer waits for the row and column updates to go through
                    // memory: this shortens the sweep's serial dependency chain by ~40%.
                    // Its largest term, beta^2 u_a u_0 u^T B u, has an intermediate of
                    // |u|^4 |B|, which overflows for entries of ~2^113 and up: outside
                    // [AN_LO, AN_HI] u and beta are first rescaled ([`unit_reflector`]).
                    {
                        let (u0, u1, u2, beta) = if (AN_LO..=AN_HI).contains(&ss) {
                            (ps, q, r, beta)
                        } else {
                            unit_reflector(ss, ps, q, r, beta)
                        };
                        let (b00, b01, b02) = (h.at(k, k), h.at(k, k + 1), h.at(k, k + 2));
                        let (b10, b11, b12) =
                            (h.at(k + 1, k), h.at(k + 1, k + 1), h.at(k + 1, k + 2));
                        let (b20, b21, b22) =
                            (h.at(k + 2, k), h.at(k + 2, k + 1), h.at(k + 2, k + 2));
                        let c0 = u0 * b00 + u1 * b10 + u2 * b20;
                        let d0 = b00 * u0 + b01 * u1 + b02 * u2;
                        let d1 = b10 * u0 + b11 * u1 + b12 * u2;
                        let d2 = b20 * u0 + b21 * u1 + b22 * u2;
                        let e = u0 * d0 + u1 * d1 + u2 * d2;
                        let m1 = u1 * c0 + u0 * d1;
                        let m2 = u2 * c0 + u0 * d2;
                        let n1 = (u1 * u0) * e;
                        let n2 = (u2 * u0) * e;
                        let x1 = b10 - beta * (m1 - beta * n1);
                        let x2 = b20 - beta * (m2 - beta * n2);
                        let x3 = if k + 3 <= i {
                            -beta * ((u0 * u2) * h.at(k + 3, k + 2))
                        } else {
                            0.0
                        };
                        next = Some((x1, x2, x3));
                    }
                    for j in c0..c1 {
                        let (a0, a1, a2) = (h.at(k, j), h.at(k + 1, j), h.at(k + 2, j));
                        let t = ps * a0 + q * a1 + r * a2;
                        h.set(k, j, a0 - t * bp);
                        h.set(k + 1, j, a1 - t * bq);
                        h.set(k + 2, j, a2 - t * br);
                    }
                    if M::FIXED {
                        if k > m {
                            h.set(k, k - 1, -s * xs);
                        }
                        if k > 0 {
                            h.set(k + 1, k - 1, 0.0);
                            h.set(k + 2, k - 1, 0.0);
                        }
                    }
                    for j in r0..r1 {
                        let (a0, a1, a2) = (h.at(j, k), h.at(j, k + 1), h.at(j, k + 2));
                        let t = ps * a0 + q * a1 + r * a2;
                        h.set(j, k, a0 - t * bp);
                        h.set(j, k + 1, a1 - t * bq);
                        h.set(j, k + 2, a2 - t * br);
                    }
                } else {
                    for j in c0..c1 {
                        let (a0, a1) = (h.at(k, j), h.at(k + 1, j));
                        let t = ps * a0 + q * a1;
                        h.set(k, j, a0 - t * bp);
                        h.set(k + 1, j, a1 - t * bq);
                    }
                    if M::FIXED && k > 0 {
                        if k > m {
                            h.set(k, k - 1, -s * xs);
                        }
                        h.set(k + 1, k - 1, 0.0);
                    }
                    let r1 = if M::FIXED { n } else { i + 1 };
                    for j in r0..r1 {
                        let (a0, a1) = (h.at(j, k), h.at(j, k + 1));
                        let t = ps * a0 + q * a1;
                        h.set(j, k, a0 - t * bp);
                        h.set(j, k + 1, a1 - t * bq);
                    }
                }
            }
        }
        if l == i {
            re[i] = h.at(i, i);
            im[i] = 0.0;
            hi -= 1;
        } else {
            let (r1, i1, r2, i2) = lanv2(
                h.at(i - 1, i - 1),
                h.at(i - 1, i),
                h.at(i, i - 1),
                h.at(i, i),
            );
            re[i - 1] = r1;
            im[i - 1] = i1;
            re[i] = r2;
            im[i] = i2;
            hi -= 2;
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "hqr_tests.rs"]
pub(super) mod tests;
