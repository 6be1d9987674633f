//! The VE-vs-H design chart (`optimize chart CHART.json`, issue 8): optimized visco-elastic and
//! hysteretic arrays on a grid of mass budgets × stroke limits, each cell a resumable study
//! folder `OUT/<law>-<mass>-<stroke>/`; then every optimum evaluated
//! ([`crate::cell_evaluation`]: flutter speed, responses, whole branch, long run, robustness)
//! into `OUT/<cell>/evaluation.json`, and the chart drawn: `chart.svg` (u(l/4) at 65 m/s and
//! the flutter speed against the mass), `fig5_<mass>.svg` (the branches of every optimum of a
//! mass) and `chart.md` (the tables and the verdict per cell).
//!
//! The hysteretic study of a cell is seeded with the visco-elastic optimum of the same cell
//! turned into yielding VEs ([`model::hysteretic_tuning::yielding_ve`]), so it runs second;
//! a cell with a stroke limit is also seeded with the optima of the same law and mass under
//! every looser limit, so the cells of a mass run from the loosest limit down.
//! Interrupted, the chart resumes where it stopped (finished cells are skipped, a partial one
//! resumes from its checkpoint, evaluations are kept) and ends with the same files.

use crate::cell_evaluation::{evaluate_design, DesignEvaluation, EvaluationSettings};
use crate::objective::Target;
use crate::study::{Seed, StrokeLimit};
use crate::study_run::{run_study, Outcome, Overrides, PreparedStudy, StudyResult};
use anyhow::{Context, Result};
use model::hysteretic_tuning::YieldingVe;
use model::io::{prepare_output_dir, write_atomic, write_json};
use model::paper_figures::{BifurcationPoint, Case};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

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
    /// Solver overrides for every cell.
    #[serde(default)]
    pub particles: Option<usize>,
    #[serde(default)]
    pub iterations: Option<u64>,
    #[serde(default)]
    pub seed: Option<u64>,
    /// What each optimum is evaluated for.
    #[serde(default)]
    pub evaluation: EvaluationSettings,
}

/// The two laws of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    Viscoelastic,
    Hysteretic,
}

impl Law {
    fn short(self) -> &'static str {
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

fn trim(x: f64) -> String {
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A loaded chart.
pub struct Chart {
    pub path: PathBuf,
    pub config: ChartConfig,
    pub root: PathBuf,
}

/// A finished cell: its study result and its evaluation.
pub struct CellOutcome {
    pub cell: Cell,
    pub result: StudyResult,
    pub evaluation: DesignEvaluation,
}

/// `evaluation.json`: the evaluation of a study's optimum, valid for one study configuration and
/// one set of evaluation settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct EvaluationFile {
    key: String,
    evaluation: DesignEvaluation,
}

fn key_of(value: &impl Serialize) -> Result<String> {
    let digest = Sha256::digest(serde_json::to_vec(value)?);
    Ok(digest.iter().take(12).map(|b| format!("{b:02x}")).collect())
}

impl Chart {
    /// Reads and checks a chart document.
    pub fn load(path: &Path) -> Result<Chart> {
        let config: ChartConfig = model::json::load_json(path, &[])?;
        let bad = |field: &str, value: String, valid: &str| -> anyhow::Error {
            model::error::invalid(format!("{}: {field}", path.display()), value, "-", valid).into()
        };
        if config.mass_budgets.is_empty() {
            return Err(bad("mass_budgets", "[]".into(), "at least one mass budget"));
        }
        for (i, &m) in config.mass_budgets.iter().enumerate() {
            crate::study::spec::MASS_BUDGET
                .check_at(&format!("{}: mass_budgets[{i}]", path.display()), m)?;
        }
        if config.stroke_limits_m.is_empty() {
            return Err(bad(
                "stroke_limits_m",
                "[]".into(),
                "at least one stroke limit (null for none)",
            ));
        }
        for (i, s) in config.stroke_limits_m.iter().enumerate() {
            if let Some(s) = s {
                crate::study::spec::STROKE_LIMIT
                    .check_at(&format!("{}: stroke_limits_m[{i}]", path.display()), *s)?;
            }
        }
        let root = match &config.out {
            Some(o) => path.parent().unwrap_or(Path::new(".")).join(o),
            None => PathBuf::from("out").join(&config.name),
        };
        Ok(Chart {
            path: path.to_path_buf(),
            config,
            root,
        })
    }

    /// The cells in the order of the chart's tables: per mass and stroke limit (as the chart
    /// document lists them), the visco-elastic one first.
    pub fn cells(&self) -> Vec<Cell> {
        let mut v = Vec::new();
        for &m in &self.config.mass_budgets {
            for &s in &self.config.stroke_limits_m {
                for law in [Law::Viscoelastic, Law::Hysteretic] {
                    v.push(Cell {
                        law,
                        mass_budget_fraction: m,
                        stroke_limit_m: s,
                    });
                }
            }
        }
        v
    }

    /// The cells in run order: per mass, the loosest stroke limit first (none, then
    /// decreasing), the visco-elastic cell before the hysteretic one, so that every cell can
    /// be seeded with the optima of the looser limits.
    pub fn run_order(&self) -> Vec<Cell> {
        let mut v = self.cells();
        let looseness = |s: Option<f64>| s.unwrap_or(f64::INFINITY);
        v.sort_by(|a, b| {
            let mass = |c: &Cell| {
                self.config
                    .mass_budgets
                    .iter()
                    .position(|&m| m == c.mass_budget_fraction)
            };
            mass(a)
                .cmp(&mass(b))
                .then(looseness(b.stroke_limit_m).total_cmp(&looseness(a.stroke_limit_m)))
                .then((a.law == Law::Hysteretic).cmp(&(b.law == Law::Hysteretic)))
        });
        v
    }

    /// The `result.json` of a cell, as an absolute path (seeds are otherwise resolved relative
    /// to the study document).
    fn result_path(&self, cell: &Cell) -> PathBuf {
        let dir = self.root.join(cell.name());
        std::path::absolute(&dir).unwrap_or(dir).join("result.json")
    }

    fn relative(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// The study of a cell, with its overrides.
    fn prepare(&self, cell: &Cell) -> Result<PreparedStudy> {
        let c = &self.config;
        let (template, mut seeds) = match cell.law {
            Law::Viscoelastic => (&c.viscoelastic_study, Vec::new()),
            Law::Hysteretic => {
                let result = self.result_path(&Cell {
                    law: Law::Viscoelastic,
                    ..cell.clone()
                });
                let seeds = c
                    .hysteretic_seeds
                    .iter()
                    .map(|how| Seed {
                        design: result.clone(),
                        as_yielding_ve: Some(*how),
                    })
                    .collect();
                (&c.hysteretic_study, seeds)
            }
        };
        // The optima of the same law and mass under every looser stroke limit: a search that
        // starts from violations alone can settle on stiff devices that ride with the deck,
        // while the looser optimum may already be within the limit.
        if let Some(limit) = cell.stroke_limit_m {
            for &looser in &c.stroke_limits_m {
                if looser.is_none_or(|l| l > limit) {
                    seeds.push(Seed {
                        design: self.result_path(&Cell {
                            stroke_limit_m: looser,
                            ..cell.clone()
                        }),
                        as_yielding_ve: None,
                    });
                }
            }
        }
        let o = Overrides {
            name: Some(cell.name()),
            mass_budget_fraction: Some(cell.mass_budget_fraction),
            stroke_limit_m: Some(cell.stroke_limit_m.map(StrokeLimit::All)),
            seeds: Some(seeds),
            particles: c.particles,
            iterations: c.iterations,
            seed: c.seed,
            ..Overrides::default()
        };
        PreparedStudy::load(&self.relative(template), Target::PostFlutter, &o)
            .with_context(|| format!("chart cell {}", cell.name()))
    }

    /// Runs (or resumes) every cell and evaluates its optimum; `None` if interrupted.
    pub fn run(&self, quiet: bool, stop: &'static AtomicBool) -> Result<Option<Vec<CellOutcome>>> {
        prepare_output_dir(&self.root)?;
        let mut done = Vec::new();
        for cell in self.run_order() {
            let p = self.prepare(&cell)?;
            let dir = self.root.join(cell.name());
            let result = match run_study(&p, &dir, false, quiet, stop)? {
                Outcome::Finished { result, seconds } => {
                    if !quiet {
                        crate::summary::print_result(
                            &result,
                            &dir,
                            crate::summary::Completion::Now { seconds },
                        );
                    }
                    *result
                }
                Outcome::AlreadyFinished(result) => *result,
                Outcome::Interrupted { kept_evaluations } => {
                    crate::summary::print_interrupted(&cell.name(), &dir, kept_evaluations);
                    return Ok(None);
                }
            };
            let evaluation = self.evaluate(&cell, &result, &dir, quiet)?;
            done.push(CellOutcome {
                cell,
                result,
                evaluation,
            });
        }
        let order = self.cells();
        done.sort_by_key(|x| order.iter().position(|c| *c == x.cell));
        Ok(Some(done))
    }

    /// The evaluation of a cell's optimum, from `evaluation.json` if it matches.
    fn evaluate(
        &self,
        cell: &Cell,
        result: &StudyResult,
        dir: &Path,
        quiet: bool,
    ) -> Result<DesignEvaluation> {
        let key = key_of(&(&result.config_hash, &self.config.evaluation))?;
        let path = dir.join("evaluation.json");
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(f) = serde_json::from_str::<EvaluationFile>(&text) {
                if f.key == key {
                    return Ok(f.evaluation);
                }
            }
        }
        if !quiet {
            eprintln!(
                "{}: evaluating the optimum (flutter, branch, long run, robustness)",
                cell.name()
            );
        }
        let evaluation = evaluate_design(
            &cell.name(),
            &result.bridge_config,
            Some(&result.best_design),
            &result.effective_study.post_flutter.speeds_m_s,
            &self.config.evaluation,
        )?;
        write_json(
            &path,
            &EvaluationFile {
                key,
                evaluation: evaluation.clone(),
            },
        )?;
        Ok(evaluation)
    }

    /// The uncontrolled bridge's evaluation (from `uncontrolled.json` if it matches).
    fn uncontrolled(&self, any: &StudyResult) -> Result<DesignEvaluation> {
        let key = key_of(&(&any.bridge_config, &self.config.evaluation))?;
        let path = self.root.join("uncontrolled.json");
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(f) = serde_json::from_str::<EvaluationFile>(&text) {
                if f.key == key {
                    return Ok(f.evaluation);
                }
            }
        }
        let mut e = self.config.evaluation.clone();
        e.robustness = false;
        let evaluation = evaluate_design(
            "uncontrolled",
            &any.bridge_config,
            None,
            &any.effective_study.post_flutter.speeds_m_s,
            &e,
        )?;
        write_json(
            &path,
            &EvaluationFile {
                key,
                evaluation: evaluation.clone(),
            },
        )?;
        Ok(evaluation)
    }

    /// Writes `chart.md`, `chart.svg` and the per-mass branch figures.
    pub fn write(&self, cells: &[CellOutcome]) -> Result<()> {
        let Some(first) = cells.first() else {
            return Ok(());
        };
        let uncontrolled = self.uncontrolled(&first.result)?;
        crate::chart_figure::chart_svg(&self.root.join("chart.svg"), self, cells, &uncontrolled)
            .map_err(anyhow::Error::msg)?;
        let points = |e: &DesignEvaluation| -> Vec<BifurcationPoint> {
            e.sweep
                .iter()
                .map(|(_, u, t)| match u.zip(*t) {
                    Some((u_m, theta_deg)) => BifurcationPoint::Lco { u_m, theta_deg },
                    None => BifurcationPoint::Diverged,
                })
                .collect()
        };
        let speeds: Vec<f64> = uncontrolled.sweep.iter().map(|s| s.0).collect();
        for &m in &self.config.mass_budgets {
            if speeds.is_empty() {
                break;
            }
            let mut names = vec!["uncontrolled".to_string()];
            let mut data = vec![points(&uncontrolled)];
            let mut designs = vec![None];
            for c in cells.iter().filter(|c| c.cell.mass_budget_fraction == m) {
                names.push(format!(
                    "{}, stroke limit {}",
                    c.cell.law.label(),
                    stroke_label(c.cell.stroke_limit_m)
                ));
                data.push(points(&c.evaluation));
                designs.push(Some(&c.result.best_design));
            }
            let cases: Vec<Case<&[BifurcationPoint]>> = names
                .iter()
                .zip(&data)
                .zip(&designs)
                .map(|((name, data), design)| Case {
                    name,
                    design: *design,
                    data: data.as_slice(),
                })
                .collect();
            model::paper_figures::fig5_bifurcation(
                &self.root.join(format!("fig5_{}.svg", mass_label(m))),
                &speeds,
                &cases,
                None,
            )
            .map_err(anyhow::Error::msg)?;
        }
        let md = crate::chart_report::markdown(self, cells, &uncontrolled);
        write_atomic(&self.root.join("chart.md"), md.as_bytes())?;
        Ok(())
    }
}

/// `optimize chart CHART`: runs, evaluates and draws; returns the exit code.
pub fn chart_command(path: &Path, quiet: bool, stop: &'static AtomicBool) -> Result<u8> {
    let chart = Chart::load(path)?;
    match chart.run(quiet, stop)? {
        None => Ok(130),
        Some(cells) => {
            chart.write(&cells)?;
            let mut s = String::new();
            let _ = write!(
                s,
                "wrote {}/{{chart.md, chart.svg, fig5_*.svg}}",
                chart.root.display()
            );
            println!("{s}");
            Ok(0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(stroke_limits_m: Vec<Option<f64>>) -> Chart {
        Chart {
            path: PathBuf::from("configs/chart.json"),
            config: ChartConfig {
                name: "t".into(),
                out: None,
                mass_budgets: vec![0.003, 0.001],
                stroke_limits_m,
                viscoelastic_study: "ve.json".into(),
                hysteretic_study: "h.json".into(),
                hysteretic_seeds: vec![],
                particles: None,
                iterations: None,
                seed: None,
                evaluation: EvaluationSettings::default(),
            },
            root: PathBuf::from("out/t"),
        }
    }

    /// Per mass (in the document's order) the loosest limit runs first, VE before H, so that
    /// the seeds of every limited cell (the looser optima) exist when it starts.
    #[test]
    fn cells_run_from_the_loosest_limit_down() {
        let c = chart(vec![Some(1.0), None, Some(2.0)]);
        let names: Vec<String> = c.run_order().iter().map(Cell::name).collect();
        assert_eq!(
            names,
            [
                "ve-0.3pct-none",
                "h-0.3pct-none",
                "ve-0.3pct-2m",
                "h-0.3pct-2m",
                "ve-0.3pct-1m",
                "h-0.3pct-1m",
                "ve-0.1pct-none",
                "h-0.1pct-none",
                "ve-0.1pct-2m",
                "h-0.1pct-2m",
                "ve-0.1pct-1m",
                "h-0.1pct-1m"
            ]
        );
        // The tables keep the document's order.
        assert_eq!(c.cells()[0].name(), "ve-0.3pct-1m");
    }
}
