//! # optimize — design optimization of tuned-mass-damper arrays
//!
//! Minimize J(θ) over the absorber design θ (Bouc–Wen or visco-elastic parameters, cluster
//! positions, mass shares) at a fixed total device mass:
//!
//! ```text
//! post-flutter:  J = Σ_{U ∈ speeds} ∫₀ᵀ |u̇(l/4, t; U)| dt      (MODEL.md §8)
//! flutter:       J = −U_f(θ)                                   (MODEL.md §6)
//! ```
//!
//! [`study`] reads the study document, [`space`] maps normalized coordinates to designs,
//! [`objective`] evaluates designs (the `StudyObjective` trait the solvers call), [`solver`]
//! drives argmin's particle swarm and Nelder–Mead, [`staged`] the CMA-ES stages ([`cmaes`]),
//! with [`checkpoint`]ing; [`tuning`] solves the linear-TMD allocation LP with
//! clarabel and tunes by Den Hartog; [`study_run`] runs one study into a folder (locked by
//! [`folder_lock`]), [`batch`] a list, [`chart`] a grid of them (VE vs H), and [`report`]
//! compares the results; [`summary`] words a result in physical units; [`slurm`] writes a
//! batch's job-array scripts and [`status`] reads the state of its study folders.

pub mod batch;
pub mod best_design_check;
pub mod cell_evaluation;
pub mod chart;
pub mod chart_figure;
pub mod chart_invariants;
pub mod chart_report;
pub mod checkpoint;
pub mod cmaes;
pub mod document_check;
pub mod evaluator;
pub mod exit_code;
pub mod folder_lock;
pub mod job_progress;
pub mod linear_objective;
pub mod objective;
pub mod progress;
pub mod progress_display;
pub mod report;
pub mod robustness;
pub mod seed_designs;
pub mod simplex;
pub mod slurm;
pub mod solver;
pub mod space;
pub mod staged;
pub mod status;
pub mod study;
pub mod study_run;
pub mod summary;
pub mod swarm;
pub mod tuning;
