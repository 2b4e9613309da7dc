//! How MuJoCo's `CELL_STATE` is judged: arm–arm contact episodes and which
//! pieces lie at their place pose. `tma run` ([`crate::run_cmd_watch::Watch`],
//! on the bus) and `tma experiment --mujoco`
//! ([`crate::experiment_mujoco`], in process) both judge with [`CellJudge`],
//! so a run and an experiment row count contacts and placements alike.

use crate::run_cmd_report::ContactEpisode;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_lcmtypes::tma::{CellState, Contact};

/// A piece counts as placed within this distance of its place pose, m.
pub const PLACE_TOLERANCE_M: f64 = 0.02;
/// … and within this yaw of it (modulo a half turn: a box looks the same), rad.
pub const PLACE_TOLERANCE_YAW: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Before the task, a piece must lie this near its pick pose, m.
pub const PICK_TOLERANCE_M: f64 = 0.02;

/// Where one piece of the task starts and must end (world frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Bus id (1-based scenario order).
    pub id: i32,
    /// Scenario name.
    pub name: String,
    /// Pick (x, y, yaw).
    pub pick: [f64; 3],
    /// Place (x, y, yaw).
    pub place: [f64; 3],
    /// Height of the piece's centre resting on the table, m.
    pub z: f64,
}

/// The targets of `scenario` in `cell`, numbered as on the bus.
pub fn targets(cell: &Cell, scenario: &Scenario) -> Vec<Target> {
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    scenario
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| Target {
            id: i as i32 + 1,
            name: p.id.clone(),
            pick: [p.pick.x, p.pick.y, p.pick.yaw],
            place: [p.place.x, p.place.y, p.place.yaw],
            z,
        })
        .collect()
}

/// The judgement of a stream of `CELL_STATE`s (no I/O).
pub struct CellJudge {
    targets: Vec<Target>,
    contacts: Vec<ContactEpisode>,
    in_contact: bool,
    last: Option<CellState>,
}

impl CellJudge {
    /// Judges the task whose pieces are `targets`.
    pub fn new(targets: Vec<Target>) -> Self {
        Self {
            targets,
            contacts: Vec::new(),
            in_contact: false,
            last: None,
        }
    }

    /// The pieces of the task.
    pub fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// The latest `CELL_STATE`, if any.
    pub fn cell_state(&self) -> Option<&CellState> {
        self.last.as_ref()
    }

    /// The arm–arm contact episodes so far (consecutive states in contact are one).
    pub fn contacts(&self) -> &[ContactEpisode] {
        &self.contacts
    }

    /// Takes a `CELL_STATE`; a line when an arm–arm contact starts.
    pub fn on_cell_state(&mut self, c: &CellState) -> Option<String> {
        let arm_arm: Vec<&Contact> = c
            .contacts
            .iter()
            .filter(|k| k.kind == Contact::KIND_ARM_ARM)
            .collect();
        let line = match (arm_arm.first(), self.in_contact) {
            (Some(k), false) => {
                self.contacts.push(ContactEpisode {
                    sim_time_s: c.sim_time_s,
                    body_a: k.body_a.clone(),
                    body_b: k.body_b.clone(),
                    max_depth_m: 0.0,
                });
                Some(format!(
                    "arm–arm contact {} – {} at sim time {:.2} s",
                    k.body_a, k.body_b, c.sim_time_s
                ))
            }
            _ => None,
        };
        if let Some(e) = self.contacts.last_mut().filter(|_| !arm_arm.is_empty()) {
            for k in &arm_arm {
                e.max_depth_m = e.max_depth_m.max(k.depth_m);
            }
        }
        self.in_contact = !arm_arm.is_empty();
        self.last = Some(c.clone());
        line
    }

    /// Checks that the cell's pieces lie at the task's pick poses (a bridge
    /// started with another scenario would make the plan meaningless).
    pub fn check_start(&self, c: &CellState) -> Result<(), String> {
        for t in &self.targets {
            let Some(p) = c.pieces.iter().find(|p| p.id == t.id) else {
                return Err(format!(
                    "CELL_STATE has no piece with id {} ({:?}); the bridge's scenario has fewer pieces than the task",
                    t.id, t.name
                ));
            };
            let d = (p.pose.position[0] - t.pick[0]).hypot(p.pose.position[1] - t.pick[1]);
            if d > PICK_TOLERANCE_M {
                return Err(format!(
                    "piece {} ({:?}) lies at ({:.3}, {:.3}), {:.3} m from the task's pick ({:.3}, {:.3}); the bridge was started with another scenario (pass the same --seed/--scenario)",
                    t.id, t.name, p.pose.position[0], p.pose.position[1], d, t.pick[0], t.pick[1]
                ));
            }
        }
        Ok(())
    }

    /// Which pieces lie at their place pose in `c` (resting, not held).
    pub fn placed(&self, c: &CellState) -> Vec<(i32, bool)> {
        self.targets
            .iter()
            .map(|t| {
                let ok = c.pieces.iter().find(|p| p.id == t.id).is_some_and(|p| {
                    let [x, y, z] = p.pose.position;
                    let d = (x - t.place[0]).hypot(y - t.place[1]).hypot(z - t.z);
                    let yaw_err = half_turn_error(yaw_of(&p.pose.quaternion) - t.place[2]);
                    p.held_by.is_empty() && d <= PLACE_TOLERANCE_M && yaw_err <= PLACE_TOLERANCE_YAW
                });
                (t.id, ok)
            })
            .collect()
    }

    /// [`CellJudge::placed`] in the latest state; `None` before the first.
    pub fn placed_now(&self) -> Option<Vec<(i32, bool)>> {
        self.last.as_ref().map(|c| self.placed(c))
    }
}

/// The yaw of a (w, x, y, z) quaternion.
fn yaw_of(q: &[f64; 4]) -> f64 {
    let [w, x, y, z] = *q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// |angle| folded into [0, π/2]: the error of a yaw modulo a half turn.
fn half_turn_error(a: f64) -> f64 {
    let r = a.rem_euclid(std::f64::consts::PI);
    r.min(std::f64::consts::PI - r)
}
