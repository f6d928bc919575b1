//! One arithmetic for the model builders, so that each model's matrices are written once.
//!
//! A builder written over `T: Num` runs with `T = f64` for one point; the sweeps' lane
//! builders ([`super::clutch::scaled_stiffness_lanes`]) call that same `f64` builder in a
//! loop over the lanes of a group, which the compiler vectorises across lanes with every
//! entry in registers, so every lane gets the scalar builder's bits. (An elementwise lane
//! type `Lanes<W>: Num`, one vector per operation, gave the same bits but built every
//! intermediate matrix through memory: 4-5x slower per point on AVX-512, +14 % on AVX2, so it
//! was dropped.) No operation is fused (Rust never contracts `a * b + c`).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The operations a builder may use.
pub trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The constant `x`.
    fn splat(x: f64) -> Self;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
}

impl Num for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}
