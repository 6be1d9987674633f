//! Reports: the summary of one study, the linear-tuning command, and the comparison of
//! optimized designs with the uncontrolled bridge (`report.md` plus the paper's Figs. 4–6
//! regenerated for the designs, and per-configuration JSON).

use crate::job_progress::JobProgress;
use crate::monitor::Monitor;
use crate::study_run::StudyResult;
use crate::summary;
use crate::tuning::tune;
use anyhow::{Context, Result};
use model::absorber::AbsorberArray;
use model::branch_figure::{DiagramCase, SweepPoint};
use model::design::{DesignConfig, LawConfig};
use model::fields::Bound;
use model::flutter::{speed_grid, FlutterAnalysis, FlutterReport};
use model::io::{prepare_output_dir, write_atomic, write_json};
use model::orbits::lco::{continue_branches, LcoDiagram, LcoOptions};
use model::paper_figures::{BifurcationPoint, Case, DampingAxis};
use model::simulate::{History, SimulationSummary, Simulator};
use model::{Bridge, BridgeConfig};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Most candidate pair positions of `optimize tune` (span / spacing).
pub const MAX_CANDIDATES: f64 = 10_000.0;

/// `optimize tune`: LP allocation + Den Hartog tuning, compared with the paper's layout; the
/// text of the result (lines for stdout).
pub fn tune_command(
    config: &Path,
    mass_fraction: f64,
    spacing_m: f64,
    min_pairs: usize,
    out: &Path,
) -> Result<String> {
    crate::study::spec::MASS_BUDGET.check_at("--mass-fraction", mass_fraction)?;
    let spacing = model::fields::FieldSpec::new("--spacing", "m", Bound::LeftOpen(0.0, 1e4));
    spacing.check(spacing_m)?;
    if min_pairs == 0 {
        return Err(model::error::invalid("--min-pairs", 0, "-", "integer ≥ 1").into());
    }
    let cfg = BridgeConfig::load(config)?;
    let bridge = Bridge::new(&cfg)?;
    // The LP has one variable per candidate position: at most MAX_CANDIDATES of them.
    let span = bridge.scales.length_m;
    if span / spacing_m > MAX_CANDIDATES {
        return Err(spacing
            .reject_at(
                "--spacing",
                spacing_m,
                &format!(
                    "≥ span / {MAX_CANDIDATES} = {:.3} m (at most {MAX_CANDIDATES} candidate positions)",
                    span / MAX_CANDIDATES
                ),
            )
            .into());
    }
    prepare_output_dir(out)?;
    let budget = mass_fraction * bridge.scales.deck_mass_kg_m * bridge.scales.length_m;
    let t = tune(&bridge, budget, spacing_m, min_pairs, 90.0)?;
    let none = AbsorberArray::empty();
    let u0 = FlutterAnalysis::new(&bridge, &none).lowest_flutter_speed(0.0, 100.0, 2.0)?;
    let arr = t.design.build(&bridge)?;
    let u1 = FlutterAnalysis::new(&bridge, &arr).lowest_flutter_speed(0.0, 100.0, 2.0)?;
    write_json(&out.join("tuned-ve.json"), &t.design)?;
    write_json(&out.join("tuning.json"), &t)?;
    let mut s = String::new();
    let describe = |c: &model::flutter::FlutterCondition| {
        format!(
            "{:.2} m/s, {:.4} Hz, {}",
            c.speed_m_s,
            c.frequency_hz,
            c.symmetry.name()
        )
    };
    writeln!(
        s,
        "critical flutter modes of the uncontrolled bridge: {}",
        t.conditions
            .iter()
            .enumerate()
            .map(|(i, c)| format!("mode {}: {}", i + 1, describe(c)))
            .collect::<Vec<_>>()
            .join("; ")
    )?;
    let ratios: Vec<String> = t
        .allocation
        .effective_ratios
        .iter()
        .enumerate()
        .map(|(i, r)| format!("mode {} {:.3e}", i + 1, r))
        .collect();
    writeln!(
        s,
        "LP allocation (clarabel, {}): the smaller modal effective mass ratio is maximized to {:.3e} ({})",
        match t.allocation.status.as_str() {
            "Solved" => "optimal",
            "AlmostSolved" => "optimal to a reduced accuracy",
            other => other,
        },
        t.allocation.min_effective_ratio,
        ratios.join(", ")
    )?;
    let l = bridge.scales.length_m;
    for c in &t.clusters {
        writeln!(
            s,
            "  cluster at {:.1} m ({:.3} l): {} pairs, {:.0} kg, tuned to mode {} (μ_eff {:.3e}): f_t {:.4} Hz, ζ_t {:.4}",
            c.centre_m,
            c.centre_m / l,
            c.pairs,
            c.mass_kg,
            c.mode + 1,
            c.effective_mass_ratio,
            c.tuning_frequency_hz,
            c.damping_ratio
        )?;
    }
    writeln!(
        s,
        "  (the paper's layout: clusters at 0.25 l, 0.50 l and 0.75 l, five pairs each)"
    )?;
    let speed = |u: Option<f64>| match u {
        Some(u) => format!("{u:.2} m/s"),
        None => "no flutter up to 100 m/s".into(),
    };
    let change = match (u0, u1) {
        (Some(a), Some(b)) => format!(" ({:+.1} %)", (b / a - 1.0) * 100.0),
        _ => String::new(),
    };
    writeln!(
        s,
        "flutter speed: uncontrolled {} → tuned {}{change}",
        speed(u0),
        speed(u1)
    )?;
    writeln!(s, "wrote {}/{{tuned-ve.json, tuning.json}}", out.display())?;
    Ok(s)
}

/// Figures of merit of one configuration.
#[derive(Debug, Clone, Serialize)]
pub struct ConfigurationReport {
    pub name: String,
    pub design: Option<DesignConfig>,
    pub flutter_speed_m_s: Option<f64>,
    pub responses: Vec<SimulationSummary>,
    pub objective: Option<f64>,
}

/// The speeds of the paper's Fig. 6 and of the report's table.
pub const REPORT_SPEEDS: [f64; 2] = [57.0, 65.0];

/// `optimize report DIR...`.
/// Progress (one job per flutter analysis, time history and sweep point) and the report's text go to `monitor`.
pub fn report_command(
    dirs: &[PathBuf],
    out: &Path,
    duration_s: f64,
    sweep: bool,
    monitor: &'static dyn Monitor,
) -> Result<()> {
    model::config::spec::DURATION.check_at("--duration", duration_s)?;
    if dirs.is_empty() {
        return Err(model::ModelError::Usage(
            "no study folder given: `optimize report DIR...` compares the studies in DIR... \
             (each with its result.json), e.g. `optimize report results/ve-0.1pct results/h-0.1pct`"
                .into(),
        )
        .into());
    }
    let results = read_results(dirs)?;
    prepare_output_dir(out)?;
    let report = Report::new(&results, duration_s, out, sweep, monitor)?;
    let (loci, runs) = report.loci_and_histories()?;
    let reports: Vec<ConfigurationReport> = report
        .configs
        .iter()
        .enumerate()
        .map(|(ci, (name, design))| ConfigurationReport {
            name: name.clone(),
            design: design.clone(),
            flutter_speed_m_s: loci[ci].flutter_speed(),
            responses: runs
                .iter()
                .filter(|(c, _, _)| *c == ci)
                .map(|(_, s, _)| s.clone())
                .collect(),
            objective: (ci > 0).then(|| results[ci - 1].best_objective),
        })
        .collect();
    report.draw_loci_and_histories(&loci, &runs)?;
    if sweep {
        report.sweep()?;
    }
    for r in &reports {
        write_json(&out.join(format!("{}.json", slug(&r.name))), r)?;
    }
    report.progress.finish();
    let md = markdown(&report.bridge, &reports, &results, sweep);
    write_atomic(&out.join("report.md"), md.as_bytes()).context("writing report.md")?;
    monitor.output(&format!(
        "{md}\nwrote {}/report.md and figures\n",
        out.display()
    ));
    Ok(())
}

/// The `result.json` of each study folder.
fn read_results(dirs: &[PathBuf]) -> Result<Vec<StudyResult>> {
    let results = dirs
        .iter()
        .map(|d| {
            let p = d.join("result.json");
            let text = std::fs::read_to_string(&p).map_err(|e| model::ModelError::Io {
                path: p.display().to_string(),
                message: format!(
                    "cannot read: {} (is this the folder of a finished study?)",
                    model::error::io_reason(&e)
                ),
            })?;
            serde_json::from_str(&text).map_err(|e| model::ModelError::Parse {
                source_name: p.display().to_string(),
                message: e.to_string(),
            })
        })
        .collect::<std::result::Result<_, model::ModelError>>()?;
    Ok(results)
}

/// Speeds of the report's sweep (Fig. 5) [m/s].
fn sweep_speeds() -> Vec<f64> {
    speed_grid(45.0, 70.0, 1.0)
}

/// One simulation of the report: configuration index, summary, history at l/4.
type ReportRun = (usize, SimulationSummary, History);

/// The configurations a report compares (the uncontrolled bridge first, then each study's
/// optimum), on the first study's bridge with the report's duration.
struct Report<'o> {
    cfg: BridgeConfig,
    bridge: Bridge,
    configs: Vec<(String, Option<DesignConfig>)>,
    arrays: Vec<AbsorberArray>,
    progress: JobProgress,
    out: &'o Path,
}

impl<'o> Report<'o> {
    fn new(
        results: &[StudyResult],
        duration_s: f64,
        out: &'o Path,
        sweep: bool,
        monitor: &'static dyn Monitor,
    ) -> Result<Report<'o>> {
        let mut cfg = results[0].bridge_config.clone();
        cfg.simulation.duration_s = duration_s;
        let bridge = Bridge::new(&cfg)?;
        let mut configs: Vec<(String, Option<DesignConfig>)> = vec![("uncontrolled".into(), None)];
        for r in results {
            configs.push((r.study.clone(), Some(r.best_design.clone())));
        }
        let arrays: Vec<AbsorberArray> = configs
            .iter()
            .map(|(_, d)| {
                d.as_ref()
                    .map(|d| d.build(&bridge))
                    .unwrap_or_else(|| Ok(AbsorberArray::empty()))
            })
            .collect::<model::Result<_>>()?;
        let n = configs.len();
        let sweep_jobs = if sweep { sweep_speeds().len() + 1 } else { 0 };
        let total = n * (1 + REPORT_SPEEDS.len() + sweep_jobs);
        Ok(Report {
            cfg,
            bridge,
            configs,
            arrays,
            progress: JobProgress::new("report", total as u64, monitor),
            out,
        })
    }

    fn case(&self, c: usize) -> (&str, Option<&DesignConfig>) {
        (self.configs[c].0.as_str(), self.configs[c].1.as_ref())
    }

    /// Linear analysis (Fig. 4) of every configuration, and its time histories at the report
    /// speeds (Fig. 6), in parallel.
    fn loci_and_histories(&self) -> Result<(Vec<FlutterReport>, Vec<ReportRun>)> {
        let grid = speed_grid(0.0, 90.0, 0.5);
        let loci: Vec<FlutterReport> = self
            .arrays
            .iter()
            .zip(&self.configs)
            .map(|(a, (name, _))| {
                let r = FlutterAnalysis::new(&self.bridge, a).analyse(&grid);
                self.progress.finished(&format!("flutter loci of {name}"));
                r
            })
            .collect::<model::Result<_>>()?;
        let jobs: Vec<(usize, f64)> = (0..self.configs.len())
            .flat_map(|c| REPORT_SPEEDS.iter().map(move |&u| (c, u)))
            .collect();
        let runs: Vec<ReportRun> = jobs
            .par_iter()
            .map(|&(c, u)| {
                let r = Simulator::new(&self.bridge, &self.arrays[c], &self.cfg.simulation)?
                    .run(u, true, None)?;
                self.progress.finished(&format!(
                    "{} s of {} at {u} m/s",
                    self.cfg.simulation.duration_s, self.configs[c].0
                ));
                Ok((c, r.summary, r.history.unwrap_or_default()))
            })
            .collect::<model::Result<_>>()?;
        Ok((loci, runs))
    }

    /// `fig4_loci.svg` and `fig6_<speed>.svg`.
    fn draw_loci_and_histories(&self, loci: &[FlutterReport], runs: &[ReportRun]) -> Result<()> {
        let fig4: Vec<Case<&FlutterReport>> = loci
            .iter()
            .enumerate()
            .map(|(c, data)| Case {
                name: self.case(c).0,
                design: self.case(c).1,
                data,
            })
            .collect();
        model::paper_figures::fig4_loci(
            &self.out.join("fig4_loci.svg"),
            &fig4,
            DampingAxis::DecayRate,
        )
        .map_err(anyhow::Error::msg)?;
        for &u in &REPORT_SPEEDS {
            let cases: Vec<Case<&History>> = runs
                .iter()
                .filter(|(_, s, _)| s.speed_m_s == u)
                .map(|(c, _, h)| Case {
                    name: self.case(*c).0,
                    design: self.case(*c).1,
                    data: h,
                })
                .collect();
            model::paper_figures::fig6_histories(
                &self.out.join(format!("fig6_{u:.0}.svg")),
                u,
                &cases,
            )
            .map_err(anyhow::Error::msg)?;
        }
        Ok(())
    }

    /// The sweep: `fig5_bifurcation.svg`, the continued branches over it
    /// (`fig5_continued.svg`) and `bifurcation.csv`.
    fn sweep(&self) -> Result<()> {
        let speeds = sweep_speeds();
        let k = speeds.len();
        let sj: Vec<(usize, f64)> = (0..self.configs.len())
            .flat_map(|c| speeds.iter().map(move |&u| (c, u)))
            .collect();
        let pts: Vec<BifurcationPoint> = sj
            .par_iter()
            .map(|&(c, u)| {
                let run = Simulator::new(&self.bridge, &self.arrays[c], &self.cfg.simulation)
                    .and_then(|s| s.run(u, false, None));
                self.progress
                    .finished(&format!("sweep point {} at {u} m/s", self.configs[c].0));
                match run {
                    Ok(r) => BifurcationPoint::of_summary(&r.summary),
                    Err(_) => BifurcationPoint::Missing,
                }
            })
            .collect();
        let cases: Vec<Case<&[BifurcationPoint]>> = (0..self.configs.len())
            .map(|c| Case {
                name: self.case(c).0,
                design: self.case(c).1,
                data: &pts[c * k..(c + 1) * k],
            })
            .collect();
        model::paper_figures::fig5_bifurcation(
            &self.out.join("fig5_bifurcation.svg"),
            &speeds,
            &cases,
            model::paper_figures::Fig5Labels::default(),
        )
        .map_err(anyhow::Error::msg)?;
        self.continued(&speeds, &pts)?;
        let mut csv = model::io::Csv::new(&[
            "configuration",
            "wind_speed_m_s",
            "u_amplitude_m",
            "theta_amplitude_deg",
            "status",
        ]);
        for (c, p) in sj.iter().zip(&pts) {
            let (u, t, status) = match p {
                BifurcationPoint::Lco { u_m, theta_deg, .. } => {
                    (format!("{u_m:.6e}"), format!("{theta_deg:.6e}"), "ok")
                }
                BifurcationPoint::Diverged => (String::new(), String::new(), "diverged"),
                BifurcationPoint::Missing => (String::new(), String::new(), "failed"),
            };
            csv.row(&[
                self.configs[c.0].0.replace(',', ";"),
                format!("{:.2}", c.1),
                u,
                t,
                status.into(),
            ]);
        }
        csv.write(&self.out.join("bifurcation.csv"))?;
        Ok(())
    }

    /// The whole diagram with stability: branches continued from every flutter condition in
    /// the sweep's range (stable solid, unstable dashed), over the sweep's points.
    fn continued(&self, speeds: &[f64], pts: &[BifurcationPoint]) -> Result<()> {
        let k = speeds.len();
        let (from, to) = (speeds[0], speeds[k - 1]);
        let options = LcoOptions {
            from_m_s: from,
            to_m_s: to,
            ..LcoOptions::with_simulation(&self.cfg.simulation)
        };
        let diagrams: Vec<Option<LcoDiagram>> = self
            .arrays
            .iter()
            .zip(&self.configs)
            .map(|(a, (name, _))| {
                let d = continue_branches(&self.bridge, a, &options, None, |_| {}).ok();
                self.progress
                    .finished(&format!("continued branches of {name}"));
                d
            })
            .collect();
        let sweep_points: Vec<Vec<SweepPoint>> = (0..self.configs.len())
            .map(|c| {
                speeds
                    .iter()
                    .zip(&pts[c * k..(c + 1) * k])
                    .filter_map(|(&v, p)| match *p {
                        BifurcationPoint::Lco {
                            u_m,
                            theta_deg,
                            settled,
                        } => Some(SweepPoint {
                            speed_m_s: v,
                            u_amplitude_m: u_m,
                            theta_amplitude_deg: theta_deg,
                            settled,
                        }),
                        _ => None,
                    })
                    .collect()
            })
            .collect();
        let diagram_cases: Vec<DiagramCase> = (0..self.configs.len())
            .map(|c| DiagramCase {
                name: self.case(c).0,
                branches: diagrams[c]
                    .as_ref()
                    .map(|d| d.branches.iter().map(|b| b.points.as_slice()).collect())
                    .unwrap_or_default(),
                sweep: &sweep_points[c],
            })
            .collect();
        model::branch_figure::branch_diagram(
            &self.out.join("fig5_continued.svg"),
            (from, to),
            &diagram_cases,
        )
        .map_err(anyhow::Error::msg)
    }
}

/// Per design: each cluster's position, pairs, mass and law parameters.
fn device_parameters(s: &mut String, reports: &[ConfigurationReport]) {
    let _ = writeln!(s, "\n## Device parameters\n");
    for r in reports.iter().filter(|r| r.design.is_some()) {
        let d = r.design.as_ref().expect("filtered");
        let _ = writeln!(s, "**{}**\n", r.name);
        let _ = writeln!(s, "| cluster | centre [m] | pairs | mass [kg] | law | f_t [Hz] | ζ_t | k_b/k_a | y_y [m] | β/(β+γ) | h | n |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
        for (i, c) in d.clusters.iter().enumerate() {
            let row = match &c.law {
                LawConfig::Viscoelastic { tuning_frequency_hz, damping_ratio } => {
                    format!("viscoelastic | {tuning_frequency_hz:.4} | {damping_ratio:.4} | – | – | – | – | –")
                }
                LawConfig::Hysteretic {
                    tuning_frequency_hz,
                    damping_ratio,
                    post_yield_stiffness_ratio,
                    yield_displacement_m,
                    loop_shape,
                    hardening_ratio,
                    exponent,
                } => format!(
                    "hysteretic | {tuning_frequency_hz:.4} | {damping_ratio:.4} | {post_yield_stiffness_ratio:.4} | {yield_displacement_m:.4} | {loop_shape:.3} | {hardening_ratio:.4} | {exponent:.3}"
                ),
            };
            let _ = writeln!(
                s,
                "| {} | {:.1} | {} | {:.0} | {row} |",
                i + 1,
                c.centre_m,
                c.pairs,
                c.mass_kg
            );
        }
        let _ = writeln!(s);
    }
}

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect::<String>()
        .trim_matches('-')
        .to_string()
}

fn markdown(
    bridge: &Bridge,
    reports: &[ConfigurationReport],
    results: &[StudyResult],
    sweep: bool,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# VE vs H-TMD report — {}\n", bridge.name);
    let _ = writeln!(
        s,
        "N = {} modes per field; responses at l/4 over {} s from the fixed perturbation of MODEL.md §8; \
         LCO amplitude = max |u|, max |θ| over the last 25 % of the run.\n",
        bridge.modes_per_field(),
        reports[0].responses.first().map(|r| r.duration_s).unwrap_or(0.0)
    );
    let _ = writeln!(
        s,
        "| configuration | total mass [kg] | flutter speed [m/s] | u / θ at 57 m/s [m / deg] | u / θ at 65 m/s [m / deg] | D at 57 + 65 m/s [m] | largest stroke [m] | u(65) reduction (uncontrolled / this) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    let u65_unc = reports[0].responses.get(1).and_then(|r| r.u_amplitude_m);
    for r in reports {
        let amp = |k: usize| {
            r.responses
                .get(k)
                .map(|x| match (x.u_amplitude_m, x.theta_amplitude_deg) {
                    (Some(u), Some(t)) => format!(
                        "{u:.3} / {t:.2}{}",
                        if x.settled { "" } else { " (not settled)" }
                    ),
                    _ => "diverged".into(),
                })
                .unwrap_or_default()
        };
        let d: f64 = r.responses.iter().map(|x| x.traveled_distance_m).sum();
        let stroke = r
            .responses
            .iter()
            .flat_map(|x| x.clusters.iter().map(|c| c.max_stroke_m))
            .fold(0.0, f64::max);
        let ratio = match (u65_unc, r.responses.get(1).and_then(|x| x.u_amplitude_m)) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.2}×", a / b),
            _ => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {:.0} | {} | {} | {} | {:.1} | {} | {} |",
            r.name,
            r.design.as_ref().map(|d| d.total_mass_kg()).unwrap_or(0.0),
            r.flutter_speed_m_s
                .map(|u| format!("{u:.2}"))
                .unwrap_or("> 90".into()),
            amp(0),
            amp(1),
            d,
            if r.design.is_some() {
                format!("{stroke:.2}")
            } else {
                "–".into()
            },
            ratio
        );
    }
    device_parameters(&mut s, reports);
    let _ = writeln!(s, "## Optimizations\n");
    let _ = writeln!(s, "| study | target | objective | uncontrolled | best | iterations | evaluations | diverged | infeasible | failed |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for r in results {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.study,
            summary::target_name(r.target),
            summary::objective_short(r),
            summary::objective_value(r, r.uncontrolled_objective),
            summary::objective_value(r, r.best_objective),
            r.iterations,
            r.evaluations,
            r.diverged_evaluations,
            r.infeasible_evaluations,
            r.failed_evaluations
        );
    }
    let _ = writeln!(
        s,
        "\nDiverged evaluations were given the finite penalty of the study and counted above.\n"
    );
    let _ = writeln!(s, "## Figures\n");
    let _ = writeln!(s, "- Fig. 4 (loci): ![](fig4_loci.svg)");
    if sweep {
        let _ = writeln!(
            s,
            "- Fig. 5 (bifurcation, 1200-s transients): ![](fig5_bifurcation.svg)"
        );
        let _ = writeln!(
            s,
            "- Fig. 5 with the continued limit-cycle branches (stable solid, unstable dashed) over \
             the transients' points: ![](fig5_continued.svg)"
        );
    }
    let _ = writeln!(s, "- Fig. 6 (57 m/s): ![](fig6_57.svg)");
    let _ = writeln!(s, "- Fig. 6 (65 m/s): ![](fig6_65.svg)");
    s
}
