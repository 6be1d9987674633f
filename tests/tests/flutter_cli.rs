//! `aeroelastic modes` and `aeroelastic flutter` on the bundled Runyang configuration, run as a user
//! would, checked against MODEL.md §4 and §6 and the paper (Fig. 4).

use e2e::{run, stdout_json, temp_dir};

/// MODEL.md §4 sanity values: lowest vertical 0.092 Hz (skew), 0.130 Hz (symmetric); lowest
/// torsional 0.245 Hz (skew), 0.283 Hz (symmetric); within 1 %.
#[test]
fn modes_json_matches_model_sanity_values() {
    let v = stdout_json(&run(
        "aeroelastic",
        &["modes", "configs/runyang.json", "--json"],
    ));
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 16, "2N modes for N = 8");
    let find = |field: &str, sym: &str| {
        modes
            .iter()
            .filter(|m| m["field"] == field && m["symmetry"] == sym)
            .map(|m| m["frequency_hz"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min)
    };
    for (field, sym, hz) in [
        ("vertical", "skew", 0.092),
        ("vertical", "symmetric", 0.130),
        ("torsional", "skew", 0.245),
        ("torsional", "symmetric", 0.283),
    ] {
        let f = find(field, sym);
        assert!(
            (f / hz - 1.0).abs() < 0.01,
            "{field} {sym}: {f} Hz vs {hz} Hz"
        );
    }
}

/// Paper Fig. 4 / MODEL.md §6: two flutter conditions between 50 and 57 m/s, within 3 m/s of
/// each other, at 0.16–0.32 Hz, one symmetric and one skew; the default VE design raises the
/// flutter speed by 5–12 % (paper: "up to 10 %"). The output files are written.
#[test]
fn flutter_uncontrolled_and_ve_design() {
    let out = temp_dir("flutter");
    let v = stdout_json(&run(
        "aeroelastic",
        &[
            "flutter",
            "configs/runyang.json",
            "--design",
            "configs/designs/ve-paper.json",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    ));
    let unc = v["uncontrolled_flutter"].as_array().unwrap();
    let first_two: Vec<_> = unc.iter().take(2).collect();
    assert_eq!(first_two.len(), 2);
    let speeds: Vec<f64> = first_two
        .iter()
        .map(|c| c["speed_m_s"].as_f64().unwrap())
        .collect();
    for (c, &u) in first_two.iter().zip(&speeds) {
        assert!((50.0..57.0).contains(&u), "flutter speed {u}");
        let f = c["frequency_hz"].as_f64().unwrap();
        assert!((0.16..0.32).contains(&f), "flutter frequency {f}");
    }
    assert!((speeds[1] - speeds[0]).abs() < 3.0);
    let mut syms: Vec<&str> = first_two
        .iter()
        .map(|c| c["symmetry"].as_str().unwrap())
        .collect();
    syms.sort();
    assert_eq!(syms, ["skew", "symmetric"]);
    let ratio = v["flutter_speed_ratio"].as_f64().unwrap();
    assert!(
        (1.05..1.12).contains(&ratio),
        "VE raises the flutter speed by {ratio}"
    );
    for f in ["flutter.json", "loci.csv", "loci.svg"] {
        let meta = std::fs::metadata(out.join(f)).unwrap();
        assert!(meta.len() > 100, "{f} written");
    }
    let csv = std::fs::read_to_string(out.join("loci.csv")).unwrap();
    assert!(csv.starts_with(
        "configuration,wind_speed_m_s,mode,frequency_hz,damping_ratio,real_part_rad_s"
    ));
}
