//! Helpers for the end-to-end tests: locate (building if needed) the workspace binaries and run
//! them as a user would, with the repository root as the working directory.

pub mod mutation;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Once;

/// The repository root (parent of this package).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Folder holding the binaries of the profile this test was built with (target/<profile>).
fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/e2e-xxxx → target/<profile>
    exe.parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .to_path_buf()
}

static BUILD: Once = Once::new();

/// Path of a workspace binary (`aeroelastic`, `optimize`), built once per test process with the
/// same profile as the tests so that `cargo test -p e2e` alone works too.
pub fn bin(name: &str) -> PathBuf {
    let dir = bin_dir();
    BUILD.call_once(|| {
        let release = dir.file_name().map(|n| n == "release").unwrap_or(false);
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(repo_root())
            .args(["build", "--quiet", "--bins"]);
        if release {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("run cargo build");
        assert!(status.success(), "cargo build --bins failed");
    });
    let p = dir.join(name);
    assert!(p.exists(), "binary {} not found", p.display());
    p
}

/// Runs a workspace binary from the repository root.
pub fn run(name: &str, args: &[&str]) -> Output {
    Command::new(bin(name))
        .current_dir(repo_root())
        .args(args)
        .output()
        .expect("spawn binary")
}

/// A fresh temporary folder, unique per call.
pub fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, Ordering::SeqCst);
    let d = std::env::temp_dir().join(format!("e2e-{tag}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// Reads a JSON file of the repository.
pub fn repo_json(rel: &str) -> serde_json::Value {
    read_json(&repo_root().join(rel))
}

/// Reads and parses a JSON file (an output of a binary, or a repository file).
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: invalid JSON: {e}", path.display()))
}

/// Standard output parsed as JSON, with a helpful panic message.
pub fn stdout_json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "command failed ({:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// Runs a workspace binary from `dir` (for defaults relative to the current folder).
pub fn run_in(dir: &Path, name: &str, args: &[&str]) -> Output {
    Command::new(bin(name))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("spawn binary")
}

/// The text elements of an SVG file written by the figures (plotters puts each text on its
/// own line between `<text …>` and `</text>`), trimmed, with the XML entities decoded.
pub fn svg_texts(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            let text = body.split("</text>").next()?.trim();
            Some(
                text.replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&quot;", "\"")
                    .replace("&apos;", "'")
                    .replace("&amp;", "&"),
            )
        })
        .collect()
}
