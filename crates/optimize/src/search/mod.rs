//! The searches over a design space: the solver driver with its phases ([`solver`]), argmin's
//! particle swarm ([`swarm`]) and Nelder–Mead ([`simplex`]), CMA-ES ([`cmaes`]) and the staged
//! search built on it ([`staged`], seeded by [`seed_designs`]), the parallel evaluator with
//! exact early abandonment ([`evaluator`]), progress counting (`progress`) and the caller's [`monitor`].

pub mod cmaes;
pub mod evaluator;
pub mod monitor;
pub(crate) mod progress;
pub mod seed_designs;
pub mod simplex;
pub mod solver;
pub mod staged;
pub mod swarm;
