//! [`Contact`]: one contact of the last collision pass, copied out of `mjData`.

use super::sys;

/// A contact between two geoms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// First geom id.
    pub geom1: usize,
    /// Second geom id.
    pub geom2: usize,
    /// Signed distance, metres; negative is penetration.
    pub dist: f64,
    /// Contact point (midway between the geoms), world frame, metres.
    pub pos: [f64; 3],
    /// Contact normal, world frame, from geom1 towards geom2.
    pub normal: [f64; 3],
}

impl Contact {
    pub(crate) fn from_raw(c: &sys::mjContact) -> Self {
        Contact {
            geom1: usize::try_from(c.geom1).unwrap_or(usize::MAX),
            geom2: usize::try_from(c.geom2).unwrap_or(usize::MAX),
            dist: c.dist,
            pos: c.pos,
            normal: [c.frame[0], c.frame[1], c.frame[2]],
        }
    }
}
