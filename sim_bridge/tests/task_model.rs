//! The model of a task, in MuJoCo 2.2: exactly the task's pieces resting at
//! their picks, an edited cell file's geometry, and `CELL_STATE`'s planned
//! and unplanned contacts with pieces.

mod common;

use tma_cell::scenario::{Scenario, ScenarioPiece};
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_lcmtypes::tma::Contact;
use tma_sim_bridge::bridge::setup::build_in;
use tma_sim_bridge::bridge::translate::cell_state;
use tma_sim_bridge::mujoco::ObjType;
use tma_sim_bridge::physics::{ArmTrajectory, CellSim, GripperCommand};

fn pose(x: f64, y: f64, yaw: f64) -> PlanarPose {
    PlanarPose { x, y, yaw }
}

fn piece(id: &str, pick: PlanarPose, place: PlanarPose) -> ScenarioPiece {
    ScenarioPiece {
        id: id.into(),
        pick,
        place,
    }
}

/// `p1`…`p8` on a 4 × 2 grid of the pick area, each with a place of its own.
fn eight_pieces() -> Scenario {
    let pieces = (0..8)
        .map(|i| {
            let (col, row) = ((i % 4) as f64, (i / 4) as f64);
            piece(
                &format!("p{}", i + 1),
                pose(-0.21 + 0.14 * col, -0.08 + 0.16 * row, 0.2 * i as f64),
                pose(-0.3 + 0.2 * col, if row == 0.0 { 0.4 } else { -0.4 }, 0.0),
            )
        })
        .collect();
    Scenario { pieces }
}

fn names(s: &CellSim) -> Vec<String> {
    s.layout().pieces.iter().map(|p| p.name.clone()).collect()
}

#[test]
fn an_eight_piece_task_loads_and_every_piece_rests_at_its_pick() {
    let cell = common::cell();
    let task = eight_pieces();
    let (mut s, pieces) = build_in(&cell, &task, None).expect("the 8-piece model");
    let want: Vec<String> = (1..=8).map(|i| format!("piece_p{i}")).collect();
    assert_eq!(names(&s), want);
    let ids: Vec<i32> = pieces.iter().map(|p| p.id).collect();
    assert_eq!(ids, (1..=8).collect::<Vec<i32>>());
    for k in 0..s.layout().arms.len() {
        assert_eq!(s.layout().arms[k].grasp_welds.len(), 8, "a weld per piece");
    }
    s.run_until(1.0).expect("settle");
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    for (p, t) in pieces.iter().zip(&task.pieces) {
        let (pos, q) = s.piece_pose(p.index).expect("pose");
        let yaw = 2.0 * q[3].atan2(q[0]);
        let d = (pos[0] - t.pick.x).hypot(pos[1] - t.pick.y);
        let dyaw = (yaw - t.pick.yaw + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(
            d < 1e-3 && (pos[2] - z).abs() < 2e-3,
            "{}: {pos:?}, {d} m off",
            t.id
        );
        assert!(
            dyaw.abs() < 0.01,
            "{}: yaw {yaw}, pick {}",
            t.id,
            t.pick.yaw
        );
    }
    let contacts = cell_state(
        &s,
        &["left".into(), "right".into()],
        &pieces,
        &s.contacts(),
        0,
    )
    .contacts;
    assert!(
        contacts.is_empty(),
        "pieces at rest touch nothing but the table: {contacts:?}"
    );
}

#[test]
fn a_one_and_a_three_piece_task_have_no_parked_extras() {
    let cell = common::cell();
    for ids in [&["green"][..], &["p1", "red", "x"][..]] {
        let pieces = ids
            .iter()
            .enumerate()
            .map(|(i, id)| {
                piece(
                    id,
                    pose(-0.15 + 0.15 * i as f64, 0.0, 0.0),
                    pose(-0.15 + 0.15 * i as f64, 0.4, 0.0),
                )
            })
            .collect();
        let (s, bus) = build_in(&cell, &Scenario { pieces }, None).expect("model");
        let want: Vec<String> = ids.iter().map(|id| format!("piece_{id}")).collect();
        assert_eq!(names(&s), want);
        assert_eq!(bus.len(), ids.len());
        for id in ids.iter() {
            assert!(s
                .model()
                .name_to_id(ObjType::Site, &format!("place_{id}"))
                .is_some());
        }
    }
}

#[test]
fn an_edited_cell_file_is_the_model_the_bridge_builds() {
    let dir = std::env::temp_dir().join(format!("tma-task-model-edit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let toml = std::fs::read_to_string(common::models().join("cell.toml")).expect("cell.toml");
    let moved = toml.replacen(
        "base_xyz_m = [-0.7, 0.0, 0.0]",
        "base_xyz_m = [-0.65, 0.0, 0.0]",
        1,
    );
    assert_ne!(
        moved, toml,
        "the left base is at x = -0.7 in models/cell.toml"
    );
    let urdf = common::cell().config.urdf;
    std::fs::write(dir.join("cell.toml"), moved).expect("write");
    std::fs::copy(&urdf, dir.join(urdf.file_name().expect("urdf name"))).expect("urdf");
    let (edited, s, _) = tma_sim_bridge::bridge::build(&dir, &eight_pieces()).expect("edited cell");
    let _ = std::fs::remove_dir_all(&dir);
    let base = s
        .model()
        .require(ObjType::Body, "left_link0")
        .expect("left base");
    let x = s.data().xpos(base).expect("xpos")[0];
    assert!((x + 0.65).abs() < 1e-12, "left base at x = {x}");
    // And MuJoCo's TCP is the edited cell's FK at home.
    let site = s.model().require(ObjType::Site, "left_tcp").expect("tcp");
    let tcp = s.data().site_xpos(site).expect("tcp");
    let arm = edited.arm("left").expect("left");
    let fk = arm.fk_tcp(&arm.home).p;
    let d = ((tcp[0] - fk.x).powi(2) + (tcp[1] - fk.y).powi(2) + (tcp[2] - fk.z).powi(2)).sqrt();
    assert!(d < 1e-9, "MuJoCo TCP {tcp:?}, FK {fk:?}");
}

/// Kinds of the contacts with pieces in `CELL_STATE` now.
fn piece_kinds(
    s: &CellSim,
    bus: &[tma_sim_bridge::bridge::translate::BusPiece],
) -> Vec<(i8, String, String)> {
    cell_state(s, &["left".into(), "right".into()], bus, &s.contacts(), 0)
        .contacts
        .into_iter()
        .filter(|c| c.body_a.starts_with("piece_") || c.body_b.starts_with("piece_"))
        .map(|c| (c.kind, c.body_a, c.body_b))
        .collect()
}

#[test]
fn a_pick_and_place_touches_only_its_piece_and_that_contact_is_planned() {
    let cell: Cell = common::cell();
    let (pick, place) = (pose(-0.12, 0.08, 0.4), pose(-0.1, 0.4, 0.0));
    let task = Scenario {
        pieces: vec![
            piece("red", pick, place),
            piece("p2", pose(0.2, -0.1, 0.0), pose(0.3, -0.4, 0.0)),
        ],
    };
    let (mut s, bus) = build_in(&cell, &task, None).expect("model");
    let round = cell
        .simple_round(cell.arm("left").expect("arm"), &pick, &place)
        .expect("round");
    let t0 = 0.2;
    s.execute(0, ArmTrajectory::from(&round.trajectory), t0, 1)
        .expect("accepted");
    let (mut planned, mut unplanned) = (0, Vec::new());
    let (mut closed, mut opened) = (false, false);
    while s.time() < t0 + round.trajectory.end_time() + 0.5 {
        if !closed && s.time() >= t0 + round.carrying.0 + 0.05 {
            assert_eq!(s.gripper(0, GripperCommand::Close).expect("close"), Some(0));
            closed = true;
        }
        if !opened && s.time() >= t0 + round.carrying.1 + 0.05 {
            s.gripper(0, GripperCommand::Open).expect("open");
            opened = true;
        }
        s.step().expect("step");
        for (kind, a, b) in piece_kinds(&s, &bus) {
            if kind == Contact::KIND_GRIPPER_PIECE {
                planned += 1;
            } else {
                unplanned.push((s.time(), kind, a, b));
            }
        }
    }
    println!("planned gripper–piece contact states: {planned}");
    assert!(planned > 0, "the grasp touches the piece");
    assert!(
        unplanned.is_empty(),
        "unplanned: {:?}",
        &unplanned[..unplanned.len().min(5)]
    );
}

#[test]
fn pieces_pressed_together_and_a_gripper_on_a_piece_it_does_not_grasp_are_unplanned() {
    let cell = common::cell();
    // Two pieces 1 mm into each other at their picks.
    let task = Scenario {
        pieces: vec![
            piece("a", pose(0.0, 0.0, 0.0), pose(-0.1, 0.4, 0.0)),
            piece(
                "b",
                pose(cell.piece_size().x - 0.001, 0.0, 0.0),
                pose(0.1, 0.4, 0.0),
            ),
        ],
    };
    let (mut s, bus) = build_in(&cell, &task, None).expect("model");
    s.step().expect("step");
    let kinds = piece_kinds(&s, &bus);
    assert!(
        kinds.iter().any(|(k, a, b)| *k == Contact::KIND_PIECE_PIECE
            && a.starts_with("piece_")
            && b.starts_with("piece_")),
        "{kinds:?}"
    );
    // A gripper–piece contact is planned only with the piece in its grasp
    // reach (or held): piece a at the left TCP is, piece b 5 cm beside it is not.
    let site = s.model().require(ObjType::Site, "left_tcp").expect("tcp");
    let tcp = s.data().site_xpos(site).expect("tcp");
    let q = [1.0, 0.0, 0.0, 0.0];
    s.set_piece_pose(0, tcp, q).expect("a at the TCP");
    s.set_piece_pose(1, [tcp[0], tcp[1] + 0.08, tcp[2]], q)
        .expect("b beside");
    assert!(s.in_grasp_reach(0, 0) && !s.in_grasp_reach(0, 1));
    assert!(!s.in_grasp_reach(1, 0), "the right arm is far");
    use tma_sim_bridge::bridge::translate::planned;
    use tma_sim_bridge::physics::{BodyOwner, CellContact, ContactKind};
    let touch = |piece: usize| CellContact {
        kind: ContactKind::GripperPiece,
        body1: 0,
        body2: 0,
        owner1: BodyOwner::Gripper(0),
        owner2: BodyOwner::Piece(piece),
        dist: 0.0,
        pos: [0.0; 3],
    };
    assert!(planned(&s, &touch(0)));
    assert!(!planned(&s, &touch(1)));
    let by_right = CellContact {
        owner1: BodyOwner::Gripper(1),
        ..touch(0)
    };
    assert!(
        !planned(&s, &by_right),
        "the right gripper is not grasping a"
    );
    let link = CellContact {
        kind: ContactKind::ArmPiece,
        owner1: BodyOwner::Arm(0),
        ..touch(0)
    };
    assert!(!planned(&s, &link), "a link is never planned");
}
