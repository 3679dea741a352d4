//! Time integration: the damped explicit central difference of eq. (2), the projection that
//! keeps rigid bars at their length, locks and supports, the estimate of the critical time
//! step, and the stepper's workspace.

pub mod central_difference;
pub(crate) mod constraints;
pub mod critical_dt;
pub(crate) mod envelope;
pub mod rigid_bars;
pub mod workspace;

pub use central_difference::step;
pub use critical_dt::{critical_dt, CriticalDt};
pub use workspace::Workspace;
