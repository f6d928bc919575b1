//! From eigenvalues to the reported roots (MODEL.md, "Eigenvalues, as reported").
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

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Principal square root of `a + ib` (`Re >= 0`), without overflow for large arguments.
#[inline]
pub fn csqrt(a: f64, b: f64) -> (f64, f64) {
    if a == 0.0 && b == 0.0 {
        return (0.0, b);
    }
    // |a + ib| by the plain formula where a^2 + b^2 can neither overflow nor lose digits to
    // underflow (a few times faster than libm's hypot); hypot outside that range.
    let m = a.abs().max(b.abs());
    let r = if (1e-150..=1e150).contains(&m) {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    };
    let t = ((a.abs() + r) * 0.5).sqrt();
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
}
