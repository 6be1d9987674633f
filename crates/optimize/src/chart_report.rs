//! `chart.md` of a design chart ([`crate::chart`]): per mass budget and stroke limit, which law
//! wins at the report speeds and by how much, and per cell its flutter speed, responses,
//! strokes beside the limit, long-run check and worst case under the robustness perturbations.
//! Deterministic: no timings, no machine paths.

use crate::cell_evaluation::{DesignEvaluation, Response};
use crate::chart::{mass_label, stroke_label, CellOutcome, Chart, Law};
use crate::objective::Status;
use std::fmt::Write as _;

fn amplitude(r: Option<&Response>) -> String {
    match r {
        Some(r) => match (r.u_amplitude_m, r.theta_amplitude_deg) {
            (Some(u), Some(t)) => format!(
                "{u:.3} / {t:.2}{}",
                if r.settled { "" } else { " (not settled)" }
            ),
            _ => format!(
                "diverged at {:.0} s",
                r.diverged_at_s.unwrap_or(r.duration_s)
            ),
        },
        None => "–".into(),
    }
}

fn speed(f: Option<f64>) -> String {
    f.map(|u| format!("{u:.2}"))
        .unwrap_or_else(|| "> 100".into())
}

/// The response at `speed_m_s` of an evaluation.
fn at(e: &DesignEvaluation, speed_m_s: f64) -> Option<&Response> {
    e.responses.iter().find(|r| r.speed_m_s == speed_m_s)
}

fn u_at(e: &DesignEvaluation, speed_m_s: f64) -> Option<f64> {
    at(e, speed_m_s).and_then(|r| r.u_amplitude_m)
}

/// The chart's markdown.
pub fn markdown(chart: &Chart, cells: &[CellOutcome], uncontrolled: &DesignEvaluation) -> String {
    let c = &chart.config;
    let e = &c.evaluation;
    let mut s = String::new();
    let reference = e.speeds_m_s.last().copied().unwrap_or(65.0);
    let _ = writeln!(s, "# Design chart — {}\n", c.name);
    if let Some(first) = cells.first() {
        let r = &first.result;
        let _ = writeln!(
            s,
            "Bridge `{}`, N = {} modes per field. Each cell: a post-flutter optimization (the study \
             documents `{}` and `{}`: {} particles × {} iterations, {} s at {:?} m/s, objective = \
             traveled distance at l/4, MODEL.md §8), then its optimum re-simulated over {} s from \
             the perturbation of MODEL.md §8. The hysteretic swarm starts from the visco-elastic \
             optimum of the same cell turned into yielding VEs ({} seed{}).\n",
            r.bridge_config.name,
            r.bridge_config.analysis.modes_per_field,
            c.viscoelastic_study.display(),
            c.hysteretic_study.display(),
            r.effective_study.solver.particles,
            r.effective_study.solver.iterations,
            r.bridge_config.simulation.duration_s,
            r.effective_study.post_flutter.speeds_m_s,
            e.duration_s,
            c.hysteretic_seeds.len(),
            if c.hysteretic_seeds.len() == 1 { "" } else { "s" },
        );
    }
    let u_ref = u_at(uncontrolled, reference);
    let _ = writeln!(
        s,
        "Uncontrolled: flutter speed {} m/s; u / θ at l/4 {}.\n",
        speed(uncontrolled.flutter_speed_m_s),
        e.speeds_m_s
            .iter()
            .map(|&v| format!("{} at {v:.0} m/s", amplitude(at(uncontrolled, v))))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // Verdict table: mass × stroke limit.
    let _ = writeln!(s, "## Which absorber? u(l/4) at {reference:.0} m/s [m]\n");
    let mut header = "| mass |".to_string();
    let mut rule = "|---|".to_string();
    for lim in &c.stroke_limits_m {
        let _ = write!(
            header,
            " VE, {0} | H, {0} | winner, {0} |",
            stroke_label(*lim)
        );
        rule.push_str("---|---|---|");
    }
    let _ = writeln!(s, "{header}\n{rule}");
    for &m in &c.mass_budgets {
        let mut row = format!("| {} % |", 100.0 * m);
        for &lim in &c.stroke_limits_m {
            let find = |law: Law| {
                cells.iter().find(|x| {
                    x.cell.law == law
                        && x.cell.mass_budget_fraction == m
                        && x.cell.stroke_limit_m == lim
                })
            };
            let (ve, h) = (find(Law::Viscoelastic), find(Law::Hysteretic));
            let uv = ve.and_then(|x| u_at(&x.evaluation, reference));
            let uh = h.and_then(|x| u_at(&x.evaluation, reference));
            let ok =
                |x: Option<&CellOutcome>| x.is_some_and(|x| x.result.best_status == Status::Ok);
            let (fv, fh) = (ok(ve), ok(h));
            let fmt = |u: Option<f64>, feasible: bool| {
                let v = u.map(|u| format!("{u:.3}")).unwrap_or("–".into());
                if feasible {
                    v
                } else {
                    format!("{v} (over the limit)")
                }
            };
            // What the design within the limit achieves (it may do next to nothing).
            let versus_bare = |u: Option<f64>| match (u_ref, u) {
                (Some(a), Some(b)) if a > 0.0 => format!("{:.2} × the uncontrolled u", b / a),
                _ => "diverged".into(),
            };
            // Feasibility first (a design within the stroke limit beats one over it), then u.
            let winner = match (uv, uh, fv, fh) {
                (_, _, true, false) => format!("VE (H over the limit): {}", versus_bare(uv)),
                (_, _, false, true) => format!("H (VE over the limit): {}", versus_bare(uh)),
                (_, _, false, false) => "neither within the limit".into(),
                (Some(a), Some(b), _, _) if a <= b => format!("VE, {:.2}×", b / a.max(1e-12)),
                (Some(a), Some(b), _, _) => format!("H, {:.2}×", a / b.max(1e-12)),
                (Some(_), None, _, _) => "VE (H diverged)".into(),
                (None, Some(_), _, _) => "H (VE diverged)".into(),
                _ => "–".into(),
            };
            let _ = write!(row, " {} | {} | {winner} |", fmt(uv, fv), fmt(uh, fh));
        }
        let _ = writeln!(s, "{row}");
    }
    let _ =
        writeln!(
        s,
        "\nFactor = the loser's amplitude over the winner's. Reduction columns below are against \
         the uncontrolled bridge ({}).\n",
        u_ref.map(|u| format!("{u:.3} m")).unwrap_or("diverged".into())
    );
    // Per cell.
    let _ = writeln!(s, "## Cells\n");
    let mut head = "| cell | flutter speed [m/s] |".to_string();
    for &v in &e.speeds_m_s {
        let _ = write!(head, " u / θ at {v:.0} m/s [m / deg] |");
    }
    let _ = writeln!(
        s,
        "{head} D [m] | largest stroke [m] (limit) | u({reference:.0}) reduction | long run | worst case under perturbations: u({reference:.0}) [m] / flutter [m/s] / stroke [m] |"
    );
    let _ = writeln!(
        s,
        "|---|---|{}---|---|---|---|---|",
        "---|".repeat(e.speeds_m_s.len())
    );
    for x in cells {
        let ev = &x.evaluation;
        let name = if x.result.best_status == Status::Ok {
            x.cell.name()
        } else {
            format!(
                "{} ({})",
                x.cell.name(),
                crate::summary::status_words(x.result.best_status)
            )
        };
        let mut row = format!("| {name} | {} |", speed(ev.flutter_speed_m_s));
        for &v in &e.speeds_m_s {
            let _ = write!(row, " {} |", amplitude(at(ev, v)));
        }
        let d: f64 = ev.responses.iter().map(|r| r.traveled_distance_m).sum();
        let stroke = ev
            .responses
            .iter()
            .map(Response::largest_stroke_m)
            .fold(0.0, f64::max);
        let limit = x
            .cell
            .stroke_limit_m
            .map(|l| format!(" ({l})"))
            .unwrap_or_else(|| " (none)".into());
        let reduction = match (u_ref, u_at(ev, reference)) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.1}×", a / b),
            _ => "–".into(),
        };
        let long = if ev.long_run.iter().any(|l| l.drifts) {
            "drifts".to_string()
        } else {
            "settled".to_string()
        };
        let worst_u = ev
            .robustness
            .iter()
            .filter_map(|r| r.response.u_amplitude_m)
            .fold(f64::NAN, f64::max);
        let any_diverged = ev
            .robustness
            .iter()
            .any(|r| r.response.u_amplitude_m.is_none());
        let worst_f = ev
            .robustness
            .iter()
            .map(|r| r.flutter_speed_m_s.unwrap_or(100.0))
            .fold(f64::INFINITY, f64::min);
        let worst_s = ev
            .robustness
            .iter()
            .map(|r| r.response.largest_stroke_m())
            .fold(0.0, f64::max);
        let worst = if ev.robustness.is_empty() {
            "–".into()
        } else {
            format!(
                "{} / {worst_f:.2} / {worst_s:.2}",
                if any_diverged {
                    "diverged".to_string()
                } else {
                    format!("{worst_u:.3}")
                }
            )
        };
        let _ = writeln!(
            s,
            "{row} {d:.1} | {stroke:.2}{limit} | {reduction} | {long} | {worst} |"
        );
    }
    // Robustness, per cell.
    let _ = writeln!(
        s,
        "\n## Robustness (u and stroke at {:.0} m/s)\n",
        e.robustness_speed_m_s
    );
    for x in cells.iter().filter(|x| !x.evaluation.robustness.is_empty()) {
        let _ = writeln!(s, "**{}**\n", x.cell.name());
        let _ = writeln!(
            s,
            "| perturbation | flutter speed [m/s] | u / θ [m / deg] | largest stroke [m] |"
        );
        let _ = writeln!(s, "|---|---|---|---|");
        let nominal = at(&x.evaluation, e.robustness_speed_m_s);
        let _ = writeln!(
            s,
            "| nominal | {} | {} | {} |",
            speed(x.evaluation.flutter_speed_m_s),
            amplitude(nominal),
            nominal
                .map(|r| format!("{:.2}", r.largest_stroke_m()))
                .unwrap_or_default()
        );
        for r in &x.evaluation.robustness {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} |",
                r.description,
                speed(r.flutter_speed_m_s),
                amplitude(Some(&r.response)),
                r.response.largest_stroke_m()
            );
        }
        let _ = writeln!(s);
    }
    // Long run.
    let _ = writeln!(s, "## Long-run check (u(l/4) [m] over each duration)\n");
    for x in cells {
        let parts: Vec<String> = x
            .evaluation
            .long_run
            .iter()
            .map(|l| {
                let runs: Vec<String> = l
                    .runs
                    .iter()
                    .map(|r| {
                        format!(
                            "{:.0} s: {}",
                            r.duration_s,
                            r.u_amplitude_m
                                .map(|u| format!("{u:.4}"))
                                .unwrap_or("diverged".into())
                        )
                    })
                    .collect();
                format!(
                    "{:.0} m/s — {}{}",
                    l.speed_m_s,
                    runs.join(", "),
                    if l.drifts { " (drifts)" } else { "" }
                )
            })
            .collect();
        let _ = writeln!(s, "- {}: {}", x.cell.name(), parts.join("; "));
    }
    // Optimizations.
    let _ = writeln!(s, "\n## Optimizations\n");
    let _ = writeln!(
        s,
        "| cell | best objective [m] | uncontrolled [m] | evaluations | abandoned early | over the stroke limit | diverged | parameters |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for x in cells {
        let r = &x.result;
        let params: Vec<String> = r
            .best_parameters
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {:.4e} | {:.4e} | {} | {} | {} | {} | {} |",
            x.cell.name(),
            r.best_objective,
            r.uncontrolled_objective,
            r.evaluations,
            r.abandoned_evaluations,
            r.stroke_limited_evaluations,
            r.diverged_evaluations,
            params.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "\nFigures: [chart.svg](chart.svg); branches per mass: {}.",
        c.mass_budgets
            .iter()
            .map(|&m| format!("[{0}](fig5_{0}.svg)", mass_label(m)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}
