//! General numerics, free of the bridge: adaptive Runge–Kutta integration with dense output
//! and events, eigen-solvers (Hessenberg QR), Gauss–Legendre quadrature, SIMD kernels, roots
//! on a step's dense output, a branch-free arctangent, complex scalars and polynomial fits.

pub(crate) mod atan;
pub mod complex;
pub(crate) mod dense_root;
pub mod eigen;
pub mod fit;
pub mod hqr;
pub mod integrate;
pub mod quadrature;
pub(crate) mod simd;
pub(crate) mod turning_points;
