//! The cells of a design chart and their outcomes ([`crate::chart`] runs them): the chart
//! document, a cell (law × mass budget × stroke limit), its runs and its evaluated answer, with
//! the labels and the rows the invariants are checked on. Plain data, shared by the runner,
//! the report (`chart_report`) and the figure (`chart_figure`), so that
//! neither of those depends on the runner.

use crate::cell_evaluation::{DesignEvaluation, EvaluationSettings};
use crate::study::Parameter;
use crate::study_run::StudyResult;
use model::hysteretic_tuning::YieldingVe;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The chart document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChartConfig {
    pub name: String,
    /// Output folder, relative to the chart file (default `out/<name>` in the working folder).
    #[serde(default)]
    pub out: Option<PathBuf>,
    /// Total device mass as fractions of m_d·l.
    pub mass_budgets: Vec<f64>,
    /// Stroke limits (m); `null` is a column without a limit.
    pub stroke_limits_m: Vec<Option<f64>>,
    /// Study documents (relative to the chart file) whose variables, speeds and solver are
    /// used for the visco-elastic and for the hysteretic cells.
    pub viscoelastic_study: PathBuf,
    pub hysteretic_study: PathBuf,
    /// Seeds of the hysteretic swarm: the cell's visco-elastic optimum turned into yielding VEs
    /// with these settings (one particle each).
    #[serde(default)]
    pub hysteretic_seeds: Vec<YieldingVe>,
    /// Solver overrides for every cell (particle-swarm studies).
    #[serde(default)]
    pub particles: Option<usize>,
    #[serde(default)]
    pub iterations: Option<u64>,
    /// Solver seeds: every cell is optimized once per seed (its evidence of convergence).
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// What each optimum is evaluated for.
    #[serde(default)]
    pub evaluation: EvaluationSettings,
    /// Each optimum (and the bare deck) also in turbulent wind (issue 22); absent: no column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turbulence: Option<crate::turbulent_check::TurbulentCheck>,
}

fn default_seeds() -> Vec<u64> {
    vec![1, 2]
}

/// A cell whose runs differ by more than this (relative spread of their best objectives) is
/// flagged "not converged".
pub const CONVERGENCE_SPREAD: f64 = 0.05;

/// The two laws of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    Viscoelastic,
    Hysteretic,
}

impl Law {
    /// "ve" or "h" (folder names).
    pub fn short(self) -> &'static str {
        match self {
            Law::Viscoelastic => "ve",
            Law::Hysteretic => "h",
        }
    }
    /// "VE" or "H".
    pub fn label(self) -> &'static str {
        match self {
            Law::Viscoelastic => "VE",
            Law::Hysteretic => "H",
        }
    }
}

impl std::str::FromStr for Law {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "viscoelastic" | "ve" => Ok(Law::Viscoelastic),
            "hysteretic" | "h" => Ok(Law::Hysteretic),
            _ => Err(format!(
                "'{s}' is not a law: viscoelastic (ve) or hysteretic (h)"
            )),
        }
    }
}

/// One cell of the chart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub law: Law,
    pub mass_budget_fraction: f64,
    pub stroke_limit_m: Option<f64>,
}

impl Cell {
    /// Folder name, e.g. `h-0.3pct-2m`, `ve-1pct-none`.
    pub fn name(&self) -> String {
        format!(
            "{}-{}-{}",
            self.law.short(),
            mass_label(self.mass_budget_fraction),
            stroke_label(self.stroke_limit_m)
        )
    }
}

/// `0.3pct` for 0.003.
pub fn mass_label(f: f64) -> String {
    format!("{}pct", trim(100.0 * f))
}

/// `2m` or `none`.
pub fn stroke_label(s: Option<f64>) -> String {
    s.map(|x| format!("{}m", trim(x)))
        .unwrap_or_else(|| "none".into())
}

pub fn trim(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// One optimization of a cell.
#[derive(Debug, Clone)]
pub struct CellRun {
    /// `seed 1`, `repair 1`, ...
    pub label: String,
    /// Whether it is one of the chart's independent seeds (not a repair).
    pub independent: bool,
    pub result: StudyResult,
}

/// A finished cell: its runs, the best of them, and the evaluation of that optimum.
pub struct CellOutcome {
    pub cell: Cell,
    pub runs: Vec<CellRun>,
    /// Index of the best run.
    pub best: usize,
    pub evaluation: DesignEvaluation,
    /// The optimum in turbulent wind, if the chart asks for it.
    pub turbulent: Option<crate::turbulent_check::TurbulentEvaluation>,
    /// Invariant violations that made the chart rerun this cell, in words.
    pub repairs: Vec<String>,
}

impl CellOutcome {
    /// The result of the best run.
    pub fn result(&self) -> &StudyResult {
        &self.runs[self.best].result
    }

    /// Relative spread (max − min)/|min| of the independent runs' best objectives.
    pub fn spread(&self) -> f64 {
        let v: Vec<f64> = self
            .runs
            .iter()
            .filter(|r| r.independent)
            .map(|r| r.result.best_objective)
            .collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if v.len() < 2 {
            0.0
        } else {
            (hi - lo) / lo.abs().max(1e-300)
        }
    }
}

/// The largest yield displacement of a study's design space (m): the top of its
/// `yield_displacement_m` variable, else the base design's largest y_y (as in its optimum).
pub fn largest_yield_m(r: &StudyResult) -> f64 {
    r.effective_study
        .variables
        .iter()
        .filter(|v| v.parameter == Parameter::YieldDisplacementM)
        .map(|v| v.max)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
        .unwrap_or_else(|| {
            r.best_design
                .clusters
                .iter()
                .filter_map(|c| match c.law {
                    model::design::LawConfig::Hysteretic {
                        yield_displacement_m,
                        ..
                    } => Some(yield_displacement_m),
                    _ => None,
                })
                .fold(0.0, f64::max)
        })
}

/// The index of the best of `runs` (lowest objective, the first on ties).
pub fn best_run(runs: &[CellRun]) -> usize {
    runs.iter().enumerate().fold(0, |b, (i, r)| {
        if r.result.best_objective < runs[b].result.best_objective {
            i
        } else {
            b
        }
    })
}
