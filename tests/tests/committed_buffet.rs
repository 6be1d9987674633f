//! The committed buffeting results (`results/buffet/40ms/`, README "Turbulent wind") are what
//! `aeroelastic buffet` computes (issue 22): the README's command rerun gives the committed
//! statistics, and they say what the README says.

use e2e::{read_json, repo_json, run, temp_dir};
use serde_json::Value;

fn over(case: &Value, name: &str) -> f64 {
    case["over_realizations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == name)
        .unwrap_or_else(|| panic!("no {name}"))["mean"]
        .as_f64()
        .unwrap()
}

/// The README's 40 m/s command (bare deck, the chart's VE and H optima at 1 %, 8 realizations)
/// reproduces every committed mean to 1e-9 (the runs are seeded and deterministic; the bound
/// leaves room for a different libm only). The README's statements hold: the optima lower
/// σ_u(l/4) by less than 3 % and σ_θ(l/4) by more than 20 %, strokes peak above 2 m (the
/// chart's 1-m limit is a smooth-flow limit), the H devices never yield, and the nonlinear
/// time domain lies below the linear theory (lift saturation) by less than 15 %.
#[test]
fn committed_buffeting_results_reproduce() {
    let out = temp_dir("committed-buffet");
    let o = run(
        "aeroelastic",
        &[
            "buffet",
            "configs/runyang-turbulent.json",
            "--speed",
            "40",
            "--seeds",
            "8",
            "--modes",
            "6",
            "--design",
            "results/chart/ve-1pct-1m/best_design.json",
            "--design",
            "results/chart/h-1pct-1m/best_design.json",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fresh = read_json(&out.join("buffet.json"));
    let committed = repo_json("results/buffet/40ms/buffet.json");
    let cases = |d: &Value| d["speeds"][0]["cases"].as_array().unwrap().clone();
    let (a, b) = (cases(&fresh), cases(&committed));
    assert_eq!(a.len(), 3);
    for (x, y) in a.iter().zip(&b) {
        for (g, h) in x["over_realizations"]
            .as_array()
            .unwrap()
            .iter()
            .zip(y["over_realizations"].as_array().unwrap())
        {
            assert_eq!(g["name"], h["name"]);
            let (p, q) = (g["mean"].as_f64().unwrap(), h["mean"].as_f64().unwrap());
            assert!(
                (p - q).abs() <= 1e-9 * q.abs().max(1e-12),
                "{}: {} fresh {p} vs committed {q}",
                x["configuration"],
                g["name"]
            );
        }
    }
    let bare = &b[0];
    for optimum in &b[1..] {
        let du = 1.0 - over(optimum, "u_quarter_m.std") / over(bare, "u_quarter_m.std");
        let dth =
            1.0 - over(optimum, "theta_quarter_deg.std") / over(bare, "theta_quarter_deg.std");
        assert!((0.0..0.03).contains(&du), "σ_u reduction {du}");
        assert!(dth > 0.2, "σ_θ reduction {dth}");
        assert!(over(optimum, "quarter span.stroke_peak_m") > 2.0);
        let linear = optimum["linear_theory"]["u_quarter_std_m"]
            .as_f64()
            .unwrap();
        let time_domain = over(optimum, "u_quarter_m.std");
        assert!(time_domain < linear && time_domain > 0.85 * linear);
    }
    for cluster in ["quarter span", "three-quarter span", "mid span"] {
        assert_eq!(over(&b[2], &format!("{cluster}.yielded_share")), 0.0);
    }
}
