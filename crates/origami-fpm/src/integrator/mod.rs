//! Time integration: the damped explicit central difference of eq. (2), the projection that
//! keeps rigid bars at their length, the implicit method (backward Euler with Newton on a
//! sparse Cholesky factor), locks and supports, the estimate of the critical time
//! step, and the stepper's workspace.

mod backward_euler;
mod bar_factor;
mod central_difference;
mod constraints;
pub mod critical_dt;
mod envelope;
mod rigid_bars;
mod sparse_cholesky;
pub(crate) mod sparse_lu;
pub(crate) mod sparse_system;
mod workspace;

pub use backward_euler::ImplicitStats;
pub use central_difference::step;
pub use critical_dt::{critical_dt, CriticalDt};
pub use rigid_bars::RigidStats;
pub use workspace::Workspace;
