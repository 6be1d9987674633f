//! What survives a killed process: digest-checked JSON checkpoints written atomically
//! ([`checkpoint`]) and the lock that keeps two runs out of one study folder (`folder_lock`).

pub mod checkpoint;
pub(crate) mod folder_lock;
