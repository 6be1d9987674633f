//! The analyses a bridge engineer runs on the model: linear flutter (MODEL.md §6), time
//! simulation and its response measures (§8), and periodic orbits with continuation and
//! Floquet stability.

pub mod buffeting;
pub mod flutter;
pub mod orbits;
pub mod response;
pub mod simulate;
pub(crate) mod step_observers;
