//! Deflation of the batched solver: which subdiagonals are negligible and where each
//! lane's active window starts, with the scalar `eig::hqr`'s tests (LAPACK `dlahqr`):
//! `|h[k][k-1]| <= smlnum` outright, else the relative test against the neighbouring
//! diagonal, then the Ahues-Tisseur refinement. The tests run vectorised over all
//! subdiagonals and lanes into bit masks ([`super::Bits`], one bit per row); the window
//! bookkeeping is per lane.

use super::{Bits, Store};
use crate::kernel::eig::hqr::ULP;
use crate::kernel::minmax::{fmax, fmin};

/// Vectorised part of the deflation search, all lanes and all `k in 1..N` at once:
/// bit `k` of `sml[p]` says `|h[k][k-1]| <= smlnum` (negligible outright), bit `k`
/// of `cand[p]` that it passes the first, cheap relative test of the scalar `hqr`; the
/// Ahues-Tisseur refinement is then applied lazily by [`neg_bits`].
#[inline(always)]
fn neg_masks<S: Store<L>, const L: usize>(
    h: &S,
    lo: &[usize; L],
    hi: &[usize; L],
    smlnum: f64,
) -> ([S::Mask; L], [S::Mask; L]) {
    let n = h.n();
    let zero = S::Mask::ZERO;
    let mut sml = [zero; L];
    let mut cand = [zero; L];
    let mut zt = [zero; L];
    for k in 1..n {
        let bit = S::Mask::bit(k);
        for p in 0..L {
            let hkk1 = h.e(k, k - 1)[p].abs();
            let tst = h.e(k - 1, k - 1)[p].abs() + h.e(k, k)[p].abs();
            sml[p] |= if hkk1 <= smlnum { bit } else { zero };
            cand[p] |= if hkk1 <= ULP * tst { bit } else { zero };
            zt[p] |= if tst == 0.0 { bit } else { zero };
        }
    }
    // Both diagonal entries exactly zero: the scalar test adds the neighbouring
    // subdiagonals (rare, per lane).
    for p in 0..L {
        let mut z = zt[p];
        while z != zero {
            let k = z.tz();
            z &= z - S::Mask::ONE;
            let mut tst = 0.0;
            if k >= lo[p] + 2 {
                tst += h.e(k - 1, k - 2)[p].abs();
            }
            if k + 1 < hi[p] {
                tst += h.e(k + 1, k)[p].abs();
            }
            if h.e(k, k - 1)[p].abs() <= ULP * tst {
                cand[p] |= S::Mask::bit(k);
            } else {
                cand[p] &= !S::Mask::bit(k);
            }
        }
    }
    (sml, cand)
}

/// Ahues-Tisseur test for subdiagonal `k` of lane `p` (as in the scalar `hqr`).
#[inline(always)]
fn at_test<S: Store<L>, const L: usize>(h: &S, p: usize, k: usize, smlnum: f64) -> bool {
    let hkk1 = h.e(k, k - 1)[p].abs();
    let hkk = h.e(k, k)[p].abs();
    let hk1k = h.e(k - 1, k)[p].abs();
    let ab = fmax(hkk1, hk1k);
    let ba = fmin(hkk1, hk1k);
    let dif = (h.e(k - 1, k - 1)[p] - h.e(k, k)[p]).abs();
    let aa = fmax(hkk, dif);
    let bb = fmin(hkk, dif);
    let s = aa + ab;
    ba * (ab / s) <= fmax(smlnum, ULP * (bb * (aa / s)))
}

/// Bit `k` of lane `p`: subdiagonal `k` is negligible by the scalar `hqr`'s tests (the
/// outright and the relative test of [`neg_masks`], then the Ahues-Tisseur test, here
/// for all lanes at once at each `k` where some lane needs it).
#[inline(always)]
pub(super) fn neg_bits<S: Store<L>, const L: usize>(
    h: &S,
    lo: &[usize; L],
    hi: &[usize; L],
    smlnum: f64,
) -> [S::Mask; L] {
    let zero = S::Mask::ZERO;
    let (sml, cand) = neg_masks(h, lo, hi, smlnum);
    let mut need = zero;
    for p in 0..L {
        need |= cand[p] & !sml[p];
    }
    let mut neg = sml;
    while need != zero {
        let k = need.tz();
        need &= need - S::Mask::ONE;
        let bit = S::Mask::bit(k);
        for p in 0..L {
            let t = cand[p] & bit != zero && at_test(h, p, k, smlnum);
            neg[p] |= if t { bit } else { zero };
        }
    }
    neg
}

/// Deflation, all lanes in lockstep, with the scalar `hqr`'s decisions: per lane, the
/// largest `l` in `lo+1..=hi-1` with a negligible subdiagonal (else `lo`) starts the active
/// window; a window of one or two rows deflates (recorded in `one` / `two`, `hi` drops,
/// `lo` and `kdefl` restart), and the search repeats, in rounds, until no lane deflates.
/// Every `h[l][l-1]` found negligible is set to zero, as the scalar code does.
#[inline(always)]
pub(super) fn deflate<S: Store<L>, const L: usize>(
    h: &mut S,
    neg: &[S::Mask; L],
    lo: &mut [usize; L],
    hi: &mut [usize; L],
    kdefl: &mut [usize; L],
    one: &mut [S::Mask; L],
    two: &mut [S::Mask; L],
) {
    let n = h.n();
    let zero = S::Mask::ZERO;
    let mut cut = [zero; L];
    loop {
        let mut changed = false;
        for p in 0..L {
            let live = hi[p] > 0;
            let i = hi[p].saturating_sub(1);
            let window = S::Mask::upto(i) & !S::Mask::upto(lo[p]);
            let c = neg[p] & window;
            let mut l = lo[p];
            for k in 1..n {
                l = if c.has(k) { k } else { l };
            }
            let d1 = live && l == i;
            let d2 = live && l + 1 == i;
            let d = d1 || d2;
            one[p] |= if d1 { S::Mask::bit(i) } else { zero };
            two[p] |= if d2 { S::Mask::bit(i) } else { zero };
            cut[p] |= if live && l > 0 { S::Mask::bit(l) } else { zero };
            hi[p] = if d1 {
                i
            } else if d2 {
                i - 1
            } else {
                hi[p]
            };
            lo[p] = if d { 0 } else { l };
            kdefl[p] = if d { 0 } else { kdefl[p] };
            changed |= d;
        }
        if !changed {
            break;
        }
    }
    // Only the cut subdiagonals (rarely more than one or two per lane): the same entries
    // as a select over every `k` and lane, which on the 6x6 clutch compiled to 7x the
    // instructions (a variable shift per lane and entry).
    for p in 0..L {
        let mut c = cut[p];
        while c != zero {
            let k = c.tz();
            c &= c - S::Mask::ONE;
            h.m(k, k - 1)[p] = 0.0;
        }
    }
}
