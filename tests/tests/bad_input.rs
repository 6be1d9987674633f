//! Bad input never panics: each case exits with code 2 and a one-line message naming the
//! field, the value, the unit and the valid range (issue: model/flutter, item 6).

use e2e::{repo_json, run, temp_dir};
use serde_json::{json, Value};
use std::path::Path;

/// Writes `doc` (or raw text) to a file and returns its path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn mutate(f: impl FnOnce(&mut Value)) -> String {
    let mut v = repo_json("configs/runyang.json");
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

/// Runs `aeroelastic` and checks exit code 2, one line on stderr, and every expected fragment.
fn refused(args: &[&str], fragments: &[&str]) {
    let out = run("aeroelastic", args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line expected: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    for f in fragments {
        assert!(err.contains(f), "missing {f:?} in: {err}");
    }
}

#[test]
fn negative_and_zero_mass() {
    let d = temp_dir("mass");
    for (name, v) in [("neg.json", -5.0), ("zero.json", 0.0)] {
        let cfg = write(
            &d,
            name,
            &mutate(|c| c["deck"]["mass_per_length_kg_m"] = json!(v)),
        );
        refused(
            &["modes", &cfg],
            &[
                "deck.mass_per_length_kg_m",
                &format!("= {v}"),
                "[kg/m]",
                "valid range 1 ≤ x ≤ 1e6",
            ],
        );
    }
}

#[test]
fn nan_literal_where_a_number_belongs() {
    let d = temp_dir("nan");
    let text = mutate(|_| {}).replace("\"span_m\": 1490.0", "\"span_m\": NaN");
    assert!(text.contains("NaN"));
    let cfg = write(&d, "nan.json", &text);
    refused(
        &["modes", &cfg],
        &["deck.span_m", "NaN", "[m]", "valid range"],
    );
}

#[test]
fn string_where_a_number_belongs() {
    let d = temp_dir("string");
    let cfg = write(
        &d,
        "s.json",
        &mutate(|c| c["deck"]["width_m"] = json!("wide")),
    );
    refused(
        &["modes", &cfg],
        &["deck.width_m", "wide", "[m]", "valid range"],
    );
}

#[test]
fn zero_span() {
    let d = temp_dir("span");
    let cfg = write(
        &d,
        "span.json",
        &mutate(|c| c["deck"]["span_m"] = json!(0.0)),
    );
    refused(
        &["flutter", &cfg],
        &["deck.span_m", "= 0", "[m]", "valid range 10 ≤ x ≤ 10000"],
    );
}

#[test]
fn missing_field() {
    let d = temp_dir("missing");
    let cfg = write(
        &d,
        "m.json",
        &mutate(|c| {
            c["cables"]
                .as_object_mut()
                .unwrap()
                .remove("horizontal_tension_n");
        }),
    );
    refused(
        &["modes", &cfg],
        &[
            "cables.horizontal_tension_n",
            "missing",
            "[N]",
            "valid range",
        ],
    );
}

#[test]
fn unknown_field() {
    let d = temp_dir("unknown");
    let cfg = write(
        &d,
        "u.json",
        &mutate(|c| c["deck"]["colour"] = json!("red")),
    );
    refused(
        &["modes", &cfg],
        &["deck.colour", "unknown field", "span_m"],
    );
}

#[test]
fn device_outside_the_span() {
    let d = temp_dir("device");
    let mut design = repo_json("configs/designs/ve-paper.json");
    design["clusters"][0]["centre_m"] = json!(1480.0);
    let path = write(&d, "design.json", &design.to_string());
    refused(
        &[
            "flutter",
            "configs/runyang.json",
            "--design",
            &path,
            "--out",
            d.to_str().unwrap(),
        ],
        &[
            "clusters[0].centre_m",
            "= 1480",
            "[m]",
            "inside the span 0 < x < 1490 m",
        ],
    );
}

#[test]
fn zero_modes() {
    refused(
        &["modes", "configs/runyang.json", "--modes", "0"],
        &["--modes", "= 0", "valid range integer 1 ≤ n ≤ 40"],
    );
}

#[test]
fn from_above_to() {
    refused(
        &[
            "flutter",
            "configs/runyang.json",
            "--from",
            "60",
            "--to",
            "40",
        ],
        &["--to", "= 40", "[m/s]", "valid range --from (60) < x"],
    );
}

#[test]
fn missing_file_is_an_input_error() {
    refused(
        &["modes", "configs/does-not-exist.json"],
        &["does-not-exist.json", "cannot read"],
    );
}
