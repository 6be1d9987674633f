//! Deferred branch changes of the rate-independent Bouc–Wen devices (MODEL.md §7).
//!
//! Every velocity reversal and (for n = 1) every zero crossing of z ends a step: the step is
//! accepted up to the change from its dense output and the next one starts there. With tens
//! of devices that reverse a few milliseconds apart (the devices of one cluster move almost
//! together) nearly every step is cut short by one device, at the cost of a full step each.
//!
//! A branch change is a weak discontinuity: at a reversal (ẏ = 0) or a zero crossing of z
//! both branches pass through the same point (y_s, z_s), so the force difference
//! Δz(t) = Z_new(y(t)) − Z_old(y(t)) grows from zero like (t − t_s)². Several changes of
//! *different* devices found in one accepted step are therefore applied together at the last
//! of them, t_L: the step is still accepted from its dense output up to t_L (where it is
//! accurate, the regime being frozen), each device gets the branch it would have got at its
//! own change (anchored at its y(t_s) on the dense output), and the state at t_L is corrected
//! for the force the device should have felt over [t_s, t_L] by integrating the response of
//! the accelerations to Δz(t) with Simpson's rule on t_s, the midpoint and t_L:
//!
//! ```text
//! Δv = M ∫Δz dt ≈ M δ/6 (4Δz_m + Δz_L),   Δx = M ∫(t_L − t)Δz dt ≈ M δ²/3 Δz_m,   δ = t_L − t_s,
//! ```
//!
//! with M the (state-independent) map from a device force to the deck and device
//! accelerations (the right-hand side's steps 2–4). The error of the correction is estimated
//! like that of an embedded pair: the difference to the quadratic model Δz ∝ (t − t_s)²
//! fitted at t_L alone, (2δ/3)|Δz_m − Δz_L/4|/μ in the device's velocity and (δ²/3)|…|/μ in
//! its stroke; a group is accepted while the RMS of these over the controlled states, in
//! units of the integrator's tolerance atol + rtol|x|, stays below [`ERROR_BUDGET`], and
//! while every deferred device still moves in its new branch's direction at t_L. A single
//! change (or the last of a group) is applied exactly as without deferral. After a group
//! applied at a step end, the step's end derivative (the next step's first stage) is patched
//! for the new branches and the corrections instead of being evaluated anew
//! ([`AeroelasticSystem::update_derivative`]).

use super::AeroelasticSystem;
use crate::absorber::BranchState;
use crate::integrate::StepView;

/// Largest RMS, in units of the integrator's tolerance, of the estimated error of the
/// corrections of one group.
pub const ERROR_BUDGET: f64 = 0.5;

/// Tolerances and scratch of the deferral (allocated once per simulation).
#[derive(Debug, Clone)]
pub(super) struct DeferredSwitches {
    rtol: f64,
    /// Absolute tolerance per controlled state.
    atol: Vec<f64>,
    /// Number of controlled states (the RMS runs over them).
    controlled: usize,
    /// Branch changes found in the trial step, one per device (the earliest), sorted by time.
    events: Vec<(f64, usize)>,
    /// The group to apply at the landing, and a candidate group being tested.
    pending: Vec<Deferred>,
    trial: Vec<Deferred>,
    /// For [`AeroelasticSystem::update_derivative`]: the state before the corrections, each
    /// applied change (hysteretic index, branch before it), the force changes per device, and
    /// whether the last landing may be patched (a group applied at a step end and nothing
    /// else changed).
    before: Vec<f64>,
    applied: Vec<(usize, BranchState)>,
    force_change: Vec<f64>,
    aero_before: Vec<f64>,
    aero_after: Vec<f64>,
    patchable: bool,
    /// Changes applied at a later landing than their own time, over the run.
    deferred: u64,
}

/// One branch change applied at the landing time t_L.
#[derive(Debug, Clone, Copy)]
struct Deferred {
    /// Hysteretic index j of the device.
    j: usize,
    /// The branch from the change on.
    branch: BranchState,
    /// ∫Δz dt and ∫(t_L − t)Δz dt over [t_s, t_L] (zero for a change at t_L).
    impulse: f64,
    moment: f64,
}

impl DeferredSwitches {
    pub(super) fn new(rtol: f64, atol: &[f64], hysteretic: usize) -> DeferredSwitches {
        DeferredSwitches {
            rtol,
            atol: atol.to_vec(),
            controlled: atol.len(),
            events: Vec::with_capacity(hysteretic),
            pending: Vec::with_capacity(hysteretic),
            trial: Vec::with_capacity(hysteretic),
            before: Vec::new(),
            applied: Vec::with_capacity(hysteretic),
            force_change: Vec::new(),
            aero_before: Vec::new(),
            aero_after: Vec::new(),
            patchable: false,
            deferred: 0,
        }
    }

    /// Branch changes applied later than their own time so far.
    pub(super) fn deferred(&self) -> u64 {
        self.deferred
    }
}

impl AeroelasticSystem {
    /// Enables deferred branch changes (rate-independent form only) with the integrator's
    /// relative tolerance and per-state absolute tolerances (the controlled states).
    pub fn defer_switches(&mut self, rtol: f64, atol: &[f64]) {
        self.deferral = self
            .rate_independent
            .then(|| DeferredSwitches::new(rtol, atol, self.hysteretic_device.len()));
    }

    /// Branch changes applied at a later landing than their own time so far (0 without
    /// deferral).
    pub fn deferred_switches(&self) -> u64 {
        self.deferral.as_ref().map_or(0, |d| d.deferred())
    }

    /// With deferral: the landing time of the accepted trial step (the last change of the
    /// largest acceptable group of the changes inside it, see the module documentation) and
    /// the identifier of that change; the group is applied by [`Self::apply_deferred`].
    pub(super) fn plan_landing(&mut self, step: &StepView) -> Option<(f64, usize)> {
        let mut d = self.deferral.take()?;
        d.events.clear();
        self.branch_changes(step, |t, code| d.events.push((t, code)));
        d.events
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        d.pending.clear();
        let landing = d.events.first().copied().map(|first| {
            d.pending.push(
                self.deferral_at(step, first, first.0, &d)
                    .expect("at t_s")
                    .0,
            );
            let mut landing = first;
            // The usual outcome first: every change of the step deferred to its end.
            let all = d.events.len();
            let end_tried = all > 1 || first.0 < step.t_new;
            if end_tried && self.plan_group(step, all, step.t_new, &mut d) {
                std::mem::swap(&mut d.pending, &mut d.trial);
                return (step.t_new, d.events[all - 1].1);
            }
            // Otherwise the candidate landings in turn: each later change (then the end of
            // the step, if not tried yet).
            for k in 1..=(all - usize::from(end_tried)) {
                let t_l = d.events.get(k).map_or(step.t_new, |e| e.0);
                if !self.plan_group(step, k, t_l, &mut d) {
                    break;
                }
                std::mem::swap(&mut d.pending, &mut d.trial);
                landing = (t_l, d.events[k.min(d.events.len() - 1)].1);
            }
            landing
        });
        self.deferral = Some(d);
        landing
    }

    /// Plans the changes `events[..k]` deferred to `t_l` and the change `events[k]` (if any)
    /// applied there, into `trial`; false if a change cannot be deferred or the estimated
    /// error exceeds the budget.
    fn plan_group(&self, step: &StepView, k: usize, t_l: f64, d: &mut DeferredSwitches) -> bool {
        let budget = ERROR_BUDGET * ERROR_BUDGET * d.controlled as f64;
        let mut sum = 0.0;
        let mut trial = std::mem::take(&mut d.trial);
        trial.clear();
        let mut ok = true;
        for &event in &d.events[..=k.min(d.events.len() - 1)] {
            if event.0 > t_l {
                break;
            }
            match self.deferral_at(step, event, t_l, d) {
                Some((deferred, err2)) if sum + err2 <= budget => {
                    sum += err2;
                    trial.push(deferred);
                }
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        d.trial = trial;
        ok
    }

    /// The change `event` = (t_s, identifier) applied at `t_l` ≥ t_s: the new branch, the
    /// Simpson integrals of Δz and the squared estimated error of the correction in units of
    /// the tolerance; `None` if the device no longer moves in the new branch's direction at
    /// t_l or the new branch would have changed again before t_l.
    fn deferral_at(
        &self,
        step: &StepView,
        (t_s, code): (f64, usize),
        t_l: f64,
        d: &DeferredSwitches,
    ) -> Option<(Deferred, f64)> {
        let l = self.layout;
        let j = code / 2;
        let device = self.hysteretic_device[j];
        let bw = self.bouc_wen[self.hysteretic_cluster[j]]
            .as_ref()
            .expect("hysteretic law");
        let old = self.branches[j];
        let (iy, iyd) = (l.y() + device, l.y_dot() + device);
        let y_s = step.interpolate(iy, t_s);
        let branch = if code % 2 == 1 {
            bw.branch_through(y_s, 0.0, old.sigma_y)
        } else {
            bw.branch_through(y_s, bw.branch_z(&old, y_s).0, -old.sigma_y)
        };
        let delta = t_l - t_s;
        if delta <= 0.0 {
            let at_once = Deferred {
                j,
                branch,
                impulse: 0.0,
                moment: 0.0,
            };
            return Some((at_once, 0.0));
        }
        let dz = |y: f64| bw.branch_z(&branch, y).0 - bw.branch_z(&old, y).0;
        let y_m = step.interpolate(iy, t_s + 0.5 * delta);
        let y_l = step.interpolate(iy, t_l);
        let (dz_m, dz_l) = (dz(y_m), dz(y_l));
        let mu = self.devices[device].mu;
        let impulse = delta / 6.0 * (4.0 * dz_m + dz_l);
        let moment = delta * delta / 3.0 * dz_m;
        // The device's velocity after the correction (ÿ = −f/μ − …) must keep the new
        // direction, and the new branch must not have reached its own zero crossing yet.
        let yd_l = step.interpolate(iyd, t_l) - impulse / mu;
        if branch.sigma_y * yd_l <= 0.0 {
            return None;
        }
        if let Some(y0) = bw.zero_crossing_stroke(&branch) {
            if branch.sigma_y * (y0 - y_l) <= 0.0 {
                return None;
            }
        }
        let cubic = (dz_m - 0.25 * dz_l).abs() / mu;
        let sc_v = d.atol[iyd] + d.rtol * yd_l.abs();
        let sc_x = d.atol[iy] + d.rtol * y_l.abs();
        let (e_v, e_x) = (
            2.0 * delta / 3.0 * cubic / sc_v,
            delta * delta / 3.0 * cubic / sc_x,
        );
        let deferred = Deferred {
            j,
            branch,
            impulse,
            moment,
        };
        Some((deferred, e_v * e_v + e_x * e_x))
    }

    /// Applies the planned group at the landing state `x`: each device's new branch, the
    /// corrections of the deck and device positions and velocities, and the z slots of the
    /// deferred devices (the branch value at the corrected stroke). Returns false if no group
    /// was planned.
    pub(super) fn apply_deferred(&mut self, x: &mut [f64]) -> bool {
        let Some(mut d) = self.deferral.take() else {
            return false;
        };
        let planned = !d.pending.is_empty();
        d.before.clear();
        d.before.extend_from_slice(x);
        d.applied.clear();
        let l = self.layout;
        let n = l.n;
        let g = &self.galerkin;
        for p in d.pending.drain(..) {
            d.applied.push((p.j, self.branches[p.j]));
            self.branches[p.j] = p.branch;
            if p.impulse == 0.0 && p.moment == 0.0 {
                continue;
            }
            d.deferred += 1;
            // Response of the accelerations to a force Δz on device j (right-hand side steps
            // 2–4): q̈_k += φ_k(x̂_j)Δz/m_v, p̈_k += s_j φ_k(x̂_j)Δz/m_t, ÿ_i −= δ_ij Δz/μ_j +
            // Σ_k φ_k(x̂_i)(Δq̈_k + s_i Δp̈_k); integrated once (velocities) and twice
            // (positions) with the group's Simpson weights.
            let device = self.hysteretic_device[p.j];
            let dev = &self.devices[device];
            let row = &self.phi_dev[device * n..(device + 1) * n];
            for (k, &phi) in row.iter().enumerate() {
                let (cv, ct) = (phi / g.mass_vertical, dev.side * phi / g.mass_torsional);
                x[l.q_dot() + k] += cv * p.impulse;
                x[l.p_dot() + k] += ct * p.impulse;
                x[l.q() + k] += cv * p.moment;
                x[l.p() + k] += ct * p.moment;
            }
            for (i, other) in self.devices.iter().enumerate() {
                let phi_i = &self.phi_dev[i * n..(i + 1) * n];
                let mut a = 0.0;
                for (pi, pj) in phi_i.iter().zip(row) {
                    a += pi
                        * pj
                        * (1.0 / g.mass_vertical + other.side * dev.side / g.mass_torsional);
                }
                if i == device {
                    a += 1.0 / dev.mu;
                }
                x[l.y_dot() + i] -= a * p.impulse;
                x[l.y() + i] -= a * p.moment;
            }
            if let Some(iz) = dev.z {
                let bw = self.bouc_wen[self.hysteretic_cluster[p.j]]
                    .as_ref()
                    .expect("hysteretic law");
                x[iz] = bw.branch_z(&p.branch, x[l.y() + device]).0;
            }
        }
        self.deferral = Some(d);
        planned
    }

    /// Marks whether the derivative at the landing just applied may be patched by
    /// [`Self::update_derivative`].
    pub(super) fn set_patchable(&mut self, on: bool) {
        if let Some(d) = self.deferral.as_mut() {
            d.patchable = on;
        }
    }

    /// After a group applied at the end of an accepted step: turns the step's derivative `dx`
    /// (f at the uncorrected end state with the old branches, the integrator's FSAL stage)
    /// into f at the corrected state `x` with the new branches for about half the cost of an
    /// evaluation: exactly for the position rates, the changed devices' forces (new branch,
    /// corrected stroke and velocity) and their effect on the deck and device accelerations,
    /// the aerodynamic forces (the kernel at both states), the deck's stiffness and damping
    /// terms, the changed devices' z rates and the running integrals of |u̇(l/4)|, structural
    /// damping and device work. Left out: the force changes of the other devices, whose states
    /// the corrections move by the device-to-deck mass ratio (≈ 1e-4) less, and the
    /// aerodynamic work rate. Measured on the H design (65 m/s, 1200 s, rtol 1e-7, 10 904
    /// patches against full evaluations): h|Δf| in units of the tolerance, RMS over the
    /// controlled states, median 5e-3, 99th percentile 0.3, largest 1.7 — of which the step
    /// takes b₁ = 35/384 ≈ 0.09. Returns false (the caller evaluates f) when no such landing
    /// was just applied.
    pub(super) fn update_derivative(&mut self, x: &[f64], dx: &mut [f64]) -> bool {
        let Some(mut d) = self.deferral.take() else {
            return false;
        };
        if !d.patchable || d.before.len() != x.len() {
            self.deferral = Some(d);
            return false;
        }
        d.patchable = false;
        let l = self.layout;
        let (n, nd) = (l.n, l.devices);
        dx[l.q()..l.q() + 2 * n].copy_from_slice(&x[l.q_dot()..l.q_dot() + 2 * n]);
        dx[l.y()..l.y() + nd].copy_from_slice(&x[l.y_dot()..l.y_dot() + nd]);
        d.force_change.clear();
        d.force_change.resize(nd, 0.0);
        for &(j, old) in &d.applied {
            let i = self.hysteretic_device[j];
            let c = self.hysteretic_cluster[j];
            let bw = self.bouc_wen[c].as_ref().expect("hysteretic law");
            let (y_b, yd_b) = (d.before[l.y() + i], d.before[l.y_dot() + i]);
            let f_old = bw.force(y_b, yd_b, bw.branch_z(&old, y_b).0);
            let (y, yd) = (x[l.y() + i], x[l.y_dot() + i]);
            let (z, dz_dy) = bw.branch_z(&self.branches[j], y);
            let f_new = bw.force(y, yd, z);
            d.force_change[i] = f_new - f_old;
            if let Some(iz) = self.devices[i].z {
                dx[iz] = dz_dy * yd;
            }
            dx[l.work_device(c)] += f_new * yd - f_old * yd_b;
        }
        // Deck: Δq̈ = (Σ_i φ_k(x̂_i)Δf_i − K Δq − c_v Δq̇)/m_v, the same for θ with s_i.
        let g = &self.galerkin;
        for k in 0..n {
            self.gen_v[k] = x[l.q() + k] - d.before[l.q() + k];
            self.gen_t[k] = x[l.p() + k] - d.before[l.p() + k];
        }
        g.apply_stiffness(crate::galerkin::Field::Vertical, &self.gen_v, &mut self.kq);
        g.apply_stiffness(crate::galerkin::Field::Torsional, &self.gen_t, &mut self.kp);
        // The aerodynamic forces' change with the deck correction: the kernel at both states.
        let (p_b, qd_b, pd_b) = (
            &d.before[l.p()..l.p() + n],
            &d.before[l.q_dot()..l.q_dot() + n],
            &d.before[l.p_dot()..l.p_dot() + n],
        );
        d.aero_before.resize(2 * n, 0.0);
        let (av_b, at_b) = d.aero_before.split_at_mut(n);
        self.aero_loads
            .generalized_forces(p_b, qd_b, pd_b, av_b, at_b);
        d.aero_after.resize(2 * n, 0.0);
        let (av, at) = d.aero_after.split_at_mut(n);
        self.aero_loads.generalized_forces(
            &x[l.p()..l.p() + n],
            &x[l.q_dot()..l.q_dot() + n],
            &x[l.p_dot()..l.p_dot() + n],
            av,
            at,
        );
        for k in 0..n {
            let (mut fv, mut ft) = (
                d.aero_after[k] - d.aero_before[k],
                d.aero_after[n + k] - d.aero_before[n + k],
            );
            for (i, &df) in d.force_change.iter().enumerate() {
                if df != 0.0 {
                    let phi = self.phi_dev[i * n + k];
                    fv += phi * df;
                    ft += phi * self.devices[i].side * df;
                }
            }
            let dqd = x[l.q_dot() + k] - d.before[l.q_dot() + k];
            let dpd = x[l.p_dot() + k] - d.before[l.p_dot() + k];
            self.gen_v[k] = (fv - self.kq[k] - g.damping_vertical * dqd) / g.mass_vertical;
            self.gen_t[k] = (ft - self.kp[k] - g.damping_torsional * dpd) / g.mass_torsional;
            dx[l.q_dot() + k] += self.gen_v[k];
            dx[l.p_dot() + k] += self.gen_t[k];
        }
        // Devices: Δÿ_i = −Δf_i/μ_i − Σ_k φ_k(x̂_i)(Δq̈_k + s_i Δp̈_k).
        for (i, dev) in self.devices.iter().enumerate() {
            let row = &self.phi_dev[i * n..(i + 1) * n];
            dx[l.y_dot() + i] += -d.force_change[i] * dev.inv_mu
                - super::deck_acceleration_at(row, &self.gen_v, &self.gen_t, dev.side);
        }
        let qd = &x[l.q_dot()..l.q_dot() + n];
        let pd = &x[l.p_dot()..l.p_dot() + n];
        let ud: f64 = self.phi_quarter.iter().zip(qd).map(|(a, b)| a * b).sum();
        dx[l.traveled()] = ud.abs();
        let mut p_struct = 0.0;
        for (&v, &w) in qd.iter().zip(pd) {
            p_struct += g.damping_vertical * v * v + g.damping_torsional * w * w;
        }
        dx[l.work_struct()] = p_struct;
        self.deferral = Some(d);
        true
    }
}
