//! Periodic orbits (limit cycles) of the nonlinear bridge, their continuation in the wind
//! speed and their stability — the whole bifurcation diagram of paper Fig. 5, unstable
//! branches and folds included.
//!
//! Three concerns are kept apart (as BifurcationKit.jl does):
//!
//! - **the problem** — a vector field ẋ = f(x, U) with its Jacobian: [`VectorField`],
//!   implemented for the bridge by [`AeroelasticField`] (MODEL.md §3–§7, analytic Jacobian);
//! - **the periodic-orbit formulation** — [`Shooting`]: single shooting on (x₀, T) with a
//!   Poincaré phase condition, the monodromy matrix from the variational equations integrated
//!   along the orbit by the simulator's Dormand–Prince scheme with its switching events
//!   ([`flow`]), the Floquet multipliers from it ([`floquet`]);
//! - **the continuation algorithm** — [`Continuation`]: pseudo-arclength with chord
//!   correctors, step control and the location of folds, branch points, period doublings and
//!   Neimark–Sacker points.
//!
//! [`hopf`] locates the Hopf points of the equilibrium branch (seeded by the linear flutter
//! analysis, MODEL.md §6) and computes their first Lyapunov coefficient; [`lco`] ties it all
//! together for a bridge and an absorber array in physical units: one branch per Hopf point
//! (or from the end of a time simulation), amplitudes at l/4, device strokes, multipliers and
//! special points, and the stable LCO amplitude at given wind speeds.
//!
//! ## Requirements
//! - The vector field is continuous; inside each switching regime smooth; switching surfaces
//!   are crossed transversally. This holds for the Bouc–Wen law of MODEL.md §7 with n ≥ 1
//!   (ż ∝ ẏ, |z|ⁿ vanish on the surfaces), so the flow is C¹ and its derivative passes the
//!   events unchanged (identity saltation).
//! - Hopf criticality needs a smooth field (uncontrolled bridge, VE-TMDs).
//!
//! ## Reference
//! - Yu. A. Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., Springer 2004.
//! - R. Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed., Springer 2010, ch. 7.
//! - E. L. Allgower, K. Georg, *Introduction to Numerical Continuation Methods*, SIAM 2003.
//! - R. Veltz, BifurcationKit.jl (problem / periodic-orbit formulation / continuation split).

pub mod aeroelastic_field;
pub mod continuation;
pub mod floquet;
pub mod flow;
pub mod hopf;
pub mod lco;
pub mod shooting;
pub mod vector_field;

pub use aeroelastic_field::AeroelasticField;
pub use continuation::{Continuation, ContinuationSettings, SpecialKind};
pub use shooting::Shooting;
pub use vector_field::VectorField;

/// Failures of the orbit machinery (converted to [`crate::ModelError`] with the wind speed at
/// the bridge level).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// The integration of the flow stopped (time in the field's unit).
    #[error("integration stopped at t̂ = {time:.4}: {reason}")]
    Integration { time: f64, reason: String },
    /// A solver failed (Newton, eigenvalues, a singular system).
    #[error("{0}")]
    Solver(String),
}
