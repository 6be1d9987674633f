//! Linear flutter analysis of the Runyang model (MODEL.md §4–§6) and of the paper's VE design
//! (§7), at the library level.

mod common;
use common::*;
use model::absorber::AbsorberArray;
use model::config::CoefficientSource;
use model::flutter::{speed_grid, FlutterAnalysis};
use model::galerkin::Field;
use model::modes::{natural_modes, Symmetry};
use model::Bridge;

fn flutter_speed(bridge: &Bridge, array: &AbsorberArray) -> f64 {
    FlutterAnalysis::new(bridge, array)
        .lowest_flutter_speed(0.0, 80.0, 2.0)
        .unwrap()
        .expect("flutters below 80 m/s")
}

/// MODEL.md §4: only odd (symmetric) modes feel the cable stretching. Multiplying the cable
/// axial stiffness E_c A_c by 10 leaves every skew frequency unchanged (to 1e-12) and raises
/// the symmetric vertical ones.
#[test]
fn cable_stretching_vanishes_on_skew_modes() {
    let base = runyang();
    let mut cfg = runyang_config();
    cfg.cables.youngs_modulus_pa *= 10.0;
    let stiff = Bridge::new(&cfg).unwrap();
    let (a, b) = (natural_modes(&base), natural_modes(&stiff));
    let key = |m: &model::modes::NaturalMode| (m.field as u8, m.symmetry as u8, m.order);
    for m in &a {
        let twin = b.iter().find(|x| key(x) == key(m)).unwrap();
        if m.symmetry == Symmetry::Skew {
            assert!((twin.omega / m.omega - 1.0).abs() < 1e-12, "{m:?}");
            assert!(m.wavenumber % 2 == 0);
        } else if m.field == Field::Vertical && m.order == 1 {
            assert!(twin.omega > m.omega * 1.001, "symmetric vertical stiffens");
        }
    }
    for (j, aj) in base.galerkin.cable.iter().enumerate() {
        if (j + 1) % 2 == 0 {
            assert_eq!(*aj, 0.0);
        }
    }
}

/// Galerkin convergence (MODEL.md §4): the flutter speed changes by less than 0.2 % from
/// N = 8 to N = 12 per field.
#[test]
fn flutter_speed_converges_with_modes() {
    let mut cfg = runyang_config();
    let mut speeds = Vec::new();
    for n in [8, 12] {
        cfg.analysis.modes_per_field = n;
        speeds.push(flutter_speed(
            &Bridge::new(&cfg).unwrap(),
            &AbsorberArray::empty(),
        ));
    }
    let change = (speeds[1] / speeds[0] - 1.0).abs();
    assert!(
        change < 0.002,
        "N=8: {} m/s, N=12: {} m/s",
        speeds[0],
        speeds[1]
    );
}

/// MODEL.md §6: two flutter conditions near 53–54 m/s about 1 m/s apart, one symmetric, one
/// skew, at 0.16–0.32 Hz (paper: 52 m/s on the skew mode, the symmetric one slightly above).
#[test]
fn uncontrolled_flutter_conditions() {
    let bridge = runyang();
    let none = AbsorberArray::empty();
    let report = FlutterAnalysis::new(&bridge, &none)
        .analyse(&speed_grid(0.0, 80.0, 0.5))
        .unwrap();
    let c = &report.conditions;
    assert!(c.len() >= 2);
    // Independent reference: the Python peer's linear analysis (benches/peer/reference.json,
    // numpy eigenvalues of its own §6 matrix, bisected to 1e-6 m/s) at N = 8: 53.2132092 m/s,
    // 0.2592038 Hz, symmetric; 54.1465916 m/s, 0.2120331 Hz, skew. Speeds to the search's
    // 0.01 m/s; frequencies to 5e-5 (read at the end of the 0.01 m/s bracket, not at the
    // interpolated crossing: benches/peer/README.md).
    let reference = [(53.2132092, 0.2592038), (54.1465916, 0.2120331)];
    for (f, (u, hz)) in c[..2].iter().zip(reference) {
        assert!(
            (f.speed_m_s - u).abs() <= 0.01,
            "{} vs {u} m/s",
            f.speed_m_s
        );
        assert!(
            (f.frequency_hz / hz - 1.0).abs() <= 5e-5,
            "{} vs {hz} Hz",
            f.frequency_hz
        );
    }
    assert!(c[1].speed_m_s - c[0].speed_m_s < 3.0);
    assert_ne!(c[0].symmetry, c[1].symmetry);
    // The fast search agrees with the loci-based analysis to the 0.01 m/s tolerance.
    let fast = flutter_speed(&bridge, &none);
    assert!(
        (fast - c[0].speed_m_s).abs() < 0.011,
        "{fast} vs {}",
        c[0].speed_m_s
    );
}

/// MODEL.md §5 sign convention: with the b/4 term flipped the torsional aerodynamic damping is
/// negative and the model flutters in torsion below 15 m/s (MODEL.md: about 8.5 m/s).
#[test]
fn flipped_pitch_rate_sign_gives_low_torsional_flutter() {
    let mut cfg = runyang_config();
    cfg.aerodynamics.pitch_rate_lever_arm = -0.25;
    let bridge = Bridge::new(&cfg).unwrap();
    let none = AbsorberArray::empty();
    let report = FlutterAnalysis::new(&bridge, &none)
        .analyse(&speed_grid(0.0, 20.0, 0.5))
        .unwrap();
    let first = report.conditions.first().expect("flutters below 20 m/s");
    assert!(first.speed_m_s < 15.0, "{}", first.speed_m_s);
    assert_eq!(first.dominant_field, Field::Torsional);
}

/// MODEL.md §7: the default VE array (0.1 % of the deck mass) raises the flutter speed by
/// about 8 % (paper: "up to 10 %"); independent reference (the Python peer's linear analysis,
/// benches/peer/reference.json, N = 8): 57.521762 / 53.213209 m/s = 1.080964, to the two
/// searches' 0.01 m/s.
#[test]
fn ve_design_raises_flutter_speed() {
    let bridge = runyang();
    let array = design("configs/designs/ve-paper.json")
        .build(&bridge)
        .unwrap();
    assert_eq!(array.len(), 30);
    let total = array.total_mass_ratio();
    assert!((total - 1e-3).abs() < 1e-9, "Σμ = {total}");
    let (with, without) = (
        flutter_speed(&bridge, &array),
        flutter_speed(&bridge, &AbsorberArray::empty()),
    );
    assert!((with - 57.521762).abs() <= 0.01, "{with} m/s");
    let ratio = with / without;
    assert!((ratio - 1.080964).abs() < 4e-4, "ratio {ratio}");
}

/// A coefficient table sampled from the Runyang polynomials (MODEL.md §5) is fitted back and
/// gives the same flutter speed within 0.02 m/s.
#[test]
fn coefficient_table_reproduces_polynomial_model() {
    let mut cfg = runyang_config();
    let CoefficientSource::Polynomial { drag, lift, moment } =
        cfg.aerodynamics.coefficients.clone()
    else {
        panic!("bundled config uses polynomials");
    };
    let eval = |c: &[f64], a: f64| c.iter().rev().fold(0.0, |acc, k| acc * a + k);
    let angles: Vec<f64> = (-40..=40).map(|i| i as f64 * 0.5).collect();
    let rad = |d: f64| d.to_radians();
    cfg.aerodynamics.coefficients = CoefficientSource::Table {
        drag: angles.iter().map(|&d| eval(&drag, rad(d))).collect(),
        lift: angles.iter().map(|&d| eval(&lift, rad(d))).collect(),
        moment: angles.iter().map(|&d| eval(&moment, rad(d))).collect(),
        angle_deg: angles.clone(),
        degree: model::config::FitDegrees {
            drag: 4,
            lift: 5,
            moment: 5,
        },
    };
    let fitted = Bridge::new(&cfg).unwrap();
    let fits = fitted.fits.as_ref().unwrap();
    assert!(fits.lift.rms_residual < 1e-10);
    let none = AbsorberArray::empty();
    let a = flutter_speed(&fitted, &none);
    let b = flutter_speed(&runyang(), &none);
    assert!((a - b).abs() < 0.02, "{a} vs {b}");
}

/// The values-only QR iteration of the flutter-speed search converges on the aeroelastic
/// matrix of the VE array at every speed of the 0–80 m/s locus (30 identical devices per
/// frequency: clustered eigenvalues) and gives the Schur route's largest real part to 1e-9
/// of the spectral radius.
#[test]
fn values_only_qr_matches_schur_on_the_aeroelastic_matrix() {
    use model::eigen::SchurFactors;
    use model::linear::LinearSystem;
    let bridge = runyang();
    for rel in ["configs/designs/ve-paper.json", ""] {
        let array = if rel.is_empty() {
            AbsorberArray::empty()
        } else {
            design(rel).build(&bridge).unwrap()
        };
        let system = LinearSystem::new(&bridge, &array);
        for u in speed_grid(0.0, 80.0, 0.5) {
            let a = system.matrix(bridge.scales.speed(u));
            let fast = model::hqr::eigenvalues_only(a.clone())
                .unwrap_or_else(|| panic!("{rel}: no convergence at {u} m/s"));
            let slow: Vec<_> = SchurFactors::new(a).unwrap().eigenvalues();
            let radius = slow.iter().map(|(l, _)| l.norm()).fold(0.0, f64::max);
            let max_fast = fast.iter().map(|l| l.re).fold(f64::MIN, f64::max);
            let max_slow = slow.iter().map(|(l, _)| l.re).fold(f64::MIN, f64::max);
            assert_eq!(fast.len(), slow.len());
            assert!(
                (max_fast - max_slow).abs() <= 1e-9 * radius,
                "{rel} at {u} m/s: {max_fast} vs {max_slow}"
            );
        }
    }
}

/// N = 6, as in the optimization study that produced the window design.
fn runyang_n6() -> Bridge {
    let mut cfg = runyang_config();
    cfg.analysis.modes_per_field = 6;
    Bridge::new(&cfg).unwrap()
}

/// Issue 8, item 1: `configs/designs/ve-0.3pct-flutter-window.json` (the 0.3 % flutter optimum
/// that the 2 m/s coarse scan of the baseline search rated 62.92 m/s) is unstable from 60.15
/// to 61.08 m/s, strictly between the samples 60 and 62 m/s of the study's grid (20..100 by
/// 2 m/s), where σ_max < 0. The search returns the first crossing for that grid and for ten
/// shifted grids, and `analyse` reports both windows, its flutter speed agreeing with the
/// search. Reference: the sign of σ_max sampled at 60.1/60.2 and 61.0/61.1 m/s.
#[test]
fn flutter_window_narrower_than_the_step_is_found() {
    let bridge = runyang_n6();
    let array = design("configs/designs/ve-0.3pct-flutter-window.json")
        .build(&bridge)
        .unwrap();
    let fa = FlutterAnalysis::new(&bridge, &array);
    let sigma = |u: f64| fa.max_growth_rate(u).unwrap();
    // The old failure mode: both coarse samples around the window are stable.
    assert!(sigma(60.0) < 0.0 && sigma(62.0) < 0.0);
    assert!(
        sigma(60.1) < 0.0 && sigma(60.2) > 0.0,
        "onset in 60.1..60.2"
    );
    assert!(
        sigma(61.0) > 0.0 && sigma(61.1) < 0.0,
        "restabilization in 61.0..61.1"
    );
    let found = fa.lowest_flutter_speed(20.0, 100.0, 2.0).unwrap().unwrap();
    assert!((60.1..60.2).contains(&found), "{found}");
    for i in 0..10 {
        let from = 20.0 + 0.2 * i as f64;
        let shifted = fa.lowest_flutter_speed(from, 100.0, 2.0).unwrap().unwrap();
        assert!(
            (shifted - found).abs() < 0.011,
            "from {from}: {shifted} vs {found}"
        );
    }
    let report = fa.analyse(&speed_grid(0.0, 80.0, 0.5)).unwrap();
    let w = &report.windows;
    assert_eq!(w.len(), 2, "{w:?}");
    assert!((w[0].onset_m_s - found).abs() < 0.011);
    let back = w[0].restabilization_m_s.unwrap();
    assert!((61.0..61.1).contains(&back), "{back}");
    assert!(w[0].modes.contains(&"torsional-skew-1".to_string()));
    assert!(w[1].onset_m_s > 62.0 && w[1].restabilization_m_s.is_none());
    assert_eq!(report.flutter_speed(), Some(w[0].onset_m_s));
    assert!((report.conditions[0].speed_m_s - found).abs() < 0.02);
    assert!(report
        .restabilizations_m_s
        .iter()
        .any(|&r| (r - back).abs() < 0.02));
}

/// The flutter speeds of the bundled cases (N = 8) are those of the previous implementation
/// (bisection on the tracked modes, commit 01d5131) within 0.01 m/s: 53.2132 m/s (symmetric)
/// and 54.1466 m/s (skew) uncontrolled, 57.5218 m/s with `ve-paper.json`; the search (2 m/s
/// coarse step), the windows and the first condition of `analyse` agree.
#[test]
fn bundled_flutter_speeds_are_unchanged_and_consistent() {
    let bridge = runyang();
    let paper = design("configs/designs/ve-paper.json")
        .build(&bridge)
        .unwrap();
    let none = AbsorberArray::empty();
    for (array, first, second) in [(&none, 53.2132, 54.1466), (&paper, 57.5218, 58.5432)] {
        let fa = FlutterAnalysis::new(&bridge, array);
        let fast = fa.lowest_flutter_speed(0.0, 80.0, 2.0).unwrap().unwrap();
        let report = fa.analyse(&speed_grid(0.0, 80.0, 0.5)).unwrap();
        let c = &report.conditions;
        assert!((fast - first).abs() < 0.01, "{fast} vs {first}");
        assert!((c[0].speed_m_s - first).abs() < 0.01, "{}", c[0].speed_m_s);
        assert!((c[1].speed_m_s - second).abs() < 0.01, "{}", c[1].speed_m_s);
        let unstable_from = report.flutter_speed().unwrap();
        assert!((unstable_from - fast).abs() < 0.011);
        assert_eq!(report.windows.len(), 1);
        assert!(report.windows[0].restabilization_m_s.is_none());
    }
}

/// Issue 9, "Locus": eigenvectors only where needed give the loci and conditions of the
/// reference route (eigenvectors at every speed, MAC at every step) for `ve-paper.json`:
/// the same conditions (mode, speed to 0.01 m/s), the same deck-mode tracks (labels in order,
/// values to 1e-9, field and symmetry, deck share to 0.02) and the same windows. Absorber
/// tracks may differ: the reference splits the nearly degenerate modes of identical devices
/// into fragments wherever their arbitrary shapes give MAC < 0.1.
#[test]
fn sparse_eigenvectors_reproduce_the_reference_route() {
    use model::flutter::Eigenvectors;
    let bridge = runyang();
    let array = design("configs/designs/ve-paper.json")
        .build(&bridge)
        .unwrap();
    let fa = FlutterAnalysis::new(&bridge, &array);
    let grid = speed_grid(0.0, 80.0, 0.5);
    let full = fa.analyse_with(&grid, Eigenvectors::EverySpeed).unwrap();
    let fast = fa.analyse_with(&grid, Eigenvectors::WhereNeeded).unwrap();
    assert_eq!(full.conditions.len(), fast.conditions.len());
    for (a, b) in full.conditions.iter().zip(&fast.conditions) {
        assert_eq!(a.mode, b.mode);
        assert!((a.speed_m_s - b.speed_m_s).abs() < 0.01);
        assert_eq!(
            (a.symmetry, a.dominant_field),
            (b.symmetry, b.dominant_field)
        );
    }
    let deck = |r: &model::flutter::FlutterReport| -> Vec<model::flutter::Track> {
        let keep = |l: &str| l.starts_with("vertical") || l.starts_with("torsional");
        r.tracks
            .iter()
            .filter(|t| keep(&t.label))
            .cloned()
            .collect()
    };
    let (da, db) = (deck(&full), deck(&fast));
    assert_eq!(da.len(), 16);
    assert_eq!(
        da.iter().map(|t| &t.label).collect::<Vec<_>>(),
        db.iter().map(|t| &t.label).collect::<Vec<_>>()
    );
    let mut worst_share: f64 = 0.0;
    for (ta, tb) in da.iter().zip(&db) {
        assert_eq!(ta.points.len(), tb.points.len(), "{}", ta.label);
        for (p, q) in ta.points.iter().zip(&tb.points) {
            assert_eq!(p.speed_m_s, q.speed_m_s);
            assert!((p.frequency_hz - q.frequency_hz).abs() <= 1e-9 * p.frequency_hz.abs());
            assert!((p.real_part_rad_s - q.real_part_rad_s).abs() <= 1e-9);
            if p.deck_share >= 0.01 {
                assert_eq!((p.field, p.symmetry), (q.field, q.symmetry), "{}", ta.label);
            }
            worst_share = worst_share.max((p.deck_share - q.deck_share).abs());
        }
    }
    assert!(worst_share < 0.02, "deck share off by {worst_share}");
    assert!(fast
        .tracks
        .iter()
        .all(|t| t.points.iter().all(|p| p.deck_share.is_finite())));
    assert_eq!(full.windows.len(), fast.windows.len());
    for (a, b) in full.windows.iter().zip(&fast.windows) {
        assert!((a.onset_m_s - b.onset_m_s).abs() < 1e-6);
        match (a.restabilization_m_s, b.restabilization_m_s) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-6),
            (x, y) => assert_eq!(x, y),
        }
        assert_eq!(a.modes, b.modes);
    }
}
