//! The exit code of a failed `optimize` command, from the error's kind: 2 for bad input (a
//! refused document, field or flag, an unreadable file, a foreign or corrupt checkpoint, a
//! folder locked by another run), 130 for Ctrl-C, 1 for a computation that failed.

/// Exit code for `e` (see the module documentation).
pub fn exit_code(e: &anyhow::Error) -> u8 {
    use model::ModelError;
    if let Some(m) = e.downcast_ref::<ModelError>() {
        return match m {
            ModelError::Invalid(_)
            | ModelError::Parse { .. }
            | ModelError::Io { .. }
            | ModelError::Usage(_) => 2,
            ModelError::Interrupted => 130,
            _ => 1,
        };
    }
    if e.downcast_ref::<crate::checkpoint::CheckpointError>()
        .is_some()
        || e.downcast_ref::<crate::folder_lock::LockError>().is_some()
    {
        return 2;
    }
    1
}
