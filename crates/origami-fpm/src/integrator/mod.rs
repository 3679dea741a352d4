//! Time integration: the damped explicit central difference of eq. (2), and the estimate of
//! its critical time step.

pub mod central_difference;
pub mod critical_dt;

pub use central_difference::step;
pub use critical_dt::{critical_dt, CriticalDt};
