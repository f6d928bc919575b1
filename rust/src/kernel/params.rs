//! Clutch parameters (paper Section 3) and the geometry they imply (docs/model.md, "Derived
//! quantities").
//!
//! Every parameter has a fixed slot in a flat `[f64; NPARAM]` vector so that sweeps can
//! overwrite any subset by index without allocating. The optional lumped overrides (`I_x`,
//! `I_y`, `m_f`, `r`) use NaN in that vector to mean "derive from the geometry"; the public
//! struct exposes them as `Option<f64>`.
//!
//! Derived values: plate mass `m = rho*pi*(r_o^2 - r_i^2)*(2l)`, `m_f = m/4`,
//! `I_x = I_y = m*(r_o^2 + r_i^2)/4 + m*(2l)^2/12`, contact radius
//! `r = sqrt((r_o^2 + r_i^2)/2)` (the radius at which four point springs resist tilt exactly
//! like a uniform cushion of the same total stiffness spread over the annulus).
//!
//! Speed and damping (issue 18, docs/model.md): the plate's speed `omega` [rad/s, signed,
//! about +z], the slip sign `slip` (+1: plate faster than the disc, today's friction
//! direction; -1: reversed), the polar inertia `J = m (r_o^2 + r_i^2)/2` (NaN = derived),
//! the uniform modal damping ratio `zeta`, the per-mode ratios `zeta_0..zeta_5` (NaN = use
//! `zeta`), the cushion loss factor `eta_c` and its reference frequency `f_ref` [Hz]
//! (NaN = derived: the lowest natural frequency of `(M, K_s)`, see `clutch::f_ref_hz`).

use super::error::{KernelError, Result};

/// Parameter slots, in the order of the flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(usize)]
pub enum Param {
    Mu = 0,
    KF,
    KC,
    Gamma,
    RI,
    RO,
    L,
    Rho,
    IX,
    IY,
    MF,
    R,
    Alpha,
    Beta,
    Omega,
    Slip,
    J,
    Zeta,
    EtaC,
    FRef,
    Zeta0,
    Zeta1,
    Zeta2,
    Zeta3,
    Zeta4,
    Zeta5,
}

pub const NPARAM: usize = 26;

/// Slot of `zeta_0`; `zeta_k` is slot `ZETA_MODES + k`.
pub const ZETA_MODES: usize = Param::Zeta0 as usize;

/// Names as the paper and the Python API spell them, in slot order.
pub const PARAM_NAMES: [&str; NPARAM] = [
    "mu", "k_f", "k_c", "gamma", "r_i", "r_o", "l", "rho", "I_x", "I_y", "m_f", "r", "alpha",
    "beta", "omega", "slip", "J", "zeta", "eta_c", "f_ref", "zeta_0", "zeta_1", "zeta_2", "zeta_3",
    "zeta_4", "zeta_5",
];

const ALL: [Param; NPARAM] = [
    Param::Mu,
    Param::KF,
    Param::KC,
    Param::Gamma,
    Param::RI,
    Param::RO,
    Param::L,
    Param::Rho,
    Param::IX,
    Param::IY,
    Param::MF,
    Param::R,
    Param::Alpha,
    Param::Beta,
    Param::Omega,
    Param::Slip,
    Param::J,
    Param::Zeta,
    Param::EtaC,
    Param::FRef,
    Param::Zeta0,
    Param::Zeta1,
    Param::Zeta2,
    Param::Zeta3,
    Param::Zeta4,
    Param::Zeta5,
];

impl Param {
    pub fn name(self) -> &'static str {
        PARAM_NAMES[self as usize]
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn from_index(i: usize) -> Option<Param> {
        ALL.get(i).copied()
    }

    pub fn from_name(name: &str) -> Result<Param> {
        PARAM_NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| ALL[i])
            .ok_or_else(|| KernelError::UnknownParameter {
                name: name.to_string(),
                valid: PARAM_NAMES.join(", "),
            })
    }

    /// Whether NaN in the flat vector means "derived" (from the geometry, or for
    /// `zeta_k` "use `zeta`").
    pub fn is_override(self) -> bool {
        matches!(
            self,
            Param::IX | Param::IY | Param::MF | Param::R | Param::J | Param::FRef
        ) || (self as usize) >= ZETA_MODES
    }
}

/// The model's inputs, SI units. `None` overrides are derived from the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClutchParams {
    /// Friction coefficient (constant, high slip speed).
    pub mu: f64,
    /// Lumped bending stiffness between neighbouring plate masses [N/m].
    pub k_f: f64,
    /// Total cushion stiffness [N/m].
    pub k_c: f64,
    /// Cushion asymmetry ratio (paper Eq. 1): `k_yf = gamma k_c/4`, `k_yr = k_c/(4 gamma)`.
    pub gamma: f64,
    /// Inner and outer radius of the friction face [m].
    pub r_i: f64,
    pub r_o: f64,
    /// Half the plate thickness: moment arm of the friction forces [m].
    pub l: f64,
    /// Plate density [kg/m^3].
    pub rho: f64,
    pub i_x: Option<f64>,
    pub i_y: Option<f64>,
    pub m_f: Option<f64>,
    pub r: Option<f64>,
    /// Rayleigh damping `C = alpha M + beta K_s` [1/s] and [s].
    pub alpha: f64,
    pub beta: f64,
    /// Plate speed about +z [rad/s], signed.
    pub omega: f64,
    /// Sign of the plate's speed relative to the disc: exactly +1 (today's friction
    /// direction) or -1 (`K_mu` reversed).
    pub slip: f64,
    /// Polar inertia [kg m^2]; `None`: `m (r_o^2 + r_i^2)/2`.
    pub j: Option<f64>,
    /// Uniform modal damping ratio of the modes of `(M, K_s)`.
    pub zeta: f64,
    /// Cushion loss factor (viscous equivalent `eta_c / omega_ref` times the cushion's `K`).
    pub eta_c: f64,
    /// Reference frequency of `eta_c` [Hz]; `None`: the lowest natural frequency of `(M, K_s)`.
    pub f_ref: Option<f64>,
    /// Per-mode damping ratios, modes of `(M, K_s)` by ascending frequency; `None`: `zeta`.
    pub zeta_modes: [Option<f64>; 6],
}

/// Lumped values derived from the geometry (or taken from the overrides).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Plate mass [kg] (from the geometry, even when `m_f` is overridden).
    pub m: f64,
    pub m_f: f64,
    pub i_x: f64,
    pub i_y: f64,
    pub r: f64,
    /// Polar inertia [kg m^2].
    pub j: f64,
}

fn opt(v: f64) -> Option<f64> {
    if v.is_nan() {
        None
    } else {
        Some(v)
    }
}

fn invalid(p: Param, value: f64, reason: &'static str) -> KernelError {
    KernelError::InvalidParameter {
        name: p.name(),
        value,
        reason,
    }
}

impl ClutchParams {
    /// Build from the flat vector (NaN overrides mean "derive") and validate.
    pub fn from_array(v: &[f64; NPARAM]) -> Result<Self> {
        let p = Self::from_array_unchecked(v);
        p.validate()?;
        Ok(p)
    }

    /// Build from the flat vector without validation (hot path; callers validate the axes).
    #[inline]
    pub fn from_array_unchecked(v: &[f64; NPARAM]) -> Self {
        ClutchParams {
            mu: v[0],
            k_f: v[1],
            k_c: v[2],
            gamma: v[3],
            r_i: v[4],
            r_o: v[5],
            l: v[6],
            rho: v[7],
            i_x: opt(v[8]),
            i_y: opt(v[9]),
            m_f: opt(v[10]),
            r: opt(v[11]),
            alpha: v[12],
            beta: v[13],
            omega: v[14],
            slip: v[15],
            j: opt(v[16]),
            zeta: v[17],
            eta_c: v[18],
            f_ref: opt(v[19]),
            zeta_modes: std::array::from_fn(|k| opt(v[ZETA_MODES + k])),
        }
    }

    pub fn to_array(&self) -> [f64; NPARAM] {
        let nan = f64::NAN;
        [
            self.mu,
            self.k_f,
            self.k_c,
            self.gamma,
            self.r_i,
            self.r_o,
            self.l,
            self.rho,
            self.i_x.unwrap_or(nan),
            self.i_y.unwrap_or(nan),
            self.m_f.unwrap_or(nan),
            self.r.unwrap_or(nan),
            self.alpha,
            self.beta,
            self.omega,
            self.slip,
            self.j.unwrap_or(nan),
            self.zeta,
            self.eta_c,
            self.f_ref.unwrap_or(nan),
            self.zeta_modes[0].unwrap_or(nan),
            self.zeta_modes[1].unwrap_or(nan),
            self.zeta_modes[2].unwrap_or(nan),
            self.zeta_modes[3].unwrap_or(nan),
            self.zeta_modes[4].unwrap_or(nan),
            self.zeta_modes[5].unwrap_or(nan),
        ]
    }

    /// Whether the 12x12 first-order problem is needed: any damping or speed.
    /// Otherwise the 6x6 undamped problem (with `slip` folded into `K_mu`).
    #[inline]
    pub fn is_first_order(&self) -> bool {
        self.alpha != 0.0
            || self.beta != 0.0
            || self.omega != 0.0
            || self.zeta != 0.0
            || self.eta_c != 0.0
            || self.zeta_modes.iter().any(|z| z.is_some_and(|z| z != 0.0))
    }

    /// [`ClutchParams::is_first_order`] of a flat parameter vector (`NPARAM` values; NaN
    /// `zeta_k` meaning "use `zeta`"), without building the struct (the sweeps' test).
    #[inline]
    pub fn is_first_order_flat(v: &[f64]) -> bool {
        let set = |x: f64| x != 0.0 && !x.is_nan();
        v[Param::Alpha as usize] != 0.0
            || v[Param::Beta as usize] != 0.0
            || v[Param::Omega as usize] != 0.0
            || v[Param::Zeta as usize] != 0.0
            || v[Param::EtaC as usize] != 0.0
            || v[ZETA_MODES..NPARAM].iter().any(|&x| set(x))
    }

    /// Whether the modal damping needs the modes of `(M, K_s)` (some `zeta_k` nonzero).
    #[inline]
    pub fn has_modal_damping(&self) -> bool {
        (0..6).any(|k| self.zeta_k(k) != 0.0)
    }

    /// The damping ratio of mode `k` of `(M, K_s)` (`zeta_k`, else `zeta`).
    #[inline]
    pub fn zeta_k(&self, k: usize) -> f64 {
        self.zeta_modes[k].unwrap_or(self.zeta)
    }

    /// Check every physical range; the error names the first offending parameter.
    pub fn validate(&self) -> Result<()> {
        let finite = |p: Param, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(invalid(p, v, "must be finite"))
            }
        };
        let positive = |p: Param, v: f64| {
            finite(p, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(invalid(p, v, "must be > 0"))
            }
        };
        let nonneg = |p: Param, v: f64| {
            finite(p, v)?;
            if v >= 0.0 {
                Ok(())
            } else {
                Err(invalid(p, v, "must be >= 0"))
            }
        };
        nonneg(Param::Mu, self.mu)?;
        positive(Param::KF, self.k_f)?;
        positive(Param::KC, self.k_c)?;
        positive(Param::Gamma, self.gamma)?;
        nonneg(Param::RI, self.r_i)?;
        positive(Param::RO, self.r_o)?;
        if self.r_i >= self.r_o {
            return Err(invalid(Param::RI, self.r_i, "must be < r_o"));
        }
        positive(Param::L, self.l)?;
        positive(Param::Rho, self.rho)?;
        for (p, v) in [
            (Param::IX, self.i_x),
            (Param::IY, self.i_y),
            (Param::MF, self.m_f),
            (Param::R, self.r),
        ] {
            if let Some(v) = v {
                positive(p, v)?;
            }
        }
        nonneg(Param::Alpha, self.alpha)?;
        nonneg(Param::Beta, self.beta)?;
        finite(Param::Omega, self.omega)?;
        if self.slip != 1.0 && self.slip != -1.0 {
            return Err(invalid(Param::Slip, self.slip, "must be exactly +1 or -1"));
        }
        if let Some(j) = self.j {
            positive(Param::J, j)?;
        }
        let ratio = |p: Param, v: f64| {
            nonneg(p, v)?;
            if v < 1.0 {
                Ok(())
            } else {
                Err(invalid(p, v, "must be < 1"))
            }
        };
        ratio(Param::Zeta, self.zeta)?;
        for (k, z) in self.zeta_modes.iter().enumerate() {
            if let (Some(z), Some(p)) = (z, Param::from_index(ZETA_MODES + k)) {
                ratio(p, *z)?;
            }
        }
        nonneg(Param::EtaC, self.eta_c)?;
        if let Some(f) = self.f_ref {
            positive(Param::FRef, f)?;
        }
        Ok(())
    }

    /// Plate mass, lumped masses, inertias and contact radius.
    #[inline(always)]
    pub fn derived(&self) -> Derived {
        let (m, i, r) = plate(self.r_i, self.r_o, self.l, self.rho);
        Derived {
            m,
            m_f: self.m_f.unwrap_or(m / 4.0),
            i_x: self.i_x.unwrap_or(i),
            i_y: self.i_y.unwrap_or(i),
            r: self.r.unwrap_or(r),
            j: self.j.unwrap_or_else(|| polar(m, self.r_i, self.r_o)),
        }
    }
}

/// Polar inertia of the annulus of mass `m` about its axis: `m (r_o^2 + r_i^2)/2`
/// (no thickness term).
#[inline(always)]
pub fn polar(m: f64, r_i: f64, r_o: f64) -> f64 {
    m * (r_o * r_o + r_i * r_i) / 2.0
}

/// The annular plate's mass `m`, tilt inertia `I` and mean contact radius `r` from its
/// radii, half-thickness `l` and density, for one point (`f64`) or a lane group: the one
/// formula behind [`ClutchParams::derived`] and the clutch lane builder.
#[inline(always)]
pub fn plate(r_i: f64, r_o: f64, l: f64, rho: f64) -> (f64, f64, f64) {
    let (ro2, ri2) = (r_o * r_o, r_i * r_i);
    let t = 2.0 * l;
    let m = rho * std::f64::consts::PI * (ro2 - ri2) * t;
    let i = m * (ro2 + ri2) / 4.0 + m * t * t / 12.0;
    let r = ((ro2 + ri2) / 2.0).sqrt();
    (m, i, r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::clutch::tests::sample;

    #[test]
    fn names_round_trip() {
        for (i, n) in PARAM_NAMES.iter().enumerate() {
            let p = Param::from_name(n).unwrap();
            assert_eq!(p.index(), i);
            assert_eq!(p.name(), *n);
        }
        let e = Param::from_name("kf").unwrap_err().to_string();
        assert!(e.contains("\"kf\"") && e.contains("k_f"), "{e}");
    }

    #[test]
    fn array_round_trip_keeps_overrides() {
        let mut p = sample();
        p.i_x = Some(0.02);
        let q = ClutchParams::from_array(&p.to_array()).unwrap();
        assert_eq!(p, q);
    }

    #[test]
    fn derived_annulus_values() {
        let p = sample();
        let d = p.derived();
        let area = std::f64::consts::PI * (0.11f64.powi(2) - 0.075f64.powi(2));
        let m = 7200.0 * area * 0.016;
        assert!((d.m - m).abs() < 1e-12 * m);
        assert!((d.m_f - m / 4.0).abs() < 1e-12 * m);
        let i = m * (0.11f64.powi(2) + 0.075f64.powi(2)) / 4.0 + m * 0.016f64.powi(2) / 12.0;
        assert!((d.i_x - i).abs() < 1e-12 * i && d.i_y == d.i_x);
        // The tilt stiffness of the four springs equals that of a uniform annular cushion.
        let r2_uniform =
            (0.11f64.powi(4) - 0.075f64.powi(4)) / (2.0 * (0.11f64.powi(2) - 0.075f64.powi(2)));
        assert!((d.r * d.r - r2_uniform).abs() < 1e-12);
    }

    #[test]
    fn validation_names_parameter_and_value() {
        let mut p = sample();
        p.r_i = 0.2;
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.contains("r_i") && e.contains("0.2") && e.contains("r_o"),
            "{e}"
        );
        let mut p = sample();
        p.k_c = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("k_c = NaN"));
        let mut p = sample();
        p.mu = -0.1;
        assert!(p.validate().is_err());
        let mut p = sample();
        p.m_f = Some(-1.0);
        assert!(p.validate().unwrap_err().to_string().contains("m_f"));
    }

    #[test]
    fn validation_of_speed_and_damping() {
        let msg = |f: &dyn Fn(&mut ClutchParams)| {
            let mut p = sample();
            f(&mut p);
            p.validate()
                .map(|_| String::new())
                .unwrap_or_else(|e| e.to_string())
        };
        let e = msg(&|p| p.slip = 0.5);
        assert!(e.contains("slip = 0.5") && e.contains("+1 or -1"), "{e}");
        assert!(msg(&|p| p.slip = -1.0).is_empty());
        assert!(msg(&|p| p.omega = -300.0).is_empty());
        assert!(msg(&|p| p.omega = f64::INFINITY).contains("omega = inf"));
        assert!(msg(&|p| p.zeta = 1.0).contains("zeta = 1: must be < 1"));
        assert!(msg(&|p| p.zeta = -0.01).contains("zeta = -0.01"));
        assert!(msg(&|p| p.zeta_modes[3] = Some(1.5)).contains("zeta_3 = 1.5"));
        assert!(msg(&|p| p.eta_c = -1.0).contains("eta_c = -1"));
        assert!(msg(&|p| p.j = Some(0.0)).contains("J = 0"));
        assert!(msg(&|p| p.f_ref = Some(-5.0)).contains("f_ref = -5"));
    }

    #[test]
    fn first_order_decision() {
        let p = sample();
        assert!(!p.is_first_order());
        assert!(!ClutchParams { slip: -1.0, ..p }.is_first_order());
        assert!(ClutchParams { omega: 1.0, ..p }.is_first_order());
        assert!(ClutchParams { eta_c: 0.1, ..p }.is_first_order());
        assert!(ClutchParams { zeta: 0.01, ..p }.is_first_order());
        let mut q = p;
        q.zeta_modes[2] = Some(0.0);
        assert!(!q.is_first_order() && !q.has_modal_damping());
        q.zeta_modes[2] = Some(0.02);
        assert!(q.is_first_order() && q.has_modal_damping());
        assert_eq!((q.zeta_k(2), q.zeta_k(0)), (0.02, 0.0));
        // NaN slots of the flat vector are "use zeta", not "nonzero"
        let v = p.to_array();
        assert!(v[ZETA_MODES..].iter().all(|x| x.is_nan()));
        assert!(!ClutchParams::from_array(&v).unwrap().is_first_order());
        assert!(!ClutchParams::is_first_order_flat(&v));
        for (slot, x) in [
            (12, 1.0),
            (13, 1e-5),
            (14, -3.0),
            (17, 0.01),
            (18, 0.1),
            (22, 0.02),
        ] {
            let mut w = v;
            w[slot] = x;
            assert!(ClutchParams::is_first_order_flat(&w), "slot {slot}");
            assert!(
                ClutchParams::from_array_unchecked(&w).is_first_order(),
                "slot {slot}"
            );
        }
        let d = p.derived();
        assert_eq!(d.j, d.m * (0.11f64.powi(2) + 0.075f64.powi(2)) / 2.0);
    }
}
