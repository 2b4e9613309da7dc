//! Collision culling (`physics::culling`) on the generated cell: the same
//! simulation bit for bit as MuJoCo's full collision pass in every step, while
//! most passes are skipped or thinned.

mod common;

use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_sim_bridge::physics::culling::segment_distance;
use tma_sim_bridge::physics::{ArmTrajectory, CellSim, ContactKind, GripperCommand, SimOptions};

fn sim(cell: &Cell, cull: bool) -> CellSim {
    let options = SimOptions {
        cull_collisions: cull,
        ..SimOptions::default()
    };
    let mut s = common::generated(cell, &common::slots_task(cell), options);
    for (k, name) in ["left", "right"].iter().enumerate() {
        s.set_arm_joints(k, &cell.arm(name).expect("arm").home)
            .expect("home");
    }
    s
}

/// Steps both until `until`, asserting after every step that the state and
/// the contacts are identical; the kinds of contact seen.
fn lockstep(a: &mut CellSim, b: &mut CellSim, until: f64, seen: &mut Vec<ContactKind>) {
    while a.time() < until {
        a.step().expect("step");
        b.step().expect("step");
        let t = a.time();
        assert_eq!(a.data().qpos(), b.data().qpos(), "qpos at t = {t}");
        assert_eq!(a.data().qvel(), b.data().qvel(), "qvel at t = {t}");
        assert_eq!(a.data().ncon(), b.data().ncon(), "ncon at t = {t}");
        let (ca, cb) = (a.contacts(), b.contacts());
        assert_eq!(ca, cb, "contacts at t = {t}");
        for c in ca {
            if !seen.contains(&c.kind) {
                seen.push(c.kind);
            }
        }
    }
}

/// A pick-and-place of the red piece by the left arm, then both arms driven
/// into each other: with culling and without, every step the same.
#[test]
fn culling_changes_nothing_in_a_pick_and_place_and_an_arm_arm_collision() {
    let cell = common::cell();
    let (mut culled, mut full) = (sim(&cell, true), sim(&cell, false));
    let pick = PlanarPose {
        x: -0.12,
        y: 0.08,
        yaw: 0.4,
    };
    let place = PlanarPose {
        x: -0.1,
        y: 0.4,
        yaw: 0.0,
    };
    let round = cell
        .simple_round(cell.arm("left").expect("arm"), &pick, &place)
        .expect("round");
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    let t0 = 0.2;
    for s in [&mut culled, &mut full] {
        let red = s.layout().piece_index("piece_red").expect("red");
        s.set_piece_planar(red, pick.x, pick.y, z, pick.yaw)
            .expect("place the piece");
        s.execute(0, ArmTrajectory::from(&round.trajectory), t0, 1)
            .expect("accepted");
    }
    let mut seen = Vec::new();
    lockstep(
        &mut culled,
        &mut full,
        t0 + round.carrying.0 + 0.05,
        &mut seen,
    );
    for s in [&mut culled, &mut full] {
        assert!(s
            .gripper(0, GripperCommand::Close)
            .expect("close")
            .is_some());
    }
    lockstep(
        &mut culled,
        &mut full,
        t0 + round.carrying.1 + 0.05,
        &mut seen,
    );
    for s in [&mut culled, &mut full] {
        assert_eq!(s.gripper(0, GripperCommand::Open).expect("open"), None);
    }
    let end = t0 + round.trajectory.end_time() + 1.0;
    lockstep(&mut culled, &mut full, end, &mut seen);
    for (k, name) in ["left", "right"].iter().enumerate() {
        let arm = cell.arm(name).expect("arm");
        let mut q = vec![0.0; 7];
        culled.arm_joints_into(k, &mut q).expect("joints");
        let toward = common::lean_towards_the_middle(arm);
        for s in [&mut culled, &mut full] {
            let t = ArmTrajectory::smooth_move(&q, &toward, 1.5, 31).expect("trajectory");
            s.execute(k, t, end, 2 + k as i64).expect("accepted");
        }
    }
    lockstep(&mut culled, &mut full, end + 2.0, &mut seen);
    println!("contact kinds seen: {seen:?}");
    for kind in [
        ContactKind::GripperPiece,
        ContactKind::PieceEnvironment,
        ContactKind::ArmArm,
    ] {
        assert!(seen.contains(&kind), "no {kind:?} contact: {seen:?}");
    }
    let (steps, skipped) = culled.culling().counts();
    let (movers, within, across) = culled.culling().sizes();
    println!("culling: {skipped} of {steps} collision passes skipped; {movers} moving geoms, {within} pairs within an arm or piece, {across} across");
    assert_eq!(full.culling().counts(), (0, 0), "culling off");
    assert_eq!(full.culling().sizes(), (0, 0, 0), "culling off");
    assert!(steps > 1000 && skipped > steps / 4, "{skipped} of {steps}");
}

#[test]
fn segment_distance_is_that_of_the_closest_points() {
    let d = |p0, p1, q0, q1| segment_distance(p0, p1, q0, q1);
    // Crossing at right angles, 1 apart.
    assert!(
        (d(
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 1.0],
            [0.0, 1.0, 1.0]
        ) - 1.0)
            .abs()
            < 1e-12
    );
    // Parallel, overlapping: the gap.
    assert!(
        (d(
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.5, 0.0],
            [3.0, 0.5, 0.0]
        ) - 0.5)
            .abs()
            < 1e-12
    );
    // Collinear, apart: end to end.
    assert!(
        (d(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
            [4.0, 0.0, 0.0]
        ) - 2.0)
            .abs()
            < 1e-12
    );
    // A point (degenerate segment) beside a segment's end.
    assert!(
        (d(
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, 1.0, 0.0]
        ) - 2f64.sqrt())
        .abs()
            < 1e-12
    );
}
