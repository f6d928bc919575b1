//! eekrs: a sweep engine for friction-induced vibration of a dry-clutch pressure plate.
//!
//! The crate has two rooms. [`kernel`] holds the numerics (the 6-DOF lumped model of
//! Wickramarachi, Singh & Bailey, Inter-Noise 2002, its matrices, balanced eigenvalue solvers,
//! parallel sweeps); it never names Python and is what `cargo test` exercises. `py` (behind the
//! `python` feature that maturin turns on) holds every binding.
//!
//! Units are SI throughout. A mode is unstable when `Re(lambda) > 0`.

// Matrix code indexes rows and columns by number on purpose: it mirrors the equations.
#![allow(clippy::needless_range_loop)]

pub mod kernel;

#[cfg(feature = "python")]
mod py;
