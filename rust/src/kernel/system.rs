//! The one solve of run-time-size models (`LinearModel`, the continuous plate): a model builds,
//! per point, its eigenproblem matrix in mass-normalised coordinates `q = L^T X`
//! (`M = L L^T`), and this module solves groups of [`LANES`] points through the batched
//! solver ([`super::eig::batch`], run-time size) and reports the roots:
//! - undamped (`n x n`): eigenvalues `nu` of `Kt = L^-1 K L^-T`, roots `lambda = sqrt(-nu)`
//!   ([`super::roots::report_undamped`]);
//! - first order (`2n x 2n`, `[[0, I], [-Kt, -Ct]]`): the roots of
//!   [`super::roots::report_first_order`].
//!
//! Whether a point is first order may depend on the point (the plate is first order when
//! damped or spinning), and so may the rows solved (a model may split off a block its
//! matrix is exactly block triangular against and give that block's eigenvalues itself,
//! [`System::build_solved`]): a group's points of each kind are solved as one batch, so a
//! point's roots never depend on its neighbours (lanes are independent). Unstable means
//! `Re(lambda) > 0` (beyond `STABILITY_RTOL * |lambda|`). A point whose matrix cannot be
//! built (M not SPD, an entry not finite) or whose QR iteration fails is not converged.
//! Beyond [`DYN_MAX`] rows the scalar solver runs point by point. [`modes`] uses faer after a
//! dynamic power-of-two balancing.

use std::cell::RefCell;

use faer::{c64, Mat};

use super::eig::balance::{balance_core, DynMat};
use super::eig::batch::{eigvals_dyn_on, DynBatch, Path, DYN_MAX};
use super::eig::hqr::eigvals_dyn;
use super::eig::NoConvergence;
use super::roots::{report_first_order, report_undamped, root_from_nu};
use super::simd;
use super::sweep::Model;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Points per batched solve (one 512-bit register per entry; two 256-bit ones).
pub const LANES: usize = 8;

/// A model solved by this module.
pub trait System: Sync {
    /// Degrees of freedom `n` (and reported roots per point).
    fn n(&self) -> usize;
    /// Length of the parameter vector.
    fn n_params(&self) -> usize;
    /// Whether point `p` is solved as the `2n` first-order problem.
    fn first_order(&self, p: &[f64]) -> bool;
    /// The eigenproblem matrix at `p` into `a` (`n^2` or `4 n^2` entries, row-major) and the
    /// Cholesky factor of `M` into `l` (`n^2`); `scratch` is the model's to use. `false`
    /// when the point cannot be built (M not SPD, an entry not finite).
    fn build(&self, p: &[f64], l: &mut [f64], a: &mut [f64], scratch: &mut Vec<f64>) -> bool;
    /// DOFs of the block the solver gets at `p` for its roots (its matrix has that many rows,
    /// twice that first order): all `n` unless the model splits off an exactly decoupled
    /// block ([`System::build_solved`]).
    fn solved_dofs(&self, _p: &[f64]) -> usize {
        self.n()
    }
    /// The matrix of the [`System::solved_dofs`] block at `p` into `a`, and the eigenvalues of the
    /// rest of the problem (a block the matrix is exactly block triangular against) into
    /// `known` as `(re, im)`; by default [`System::build`] with nothing split off.
    fn build_solved(
        &self,
        p: &[f64],
        l: &mut [f64],
        a: &mut [f64],
        scratch: &mut Vec<f64>,
        known: &mut Vec<(f64, f64)>,
    ) -> bool {
        known.clear();
        self.build(p, l, a, scratch)
    }
    /// [`super::sweep::Model::roots_many`] on a chosen SIMD path (tests and benchmarks pin
    /// paths): [`roots_many_on`].
    fn roots_many_on(
        &self,
        path: Path,
        ps: &[f64],
        f_hz: &mut [f64],
        sigma: &mut [f64],
        ok: &mut [bool],
    ) {
        roots_many_on(self, path, ps, f_hz, sigma, ok);
    }
    /// The `n` reported modes at `p`, ascending `f_hz` (ties by `sigma`), with shapes:
    /// [`modes`].
    fn modes(&self, p: &[f64]) -> std::result::Result<Vec<LinearMode>, NoConvergence> {
        modes(self, p)
    }
}

/// Every run-time-size model is a sweep model: one point goes through the batched solver (one
/// lane used), so a point alone and the same point inside a sweep give bit-identical roots.
impl<S: System> Model for S {
    fn n_params(&self) -> usize {
        System::n_params(self)
    }
    fn n_modes(&self) -> usize {
        self.n()
    }
    fn roots(&self, p: &[f64], f_hz: &mut [f64], sigma: &mut [f64]) -> bool {
        let mut ok = [false];
        self.roots_many_on(simd::path(), p, f_hz, sigma, &mut ok);
        ok[0]
    }
    fn roots_many(&self, ps: &[f64], f_hz: &mut [f64], sigma: &mut [f64], ok: &mut [bool]) {
        self.roots_many_on(simd::path(), ps, f_hz, sigma, ok);
    }
}

/// A reported root with its right eigenvector in physical coordinates, scaled so that its
/// largest-modulus component is real and equal to 1.
#[derive(Debug, Clone)]
pub struct LinearMode {
    pub f_hz: f64,
    pub sigma: f64,
    pub shape: Vec<c64>,
}

/// Per-thread scratch of a group solve: the model matrices of one point, the batch and the
/// eigenvalues (kept between calls so that a sweep allocates once per thread).
struct Work {
    buf: Vec<f64>,
    scratch: Vec<f64>,
    /// Per lane: the eigenvalues of the block split off ([`System::build_solved`]).
    known: [Vec<(f64, f64)>; LANES],
    /// One point's eigenvalues, solved and known together.
    all_re: Vec<f64>,
    all_im: Vec<f64>,
    h: DynBatch<LANES>,
    re: [Vec<f64>; LANES],
    im: [Vec<f64>; LANES],
}

impl Work {
    fn new() -> Self {
        Work {
            buf: Vec::new(),
            scratch: Vec::new(),
            known: Default::default(),
            all_re: Vec::new(),
            all_im: Vec::new(),
            h: DynBatch::zeroed(0),
            re: Default::default(),
            im: Default::default(),
        }
    }
}

thread_local! {
    static SCRATCH: RefCell<Work> = RefCell::new(Work::new());
}

/// The reported roots from the solved eigenvalues `re`, `im` and the `known` ones (in
/// `all_re`, `all_im` together); `false` unless all are finite.
#[allow(clippy::too_many_arguments)]
fn report(
    first: bool,
    re: &[f64],
    im: &[f64],
    known: &[(f64, f64)],
    all_re: &mut Vec<f64>,
    all_im: &mut Vec<f64>,
    f_hz: &mut [f64],
    sigma: &mut [f64],
) -> bool {
    let (re, im) = if known.is_empty() {
        (re, im)
    } else {
        all_re.clear();
        all_im.clear();
        all_re.extend_from_slice(re);
        all_im.extend_from_slice(im);
        all_re.extend(known.iter().map(|k| k.0));
        all_im.extend(known.iter().map(|k| k.1));
        (&all_re[..], &all_im[..])
    };
    if first {
        report_first_order(re, im, f_hz, sigma);
    } else {
        report_undamped(re, im, f_hz, sigma);
    }
    f_hz.iter().chain(sigma.iter()).all(|x| x.is_finite())
}

/// Roots of the `ok.len() <= LANES` points in `ps`: the points of one kind (first order or
/// not, and the rows solved) in one batched solve each.
fn roots_group<S: System + ?Sized>(
    s: &S,
    path: Path,
    ps: &[f64],
    w: &mut Work,
    f_hz: &mut [f64],
    sigma: &mut [f64],
    ok: &mut [bool],
) {
    let (n, np) = (s.n(), s.n_params());
    let k = ok.len();
    debug_assert!(k <= LANES && ps.len() == k * np);
    ok.fill(false);
    let mut kind = [(false, 0usize); LANES];
    for (i, x) in kind[..k].iter_mut().enumerate() {
        let p = &ps[i * np..(i + 1) * np];
        let first = s.first_order(p);
        *x = (first, s.solved_dofs(p) * if first { 2 } else { 1 });
    }
    let mut done = [false; LANES];
    for start in 0..k {
        if done[start] {
            continue;
        }
        let (first, d) = kind[start];
        let mut idx = [0usize; LANES];
        let mut cnt = 0;
        for i in (start..k).filter(|&i| kind[i] == (first, d)) {
            idx[cnt] = i;
            cnt += 1;
            done[i] = true;
        }
        let members = &idx[..cnt];
        let need = n * n + d * d;
        if w.buf.len() < need {
            w.buf.resize(need, 0.0);
        }
        let (l, rest) = w.buf.split_at_mut(n * n);
        let a = &mut rest[..d * d];
        if d > DYN_MAX {
            // Beyond the batched solver's row masks: the scalar solver, point by point.
            let (re, im) = (&mut w.re[0], &mut w.im[0]);
            re.resize(d, 0.0);
            im.resize(d, 0.0);
            for &i in members {
                let p = &ps[i * np..(i + 1) * np];
                let known = &mut w.known[0];
                ok[i] = s.build_solved(p, l, a, &mut w.scratch, known)
                    && eigvals_dyn(a, d, re, im).is_ok();
                if ok[i] {
                    ok[i] = report(
                        first,
                        re,
                        im,
                        known,
                        &mut w.all_re,
                        &mut w.all_im,
                        &mut f_hz[i * n..(i + 1) * n],
                        &mut sigma[i * n..(i + 1) * n],
                    );
                }
            }
            continue;
        }
        w.h.reset(d);
        let mut built = [false; LANES];
        for (slot, &i) in members.iter().enumerate() {
            let p = &ps[i * np..(i + 1) * np];
            built[slot] = s.build_solved(p, l, a, &mut w.scratch, &mut w.known[slot]);
            if built[slot] {
                w.h.set_lane(slot, a);
            }
        }
        let mut good = [false; LANES];
        eigvals_dyn_on(path, &mut w.h, &mut w.re, &mut w.im, &mut good);
        for (slot, &i) in members.iter().enumerate() {
            let (f, sg) = (
                &mut f_hz[i * n..(i + 1) * n],
                &mut sigma[i * n..(i + 1) * n],
            );
            ok[i] = built[slot]
                && good[slot]
                && report(
                    first,
                    &w.re[slot],
                    &w.im[slot],
                    &w.known[slot],
                    &mut w.all_re,
                    &mut w.all_im,
                    f,
                    sg,
                );
        }
    }
}

/// Roots of `ok.len()` points (parameter vectors back to back in `ps`) on `path`, in groups
/// of [`LANES`]; shapes that do not match leave every `ok` false.
pub fn roots_many_on<S: System + ?Sized>(
    s: &S,
    path: Path,
    ps: &[f64],
    f_hz: &mut [f64],
    sigma: &mut [f64],
    ok: &mut [bool],
) {
    let (n, np) = (s.n(), s.n_params());
    if ps.len() != ok.len() * np || f_hz.len() < ok.len() * n || sigma.len() < ok.len() * n {
        ok.fill(false);
        return;
    }
    let mut go = |w: &mut Work| {
        for (g, okg) in ok.chunks_mut(LANES).enumerate() {
            let (a, b) = (g * LANES, g * LANES + okg.len());
            roots_group(
                s,
                path,
                &ps[a * np..b * np],
                w,
                &mut f_hz[a * n..b * n],
                &mut sigma[a * n..b * n],
                okg,
            );
        }
    };
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut w) => go(&mut w),
        Err(_) => go(&mut Work::new()),
    })
}

/// The `n` reported modes at `p`, ascending `f_hz` (ties by `sigma`), with shapes.
/// The eigenvectors come from faer on the dynamically balanced matrix (any `n`).
pub fn modes<S: System + ?Sized>(
    s: &S,
    p: &[f64],
) -> std::result::Result<Vec<LinearMode>, NoConvergence> {
    let n = s.n();
    if p.len() != s.n_params() {
        return Err(NoConvergence);
    }
    let first = s.first_order(p);
    let d = if first { 2 * n } else { n };
    let (mut l, mut a, mut scratch) = (vec![0.0; n * n], vec![0.0; d * d], Vec::new());
    if !s.build(p, &mut l, &mut a, &mut scratch) {
        return Err(NoConvergence);
    }
    let mut scale = vec![1.0; d];
    balance_core(&mut DynMat { a: &mut a, n: d }, Some(&mut scale));
    let e = Mat::<f64>::from_fn(d, d, |i, j| a[i * d + j])
        .eigen()
        .map_err(|_| NoConvergence)?;
    let sv = e.S().column_vector();
    let u = e.U();
    // (lambda, q) with q the top n components in the L^T X coordinates
    let mut cand: Vec<(f64, f64, Vec<c64>)> = (0..d)
        .map(|k| {
            let q: Vec<c64> = (0..n).map(|i| u[(i, k)] * scale[i]).collect();
            let (sg, om) = if first {
                (sv[k].re, sv[k].im)
            } else {
                root_from_nu(sv[k].re, sv[k].im)
            };
            (sg, om, q)
        })
        .collect();
    if first {
        cand.retain(|c| c.1 >= 0.0);
        cand.sort_by(|a, b| (b.1 > 0.0).cmp(&(a.1 > 0.0)).then(b.0.total_cmp(&a.0)));
        cand.truncate(n);
        if cand.len() < n {
            return Err(NoConvergence);
        }
    }
    let mut out = Vec::with_capacity(n);
    for (sg, om, q) in cand {
        // X = L^-T q: back substitution with L^T
        let mut x = q;
        for i in (0..n).rev() {
            let mut acc = x[i];
            for k in i + 1..n {
                acc -= x[k] * l[k * n + i];
            }
            x[i] = acc / l[i * n + i];
        }
        let piv = (0..n)
            .max_by(|&a, &b| x[a].norm().total_cmp(&x[b].norm()))
            .unwrap_or(0);
        let pv = x[piv];
        let nrm = pv.norm();
        if nrm.is_nan() || nrm == 0.0 || !sg.is_finite() || !om.is_finite() {
            return Err(NoConvergence);
        }
        for v in x.iter_mut() {
            *v /= pv;
        }
        x[piv] = c64::new(1.0, 0.0);
        out.push(LinearMode {
            f_hz: om.max(0.0) / TWO_PI,
            sigma: sg,
            shape: x,
        });
    }
    out.sort_by(|a, b| a.f_hz.total_cmp(&b.f_hz).then(a.sigma.total_cmp(&b.sigma)));
    Ok(out)
}
