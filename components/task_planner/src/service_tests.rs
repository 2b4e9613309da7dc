//! Tests of the task planner's message translation.

use super::*;
use crate::dispatch::plan;
use crate::matrices::problem_from_matrices;
use crate::planner::Options;
use tma_lcmtypes::Message;

fn pose(x: f64) -> tma::Pose {
    tma::Pose {
        position: [x, 0.0, 0.1],
        quaternion: [0.0, 1.0, 0.0, 0.0],
    }
}

fn request(n: usize) -> tma::TaskRequest {
    let pieces: Vec<tma::Piece> = (0..n)
        .map(|i| tma::Piece {
            id: i as i32 + 10,
            name: format!("p{i}"),
            pick: pose(i as f64 * 0.1),
            place: pose(-0.3),
        })
        .collect();
    tma::TaskRequest {
        request_id: 77,
        algorithm: tma::TaskRequest::ALGORITHM_CR_BILP,
        num_pieces: n as i32,
        pieces,
        ..Default::default()
    }
}

#[test]
fn a_valid_request_maps_its_enumerations() {
    let mut r = request(3);
    r.objective = tma::TaskRequest::OBJECTIVE_MAKESPAN;
    r.max_iterations = 7;
    let s = parse_request(&r).unwrap();
    assert_eq!(s.algorithm, Algorithm::CrBilp);
    assert_eq!(s.options.objective, Objective::Makespan);
    assert_eq!(s.options.limits.max_iterations, 7);
    assert_eq!(s.pieces.len(), 3);
}

#[test]
fn bad_requests_name_the_field() {
    let field = |r: &tma::TaskRequest| parse_request(r).unwrap_err().field;
    let mut r = request(2);
    r.num_pieces = 3;
    assert_eq!(field(&r), "num_pieces");
    assert_eq!(field(&request(0)), "pieces");
    let mut r = request(2);
    r.pieces[1].id = r.pieces[0].id;
    assert_eq!(field(&r), "pieces[1].id");
    let mut r = request(2);
    r.pieces[1].place.position[2] = f64::NAN;
    assert_eq!(field(&r), "pieces[1].place.position[2]");
    let mut r = request(2);
    r.algorithm = 42;
    assert_eq!(field(&r), "algorithm");
    let mut r = request(2);
    r.time_limit_s = -1.0;
    assert_eq!(field(&r), "time_limit_s");
    assert!(parse_request(&r)
        .unwrap_err()
        .to_string()
        .contains("task request 77"));
}

#[test]
fn estimate_requests_follow_the_node_layout() {
    let r = request(2);
    let e = estimate_request(1, 77, "left", &r.pieces);
    assert_eq!(e.num_nodes, 5);
    assert_eq!(e.nodes[0].kind, tma::Node::KIND_HOME);
    assert_eq!(
        (e.nodes[3].kind, e.nodes[3].piece_id, e.nodes[3].id),
        (tma::Node::KIND_PICK, 11, 3)
    );
    assert_eq!(
        (e.nodes[4].kind, e.nodes[4].piece_id),
        (tma::Node::KIND_PLACE, 11)
    );
    assert!(e.encode().is_ok());
}

fn estimate(arm: &str, n: usize) -> tma::Estimate {
    let nodes = node_count(n);
    let m: Vec<Vec<f64>> = (0..nodes)
        .map(|u| (0..nodes).map(|v| 1.0 + (u + v) as f64).collect())
        .collect();
    tma::Estimate {
        request_id: 77,
        arm: arm.into(),
        num_nodes: nodes as i32,
        reach: vec![
            tma::NodeReach {
                reachable: true,
                reason: String::new()
            };
            nodes
        ],
        time_s: m.clone(),
        distance_m: m,
        ..Default::default()
    }
}

#[test]
fn estimates_become_matrices_and_a_plan_becomes_a_sequence_message() {
    let mut left = estimate("left", 2);
    left.time_s[0][node_index(NodeSlot::Pick(1))] = -1.0;
    let l = matrices_from_estimate(&left, 2).unwrap();
    assert_eq!(l.time_s[0][3], None);
    let r = matrices_from_estimate(&estimate("right", 2), 2).unwrap();
    let pb = problem_from_matrices(&[10, 11], &[l, r]).unwrap();
    let p = plan(&pb, Algorithm::RBilp, &Options::default(), None).unwrap();
    let msg = sequence_message(5, 77, 1, tma::Sequence::KIND_FINAL, &p.sequence, 0.4);
    assert!(msg.encode().is_ok(), "sizes agree");
    assert_eq!(msg.num_arms, 2);
    let per_arm: f64 = msg
        .arms
        .iter()
        .map(|a| a.move_time_s.iter().sum::<f64>() + a.home_time_s)
        .sum();
    assert!(
        (per_arm - p.sequence.estimated_total_s).abs() < 1e-9,
        "{per_arm} vs {}",
        p.sequence.estimated_total_s
    );
    let ids: Vec<i32> = msg.arms.iter().flat_map(|a| a.piece_ids.clone()).collect();
    assert_eq!(ids.len(), 2);
    let st = status(1, 77, tma::TaskStatus::STATE_PLANNING, "ok", "", Some(&p));
    assert_eq!(st.pieces_total, 2);
    assert!(st.result_json.contains("\"sequence\""));
}

#[test]
fn estimate_errors_and_wrong_sizes_are_reported() {
    let mut e = estimate("left", 2);
    e.error = "field `nodes[1].pose`: bad".into();
    assert!(matrices_from_estimate(&e, 2)
        .unwrap_err()
        .contains("refused"));
    assert!(matrices_from_estimate(&estimate("left", 3), 2)
        .unwrap_err()
        .contains("7 nodes"));
}

#[test]
fn feedback_becomes_a_verdict() {
    let mut fb = tma::SequenceFeedback {
        collision_free: true,
        ..Default::default()
    };
    assert_eq!(verdict_from_feedback(&fb), CollisionVerdict::Free);
    fb.collision_free = false;
    fb.round = 1;
    fb.arm_a = "left".into();
    fb.arm_b = "right".into();
    fb.min_distance_m = -0.01;
    match verdict_from_feedback(&fb) {
        CollisionVerdict::Collision(c) => {
            assert_eq!((c[0].round, c[0].arms.0.as_str()), (1, "left"));
            assert!(c[0].motions.is_empty(), "no conflicts: no key");
        }
        v => panic!("{v:?}"),
    }
    // Keyed conflicts: ids below 0 are home / standing still.
    let motion = |arm: &str, from_piece, piece, home| tma::RoundMotion {
        arm: arm.into(),
        from_piece,
        piece,
        home,
    };
    fb.num_conflicts = 1;
    fb.conflicts = vec![tma::Conflict {
        round: 0,
        num_motions: 2,
        motions: vec![motion("left", -1, 7, false), motion("right", -1, 9, true)],
        num_conditions: 1,
        conditions: vec![tma::PieceCondition {
            piece: 3,
            placed: false,
        }],
        link_a: "link_7".into(),
        link_b: "finger_c".into(),
        time_s: 1.5,
        min_distance_m: 0.0,
    }];
    match verdict_from_feedback(&fb) {
        CollisionVerdict::Collision(c) => {
            assert_eq!(c.len(), 1);
            assert_eq!(c[0].motions[0].piece, Some(7));
            assert_eq!((c[0].motions[1].from, c[0].motions[1].home), (None, true));
            assert_eq!(c[0].context[0].piece, 3);
            assert_eq!(c[0].links.1, "finger_c");
        }
        v => panic!("{v:?}"),
    }
    // A condition on a bad id would widen the cut: the key is dropped.
    fb.conflicts[0].conditions[0].piece = -4;
    match verdict_from_feedback(&fb) {
        CollisionVerdict::Collision(c) => {
            assert!(c[0].motions.is_empty() && c[0].context.is_empty())
        }
        v => panic!("{v:?}"),
    }
    // Executable with delays under async: the same collisions, delayed; a
    // makespan that is not a positive number is no delay.
    fb.delayed_makespan_s = 61.5;
    match verdict_from_feedback(&fb) {
        CollisionVerdict::Delayed {
            collisions,
            makespan_s,
        } => assert_eq!((collisions.len(), makespan_s), (1, 61.5)),
        v => panic!("{v:?}"),
    }
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        fb.delayed_makespan_s = bad;
        assert!(matches!(
            verdict_from_feedback(&fb),
            CollisionVerdict::Collision(_)
        ));
    }
    fb.error = "no plan".into();
    assert!(matches!(
        verdict_from_feedback(&fb),
        CollisionVerdict::Unavailable { .. }
    ));
}
