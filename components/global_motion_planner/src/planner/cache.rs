//! [`CachedPlanner`]: remembers every motion an [`ArmPlanner`] planned, so
//! CR-BILP's iterations and the final plan, which share most motions, ask the
//! motion planners (in process or over the bus) for each motion once.
//!
//! Keys hold piece ids, so one cache serves one task.

use crate::error::Result;
use crate::planner::{ArmPlanner, Goal};
use crate::task::PieceId;
use std::collections::HashMap;
use std::sync::Mutex;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, JointVector};

/// Key of a planned motion: arm, start configuration (bit-exact), goal, scene.
type MotionKey = (usize, [u64; 7], u8, PieceId, [u64; 7], Vec<u64>);

/// Remembers every motion an [`ArmPlanner`] planned (same arm, same start
/// configuration bit for bit, same goal, same scene → same trajectory).
pub struct CachedPlanner<'p> {
    inner: &'p dyn ArmPlanner,
    cache: Mutex<HashMap<MotionKey, JointTrajectory>>,
}

impl<'p> CachedPlanner<'p> {
    /// Wraps `inner`.
    pub fn new(inner: &'p dyn ArmPlanner) -> Self {
        Self {
            inner,
            cache: Mutex::new(HashMap::new()),
        }
    }

    /// Motions remembered.
    pub fn len(&self) -> usize {
        self.cache.lock().map_or(0, |c| c.len())
    }

    /// Whether nothing is remembered yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn bits(q: &JointVector) -> [u64; 7] {
    q.map(f64::to_bits)
}

impl ArmPlanner for CachedPlanner<'_> {
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> Result<JointTrajectory> {
        let (kind, piece, target) = match goal {
            Goal::Pick(p) => (0, p.id, [0; 7]),
            Goal::Place(p) => (1, p.id, [0; 7]),
            Goal::Home => (2, 0, [0; 7]),
            Goal::Joints(q) => (3, 0, bits(q)),
        };
        let key = (arm.index, bits(from), kind, piece, target, scene.key());
        if let Some(t) = self.cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(t);
        }
        let t = self.inner.plan(arm, from, goal, scene)?;
        if let Ok(mut c) = self.cache.lock() {
            c.insert(key, t.clone());
        }
        Ok(t)
    }
}
