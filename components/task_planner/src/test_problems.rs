//! Hand-made test problems of the public API: invalid BILP results, unreachable
//! pieces, the balance rule, the dispatcher and more than two arms.

use crate::problem::{Arc, ArmInput, CostTable, Problem, Reach};
use crate::synthetic::SyntheticCell;
use crate::{
    baseline, bilp, plan, rbilp, Algorithm, BalanceRule, Baseline, CollisionVerdict, Objective,
    Options, PlanError, Sequence, UnreachableSide,
};

/// Two arms, `p` pieces, every cost 1 (time) / 1 (distance).
fn flat(p: usize) -> Problem {
    let arm = |n: &str| ArmInput {
        name: n.into(),
        reach: Reach::all(p),
        time: CostTable::from_fn(p, |_| 1.0),
        distance: Some(CostTable::from_fn(p, |_| 1.0)),
    };
    Problem {
        pieces: (1..=p as u32).collect(),
        arms: vec![arm("left"), arm("right")],
    }
}

#[test]
fn bilp_with_an_unreachable_assignment_is_reported_invalid() {
    let mut pb = flat(2);
    // Piece 1 is very close to the left arm in distance, but the left arm cannot reach its place.
    if let Some(d) = pb.arms[0].distance.as_mut() {
        *d = CostTable::from_fn(2, |a| match a {
            Arc::HomeToPick(0) | Arc::PickToPlace(0) | Arc::PlaceToHome(0) => 0.01,
            _ => 5.0,
        });
    }
    pb.arms[0].reach.place[0] = false;
    pb.arms[0].time.home_to_pick[0] = f64::NAN;
    let b = bilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.sequence.arms[0].pieces, vec![1]);
    assert!(!b.valid && !b.sequence.valid);
    assert_eq!(b.sequence.unreachable, vec![("left".to_string(), 1)]);
    assert!(
        b.sequence.estimated_total_s.is_nan(),
        "no time estimate for an unreachable motion"
    );
    // R-BILP on the same task respects reachability.
    let r = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.valid);
    assert_eq!(r.sequence.arms[1].pieces, vec![1]);
}

#[test]
fn unreachable_piece_names_the_piece_and_the_side() {
    let sides = [
        UnreachableSide::Pick,
        UnreachableSide::Place,
        UnreachableSide::PickAndPlaceBySameArm,
    ];
    for side in sides {
        let mut pb = flat(3);
        match side {
            UnreachableSide::Pick => {
                pb.arms[0].reach.pick[1] = false;
                pb.arms[1].reach.pick[1] = false;
            }
            UnreachableSide::Place => {
                pb.arms[0].reach.place[1] = false;
                pb.arms[1].reach.place[1] = false;
                pb.arms[0].reach.pick[1] = true;
            }
            UnreachableSide::PickAndPlaceBySameArm => {
                pb.arms[0].reach.pick[1] = true;
                pb.arms[0].reach.place[1] = false;
                pb.arms[1].reach.pick[1] = false;
                pb.arms[1].reach.place[1] = true;
            }
        }
        let err = rbilp(&pb, &Options::default()).unwrap_err();
        assert_eq!(err, PlanError::Unreachable { piece: 2, side });
        assert!(err.to_string().contains("piece 2"), "{err}");
        assert_eq!(
            baseline(&pb, Baseline::Best, &Options::default()).unwrap_err(),
            err
        );
        // BILP ignores reachability and still plans, flagged invalid.
        let b = bilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
        assert!(!b.valid);
    }
}

#[test]
fn balance_is_dropped_when_one_arm_must_take_most_pieces() {
    let mut pb = flat(4);
    for i in 0..3 {
        pb.arms[1].reach.pick[i] = false;
    }
    let auto = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(auto.balance_cap, None);
    assert!(auto.sequence.arms[0].pieces.len() >= 3);
    let tight = rbilp(
        &pb,
        &Options {
            balance: BalanceRule::Tightest,
            ..Options::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(tight.balance_cap, Some(3));
    let strict = rbilp(
        &pb,
        &Options {
            balance: BalanceRule::Strict,
            ..Options::default()
        },
    );
    assert_eq!(strict.unwrap_err(), PlanError::BalanceInfeasible { cap: 2 });
    let off = rbilp(
        &pb,
        &Options {
            balance: BalanceRule::Off,
            ..Options::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(off.balance_cap, None);
    // Balanced when possible: 4 equal pieces split 2/2.
    let even = rbilp(&flat(4), &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(even.balance_cap, Some(2));
    assert!(even.sequence.arms.iter().all(|a| a.pieces.len() == 2));
}

#[test]
fn dispatcher_fills_the_report_fields() {
    let pb = SyntheticCell::default().generate(4, 3);
    let o = Options::default();
    let r = plan(&pb, Algorithm::RBilp, &o, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((r.iterations, r.collision_free), (1, None));
    assert!((r.objective_value - r.sequence.estimated_total_s).abs() < 1e-9);
    assert!(r.sequence.makespan_s <= r.sequence.estimated_total_s);
    let best = plan(&pb, Algorithm::Bseq, &o, None).unwrap_or_else(|e| panic!("{e}"));
    let worst = plan(&pb, Algorithm::Wseq, &o, None).unwrap_or_else(|e| panic!("{e}"));
    let rand = plan(&pb, Algorithm::Rseq, &o, None).unwrap_or_else(|e| panic!("{e}"));
    assert!((best.objective_value - r.objective_value).abs() < 1e-6);
    assert!(
        best.objective_value <= rand.objective_value
            && rand.objective_value <= worst.objective_value
    );
    let n = best.feasible_sequences.unwrap_or(0);
    assert!((1..=120).contains(&n), "{n}");
    assert_eq!(
        plan(&pb, Algorithm::CrBilp, &o, None).unwrap_err(),
        PlanError::MissingOracle
    );
    // An oracle given to R-BILP checks the result once.
    let mut colliding = |_: &Sequence| CollisionVerdict::Unavailable {
        reason: "GMP timed out after 5 s".into(),
    };
    let err = plan(&pb, Algorithm::CrBilp, &o, Some(&mut colliding)).unwrap_err();
    assert!(
        matches!(err, PlanError::Oracle { iteration: 1, .. }),
        "{err}"
    );
    // A forced metric: R-BILP over distances agrees with BSEQ over distances.
    let d = Options {
        metric: Some(crate::Metric::Distance),
        ..o
    };
    let rd = plan(&pb, Algorithm::RBilp, &d, None).unwrap_or_else(|e| panic!("{e}"));
    let bd = plan(&pb, Algorithm::Bseq, &d, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rd.metric, crate::Metric::Distance);
    assert!((rd.objective_value - bd.objective_value).abs() < 1e-9);
    let mut free = |_: &Sequence| CollisionVerdict::Free;
    let checked =
        plan(&pb, Algorithm::RBilp, &o, Some(&mut free)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(checked.collision_free, Some(true));
}

#[test]
fn three_and_four_arms_on_a_longer_cell() {
    for arms in [3, 4] {
        let cell = SyntheticCell::with_arms(arms);
        for seed in 0..3 {
            let pb = cell.generate(8, seed);
            for objective in [Objective::Total, Objective::Makespan] {
                let o = Options {
                    objective,
                    ..Options::default()
                };
                let r = rbilp(&pb, &o).unwrap_or_else(|e| panic!("{arms} arms: {e}"));
                let b = baseline(&pb, Baseline::Best, &o).unwrap_or_else(|e| panic!("{e}"));
                assert!(
                    (r.objective_value - b.objective_value).abs() < 1e-6,
                    "{arms} arms seed {seed} {objective:?}"
                );
                assert_eq!(r.sequence.arms.len(), arms);
            }
        }
    }
}

#[test]
fn makespan_objective_never_loses_to_total_on_makespan() {
    let cell = SyntheticCell::default();
    for seed in 0..5 {
        let pb = cell.generate(6, seed);
        let total = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
        let mk = rbilp(
            &pb,
            &Options {
                objective: Objective::Makespan,
                ..Options::default()
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(mk.sequence.makespan_s <= total.sequence.makespan_s + 1e-9);
        assert!(total.sequence.estimated_total_s <= mk.sequence.estimated_total_s + 1e-9);
        assert!((mk.objective_value - mk.sequence.makespan_s).abs() < 1e-9);
    }
}
