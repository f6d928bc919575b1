//! Eigenvalues with right eigenvectors of a small dense real matrix, through faer, after
//! power-of-two balancing (`B = D^-1 A D`, so a vector `w` of `B` is `D w` for `A`).
//!
//! This is the path for mode shapes, tracking and sensitivities, where vectors are needed;
//! the sweep hot path uses [`super::hqr`] without vectors.

use faer::{c64, Mat};

use super::balance::balance;
use super::hqr::NoConvergence;

/// Eigenvalues `values[k]` and right eigenvectors `vectors[k]` (component `i` of vector `k`),
/// each vector scaled to unit 2-norm.
#[derive(Debug, Clone)]
pub struct Eigenpairs<const N: usize> {
    pub values: [c64; N],
    pub vectors: [[c64; N]; N],
}

pub fn eigen<const N: usize>(a: &[[f64; N]; N]) -> Result<Eigenpairs<N>, NoConvergence> {
    if a.iter().flatten().any(|x| !x.is_finite()) {
        return Err(NoConvergence);
    }
    let mut b = *a;
    let mut d = [1.0; N];
    balance(&mut b, &mut d);
    let m = Mat::<f64>::from_fn(N, N, |i, j| b[i][j]);
    let e = m.eigen().map_err(|_| NoConvergence)?;
    let s = e.S().column_vector();
    let u = e.U();
    let zero = c64::new(0.0, 0.0);
    let mut out = Eigenpairs {
        values: [zero; N],
        vectors: [[zero; N]; N],
    };
    for k in 0..N {
        out.values[k] = s[k];
        let mut norm2 = 0.0;
        for i in 0..N {
            let v = u[(i, k)] * d[i];
            norm2 += v.re * v.re + v.im * v.im;
            out.vectors[k][i] = v;
        }
        let inv = 1.0 / norm2.sqrt();
        if !inv.is_finite() {
            return Err(NoConvergence);
        }
        for v in out.vectors[k].iter_mut() {
            *v *= inv;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residuals_small_on_badly_scaled_matrix() {
        let a0 = [
            [4.0, -2.0, 1.0, 0.5],
            [1.0, 3.0, -1.0, 2.0],
            [0.3, 0.2, -1.0, 1.0],
            [2.0, -1.5, 0.7, 0.1],
        ];
        let dd = [1e-5, 1e-2, 1e2, 1e5];
        let mut a = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = dd[i] * a0[i][j] / dd[j];
            }
        }
        let e = eigen(&a).unwrap();
        for k in 0..4 {
            let lam = e.values[k];
            let v = e.vectors[k];
            let mut worst: f64 = 0.0;
            for i in 0..4 {
                let mut r = -lam * v[i];
                for j in 0..4 {
                    r += v[j] * a[i][j];
                }
                // residual relative to the row scale, which is what balancing can promise
                let row: f64 = a[i].iter().map(|x| x.abs()).sum();
                let vmax = v.iter().map(|x| x.norm()).fold(0.0, f64::max);
                worst = worst.max(r.norm() / (row * vmax + lam.norm() * v[i].norm()));
            }
            assert!(worst < 1e-12, "mode {k}: {worst}");
        }
    }
}
