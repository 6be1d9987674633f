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
//! `folder_lock`), [`batch`] a list, [`chart`] a grid of them (VE vs H), [`sizing`] the least
//! mass that meets a requirement, and [`report`] compares the results; [`summary`] words a result in physical units; [`slurm`] writes a
//! batch's job-array scripts and [`status`] reads the state of its study folders.
//!
//! Layout, one folder per layer: [`problem`] (what is optimized), [`search`] (how),
//! [`persist`] (checkpoints and locks), [`workflow`] (studies, batches, reports, charts) and
//! [`cluster`] (Slurm, status); every module is also re-exported at the root. The library
//! prints nothing and exits no process: progress, news and the text of results go to the
//! caller's [`monitor::Monitor`], which also says when to stop; long runs return outcome
//! enums; errors are classified by [`error_class`].

pub mod cluster;
pub mod error_class;
pub mod persist;
pub mod problem;
pub mod search;
pub mod workflow;

// Every module at the crate root too, so that a path names a concept (`optimize::chart`) and
// not its layer.
pub use cluster::{slurm, status};
pub use persist::checkpoint;
pub(crate) use persist::folder_lock;
pub use problem::{linear_objective, objective, robustness, space, study, tuning};
pub(crate) use search::progress;
pub use search::{cmaes, evaluator, monitor, seed_designs, simplex, solver, staged, swarm};
pub use workflow::{
    batch, best_design_check, cell_evaluation, chart, chart_cells, chart_invariants,
    document_check, mass_bracket, report, size_report, size_spec, size_verification, sizing,
    study_run, summary, turbulent_check,
};
// How the chart and the reports are drawn and written, and their progress lines: internal.
pub(crate) use workflow::{chart_figure, chart_report, job_progress};
