//! Diagonal similarity balancing of a dense real square matrix.
//!
//! Computes a diagonal `D` whose entries are powers of two and overwrites `A`
//! with `D^-1 A D`, so that for every index `i` the off-diagonal 1-norms of row
//! `i` and column `i` are within a factor of about 2 of each other
//! (Parlett & Reinsch 1969; EISPACK `balanc`, LAPACK `dgebal` job 'S' without
//! the permutation step).
//!
//! Because every scale factor is a power of two the transformation is exact in
//! floating point: eigenvalues are unchanged, while the Frobenius norm usually
//! drops a lot for badly scaled input, which is what makes the subsequent QR
//! iteration accurate *relative to the balanced norm* instead of the raw one.
//!
//! Termination: at most [`MAX_SWEEPS`] sweeps over the indices; within a sweep
//! each index moves its factor only while the guards borrowed from `dgebal`
//! (scale factor and scaled row/column maxima stay inside
//! `[SFMIN2, SFMAX2]`) hold, so no entry or scale can overflow or underflow
//! through balancing, and NaN/inf input cannot make it loop forever (the result
//! for such input is unspecified but finite in time).

/// Upper bound on balancing sweeps. Parlett-Reinsch converges in a handful of
/// sweeps in practice; the bound only protects against pathological cycling.
pub const MAX_SWEEPS: usize = 64;

/// A sweep only rescales index `i` if it shrinks `c + r` below this fraction
/// of its old value (the `dgebal`/`balanc` choice), which is what guarantees
/// termination in exact arithmetic.
const FACTOR: f64 = 0.95;

// Safe-range guards of LAPACK dgebal (SFMIN1 = safe minimum / precision).
const SFMIN1: f64 = f64::MIN_POSITIVE / f64::EPSILON;
const SFMAX1: f64 = 1.0 / SFMIN1;
const SFMIN2: f64 = SFMIN1 * 2.0;
const SFMAX2: f64 = 1.0 / SFMIN2;

/// Minimal square-matrix access used by the balancing and eigenvalue kernels
/// so that the fixed-size (`[[f64; N]; N]`, fully monomorphised, no stride
/// arithmetic) and the dynamic (row-major slice) entry points share one
/// implementation of each algorithm.
pub(crate) trait SqMat {
    /// Dimension known at compile time: kernels then prefer full-length,
    /// fixed-trip-count loops (unrolled, vectorised, branch-free) over loops
    /// restricted to the active window, when both are correct.
    const FIXED: bool;
    fn dim(&self) -> usize;
    fn at(&self, i: usize, j: usize) -> f64;
    fn set(&mut self, i: usize, j: usize, v: f64);
}

impl<const N: usize> SqMat for [[f64; N]; N] {
    const FIXED: bool = true;
    #[inline(always)]
    fn dim(&self) -> usize {
        N
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[i][j]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self[i][j] = v;
    }
}

/// Row-major `n x n` view of a slice (`a.len() >= n*n` is checked by callers).
pub(crate) struct DynMat<'a> {
    pub(crate) a: &'a mut [f64],
    pub(crate) n: usize,
}

impl SqMat for DynMat<'_> {
    const FIXED: bool = false;
    #[inline(always)]
    fn dim(&self) -> usize {
        self.n
    }
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.n + j]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.a[i * self.n + j] = v;
    }
}

/// Parlett-Reinsch balancing with powers of two (LAPACK dgebal 'S' style, no permutation).
/// Overwrites `a` with D^-1 A D and writes the diagonal of D into `d`. Bounded loop (at most
/// [`MAX_SWEEPS`] sweeps).
pub fn balance<const N: usize>(a: &mut [[f64; N]; N], d: &mut [f64; N]) {
    balance_core(a, Some(&mut d[..]));
}

/// Shared implementation. `d`, when given, must have length `a.dim()`; when it
/// is `None` the cumulative-scale guards of dgebal are skipped (the per-step
/// guards on the matrix entries still apply, so nothing can overflow).
#[inline(always)]
pub(crate) fn balance_core<M: SqMat>(a: &mut M, mut d: Option<&mut [f64]>) {
    let n = a.dim();
    if let Some(d) = d.as_deref_mut() {
        for x in d.iter_mut().take(n) {
            *x = 1.0;
        }
    }
    if n < 2 {
        return;
    }
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            // 1-norms without the diagonal (EISPACK): the diagonal is invariant
            // under the similarity, and 1-norms avoid the square roots of
            // dgebal's 2-norms. ca/ra are the largest magnitudes, used only
            // by the overflow guards.
            let mut c = 0.0f64;
            let mut r = 0.0f64;
            let mut ca = 0.0f64;
            let mut ra = 0.0f64;
            for j in 0..n {
                let cj = a.at(j, i).abs();
                let rj = a.at(i, j).abs();
                ca = ca.max(cj);
                ra = ra.max(rj);
                if j != i {
                    c += cj;
                    r += rj;
                }
            }
            // Also skips NaN norms (comparison false).
            if !(c > 0.0 && r > 0.0) {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            // After scaling by f the column norm is c*f and the row norm r/f;
            // each doubling of f moves their ratio by 4 (radix^2).
            let mut g = r * 0.5;
            while c < g
                && f < SFMAX2
                && c < SFMAX2
                && ca < SFMAX2
                && r > SFMIN2
                && g > SFMIN2
                && ra > SFMIN2
            {
                f *= 2.0;
                c *= 2.0;
                ca *= 2.0;
                r *= 0.5;
                g *= 0.5;
                ra *= 0.5;
            }
            g = c * 0.5;
            while g >= r
                && r < SFMAX2
                && ra < SFMAX2
                && f > SFMIN2
                && c > SFMIN2
                && g > SFMIN2
                && ca > SFMIN2
            {
                f *= 0.5;
                c *= 0.5;
                g *= 0.5;
                ca *= 0.5;
                r *= 2.0;
                ra *= 2.0;
            }
            if c + r >= FACTOR * s {
                continue;
            }
            if let Some(d) = d.as_deref_mut() {
                let di = d[i];
                // Keep the accumulated scale representable.
                if f < 1.0 && di < 1.0 && f * di <= SFMIN1 {
                    continue;
                }
                if f > 1.0 && di > 1.0 && di >= SFMAX1 / f {
                    continue;
                }
                d[i] = di * f;
            }
            changed = true;
            // f is a power of two, so 1/f is exact.
            let g = 1.0 / f;
            for j in 0..n {
                a.set(i, j, a.at(i, j) * g);
            }
            for j in 0..n {
                a.set(j, i, a.at(j, i) * f);
            }
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn norms<const N: usize>(a: &[[f64; N]; N], i: usize) -> (f64, f64) {
        let mut c = 0.0;
        let mut r = 0.0;
        for j in 0..N {
            if j != i {
                c += a[j][i].abs();
                r += a[i][j].abs();
            }
        }
        (c, r)
    }

    #[test]
    fn similarity_is_exact_and_balanced() {
        let mut rng = Rng(0x9e3779b97f4a7c15);
        for _ in 0..500 {
            let mut a0 = [[0.0; 6]; 6];
            let mut dd = [0.0; 6];
            for (i, x) in dd.iter_mut().enumerate() {
                *x = 2f64.powi((rng.next() * 40.0) as i32 + i as i32);
            }
            for i in 0..6 {
                for j in 0..6 {
                    a0[i][j] = rng.next() * dd[i] / dd[j];
                }
            }
            let mut a = a0;
            let mut d = [0.0; 6];
            balance(&mut a, &mut d);
            for i in 0..6 {
                // powers of two
                assert_eq!(d[i].to_bits() & ((1u64 << 52) - 1), 0);
                for j in 0..6 {
                    // exact: D^-1 A0 D
                    assert_eq!(a[i][j], a0[i][j] / d[i] * d[j]);
                }
                let (c, r) = norms(&a, i);
                // Balanced to within radix^2 (plus slack for the 0.95 rule).
                assert!(c <= 4.5 * r && r <= 4.5 * c, "c={c} r={r}");
            }
        }
    }

    #[test]
    fn already_balanced_is_untouched() {
        let a0 = [[1.0, 2.0, 3.0], [2.0, 1.0, 4.0], [3.0, 4.0, 1.0]];
        let mut a = a0;
        let mut d = [0.0; 3];
        balance(&mut a, &mut d);
        assert_eq!(a, a0);
        assert_eq!(d, [1.0; 3]);
    }

    #[test]
    fn zero_rows_and_tiny_sizes() {
        let mut a = [[0.0, 1e10], [0.0, 3.0]];
        let mut d = [0.0; 2];
        balance(&mut a, &mut d);
        assert_eq!(a, [[0.0, 1e10], [0.0, 3.0]]);
        let mut a1 = [[5.0]];
        let mut d1 = [0.0];
        balance(&mut a1, &mut d1);
        assert_eq!((a1, d1), ([[5.0]], [1.0]));
        let mut a0: [[f64; 0]; 0] = [];
        let mut d0: [f64; 0] = [];
        balance(&mut a0, &mut d0);
    }

    #[test]
    fn extreme_ranges_terminate_without_overflow() {
        let mut a = [
            [1.0, 1e300, 0.0],
            [1e-300, 1.0, 1e300],
            [1e-300, 1e-300, 1.0],
        ];
        let mut d = [0.0; 3];
        balance(&mut a, &mut d);
        assert!(a.iter().flatten().all(|x| x.is_finite()));
        assert!(d.iter().all(|x| x.is_finite() && *x > 0.0));
        let mut b = [[f64::MAX, f64::MAX], [f64::MIN_POSITIVE, 4.9e-324]];
        balance(&mut b, &mut [0.0; 2]);
        assert!(b.iter().flatten().all(|x| x.is_finite()));
    }

    #[test]
    fn non_finite_terminates() {
        let mut a = [[f64::NAN, 1.0], [1.0, f64::INFINITY]];
        balance(&mut a, &mut [0.0; 2]);
        let mut b = [
            [1.0, f64::INFINITY, 1.0],
            [1.0, 1.0, f64::NAN],
            [1e-300, 2.0, 1.0],
        ];
        balance(&mut b, &mut [0.0; 3]);
    }
}
