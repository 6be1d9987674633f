//! Output files: atomic writes (temporary file, fsync, rename) so that an interrupted run
//! never leaves a half-written result, and an up-front check that the output folder is
//! writable before any work starts.
//!
//! The documents a user writes, read and checked here: [`config`] (the bridge), [`design`]
//! (an absorber array), the JSON reader with its one-line messages ([`json`]), the field
//! ranges ([`fields`]) and which document a file is ([`document_kind`]).

pub mod config;
pub mod design;
pub mod document_kind;
pub mod fields;
pub mod json;
pub mod plausibility;
pub mod turbulence_config;

use crate::error::{ModelError, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Creates `dir` if needed and proves it writable by creating and removing a probe file.
pub fn prepare_output_dir(dir: &Path) -> Result<()> {
    let err = |m: String| ModelError::Io {
        path: dir.display().to_string(),
        message: m,
    };
    // A file where the folder (or one of its parents) should be: say which, in plain words.
    if let Some(file) = dir.ancestors().find(|a| a.is_file()) {
        return Err(err(if file == dir {
            "this is a file, not a folder: choose another output folder (--out)".into()
        } else {
            format!(
                "{} is a file, not a folder: choose another output folder (--out)",
                file.display()
            )
        }));
    }
    fs::create_dir_all(dir).map_err(|e| {
        err(format!(
            "cannot create the output folder: {}",
            crate::error::io_reason(&e)
        ))
    })?;
    let probe = dir.join(format!(".write-probe-{}", std::process::id()));
    fs::write(&probe, b"probe").map_err(|e| {
        err(format!(
            "the output folder is not writable: {}",
            crate::error::io_reason(&e)
        ))
    })?;
    let _ = fs::remove_file(&probe);
    Ok(())
}

/// Writes `bytes` to `path` atomically: a sibling temporary file is written and fsynced, then
/// renamed over `path` (and the folder fsynced), so readers see the old or the new file whole.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, bytes, || {})
}

/// [`write_atomic`] with a hook run after the temporary file is synced and before the rename.
pub fn write_atomic_with(path: &Path, bytes: &[u8], before_rename: impl FnOnce()) -> Result<()> {
    let err = |m: String| ModelError::Io {
        path: path.display().to_string(),
        message: m,
    };
    let tmp = temporary_path(path);
    {
        let mut f = fs::File::create(&tmp).map_err(|e| err(format!("cannot create: {e}")))?;
        f.write_all(bytes)
            .map_err(|e| err(format!("cannot write: {e}")))?;
        f.sync_all().map_err(|e| err(format!("cannot sync: {e}")))?;
    }
    before_rename();
    fs::rename(&tmp, path).map_err(|e| err(format!("cannot rename into place: {e}")))?;
    if let Some(parent) = path.parent() {
        if let Ok(d) = fs::File::open(if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            parent
        }) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Serializes `value` as pretty JSON and writes it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    write_json_with(path, value, || {})
}

/// [`write_json`] with a hook run after the temporary file is synced and before the rename.
pub fn write_json_with<T: serde::Serialize>(
    path: &Path,
    value: &T,
    before_rename: impl FnOnce(),
) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| ModelError::Io {
        path: path.display().to_string(),
        message: format!("cannot serialize: {e}"),
    })?;
    text.push('\n');
    write_atomic_with(path, text.as_bytes(), before_rename)
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// A small CSV builder: a header and rows of already-formatted cells.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// A table with the given column names.
    pub fn new(header: &[&str]) -> Csv {
        let mut text = header.join(",");
        text.push('\n');
        Csv { text }
    }
    /// Appends a row.
    pub fn row(&mut self, cells: &[String]) {
        self.text.push_str(&cells.join(","));
        self.text.push('\n');
    }
    /// Writes the table atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.text.as_bytes())
    }
    /// The CSV text.
    pub fn as_str(&self) -> &str {
        &self.text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_file() {
        let dir = std::env::temp_dir().join(format!("model-io-{}", std::process::id()));
        prepare_output_dir(&dir).unwrap();
        let p = dir.join("a.json");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "second");
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        let _ = fs::remove_dir_all(&dir);
    }
}
