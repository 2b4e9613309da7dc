//! Sleeping pieces on the generated cell (`physics::resting`): they sleep where
//! the table holds them, keep reporting their table contacts, and wake when
//! something touches them.

mod common;

use tma_sim_bridge::physics::{CellSim, ContactKind, SimOptions};

fn sim(sleep: bool) -> CellSim {
    let options = SimOptions {
        resting_pieces_sleep: sleep,
        ..SimOptions::default()
    };
    let cell = common::cell();
    common::generated(&cell, &common::slots_task(&cell), options)
}

fn poses(s: &CellSim) -> Vec<([f64; 3], [f64; 4])> {
    (0..s.layout().pieces.len())
        .map(|p| s.piece_pose(p).expect("pose"))
        .collect()
}

#[test]
fn resting_pieces_sleep_where_the_table_holds_them_and_keep_their_table_contacts() {
    let (mut asleep, mut awake) = (sim(true), sim(false));
    asleep.run_until(1.0).expect("run");
    awake.run_until(1.0).expect("run");
    let n = asleep.layout().pieces.len();
    assert!((0..n).all(|p| asleep.piece_asleep(p)), "all pieces sleep");
    assert!((0..n).all(|p| !awake.piece_asleep(p)), "sleeping is off");
    let at_one = poses(&asleep);
    asleep.run_until(3.0).expect("run");
    awake.run_until(3.0).expect("run");
    assert_eq!(
        poses(&asleep),
        at_one,
        "a sleeping piece does not move at all"
    );
    let mut worst: f64 = 0.0;
    for ((p, _), (q, _)) in poses(&asleep).iter().zip(poses(&awake)) {
        worst = worst.max(common::max_abs_diff(p, &q));
    }
    println!("sleeping vs awake pieces after 3 s: {worst:.2e} m");
    assert!(worst < 1e-5, "sleeping pieces {worst} m from awake ones");
    // The arms hold home and touch nothing: no contact is computed at all,
    // while the table contacts of the pieces are still reported.
    assert_eq!(asleep.data().ncon(), 0);
    let resting = |s: &CellSim| {
        s.contacts()
            .iter()
            .filter(|c| c.kind == ContactKind::PieceEnvironment)
            .count()
    };
    assert_eq!(resting(&asleep), resting(&awake));
    assert!(
        resting(&asleep) >= 3 * n,
        "{} table contacts",
        resting(&asleep)
    );
}

#[test]
fn a_piece_dropped_on_a_sleeping_one_wakes_it_and_both_end_up_resting() {
    let mut s = sim(true);
    s.run_until(1.0).expect("settle");
    assert!(s.piece_asleep(0) && s.piece_asleep(1));
    let (base, quat) = s.piece_pose(0).expect("pose");
    let height = 0.06;
    s.set_piece_pose(1, [base[0], base[1], base[2] + height + 0.02], quat)
        .expect("above piece 0");
    let mut woke = false;
    while s.time() < 2.5 {
        s.step().expect("step");
        woke |= !s.piece_asleep(0);
    }
    assert!(woke, "the falling piece woke the one below");
    let (below, _) = s.piece_pose(0).expect("pose");
    let (above, _) = s.piece_pose(1).expect("pose");
    println!(
        "piece below moved {:.2e} m; piece above rests at dz {:.4} m",
        common::max_abs_diff(&below, &base),
        above[2] - below[2]
    );
    assert!(
        common::max_abs_diff(&below, &base) < 1e-3,
        "the table holds the woken piece: {below:?} from {base:?}"
    );
    assert!(
        (above[2] - below[2] - height).abs() < 2e-3,
        "stacked: {above:?} on {below:?}"
    );
    assert!(
        !s.piece_asleep(0) && !s.piece_asleep(1),
        "pieces touching each other stay awake"
    );
}
