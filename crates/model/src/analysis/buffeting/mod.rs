//! Buffeting: the bridge in turbulent wind (MODEL.md §9). Time-domain runs of the nonlinear
//! model in seeded realizations of the wind field ([`run_realizations`]), their response
//! statistics ([`statistics`]) and spectra ([`welch`](mod@welch)), the mean ± std over realizations
//! ([`Aggregate`]), and the frequency-domain solution of the linearized bridge
//! ([`frequency_domain`]) that checks them.

pub mod frequency_domain;
pub mod statistics;
pub mod welch;

use crate::absorber::AbsorberArray;
use crate::bridge::Bridge;
use crate::config::SimulationSettings;
use crate::error::{invalid, Result};
use crate::simulate::{SimulationSummary, Simulator};
use rayon::prelude::*;
use serde::Serialize;
use statistics::{DeckProbe, RunStatistics};
use welch::{segment_for, welch, Spectrum};

/// One realization's run.
#[derive(Debug, Clone)]
pub struct Realization {
    /// Index k (seed = turbulence.seed + k).
    pub index: u64,
    pub summary: SimulationSummary,
    /// Statistics from the statistics start; `None` if the run diverged.
    pub statistics: Option<RunStatistics>,
    /// Welch PSD of u(l/4) (m²/Hz) and θ(l/4) (deg²/Hz) over the statistics window.
    pub spectra: Option<[Spectrum; 2]>,
    /// u(l/4) (m) and θ(l/4) (deg) at the samples t_n = (n + 1)·interval (the first
    /// realization only, for history.csv).
    pub history: Option<(f64, Vec<f64>, Vec<f64>)>,
}

/// Mean ± standard deviation of a scalar over realizations (the sample std, n − 1; 0 for one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    pub name: String,
    pub mean: f64,
    pub std: f64,
    pub realizations: usize,
}

/// Runs `realizations` seeded realizations of the bridge's turbulent wind at `speed_m_s` in
/// parallel (each is deterministic, so the result does not depend on the thread count).
pub fn run_realizations(
    bridge: &Bridge,
    array: &AbsorberArray,
    settings: &SimulationSettings,
    speed_m_s: f64,
    realizations: u64,
) -> Result<Vec<Realization>> {
    let Some(turbulence) = &bridge.turbulence else {
        return Err(invalid(
            "turbulence",
            "absent or zero intensities",
            "-",
            "a turbulence section with along_intensity or vertical_intensity > 0",
        ));
    };
    let start_s = turbulence.statistics_start_s;
    let layout = crate::assembly::AeroelasticSystem::new(bridge, array, 0.0).layout;
    (0..realizations)
        .into_par_iter()
        .map(|k| {
            let simulator = Simulator::new(bridge, array, settings)?
                .with_realization(k)
                .recording_states();
            let result = simulator.run(speed_m_s, false, None)?;
            let states = result.states.as_ref().filter(|_| !result.summary.diverged);
            let statistics =
                states.map(|s| RunStatistics::of(s, layout, array, &bridge.scales, start_s));
            let probe = DeckProbe::new(layout, 0.25);
            let quarter = states.map(|s| {
                let (u, th): (Vec<f64>, Vec<f64>) = (0..s.len())
                    .map(|n| {
                        let (u, th) = probe.read(s.row(n));
                        (bridge.scales.metres(u), th.to_degrees())
                    })
                    .unzip();
                (s.interval_s, u, th)
            });
            let spectra = quarter.as_ref().map(|(dt, u, th)| {
                let first = ((start_s / dt).ceil() as usize)
                    .saturating_sub(1)
                    .min(u.len());
                let segment = segment_for(u.len() - first);
                [
                    welch(&u[first..], *dt, segment),
                    welch(&th[first..], *dt, segment),
                ]
            });
            Ok(Realization {
                index: k,
                summary: result.summary,
                statistics,
                spectra,
                history: if k == 0 { quarter } else { None },
            })
        })
        .collect()
}

/// Mean ± std of every statistic over the realizations that did not diverge.
pub fn aggregate(realizations: &[Realization]) -> Vec<Aggregate> {
    let runs: Vec<Vec<(String, f64)>> = realizations
        .iter()
        .filter_map(|r| r.statistics.as_ref().map(|s| s.scalars()))
        .collect();
    let Some(first) = runs.first() else {
        return Vec::new();
    };
    (0..first.len())
        .map(|i| {
            let values: Vec<f64> = runs.iter().map(|r| r[i].1).collect();
            let n = values.len() as f64;
            let mean = values.iter().sum::<f64>() / n;
            let var = if values.len() > 1 {
                values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
            } else {
                0.0
            };
            Aggregate {
                name: first[i].0.clone(),
                mean,
                std: var.sqrt(),
                realizations: values.len(),
            }
        })
        .collect()
}

/// The aggregate of the statistic `name` (e.g. `u_quarter_m.std`), if present.
pub fn named<'a>(over: &'a [Aggregate], name: &str) -> Option<&'a Aggregate> {
    over.iter().find(|g| g.name == name)
}

/// The mean of the realizations' spectra (component 0: u, 1: θ), bin by bin.
pub fn mean_spectrum(realizations: &[Realization], component: usize) -> Spectrum {
    let spectra: Vec<&Spectrum> = realizations
        .iter()
        .filter_map(|r| r.spectra.as_ref().map(|s| &s[component]))
        .collect();
    let Some(first) = spectra.first() else {
        return Spectrum::default();
    };
    let mut density = vec![0.0; first.density.len()];
    for s in &spectra {
        for (d, v) in density.iter_mut().zip(&s.density) {
            *d += v / spectra.len() as f64;
        }
    }
    Spectrum {
        frequency_hz: first.frequency_hz.clone(),
        density,
    }
}
