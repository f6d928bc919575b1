//! From eigenvalues to the reported roots (docs/model.md, "Eigenvalues, as reported").
//!
//! Undamped: each eigenvalue `nu` of `M^-1 K` gives the root pair `lambda = +/- sqrt(-nu)`;
//! the reported root is the one with `Im(lambda) > 0`, or, when `lambda` is real (divergence),
//! the one with `Re(lambda) >= 0`. A conjugate pair `nu, conj(nu)` therefore reports two modes
//! at the same frequency with `sigma` and `-sigma` (the stable and unstable partners of a
//! flutter coalescence). `f_hz = Im(lambda) / 2 pi`, `sigma = Re(lambda)` in 1/s.
//!
//! Damped (first-order, `2n` roots): the roots with `Im > 0` are reported; real roots (an
//! overdamped or divergent mode gives two) fill the remaining slots from the largest real
//! part down, so the least stable ones are kept and the stability verdict is unchanged.
//!
//! Modes are ordered by ascending `f_hz`, ties by ascending `sigma`.

/// A point is unstable when `max sigma > STABILITY_RTOL * |lambda|`: round-off near a
/// coalescence (an exceptional point, sensitivity ~ sqrt(eps)) produces spurious real parts
/// of that relative size.
pub const STABILITY_RTOL: f64 = 1e-8;

use super::minmax::fmax;
use super::simd;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// `|a + ib|`: the plain formula where `a^2 + b^2` can neither overflow nor lose digits to
/// underflow (several times faster than libm's `hypot`), `hypot` outside that range.
#[inline]
pub fn abs2(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if (1e-150..=1e150).contains(&m) {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// The damping ratio of the root `sigma + i 2 pi f_hz`: `zeta = -sigma / |lambda|`
/// (negative: unstable; NaN for a NaN root and for `lambda = 0`). `-0.0` is written `0.0`.
#[inline]
pub fn zeta_of(f_hz: f64, sigma: f64) -> f64 {
    -sigma / abs2(TWO_PI * f_hz, sigma) + 0.0
}

/// `zeta[k] := zeta_of(f_hz[k], sigma[k])` (equal lengths), in parallel chunks: the `zeta`
/// column of the long and summary frames.
pub fn zeta_column(f_hz: &[f64], sigma: &[f64], zeta: &mut [f64]) {
    use rayon::prelude::*;
    const STEP: usize = 1 << 14;
    zeta.par_chunks_mut(STEP)
        .zip(f_hz.par_chunks(STEP).zip(sigma.par_chunks(STEP)))
        .for_each(|(z, (f, s))| simd::dispatch(Zeta { f, s, z }));
}

/// The arguments of [`zeta_core`], for [`simd::dispatch`].
struct Zeta<'a> {
    f: &'a [f64],
    s: &'a [f64],
    z: &'a mut [f64],
}

impl simd::Kernel for Zeta<'_> {
    type Out = ();
    #[inline(always)]
    fn run<const FMA: bool>(self) {
        zeta_core(self.f, self.s, self.z);
    }
}

/// [`zeta_of`] of every root, vectorised: the plain formula of [`abs2`] in one branch-free
/// loop, then [`zeta_of`] again for the roots where [`abs2`] takes `hypot` (a modulus
/// outside its plain range, or NaN). Every value is [`zeta_of`]'s, bit for bit.
#[inline(always)]
fn zeta_core(f: &[f64], s: &[f64], z: &mut [f64]) {
    let n = z.len().min(f.len()).min(s.len());
    let (f, s, z) = (&f[..n], &s[..n], &mut z[..n]);
    let plain = |a: f64, b: f64| (1e-150..=1e150).contains(&a.abs().max(b.abs()));
    let mut rare = false;
    for k in 0..n {
        let (a, b) = (TWO_PI * f[k], s[k]);
        rare |= !plain(a, b);
        z[k] = -b / (a * a + b * b).sqrt() + 0.0;
    }
    if rare {
        for k in 0..n {
            if !plain(TWO_PI * f[k], s[k]) {
                z[k] = zeta_of(f[k], s[k]);
            }
        }
    }
}

/// Principal square root of `a + ib` (`Re >= 0`), without overflow for large arguments.
#[inline]
pub fn csqrt(a: f64, b: f64) -> (f64, f64) {
    if a == 0.0 && b == 0.0 {
        return (0.0, b);
    }
    let t = ((a.abs() + abs2(a, b)) * 0.5).sqrt();
    if a >= 0.0 {
        (t, b / (2.0 * t))
    } else {
        (b.abs() / (2.0 * t), t.copysign(b))
    }
}

/// The reported root `(sigma, omega)` for one eigenvalue `nu = re + i im` of `M^-1 K`.
#[inline]
pub fn root_from_nu(re: f64, im: f64) -> (f64, f64) {
    let (s, w) = csqrt(-re, -im);
    // `+ 0.0` turns the -0.0 of a negated zero into 0.0 for clean output.
    if w > 0.0 || (w == 0.0 && s >= 0.0) {
        (s + 0.0, w + 0.0)
    } else {
        (-s + 0.0, -w + 0.0)
    }
}

/// Sort `(f, s)` pairs by ascending `f`, ties by `s` (insertion sort: n is small).
#[inline]
fn sort_modes(f: &mut [f64], s: &mut [f64]) {
    for i in 1..f.len() {
        let (fi, si) = (f[i], s[i]);
        let mut j = i;
        while j > 0 && (f[j - 1] > fi || (f[j - 1] == fi && s[j - 1] > si)) {
            f[j] = f[j - 1];
            s[j] = s[j - 1];
            j -= 1;
        }
        f[j] = fi;
        s[j] = si;
    }
}

/// Reported `(f_hz, sigma)` from the eigenvalues `nu` of `M^-1 K`, sorted.
#[inline]
pub fn report_undamped(nu_re: &[f64], nu_im: &[f64], f_hz: &mut [f64], sigma: &mut [f64]) {
    for k in 0..nu_re.len() {
        let (s, w) = root_from_nu(nu_re[k], nu_im[k]);
        f_hz[k] = w / TWO_PI;
        sigma[k] = s;
    }
    sort_modes(f_hz, sigma);
}

/// [`report_undamped`] for the first `k` of `L` lanes of six eigenvalues each (the batched
/// solver's output), written to `f_hz[6 p..6 p + 6]`, `sigma[..]` of lane `p`; bit for bit
/// the same values, computed across lanes without branches (so the loops vectorise) and
/// sorted by a 12-comparator sorting network instead of insertion sort. A lane with an
/// eigenvalue outside `1e-150..1e150` in magnitude goes through [`report_undamped`]
/// (overflow-safe `hypot`).
pub fn report_undamped_lanes<const L: usize>(
    nu_re: &[[f64; 6]; L],
    nu_im: &[[f64; 6]; L],
    k: usize,
    f_hz: &mut [f64],
    sigma: &mut [f64],
) {
    simd::dispatch(Report {
        nu_re,
        nu_im,
        k,
        f_hz,
        sigma,
    });
}

/// The arguments of [`report_undamped_lanes`], for [`simd::dispatch`]: the loop form on
/// every path, hand-written intrinsics on AVX-512.
struct Report<'a, const L: usize> {
    nu_re: &'a [[f64; 6]; L],
    nu_im: &'a [[f64; 6]; L],
    k: usize,
    f_hz: &'a mut [f64],
    sigma: &'a mut [f64],
}

impl<const L: usize> simd::Kernel for Report<'_, L> {
    type Out = ();
    #[inline(always)]
    fn run<const FMA: bool>(self) {
        report_lanes_core(self.nu_re, self.nu_im, self.k, self.f_hz, self.sigma);
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn run_avx512(self) {
        // SAFETY: the caller guarantees AVX-512F (trait contract).
        unsafe { report_lanes_avx512(self.nu_re, self.nu_im, self.k, self.f_hz, self.sigma) }
    }
}

/// [`report_lanes_core`] in AVX-512 intrinsics, 8 lanes per vector: the same operations
/// in the same order (so the same bits; no FMA), but the compiler's own vectorisation of
/// the loop form kept its per-mode `real` test and parts of the sort scalar. Lane counts
/// that are not a multiple of 8 take the loop form.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn report_lanes_avx512<const L: usize>(
    nu_re: &[[f64; 6]; L],
    nu_im: &[[f64; 6]; L],
    k: usize,
    f_hz: &mut [f64],
    sigma: &mut [f64],
) {
    use std::arch::x86_64::*;
    if !L.is_multiple_of(8) {
        report_lanes_core(nu_re, nu_im, k, f_hz, sigma);
        return;
    }
    let k = k.min(L);
    assert!(f_hz.len() >= 6 * k && sigma.len() >= 6 * k);
    let idx = _mm512_set_epi64(42, 36, 30, 24, 18, 12, 6, 0);
    let sign = _mm512_set1_epi64(i64::MIN);
    let neg = |x: __m512d| _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(x), sign));
    let zero = _mm512_setzero_pd();
    let (lo, hi) = (_mm512_set1_pd(1e-150), _mm512_set1_pd(1e150));
    let (half, two, two_pi) = (
        _mm512_set1_pd(0.5),
        _mm512_set1_pd(2.0),
        _mm512_set1_pd(TWO_PI),
    );
    let mut rare = [0u8; L];
    for v in 0..L / 8 {
        let live: __mmask8 = if k >= 8 * (v + 1) {
            0xff
        } else if k > 8 * v {
            ((1u16 << (k - 8 * v)) - 1) as u8
        } else {
            break;
        };
        let mut f = [zero; 6];
        let mut sg = [zero; 6];
        let mut out_of_range: __mmask8 = 0;
        for m in 0..6 {
            // SAFETY: lanes 8v..8v+8 of mode m sit at offsets 48v + m + 6i, i < 8, of the
            // L x 6 arrays (in bounds since 8v + 8 <= L).
            let (nr, ni) = unsafe {
                (
                    _mm512_i64gather_pd::<8>(
                        idx,
                        nu_re.as_ptr().cast::<f64>().add(48 * v + m).cast(),
                    ),
                    _mm512_i64gather_pd::<8>(
                        idx,
                        nu_im.as_ptr().cast::<f64>().add(48 * v + m).cast(),
                    ),
                )
            };
            let (a, b) = (neg(nr), neg(ni));
            let (aa, ab) = (_mm512_abs_pd(a), _mm512_abs_pd(b));
            // fmax(|a|, |b|): |a| where |a| > |b| or |b| is NaN
            let pick_a = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(aa, ab)
                | _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(ab, ab);
            let big = _mm512_mask_blend_pd(pick_a, ab, aa);
            let inr = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(big, lo)
                & _mm512_cmp_pd_mask::<_CMP_LE_OQ>(big, hi);
            out_of_range |= !inr & _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(big, zero);
            // csqrt(a, b) as `report_lanes_core`; a real nu (b == 0 in every lane) skips
            // the first square root and the division, which give the same bits there.
            let real = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(ni, zero) == 0xff;
            let r = if real {
                aa
            } else {
                _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(a, a), _mm512_mul_pd(b, b)))
            };
            let t = _mm512_sqrt_pd(_mm512_mul_pd(_mm512_add_pd(aa, r), half));
            let q = if real {
                b
            } else {
                _mm512_div_pd(b, _mm512_mul_pd(two, t))
            };
            let pos = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(a, zero);
            let is0 = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a, zero)
                & _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(b, zero);
            let t_sb = _mm512_castsi512_pd(_mm512_or_si512(
                _mm512_castpd_si512(t),
                _mm512_and_si512(_mm512_castpd_si512(b), sign),
            ));
            let re = _mm512_mask_blend_pd(pos, _mm512_abs_pd(q), t);
            let re = _mm512_mask_blend_pd(is0, re, zero);
            let im = _mm512_mask_blend_pd(pos, t_sb, q);
            let im = _mm512_mask_blend_pd(is0, im, b);
            let keep = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(im, zero)
                | (_mm512_cmp_pd_mask::<_CMP_EQ_OQ>(im, zero)
                    & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(re, zero));
            let re = _mm512_mask_blend_pd(keep, neg(re), re);
            let im = _mm512_mask_blend_pd(keep, neg(im), im);
            f[m] = _mm512_div_pd(_mm512_add_pd(im, zero), two_pi);
            sg[m] = _mm512_add_pd(re, zero);
        }
        for (i, j) in SORT6 {
            let swap = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(f[i], f[j])
                | (_mm512_cmp_pd_mask::<_CMP_EQ_OQ>(f[i], f[j])
                    & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(sg[i], sg[j]));
            let (fi, si, fj, sj) = (f[i], sg[i], f[j], sg[j]);
            f[i] = _mm512_mask_blend_pd(swap, fi, fj);
            sg[i] = _mm512_mask_blend_pd(swap, si, sj);
            f[j] = _mm512_mask_blend_pd(swap, fj, fi);
            sg[j] = _mm512_mask_blend_pd(swap, sj, si);
        }
        for m in 0..6 {
            // SAFETY: the live lanes p < k write f_hz[6p + m], sigma[6p + m], inside the
            // asserted 6k values.
            unsafe {
                _mm512_mask_i64scatter_pd::<8>(
                    f_hz.as_mut_ptr().add(48 * v + m).cast(),
                    live,
                    idx,
                    f[m],
                );
                _mm512_mask_i64scatter_pd::<8>(
                    sigma.as_mut_ptr().add(48 * v + m).cast(),
                    live,
                    idx,
                    sg[m],
                );
            }
        }
        for (i, r) in rare[8 * v..8 * v + 8].iter_mut().enumerate() {
            *r = (out_of_range >> i) & 1;
        }
    }
    for p in 0..k {
        if rare[p] != 0 {
            report_undamped(
                &nu_re[p],
                &nu_im[p],
                &mut f_hz[6 * p..6 * p + 6],
                &mut sigma[6 * p..6 * p + 6],
            );
        }
    }
}

#[inline(always)]
fn report_lanes_core<const L: usize>(
    nu_re: &[[f64; 6]; L],
    nu_im: &[[f64; 6]; L],
    k: usize,
    f_hz: &mut [f64],
    sigma: &mut [f64],
) {
    let (mut f, mut s) = ([[0.0f64; L]; 6], [[0.0f64; L]; 6]);
    let mut rare = [false; L];
    for m in 0..6 {
        // A real nu (b = 0, every stable mode of an undamped point) needs neither the
        // first square root nor the division, when no lane of this mode needs them:
        // in range sqrt(a * a) is |a| exactly and b / (2 t) is b (a signed zero), so the
        // values stay bit for bit those of `csqrt`. Both are per-mode vector branches;
        // they save ~1/3 of the divide/sqrt-unit work on a typical map.
        let real = (0..L).all(|p| nu_im[p][m] == 0.0);
        for p in 0..L {
            let (a, b) = (-nu_re[p][m], -nu_im[p][m]);
            let big = fmax(a.abs(), b.abs());
            rare[p] |= !(1e-150..=1e150).contains(&big) && big != 0.0;
            // csqrt(a, b), branch-free: same operations as `csqrt` in range.
            let r = if real {
                a.abs()
            } else {
                (a * a + b * b).sqrt()
            };
            let t = ((a.abs() + r) * 0.5).sqrt();
            let q = if real { b } else { b / (2.0 * t) };
            let pos = a >= 0.0;
            let zero = a == 0.0 && b == 0.0;
            let re = if zero {
                0.0
            } else if pos {
                t
            } else {
                q.abs()
            };
            let im = if zero {
                b
            } else if pos {
                q
            } else {
                t.copysign(b)
            };
            // root_from_nu's choice of the reported root of the pair
            let keep = im > 0.0 || (im == 0.0 && re >= 0.0);
            let (re, im) = if keep { (re, im) } else { (-re, -im) };
            f[m][p] = (im + 0.0) / TWO_PI;
            s[m][p] = re + 0.0;
        }
    }
    for (i, j) in SORT6 {
        for p in 0..L {
            let (fi, si, fj, sj) = (f[i][p], s[i][p], f[j][p], s[j][p]);
            let swap = fi > fj || (fi == fj && si > sj);
            f[i][p] = if swap { fj } else { fi };
            s[i][p] = if swap { sj } else { si };
            f[j][p] = if swap { fi } else { fj };
            s[j][p] = if swap { si } else { sj };
        }
    }
    for p in 0..k {
        let (fo, so) = (&mut f_hz[6 * p..6 * p + 6], &mut sigma[6 * p..6 * p + 6]);
        if rare[p] {
            report_undamped(&nu_re[p], &nu_im[p], fo, so);
        } else {
            for m in 0..6 {
                fo[m] = f[m][p];
                so[m] = s[m][p];
            }
        }
    }
}

/// An optimal sorting network for 6 keys (12 compare-exchanges, depth 5; Knuth TAOCP 5.3.4).
const SORT6: [(usize, usize); 12] = [
    (0, 5),
    (1, 3),
    (2, 4),
    (1, 2),
    (3, 4),
    (0, 3),
    (2, 5),
    (0, 1),
    (2, 3),
    (4, 5),
    (1, 2),
    (3, 4),
];

/// Reported `(f_hz, sigma)` from the `2n` roots `lambda` of a first-order problem, sorted.
/// `f_hz` and `sigma` have length `n`.
pub fn report_first_order(l_re: &[f64], l_im: &[f64], f_hz: &mut [f64], sigma: &mut [f64]) {
    let n = f_hz.len();
    let mut k = 0;
    for i in 0..l_re.len() {
        if l_im[i] > 0.0 && k < n {
            f_hz[k] = l_im[i] / TWO_PI;
            sigma[k] = l_re[i];
            k += 1;
        }
    }
    if k < n {
        // Real roots, largest first: at most 2n of them, so a small selection loop will do.
        let mut taken = [false; 64];
        let mut taken_vec;
        let taken: &mut [bool] = if l_re.len() <= 64 {
            &mut taken[..l_re.len()]
        } else {
            taken_vec = vec![false; l_re.len()];
            &mut taken_vec
        };
        while k < n {
            let mut best: Option<usize> = None;
            for i in 0..l_re.len() {
                if l_im[i] == 0.0 && !taken[i] && best.is_none_or(|b| l_re[i] > l_re[b]) {
                    best = Some(i);
                }
            }
            match best {
                Some(b) => {
                    taken[b] = true;
                    f_hz[k] = 0.0;
                    sigma[k] = l_re[b];
                }
                None => {
                    f_hz[k] = f64::NAN;
                    sigma[k] = f64::NAN;
                }
            }
            k += 1;
        }
    }
    sort_modes(f_hz, sigma);
    order_frequency_ties(f_hz, sigma);
}

/// Frequencies closer than this fraction of a point's largest `|lambda|` count as equal
/// when modes are ordered, so such a run is ordered by `sigma`. Under mass-proportional
/// damping (`C = alpha M`) the two partners of a flutter pair have exactly equal
/// `Im(lambda)`; the QR returns them a few ulps apart in either order, and without this the
/// stable and unstable partner would swap `mode` slots from point to point.
pub const FREQ_TIE_RTOL: f64 = 1e-10;

/// Within runs of frequency-sorted modes whose neighbours differ by at most
/// `FREQ_TIE_RTOL * max |lambda|`, order by ascending `sigma` (deterministic, stable).
/// Such a run is one frequency in exact arithmetic: only the `sigma` values are reordered,
/// the computed frequencies stay ascending, so a root's `f_hz` may move by up to the run's
/// width (<= `FREQ_TIE_RTOL` relative) and `f_hz` stays sorted to the bit.
fn order_frequency_ties(f: &[f64], s: &mut [f64]) {
    let scale = f
        .iter()
        .zip(s.iter())
        .map(|(&f, &s)| abs2(TWO_PI * f, s))
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max);
    let tol = FREQ_TIE_RTOL * scale / TWO_PI;
    let n = f.len();
    let mut a = 0;
    while a < n {
        let mut b = a + 1;
        while b < n && f[b] - f[b - 1] <= tol {
            b += 1;
        }
        for i in a + 1..b {
            let mut j = i;
            while j > a && s[j - 1] > s[j] {
                s.swap(j - 1, j);
                j -= 1;
            }
        }
        a = b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csqrt_squares_back() {
        for &(a, b) in &[
            (1.0, 0.0),
            (-1.0, 0.0),
            (-4.0, 1e-9),
            (3.0, -4.0),
            (-3.0, -4.0),
            (0.0, 2.0),
        ] {
            let (x, y) = csqrt(a, b);
            assert!(x >= 0.0);
            assert!((x * x - y * y - a).abs() < 1e-12 * (1.0 + a.abs()));
            assert!((2.0 * x * y - b).abs() < 1e-12 * (1.0 + b.abs()));
        }
    }

    #[test]
    fn root_convention() {
        // Positive real nu: pure oscillation at sqrt(nu).
        assert_eq!(root_from_nu(4.0, 0.0), (0.0, 2.0));
        // Negative real nu: divergence, report the growing root.
        assert_eq!(root_from_nu(-4.0, 0.0), (2.0, 0.0));
        // A conjugate pair gives sigma and -sigma at one frequency.
        let (s1, w1) = root_from_nu(100.0, 10.0);
        let (s2, w2) = root_from_nu(100.0, -10.0);
        assert!(w1 > 0.0 && (w1 - w2).abs() < 1e-14 && (s1 + s2).abs() < 1e-14 && s1 != 0.0);
        // lambda^2 = -nu
        assert!((s1 * s1 - w1 * w1 + 100.0).abs() < 1e-12 && (2.0 * s1 * w1 + 10.0).abs() < 1e-12);
    }

    /// 0-1 principle: a comparator network sorts every input iff it sorts all 2^6 0-1 inputs.
    #[test]
    fn sort6_network_sorts() {
        for bits in 0u32..64 {
            let mut v: Vec<u32> = (0..6).map(|i| (bits >> i) & 1).collect();
            for (i, j) in SORT6 {
                if v[i] > v[j] {
                    v.swap(i, j);
                }
            }
            assert!(v.windows(2).all(|w| w[0] <= w[1]), "{bits:06b}");
        }
    }

    /// The lane-parallel report is bit-identical to the scalar one, including conjugate
    /// pairs, repeated values, zeros, negative (divergent) nu and out-of-range magnitudes.
    #[test]
    fn lanes_report_matches_scalar_bitwise() {
        // one vector, and four with the live lanes ending inside any of them
        lanes_report_case::<8>();
        lanes_report_case::<32>();
    }

    fn lanes_report_case<const L: usize>() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for round in 0..500 {
            let (mut re, mut im) = ([[0.0f64; 6]; L], [[0.0f64; 6]; L]);
            for p in 0..L {
                let scale = match (round + p) % 7 {
                    0 => 1e200,
                    1 => 1e-200,
                    _ => 1e7,
                };
                let mut m = 0;
                while m < 6 {
                    let (a, b) = (rnd() * scale, rnd() * scale);
                    match (round + p + m) % 7 {
                        // purely imaginary nu (a = 0, b != 0), both signs of zero
                        5 => (re[p][m], im[p][m]) = (0.0, b),
                        6 => (re[p][m], im[p][m]) = (-0.0, b),
                        0 if m < 5 => {
                            re[p][m] = a;
                            im[p][m] = b;
                            re[p][m + 1] = a;
                            im[p][m + 1] = -b;
                            m += 2;
                            continue;
                        }
                        1 => (re[p][m], im[p][m]) = (0.0, 0.0),
                        2 => (re[p][m], im[p][m]) = (-a.abs(), 0.0),
                        3 if m > 0 => (re[p][m], im[p][m]) = (re[p][m - 1], im[p][m - 1]),
                        _ => (re[p][m], im[p][m]) = (a, 0.0),
                    }
                    m += 1;
                }
            }
            if round % 3 == 0 {
                // Modes real in every lane (the per-mode fast path), with both zero signs.
                for p in 0..L {
                    for m in 0..4 {
                        im[p][m] = if (p + m) % 2 == 0 { 0.0 } else { -0.0 };
                    }
                }
            }
            let k = 1 + round % L;
            let (mut f1, mut s1) = (vec![0.0; 6 * L], vec![0.0; 6 * L]);
            report_undamped_lanes(&re, &im, k, &mut f1, &mut s1);
            let (mut f2, mut s2) = (vec![0.0; 6 * L], vec![0.0; 6 * L]);
            report_lanes_core(&re, &im, k, &mut f2, &mut s2);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&f1),
                bits(&f2),
                "dispatched and baseline builds differ"
            );
            assert_eq!(
                bits(&s1),
                bits(&s2),
                "dispatched and baseline builds differ"
            );
            for p in 0..k {
                let (mut f0, mut s0) = ([0.0; 6], [0.0; 6]);
                report_undamped(&re[p], &im[p], &mut f0, &mut s0);
                for m in 0..6 {
                    assert_eq!(
                        f0[m].to_bits(),
                        f1[6 * p + m].to_bits(),
                        "f {round} {p} {m}"
                    );
                    assert_eq!(
                        s0[m].to_bits(),
                        s1[6 * p + m].to_bits(),
                        "s {round} {p} {m}"
                    );
                }
            }
        }
    }

    /// A flutter pair under `C = alpha M`: equal frequencies up to round-off in either order;
    /// the stable partner is always reported first.
    #[test]
    fn near_equal_frequencies_are_ordered_by_sigma() {
        let w = 2800.0;
        for (d1, d2) in [(0.0, 1e-12), (1e-12, 0.0), (0.0, 0.0)] {
            let re = [
                -1.0 + 40.0,
                -1.0 - 40.0,
                -1.0 + 40.0,
                -1.0 - 40.0,
                -3.0,
                -3.0,
            ];
            let im = [w + d1, w + d2, -(w + d1), -(w + d2), 900.0, -900.0];
            let (mut f, mut s) = ([0.0; 3], [0.0; 3]);
            report_first_order(&re, &im, &mut f, &mut s);
            assert_eq!(s, [-3.0, -41.0, 39.0], "{d1} {d2}");
            assert!(f[0] < f[1] && f[1] <= f[2] && f[2] - f[1] < 1e-9);
        }
        // genuinely different frequencies keep frequency order whatever sigma says
        let re = [5.0, -5.0, 5.0, -5.0];
        let im = [1000.0, 1000.1, -1000.0, -1000.1];
        let (mut f, mut s) = ([0.0; 2], [0.0; 2]);
        report_first_order(&re, &im, &mut f, &mut s);
        assert_eq!(s, [5.0, -5.0]);
    }

    #[test]
    fn first_order_keeps_least_stable_real_roots() {
        let re = [-1.0, -1.0, -5.0, -0.5];
        let im = [3.0, -3.0, 0.0, 0.0];
        let (mut f, mut s) = ([0.0; 2], [0.0; 2]);
        report_first_order(&re, &im, &mut f, &mut s);
        assert_eq!(s, [-0.5, -1.0]);
        assert_eq!(f[0], 0.0);
        assert!((f[1] - 3.0 / TWO_PI).abs() < 1e-15);
    }

    #[test]
    fn zeta_of_roots() {
        let w = TWO_PI * 100.0;
        let z = zeta_of(100.0, -0.01 * w / (1.0f64 - 1e-4).sqrt());
        assert!((z - 0.01).abs() < 1e-15, "{z}");
        assert!(zeta_of(100.0, 5.0) < 0.0);
        assert_eq!(zeta_of(100.0, 0.0).to_bits(), 0.0f64.to_bits());
        assert!(zeta_of(0.0, 0.0).is_nan() && zeta_of(f64::NAN, f64::NAN).is_nan());
        assert_eq!(zeta_of(0.0, -3.0), 1.0);
        let mut f: Vec<f64> = (0..40000).map(|k| k as f64).collect();
        let mut s: Vec<f64> = (0..40000).map(|k| -(k as f64) * 1e-3).collect();
        // roots outside the plain range of `abs2` (the vectorised column redoes them)
        let odd = [f64::NAN, 0.0, 1e200, -1e-200, f64::INFINITY, 5e-324, -0.0];
        for (k, (&a, &b)) in odd.iter().zip(odd.iter().rev()).enumerate() {
            (f[7 * k + 3], s[7 * k + 3]) = (a, b);
            (f[20000 + k], s[20000 + k]) = (b, 1.0);
            (f[39990 + k], s[39990 + k]) = (1.0, a);
        }
        let mut z = vec![0.0; f.len()];
        zeta_column(&f, &s, &mut z);
        assert!((0..f.len()).all(|k| z[k].to_bits() == zeta_of(f[k], s[k]).to_bits()));
    }
}
