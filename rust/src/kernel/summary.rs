//! One row per point: the least stable root and the smallest pair discriminant.
//!
//! For a point with `m` reported roots `lambda_k = sigma_k + i 2 pi f_k`:
//! - `sigma_max = max_k sigma_k` (NaN roots ignored; the first maximum wins) and
//!   `f_hz_at_max` its frequency;
//! - `unstable = sigma_max > STABILITY_RTOL * |lambda at max|` (false for NaN);
//! - `pair_disc = min_{i<j} Re((nu_i - nu_j)^2)` with `nu = -(lambda / max|lambda|)^2`:
//!   positive while all pairs are distinct real `nu` (separate frequencies), negative once a
//!   pair has coalesced into flutter, smooth through the coalescence (its zero contour is the
//!   stability boundary); NaN if any root is NaN or all are zero, `+inf` for `m < 2`.

use rayon::prelude::*;

use super::roots::{abs2, STABILITY_RTOL};
use super::sweep::CHUNK;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// The summary of one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSummary {
    pub sigma_max: f64,
    pub f_hz_at_max: f64,
    pub unstable: bool,
    pub pair_disc: f64,
}

/// Summary of one point's `f_hz`, `sigma` (equal lengths).
pub fn summarize_point(f: &[f64], s: &[f64]) -> PointSummary {
    let m = f.len();
    let mut k = 0;
    let mut best = f64::NEG_INFINITY;
    for (i, &x) in s.iter().enumerate() {
        if x > best {
            best = x;
            k = i;
        }
    }
    let (sigma_max, f_hz_at_max) = if m == 0 {
        (f64::NAN, f64::NAN)
    } else {
        (s[k], f[k])
    };
    let lam = abs2(TWO_PI * f_hz_at_max, sigma_max);
    let unstable = sigma_max > STABILITY_RTOL * lam;
    PointSummary {
        sigma_max,
        f_hz_at_max,
        unstable,
        pair_disc: pair_disc(f, s),
    }
}

fn pair_disc(f: &[f64], s: &[f64]) -> f64 {
    let m = f.len();
    if m < 2 {
        return f64::INFINITY;
    }
    let mut scale = 0.0f64;
    for (&fk, &sk) in f.iter().zip(s) {
        let a = abs2(TWO_PI * fk, sk);
        if a.is_nan() {
            return f64::NAN;
        }
        scale = scale.max(a);
    }
    // nu_k = -(lambda_k / scale)^2, lambda = s + i w (one division per point, not 2m)
    let inv = 1.0 / scale;
    let nu = |k: usize| {
        let (re, im) = (s[k] * inv, TWO_PI * f[k] * inv);
        (-(re * re - im * im), -(2.0 * re * im))
    };
    let mut out = f64::INFINITY;
    for i in 0..m {
        let (ar, ai) = nu(i);
        for j in i + 1..m {
            let (br, bi) = nu(j);
            let (dr, di) = (ar - br, ai - bi);
            let v = dr * dr - di * di;
            if v.is_nan() {
                return f64::NAN;
            }
            out = out.min(v);
        }
    }
    out
}

/// Summary columns for `n` points (each of length `n`).
pub struct SummaryColumns<'b> {
    pub sigma_max: &'b mut [f64],
    pub f_hz_at_max: &'b mut [f64],
    pub unstable: &'b mut [bool],
    pub pair_disc: &'b mut [f64],
}

/// Fill `out` from the point-major `f_hz`, `sigma` of `m` roots per point, in parallel.
pub fn summarize(m: usize, f_hz: &[f64], sigma: &[f64], out: SummaryColumns<'_>) {
    let step = CHUNK * m.max(1);
    out.sigma_max
        .par_chunks_mut(CHUNK)
        .zip(out.f_hz_at_max.par_chunks_mut(CHUNK))
        .zip(out.unstable.par_chunks_mut(CHUNK))
        .zip(out.pair_disc.par_chunks_mut(CHUNK))
        .zip(f_hz.par_chunks(step).zip(sigma.par_chunks(step)))
        .for_each(|((((smax, fmax), unst), disc), (f, s))| {
            for i in 0..smax.len() {
                let r = summarize_point(&f[i * m..(i + 1) * m], &s[i * m..(i + 1) * m]);
                smax[i] = r.sigma_max;
                fmax[i] = r.f_hz_at_max;
                unst[i] = r.unstable;
                disc[i] = r.pair_disc;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stable_unstable_and_coalesced() {
        // Three distinct frequencies, all neutral: stable, positive discriminant.
        let r = summarize_point(&[100.0, 200.0, 300.0], &[0.0, 0.0, 0.0]);
        assert!(!r.unstable && r.sigma_max == 0.0 && r.pair_disc > 0.0);
        assert_eq!(r.f_hz_at_max, 100.0); // first maximum
                                          // A flutter pair (same f, sigma +-3): unstable, negative discriminant.
        let r = summarize_point(&[100.0, 100.0, 300.0], &[-3.0, 3.0, 0.0]);
        assert!(r.unstable && r.sigma_max == 3.0 && r.f_hz_at_max == 100.0);
        assert!(r.pair_disc < 0.0);
        // Closed form for the pair: nu = -(lambda/scale)^2, lambda = +-3 + i 2 pi 100.
        let w = TWO_PI * 100.0;
        let sc = (w * w + 9.0f64).sqrt().max(TWO_PI * 300.0);
        let d = 2.0 * 2.0 * 3.0 * w / (sc * sc); // |Im(nu_1 - nu_2)|, Re = 0
        assert!((r.pair_disc + d * d).abs() <= 1e-12 * d * d);
        // Round-off sigma below the threshold is not unstable.
        let r = summarize_point(&[100.0, 100.0], &[-1e-12, 1e-12]);
        assert!(!r.unstable);
    }

    #[test]
    fn nan_and_degenerate_points() {
        let r = summarize_point(&[f64::NAN; 3], &[f64::NAN; 3]);
        assert!(r.sigma_max.is_nan() && !r.unstable && r.pair_disc.is_nan());
        let r = summarize_point(&[1.0, f64::NAN], &[0.0, f64::NAN]);
        assert_eq!(r.sigma_max, 0.0);
        assert!(r.pair_disc.is_nan());
        assert!(summarize_point(&[0.0, 0.0], &[0.0, 0.0]).pair_disc.is_nan());
        assert_eq!(summarize_point(&[5.0], &[1.0]).pair_disc, f64::INFINITY);
    }

    #[test]
    fn parallel_columns_match_points() {
        let m = 6;
        let n = 3 * CHUNK + 17;
        let f: Vec<f64> = (0..n * m).map(|i| ((i * 7919) % 1000) as f64).collect();
        let s: Vec<f64> = (0..n * m)
            .map(|i| ((i * 104729) % 13) as f64 - 6.0)
            .collect();
        let (mut a, mut b, mut c, mut d) =
            (vec![0.0; n], vec![0.0; n], vec![false; n], vec![0.0; n]);
        summarize(
            m,
            &f,
            &s,
            SummaryColumns {
                sigma_max: &mut a,
                f_hz_at_max: &mut b,
                unstable: &mut c,
                pair_disc: &mut d,
            },
        );
        for i in 0..n {
            let r = summarize_point(&f[i * m..(i + 1) * m], &s[i * m..(i + 1) * m]);
            assert_eq!((a[i], b[i], c[i]), (r.sigma_max, r.f_hz_at_max, r.unstable));
            assert_eq!(d[i].to_bits(), r.pair_disc.to_bits());
        }
    }
}
