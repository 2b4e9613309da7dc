//! The crate's benchmarks for `tma bench`: time to a proven optimum on
//! seeded synthetic tasks ([`crate::synthetic`]), set-up outside the timed
//! closure. Each repetition cycles through 16 instances so the median is not
//! one lucky task.

use crate::crbilp::crbilp;
use crate::enumerate;
use crate::milp::Subtours;
use crate::oracle::{Collision, CollisionVerdict};
use crate::planner::{bilp, rbilp, Options};
use crate::problem::{Objective, Problem};
use crate::sequence::Sequence;
use crate::space::Space;
use crate::synthetic::SyntheticCell;
use tma_bench::Bench;

const INSTANCES: u64 = 16;

fn instances(arms: usize, pieces: usize) -> Vec<Problem> {
    let cell = SyntheticCell::with_arms(arms);
    (0..INSTANCES)
        .map(|s| cell.generate(pieces, 1000 + s))
        .collect()
}

fn solver_bench(
    name: &'static str,
    what: &'static str,
    arms: usize,
    pieces: usize,
    objective: Objective,
    distance: bool,
) -> Bench {
    let options = Options {
        objective,
        ..Options::default()
    };
    bench_with(name, what, arms, pieces, options, distance)
}

fn mtz(name: &'static str, what: &'static str, arms: usize, pieces: usize) -> Bench {
    let mut options = Options::default();
    options.solver.subtours = Subtours::Mtz;
    bench_with(name, what, arms, pieces, options, false)
}

fn bench_with(
    name: &'static str,
    what: &'static str,
    arms: usize,
    pieces: usize,
    options: Options,
    distance: bool,
) -> Bench {
    let problems = instances(arms, pieces);
    let mut next = 0usize;
    Bench::new(name, what, move || {
        let pb = &problems[next % problems.len()];
        next += 1;
        let r = if distance {
            bilp(pb, &options)
        } else {
            rbilp(pb, &options)
        };
        // Our own instances: a failure is a bug the benchmark must not hide.
        if let Err(e) = std::hint::black_box(r) {
            panic!("{name}: {e}");
        }
    })
}

/// CR-BILP with an oracle that rejects the first `colliding` sequences: the
/// no-good cuts go into the one HiGHS model, so this is one build and
/// `colliding + 1` solves (fewer when the task has fewer sequences); no
/// repair checks (they would be the oracle's next sequences). An
/// instance whose feasible space or count fails is the benchmark's set-up
/// error ([`Bench::from_setup`]), reported under its name.
fn crbilp_bench(name: &'static str, what: &'static str, pieces: usize, colliding: usize) -> Bench {
    let mut options = Options::default();
    options.limits.repairs = 0;
    let problems: Result<Vec<(Problem, usize)>, String> = instances(2, pieces)
        .into_iter()
        .enumerate()
        .map(|(i, pb)| {
            let count = Space::new(&pb, true, options.balance)
                .and_then(|space| enumerate::count(&space, options.enumeration_limit))
                .map_err(|e| format!("instance {i}: {e}"))?;
            let expected = (colliding + 1).min(usize::try_from(count).unwrap_or(usize::MAX));
            Ok((pb, expected))
        })
        .collect();
    let run = problems.map(|problems| {
        let mut next = 0usize;
        move || {
            let (pb, expected) = &problems[next % problems.len()];
            next += 1;
            let mut checks = 0;
            let mut oracle = |_: &Sequence| {
                checks += 1;
                if checks > colliding {
                    return CollisionVerdict::Free;
                }
                CollisionVerdict::Collision(vec![Collision::unkeyed(
                    0,
                    ("arm0".into(), "arm1".into()),
                    0.0,
                    0.0,
                    ("link_7".into(), "link_7".into()),
                )])
            };
            match std::hint::black_box(crbilp(pb, &options, &mut oracle)) {
                Ok(plan) if plan.iterations == *expected => {}
                other => panic!("{name}: expected {expected} iterations: {other:?}"),
            }
        }
    });
    Bench::from_setup(name, what, run)
}

/// The task planner's benchmarks.
pub fn benches() -> Vec<Bench> {
    use Objective::{Makespan, Total};
    vec![
        solver_bench(
            "bilp_4",
            "BILP, 4 pieces, 2 arms: build + solve to optimum",
            2,
            4,
            Total,
            true,
        ),
        solver_bench(
            "rbilp_4",
            "R-BILP, 4 pieces, 2 arms: build + solve to optimum",
            2,
            4,
            Total,
            false,
        ),
        solver_bench("rbilp_10", "R-BILP, 10 pieces, 2 arms", 2, 10, Total, false),
        solver_bench("rbilp_15", "R-BILP, 15 pieces, 2 arms", 2, 15, Total, false),
        solver_bench("rbilp_20", "R-BILP, 20 pieces, 2 arms", 2, 20, Total, false),
        solver_bench(
            "rbilp_12_k3",
            "R-BILP, 12 pieces, 3 arms",
            3,
            12,
            Total,
            false,
        ),
        solver_bench(
            "rbilp_12_k4",
            "R-BILP, 12 pieces, 4 arms",
            4,
            12,
            Total,
            false,
        ),
        mtz(
            "rbilp_10_mtz",
            "R-BILP with MTZ instead of subtour cuts, 10 pieces, 2 arms",
            2,
            10,
        ),
        mtz(
            "rbilp_15_mtz",
            "R-BILP with MTZ instead of subtour cuts, 15 pieces, 2 arms",
            2,
            15,
        ),
        crbilp_bench(
            "crbilp_4_x5",
            "CR-BILP, 4 pieces, 2 arms, 5 colliding sequences then a free one",
            4,
            5,
        ),
        crbilp_bench(
            "crbilp_10_x5",
            "CR-BILP, 10 pieces, 2 arms, 5 colliding sequences then a free one",
            10,
            5,
        ),
        solver_bench(
            "makespan_4",
            "makespan MILP, 4 pieces, 2 arms",
            2,
            4,
            Makespan,
            false,
        ),
        solver_bench(
            "makespan_8",
            "makespan MILP, 8 pieces, 2 arms",
            2,
            8,
            Makespan,
            false,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_benchmark_sets_up() {
        for b in benches() {
            assert_eq!(b.check(), Ok(()), "{}", b.name);
        }
    }
}
