//! Solver driver: argmin `ParticleSwarm` and `NelderMead` run by argmin's `Executor` on a
//! [`StudyObjective`], with the JSON checkpoint, a progress/JSON observer and a guard that
//! stops cleanly (Ctrl-C, evaluation budget) after a checkpoint has been written.
//!
//! Phases: `pso`; `nm-0`, `nm-1`, … (Nelder–Mead, restarted around its best vertex whenever the
//! simplex collapses, while iterations remain and restarts still improve); `pso-then-nm` runs
//! both. Handled argmin limitations (see `shared/CRATES.md`): the swarm's RNG is a seeded,
//! serializable xoshiro; after each swarm iteration, a particle clamped onto a bound gets the
//! outward component of its velocity reflected (argmin clamps positions but keeps velocities,
//! so particles would stick to the bounds); Nelder–Mead has no bounds and works on coordinates
//! folded into [0, 1] by the objective.

use crate::checkpoint::{
    read, Checkpointable, HistoryPoint, JsonCheckpoint, PhaseCheckpoint, PhaseSummary, RunRecord,
};
use crate::objective::{Ledger, StudyObjective};
use crate::study::{Method, SolverSettings};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{
    CostFunction, Error, Executor, IterState, PopulationState, Problem, Solver, State,
    TerminationReason, TerminationStatus, KV,
};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use indicatif::ProgressBar;
use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

type Swarm = ParticleSwarm<Vec<f64>, f64, Xoshiro256PlusPlus>;
type SwarmState = PopulationState<Particle<Vec<f64>, f64>, f64>;
type Simplex = NelderMead<Vec<f64>, f64>;
type SimplexState = IterState<Vec<f64>, (), (), (), (), f64>;

/// The objective borrowed as an argmin problem.
struct ObjectiveRef<'a, O>(&'a O);

impl<O: StudyObjective> CostFunction for ObjectiveRef<'_, O> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        self.0.cost(p)
    }
}

/// Post-iteration fix-ups per state type.
pub trait AfterIteration {
    fn after_iteration(&mut self, _bounds: &(Vec<f64>, Vec<f64>)) {}
    fn best_vector(&self) -> Option<Vec<f64>>;
}

impl AfterIteration for SimplexState {
    fn best_vector(&self) -> Option<Vec<f64>> {
        self.get_best_param().cloned()
    }
}

impl AfterIteration for SwarmState {
    /// Reflects the outward velocity component of particles clamped onto a bound. `Particle`'s
    /// velocity is private in argmin, so it is edited through its serde representation.
    fn after_iteration(&mut self, (lo, hi): &(Vec<f64>, Vec<f64>)) {
        let Some(pop) = self.population.as_mut() else {
            return;
        };
        for p in pop.iter_mut() {
            let Ok(mut v) = serde_json::to_value(&*p) else {
                continue;
            };
            let mut changed = false;
            if let (Some(pos), Some(vel)) = (
                v["position"].as_array().cloned(),
                v["velocity"].as_array_mut(),
            ) {
                for d in 0..pos.len().min(vel.len()) {
                    let (x, vd) = (
                        pos[d].as_f64().unwrap_or(0.5),
                        vel[d].as_f64().unwrap_or(0.0),
                    );
                    if (x <= lo[d] && vd < 0.0) || (x >= hi[d] && vd > 0.0) {
                        vel[d] = serde_json::json!(-0.5 * vd);
                        changed = true;
                    }
                }
            }
            if changed {
                if let Ok(np) = serde_json::from_value(v) {
                    *p = np;
                }
            }
        }
    }
    fn best_vector(&self) -> Option<Vec<f64>> {
        self.get_best_param().map(|p| p.position.clone())
    }
}

/// A solver with a stop guard (interrupt flag, evaluation budget, simplex collapse) and the
/// swarm's velocity fix.
pub struct Guarded<S> {
    pub inner: S,
    stop: &'static AtomicBool,
    ledger: Arc<Ledger>,
    max_evaluations: u64,
    bounds: (Vec<f64>, Vec<f64>),
}

impl<S: Serialize + serde::de::DeserializeOwned + Clone> Checkpointable for Guarded<S> {
    type Core = S;
    fn core(&self) -> &S {
        &self.inner
    }
    fn with_core(&self, core: S) -> Self {
        Guarded {
            inner: core,
            stop: self.stop,
            ledger: self.ledger.clone(),
            max_evaluations: self.max_evaluations,
            bounds: self.bounds.clone(),
        }
    }
}

impl<O, S, I> Solver<O, I> for Guarded<S>
where
    S: Solver<O, I>,
    I: State + AfterIteration,
{
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn init(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.inner.init(problem, state)
    }
    fn next_iter(&mut self, problem: &mut Problem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        let (mut s, kv) = self.inner.next_iter(problem, state)?;
        s.after_iteration(&self.bounds);
        Ok((s, kv))
    }
    fn terminate(&mut self, state: &I) -> TerminationStatus {
        if self.stop.load(Ordering::SeqCst) {
            return TerminationStatus::Terminated(TerminationReason::Interrupt);
        }
        if self.max_evaluations > 0 && self.ledger.counts().evaluations >= self.max_evaluations {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                "evaluation budget spent".into(),
            ));
        }
        self.inner.terminate(state)
    }
}

/// Callback receiving every improved best (coordinates, cost).
pub type BestCallback = Arc<dyn Fn(&[f64], f64) + Send + Sync>;

/// Records the best-so-far history, writes `best_so_far.json` through a callback and moves the
/// progress bar.
struct RunObserver {
    phase: String,
    record: Arc<Mutex<RunRecord>>,
    ledger: Arc<Ledger>,
    bar: Option<ProgressBar>,
    on_best: BestCallback,
    last_best: f64,
}

impl RunObserver {
    fn note<I: State<Float = f64> + AfterIteration>(&mut self, state: &I, iteration: u64) {
        let best = state.get_best_cost();
        let evaluations = self.ledger.counts().evaluations;
        self.record
            .lock()
            .expect("record lock")
            .history
            .push(HistoryPoint {
                phase: self.phase.clone(),
                iteration,
                evaluations,
                best_cost: best,
            });
        if best < self.last_best {
            self.last_best = best;
            if let Some(p) = state.best_vector() {
                (self.on_best)(&p, best);
            }
        }
        if let Some(b) = &self.bar {
            b.set_message(format!(
                "{} best {best:.6e}, {evaluations} evaluations",
                self.phase
            ));
        }
    }
}

impl<I: State<Float = f64> + AfterIteration> Observe<I> for RunObserver {
    fn observe_init(&mut self, _name: &str, state: &I, _kv: &KV) -> Result<(), Error> {
        self.note(state, 0);
        Ok(())
    }
    fn observe_iter(&mut self, state: &I, _kv: &KV) -> Result<(), Error> {
        self.note(state, state.get_iter() + 1);
        if let Some(b) = &self.bar {
            b.inc(1);
        }
        Ok(())
    }
}

/// Where and how a run is driven.
pub struct RunContext {
    pub checkpoint_path: PathBuf,
    pub config_hash: String,
    pub stop: &'static AtomicBool,
    pub bar: Option<ProgressBar>,
    /// Called with every improved best (coordinates, cost): e.g. writes `best_so_far.json`.
    pub on_best: BestCallback,
}

/// The outcome of a (possibly resumed) run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunOutcome {
    pub best_param: Vec<f64>,
    pub best_cost: f64,
    pub iterations: u64,
    pub record: RunRecord,
    pub interrupted: bool,
}

/// Maximum number of Nelder–Mead restarts.
const MAX_RESTARTS: usize = 20;

/// Runs the study's solver(s) from `start` (coordinates of the base design), resuming from the
/// checkpoint if it matches (the caller has checked the hash).
pub fn run<O: StudyObjective>(
    objective: &O,
    settings: &SolverSettings,
    start: &[f64],
    ctx: &RunContext,
) -> Result<RunOutcome, Error> {
    let dim = start.len();
    let bounds = (vec![0.0; dim], vec![1.0; dim]);
    let ledger = objective.ledger().clone();
    let record = Arc::new(Mutex::new(RunRecord::default()));
    if let Some(doc) = read(&ctx.checkpoint_path).map_err(|e| Error::msg(e.to_string()))? {
        ledger.restore(doc.record.ledger);
        *record.lock().expect("record lock") = doc.record;
    }
    let mut names: Vec<String> = Vec::new();
    if matches!(settings.method, Method::Pso | Method::PsoThenNm) {
        names.push("pso".into());
    }
    let use_nm = matches!(settings.method, Method::NelderMead | Method::PsoThenNm);
    let mut phase = 0usize;
    let mut interrupted = false;
    loop {
        let name = if phase < names.len() {
            names[phase].clone()
        } else if use_nm {
            let k = phase - names.len();
            if k > MAX_RESTARTS {
                break;
            }
            format!("nm-{k}")
        } else {
            break;
        };
        let done = record.lock().expect("record lock").phases_done.clone();
        if phase < done.len() {
            phase += 1;
            continue;
        }
        // Stop the restarts when the previous simplex phase did not improve or used up the budget.
        let nm_used: u64 = done
            .iter()
            .filter(|p| p.name.starts_with("nm-"))
            .map(|p| p.iterations)
            .sum();
        if name.starts_with("nm-") {
            if nm_used >= settings.nm_iterations {
                break;
            }
            let nm_phases: Vec<&PhaseSummary> =
                done.iter().filter(|p| p.name.starts_with("nm-")).collect();
            if let [.., a, b] = nm_phases.as_slice() {
                if b.best_cost >= a.best_cost {
                    break;
                }
            }
            if let Some(last) = nm_phases.last() {
                if last.termination != "collapsed" {
                    break;
                }
            }
        }
        if settings.max_evaluations > 0 && ledger.counts().evaluations >= settings.max_evaluations {
            break;
        }
        let file = JsonCheckpoint {
            path: ctx.checkpoint_path.clone(),
            config_hash: ctx.config_hash.clone(),
            phase,
            phase_name: name.clone(),
            record: record.clone(),
            ledger: ledger.clone(),
        };
        let observer = RunObserver {
            phase: name.clone(),
            record: record.clone(),
            ledger: ledger.clone(),
            bar: ctx.bar.clone(),
            on_best: ctx.on_best.clone(),
            last_best: done
                .iter()
                .map(|p| p.best_cost)
                .fold(f64::INFINITY, f64::min),
        };
        let problem = ObjectiveRef(objective);
        let summary = if name == "pso" {
            let swarm: Swarm = ParticleSwarm::new(bounds.clone(), settings.particles)
                .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(settings.seed));
            let solver = Guarded {
                inner: swarm,
                stop: ctx.stop,
                ledger: ledger.clone(),
                max_evaluations: settings.max_evaluations,
                bounds: bounds.clone(),
            };
            let template = solver.with_core(solver.inner.clone());
            let res = Executor::new(problem, solver)
                .configure(|s: SwarmState| s.max_iters(settings.iterations))
                .add_observer(observer, ObserverMode::Always)
                .checkpointing(PhaseCheckpoint { file, template })
                .run()?;
            let st = res.state();
            summarize(
                &name,
                st.best_vector(),
                st.get_best_cost(),
                st.get_iter(),
                st.get_termination_reason(),
            )
        } else {
            let from = best_of(&done)
                .map(|p| p.best_param.clone())
                .unwrap_or_else(|| start.to_vec());
            let mut simplex = vec![from.clone()];
            for d in 0..dim {
                let mut v = from.clone();
                // Step inward so that the vertex stays inside [0, 1].
                v[d] += if from[d] + settings.nm_initial_step <= 1.0 {
                    settings.nm_initial_step
                } else {
                    -settings.nm_initial_step
                };
                simplex.push(v);
            }
            let tol = settings.nm_collapse_tolerance * objective.cost_scale();
            let nm: Simplex = NelderMead::new(simplex)
                .with_sd_tolerance(tol)
                .map_err(|e| Error::msg(e.to_string()))?;
            let solver = Guarded {
                inner: nm,
                stop: ctx.stop,
                ledger: ledger.clone(),
                max_evaluations: settings.max_evaluations,
                bounds: bounds.clone(),
            };
            let template = solver.with_core(solver.inner.clone());
            let remaining = settings.nm_iterations - nm_used;
            let res = Executor::new(problem, solver)
                .configure(|s: SimplexState| s.max_iters(remaining))
                .add_observer(observer, ObserverMode::Always)
                .checkpointing(PhaseCheckpoint { file, template })
                .run()?;
            let st = res.state();
            summarize(
                &name,
                st.best_vector(),
                st.get_best_cost(),
                st.get_iter(),
                st.get_termination_reason(),
            )
        };
        if summary.termination == "interrupted" {
            interrupted = true;
            break;
        }
        record
            .lock()
            .expect("record lock")
            .phases_done
            .push(summary);
        phase += 1;
    }
    let mut rec = record.lock().expect("record lock").clone();
    rec.ledger = ledger.counts();
    let best = best_of(&rec.phases_done);
    Ok(RunOutcome {
        best_param: best
            .map(|b| b.best_param.clone())
            .unwrap_or_else(|| start.to_vec()),
        best_cost: best.map(|b| b.best_cost).unwrap_or(f64::INFINITY),
        iterations: rec.phases_done.iter().map(|p| p.iterations).sum(),
        record: rec,
        interrupted,
    })
}

fn best_of(phases: &[PhaseSummary]) -> Option<&PhaseSummary> {
    phases
        .iter()
        .fold(None, |best: Option<&PhaseSummary>, p| match best {
            Some(b) if b.best_cost <= p.best_cost => Some(b),
            _ => Some(p),
        })
}

fn summarize(
    name: &str,
    best: Option<Vec<f64>>,
    cost: f64,
    iterations: u64,
    reason: Option<&TerminationReason>,
) -> PhaseSummary {
    let termination = match reason {
        Some(TerminationReason::Interrupt) => "interrupted".to_string(),
        Some(TerminationReason::MaxItersReached) => "iterations".to_string(),
        Some(TerminationReason::SolverConverged) => "collapsed".to_string(),
        Some(TerminationReason::SolverExit(s)) => s.clone(),
        Some(r) => format!("{r:?}"),
        None => "unknown".to_string(),
    };
    PhaseSummary {
        name: name.to_string(),
        best_param: best.unwrap_or_default(),
        best_cost: cost,
        iterations,
        termination,
    }
}
