//! The solver driver (argmin PSO / Nelder–Mead, checkpoints, resume) on a cheap analytic
//! objective, through the same code path as the bridge objective.

use argmin::core::{CostFunction, Error};
use optimize::checkpoint::{read, read_matching, CheckpointError};
use optimize::objective::{Ledger, Status, StudyObjective};
use optimize::solver::{run, RunContext, RunOutcome};
use optimize::space::reflect;
use optimize::study::{Method, SolverSettings};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// f(u) = 1 + Σ w_i (r(u_i) − c_i)² with r the reflection into [0, 1]: minimum 1 at u = c.
struct Bowl {
    centre: Vec<f64>,
    ledger: Arc<Ledger>,
    /// Raise `stop` after this many evaluations (0 = never): simulates a Ctrl-C.
    stop_after: u64,
    stop: &'static AtomicBool,
    seen: AtomicU64,
}

impl Bowl {
    fn new(stop_after: u64, stop: &'static AtomicBool) -> Bowl {
        Bowl {
            centre: vec![0.3, 0.7, 0.55],
            ledger: Arc::new(Ledger::default()),
            stop_after,
            stop,
            seen: AtomicU64::new(0),
        }
    }
}

impl CostFunction for Bowl {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        self.ledger.record(Status::Ok);
        let n = self.seen.fetch_add(1, Ordering::SeqCst) + 1;
        if self.stop_after > 0 && n == self.stop_after {
            self.stop.store(true, Ordering::SeqCst);
        }
        Ok(1.0
            + u.iter()
                .zip(&self.centre)
                .enumerate()
                .map(|(i, (&x, &c))| (i + 1) as f64 * (reflect(x) - c).powi(2))
                .sum::<f64>())
    }
}

impl StudyObjective for Bowl {
    fn ledger(&self) -> &Arc<Ledger> {
        &self.ledger
    }
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("optimize-solvers-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn settings(method: Method) -> SolverSettings {
    SolverSettings {
        method,
        seed: 11,
        particles: 16,
        iterations: 60,
        nm_iterations: 400,
        nm_initial_step: 0.2,
        nm_collapse_tolerance: 1e-12,
        max_evaluations: 0,
    }
}

fn solve(method: Method, tag: &str, stop: &'static AtomicBool, stop_after: u64) -> RunOutcome {
    let d = dir(tag);
    solve_in(method, &d, stop, stop_after)
}

fn solve_in(
    method: Method,
    d: &std::path::Path,
    stop: &'static AtomicBool,
    stop_after: u64,
) -> RunOutcome {
    let bowl = Bowl::new(stop_after, stop);
    let ctx = RunContext {
        checkpoint_path: d.join("checkpoint.json"),
        config_hash: "test".into(),
        stop,
        bar: None,
        on_best: Arc::new(|_: &[f64], _: f64| {}),
    };
    run(&bowl, &settings(method), &[0.5, 0.5, 0.5], &ctx).unwrap()
}

fn distance(o: &RunOutcome) -> f64 {
    o.best_param
        .iter()
        .zip([0.3, 0.7, 0.55])
        .map(|(&x, c)| (reflect(x) - c).powi(2))
        .sum::<f64>()
        .sqrt()
}

static NEVER: AtomicBool = AtomicBool::new(false);

/// The particle swarm finds the bowl's minimum (to 2e-2 in u, 1e-3 in f).
#[test]
fn particle_swarm_finds_known_optimum() {
    let o = solve(Method::Pso, "pso", &NEVER, 0);
    assert!(distance(&o) < 2e-2, "{:?}", o.best_param);
    assert!(o.best_cost - 1.0 < 1e-3);
    assert_eq!(o.record.ledger.evaluations, 16 * 61);
}

/// Nelder–Mead (bounds by reflection, restarts on collapse) finds it to 1e-4.
#[test]
fn nelder_mead_finds_known_optimum() {
    let o = solve(Method::NelderMead, "nm", &NEVER, 0);
    assert!(
        distance(&o) < 1e-4,
        "{:?} {:?}",
        o.best_param,
        o.record.phases_done
    );
    assert!(o.best_cost - 1.0 < 1e-8);
}

/// PSO then Nelder–Mead refines the swarm's best.
#[test]
fn pso_then_nm_refines() {
    let o = solve(Method::PsoThenNm, "both", &NEVER, 0);
    assert!(distance(&o) < 1e-4);
    assert_eq!(o.record.phases_done[0].name, "pso");
    assert!(o.record.phases_done.len() >= 2);
}

static STOP_A: AtomicBool = AtomicBool::new(false);
static STOP_B: AtomicBool = AtomicBool::new(false);

/// Interrupting after a few iterations and resuming from the checkpoint gives exactly the
/// uninterrupted result (best, counters and history), for the swarm and for Nelder–Mead.
#[test]
fn interrupt_then_resume_equals_uninterrupted() {
    for (method, stop, after) in [
        (Method::Pso, &STOP_A, 16 * 7 + 3),
        (Method::PsoThenNm, &STOP_B, 16 * 61 + 40),
    ] {
        let reference = solve(method, &format!("ref-{method:?}"), &NEVER, 0);
        let d = dir(&format!("resume-{method:?}"));
        let first = solve_in(method, &d, stop, after);
        assert!(first.interrupted, "the stop flag interrupts the run");
        let ck = read(&d.join("checkpoint.json")).unwrap().unwrap();
        assert!(ck.record.ledger.evaluations < reference.record.ledger.evaluations);
        stop.store(false, Ordering::SeqCst);
        let resumed = solve_in(method, &d, stop, 0);
        assert!(!resumed.interrupted);
        assert_eq!(resumed.best_param, reference.best_param);
        assert_eq!(resumed.best_cost.to_bits(), reference.best_cost.to_bits());
        assert_eq!(resumed.record, reference.record);
    }
}

/// A checkpoint round-trips: what is loaded is what was saved, including argmin's −∞ target
/// cost; one of another configuration is refused with a clear message.
#[test]
fn checkpoint_round_trip_and_foreign_refusal() {
    let d = dir("roundtrip");
    let _ = solve_in(Method::Pso, &d, &NEVER, 0);
    let path = d.join("checkpoint.json");
    let doc = read(&path).unwrap().unwrap();
    assert_eq!(
        doc.non_finite.get("target_cost").map(String::as_str),
        Some("-inf")
    );
    let again = serde_json::to_string(&doc).unwrap();
    let back: optimize::checkpoint::CheckpointDoc = serde_json::from_str(&again).unwrap();
    assert_eq!(
        serde_json::to_value(&back).unwrap(),
        serde_json::to_value(&doc).unwrap()
    );
    match read_matching(&path, "another-hash") {
        Err(CheckpointError::Foreign { found, .. }) => assert_eq!(found, "test"),
        other => panic!("expected a foreign-checkpoint error, got {other:?}"),
    }
    std::fs::write(&path, b"{ not json").unwrap();
    let err = read(&path).unwrap_err().to_string();
    assert!(
        err.contains("not a readable checkpoint") && err.contains("--fresh"),
        "{err}"
    );
}
