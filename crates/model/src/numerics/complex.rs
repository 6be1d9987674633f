//! The complex scalar shared by the eigen-solvers ([`crate::eigen`], [`crate::hqr`]) and the
//! flutter analysis ([`crate::flutter`]).

/// Complex double.
pub type C64 = nalgebra::Complex<f64>;
