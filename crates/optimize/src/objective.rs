//! Objectives: argmin `CostFunction`s over the normalized design coordinates.
//!
//! - post-flutter (MODEL.md §8): Σ over the wind speeds of the deck's traveled distance at l/4
//!   (or of the LCO amplitude) from the fixed initial perturbation; lower is better;
//! - flutter (MODEL.md §6): −U_f, the negated linear flutter speed of the array.
//!
//! A design whose layout is infeasible (devices outside the span, overlapping clusters), or whose
//! simulation diverges or fails, gets a finite penalty and is counted in the [`Ledger`]: the
//! solvers never see NaN, and Nelder–Mead (which unwraps costs) never sees an error.

use crate::space::DesignSpace;
use crate::study::{FlutterSettings, Metric, PostFlutterSettings};
use argmin::core::{CostFunction, Error};
use model::absorber::AbsorberArray;
use model::config::SimulationSettings;
use model::flutter::FlutterAnalysis;
use model::simulate::{SimulationSummary, Simulator};
use model::Bridge;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Evaluation counters (order-independent sums, so they are the same for any thread count).
#[derive(Debug, Default)]
pub struct Ledger {
    evaluations: AtomicU64,
    diverged: AtomicU64,
    infeasible: AtomicU64,
    failed: AtomicU64,
}

/// A snapshot of the [`Ledger`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LedgerCounts {
    pub evaluations: u64,
    pub diverged: u64,
    pub infeasible: u64,
    pub failed: u64,
}

impl Ledger {
    /// Current counts.
    pub fn counts(&self) -> LedgerCounts {
        LedgerCounts {
            evaluations: self.evaluations.load(Ordering::SeqCst),
            diverged: self.diverged.load(Ordering::SeqCst),
            infeasible: self.infeasible.load(Ordering::SeqCst),
            failed: self.failed.load(Ordering::SeqCst),
        }
    }
    /// Restores counts from a checkpoint.
    pub fn restore(&self, c: LedgerCounts) {
        self.evaluations.store(c.evaluations, Ordering::SeqCst);
        self.diverged.store(c.diverged, Ordering::SeqCst);
        self.infeasible.store(c.infeasible, Ordering::SeqCst);
        self.failed.store(c.failed, Ordering::SeqCst);
    }
    /// Records one evaluation with its status.
    pub fn record(&self, status: Status) {
        self.evaluations.fetch_add(1, Ordering::SeqCst);
        let c = match status {
            Status::Ok => return,
            Status::Diverged => &self.diverged,
            Status::Infeasible => &self.infeasible,
            Status::Failed => &self.failed,
        };
        c.fetch_add(1, Ordering::SeqCst);
    }
}

/// Outcome class of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Ok,
    Diverged,
    Infeasible,
    Failed,
}

/// What every study objective offers the solver driver.
pub trait StudyObjective: CostFunction<Param = Vec<f64>, Output = f64> + Sync + Send {
    /// The evaluation counters.
    fn ledger(&self) -> &Arc<Ledger>;
    /// A typical magnitude of the cost (scales the Nelder–Mead collapse test).
    fn cost_scale(&self) -> f64 {
        1.0
    }
}

/// Which objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    PostFlutter,
    Flutter,
}

impl std::str::FromStr for Target {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "post-flutter" => Ok(Target::PostFlutter),
            "flutter" => Ok(Target::Flutter),
            _ => Err(format!("'{s}' is not a target: post-flutter or flutter")),
        }
    }
}

/// One evaluated design.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    pub cost: f64,
    pub status: Status,
    /// Per wind speed: the metric (post-flutter), or the flutter speed (flutter target).
    pub values: Vec<f64>,
}

/// The bridge design objective.
pub struct BridgeObjective {
    pub bridge: Bridge,
    pub space: DesignSpace,
    pub target: Target,
    pub post_flutter: PostFlutterSettings,
    pub flutter: FlutterSettings,
    pub simulation: SimulationSettings,
    /// Objective of the uncontrolled bridge: post-flutter, the reference of the penalty;
    /// flutter, minus its flutter speed (m/s).
    pub uncontrolled: f64,
    ledger: Arc<Ledger>,
}

impl BridgeObjective {
    /// Builds the objective; the uncontrolled bridge is evaluated once (post-flutter: to scale
    /// the divergence penalty; flutter: for the report).
    pub fn new(
        bridge: Bridge,
        space: DesignSpace,
        target: Target,
        post_flutter: PostFlutterSettings,
        flutter: FlutterSettings,
        simulation: SimulationSettings,
    ) -> model::Result<BridgeObjective> {
        let mut o = BridgeObjective {
            bridge,
            space,
            target,
            post_flutter,
            flutter,
            simulation,
            uncontrolled: 0.0,
            ledger: Arc::new(Ledger::default()),
        };
        o.uncontrolled = match target {
            Target::PostFlutter => o.uncontrolled_reference(&AbsorberArray::empty())?,
            Target::Flutter => -o.flutter_speed(&AbsorberArray::empty())?,
        };
        Ok(o)
    }

    /// The penalty of a diverged, failed or infeasible design.
    pub fn penalty(&self) -> f64 {
        match self.target {
            Target::PostFlutter => self.post_flutter.diverged_penalty_factor * self.uncontrolled,
            Target::Flutter => 0.0,
        }
    }

    /// The uncontrolled objective, the scale of the penalty. A speed at which the bare deck
    /// diverges contributes its traveled distance extrapolated linearly from the divergence
    /// time to the whole window (or, for the amplitude metric, the divergence bound), so that
    /// studies past the divergence speed still get a finite, meaningful penalty.
    fn uncontrolled_reference(&self, none: &AbsorberArray) -> model::Result<f64> {
        let sim = Simulator::new(&self.bridge, none, &self.simulation)?;
        let mut total = 0.0;
        for &u in &self.post_flutter.speeds_m_s {
            let s = sim.run(u, false, None)?.summary;
            total += match (self.metric(&s), &s.divergence) {
                (Some(v), _) => v,
                (None, Some(d)) if self.post_flutter.metric == Metric::TraveledDistance => {
                    s.traveled_distance_m * self.simulation.duration_s / d.time_s.max(1e-9)
                }
                (None, _) => self.simulation.divergence_bound_m,
            };
        }
        Ok(total.max(1e-9))
    }

    /// The study's metric of one run; `None` if the run diverged.
    fn metric(&self, s: &SimulationSummary) -> Option<f64> {
        (!s.diverged).then(|| match self.post_flutter.metric {
            Metric::TraveledDistance => s.traveled_distance_m,
            Metric::LcoAmplitude => s.u_amplitude_m.unwrap_or(0.0),
        })
    }

    /// Lowest linear flutter speed of `array` in the study's range (its top if none), m/s.
    fn flutter_speed(&self, array: &AbsorberArray) -> model::Result<f64> {
        let f = &self.flutter;
        let speed = FlutterAnalysis::new(&self.bridge, array)
            .lowest_flutter_speed(f.from_m_s, f.to_m_s, f.step_m_s)?;
        Ok(speed.unwrap_or(f.to_m_s))
    }

    /// Per-speed metric values; `false` if any run diverged.
    fn post_flutter_values(&self, array: &AbsorberArray) -> model::Result<(Vec<f64>, bool)> {
        let sim = Simulator::new(&self.bridge, array, &self.simulation)?;
        let mut values = Vec::new();
        for &u in &self.post_flutter.speeds_m_s {
            let Some(v) = self.metric(&sim.run(u, false, None)?.summary) else {
                return Ok((values, false));
            };
            values.push(v);
        }
        Ok((values, true))
    }

    /// Evaluates the design at normalized coordinates `u` and records it in the ledger.
    pub fn evaluate(&self, u: &[f64]) -> Evaluation {
        let e = self.evaluate_uncounted(u);
        self.ledger.record(e.status);
        e
    }

    fn evaluate_uncounted(&self, u: &[f64]) -> Evaluation {
        let penalty = Evaluation {
            cost: self.penalty(),
            status: Status::Infeasible,
            values: vec![],
        };
        let design = self.space.design(u, "candidate");
        let Ok(array) = design.build(&self.bridge) else {
            return penalty;
        };
        match self.target {
            Target::PostFlutter => match self.post_flutter_values(&array) {
                Ok((values, true)) => Evaluation {
                    cost: values.iter().sum(),
                    status: Status::Ok,
                    values,
                },
                Ok((values, false)) => Evaluation {
                    status: Status::Diverged,
                    values,
                    ..penalty
                },
                Err(_) => Evaluation {
                    status: Status::Failed,
                    ..penalty
                },
            },
            Target::Flutter => match self.flutter_speed(&array) {
                Ok(s) => Evaluation {
                    cost: -s,
                    status: Status::Ok,
                    values: vec![s],
                },
                Err(_) => Evaluation {
                    status: Status::Failed,
                    ..penalty
                },
            },
        }
    }
}

impl CostFunction for BridgeObjective {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.evaluate(u).cost)
    }
}

impl StudyObjective for BridgeObjective {
    fn ledger(&self) -> &Arc<Ledger> {
        &self.ledger
    }
    fn cost_scale(&self) -> f64 {
        match self.target {
            Target::PostFlutter => self.uncontrolled.max(1e-12),
            Target::Flutter => self.flutter.to_m_s,
        }
    }
}
