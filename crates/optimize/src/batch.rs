//! Batch runs (`optimize --batch FILE`): a list of studies, each into `OUT/<name>/`; finished
//! studies (a matching `result.json`) are skipped, partial ones resume from their checkpoint,
//! and a report compares them at the end.

use crate::objective::Target;
use crate::study::Method;
use crate::study_run::{run_study, Outcome, Overrides, PreparedStudy};
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The batch document.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchConfig {
    /// Output root, relative to the batch file; default `out/<batch file name>` in the current
    /// folder. `optimize --batch FILE --out DIR` overrides both.
    #[serde(default)]
    pub out: Option<PathBuf>,
    pub studies: Vec<BatchEntry>,
    /// Write `OUT/report/report.md` at the end.
    #[serde(default = "yes")]
    pub report: bool,
    /// Include the bifurcation sweep (Fig. 5) in the report.
    #[serde(default = "yes")]
    pub report_sweep: bool,
}

fn yes() -> bool {
    true
}

/// One study of a batch, with its overrides.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchEntry {
    /// Output folder name.
    pub name: String,
    /// Study document, relative to the batch file.
    pub study: PathBuf,
    #[serde(default)]
    pub target: Option<Target>,
    #[serde(default)]
    pub method: Option<Method>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub particles: Option<usize>,
    #[serde(default)]
    pub iterations: Option<u64>,
    #[serde(default)]
    pub nm_iterations: Option<u64>,
    #[serde(default)]
    pub mass_budget_fraction: Option<f64>,
}

fn relative(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.parent().unwrap_or(Path::new(".")).join(p)
    }
}

/// Runs the batch into `out` (else the batch's `out`, else `out/<batch file name>`); returns
/// whether it was interrupted.
pub fn run_batch(
    path: &Path,
    out: Option<&Path>,
    default_target: Target,
    cli: &Overrides,
    fresh: bool,
    quiet: bool,
    stop: &'static AtomicBool,
) -> Result<bool> {
    let batch: BatchConfig = model::json::load_json(path, &[])?;
    for (i, e) in batch.studies.iter().enumerate() {
        if e.name.is_empty()
            || e.name.contains(['/', '\\'])
            || batch.studies[..i].iter().any(|o| o.name == e.name)
        {
            return Err(model::error::invalid(
                format!("{}: studies[{i}].name", path.display()),
                format!("{:?}", e.name),
                "-",
                "a unique folder name without slashes",
            )
            .into());
        }
    }
    let root = match (out, &batch.out) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(o)) => relative(path, o),
        (None, None) => Path::new("out").join(path.file_stem().unwrap_or("batch".as_ref())),
    };
    let mut dirs = Vec::new();
    for e in &batch.studies {
        let o = Overrides {
            name: Some(e.name.clone()),
            method: cli.method.or(e.method),
            seed: cli.seed.or(e.seed),
            particles: cli.particles.or(e.particles),
            iterations: cli.iterations.or(e.iterations),
            nm_iterations: cli.nm_iterations.or(e.nm_iterations),
            max_evaluations: cli.max_evaluations,
            mass_budget_fraction: cli.mass_budget_fraction.or(e.mass_budget_fraction),
        };
        let target = e.target.unwrap_or(default_target);
        let p = PreparedStudy::load(&relative(path, &e.study), target, &o)?;
        let out = root.join(&e.name);
        match run_study(&p, &out, fresh, quiet, stop)? {
            Outcome::Finished(r, secs) => {
                if secs == 0.0 {
                    let best = crate::summary::best_versus_uncontrolled(&r);
                    println!("{}: already finished: {best}", e.name);
                } else {
                    crate::summary::print_result(
                        &r,
                        &out,
                        crate::summary::Completion::Now { seconds: secs },
                    );
                }
            }
            Outcome::Interrupted => {
                eprintln!(
                    "interrupted during {}: rerun the same command to resume",
                    e.name
                );
                return Ok(true);
            }
        }
        dirs.push(out);
    }
    if batch.report {
        let report_dir = root.join("report");
        crate::report::report_command(&dirs, &report_dir, 1200.0, batch.report_sweep, quiet)?;
    }
    Ok(false)
}
