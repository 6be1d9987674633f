//! # model — aeroelastic suspension bridge with arrays of tuned mass dampers
//!
//! Implements the model statement `MODEL.md` of the project (Casalotti, Arena, Lacarbonara): the nondimensional
//! continuum model of a suspension bridge deck hung from two cables,
//!
//! ```text
//! m̄ ü + c₂ u̇ + u'''' − 2η_c u'' − 2(α_c/λ_c) ŷ_c'' ∫ŷ_c' u' = F₂ + F_c
//! J̄ θ̈ + c₃ θ̇ − γ θ'' − (b_c²/2)η_c θ'' − (b_c²/2)(α_c/λ_c) ŷ_c'' ∫ŷ_c' θ' = M + M_c
//! ```
//!
//! reduced by Galerkin on sin(kπx̂) (§4), loaded by quasi-steady nonlinear aerodynamics (§5),
//! linearized for flutter (§6), and controlled by visco-elastic or hysteretic (Bouc–Wen)
//! tuned mass dampers (§7).
//!
//! Layout: [`config`] and [`design`] read the physical JSON documents; [`units`] converts to
//! the nondimensional form; [`bridge`] builds the model ([`cable`], [`galerkin`], [`aero`]);
//! [`modes`] and [`flutter`] are the linear analyses ([`linear`], [`eigen`]); [`absorber`]
//! holds the restoring laws.

pub mod absorber;
pub mod aero;
pub mod aero_loads;
pub mod assembly;
pub mod atan;
pub mod branch_figure;
pub mod bridge;
pub mod cable;
pub mod complex;
pub mod config;
pub mod dense_root;
pub mod design;
pub mod document_kind;
pub mod eigen;
pub mod error;
pub mod fields;
pub mod figures;
pub mod fit;
pub mod flutter;
pub mod galerkin;
pub mod hqr;
pub mod hysteretic_tuning;
pub mod integrate;
pub mod io;
pub mod json;
pub mod linear;
pub mod modes;
pub mod orbits;
pub mod paper_figures;
pub mod quadrature;
pub mod response;
pub mod simd;
pub mod simulate;
pub mod turning_points;
pub mod units;

pub use bridge::Bridge;
pub use config::BridgeConfig;
pub use design::DesignConfig;
pub use error::{ModelError, Result};
