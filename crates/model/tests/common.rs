//! Shared fixtures for the model's integration tests.
#![allow(dead_code)]

use model::{Bridge, BridgeConfig, DesignConfig};
use std::path::{Path, PathBuf};

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

pub fn runyang_config() -> BridgeConfig {
    BridgeConfig::load(&repo("configs/runyang.json")).expect("bundled config is valid")
}

pub fn runyang() -> Bridge {
    Bridge::new(&runyang_config()).unwrap()
}

pub fn design(rel: &str) -> DesignConfig {
    DesignConfig::load(&repo(rel)).expect("bundled design is valid")
}
