//! One study run into an output folder: load and check everything, hash the effective
//! configuration, refuse a foreign checkpoint, resume a matching one, run the solver, and write
//! `result.json` (deterministic: no timings) and `best_design.json` (a design `bridge` accepts).

use crate::checkpoint::{read_matching, RunRecord};
use crate::objective::{BridgeObjective, Evaluation, LedgerCounts, StudyObjective, Target};
use crate::solver::{run, RunContext};
use crate::space::{reflect, DesignSpace};
use crate::study::{Method, StudyConfig};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use model::design::DesignConfig;
use model::io::{prepare_output_dir, write_json};
use model::{Bridge, BridgeConfig};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// Command-line choices that override the study document.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Overrides {
    /// Study name (a batch names each study after its folder).
    pub name: Option<String>,
    pub method: Option<Method>,
    pub seed: Option<u64>,
    pub particles: Option<usize>,
    pub iterations: Option<u64>,
    pub nm_iterations: Option<u64>,
    pub max_evaluations: Option<u64>,
    pub mass_budget_fraction: Option<f64>,
}

/// A loaded study, ready to run.
pub struct PreparedStudy {
    pub study: StudyConfig,
    pub target: Target,
    pub bridge_config: BridgeConfig,
    pub bridge: Bridge,
    pub base: DesignConfig,
    pub config_hash: String,
}

/// `result.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StudyResult {
    pub study: String,
    pub target: Target,
    pub config_hash: String,
    pub best_objective: f64,
    pub best_design: DesignConfig,
    pub best_parameters: Vec<(String, f64)>,
    /// Per wind speed, the best design's metric (post-flutter) or its flutter speed.
    pub best_values: Vec<f64>,
    pub uncontrolled_objective: f64,
    pub iterations: u64,
    pub evaluations: u64,
    pub diverged_evaluations: u64,
    pub infeasible_evaluations: u64,
    pub failed_evaluations: u64,
    pub record: RunRecord,
    /// The study document with the command-line overrides applied.
    pub effective_study: StudyConfig,
    /// The bridge configuration used (with the study's modes and simulation overrides).
    pub bridge_config: BridgeConfig,
}

impl PreparedStudy {
    /// Loads the study, its bridge and base design, applies the overrides and hashes it all.
    pub fn load(path: &Path, target: Target, o: &Overrides) -> Result<PreparedStudy> {
        let mut study = StudyConfig::load(path)?;
        if let Some(n) = &o.name {
            study.name = n.clone();
        }
        let s = &mut study.solver;
        if let Some(m) = o.method {
            s.method = m;
        }
        if let Some(v) = o.seed {
            s.seed = v;
        }
        if let Some(v) = o.particles {
            s.particles = v;
        }
        if let Some(v) = o.iterations {
            s.iterations = v;
        }
        if let Some(v) = o.nm_iterations {
            s.nm_iterations = v;
        }
        if let Some(v) = o.max_evaluations {
            s.max_evaluations = v;
        }
        if let Some(v) = o.mass_budget_fraction {
            study.mass_budget_fraction = Some(v);
        }
        study.validate()?;
        let bridge_path = StudyConfig::resolve(path, &study.bridge);
        let mut bridge_config = BridgeConfig::load(&bridge_path)?;
        if let Some(n) = study.modes_per_field {
            bridge_config.analysis.modes_per_field = n;
        }
        let pf = &study.post_flutter;
        if let Some(d) = pf.duration_s {
            bridge_config.simulation.duration_s = d;
        }
        if let Some(r) = pf.relative_tolerance {
            bridge_config.simulation.relative_tolerance = r;
        }
        let bridge = Bridge::new(&bridge_config)?;
        let base_path = StudyConfig::resolve(path, &study.base_design);
        let base = DesignConfig::load(&base_path)?;
        base.validate(&bridge)
            .map_err(|e| e.in_document(&base_path.display().to_string()))?;
        let hashed = serde_json::json!({
            "study": study, "target": target, "bridge": bridge_config, "base_design": base,
            "program": env!("CARGO_PKG_VERSION"),
        });
        let digest = Sha256::digest(serde_json::to_vec(&hashed)?);
        let config_hash = digest.iter().take(12).map(|b| format!("{b:02x}")).collect();
        Ok(PreparedStudy {
            study,
            target,
            bridge_config,
            bridge,
            base,
            config_hash,
        })
    }

    /// The design space and objective of the study.
    pub fn objective(&self) -> Result<BridgeObjective> {
        let space = DesignSpace::new(&self.study, self.base.clone(), &self.bridge)
            .map_err(|e| e.in_document(&self.study.name))?;
        Ok(BridgeObjective::new(
            self.bridge.clone(),
            space,
            self.target,
            self.study.post_flutter.clone(),
            self.study.flutter.clone(),
            self.bridge_config.simulation.clone(),
        )?)
    }
}

/// How a study run ended.
pub enum Outcome {
    /// Finished now or earlier (`result.json` present and matching).
    Finished(Box<StudyResult>, f64),
    /// Stopped by Ctrl-C after writing a checkpoint.
    Interrupted,
}

/// Runs (or resumes, or skips if finished) a prepared study into `out`.
pub fn run_study(
    p: &PreparedStudy,
    out: &Path,
    fresh: bool,
    quiet: bool,
    stop: &'static AtomicBool,
) -> Result<Outcome> {
    prepare_output_dir(out)?;
    let _lock = crate::folder_lock::FolderLock::acquire(out)?; // held until this run returns
    crate::checkpoint::remove_stale_temporaries(out);
    let ckpt = out.join("checkpoint.json");
    let result_path = out.join("result.json");
    if fresh {
        for f in [&ckpt, &result_path, &out.join("best_design.json")] {
            if f.exists() {
                std::fs::remove_file(f)
                    .with_context(|| format!("cannot remove {}", f.display()))?;
            }
        }
    }
    let resumed = read_matching(&ckpt, &p.config_hash)?;
    if let Ok(text) = std::fs::read_to_string(&result_path) {
        if let Ok(r) = serde_json::from_str::<StudyResult>(&text) {
            if r.config_hash == p.config_hash {
                return Ok(Outcome::Finished(Box::new(r), 0.0));
            }
        }
    }
    if let (Some(doc), false) = (&resumed, quiet) {
        eprintln!(
            "{}: resuming from {} ({} phase, {} evaluations done)",
            p.study.name,
            ckpt.display(),
            doc.phase_name,
            doc.record.ledger.evaluations
        );
    }
    let started = Instant::now();
    let objective = p.objective()?;
    let s = &p.study.solver;
    let planned = match s.method {
        Method::Pso => s.iterations,
        Method::NelderMead => s.nm_iterations,
        Method::PsoThenNm => s.iterations + s.nm_iterations,
    };
    let bar = (!quiet).then(|| {
        let b = ProgressBar::new(planned);
        b.set_style(
            ProgressStyle::with_template(
                "{prefix} {bar:30} it {pos}/{len} {elapsed_precise} ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_prefix(p.study.name.clone());
        b
    });
    let space = objective.space.clone();
    let best_path: PathBuf = out.join("best_so_far.json");
    let on_best = Arc::new(move |u: &[f64], cost: f64| {
        let d = space.design(u, "best so far");
        let _ = write_json(
            &best_path,
            &serde_json::json!({"objective": cost, "parameters": space.describe(u), "design": d}),
        );
    });
    let ctx = RunContext {
        checkpoint_path: ckpt,
        config_hash: p.config_hash.clone(),
        stop,
        bar: bar.clone(),
        on_best,
    };
    let outcome = run(&objective, s, &objective.space.start_point(), &ctx)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if outcome.interrupted {
        return Ok(Outcome::Interrupted);
    }
    let best_u: Vec<f64> = outcome.best_param.iter().map(|&x| reflect(x)).collect();
    let best_design = objective
        .space
        .design(&best_u, &format!("{} (optimized)", p.study.name));
    // Re-evaluate the best design (uncounted) for its per-speed breakdown.
    let counts_before: LedgerCounts = objective.ledger().counts();
    let e: Evaluation = objective.evaluate(&best_u);
    objective.ledger().restore(counts_before);
    let c = outcome.record.ledger;
    let result = StudyResult {
        study: p.study.name.clone(),
        target: p.target,
        config_hash: p.config_hash.clone(),
        best_objective: outcome.best_cost,
        best_parameters: objective.space.describe(&best_u),
        best_design: best_design.clone(),
        best_values: e.values,
        uncontrolled_objective: objective.uncontrolled,
        iterations: outcome.iterations,
        evaluations: c.evaluations,
        diverged_evaluations: c.diverged,
        infeasible_evaluations: c.infeasible,
        failed_evaluations: c.failed,
        record: outcome.record,
        effective_study: p.study.clone(),
        bridge_config: p.bridge_config.clone(),
    };
    write_json(&out.join("best_design.json"), &best_design)?;
    write_json(&result_path, &result)?;
    Ok(Outcome::Finished(
        Box::new(result),
        started.elapsed().as_secs_f64(),
    ))
}
