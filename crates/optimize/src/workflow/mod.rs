//! What a user runs: one study into a folder ([`study_run`]), a batch of them ([`batch`]), the
//! VE-vs-H report ([`report`]) and design chart ([`chart`], its evaluation, invariants,
//! report and figure), the check of a best design ([`best_design_check`]) and of any document
//! ([`document_check`]), the least-mass sizing ([`sizing`]: its document, bracket, verification
//! and report), and the words of a result ([`summary`]).

pub mod batch;
pub mod best_design_check;
pub mod cell_evaluation;
pub mod chart;
pub mod chart_cells;
pub(crate) mod chart_figure;
pub mod chart_invariants;
pub(crate) mod chart_report;
pub mod document_check;
pub(crate) mod job_progress;
pub mod mass_bracket;
pub mod report;
pub mod size_report;
pub mod size_spec;
pub mod size_verification;
pub mod sizing;
pub mod study_run;
pub mod summary;
pub mod turbulent_check;
