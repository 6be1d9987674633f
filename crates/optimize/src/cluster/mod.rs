//! Running on a cluster: Slurm job-array scripts for a batch ([`slurm`]) and the state of
//! study folders, batches and charts read from their files alone ([`status`]).

pub mod slurm;
pub mod status;
