//! Helpers shared by the contact module's unit tests.

use nalgebra::Vector3;

/// A deterministic stream of numbers in [−1, 1) (a 64-bit LCG).
pub(crate) struct Lcg(pub(crate) u64);

impl Lcg {
    /// The next number.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    /// A point with coordinates in [−scale, scale).
    pub(crate) fn point(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * scale
    }
    /// A [start, end] pair moving by up to `motion` per axis.
    pub(crate) fn path(&mut self, motion: f64) -> [Vector3<f64>; 2] {
        let x0 = self.point(1.0);
        [x0, x0 + self.point(motion)]
    }
}
