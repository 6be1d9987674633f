//! Time-domain simulation of the nonlinear controlled bridge at one wind speed (MODEL.md §8):
//! fixed initial perturbation, adaptive Dormand–Prince integration of [`AeroelasticSystem`],
//! history at l/4 sampled at a fixed physical interval, LCO amplitudes, traveled distance,
//! device strokes and energies, and divergence detection (non-finite state or |u| past the
//! bound), reported with its time and wind speed — never as NaN.

use crate::absorber::AbsorberArray;
use crate::assembly::AeroelasticSystem;
use crate::bridge::Bridge;
use crate::config::SimulationSettings;
use crate::error::{ModelError, Result};
use crate::galerkin::basis;
use crate::integrate::{integrate_with, Control, Method, OdeSystem, Settings, StepView, Stop};
use crate::response::{AmplitudeWindows, ClusterResponse, EnergyBalance};
use crate::turning_points::{Output, TurningPoints};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

impl OdeSystem for AeroelasticSystem {
    fn dim(&self) -> usize {
        self.layout.len()
    }
    #[inline]
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        AeroelasticSystem::rhs(self, y, dy)
    }
    fn locate_switch(&mut self, step: &StepView) -> Option<(f64, usize)> {
        self.locate_landing(step)
    }
    fn after_step(&mut self, y: &mut [f64], switched: Option<usize>) -> bool {
        self.update_regimes_at_landing(y, switched)
    }
    fn patch_derivative(&mut self, y: &[f64], dy: &mut [f64]) -> bool {
        self.patch_derivative_at_landing(y, dy)
    }
}

/// Time history at l/4 (physical units), sampled at a fixed interval.
#[derive(Debug, Clone, Default, Serialize)]
pub struct History {
    pub t_s: Vec<f64>,
    pub u_m: Vec<f64>,
    pub theta_deg: Vec<f64>,
    pub u_dot_m_s: Vec<f64>,
    pub theta_dot_deg_s: Vec<f64>,
    /// Running traveled distance ∫|u̇(l/4)| dt (m).
    pub traveled_m: Vec<f64>,
}

/// Where and why a run diverged.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Divergence {
    pub time_s: f64,
    pub speed_m_s: f64,
    pub reason: String,
}

/// Summary of one simulation (the JSON of `aeroelastic simulate`).
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSummary {
    pub speed_m_s: f64,
    pub duration_s: f64,
    /// max |u(l/4)| over the last 25 % of the run (m), at the step ends, the samples and the
    /// turning points of u(l/4) and θ(l/4) on the dense output; null if the run diverged.
    pub u_amplitude_m: Option<f64>,
    /// max |θ(l/4)| over the last 25 % of the run (deg); null if the run diverged.
    pub theta_amplitude_deg: Option<f64>,
    /// The last two windows (12.5 % each) agree within 1 %.
    pub settled: bool,
    /// D = ∫|u̇(l/4)| dt over the simulated window (m), up to the divergence if any: the total
    /// variation of u(l/4) over the step ends and the turning points between them.
    pub traveled_distance_m: f64,
    pub diverged: bool,
    pub divergence: Option<Divergence>,
    /// Set when a watcher ended the run early ([`Simulator::run_watched`]): the time reached;
    /// the amplitudes and distances then cover the run up to there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abandoned_at_s: Option<f64>,
    /// The Runge–Kutta pair used (`simulation.integrator`, `auto` resolved).
    pub integrator: Method,
    pub steps: u64,
    pub rejected_steps: u64,
    /// Steps ended early on a branch change of a hysteretic device.
    pub switch_landings: u64,
    /// Branch changes applied at a later landing, with a correction
    /// (`simulation.defer_switches`).
    pub deferred_switches: u64,
    pub rhs_evaluations: u64,
    pub wall_time_s: f64,
    pub clusters: Vec<ClusterResponse>,
    /// Energy balance over the last 25 % of the run.
    pub energy_last_quarter: EnergyBalance,
}

/// The response so far, as seen by a [`Simulator::run_watched`] watcher.
pub struct RunProgress<'a> {
    /// Simulated time reached (s).
    pub time_s: f64,
    /// D = ∫|u̇(l/4)| dt so far (m).
    pub traveled_m: f64,
    /// Largest |y| per cluster so far (nondimensional; see [`RunProgress::stroke_m`]).
    max_stroke: &'a [f64],
    length_m: f64,
}

impl RunProgress<'_> {
    /// Largest device stroke of cluster `c` so far (m).
    pub fn stroke_m(&self, c: usize) -> f64 {
        self.max_stroke[c] * self.length_m
    }
    /// Number of clusters.
    pub fn clusters(&self) -> usize {
        self.max_stroke.len()
    }
}

/// A simulation result: the summary and, if requested, the history.
#[derive(Debug, Clone)]
pub struct SimulationResult {
    pub summary: SimulationSummary,
    pub history: Option<History>,
}

/// Runs simulations of one bridge and absorber array.
pub struct Simulator<'a> {
    bridge: &'a Bridge,
    array: &'a AbsorberArray,
    settings: SimulationSettings,
}

impl<'a> Simulator<'a> {
    /// Validates the settings and prepares a simulator.
    pub fn new(
        bridge: &'a Bridge,
        array: &'a AbsorberArray,
        settings: &SimulationSettings,
    ) -> Result<Simulator<'a>> {
        settings.validate()?;
        Ok(Simulator {
            bridge,
            array,
            settings: settings.clone(),
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &SimulationSettings {
        &self.settings
    }

    /// The Runge–Kutta pair used (`simulation.integrator`, `auto` resolved on whether a device
    /// has a switching law).
    pub fn method(&self) -> Method {
        self.settings
            .integrator
            .method(self.array.hysteretic_devices() > 0)
    }

    /// The initial state of MODEL.md §8: q_k = (a_u/l)/k, p_k = a_θ/k, everything else zero.
    pub fn initial_state(&self, system: &AeroelasticSystem) -> Vec<f64> {
        let l = system.layout;
        let mut x = vec![0.0; l.len()];
        let s = &self.bridge.scales;
        for k in 1..=l.n {
            x[l.q() + k - 1] = s.length(self.settings.initial_vertical_amplitude_m) / k as f64;
            x[l.p() + k - 1] = self.settings.initial_torsional_amplitude_rad / k as f64;
        }
        x
    }

    /// Absolute tolerances per dynamic state: `absolute_tolerance` times the state's scale
    /// (1 m, 1 rad, those times the lowest torsional frequency for deck rates, the tuning
    /// frequency for device rates, and k_a·(1 m) for hysteretic forces).
    pub fn tolerances(&self, system: &AeroelasticSystem) -> Vec<f64> {
        let l = system.layout;
        let s = &self.bridge.scales;
        let atol = self.settings.absolute_tolerance;
        let metre = s.length(1.0);
        let w_ref = self
            .bridge
            .galerkin
            .field_frequencies(crate::galerkin::Field::Torsional)[0];
        let mut v = vec![0.0; l.dynamic()];
        for k in 0..l.n {
            v[l.q() + k] = atol * metre;
            v[l.p() + k] = atol;
            v[l.q_dot() + k] = atol * metre * w_ref;
            v[l.p_dot() + k] = atol * w_ref;
        }
        for c in &self.array.clusters {
            let (k_lin, _) = c.law.linearized();
            for i in c.devices.clone() {
                let mu = self.array.devices[i].mu;
                let w_t = (k_lin / mu).sqrt().max(w_ref);
                v[l.y() + i] = atol * metre;
                v[l.y_dot() + i] = atol * metre * w_t;
                if let Some(j) = system.z_index(i) {
                    v[j] = atol * k_lin.max(f64::MIN_POSITIVE) * metre;
                }
            }
        }
        v
    }

    /// Simulates the bridge at `speed_m_s`; `record` keeps the sampled history; `interrupt`
    /// (Ctrl-C) ends the run with [`ModelError::Interrupted`].
    pub fn run(
        &self,
        speed_m_s: f64,
        record: bool,
        interrupt: Option<&AtomicBool>,
    ) -> Result<SimulationResult> {
        self.run_from(speed_m_s, None, record, interrupt)
    }

    /// As [`Simulator::run`], from a given nondimensional initial state (the layout of
    /// [`AeroelasticSystem`]; running integrals should start at zero) instead of MODEL.md §8's.
    pub fn run_from(
        &self,
        speed_m_s: f64,
        initial: Option<&[f64]>,
        record: bool,
        interrupt: Option<&AtomicBool>,
    ) -> Result<SimulationResult> {
        self.run_watched(speed_m_s, initial, record, interrupt, None)
    }

    /// As [`Simulator::run_from`], with a watcher called after every accepted step with the
    /// response so far; when it returns true the run ends there with
    /// [`SimulationSummary::abandoned_at_s`] set (an optimizer's early abandonment: the traveled
    /// distance and the strokes only grow).
    pub fn run_watched(
        &self,
        speed_m_s: f64,
        initial: Option<&[f64]>,
        record: bool,
        interrupt: Option<&AtomicBool>,
        mut watch: Option<&mut dyn FnMut(&RunProgress) -> bool>,
    ) -> Result<SimulationResult> {
        let started = Instant::now();
        let sc = &self.bridge.scales;
        let mut system = AeroelasticSystem::new(self.bridge, self.array, sc.speed(speed_m_s));
        system.set_frozen_regimes(self.settings.switching_events);
        system.set_hysteresis(self.settings.hysteresis);
        let layout = system.layout;
        let mut x = match initial {
            Some(x0) if x0.len() == layout.len() => x0.to_vec(),
            Some(x0) => {
                return Err(crate::error::invalid(
                    "initial state",
                    format!("{} entries", x0.len()),
                    "-",
                    format!("{} entries", layout.len()),
                ))
            }
            None => self.initial_state(&system),
        };
        let t_end = sc.time(self.settings.duration_s);
        let dt = sc.time(self.settings.sample_interval_s);
        let settings = Settings {
            rtol: self.settings.relative_tolerance,
            atol: self.tolerances(&system),
            controlled: layout.dynamic(),
            h_min: sc.time(self.settings.min_step_s),
            h_max: t_end,
            max_steps: self.settings.max_steps as u64,
            h_initial: 0.0,
        };
        if self.settings.defer_switches {
            system.defer_switches(settings.rtol, &settings.atol[..layout.dynamic()]);
        }
        let n = layout.n;
        let bound = sc.length(self.settings.divergence_bound_m);
        let bound_rad = self.settings.divergence_bound_deg.to_radians();
        let phi_check: Vec<Vec<f64>> = (0..=64)
            .map(|i| (1..=n).map(|k| basis(k, i as f64 / 64.0)).collect())
            .collect();
        let mut windows = AmplitudeWindows::new(t_end);
        let mut history = History::default();
        let mut next_sample = 0usize;
        let mut deck = vec![0.0; layout.len()];
        let mut strokes = vec![0.0f64; self.array.clusters.len()];
        let mut window_start: Option<(Vec<f64>, f64)> = None;
        let deg = 180.0 / std::f64::consts::PI;
        let quarter_phi: Vec<f64> = (1..=n).map(|k| basis(k, 0.25)).collect();
        // u, θ, u̇, θ̇ at l/4 (nondimensional) of a state.
        let quarter = |state: &[f64]| -> [f64; 4] {
            let mut out = [0.0; 4];
            for (k, &phi) in quarter_phi.iter().enumerate() {
                out[0] += phi * state[layout.q() + k];
                out[1] += phi * state[layout.p() + k];
                out[2] += phi * state[layout.q_dot() + k];
                out[3] += phi * state[layout.p_dot() + k];
            }
            out
        };
        let record_sample = |at_quarter: [f64; 4], traveled: f64, t: f64, history: &mut History| {
            let [u, th, ud, thd] = at_quarter;
            history.t_s.push(sc.seconds(t));
            history.u_m.push(sc.metres(u));
            history.theta_deg.push(th * deg);
            history.u_dot_m_s.push(sc.velocity_m_s(ud));
            history.theta_dot_deg_s.push(sc.rate_rad_s(thd) * deg);
            history.traveled_m.push(sc.metres(traveled));
        };
        if record {
            record_sample(quarter(&x), 0.0, 0.0, &mut history);
        }
        next_sample += 1;
        let amplitude_start = 0.75 * t_end;
        // u(l/4) and θ(l/4) as outputs of the state, and their rates.
        let u_quarter = Output {
            value: layout.q(),
            rate: layout.q_dot(),
            weights: &quarter_phi,
        };
        let theta_quarter = Output {
            value: layout.p(),
            rate: layout.p_dot(),
            weights: &quarter_phi,
        };
        let u_dot_quarter = Output {
            value: layout.q_dot(),
            ..u_quarter
        };
        let theta_dot_quarter = Output {
            value: layout.p_dot(),
            ..theta_quarter
        };
        // u, θ, u̇, θ̇ at l/4 on a step's dense output (only the deck components interpolated).
        let quarter_at = |v: &StepView, t: f64| -> [f64; 4] {
            [
                u_quarter.value_at(v, t),
                theta_quarter.value_at(v, t),
                u_dot_quarter.value_at(v, t),
                theta_dot_quarter.value_at(v, t),
            ]
        };
        // D = ∫|u̇(l/4)| dt̂ (nondimensional), the total variation of u(l/4) over the accepted
        // steps, from their ends and the turning points inside them.
        let mut traveled = 0.0;
        let mut interrupted = false;
        let mut t_last = 0.0;
        let mut abandoned = false;
        let observer = |v: &StepView| -> Control {
            t_last = v.t_new;
            if let Some(flag) = interrupt {
                if flag.load(Ordering::Relaxed) {
                    interrupted = true;
                    return Control::Stop("interrupted".into());
                }
            }
            let y = v.y_new;
            if y[..layout.dynamic()].iter().any(|a| !a.is_finite()) {
                return Control::Stop("the state became non-finite".into());
            }
            let u_turns = TurningPoints::find(v, &u_quarter, DECK_SUBINTERVALS);
            let u_old = u_quarter.value_at(v, v.t_old);
            let traveled_old = traveled;
            traveled += u_turns.variation(u_old, v.t_new, u_quarter.of(y));
            // Divergence: |u| or |θ| anywhere on the deck (Σ|q_k| bounds max|u|; check on a
            // fine grid only when the bound is reached).
            let worst = |coef: &[f64]| -> f64 {
                phi_check
                    .iter()
                    .map(|row| row.iter().zip(coef).map(|(a, b)| a * b).sum::<f64>().abs())
                    .fold(0.0, f64::max)
            };
            let (qs, ps) = (&y[..n], &y[n..2 * n]);
            if qs.iter().map(|a| a.abs()).sum::<f64>() > bound && worst(qs) > bound {
                return Control::Stop(format!(
                    "|u| = {:.1} m exceeded simulation.divergence_bound_m = {} m",
                    sc.metres(worst(qs)),
                    self.settings.divergence_bound_m
                ));
            }
            if ps.iter().map(|a| a.abs()).sum::<f64>() > bound_rad && worst(ps) > bound_rad {
                return Control::Stop(format!(
                    "|θ| = {:.1}° exceeded simulation.divergence_bound_deg = {}°",
                    worst(ps).to_degrees(),
                    self.settings.divergence_bound_deg
                ));
            }
            // Amplitudes at the accepted step ends and, in the amplitude window, at the turning
            // points of u(l/4) and θ(l/4) inside the step.
            windows.record(
                v.t_new,
                sc.metres(u_quarter.of(y)),
                theta_quarter.of(y) * deg,
            );
            if v.t_new >= amplitude_start {
                let theta_turns = TurningPoints::find(v, &theta_quarter, DECK_SUBINTERVALS);
                for (t, _) in u_turns.iter().chain(theta_turns.iter()) {
                    let [u, th, _, _] = quarter_at(v, t);
                    windows.record(t, sc.metres(u), th * deg);
                }
            }
            // Strokes: the step ends and the turning points of each y_i inside the step.
            for (c, cl) in self.array.clusters.iter().enumerate() {
                for i in cl.devices.clone() {
                    let stroke = Output {
                        value: layout.y() + i,
                        rate: layout.y_dot() + i,
                        weights: &[1.0],
                    };
                    let mut largest = y[stroke.value].abs();
                    if v.start(stroke.rate) * y[stroke.rate] < 0.0 {
                        for (_, g) in TurningPoints::find(v, &stroke, 1).iter() {
                            largest = largest.max(g.abs());
                        }
                    }
                    strokes[c] = strokes[c].max(largest);
                }
            }
            if let Some(w) = watch.as_mut() {
                let progress = RunProgress {
                    time_s: sc.seconds(v.t_new),
                    traveled_m: sc.metres(traveled),
                    max_stroke: &strokes,
                    length_m: sc.length_m,
                };
                if w(&progress) {
                    abandoned = true;
                    return Control::Stop("abandoned".into());
                }
            }
            // Samples inside (t_old, t_new].
            while (next_sample as f64) * dt <= v.t_new + 1e-12 * t_end {
                let ts = (next_sample as f64 * dt).min(t_end);
                let at_quarter = quarter_at(v, ts);
                windows.record(ts, sc.metres(at_quarter[0]), at_quarter[1] * deg);
                if window_start.is_none() && ts >= amplitude_start {
                    v.interpolate_all(ts, &mut deck);
                    window_start = Some((deck.clone(), ts));
                }
                if record {
                    let d = traveled_old + u_turns.variation(u_old, ts, at_quarter[0]);
                    record_sample(at_quarter, d, ts, &mut history);
                }
                next_sample += 1;
            }
            Control::Continue
        };
        let (stats, stop) = integrate_with(
            self.method(),
            &mut system,
            0.0,
            &mut x,
            t_end,
            &settings,
            observer,
        );
        if interrupted {
            return Err(ModelError::Interrupted);
        }
        let t_reached = match &stop {
            Some(Stop::StepTooSmall { t, .. } | Stop::StepBudget { t } | Stop::NonFinite { t }) => {
                *t
            }
            Some(Stop::Observer(_)) => t_last,
            None => t_end,
        };
        let divergence = match &stop {
            None => None,
            Some(Stop::Observer(reason)) => Some(reason.clone()),
            Some(Stop::NonFinite { .. }) => Some("the error estimate became non-finite".into()),
            Some(Stop::StepTooSmall { t, h }) => {
                return Err(ModelError::Integration {
                    time_s: sc.seconds(*t),
                    speed_m_s,
                    reason: format!(
                        "step size {:.3e} s fell below simulation.min_step_s = {:.3e} s",
                        sc.seconds(*h),
                        self.settings.min_step_s
                    ),
                })
            }
            Some(Stop::StepBudget { t }) => {
                return Err(ModelError::Integration {
                    time_s: sc.seconds(*t),
                    speed_m_s,
                    reason: format!(
                        "the step budget simulation.max_steps = {} was exhausted",
                        self.settings.max_steps
                    ),
                })
            }
        };
        let divergence = divergence.filter(|_| !abandoned);
        let diverged = divergence.is_some();
        let (u_amp, th_amp) = windows.amplitudes();
        let energy = sc.energy_j();
        let clusters = self
            .array
            .clusters
            .iter()
            .enumerate()
            .map(|(c, cl)| {
                let work = x[layout.work_device(c)];
                let stored: f64 = cl
                    .devices
                    .clone()
                    .map(|i| {
                        let z = system.hysteretic_force(i, &x);
                        cl.law.stored_energy(x[layout.y() + i], z)
                    })
                    .sum();
                ClusterResponse {
                    name: cl.name.clone(),
                    law: cl.law.name().into(),
                    max_stroke_m: sc.metres(strokes[c]),
                    work_j: finite_or_zero(work * energy),
                    dissipated_energy_j: finite_or_zero((work - stored) * energy),
                }
            })
            .collect();
        let energy_last_quarter = match (&window_start, diverged) {
            (Some((start, _)), false) => {
                let mut s0 = start.clone();
                let e0 = system.mechanical_energy(&s0);
                let e1 = system.mechanical_energy(&x);
                let dev = |st: &[f64]| -> f64 {
                    (0..layout.clusters)
                        .map(|c| st[layout.work_device(c)])
                        .sum()
                };
                let b = EnergyBalance {
                    aero_work_j: (x[layout.work_aero()] - s0[layout.work_aero()]) * energy,
                    structural_dissipation_j: (x[layout.work_struct()] - s0[layout.work_struct()])
                        * energy,
                    device_work_j: (dev(&x) - dev(&s0)) * energy,
                    mechanical_energy_change_j: (e1 - e0) * energy,
                };
                s0.clear();
                b
            }
            _ => EnergyBalance::default(),
        };
        let summary = SimulationSummary {
            speed_m_s,
            duration_s: self.settings.duration_s,
            u_amplitude_m: (!diverged).then_some(u_amp),
            theta_amplitude_deg: (!diverged).then_some(th_amp),
            settled: !diverged && windows.settled(),
            traveled_distance_m: if traveled.is_finite() {
                sc.metres(traveled)
            } else {
                0.0
            },
            diverged,
            abandoned_at_s: abandoned.then(|| sc.seconds(t_reached)),
            divergence: divergence.map(|reason| Divergence {
                time_s: sc.seconds(t_reached),
                speed_m_s,
                reason,
            }),
            integrator: self.method(),
            steps: stats.accepted_steps,
            rejected_steps: stats.rejected_steps,
            switch_landings: stats.switch_landings,
            deferred_switches: system.deferred_switches(),
            rhs_evaluations: system.evaluations(),
            wall_time_s: started.elapsed().as_secs_f64(),
            clusters,
            energy_last_quarter,
        };
        Ok(SimulationResult {
            summary,
            history: record.then_some(history),
        })
    }
}

/// Parts of each step searched for a turning point of u(l/4) and θ(l/4); the device strokes
/// are searched in one part (sign change of ẏ_i between the step ends). On the benchmark runs
/// (65 m/s, 1200 s: uncontrolled N = 8 with DOP853, VE and H designs N = 6) 2 parts gave the
/// same D, amplitudes and strokes as 4, while 1 part missed a pair of turning points of the
/// uncontrolled u(l/4) (D 1.2e-7 lower).
const DECK_SUBINTERVALS: usize = 2;

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}
