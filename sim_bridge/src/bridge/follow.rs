//! What the bridge keeps to follow tasks (the model rebuilt for a task with
//! other pieces: `core`'s `rebuild` module), apart from the bridge so both
//! name it without an import cycle.

use crate::bridge::task::TaskPieces;

/// Simulated time the arms must have been idle before a task that came while
/// they were busy rebuilds the model, s (more than `tma run`'s settle time).
pub const REBUILD_SETTLE_S: f64 = 1.0;
/// Joint speed below which an arm is at rest, rad/s (m/s for fingers' arms).
pub const REST_SPEED: f64 = 0.01;

/// What the bridge keeps to follow tasks.
pub struct Follow {
    pub(crate) cell: tma_cell::Cell,
    /// The latest task not yet applied, and whether it came while busy.
    pub(crate) pending: Option<(TaskPieces, bool)>,
    /// Since when (simulated s) the arms are idle, while a task is pending.
    pub(crate) idle_since: Option<f64>,
    /// Why the bridge is not ready while a task waits: `mismatch`'s words.
    pub(crate) waiting: Option<String>,
}

impl Follow {
    /// Following tasks on `cell`, nothing pending.
    pub fn new(cell: tma_cell::Cell) -> Follow {
        Follow {
            cell,
            pending: None,
            idle_since: None,
            waiting: None,
        }
    }
}
