//! Task requests and sequences from the bus: the conversion and every error naming its field.

use super::*;
use tma_cell::Frame;
use tma_wire::convert::pose_from_frame;

fn cell() -> Cell {
    Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).expect("the committed cell")
}

fn piece(c: &Cell, id: i32, pick: (f64, f64, f64), place: (f64, f64, f64)) -> tma::Piece {
    tma::Piece {
        id,
        name: format!("p{id}"),
        pick: pose_from_frame(&c.grasp_pose(pick.0, pick.1, pick.2)),
        place: pose_from_frame(&c.grasp_pose(place.0, place.1, place.2)),
    }
}

fn request(c: &Cell) -> tma::TaskRequest {
    let pieces = vec![
        piece(c, 1, (0.1, 0.2, 0.3), (0.4, -0.5, -1.2)),
        piece(c, 2, (-0.1, 0.25, 2.9), (0.0, 0.5, 0.0)),
    ];
    tma::TaskRequest {
        request_id: 9,
        strategy: tma::TaskRequest::STRATEGY_HYBRID,
        safe_point: tma::TaskRequest::SAFE_POINT_EXPONENTIAL,
        plan_only: true,
        num_pieces: 2,
        pieces,
        ..Default::default()
    }
}

fn field_of(c: &Cell, req: &tma::TaskRequest) -> String {
    match parse_task(c, req) {
        Ok(_) => panic!("accepted"),
        Err(e) => {
            assert!(e.to_string().starts_with("task request 9: field `"), "{e}");
            e.field
        }
    }
}

#[test]
fn grasp_poses_become_planar_poses_with_the_request_options() {
    let c = cell();
    let t = parse_task(&c, &request(&c)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (t.request_id, t.plan_only, t.strategy),
        (9, true, Strategy::Hybrid)
    );
    assert_eq!(t.options.safe_point.search, SafePointSearch::Exponential);
    let p = t.pieces[&2];
    assert!((p.pick.x + 0.1).abs() < 1e-12 && (p.pick.y - 0.25).abs() < 1e-12);
    assert!((p.pick.yaw - 2.9).abs() < 1e-9, "{}", p.pick.yaw);
    assert!((t.pieces[&1].place.yaw + 1.2).abs() < 1e-9);
}

#[test]
fn bad_requests_name_the_field() {
    let c = cell();
    let mut r = request(&c);
    let tilted = c
        .grasp_pose(-0.1, 0.25, 0.0)
        .compose(&Frame::from_xyz_rpy([0.0; 3], [0.3, 0.0, 0.0]));
    r.pieces[1].pick = pose_from_frame(&tilted);
    assert_eq!(field_of(&c, &r), "pieces[1].pick.orientation");

    let mut r = request(&c);
    r.pieces[0].place.position[2] += 0.05;
    assert_eq!(field_of(&c, &r), "pieces[0].place.position[2]");

    let mut r = request(&c);
    r.pieces[1].place.quaternion[3] = f64::NAN;
    assert_eq!(field_of(&c, &r), "pieces[1].place.quaternion[3]");

    let mut r = request(&c);
    r.pieces[0].pick.quaternion = [0.5, 0.0, 0.0, 0.0];
    assert_eq!(field_of(&c, &r), "pieces[0].pick.quaternion");

    let mut r = request(&c);
    r.pieces[1].id = 1;
    assert_eq!(field_of(&c, &r), "pieces[1].id");

    let mut r = request(&c);
    r.num_pieces = 3;
    assert_eq!(field_of(&c, &r), "num_pieces");

    let mut r = request(&c);
    r.strategy = 7;
    assert_eq!(field_of(&c, &r), "strategy");

    // The layout: every problem at once, named (here both pieces on one
    // place, and the second one's place off the table).
    let mut r = request(&c);
    r.pieces[1].place = r.pieces[0].place.clone();
    r.pieces[0].place = pose_from_frame(&c.grasp_pose(0.0, 0.59, 0.0));
    r.pieces[1].place = r.pieces[0].place.clone();
    let e = parse_task(&c, &r)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("field `pieces`")
            && e.contains("p1")
            && e.contains("p2")
            && e.contains("off the table"),
        "{e}"
    );

    let mut r = request(&c);
    r.safe_point = -1;
    assert_eq!(field_of(&c, &r), "safe_point");
}

fn arm(name: &str, ids: &[i32]) -> tma::ArmSequence {
    tma::ArmSequence {
        arm: name.into(),
        num_pieces: ids.len() as i32,
        piece_ids: ids.to_vec(),
        move_time_s: vec![1.0; ids.len()],
        home_time_s: 1.0,
    }
}

#[test]
fn sequences_map_piece_ids_to_cell_arms_and_refuse_unknown_ones() {
    let c = cell();
    let t = parse_task(&c, &request(&c)).unwrap();
    let seq = |arms: Vec<tma::ArmSequence>| tma::Sequence {
        request_id: 9,
        num_arms: arms.len() as i32,
        arms,
        ..Default::default()
    };
    let s = sequence_of(&c, &t, &seq(vec![arm("right", &[2]), arm("left", &[1])])).unwrap();
    assert_eq!(s.per_arm[0], vec![t.pieces[&1]]);
    assert_eq!(s.per_arm[1], vec![t.pieces[&2]]);
    let field = |arms| sequence_of(&c, &t, &seq(arms)).unwrap_err().field;
    assert_eq!(field(vec![arm("left", &[1, 5])]), "arms[0].piece_ids[1]");
    assert_eq!(
        field(vec![arm("left", &[1]), arm("right", &[1])]),
        "arms[1].piece_ids[0]"
    );
    assert_eq!(field(vec![arm("middle", &[1])]), "arms[0].arm");
    assert_eq!(
        field(vec![arm("left", &[1]), arm("left", &[2])]),
        "arms[1].arm"
    );
}
