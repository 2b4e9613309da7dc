//! The physics on the generated cell (`tma_cell::mjcf` from `models/cell.toml`
//! and a task of its slots, as the bridge builds it), cross-checked against
//! `tma-cell`'s kinematics and planned motions.

mod common;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use tma_cell::simple_round::PlanarPose;
use tma_cell::{Cell, FrameId, JointVector};
use tma_sim_bridge::mujoco::ObjType;
use tma_sim_bridge::physics::{ArmTrajectory, CellSim, ContactKind, GripperCommand, SimOptions};

use common::cell;

/// The generated cell with both arms at their home configuration.
fn sim(cell: &Cell) -> CellSim {
    sim_with(cell, SimOptions::default())
}

fn sim_with(cell: &Cell, options: SimOptions) -> CellSim {
    let mut s = common::generated(cell, &common::slots_task(cell), options);
    for (k, name) in ["left", "right"].iter().enumerate() {
        s.set_arm_joints(k, &cell.arm(name).expect("arm").home)
            .expect("home");
    }
    s
}

use common::max_abs_diff;

#[test]
fn loads_with_two_times_seven_hinges_inside_the_iiwa_limits_by_the_cells_margin() {
    let cell = cell();
    let s = sim(&cell);
    let m = s.model();
    let deg = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0f64];
    // The cell's planning margin inside the URDF's ranges (cell.toml).
    let margin = cell.config.joint_limit_margin_rad;
    assert!(margin > 0.0);
    for arm in ["left", "right"] {
        for (k, d) in deg.iter().enumerate() {
            let j = m
                .require(ObjType::Joint, &format!("{arm}_joint{}", k + 1))
                .expect("joint");
            assert_eq!(m.jnt_type()[j], 3, "{arm} joint {} is a hinge", k + 1);
            assert_eq!(m.jnt_limited()[j], 1);
            let (lo, hi) = (m.jnt_range()[2 * j], m.jnt_range()[2 * j + 1]);
            assert!(
                (hi - (d.to_radians() - margin)).abs() < 1e-9
                    && (lo + d.to_radians() - margin).abs() < 1e-9,
                "{arm} {k}: {lo} {hi}"
            );
        }
    }
    let l = s.layout();
    assert_eq!(
        l.arms.iter().map(|a| a.joints.len()).collect::<Vec<_>>(),
        [7, 7]
    );
    assert!(l
        .arms
        .iter()
        .all(|a| a.fingers.len() == 3 && a.tcp_site.is_some()));
    assert_eq!(l.pieces.len(), 4);
    assert!(l.arms.iter().all(|a| a.grasp_welds.len() == 4));
    assert_eq!(m.integrator(), 0, "Euler (tma_cell::mjcf)");
}

/// Within 1e-9: MuJoCo's body frames `<arm>_link<k>` and `<arm>_palm`, and site
/// `<arm>_tcp`, equal `tma_cell::Arm::fk` at random configurations within limits.
#[test]
fn mujoco_body_frames_equal_tma_cell_fk_at_random_configurations() {
    let cell = cell();
    let mut s = sim(&cell);
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let mut qs = Vec::new();
        for (k, name) in ["left", "right"].iter().enumerate() {
            let arm = cell.arm(name).expect("arm");
            let mut q: JointVector = [0.0; 7];
            for (i, j) in arm.model.joints.iter().enumerate() {
                q[i] = rng.gen_range(j.lower..j.upper);
            }
            s.set_arm_joints(k, &q).expect("set");
            qs.push(q);
        }
        for (k, name) in ["left", "right"].iter().enumerate() {
            let arm = cell.arm(name).expect("arm");
            let frames = arm.fk(&qs[k]);
            let m = s.model();
            let mut check = |mj_pos: [f64; 3], mj_mat: Option<[f64; 9]>, id: FrameId| {
                let f = frames.get(id);
                worst = worst.max((Vector3::from(mj_pos) - f.p).amax());
                if let Some(r) = mj_mat {
                    for a in 0..3 {
                        for b in 0..3 {
                            worst = worst.max((r[3 * a + b] - f.r[(a, b)]).abs());
                        }
                    }
                }
            };
            for link in 0..=7 {
                let b = m
                    .require(ObjType::Body, &format!("{name}_link{link}"))
                    .expect("body");
                check(
                    s.data().xpos(b).expect("xpos"),
                    Some(s.data().xmat(b).expect("xmat")),
                    FrameId(link),
                );
            }
            let palm = m
                .require(ObjType::Body, &format!("{name}_palm"))
                .expect("palm");
            check(
                s.data().xpos(palm).expect("xpos"),
                Some(s.data().xmat(palm).expect("xmat")),
                FrameId::PALM,
            );
            let tcp = m
                .require(ObjType::Site, &format!("{name}_tcp"))
                .expect("tcp");
            check(s.data().site_xpos(tcp).expect("site"), None, FrameId::TCP);
        }
    }
    assert!(worst < 1e-9, "largest FK difference {worst:e}");
}

#[test]
fn arms_hold_home_and_pieces_rest_on_the_table() {
    let cell = cell();
    let mut s = sim(&cell);
    s.run_until(1.0).expect("run");
    for (k, name) in ["left", "right"].iter().enumerate() {
        let st = s.arm_status(k).expect("status");
        let e = max_abs_diff(&st.q, &cell.arm(name).expect("arm").home);
        assert!(e < 1e-3, "{name} drifted {e} rad from home");
    }
    let half = 0.5 * cell.piece_size().z;
    for p in 0..4 {
        let (pos, _) = s.piece_pose(p).expect("pose");
        assert!(
            (pos[2] - (cell.table_top() + half)).abs() < 2e-3,
            "piece {p} at z {}",
            pos[2]
        );
    }
    assert!(s
        .contacts()
        .iter()
        .all(|c| c.kind != ContactKind::ArmArm && c.kind != ContactKind::ArmEnvironment));
}

/// Tracking tolerance on the cell: 0.01 rad at every joint at every step while a
/// planned pick-and-place round runs, 2 mrad once it has ended, and "finished"
/// reported within one step of its planned duration.
#[test]
fn a_planned_round_is_tracked_within_tolerance_and_on_time() {
    let cell = cell();
    let mut s = sim(&cell);
    let arm = cell.arm("left").expect("arm");
    let round = cell
        .simple_round(
            arm,
            &PlanarPose {
                x: -0.1,
                y: 0.05,
                yaw: 0.3,
            },
            &PlanarPose {
                x: -0.1,
                y: 0.4,
                yaw: 0.0,
            },
        )
        .expect("round");
    let traj = ArmTrajectory::from(&round.trajectory);
    let duration = traj.duration();
    let start = 0.05;
    s.execute(0, traj, start, 3).expect("accepted");
    let (mut worst, mut finished_at): (f64, Option<f64>) = (0.0, None);
    while s.time() < start + duration + 0.5 {
        s.step().expect("step");
        let st = s.arm_status(0).expect("status");
        worst = worst.max(max_abs_diff(&st.q, &st.q_setpoint));
        if st.trajectory.is_some_and(|p| p.finished) && finished_at.is_none() {
            finished_at = Some(s.time());
        }
    }
    println!("cell tracking: worst {worst:.2e} rad over a {duration:.2} s round");
    assert!(worst < 0.01, "tracking error {worst} rad");
    let st = s.arm_status(0).expect("status");
    assert!(max_abs_diff(&st.q, &arm.home) < 2e-3, "settled at home");
    let t = finished_at.expect("finished");
    assert!(
        (t - (start + duration)).abs() <= s.timestep() + 1e-9,
        "finished at {t}, planned {}",
        start + duration
    );
}

/// Where the pick-and-place test puts the red piece, and the red slot of `cell.toml`.
const PICK: PlanarPose = PlanarPose {
    x: -0.12,
    y: 0.08,
    yaw: 0.4,
};
const SLOT_RED: PlanarPose = PlanarPose {
    x: -0.1,
    y: 0.4,
    yaw: 0.0,
};

#[test]
fn a_pick_and_place_puts_the_piece_in_its_slot_within_1cm_and_5deg() {
    let cell = cell();
    pick_and_place(&cell, &mut sim(&cell));
}

/// `CellSim`'s run-time speed-ups (sleeping pieces, `physics::resting`, and
/// PGS for steps with only limit rows) change nothing a pick-and-place shows:
/// the carried piece and the untouched ones end within 0.5 mm of where they end
/// when every piece is simulated on the table in every step with Newton.
#[test]
fn a_pick_and_place_ends_the_same_with_the_run_time_speed_ups_and_without() {
    let cell = cell();
    let mut asleep = sim(&cell);
    let awake_options = SimOptions {
        resting_pieces_sleep: false,
        pgs_without_contacts: false,
        ..SimOptions::default()
    };
    let mut awake = sim_with(&cell, awake_options);
    pick_and_place(&cell, &mut asleep);
    pick_and_place(&cell, &mut awake);
    let mut worst: f64 = 0.0;
    for p in 0..asleep.layout().pieces.len() {
        let (a, qa) = asleep.piece_pose(p).expect("pose");
        let (b, qb) = awake.piece_pose(p).expect("pose");
        worst = worst
            .max(max_abs_diff(&a, &b))
            .max(0.05 * max_abs_diff(&qa, &qb));
    }
    println!("pick and place, with vs without the speed-ups: {worst:.2e} m");
    assert!(worst < 5e-4, "{worst} m apart");
}

/// The red piece from `PICK` to `SLOT_RED` by the left arm's planned round.
fn pick_and_place(cell: &Cell, s: &mut CellSim) {
    let red = s.layout().piece_index("piece_red").expect("red");
    let (pick, place) = (PICK, SLOT_RED);
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    s.set_piece_planar(red, pick.x, pick.y, z, pick.yaw)
        .expect("place the piece");
    let round = cell
        .simple_round(cell.arm("left").expect("arm"), &pick, &place)
        .expect("round");
    let t0 = 0.2;
    s.execute(0, ArmTrajectory::from(&round.trajectory), t0, 1)
        .expect("accepted");
    s.run_until(t0 + round.carrying.0 + 0.05)
        .expect("to the pick");
    assert_eq!(
        s.gripper(0, GripperCommand::Close).expect("close"),
        Some(red)
    );
    s.run_until(t0 + round.carrying.1 + 0.05).expect("carry");
    let (carried, _) = s.piece_pose(red).expect("pose");
    assert!(
        (carried[1] - pick.y).abs() > 0.2,
        "the piece travelled with the arm"
    );
    assert_eq!(s.gripper(0, GripperCommand::Open).expect("open"), None);
    s.run_until(t0 + round.trajectory.end_time() + 1.0)
        .expect("retreat and settle");
    let (pos, q) = s.piece_pose(red).expect("pose");
    let err = ((pos[0] - place.x).powi(2) + (pos[1] - place.y).powi(2)).sqrt();
    let yaw = 2.0 * q[3].atan2(q[0]);
    // A square piece is symmetric under quarter turns.
    let dyaw = (yaw - place.yaw).rem_euclid(std::f64::consts::FRAC_PI_2);
    let dyaw = dyaw.min(std::f64::consts::FRAC_PI_2 - dyaw);
    println!(
        "pick and place: {err:.4} m, {:.2} deg from the slot",
        dyaw.to_degrees()
    );
    assert!(err < 0.01, "{err} m from the slot");
    assert!(
        dyaw.to_degrees() < 5.0,
        "{} deg from the slot's yaw",
        dyaw.to_degrees()
    );
    assert!(
        (pos[2] - z).abs() < 3e-3,
        "resting on the table, z = {}",
        pos[2]
    );
}

#[test]
fn arms_driven_into_each_other_show_an_arm_arm_contact_naming_links_of_both() {
    let cell = cell();
    let mut s = sim(&cell);
    // Lean each arm towards the other (the sign of joint 2 that moves its TCP towards x = 0).
    for (k, name) in ["left", "right"].iter().enumerate() {
        let arm = cell.arm(name).expect("arm");
        let toward = common::lean_towards_the_middle(arm);
        let t = ArmTrajectory::smooth_move(&arm.home, &toward, 1.5, 31).expect("trajectory");
        s.execute(k, t, 0.0, k as i64).expect("accepted");
    }
    let names = common::first_arm_arm_contact(&mut s, 2.0).expect("the arms collide");
    println!("arm-arm contact: {names:?}");
    assert!(
        names[0].starts_with("left_") && names[1].starts_with("right_"),
        "{names:?}"
    );
}
