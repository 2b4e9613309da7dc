//! The physics layer on the hand-written two-arm fixture (3 joints per arm).

mod common;

use tma_sim_bridge::mujoco::Model;
use tma_sim_bridge::physics::{
    ArmSpec, ArmTrajectory, BodyOwner, CellSim, ContactKind, GripperCommand, PhysicsError,
    SimOptions,
};

const HOME: [f64; 3] = [0.0, -0.8, 1.6];

fn sim() -> CellSim {
    sim_from(&common::two_arms())
}

fn sim_from(xml: &str) -> CellSim {
    let model = Model::from_xml_str(xml).expect("fixture loads");
    let specs = [
        ArmSpec::new("left", "left_base", "left_hand").with_tcp_site("left_tcp"),
        ArmSpec::new("right", "right_base", "right_hand").with_tcp_site("right_tcp"),
    ];
    let mut s = CellSim::new(model, &specs, SimOptions::default()).expect("layout");
    s.set_arm_joints(0, &HOME).expect("left home");
    s.set_arm_joints(1, &HOME).expect("right home");
    s
}

use common::max_abs_diff;

#[test]
fn layout_finds_arms_fingers_pieces_and_welds() {
    let s = sim();
    let l = s.layout();
    assert_eq!(l.arms.len(), 2);
    for arm in &l.arms {
        assert_eq!(arm.joints.len(), 3, "{}", arm.name);
        assert_eq!(arm.fingers.len(), 2, "{}", arm.name);
        assert_eq!(arm.grasp_welds.len(), 2, "{}", arm.name);
        assert_eq!(arm.limits[1], (-2.0, 2.0));
        assert_eq!(
            arm.fingers[0].1..=arm.fingers[0].2,
            0.0..=-0.025,
            "open at the upper end, closed at the lower"
        );
    }
    let model = Model::from_xml_str(&common::two_arms()).expect("fixture loads");
    let flipped = [ArmSpec::new("left", "left_base", "left_hand").fingers_close_at_upper()];
    let f = CellSim::new(model, &flipped, SimOptions::default()).expect("layout");
    assert_eq!(
        (
            f.layout().arms[0].fingers[0].1,
            f.layout().arms[0].fingers[0].2
        ),
        (-0.025, 0.0)
    );
    assert_eq!(
        l.pieces.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(),
        ["piece_red", "piece_blue"]
    );
    let body = |n: &str| l.body_names.iter().position(|b| b == n).expect(n);
    assert_eq!(l.owner[body("left_link2")], BodyOwner::Arm(0));
    assert_eq!(l.owner[body("right_finger_a")], BodyOwner::Gripper(1));
    assert_eq!(l.owner[body("table")], BodyOwner::Environment);
    assert_eq!(l.owner[body("piece_blue")], BodyOwner::Piece(1));
    assert_eq!(s.arm_index("right").expect("right"), 1);
    assert!(matches!(
        s.arm_index("middle"),
        Err(PhysicsError::UnknownArm { .. })
    ));
}

#[test]
fn a_model_with_velocity_servos_on_the_arm_is_refused_with_the_actuator_named() {
    let xml = common::two_arms().replace(
        r#"<general name="left_a2" joint="left_j2" ctrllimited="true" ctrlrange="-150 150"/>"#,
        r#"<velocity name="left_a2" joint="left_j2" kv="100"/>"#,
    );
    let model = Model::from_xml_str(&xml).expect("loads");
    let specs = [ArmSpec::new("left", "left_base", "left_hand")];
    match CellSim::new(model, &specs, SimOptions::default()) {
        Err(PhysicsError::Structure { reason }) => assert!(reason.contains("left_a2"), "{reason}"),
        Err(e) => panic!("unexpected {e}"),
        Ok(_) => panic!("a velocity servo on an arm joint must be refused"),
    }
}

#[test]
fn arms_hold_their_start_position_against_gravity_and_pieces_settle() {
    let mut s = sim();
    s.run_until(1.5).expect("run");
    for arm in 0..2 {
        let st = s.arm_status(arm).expect("status");
        assert!(
            max_abs_diff(&st.q, &HOME) < 1e-3,
            "arm {arm} drifted: {:?}",
            st.q
        );
        assert!(st.trajectory.is_none());
    }
    for piece in 0..2 {
        let (pos, _) = s.piece_pose(piece).expect("pose");
        assert!(
            (pos[2] - 0.425).abs() < 2e-3,
            "piece {piece} rests on the table top, z = {}",
            pos[2]
        );
    }
    let resting = s
        .contacts()
        .iter()
        .filter(|c| c.kind == ContactKind::PieceEnvironment)
        .count();
    assert!(resting >= 2, "pieces touch the table");
    assert!(s.contacts().iter().all(|c| c.kind != ContactKind::ArmArm));
}

#[test]
fn a_trajectory_is_tracked_within_tolerance_and_on_time_with_torque_motors() {
    track(sim());
}

#[test]
fn a_trajectory_is_tracked_within_tolerance_and_on_time_with_position_servos() {
    let s = sim_from(&common::two_arms_position_servos());
    assert!(
        matches!(s.layout().arms[0].drives[0], tma_sim_bridge::physics::servo::Drive::Position { kp, .. } if kp == 800.0)
    );
    track(s);
}

fn track(mut s: CellSim) {
    let goal = [0.8, -0.4, 1.2];
    let duration = 2.0;
    let traj = ArmTrajectory::smooth_move(&HOME, &goal, duration, 41).expect("trajectory");
    let start = 0.1;
    s.execute(0, traj, start, 7).expect("accepted");
    let mut worst: f64 = 0.0;
    let mut finished_at = None;
    while s.time() < start + duration + 0.3 {
        s.step().expect("step");
        let st = s.arm_status(0).expect("status");
        worst = worst.max(max_abs_diff(&st.q, &st.q_setpoint));
        let p = st.trajectory.expect("running");
        assert_eq!(p.id, 7);
        if p.finished && finished_at.is_none() {
            finished_at = Some(s.time());
        }
    }
    println!("fixture tracking: worst {worst:.2e} rad while moving");
    // Stated tolerances: 0.01 rad while moving, 1 mrad settled, done within one step of plan.
    assert!(worst < 0.01, "tracking error {worst} rad");
    let st = s.arm_status(0).expect("status");
    assert!(
        max_abs_diff(&st.q, &goal) < 1e-3,
        "final error at {:?}",
        st.q
    );
    let t_done = finished_at.expect("finished");
    assert!(
        (t_done - (start + duration)).abs() <= s.timestep() + 1e-9,
        "finished at {t_done}"
    );
    // The other arm was not disturbed.
    assert!(max_abs_diff(&s.arm_status(1).expect("status").q, &HOME) < 1e-3);
}

#[test]
fn bad_trajectories_are_refused_and_the_arm_holds() {
    let mut s = sim();
    let two = ArmTrajectory::smooth_move(&[0.0, 0.0], &[0.1, 0.1], 1.0, 5).expect("2 joints");
    assert!(matches!(
        s.execute(0, two, 0.0, 1),
        Err(PhysicsError::WrongJointCount {
            got: 2,
            expected: 3,
            ..
        })
    ));
    let over = ArmTrajectory::smooth_move(&HOME, &[0.0, -2.5, 1.6], 1.0, 5).expect("valid shape");
    match s.execute(0, over, 0.0, 2) {
        Err(PhysicsError::OutOfLimit {
            joint, min, max, ..
        }) => assert_eq!((joint, min, max), (1, -2.0, 2.0)),
        other => panic!("unexpected {other:?}"),
    }
    let away = ArmTrajectory::smooth_move(&[0.5, -0.8, 1.6], &[0.6, -0.8, 1.6], 1.0, 5)
        .expect("valid shape");
    assert!(matches!(
        s.execute(0, away, 0.0, 3),
        Err(PhysicsError::StartsAway { joint: 0, .. })
    ));
    s.run_until(0.5).expect("run");
    let st = s.arm_status(0).expect("status");
    assert!(st.trajectory.is_none());
    assert!(max_abs_diff(&st.q, &HOME) < 1e-3);
}

#[test]
fn arms_driven_into_each_other_show_an_arm_arm_contact_naming_both() {
    let mut s = sim();
    let straight = [0.0, 0.0, 0.0];
    for arm in 0..2 {
        let t = ArmTrajectory::smooth_move(&HOME, &straight, 1.0, 21).expect("trajectory");
        s.execute(arm, t, 0.0, arm as i64).expect("accepted");
    }
    let names = common::first_arm_arm_contact(&mut s, 1.5).expect("the arms collide");
    assert!(
        names[0].starts_with("left_") && names[1].starts_with("right_"),
        "{names:?}"
    );
}

#[test]
fn grasp_carries_a_piece_and_release_drops_it_on_the_table() {
    let mut s = sim();
    s.run_until(0.5).expect("settle");
    // Put the red piece between the left fingers.
    let hand = s
        .model()
        .name_to_id(tma_sim_bridge::mujoco::ObjType::Body, "left_hand")
        .expect("hand");
    let hp = s.data().xpos(hand).expect("xpos");
    let hq = s.data().xquat(hand).expect("xquat");
    let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        hq[0], hq[1], hq[2], hq[3],
    ));
    let c = nalgebra::Vector3::from(hp)
        + rot.transform_vector(&nalgebra::Vector3::new(0.065, 0.0, 0.0));
    s.set_piece_pose(0, [c.x, c.y, c.z], hq).expect("place");
    assert_eq!(s.gripper(0, GripperCommand::Close).expect("close"), Some(0));
    assert_eq!(s.holding(0), Some(0));
    // A second arm cannot take a held piece.
    assert_eq!(s.gripper(1, GripperCommand::Close).expect("close"), None);
    let goal = [-0.9, -0.6, 1.7];
    let t0 = s.time();
    s.execute(
        0,
        ArmTrajectory::smooth_move(&HOME, &goal, 1.5, 31).expect("traj"),
        t0,
        1,
    )
    .expect("accepted");
    s.run_until(t0 + 1.8).expect("carry");
    let (carried, _) = s.piece_pose(0).expect("pose");
    let hp2 = s.data().xpos(hand).expect("xpos");
    assert!(
        ((carried[0] - c.x).powi(2) + (carried[1] - c.y).powi(2)).sqrt() > 0.1,
        "the piece moved with the arm"
    );
    let rel = ((carried[0] - hp2[0]).powi(2)
        + (carried[1] - hp2[1]).powi(2)
        + (carried[2] - hp2[2]).powi(2))
    .sqrt();
    assert!(
        (rel - 0.065).abs() < 0.01,
        "the piece stayed in the hand ({rel} m from it)"
    );
    assert_eq!(s.gripper(0, GripperCommand::Open).expect("open"), None);
    assert_eq!(s.holding(0), None);
    s.run_until(t0 + 3.5).expect("drop");
    let (dropped, _) = s.piece_pose(0).expect("pose");
    assert!((dropped[0] - carried[0]).abs() < 0.15 && (dropped[1] - carried[1]).abs() < 0.15);
    assert!(
        (dropped[2] - 0.425).abs() < 0.01,
        "the released piece rests on the table, z = {}",
        dropped[2]
    );
}

#[test]
fn the_step_bench_advances_the_simulation_and_reports_a_realtime_factor() {
    let mut b = tma_sim_bridge::bench::step_bench(sim());
    assert_eq!(b.name, "sim_step");
    let m = tma_bench::measure(
        &mut b,
        tma_bench::Budget {
            time: std::time::Duration::from_millis(200),
            max_runs: 2000,
            min_runs: 5,
        },
    );
    assert!(m.runs >= 5 && m.median_us > 0.0);
    let factor = tma_sim_bridge::bench::realtime_factor(0.002, m.median_us);
    println!(
        "fixture sim_step median {:.1} us, realtime factor {factor:.0}x",
        m.median_us
    );
    assert!(
        factor.is_finite() && factor > 1.0,
        "the small fixture runs faster than real time: {factor}"
    );
}

#[test]
fn reset_returns_to_the_reference_state_with_nothing_held() {
    let mut s = sim();
    let t = ArmTrajectory::smooth_move(&HOME, &[0.3, -0.6, 1.4], 1.0, 11).expect("traj");
    s.execute(0, t, 0.0, 5).expect("accepted");
    // Put a piece in the right hand and grasp it, so there is a weld to switch off.
    let tcp = s
        .model()
        .name_to_id(tma_sim_bridge::mujoco::ObjType::Site, "right_tcp")
        .expect("tcp");
    let p = s.data().site_xpos(tcp).expect("site");
    s.set_piece_pose(1, p, [1.0, 0.0, 0.0, 0.0]).expect("place");
    assert_eq!(s.gripper(1, GripperCommand::Close).expect("close"), Some(1));
    s.run_until(0.3).expect("run");
    s.reset().expect("reset");
    assert_eq!((s.time(), s.holding(0), s.holding(1)), (0.0, None, None));
    assert!((0..s.model().neq()).all(|eq| !s.model().is_eq_active(eq)));
    assert!(s.arm_status(0).expect("status").trajectory.is_none());
    let q0 = s.arm_status(1).expect("status").q;
    s.run_until(0.2).expect("run after reset");
    assert!(
        max_abs_diff(&s.arm_status(1).expect("status").q, &q0) < 0.05,
        "holds its qpos0"
    );
}
