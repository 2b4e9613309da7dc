//! Cells for unit tests: the committed one, and one with a post in the way.

use std::path::Path;
use std::sync::OnceLock;
use tma_cell::config::BoxObstacle;
use tma_cell::{Cell, Environment, Frame, JointVector};

/// The committed cell (`models/`), loaded once per test binary.
pub fn cell() -> &'static Cell {
    static CELL: OnceLock<Cell> = OnceLock::new();
    CELL.get_or_init(|| {
        match Cell::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")) {
            Ok(c) => c,
            Err(e) => panic!("committed cell does not load: {e}"),
        }
    })
}

/// The committed cell with a 6 cm square post from the table to 0.8 m high,
/// right in front of the left arm (x = −0.05, y = 0).
pub fn cell_with_post() -> &'static Cell {
    static CELL: OnceLock<Cell> = OnceLock::new();
    CELL.get_or_init(|| {
        let mut c = cell().clone();
        c.config.fixtures.push(BoxObstacle {
            name: "post".into(),
            pose: Frame::from_xyz_rpy([-0.05, 0.0, 0.4], [0.0; 3]),
            half: nalgebra::Vector3::new(0.03, 0.03, 0.4),
        });
        c.environment = Environment::new(&c.config);
        c
    })
}

/// Joint 1 sweeping the left arm from one side of the post to the other: both
/// ends are clear of it, the straight joint line between them is not.
pub const SWEEP: (JointVector, JointVector) = (
    [-0.9, 0.6, 0.0, -1.2, 0.0, 1.2, 0.0],
    [0.9, 0.6, 0.0, -1.2, 0.0, 1.2, 0.0],
);

/// [`SWEEP`], after checking that its ends are `clear` (a checker's
/// `|q| k.clearance(q).is_ok()`).
pub fn sweep(clear: impl Fn(&JointVector) -> bool) -> (JointVector, JointVector) {
    let (a, b) = SWEEP;
    assert!(clear(&a) && clear(&b), "sweep ends clear");
    (a, b)
}
