//! How MuJoCo's `CELL_STATE` is judged: arm–arm contact episodes, unplanned
//! contacts with pieces (`KIND_ARM_PIECE`: an arm link, the other arm, or a
//! gripper touching a piece it is not grasping; `KIND_PIECE_PIECE`: a carried
//! piece against another, or two pieces; the bridge classifies them) and
//! which pieces lie at their place pose. `tma run` (its `run::watch::Watch`, on the
//! bus) and `tma experiment --mujoco` (`experiment::mujoco`, in process) both
//! judge with [`CellJudge`], so a run and an experiment row count contacts
//! and placements alike.
//!
//! A piece is placed ([`is_placed`]) when no arm holds it and it rests within
//! [`PLACE_TOLERANCE_M`] of its place position and [`PLACE_TOLERANCE_YAW_RAD`]
//! of its place yaw, the yaw taken modulo the piece's symmetry as the cell
//! states it ([`Cell::piece_symmetry`], which the grasp uses too): a square
//! box turned a quarter turn is placed.

use serde::Serialize;
use std::f64::consts::PI;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_lcmtypes::tma::{CellState, Contact, PieceState};

// The judge's tolerances, all of them.

/// A piece counts as placed within this distance of its place pose (the
/// table-plane position and the resting height together), m.
pub const PLACE_TOLERANCE_M: f64 = 0.02;
/// … and within this yaw of it, modulo the piece's symmetry ([`yaw_error`]), rad.
pub const PLACE_TOLERANCE_YAW_RAD: f64 = 10.0 * PI / 180.0;
/// Before the task, a piece must lie this near its pick pose, m.
pub const PICK_TOLERANCE_M: f64 = 0.02;

/// One contact as MuJoCo reported it: for arm–arm contacts, consecutive
/// `CELL_STATE`s with any arm–arm contact count as one; for unplanned piece
/// contacts, consecutive states with the same pair of bodies.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactEpisode {
    /// `arm_arm`, `arm_piece` (unplanned) or `piece_piece` ([`kind_name`]).
    pub kind: &'static str,
    /// Simulated time of the first message showing it, s.
    pub sim_time_s: f64,
    /// The first pair of bodies in contact (model names): one…
    pub body_a: String,
    /// … and the other.
    pub body_b: String,
    /// Deepest penetration over the episode, m (the bridge reports `−distance`).
    pub max_depth_m: f64,
}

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
    /// How many yaws over a full turn the piece looks the same at
    /// ([`Cell::piece_symmetry`]: 4 for a square box, 2 for another box).
    pub symmetry: usize,
}

/// The targets of `scenario` in `cell`, numbered as on the bus.
pub fn targets(cell: &Cell, scenario: &Scenario) -> Vec<Target> {
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    let symmetry = cell.piece_symmetry();
    scenario
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| Target {
            id: tma_wire::bus_piece_id(i),
            name: p.id.clone(),
            pick: [p.pick.x, p.pick.y, p.pick.yaw],
            place: [p.place.x, p.place.y, p.place.yaw],
            z,
            symmetry,
        })
        .collect()
}

/// How far yaw `yaw` is from `target` for a piece that looks the same at
/// `symmetry` yaws over a full turn: |difference| folded into
/// [0, π / `symmetry`], rad.
pub fn yaw_error(yaw: f64, target: f64, symmetry: usize) -> f64 {
    let period = 2.0 * PI / symmetry.max(1) as f64;
    let r = (yaw - target).rem_euclid(period);
    r.min(period - r)
}

/// The yaw (rotation about the vertical) of a (w, x, y, z) quaternion, rad.
pub fn yaw_of(q: &[f64; 4]) -> f64 {
    let [w, x, y, z] = *q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Whether piece `p` lies placed at `t`'s place pose: held by no arm, within
/// [`PLACE_TOLERANCE_M`] and [`PLACE_TOLERANCE_YAW_RAD`] (modulo the piece's
/// symmetry).
pub fn is_placed(t: &Target, p: &PieceState) -> bool {
    let [x, y, z] = p.pose.position;
    let d = (x - t.place[0]).hypot(y - t.place[1]).hypot(z - t.z);
    let yaw_err = yaw_error(yaw_of(&p.pose.quaternion), t.place[2], t.symmetry);
    p.held_by.is_empty() && d <= PLACE_TOLERANCE_M && yaw_err <= PLACE_TOLERANCE_YAW_RAD
}

/// The report name of a `contact_t` kind the judge counts (`None` for the others).
pub fn kind_name(kind: i8) -> Option<&'static str> {
    match kind {
        Contact::KIND_ARM_ARM => Some("arm_arm"),
        Contact::KIND_ARM_PIECE => Some("arm_piece"),
        Contact::KIND_PIECE_PIECE => Some("piece_piece"),
        _ => None,
    }
}

/// Whether a contact is an unplanned one with a piece.
fn unplanned_piece(kind: i8) -> bool {
    kind == Contact::KIND_ARM_PIECE || kind == Contact::KIND_PIECE_PIECE
}

/// The judgement of a stream of `CELL_STATE`s (no I/O).
pub struct CellJudge {
    targets: Vec<Target>,
    contacts: Vec<ContactEpisode>,
    in_contact: bool,
    piece_contacts: Vec<ContactEpisode>,
    /// Pairs of the previous state's unplanned piece contacts, index into `piece_contacts`.
    piece_pairs: Vec<(String, String, usize)>,
    last: Option<CellState>,
}

impl CellJudge {
    /// Judges the task whose pieces are `targets`.
    pub fn new(targets: Vec<Target>) -> Self {
        Self {
            targets,
            contacts: Vec::new(),
            in_contact: false,
            piece_contacts: Vec::new(),
            piece_pairs: Vec::new(),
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

    /// The unplanned contacts with pieces so far (`arm_piece`, `piece_piece`),
    /// an episode per pair of bodies and stretch of consecutive states.
    pub fn piece_contacts(&self) -> &[ContactEpisode] {
        &self.piece_contacts
    }

    /// Every episode so far: arm–arm, then unplanned piece contacts.
    pub fn all_contacts(&self) -> Vec<ContactEpisode> {
        let mut v = self.contacts.clone();
        v.extend(self.piece_contacts.iter().cloned());
        v
    }

    /// One line naming the unplanned piece contacts; `None` when there were none.
    pub fn piece_contacts_error(&self) -> Option<String> {
        let e = &self.piece_contacts;
        let first = e.first()?;
        Some(format!(
            "{} unplanned contact(s) with pieces in MuJoCo, the first {} {} – {} at sim time {:.2} s",
            e.len(),
            first.kind,
            first.body_a,
            first.body_b,
            first.sim_time_s
        ))
    }

    /// Takes the unplanned piece contacts of `c`; lines for the new episodes.
    fn on_piece_contacts(&mut self, c: &CellState) -> Vec<String> {
        let mut lines = Vec::new();
        let mut now: Vec<(String, String, usize)> = Vec::new();
        for k in c.contacts.iter().filter(|k| unplanned_piece(k.kind)) {
            let (a, b) = if k.body_a <= k.body_b {
                (&k.body_a, &k.body_b)
            } else {
                (&k.body_b, &k.body_a)
            };
            if let Some(&(_, _, i)) = now.iter().find(|(x, y, _)| x == a && y == b) {
                let e = &mut self.piece_contacts[i];
                e.max_depth_m = e.max_depth_m.max(k.depth_m);
                continue;
            }
            let i = match self.piece_pairs.iter().find(|(x, y, _)| x == a && y == b) {
                Some(&(_, _, i)) => i,
                None => {
                    let kind = kind_name(k.kind).unwrap_or("arm_piece");
                    lines.push(format!(
                        "unplanned {kind} contact {} – {} at sim time {:.2} s",
                        k.body_a, k.body_b, c.sim_time_s
                    ));
                    self.piece_contacts.push(ContactEpisode {
                        kind,
                        sim_time_s: c.sim_time_s,
                        body_a: k.body_a.clone(),
                        body_b: k.body_b.clone(),
                        max_depth_m: 0.0,
                    });
                    self.piece_contacts.len() - 1
                }
            };
            let e = &mut self.piece_contacts[i];
            e.max_depth_m = e.max_depth_m.max(k.depth_m);
            now.push((a.clone(), b.clone(), i));
        }
        self.piece_pairs = now;
        lines
    }

    /// Takes a `CELL_STATE`; a line when an arm–arm or an unplanned piece contact starts.
    pub fn on_cell_state(&mut self, c: &CellState) -> Option<String> {
        let piece_lines = self.on_piece_contacts(c);
        let arm_arm: Vec<&Contact> = c
            .contacts
            .iter()
            .filter(|k| k.kind == Contact::KIND_ARM_ARM)
            .collect();
        let line = match (arm_arm.first(), self.in_contact) {
            (Some(k), false) => {
                self.contacts.push(ContactEpisode {
                    kind: "arm_arm",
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
        let lines: Vec<String> = line.into_iter().chain(piece_lines).collect();
        (!lines.is_empty()).then(|| lines.join("; "))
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

    /// Which pieces lie at their place pose in `c` ([`is_placed`]).
    pub fn placed(&self, c: &CellState) -> Vec<(i32, bool)> {
        self.targets
            .iter()
            .map(|t| {
                let ok = c
                    .pieces
                    .iter()
                    .find(|p| p.id == t.id)
                    .is_some_and(|p| is_placed(t, p));
                (t.id, ok)
            })
            .collect()
    }

    /// [`CellJudge::placed`] in the latest state; `None` before the first.
    pub fn placed_now(&self) -> Option<Vec<(i32, bool)>> {
        self.last.as_ref().map(|c| self.placed(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    use tma_lcmtypes::tma::Pose;

    fn cell() -> Cell {
        Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
            .unwrap_or_else(|e| panic!("cell: {e}"))
    }

    /// `t`'s piece resting at its place pose, turned by `turn` about the vertical.
    fn at_place_turned(t: &Target, turn: f64) -> CellState {
        let yaw = t.place[2] + turn;
        CellState {
            num_pieces: 1,
            pieces: vec![PieceState {
                id: t.id,
                pose: Pose {
                    position: [t.place[0], t.place[1], t.z],
                    quaternion: [(0.5 * yaw).cos(), 0.0, 0.0, (0.5 * yaw).sin()],
                },
                held_by: String::new(),
            }],
            ..Default::default()
        }
    }

    #[test]
    fn a_square_piece_at_its_slot_turned_a_quarter_turn_is_placed_an_eighth_is_not() {
        let cell = cell();
        assert_eq!(
            cell.piece_symmetry(),
            4,
            "the cell's pieces are square boxes"
        );
        let scenario = Scenario::random(&cell, 1, 0).unwrap_or_else(|e| panic!("scenario: {e}"));
        let targets = targets(&cell, &scenario);
        let t = &targets[0];
        let judge = CellJudge::new(targets.clone());
        for turn in [0.0, FRAC_PI_2, -FRAC_PI_2, PI, FRAC_PI_2 + 0.1] {
            assert_eq!(
                judge.placed(&at_place_turned(t, turn)),
                vec![(t.id, true)],
                "turned {turn} rad"
            );
        }
        for turn in [FRAC_PI_4, -FRAC_PI_4, FRAC_PI_2 + 0.2] {
            assert_eq!(
                judge.placed(&at_place_turned(t, turn)),
                vec![(t.id, false)],
                "turned {turn} rad"
            );
        }
    }

    #[test]
    fn a_piece_alike_only_after_a_half_turn_is_not_placed_a_quarter_turn_off() {
        let cell = cell();
        let scenario = Scenario::random(&cell, 1, 0).unwrap_or_else(|e| panic!("scenario: {e}"));
        let mut t = targets(&cell, &scenario).remove(0);
        t.symmetry = 2;
        let judge = CellJudge::new(vec![t.clone()]);
        assert_eq!(judge.placed(&at_place_turned(&t, PI)), vec![(t.id, true)]);
        assert_eq!(
            judge.placed(&at_place_turned(&t, FRAC_PI_2)),
            vec![(t.id, false)]
        );
    }

    fn contact(kind: i8, a: &str, b: &str, depth: f64) -> Contact {
        Contact {
            kind,
            body_a: a.into(),
            body_b: b.into(),
            depth_m: depth,
            position: [0.0; 3],
        }
    }

    fn state(t: f64, contacts: Vec<Contact>) -> CellState {
        CellState {
            sim_time_s: t,
            num_contacts: contacts.len() as i32,
            contacts,
            ..Default::default()
        }
    }

    #[test]
    fn unplanned_piece_contacts_are_episodes_per_pair_planned_ones_are_not_counted() {
        let mut j = CellJudge::new(Vec::new());
        let grasp = || {
            contact(
                Contact::KIND_GRIPPER_PIECE,
                "left_finger_a",
                "piece_red",
                0.001,
            )
        };
        assert!(j.on_cell_state(&state(0.0, vec![grasp()])).is_none());
        let line = j.on_cell_state(&state(
            0.02,
            vec![
                grasp(),
                contact(Contact::KIND_ARM_PIECE, "right_link5", "piece_red", 0.002),
            ],
        ));
        assert!(
            line.as_deref()
                .is_some_and(|l| l.contains("right_link5") && l.contains("arm_piece")),
            "{line:?}"
        );
        // The same pair in the next state (either order) is the same episode.
        assert!(j
            .on_cell_state(&state(
                0.04,
                vec![contact(
                    Contact::KIND_ARM_PIECE,
                    "piece_red",
                    "right_link5",
                    0.004
                )]
            ))
            .is_none());
        j.on_cell_state(&state(
            0.06,
            vec![contact(
                Contact::KIND_PIECE_PIECE,
                "piece_red",
                "piece_p2",
                0.0,
            )],
        ));
        j.on_cell_state(&state(0.08, vec![]));
        j.on_cell_state(&state(
            0.1,
            vec![contact(
                Contact::KIND_ARM_PIECE,
                "right_link5",
                "piece_red",
                0.0,
            )],
        ));
        let kinds: Vec<_> = j.piece_contacts().iter().map(|e| e.kind).collect();
        assert_eq!(kinds, ["arm_piece", "piece_piece", "arm_piece"]);
        assert_eq!(j.piece_contacts()[0].max_depth_m, 0.004);
        assert!(j.contacts().is_empty(), "no arm–arm contact");
        let e = j.piece_contacts_error().unwrap_or_default();
        assert!(
            e.starts_with("3 unplanned") && e.contains("right_link5"),
            "{e}"
        );
        assert_eq!(j.all_contacts().len(), 3);
        assert!(CellJudge::new(Vec::new()).piece_contacts_error().is_none());
    }

    #[test]
    fn the_yaw_error_folds_into_half_the_symmetry_period() {
        assert!((yaw_error(0.5 + PI, 0.5, 2)).abs() < 1e-12);
        assert!((yaw_error(3.0 * FRAC_PI_4, 0.0, 4) - FRAC_PI_4).abs() < 1e-12);
        assert!((yaw_error(-0.1, 0.0, 4) - 0.1).abs() < 1e-12);
        assert!((yaw_error(FRAC_PI_2, 0.0, 2) - FRAC_PI_2).abs() < 1e-12);
    }
}
