//! Inverse design: from a target surface to the crease program (per-tuck neutral angles of the
//! Y creases) whose unfolded rest shape fits it best.
//!
//! The pieces, in the order data flows: [`target`] (the surface and the distance to it),
//! [`align`] (the best rigid placement of the tuck axis points on it).

pub mod align;
pub mod target;
