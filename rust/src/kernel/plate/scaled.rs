//! The plate's geometry integrals ([`Units`]) in the mass-normalised coordinates
//! `q = L^T x` (`M = L L^T`), cached per thread.
//!
//! `M`, the plate-stiffness forms `K_A`, `K_B` (`K_plate = D (K_A - (1 - nu) K_B)`), `G` at
//! unit speed and the cushion's units depend only on the basis, the radii (`r_i`, `r_o`,
//! `r_c`, `r_fi`, `r_fo`), `l` and `rho`. A sweep's points mostly share those and differ in
//! `mu`, `k_c`, `gamma`, `E`, `nu`, the speed and the damping, of which every matrix is a
//! linear combination of the units ([`super::PlateModel::combine`]). So the units are
//! integrated, Cholesky-factored and transformed (`A -> L^-1 A L^-T`, point values
//! `x -> L^-1 x`) once per geometry and thread, and a point costs `O(n^2)`: the four
//! rank-one cushion terms (points) or six unit matrices (ring) instead of the quadrature and
//! an `O(n^3)` congruence. The velocity matrix of a damped point (modal damping needs the
//! symmetric eigenproblem of `L^-1 K_s L^-T`) is kept as well, keyed on the slots it
//! depends on besides the geometry (`E`, `nu`, `k_c`, `gamma` and the damping parameters).
//!
//! Keys are the exact bits of the slots, so a point's matrices are the same function of its
//! parameters whether the cache hits or not: results never depend on the order of the
//! points or on the thread count.

use std::cell::RefCell;

use super::super::eig::hqr::eigvals_dyn;
use super::super::linear::{cholesky, congruence, forward_substitute};
use super::{Cushion, PlateModel, PlateParams};

/// The cushion's units: what `K_cush` and `K_mu` are linear combinations of.
#[derive(Debug, Clone)]
pub enum CushUnits {
    /// Per point `p` (`xf, yf, xr, yr`): `phi(p)` and `(d phi/dth)(p) / r_c` (`n` each):
    /// `K_cush = sum_p k_p phi phi^T`, `K_mu = -slip mu l sum_p k_p (dphi/r_c) phi^T`.
    Points {
        phi: [Vec<f64>; 4],
        dphi: [Vec<f64>; 4],
    },
    /// Per weight `w = 1, sin th, cos 2 th` of the ring's `k(r, th)`: the stiffness and the
    /// friction integrals (`n x n` each), multiplied by `a0, a1, a2`.
    Ring { c: [Vec<f64>; 3], mu: [Vec<f64>; 3] },
}

/// The geometry's integrals (row-major `n x n`): mass, the plate-stiffness forms, the
/// gyroscopic matrix at unit speed, the cushion units.
#[derive(Debug, Clone)]
pub struct Units {
    pub m: Vec<f64>,
    pub ka: Vec<f64>,
    pub kb: Vec<f64>,
    pub g1: Vec<f64>,
    pub cush: CushUnits,
}

impl Units {
    /// The units in mass-normalised coordinates (`m` left empty), from the Cholesky factor
    /// `l` of `self.m`.
    fn scaled(mut self, l: &[f64], n: usize) -> Units {
        for a in [&mut self.ka, &mut self.kb, &mut self.g1] {
            congruence(l, a, n);
        }
        match &mut self.cush {
            CushUnits::Points { phi, dphi } => {
                for x in phi.iter_mut().chain(dphi.iter_mut()) {
                    forward_substitute(l, x, n, |i| i);
                }
            }
            CushUnits::Ring { c, mu } => {
                for a in c.iter_mut().chain(mu.iter_mut()) {
                    congruence(l, a, n);
                }
            }
        }
        self.m = Vec::new();
        self
    }
}

/// The exact bits of the slots the units depend on, with the basis.
type GeoKey = [u64; 10];
/// The bits of the slots the velocity matrix depends on besides the geometry.
type DampKey = [u64; 9];

fn geo_key(m: &PlateModel, p: &PlateParams) -> GeoKey {
    let cushion = match m.cushion {
        Cushion::Points => 0,
        Cushion::Ring => 1,
    };
    [
        m.n() as u64,
        m.basis.n_radial as u64,
        cushion,
        p.r_i.to_bits(),
        p.r_o.to_bits(),
        p.l.to_bits(),
        p.rho.to_bits(),
        p.r_c.to_bits(),
        p.r_fi.to_bits(),
        p.r_fo.to_bits(),
    ]
}

fn damp_key(p: &PlateParams) -> DampKey {
    [
        p.e, p.nu, p.k_c, p.gamma, p.alpha, p.beta, p.zeta, p.eta_p, p.eta_c,
    ]
    .map(f64::to_bits)
}

/// One geometry in mass-normalised coordinates.
pub struct Scaled {
    key: GeoKey,
    /// The Cholesky factor of `M` (`None`: `M` is not positive definite).
    pub l: Option<Vec<f64>>,
    /// The units, mass-normalised.
    pub u: Units,
    /// The last velocity matrix without `G` (`None`: the modal eigensolver failed).
    damp: Option<(DampKey, Option<Vec<f64>>)>,
    /// The split block's eigenvalues, undamped (keyed on `E`, `nu`) and first order (keyed
    /// as `damp`); `None`: the solver failed.
    known_u: Known<[u64; 2]>,
    known_d: Known<DampKey>,
}

/// A cached list of eigenvalues under its key (`None` inside: the solver failed).
type Known<K> = Option<(K, Option<Vec<(f64, f64)>>)>;

/// Eigenvalues of the `d x d` row-major `a` (destroyed) by the scalar solver.
fn eigenvalues(a: &mut [f64], d: usize) -> Option<Vec<(f64, f64)>> {
    let (mut re, mut im) = (vec![0.0; d], vec![0.0; d]);
    eigvals_dyn(a, d, &mut re, &mut im).ok()?;
    Some(re.into_iter().zip(im).collect())
}

/// `known` := the cached `got`, or `make()` stored under `key`; `false` if that failed.
fn cached<K: PartialEq + Copy>(
    slot: &mut Known<K>,
    key: K,
    make: impl FnOnce() -> Option<Vec<(f64, f64)>>,
    known: &mut Vec<(f64, f64)>,
) -> bool {
    if slot.as_ref().is_none_or(|(k, _)| *k != key) {
        *slot = Some((key, make()));
    }
    match slot {
        Some((_, Some(e))) => {
            known.clone_from(e);
            true
        }
        _ => false,
    }
}

impl Scaled {
    fn new(m: &PlateModel, p: &PlateParams) -> Scaled {
        let n = m.n();
        let u = m.units(p);
        let mut l = u.m.clone();
        let l = cholesky(&mut l, n).then_some(l);
        let u = match &l {
            Some(l) => u.scaled(l, n),
            None => u,
        };
        Scaled {
            key: geo_key(m, p),
            l,
            u,
            damp: None,
            known_u: None,
            known_d: None,
        }
    }

    /// The velocity matrix without `G` at `p` into `ct`
    /// (`PlateModel::damping` from `kp`, `kc`, the mass-normalised `K_plate` and `K_cush`
    /// at `p`), from the cache when its slots are unchanged; `false` if the modal
    /// eigensolver fails.
    pub fn damping(
        &mut self,
        m: &PlateModel,
        p: &PlateParams,
        kp: &[f64],
        kc: &[f64],
        ct: &mut [f64],
    ) -> bool {
        let key = damp_key(p);
        match &self.damp {
            Some((k, c)) if *k == key => match c {
                Some(c) => {
                    ct.copy_from_slice(c);
                    true
                }
                None => false,
            },
            _ => {
                let ok = m.damping(p, kp, kc, ct);
                self.damp = Some((key, ok.then(|| ct.to_vec())));
                ok
            }
        }
    }
}

impl Scaled {
    /// The eigenvalues of the undamped split block, `kp[split, split]` (`kp`: the
    /// mass-normalised `K_plate` at `p`), into `known`.
    pub fn known_undamped(
        &mut self,
        p: &PlateParams,
        split: &[usize],
        kp: &[f64],
        known: &mut Vec<(f64, f64)>,
    ) -> bool {
        let n = (kp.len() as f64).sqrt() as usize;
        let make = || {
            let s = split.len();
            let mut a: Vec<f64> = split
                .iter()
                .flat_map(|&i| split.iter().map(move |&j| kp[i * n + j]))
                .collect();
            eigenvalues(&mut a, s)
        };
        cached(
            &mut self.known_u,
            [p.e.to_bits(), p.nu.to_bits()],
            make,
            known,
        )
    }

    /// The eigenvalues of the first-order split block, `[[0, I], [-kp, -ct]]` on `split`
    /// (`ct`: the velocity matrix of the last [`Scaled::damping`]), into `known`.
    pub fn known_damped(
        &mut self,
        split: &[usize],
        kp: &[f64],
        ct: &[f64],
        known: &mut Vec<(f64, f64)>,
    ) -> bool {
        let Some((key, _)) = self.damp else {
            return false;
        };
        let n = (kp.len() as f64).sqrt() as usize;
        let make = || {
            let s = split.len();
            let d = 2 * s;
            let mut a = vec![0.0; d * d];
            for (i, &ki) in split.iter().enumerate() {
                a[i * d + s + i] = 1.0;
                for (j, &kj) in split.iter().enumerate() {
                    a[(s + i) * d + j] = -kp[ki * n + kj];
                    a[(s + i) * d + s + j] = -ct[ki * n + kj];
                }
            }
            eigenvalues(&mut a, d)
        };
        cached(&mut self.known_d, key, make, known)
    }
}

thread_local! {
    static CACHE: RefCell<Option<Scaled>> = const { RefCell::new(None) };
}

/// `f` of the mass-normalised geometry of `p`, from this thread's cache (rebuilt when the
/// geometry changes).
pub fn with<R>(m: &PlateModel, p: &PlateParams, f: impl FnOnce(&mut Scaled) -> R) -> R {
    CACHE.with(|cell| match cell.try_borrow_mut() {
        Ok(mut slot) => {
            let key = geo_key(m, p);
            if slot.as_ref().is_none_or(|s| s.key != key) {
                *slot = Some(Scaled::new(m, p));
            }
            match slot.as_mut() {
                Some(s) => f(s),
                None => f(&mut Scaled::new(m, p)),
            }
        }
        Err(_) => f(&mut Scaled::new(m, p)),
    })
}
