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
    for f in &c[..2] {
        assert!((50.0..57.0).contains(&f.speed_m_s), "{}", f.speed_m_s);
        assert!((0.16..0.32).contains(&f.frequency_hz), "{}", f.frequency_hz);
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
/// 5–12 % (paper: "up to 10 %").
#[test]
fn ve_design_raises_flutter_speed() {
    let bridge = runyang();
    let array = design("configs/designs/ve-paper.json")
        .build(&bridge)
        .unwrap();
    assert_eq!(array.len(), 30);
    let total = array.total_mass_ratio();
    assert!((total - 1e-3).abs() < 1e-9, "Σμ = {total}");
    let ratio = flutter_speed(&bridge, &array) / flutter_speed(&bridge, &AbsorberArray::empty());
    assert!((1.05..1.12).contains(&ratio), "ratio {ratio}");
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
