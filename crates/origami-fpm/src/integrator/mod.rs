//! Time integration: the damped explicit central difference of eq. (2), the projection that
//! keeps rigid bars at their length, locks and supports, and the estimate of the critical time step.

pub mod central_difference;
pub mod constraints;
pub mod critical_dt;
pub mod envelope;
pub mod rigid_bars;

pub use central_difference::step;
pub use critical_dt::{critical_dt, CriticalDt};
