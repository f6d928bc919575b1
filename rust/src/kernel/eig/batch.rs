//! Eigenvalues of `L` independent small real nonsymmetric matrices at once.
//!
//! Same algorithm as [`super::hqr::eigvals`] (non-finite check, Parlett-Reinsch
//! balancing, power-of-two range scaling, Householder Hessenberg, Francis
//! double-shift QR with the Ahues-Tisseur deflation test, exceptional shifts and
//! `dlanv2` 2x2 blocks), but the QR phase runs on all `L` matrices together in
//! structure-of-arrays layout `h[i][j][lane]`, so that the serial dependency chains
//! of the `L` bulge chases (one square root and one division per reflector)
//! interleave and the row/column updates vectorise across lanes.
//!
//! Lane-wise deflation: every lane keeps its own active window `l..=i`, sweep
//! budget and exceptional-shift counter. A batched sweep runs the union of the
//! windows; at step `k` a lane whose window does not contain `k` applies the
//! identity (its reflector vector is multiplied by 0, so its entries are not
//! changed at all), and a lane at its last step uses a 2x2 reflector (third
//! component 0). Lane predicates are f64 compares and selects, so the per-step
//! set-up vectorises too; deflation tests run vectorised over all subdiagonals
//! and lanes (bit masks), shifts and first columns are vectorised with rare paths
//! (over/underflow guards) taken only when some lane needs them; the remaining
//! per-lane scalar work is the deflation bookkeeping and `dlanv2`. Balancing and
//! the Hessenberg reduction also run in SoA form (per lane the same decisions and
//! arithmetic as the scalar path).
//!
//! Differences to the scalar path: the bulge always starts at the top of the
//! active window (no search for two small consecutive subdiagonals), the next
//! bulge is read back from the matrix (no closed form), updates are restricted to
//! the union of the lanes' windows, and the AVX2 path fuses multiply-adds (FMA);
//! eigenvalues therefore agree with [`super::hqr::eigvals`] to rounding, not bit
//! for bit. A lane's result never depends on the other lanes' contents.
//!
//! Lanes are independent: a NaN/inf, all-zero or non-convergent lane only sets its
//! own `ok[lane] = false` and never affects the others.

use super::hqr::{
    lanv2, pow2, range_factor, BIG, SMALL, SS_HI, SS_LO, SWEEPS_PER_N, ULP, V_HI, V_LO,
};
use crate::kernel::minmax::{fmax, fmin};

// Same constants as `super::balance` (LAPACK dgebal safe-range guards).
const MAX_SWEEPS: usize = super::balance::MAX_SWEEPS;
const FACTOR: f64 = 0.95;
const SFMIN1: f64 = f64::MIN_POSITIVE / f64::EPSILON;
const SFMIN2: f64 = SFMIN1 * 2.0;
const SFMAX2: f64 = 1.0 / SFMIN2;

/// Eigenvalues of `L` general real `N x N` matrices (row-major `a[lane][i][j]`);
/// `a` may be overwritten (callers must not rely on its contents afterwards).
///
/// For every lane, on success `ok[lane] = true` and `re[lane]`, `im[lane]` hold the
/// `N` eigenvalues (complex ones as exact conjugate pairs in adjacent slots, order
/// unspecified), with the accuracy of [`super::hqr::eigvals`]. `ok[lane] = false`
/// (and `re`/`im` of that lane unspecified) if the lane's input has a NaN/inf entry
/// or its QR iteration exceeds `30*N` sweeps. Never panics, never allocates.
///
/// The code path is chosen at run time ([`Path::best`]: AVX-512, else AVX2+FMA, else the
/// portable build; cached CPUID checks). Measured on a Sapphire Rapids VM
/// (`cargo bench --manifest-path bench/kernel/Cargo.toml`): the AVX-512 path wants
/// `L = 16` or `32` (with `L = 8` it is slower than AVX2), the AVX2 path `L = 8`-`16`.
/// `L = 1` works but is slower than the scalar solver.
pub fn eigvals_batch<const N: usize, const L: usize>(
    a: &mut [[[f64; N]; N]; L],
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    eigvals_batch_on(Path::best(), a, re, im, ok);
}

/// A code path of the batched solver. All paths run the same algorithm; they differ in
/// the instruction set the compiler may use (and FMA contracts rounding, so the FMA paths
/// agree with [`Path::Portable`] to rounding, not bit for bit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// Baseline x86-64 / any target: no FMA, auto-vectorised for the build target.
    Portable,
    /// AVX2 + FMA (256-bit vectors).
    Avx2,
    /// AVX-512F/VL + FMA (512-bit vectors: one register holds 8 lanes; use `L >= 16`).
    Avx512,
}

impl Path {
    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            Path::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Path::Avx512 => {
                Path::Avx2.available()
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The fastest available path (the order was decided by
    /// `cargo bench --manifest-path bench/kernel/Cargo.toml`).
    pub fn best() -> Path {
        PATH_ORDER
            .iter()
            .copied()
            .find(|p| p.available())
            .unwrap_or(Path::Portable)
    }
}

/// Preference order of the run-time dispatch.
const PATH_ORDER: [Path; 3] = [Path::Avx512, Path::Avx2, Path::Portable];

/// [`eigvals_batch`] on a chosen code path; an unavailable path falls back to
/// [`Path::Portable`] (never executes instructions the CPU lacks).
pub fn eigvals_batch_on<const N: usize, const L: usize>(
    path: Path,
    a: &mut [[[f64; N]; N]; L],
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    let mut h = SoaBatch(std::array::from_fn(|i| {
        std::array::from_fn(|j| std::array::from_fn(|p| a[p][i][j]))
    }));
    eigvals_soa_on(path, &mut h, re, im, ok);
}

/// [`eigvals_batch_on`] for matrices already in SoA layout (lane `p` is `h.0[i][j][p]`);
/// destroys `h`. Same results, bit for bit, as the row-major entry on the same path.
pub fn eigvals_soa_on<const N: usize, const L: usize>(
    path: Path,
    h: &mut SoaBatch<N, L>,
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if path != Path::Portable && path.available() {
            match path {
                // SAFETY: `available()` checked the CPU features the functions enable.
                Path::Avx512 => unsafe { soa_avx512::<N, L>(h, re, im, ok) },
                _ => unsafe { soa_avx2::<N, L>(h, re, im, ok) },
            }
            return;
        }
    }
    let _ = path;
    soa_core::<N, L, false>(&mut h.0, re, im, ok);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn soa_avx2<const N: usize, const L: usize>(
    h: &mut SoaBatch<N, L>,
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    soa_core::<N, L, true>(&mut h.0, re, im, ok);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
fn soa_avx512<const N: usize, const L: usize>(
    h: &mut SoaBatch<N, L>,
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    soa_core::<N, L, true>(&mut h.0, re, im, ok);
}

/// `a * b + c`, fused when `FMA` (only instantiated where the target has FMA).
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// [`eigvals_batch`] without run-time feature dispatch: always the portable code
/// (no FMA), so results are bit-identical on every x86-64 CPU (tests, benchmarks,
/// reproducibility).
pub fn eigvals_batch_portable<const N: usize, const L: usize>(
    a: &mut [[[f64; N]; N]; L],
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    eigvals_batch_on(Path::Portable, a, re, im, ok);
}

/// Parlett-Reinsch balancing of all lanes at once (SoA): per lane exactly the
/// decisions and arithmetic of `super::balance::balance_core(a, None)`. The while loops that find
/// each scale factor run as long as some lane still moves its factor (masked);
/// sweeps repeat while some lane changed (a lane that did not change is a fixed
/// point, so further sweeps leave it untouched), at most `MAX_SWEEPS` times.
#[inline(always)]
fn balance_soa<const N: usize, const L: usize>(h: &mut Soa<N, L>) -> bool {
    let mut ever = false;
    if N < 2 {
        return ever;
    }
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..N {
            let mut c = [0.0f64; L];
            let mut r = [0.0f64; L];
            for j in 0..N {
                if j != i {
                    for p in 0..L {
                        c[p] += h[j][i][p].abs();
                        r[p] += h[i][j][p].abs();
                    }
                }
            }
            let mut live = [false; L];
            let mut s = [0.0f64; L];
            let mut f = [1.0f64; L];
            let mut g = [0.0f64; L];
            let mut moves = false;
            for p in 0..L {
                live[p] = c[p] > 0.0 && r[p] > 0.0;
                s[p] = c[p] + r[p];
                g[p] = r[p] * 0.5;
                // Either scaling loop below can start (its first test without the
                // range guards): else no factor moves and this row is left as it is.
                moves |= live[p] && (c[p] < g[p] || c[p] * 0.5 >= r[p]);
            }
            if !moves {
                continue;
            }
            // The row and column maxima only enter the range guards.
            let mut ca = [0.0f64; L];
            let mut ra = [0.0f64; L];
            for j in 0..N {
                for p in 0..L {
                    ca[p] = fmax(ca[p], h[j][i][p].abs());
                    ra[p] = fmax(ra[p], h[i][j][p].abs());
                }
            }
            loop {
                let mut go = [false; L];
                let mut more = false;
                for p in 0..L {
                    go[p] = live[p]
                        && c[p] < g[p]
                        && f[p] < SFMAX2
                        && c[p] < SFMAX2
                        && ca[p] < SFMAX2
                        && r[p] > SFMIN2
                        && g[p] > SFMIN2
                        && ra[p] > SFMIN2;
                    more |= go[p];
                }
                if !more {
                    break;
                }
                for p in 0..L {
                    let (up, dn) = if go[p] { (2.0, 0.5) } else { (1.0, 1.0) };
                    f[p] *= up;
                    c[p] *= up;
                    ca[p] *= up;
                    r[p] *= dn;
                    g[p] *= dn;
                    ra[p] *= dn;
                }
            }
            for p in 0..L {
                g[p] = c[p] * 0.5;
            }
            loop {
                let mut go = [false; L];
                let mut more = false;
                for p in 0..L {
                    go[p] = live[p]
                        && g[p] >= r[p]
                        && r[p] < SFMAX2
                        && ra[p] < SFMAX2
                        && f[p] > SFMIN2
                        && c[p] > SFMIN2
                        && g[p] > SFMIN2
                        && ca[p] > SFMIN2;
                    more |= go[p];
                }
                if !more {
                    break;
                }
                for p in 0..L {
                    let (up, dn) = if go[p] { (2.0, 0.5) } else { (1.0, 1.0) };
                    f[p] *= dn;
                    c[p] *= dn;
                    g[p] *= dn;
                    ca[p] *= dn;
                    r[p] *= up;
                    ra[p] *= up;
                }
            }
            let mut fi = [1.0f64; L];
            let mut chg = false;
            for p in 0..L {
                let apply = live[p] && c[p] + r[p] < FACTOR * s[p];
                if !apply {
                    f[p] = 1.0;
                }
                chg |= apply;
                fi[p] = 1.0 / f[p];
            }
            if !chg {
                continue;
            }
            changed = true;
            ever = true;
            for j in 0..N {
                for p in 0..L {
                    h[i][j][p] *= fi[p];
                }
            }
            for j in 0..N {
                for p in 0..L {
                    h[j][i][p] *= f[p];
                }
            }
        }
        if !changed {
            break;
        }
    }
    ever
}

/// Householder Hessenberg reduction of all lanes at once (SoA); the arithmetic of
/// each lane is that of [`hessenberg`]. A lane whose column is already reduced
/// (including all-zero lanes) applies the identity.
#[inline(always)]
fn hessenberg_soa<const N: usize, const L: usize, const FMA: bool>(h: &mut Soa<N, L>) {
    if N < 3 {
        return;
    }
    let mut vv = [[0.0f64; L]; N];
    for m in 1..N - 1 {
        let col = m - 1;
        let mut scale = [0.0f64; L];
        let mut tail = [0.0f64; L];
        for i in m..N {
            for p in 0..L {
                scale[p] += h[i][col][p].abs();
            }
        }
        for i in m + 1..N {
            for p in 0..L {
                tail[p] += h[i][col][p].abs();
            }
        }
        let mut hh = [0.0f64; L];
        let mut w = [0.0f64; L];
        for p in 0..L {
            w[p] = if tail[p] > 0.0 { 1.0 } else { 0.0 };
            if tail[p] > 0.0 {
            } else {
                scale[p] = 1.0;
            }
        }
        let mut inv = [0.0f64; L];
        for p in 0..L {
            inv[p] = 1.0 / scale[p];
        }
        for i in m..N {
            for p in 0..L {
                let v = h[i][col][p] * inv[p] * w[p];
                vv[i][p] = v;
                hh[p] += v * v;
            }
        }
        let mut g = [0.0f64; L];
        let mut hinv = [0.0f64; L];
        for p in 0..L {
            let um = vv[m][p];
            g[p] = -hh[p].sqrt().copysign(um);
            let hp = hh[p] - um * g[p];
            vv[m][p] = um - g[p];
            hinv[p] = if tail[p] > 0.0 { 1.0 / hp } else { 0.0 };
        }
        for j in m..N {
            let mut f = [0.0f64; L];
            for i in m..N {
                for p in 0..L {
                    f[p] = madd::<FMA>(vv[i][p], h[i][j][p], f[p]);
                }
            }
            for i in m..N {
                for p in 0..L {
                    h[i][j][p] = madd::<FMA>(-(f[p] * hinv[p]), vv[i][p], h[i][j][p]);
                }
            }
        }
        for i in 0..N {
            let mut f = [0.0f64; L];
            for j in m..N {
                for p in 0..L {
                    f[p] = madd::<FMA>(vv[j][p], h[i][j][p], f[p]);
                }
            }
            for j in m..N {
                for p in 0..L {
                    h[i][j][p] = madd::<FMA>(-(f[p] * hinv[p]), vv[j][p], h[i][j][p]);
                }
            }
        }
        for p in 0..L {
            if tail[p] > 0.0 {
                h[m][col][p] = scale[p] * g[p];
            }
        }
        for i in m + 1..N {
            for p in 0..L {
                if tail[p] > 0.0 {
                    h[i][col][p] = 0.0;
                }
            }
        }
    }
}

type Soa<const N: usize, const L: usize> = [[[f64; L]; N]; N];

/// `L` matrices in structure-of-arrays layout, `0[i][j][lane]`, on a cache-line boundary
/// (with 512-bit vectors a misaligned row splits every load and store across two cache
/// lines: measured +30 % per matrix at `L = 32`). Builders write lanes straight into it
/// ([`eigvals_soa_on`]), so no per-lane matrix and no transpose are needed.
#[repr(C, align(64))]
pub struct SoaBatch<const N: usize, const L: usize>(pub [[[f64; L]; N]; N]);

impl<const N: usize, const L: usize> SoaBatch<N, L> {
    /// All lanes zero (a zero lane costs nothing and has zero eigenvalues).
    pub fn zeroed() -> Self {
        SoaBatch([[[0.0; L]; N]; N])
    }
}

/// Vectorised part of the deflation search, all lanes and all `k in 1..N` at once:
/// bit `k` of `sml[p]` says `|h[k][k-1]| <= smlnum` (negligible outright), bit `k`
/// of `cand[p]` that it passes the first, cheap relative test of the scalar `hqr`; the
/// Ahues-Tisseur refinement is then applied lazily by [`find_l`]. `N < 64`.
#[inline(always)]
fn neg_masks<const N: usize, const L: usize>(
    h: &Soa<N, L>,
    lo: &[usize; L],
    hi: &[usize; L],
    smlnum: f64,
) -> ([u64; L], [u64; L]) {
    let mut sml = [0u64; L];
    let mut cand = [0u64; L];
    let mut zt = [0u64; L];
    for k in 1..N {
        let bit = 1u64 << k;
        for p in 0..L {
            let hkk1 = h[k][k - 1][p].abs();
            let tst = h[k - 1][k - 1][p].abs() + h[k][k][p].abs();
            sml[p] |= if hkk1 <= smlnum { bit } else { 0 };
            cand[p] |= if hkk1 <= ULP * tst { bit } else { 0 };
            zt[p] |= if tst == 0.0 { bit } else { 0 };
        }
    }
    // Both diagonal entries exactly zero: the scalar test adds the neighbouring
    // subdiagonals (rare, per lane).
    for p in 0..L {
        let mut z = zt[p];
        while z != 0 {
            let k = z.trailing_zeros() as usize;
            z &= z - 1;
            let mut tst = 0.0;
            if k >= lo[p] + 2 {
                tst += h[k - 1][k - 2][p].abs();
            }
            if k + 1 < hi[p] {
                tst += h[k + 1][k][p].abs();
            }
            if h[k][k - 1][p].abs() <= ULP * tst {
                cand[p] |= 1u64 << k;
            } else {
                cand[p] &= !(1u64 << k);
            }
        }
    }
    (sml, cand)
}

/// Ahues-Tisseur test for subdiagonal `k` of lane `p` (as in the scalar `hqr`).
#[inline(always)]
fn at_test<const N: usize, const L: usize>(h: &Soa<N, L>, p: usize, k: usize, smlnum: f64) -> bool {
    let hkk1 = h[k][k - 1][p].abs();
    let hkk = h[k][k][p].abs();
    let hk1k = h[k - 1][k][p].abs();
    let ab = fmax(hkk1, hk1k);
    let ba = fmin(hkk1, hk1k);
    let dif = (h[k - 1][k - 1][p] - h[k][k][p]).abs();
    let aa = fmax(hkk, dif);
    let bb = fmin(hkk, dif);
    let s = aa + ab;
    ba * (ab / s) <= fmax(smlnum, ULP * (bb * (aa / s)))
}

/// Bit `k` of lane `p`: subdiagonal `k` is negligible by the scalar `hqr`'s tests (the
/// outright and the relative test of [`neg_masks`], then the Ahues-Tisseur test, here
/// for all lanes at once at each `k` where some lane needs it).
#[inline(always)]
fn neg_bits<const N: usize, const L: usize>(
    h: &Soa<N, L>,
    lo: &[usize; L],
    hi: &[usize; L],
    smlnum: f64,
) -> [u64; L] {
    let (sml, cand) = neg_masks(h, lo, hi, smlnum);
    let mut need = 0u64;
    for p in 0..L {
        need |= cand[p] & !sml[p];
    }
    let mut neg = sml;
    while need != 0 {
        let k = need.trailing_zeros() as usize;
        need &= need - 1;
        let bit = 1u64 << k;
        for p in 0..L {
            let t = cand[p] & bit != 0 && at_test(h, p, k, smlnum);
            neg[p] |= if t { bit } else { 0 };
        }
    }
    neg
}

/// Deflation, all lanes in lockstep, with the scalar `hqr`'s decisions: per lane, the
/// largest `l` in `lo+1..=hi-1` with a negligible subdiagonal (else `lo`) starts the active
/// window; a window of one or two rows deflates (recorded in `one` / `two`, `hi` drops,
/// `lo` and `kdefl` restart), and the search repeats, in rounds, until no lane deflates.
/// Every `h[l][l-1]` found negligible is set to zero, as the scalar code does. `N < 64`.
#[inline(always)]
fn deflate<const N: usize, const L: usize>(
    h: &mut Soa<N, L>,
    neg: &[u64; L],
    lo: &mut [usize; L],
    hi: &mut [usize; L],
    kdefl: &mut [usize; L],
    one: &mut [u64; L],
    two: &mut [u64; L],
) {
    const { assert!(N < 64, "the batched solver keeps one bit per row") };
    let mut cut = [0u64; L];
    loop {
        let mut changed = false;
        for p in 0..L {
            let live = hi[p] > 0;
            let i = hi[p].saturating_sub(1);
            let window = ((2u64 << i) - 1) & !((2u64 << lo[p]) - 1);
            let c = neg[p] & window;
            let mut l = lo[p];
            for k in 1..N {
                l = if (c >> k) & 1 != 0 { k } else { l };
            }
            let d1 = live && l == i;
            let d2 = live && l + 1 == i;
            let d = d1 || d2;
            one[p] |= if d1 { 1u64 << i } else { 0 };
            two[p] |= if d2 { 1u64 << i } else { 0 };
            cut[p] |= if live && l > 0 { 1u64 << l } else { 0 };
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
    for k in 1..N {
        for p in 0..L {
            let z = (cut[p] >> k) & 1 != 0;
            h[k][k - 1][p] = if z { 0.0 } else { h[k][k - 1][p] };
        }
    }
}

/// Vectorised shifts and first column for every lane with `act[p]` (window
/// `lo[p]..=hi[p]-1` of size >= 3); same formulas as the scalar `hqr`, with
/// every branch turned into a per-lane select.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_columns<const N: usize, const L: usize>(
    h: &Soa<N, L>,
    act: &[bool; L],
    lo: &[usize; L],
    hi: &[usize; L],
    kdefl: &[usize; L],
    v1: &mut [f64; L],
    v2: &mut [f64; L],
    v3: &mut [f64; L],
) {
    // Gather (indices clamped to a valid window for inactive lanes), by flat offsets
    // into the SoA block (`h[r][c][p]` is element `(r N + c) L + p`) from the diagonal
    // entries `(i, i)` and `(l, l)`, so the lane loop has no bounds checks and compiles
    // to vector gathers where the target has them.
    let mut g = [[0.0f64; L]; 10];
    let mut e20 = [false; L];
    let mut e10 = [false; L];
    let mut di = [0usize; L];
    let mut dl = [0usize; L];
    for p in 0..L {
        let (l, i) = if act[p] { (lo[p], hi[p] - 1) } else { (0, 2) };
        debug_assert!(l + 2 <= i && i < N);
        di[p] = i * (N + 1) * L + p;
        dl[p] = l * (N + 1) * L + p;
        e20[p] = kdefl[p].is_multiple_of(20);
        e10[p] = kdefl[p].is_multiple_of(10);
    }
    let flat = h.as_ptr().cast::<f64>();
    // Offsets of (i-1, i-1), (i-1, i), (i, i-1), (i, i), (i-1, i-2) from (i, i), and of
    // (l+1, l), (l+2, l+1), (l, l), (l+1, l+1), (l, l+1) from (l, l), as (+, -) parts.
    let from_i = [
        (0, (N + 1) * L),
        (0, N * L),
        (0, L),
        (0, 0),
        (0, (N + 2) * L),
    ];
    let from_l = [
        (N * L, 0),
        ((2 * N + 1) * L, 0),
        (0, 0),
        ((N + 1) * L, 0),
        (L, 0),
    ];
    for (e, &(add, sub)) in from_i.iter().enumerate() {
        for p in 0..L {
            // SAFETY: 2 <= i < N, so (i-1, i-2) .. (i, i) lie inside the N x N x L block.
            g[e][p] = unsafe { *flat.add(di[p] + add - sub) };
        }
    }
    for (e, &(add, sub)) in from_l.iter().enumerate() {
        for p in 0..L {
            // SAFETY: l + 2 <= i < N, so (l, l) .. (l+2, l+1) lie inside the block.
            g[5 + e][p] = unsafe { *flat.add(dl[p] + add - sub) };
        }
    }
    // Rare cases (shift matrix outside [SMALL, BIG], first column outside
    // [V_LO, V_HI]) need divisions; they are only computed when some lane needs
    // them, which keeps the common path free of divisions as in the scalar code.
    let mut hs = [[0.0f64; L]; 4];
    let mut rare = false;
    for p in 0..L {
        let (a11, a12, a21, a22) = (g[0][p], g[1][p], g[2][p], g[3][p]);
        let s20 = a21.abs() + g[4][p].abs();
        let t20 = 0.75 * s20 + a22;
        let s10 = g[5][p].abs() + g[6][p].abs();
        let t10 = 0.75 * s10 + g[7][p];
        let (h11, h12, h21, h22) = if e20[p] {
            (t20, -0.4375 * s20, s20, t20)
        } else if e10[p] {
            (t10, -0.4375 * s10, s10, t10)
        } else {
            (a11, a12, a21, a22)
        };
        hs[0][p] = h11;
        hs[1][p] = h12;
        hs[2][p] = h21;
        hs[3][p] = h22;
        let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
        rare |= !(SMALL..=BIG).contains(&s);
    }
    let mut ssc = [1.0f64; L];
    if rare {
        for p in 0..L {
            let s = hs[0][p].abs() + hs[1][p].abs() + hs[2][p].abs() + hs[3][p].abs();
            if !(SMALL..=BIG).contains(&s) && s > 0.0 {
                let si = 1.0 / s;
                for x in hs.iter_mut() {
                    x[p] *= si;
                }
                ssc[p] = s;
            }
        }
    }
    let mut rt = [[0.0f64; L]; 2];
    let mut rare = false;
    for p in 0..L {
        let (h11, h12, h21, h22) = (hs[0][p], hs[1][p], hs[2][p], hs[3][p]);
        let s = ssc[p];
        let tr = 0.5 * (h11 + h22);
        let det = (h11 - tr) * (h22 - tr) - h12 * h21;
        let rtdisc = det.abs().sqrt();
        let r1 = tr + rtdisc;
        let r2 = tr - rtdisc;
        let rr = if (r1 - h22).abs() <= (r2 - h22).abs() {
            r1
        } else {
            r2
        } * s;
        let cplx = det >= 0.0;
        // All-zero shift matrix: zero shifts (tr = det = 0 give exactly that).
        let rt1r = if cplx { tr * s } else { rr };
        let rt2r = rt1r;
        let rt1i = if !cplx { 0.0 } else { rtdisc * s };
        let rt2i = -rt1i;
        rt[0][p] = rt1r;
        rt[1][p] = rt1i;
        let hmm = g[7][p];
        let h21 = g[5][p];
        let h22 = g[8][p];
        let h12 = g[9][p];
        let h32 = g[6][p];
        let c1 = h21 * h12 + (hmm - rt1r) * (hmm - rt2r) - rt1i * rt2i;
        let c2 = h21 * (hmm + h22 - rt1r - rt2r);
        let c3 = h21 * h32;
        v1[p] = c1;
        v2[p] = c2;
        v3[p] = c3;
        let sv = c1.abs() + c2.abs() + c3.abs();
        rare |= !(V_LO..=V_HI).contains(&sv);
    }
    if rare {
        for p in 0..L {
            let sv = v1[p].abs() + v2[p].abs() + v3[p].abs();
            if (V_LO..=V_HI).contains(&sv) {
                continue;
            }
            let (rt1r, rt1i) = (rt[0][p], rt[1][p]);
            let (rt2r, rt2i) = (rt1r, -rt1i);
            let hmm = g[7][p];
            let h21 = g[5][p];
            let h22 = g[8][p];
            let h12 = g[9][p];
            let h32 = g[6][p];
            let sc = (hmm - rt2r).abs() + rt2i.abs() + h21.abs();
            let sci = 1.0 / sc;
            let h21s = h21 * sci;
            let d1 = h21s * h12 + (hmm - rt1r) * ((hmm - rt2r) * sci) - rt1i * (rt2i * sci);
            let d2 = h21s * (hmm + h22 - rt1r - rt2r);
            let d3 = h21s * h32;
            let sdi = 1.0 / (d1.abs() + d2.abs() + d3.abs());
            v1[p] = d1 * sdi;
            v2[p] = d2 * sdi;
            v3[p] = d3 * sdi;
        }
    }
}

#[inline(always)]
fn soa_core<const N: usize, const L: usize, const FMA: bool>(
    h: &mut Soa<N, L>,
    re: &mut [[f64; N]; L],
    im: &mut [[f64; N]; L],
    ok: &mut [bool; L],
) {
    let smlnum = f64::MIN_POSITIVE * (N as f64 / ULP);
    // Per-lane state. `hi`: rows 0..hi not yet converged (0 = lane finished).
    let mut unscale = [1.0f64; L];
    let mut hi = [N; L];
    let mut lo = [0usize; L];
    let mut kdefl = [0usize; L];
    let mut budget = [SWEEPS_PER_N * N; L];
    // Per lane: finiteness, zero matrix, pre-scaling of huge entries (vectorised).
    let mut big = [0.0f64; L];
    let mut fin = [true; L];
    for row in h.iter() {
        for x in row.iter() {
            for p in 0..L {
                let v = x[p].abs();
                fin[p] &= v <= f64::MAX;
                big[p] = fmax(big[p], v);
            }
        }
    }
    let mut prescaled = false;
    for p in 0..L {
        ok[p] = true;
        if !fin[p] {
            ok[p] = false;
            hi[p] = 0;
        } else if big[p] == 0.0 {
            re[p] = [0.0; N];
            im[p] = [0.0; N];
            hi[p] = 0;
        } else if big[p] > f64::MAX / (2 * N) as f64 {
            prescaled = true;
            let k = (usize::BITS - (4 * N).leading_zeros()) as i32;
            let f = pow2(-k);
            for row in h.iter_mut() {
                for x in row.iter_mut() {
                    x[p] *= f;
                }
            }
            unscale[p] = pow2(k);
        }
    }
    if N == 0 {
        return;
    }
    for p in 0..L {
        if hi[p] == 0 {
            // Lanes without QR work (non-finite or zero) are zeroed so that they
            // cost nothing and produce no NaN/inf below.
            for row in h.iter_mut() {
                for x in row.iter_mut() {
                    x[p] = 0.0;
                }
            }
        }
    }
    let balanced = balance_soa(h);
    // Range scaling per lane (as the scalar path), vectorised over lanes. When balancing
    // changed no lane and none was pre-scaled, every lane with QR work (`hi > 0`, the only
    // ones whose `amax` is read) holds the entries scanned above, so its maximum is `big`.
    let mut amax = big;
    if balanced || prescaled {
        for row in h.iter() {
            for x in row.iter() {
                for p in 0..L {
                    amax[p] = fmax(amax[p], x[p].abs());
                }
            }
        }
    }
    let mut fac = [1.0f64; L];
    let mut any = false;
    for p in 0..L {
        if hi[p] > 0 {
            let f = range_factor(amax[p]);
            fac[p] = f;
            unscale[p] /= f;
            any |= f != 1.0;
        }
    }
    if any {
        for row in h.iter_mut() {
            for x in row.iter_mut() {
                for p in 0..L {
                    x[p] *= fac[p];
                }
            }
        }
    }

    hessenberg_soa::<N, L, FMA>(h);

    // Per-sweep lane data. `one[p]` / `two[p]`: bit `i` marks a 1x1 block at row `i` /
    // a 2x2 block at rows `i - 1, i`, deflated; their entries are never touched again
    // (no later update reaches rows or columns at or below a lane's `hi`), so their
    // eigenvalues are read once the iteration is over, outside the lockstep loop.
    let mut act = [false; L];
    let mut one = [0u64; L];
    let mut two = [0u64; L];
    let mut v1 = [0.0f64; L];
    let mut v2 = [0.0f64; L];
    let mut v3 = [0.0f64; L];
    loop {
        let neg = neg_bits(h, &lo, &hi, smlnum);
        deflate::<N, L>(h, &neg, &mut lo, &mut hi, &mut kdefl, &mut one, &mut two);
        // Budget, and the sweep window `lo..=hi-1` (size >= 3 after `deflate`).
        let mut mmf = [f64::INFINITY; L];
        let mut iif = [0.0f64; L];
        let mut kmin = N;
        let mut kmax = 0;
        for p in 0..L {
            let live = hi[p] > 0;
            let fail = live && budget[p] == 0;
            ok[p] &= !fail;
            hi[p] = if fail { 0 } else { hi[p] };
            let a = live && !fail;
            budget[p] -= usize::from(a);
            kdefl[p] += usize::from(a);
            act[p] = a;
            let top = hi[p].saturating_sub(1);
            mmf[p] = if a { lo[p] as f64 } else { f64::INFINITY };
            iif[p] = if a { top as f64 } else { 0.0 };
            kmin = if a { kmin.min(lo[p]) } else { kmin };
            kmax = if a { kmax.max(top) } else { kmax };
        }
        if kmin >= kmax {
            break;
        }
        first_columns(h, &act, &lo, &hi, &kdefl, &mut v1, &mut v2, &mut v3);
        sweep::<N, L, FMA>(h, &mmf, &iif, &v1, &v2, &v3, kmin, kmax);
    }
    // Eigenvalues of the deflated blocks (a lane that ran out of budget has ok = false).
    for p in 0..L {
        for i in 0..N {
            let on = (one[p] >> i) & 1 != 0;
            re[p][i] = if on { h[i][i][p] } else { re[p][i] };
            im[p][i] = if on { 0.0 } else { im[p][i] };
        }
    }
    for p in 0..L {
        let mut t = two[p];
        while t != 0 {
            let i = t.trailing_zeros() as usize;
            t &= t - 1;
            let (r1, i1, r2, i2) = lanv2(
                h[i - 1][i - 1][p],
                h[i - 1][i][p],
                h[i][i - 1][p],
                h[i][i][p],
            );
            re[p][i - 1] = r1;
            im[p][i - 1] = i1;
            re[p][i] = r2;
            im[p][i] = i2;
        }
    }

    for p in 0..L {
        if ok[p] && unscale[p] != 0.0 {
            let u = unscale[p];
            let mut fin = true;
            for k in 0..N {
                let (r, i) = (re[p][k] * u, im[p][k] * u);
                re[p][k] = r;
                im[p][k] = i;
                fin &= r.abs() <= f64::MAX && i.abs() <= f64::MAX;
            }
            ok[p] = fin;
        }
    }
}

/// One batched double-shift sweep over `k in kmin..kmax`; lane `p` takes part at
/// step `k` iff `mm[p] <= k < ii[p]` (`mm[p] = +inf` for lanes without a sweep).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep<const N: usize, const L: usize, const FMA: bool>(
    h: &mut Soa<N, L>,
    mm: &[f64; L],
    ii: &[f64; L],
    v1: &[f64; L],
    v2: &[f64; L],
    v3: &[f64; L],
    kmin: usize,
    kmax: usize,
) {
    for k in kmin..kmax {
        let km1 = k.saturating_sub(1);
        let has3 = k + 2 < N;
        let k2 = if has3 { k + 2 } else { k + 1 };
        let mut u0 = [0.0f64; L];
        let mut u1 = [0.0f64; L];
        let mut u2 = [0.0f64; L];
        let mut bp = [0.0f64; L];
        let mut bq = [0.0f64; L];
        let mut br = [0.0f64; L];
        let mut sub = [0.0f64; L];
        let mut fix = [0.0f64; L];
        let mut w = [0.0f64; L];
        let mut pv = [0.0f64; L];
        let mut qv = [0.0f64; L];
        let mut rv = [0.0f64; L];
        let mut ss = [0.0f64; L];
        let mut oor = [0.0f64; L];
        // Lane predicates as f64 compares (vectorise); inactive lanes have mm = +inf.
        let kf = k as f64;
        for p in 0..L {
            let on = mm[p] <= kf && kf < ii[p];
            let first = kf == mm[p];
            let three = kf + 2.0 <= ii[p];
            let (hx, hy, hz) = (h[k][km1][p], h[k + 1][km1][p], h[k2][km1][p]);
            let hz = if three { hz } else { 0.0 };
            let x = if first { v1[p] } else { hx };
            let y = if first { v2[p] } else { hy };
            let z = if first { v3[p] } else { hz };
            let x = if on { x } else { 1.0 };
            let y = if on { y } else { 0.0 };
            let z = if on { z } else { 0.0 };
            w[p] = if on { 1.0 } else { 0.0 };
            fix[p] = if on && !first { 1.0 } else { 0.0 };
            pv[p] = x;
            qv[p] = y;
            rv[p] = z;
            let s2 = x * x + y * y + z * z;
            ss[p] = s2;
            oor[p] = if (SS_LO..=SS_HI).contains(&s2) {
                0.0
            } else {
                1.0
            };
        }
        let rare = oor.iter().any(|&x| x != 0.0);
        let mut xs = [1.0f64; L];
        if rare {
            for p in 0..L {
                if !(SS_LO..=SS_HI).contains(&ss[p]) {
                    let x = pv[p].abs() + qv[p].abs() + rv[p].abs();
                    if x == 0.0 || x.is_nan() {
                        // Nothing to annihilate (bulge vanished): identity.
                        pv[p] = 1.0;
                        qv[p] = 0.0;
                        rv[p] = 0.0;
                        ss[p] = 1.0;
                        w[p] = 0.0;
                        fix[p] = 0.0;
                    } else {
                        let xi = 1.0 / x;
                        pv[p] *= xi;
                        qv[p] *= xi;
                        rv[p] *= xi;
                        ss[p] = pv[p] * pv[p] + qv[p] * qv[p] + rv[p] * rv[p];
                        xs[p] = x;
                    }
                }
            }
        }
        for p in 0..L {
            let s = ss[p].sqrt().copysign(pv[p]);
            let ps = pv[p] + s;
            let beta = 1.0 / (ss[p] + pv[p] * s);
            u0[p] = ps * w[p];
            u1[p] = qv[p] * w[p];
            u2[p] = rv[p] * w[p];
            bp[p] = beta * u0[p];
            bq[p] = beta * u1[p];
            br[p] = beta * u2[p];
            sub[p] = -s * xs[p];
        }
        // Hessenberg structure (all lanes): rows k..k+2 vanish left of column k-1,
        // columns k..k+2 vanish below row k+3. Eigenvalues only: entries right of
        // a lane's window (columns > kmax >= i) and above it (rows < kmin <= l)
        // are never read again, so they are not updated (as in dlahqr with
        // WANTT = false).
        let rend = (k + 4).min(N);
        let cend = kmax + 1;
        if has3 {
            for j in km1..cend {
                for p in 0..L {
                    let (a0, a1, a2) = (h[k][j][p], h[k + 1][j][p], h[k + 2][j][p]);
                    let t = madd::<FMA>(u2[p], a2, madd::<FMA>(u1[p], a1, u0[p] * a0));
                    h[k][j][p] = madd::<FMA>(-t, bp[p], a0);
                    h[k + 1][j][p] = madd::<FMA>(-t, bq[p], a1);
                    h[k + 2][j][p] = madd::<FMA>(-t, br[p], a2);
                }
            }
            if k > 0 {
                for p in 0..L {
                    let f = fix[p] != 0.0;
                    h[k][km1][p] = if f { sub[p] } else { h[k][km1][p] };
                    h[k + 1][km1][p] = if f { 0.0 } else { h[k + 1][km1][p] };
                    h[k + 2][km1][p] = if f { 0.0 } else { h[k + 2][km1][p] };
                }
            }
            for j in kmin..rend {
                for p in 0..L {
                    let (a0, a1, a2) = (h[j][k][p], h[j][k + 1][p], h[j][k + 2][p]);
                    let t = madd::<FMA>(u2[p], a2, madd::<FMA>(u1[p], a1, u0[p] * a0));
                    h[j][k][p] = madd::<FMA>(-t, bp[p], a0);
                    h[j][k + 1][p] = madd::<FMA>(-t, bq[p], a1);
                    h[j][k + 2][p] = madd::<FMA>(-t, br[p], a2);
                }
            }
        } else {
            for j in km1..cend {
                for p in 0..L {
                    let (a0, a1) = (h[k][j][p], h[k + 1][j][p]);
                    let t = madd::<FMA>(u1[p], a1, u0[p] * a0);
                    h[k][j][p] = madd::<FMA>(-t, bp[p], a0);
                    h[k + 1][j][p] = madd::<FMA>(-t, bq[p], a1);
                }
            }
            if k > 0 {
                for p in 0..L {
                    let f = fix[p] != 0.0;
                    h[k][km1][p] = if f { sub[p] } else { h[k][km1][p] };
                    h[k + 1][km1][p] = if f { 0.0 } else { h[k + 1][km1][p] };
                }
            }
            for j in kmin..rend {
                for p in 0..L {
                    let (a0, a1) = (h[j][k][p], h[j][k + 1][p]);
                    let t = madd::<FMA>(u1[p], a1, u0[p] * a0);
                    h[j][k][p] = madd::<FMA>(-t, bp[p], a0);
                    h[j][k + 1][p] = madd::<FMA>(-t, bq[p], a1);
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "batch_tests.rs"]
mod tests;
