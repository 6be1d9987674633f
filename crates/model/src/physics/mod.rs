//! The physics: the bridge in nondimensional form ([`units`], MODEL.md §1–§2), its cables,
//! Galerkin basis and natural modes (§3–§4), the quasi-steady aerodynamics (§5), the absorber
//! laws (§7), and the assembled first-order system with its linearization (§6).

pub mod absorber;
pub mod aero;
pub(crate) mod aero_gusts;
pub(crate) mod aero_loads;
pub mod assembly;
pub mod bridge;
pub mod cable;
pub mod galerkin;
pub mod hysteretic_tuning;
pub mod linear;
pub mod modes;
pub mod turbulence;
pub mod units;
