use super::*;
use tma_lcmtypes::tma::{ArmSequence, Contact, PieceState, Pose};

/// A box alike only after a half turn (not square), so a quarter turn is off.
fn target(id: i32) -> Target {
    Target {
        id,
        name: format!("p{id}"),
        pick: [0.1 * id as f64, 0.0, 0.0],
        place: [0.1 * id as f64, 0.5, 0.5],
        z: 0.8,
        symmetry: 2,
    }
}

fn watch() -> Watch {
    let req = TaskRequest {
        request_id: 9,
        algorithm: TaskRequest::ALGORITHM_CR_BILP,
        strategy: TaskRequest::STRATEGY_HYBRID,
        ..Default::default()
    };
    Watch::new(req, vec![target(1), target(2)])
}

fn piece(id: i32, x: f64, y: f64, z: f64, yaw: f64, held: &str) -> PieceState {
    PieceState {
        id,
        pose: Pose {
            position: [x, y, z],
            quaternion: [(0.5 * yaw).cos(), 0.0, 0.0, (0.5 * yaw).sin()],
        },
        held_by: held.into(),
    }
}

fn cell(t: f64, pieces: Vec<PieceState>, arm_arm: bool) -> CellState {
    let contacts = if arm_arm {
        vec![Contact {
            kind: Contact::KIND_ARM_ARM,
            body_a: "left_palm".into(),
            body_b: "right_link6".into(),
            depth_m: 0.002,
            position: [0.0; 3],
        }]
    } else {
        vec![Contact {
            kind: Contact::KIND_GRIPPER_PIECE,
            ..Default::default()
        }]
    };
    CellState {
        sim_time_s: t,
        num_pieces: pieces.len() as i32,
        pieces,
        num_contacts: contacts.len() as i32,
        contacts,
        ..Default::default()
    }
}

fn status(state: i8, json: &str) -> TaskStatus {
    TaskStatus {
        request_id: 9,
        state,
        message: "m".into(),
        result_json: json.into(),
        planning_ms: 12.0,
        executed_s: 3.5,
        pieces_placed: 2,
        pieces_total: 2,
        ..Default::default()
    }
}

#[test]
fn placement_needs_position_yaw_modulo_a_half_turn_and_no_holder() {
    let w = watch();
    let pi = std::f64::consts::PI;
    let c = cell(
        0.0,
        vec![
            piece(1, 0.1, 0.51, 0.8, 0.5 + pi, ""),
            piece(2, 0.2, 0.5, 0.8, 0.5, "left"),
        ],
        false,
    );
    assert_eq!(w.placed(&c), vec![(1, true), (2, false)]);
    let c = cell(
        0.0,
        vec![
            piece(1, 0.1, 0.5, 0.8, 0.5 + 0.3, ""),
            piece(2, 0.2, 0.53, 0.8, 0.5, ""),
        ],
        false,
    );
    assert_eq!(w.placed(&c), vec![(1, false), (2, false)]);
    // A piece the state does not list is not placed.
    assert_eq!(
        w.placed(&cell(0.0, vec![], false)),
        vec![(1, false), (2, false)]
    );
}

#[test]
fn the_start_check_names_a_misplaced_piece() {
    let w = watch();
    let ok = cell(
        0.0,
        vec![
            piece(1, 0.1, 0.0, 0.8, 0.0, ""),
            piece(2, 0.2, 0.01, 0.8, 0.0, ""),
        ],
        false,
    );
    assert!(w.check_start(&ok).is_ok());
    let moved = cell(
        0.0,
        vec![
            piece(1, 0.1, 0.0, 0.8, 0.0, ""),
            piece(2, 0.3, 0.0, 0.8, 0.0, ""),
        ],
        false,
    );
    let e = w.check_start(&moved).unwrap_err();
    assert!(e.contains("piece 2") && e.contains("--seed"), "{e}");
    let e = w
        .check_start(&cell(0.0, vec![piece(1, 0.1, 0.0, 0.8, 0.0, "")], false))
        .unwrap_err();
    assert!(e.contains("id 2"), "{e}");
}

#[test]
fn consecutive_arm_arm_states_are_one_contact() {
    let mut w = watch();
    let p = || {
        vec![
            piece(1, 0.1, 0.5, 0.8, 0.5, ""),
            piece(2, 0.2, 0.5, 0.8, 0.5, ""),
        ]
    };
    assert!(w.on_cell_state(&cell(1.0, p(), false)).is_none());
    let line = w
        .on_cell_state(&cell(1.02, p(), true))
        .expect("contact announced");
    assert!(
        line.contains("left_palm") && line.contains("1.02"),
        "{line}"
    );
    assert!(w.on_cell_state(&cell(1.04, p(), true)).is_none());
    w.on_cell_state(&cell(1.06, p(), false));
    w.on_cell_state(&cell(2.0, p(), true));
    let r = w.report("done", None, 1.0);
    assert_eq!(r.arm_arm_contacts, 2);
    assert_eq!(r.contacts[0].sim_time_s, 1.02);
    assert_eq!(r.pieces_placed, 2);
    assert_eq!(r.placed_seen_by, "mujoco");
}

#[test]
fn statuses_of_both_planners_make_the_report() {
    let mut w = watch();
    assert!(w
        .on_status(
            &TaskStatus {
                request_id: 8,
                ..status(TaskStatus::STATE_DONE, "")
            },
            0.0
        )
        .is_none());
    w.on_status(&status(TaskStatus::STATE_SEQUENCING, ""), 0.1);
    let seq = |kind, iteration| Sequence {
        request_id: 9,
        iteration,
        kind,
        num_arms: 2,
        arms: vec![
            ArmSequence {
                arm: "left".into(),
                num_pieces: 1,
                piece_ids: vec![2],
                move_time_s: vec![1.0],
                home_time_s: 1.0,
            },
            ArmSequence {
                arm: "right".into(),
                num_pieces: 1,
                piece_ids: vec![1],
                move_time_s: vec![1.0],
                home_time_s: 1.0,
            },
        ],
        ..Default::default()
    };
    let fb = |iteration, free| SequenceFeedback {
        request_id: 9,
        iteration,
        collision_free: free,
        round: if free { -1 } else { 0 },
        ..Default::default()
    };
    assert!(w.on_sequence(&seq(Sequence::KIND_CANDIDATE, 1)).is_some());
    assert!(
        w.on_sequence(&seq(Sequence::KIND_CANDIDATE, 1)).is_none(),
        "a repeat is not a new iteration"
    );
    assert!(w
        .on_feedback(&fb(1, false))
        .unwrap()
        .contains("collision in round 0"));
    w.on_sequence(&seq(Sequence::KIND_CANDIDATE, 2));
    w.on_feedback(&fb(2, true));
    w.on_sequence(&seq(Sequence::KIND_FINAL, 2));
    w.on_status(
        &status(
            TaskStatus::STATE_PLANNING,
            r#"{"algorithm":"cr-bilp","iterations":2}"#,
        ),
        0.5,
    );
    w.on_cell_state(&cell(10.0, vec![], false));
    let mut s = status(TaskStatus::STATE_EXECUTING, "");
    s.message = "executing: 1.0 of 3.4 s planned".into();
    assert_eq!(
        w.on_status(&s, 0.8).as_deref(),
        Some("executing: 1.0 of 3.4 s planned")
    );
    s.message = "executing: 2.0 of 3.4 s planned".into();
    assert!(
        w.on_status(&s, 0.9).is_none(),
        "a line per piece placed, not per status"
    );
    w.on_cell_state(&cell(
        13.5,
        vec![
            piece(1, 0.1, 0.5, 0.8, 0.5, ""),
            piece(2, 0.2, 0.5, 0.8, 0.5, ""),
        ],
        false,
    ));
    w.on_status(
        &status(
            TaskStatus::STATE_DONE,
            r#"{"strategy":"hybrid","predicted_collisions":[{"round":0}],"execution":{"makespan_s":3.4}}"#,
        ),
        5.0,
    );
    assert_eq!(w.outcome(), Some(&Outcome::Done));
    let r = w.report("done", None, 6.0);
    assert_eq!(r.algorithm, "cr-bilp");
    assert_eq!(r.strategy, "hybrid");
    assert_eq!(
        r.sequence,
        Some(serde_json::json!({"left": [2], "right": [1]}))
    );
    assert_eq!(r.iterations, Some(2));
    assert_eq!(
        (
            r.candidates,
            r.colliding_candidates,
            r.collision_free_candidates
        ),
        (2, 1, 1)
    );
    assert_eq!(r.planning_ms, Some(800.0));
    assert_eq!(r.tp_planning_ms, Some(12.0));
    assert_eq!(r.executed_s, Some(3.5));
    assert_eq!(r.executed_sim_s, Some(3.5));
    assert_eq!(r.makespan_s, Some(3.4));
    assert_eq!(
        r.predicted_collisions,
        Some(serde_json::json!([{"round": 0}]))
    );
    let j: serde_json::Value = serde_json::from_str(&r.json()).unwrap();
    for k in [
        "algorithm",
        "strategy",
        "sequence",
        "predicted_collisions",
        "planning_ms",
        "executed_s",
        "arm_arm_contacts",
        "pieces_placed",
        "pieces_total",
        "iterations",
    ] {
        assert!(j.get(k).is_some(), "{k} missing from {j}");
    }
    assert!(r.human().contains("2/2 pieces placed"));
}

#[test]
fn a_failed_status_carries_its_error() {
    let mut w = watch();
    let mut s = status(TaskStatus::STATE_FAILED, "");
    s.error = "no estimate from arm left".into();
    assert!(w.on_status(&s, 1.0).unwrap().contains("no estimate"));
    assert_eq!(
        w.outcome(),
        Some(&Outcome::Failed("no estimate from arm left".into()))
    );
    let r = w.report("failed", Some("no estimate from arm left".into()), 1.0);
    assert_eq!(r.pieces_placed, 0);
    assert_eq!(r.pieces_not_placed, vec![1, 2]);
    assert_eq!(r.placed_seen_by, "none");
    assert_eq!(
        r.executed_s, None,
        "the task planner's failure is not the GMP's report"
    );
}

#[test]
fn unplanned_piece_contacts_are_in_the_report_beside_arm_arm_ones_planned_ones_are_not() {
    let mut w = watch();
    let p = || {
        vec![
            piece(1, 0.1, 0.5, 0.8, 0.5, ""),
            piece(2, 0.2, 0.5, 0.8, 0.5, ""),
        ]
    };
    // A planned gripper contact (the `cell` helper's default) is no episode.
    w.on_cell_state(&cell(1.0, p(), false));
    assert!(w.piece_contacts_error().is_none());
    let mut c = cell(1.02, p(), true);
    c.contacts.push(Contact {
        kind: Contact::KIND_PIECE_PIECE,
        body_a: "piece_p1".into(),
        body_b: "piece_p2".into(),
        depth_m: 0.001,
        position: [0.0; 3],
    });
    c.num_contacts = c.contacts.len() as i32;
    let line = w.on_cell_state(&c).unwrap_or_default();
    assert!(
        line.contains("arm–arm") && line.contains("piece_piece"),
        "{line}"
    );
    let r = w.report("done", None, 1.0);
    assert_eq!(r.arm_arm_contacts, 1);
    let kinds: Vec<_> = r.contacts.iter().map(|e| e.kind).collect();
    assert_eq!(kinds, ["arm_arm", "piece_piece"]);
    let e = w.piece_contacts_error().unwrap_or_default();
    assert!(e.contains("piece_p1") && e.contains("1 unplanned"), "{e}");
}
