//! The safe-point study (issue #15 item 3): the paper compares three
//! safe-point searches of its hybrid strategy — binary 0.66 s, exponential
//! 0.99 s, linear 2.90 s mean time to find the safe point (MoveIt
//! trajectories). Here the three run on the real motion planners'
//! trajectories, on exactly the rounds the hybrid strategy resolves with a
//! safe point:
//!
//! * [`study`]: one executed sequence → a [`SafePointSample`] per colliding
//!   round and search (wall time of the search alone, predicate evaluations,
//!   the safe point);
//! * [`table`]: the "Safe-point study" section of `tables.md`, beside the
//!   paper's means;
//! * [`benches`]: `safe_point_mp_{linear,binary,exponential}` (one colliding
//!   round of a 4-piece configuration) and `collision_verification_mp_4`, the
//!   motion-planner counterparts of the GMP crate's SimplePlanner benchmarks.

use crate::experiment::stats::{mean, quantile};
use crate::pipeline::oracle::task_sequence;
use crate::pipeline::{Session, Task};
use anyhow::{bail, Context};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tma_bench::Bench;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_global_motion_planner::{
    attempt_safe_point, hybrid_with, plan_rounds, predict_rounds, verify_rounds, PieceTask,
    RoundPlan, SafePointAttempt, SafePointOptions, SafePointSearch, StrategyOptions,
};
use tma_task_planner::{Algorithm, Objective, Plan};

/// One search of one round that needed a safe point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafePointSample {
    /// The round (index into the sequence's rounds).
    pub round: usize,
    /// The round's first collision under simultaneous execution, s.
    pub collision_s: f64,
    /// Candidates per arm order (`0, h, …` before the collision).
    pub candidates: usize,
    /// The search.
    pub search: SafePointSearch,
    /// Wall time of one search, µs (mean of `runs` back-to-back runs).
    pub time_us: f64,
    /// Runs the time was measured over ([`MIN_TIMED`]).
    pub runs: usize,
    /// Predicate evaluations, over both arm orders when the first had none.
    pub evaluations: usize,
    /// Whether the search found a safe point.
    pub found: bool,
    /// The safe point, s into the round (NaN when none was found).
    pub at_s: f64,
}

/// A search shorter than this is repeated until the repetitions together
/// last this long, and its time is the mean per run (the clock's resolution
/// and `Instant::now`'s cost then stay below 0.1 %).
pub const MIN_TIMED: Duration = Duration::from_millis(1);

/// At most this many repetitions of one search.
const MAX_RUNS: usize = 1000;

/// The paper's mean time to find the safe point per search, s (§4, five
/// configurations, MoveIt trajectories).
pub const PAPER_MEAN_S: [(SafePointSearch, f64); 3] = [
    (SafePointSearch::Binary, 0.66),
    (SafePointSearch::Exponential, 0.99),
    (SafePointSearch::Linear, 2.90),
];

/// `plan`'s rounds as the session's motion planners plan them (the cached
/// trajectories `Session::execute` runs on).
fn mp_rounds(session: &Session, plan: &Plan) -> anyhow::Result<RoundPlan> {
    let task = session.task;
    if !plan.valid {
        bail!("the sequence cannot be executed (an arm cannot handle a piece)");
    }
    let by_id: HashMap<u32, PieceTask> = task.pieces.iter().map(|p| (p.id, *p)).collect();
    let seq = task_sequence(&task.cell, &plan.sequence, &by_id)?;
    Ok(plan_rounds(&task.cell, &seq, session.planner())?)
}

/// `attempt` timed: its result, the wall time per run (µs) and the runs.
fn timed(mut attempt: impl FnMut() -> SafePointAttempt) -> (SafePointAttempt, f64, usize) {
    let t = Instant::now();
    let first = attempt();
    let mut runs = 1;
    while t.elapsed() < MIN_TIMED && runs < MAX_RUNS {
        std::hint::black_box(attempt());
        runs += 1;
    }
    (first, t.elapsed().as_secs_f64() * 1e6 / runs as f64, runs)
}

/// Every safe-point search on every round of `plan` the hybrid strategy
/// needs a safe point for. The rounds are planned by the session's cached
/// motion planners (the trajectories the experiment executes), then the
/// hybrid strategy itself runs ([`hybrid_with`]): on each round its round
/// check finds colliding, all of [`SafePointSearch::ALL`] are timed on the
/// same pair (the search alone, [`attempt_safe_point`]: candidates, both
/// predicates, both arm orders if needed; repeated as [`MIN_TIMED`] says),
/// and the hybrid continues with `opts`' search, so the later rounds are the
/// ones it executes (a round without a safe point falls back as in the
/// hybrid, possibly parking an arm). An error of the hybrid (a motion it
/// cannot plan, its final check of the whole plan) is the study's error.
/// Times are wall clock in this process: other work on the machine
/// (parallel configurations) adds to them.
pub fn study(
    session: &Session,
    plan: &Plan,
    opts: &StrategyOptions,
) -> anyhow::Result<Vec<SafePointSample>> {
    let rounds = mp_rounds(session, plan)?;
    let cell = &session.task.cell;
    let mut samples = Vec::new();
    hybrid_with(cell, session.planner(), &rounds, &mut |r, pair, c| {
        let mut chosen = None;
        for search in SafePointSearch::ALL {
            let o = SafePointOptions {
                search,
                ..opts.safe_point
            };
            let (a, time_us, runs) = timed(|| attempt_safe_point(cell, pair, c.time_s, &o));
            samples.push(SafePointSample {
                round: r,
                collision_s: c.time_s,
                candidates: a.candidates,
                search,
                time_us,
                runs,
                evaluations: a.evaluations,
                found: a.found.is_some(),
                at_s: a.found.map_or(f64::NAN, |sp| sp.at_s),
            });
            if search == opts.safe_point.search {
                chosen = a.found;
            }
        }
        chosen
    })
    .context("the hybrid strategy of the safe-point study")?;
    Ok(samples)
}

fn ms(us: f64) -> String {
    if us.is_finite() {
        format!("{:.3}", us / 1e3)
    } else {
        "–".into()
    }
}

/// The "Safe-point study" section of `tables.md`: per search the rounds,
/// time to find the safe point (mean / median / p90 / max, ms), predicate
/// evaluations, safe points found, and the paper's mean beside ours.
pub fn table(samples: &[SafePointSample]) -> String {
    let mut out = String::from("## Safe-point study\n\n");
    let _ = writeln!(
        out,
        "Ours: the search alone (both predicates, both arm orders if needed) on the motion planners' already planned trajectories of every round the hybrid strategy resolved, in process, candidates at the hybrid's spacing (0.1 s unless set). The paper's: MoveIt trajectories, per safe point, on its own machine (five configurations).\n"
    );
    if samples.is_empty() {
        let _ = writeln!(out, "No executed round needed a safe point.\n");
        return out;
    }
    let _ = writeln!(
        out,
        "| search | rounds | mean ms | median ms | p90 ms | max ms | mean evaluations | max evaluations | found | mean safe point s | paper mean s |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    for search in SafePointSearch::ALL {
        let of: Vec<&SafePointSample> = samples.iter().filter(|s| s.search == search).collect();
        let mut t: Vec<f64> = of.iter().map(|s| s.time_us).collect();
        t.sort_by(f64::total_cmp);
        let ev: Vec<f64> = of.iter().map(|s| s.evaluations as f64).collect();
        let at: Vec<f64> = of.iter().filter(|s| s.found).map(|s| s.at_s).collect();
        let paper = PAPER_MEAN_S.iter().find(|p| p.0 == search).map(|p| p.1);
        let paper = paper.map_or("–".into(), |p| format!("{p:.2}"));
        if of.is_empty() {
            let _ = writeln!(
                out,
                "| {} | 0 |{} {paper} |",
                search.name(),
                " – |".repeat(8)
            );
            continue;
        }
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} |",
            search.name(),
            of.len(),
            ms(mean(&t)),
            ms(quantile(&t, 0.5)),
            ms(quantile(&t, 0.9)),
            ms(t.last().copied().unwrap_or(f64::NAN)),
            mean(&ev),
            of.iter().map(|s| s.evaluations).max().unwrap_or(0),
            of.iter().filter(|s| s.found).count(),
            if at.is_empty() {
                "–".into()
            } else {
                format!("{:.2}", mean(&at))
            },
            paper,
        );
    }
    let _ = writeln!(out);
    out
}

const SEARCHES: [(&str, SafePointSearch); 3] = [
    ("safe_point_mp_linear", SafePointSearch::Linear),
    ("safe_point_mp_binary", SafePointSearch::Binary),
    ("safe_point_mp_exponential", SafePointSearch::Exponential),
];
const SAFE_POINT: &str = "hybrid safe point of a colliding round of a random 4-piece R-BILP sequence, motion-planner trajectories (0.1 s candidates)";
const VERIFICATION: (&str, &str) = (
    "collision_verification_mp_4",
    "verify a collision-free 4-piece R-BILP sequence (every round) under simultaneous execution, motion-planner trajectories already planned (cached)",
);

/// Seeds tried for the benchmarks' cases.
const SEEDS: u64 = 30;

/// The benchmarks' cases: from the first seeds' 4-piece scenarios, the
/// R-BILP sequences' rounds on the motion planners, the first with a
/// colliding round (which, with the collision time) and the first collision-free one.
type Cases = (Option<(RoundPlan, usize, f64)>, Option<RoundPlan>);

fn cases(cell: &Arc<Cell>) -> Cases {
    let (mut colliding, mut free) = (None, None);
    for seed in 0..SEEDS {
        if colliding.is_some() && free.is_some() {
            break;
        }
        let Ok(task) = Scenario::random(cell, 4, seed)
            .map_err(anyhow::Error::from)
            .and_then(|s| Task::new(cell.clone(), &s))
        else {
            continue;
        };
        let session = task.session();
        let Ok(rounds) = session
            .plan(Algorithm::RBilp, Objective::Total, 0, false)
            .and_then(|p| mp_rounds(&session, &p))
        else {
            continue;
        };
        let hit = predict_rounds(cell, &rounds)
            .into_iter()
            .enumerate()
            .find_map(|(r, c)| c.map(|c| (r, c.time_s)));
        match hit {
            Some((r, t)) if colliding.is_none() => colliding = Some((rounds, r, t)),
            None if free.is_none() => free = Some(rounds),
            _ => {}
        }
    }
    (colliding, free)
}

/// This file's benchmarks: the three searches and the collision check on
/// motion-planner trajectories; set-up (estimates, R-BILP, the rounds)
/// happens once, outside the measured closures.
pub fn benches() -> Vec<Bench> {
    let models = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"));
    let names = SEARCHES
        .iter()
        .map(|s| (s.0, SAFE_POINT))
        .chain([VERIFICATION]);
    let cell = match Cell::load(models) {
        Ok(c) => Arc::new(c),
        Err(e) => return names.map(|(n, w)| Bench::failed(n, w, &e)).collect(),
    };
    let (colliding, free) = cases(&cell);
    let colliding = colliding.map(Arc::new);
    let mut out = Vec::new();
    for (name, search) in SEARCHES {
        let o = SafePointOptions {
            search,
            ..SafePointOptions::default()
        };
        let c = cell.clone();
        let setup = colliding
            .clone()
            .map(|case| {
                move || {
                    let (rounds, r, t) = &*case;
                    std::hint::black_box(attempt_safe_point(&c, &rounds.rounds[*r], *t, &o));
                }
            })
            .ok_or(format!(
                "no colliding round in the R-BILP sequences of the 4-piece scenarios of seeds 0..{SEEDS}"
            ));
        out.push(Bench::from_setup(name, SAFE_POINT, setup));
    }
    let c = cell.clone();
    let setup = free
        .map(|rounds| {
            move || {
                std::hint::black_box(verify_rounds(&c, &rounds));
            }
        })
        .ok_or(format!(
            "no collision-free R-BILP sequence in the 4-piece scenarios of seeds 0..{SEEDS}"
        ));
    out.push(Bench::from_setup(VERIFICATION.0, VERIFICATION.1, setup));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_global_motion_planner::{Resolution, Strategy};

    fn cell() -> Arc<Cell> {
        let models = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"));
        Arc::new(Cell::load(models).unwrap_or_else(|e| panic!("the committed cell: {e}")))
    }

    fn options(search: SafePointSearch) -> StrategyOptions {
        crate::pipeline::strategy_options(search)
    }

    /// The first seed's 4-piece task whose R-BILP sequence collides in two
    /// rounds under simultaneous execution (the hybrid resolves one, goes on,
    /// resolves another), with that plan.
    fn colliding_task(cell: &Arc<Cell>) -> (u64, Task, Plan) {
        for seed in 0..SEEDS {
            let scenario = Scenario::random(cell, 4, seed).unwrap_or_else(|e| panic!("{e}"));
            let task = Task::new(cell.clone(), &scenario).unwrap_or_else(|e| panic!("{e:#}"));
            let session = task.session();
            let plan = session
                .plan(Algorithm::RBilp, Objective::Total, 0, false)
                .unwrap_or_else(|e| panic!("seed {seed}: {e:#}"));
            let collides = plan.valid
                && mp_rounds(&session, &plan)
                    .map(|r| predict_rounds(cell, &r).iter().flatten().count() >= 2)
                    .unwrap_or(false);
            drop(session);
            if collides {
                return (seed, task, plan);
            }
        }
        panic!("no 4-piece R-BILP sequence of seeds 0..{SEEDS} collides in two rounds");
    }

    #[test]
    fn every_search_runs_on_each_round_the_hybrid_resolves_and_agrees_with_it() {
        let cell = cell();
        let (seed, task, plan) = colliding_task(&cell);
        let session = task.session();
        let rounds = mp_rounds(&session, &plan).unwrap_or_else(|e| panic!("{e:#}"));
        let first_hit = predict_rounds(&cell, &rounds)
            .into_iter()
            .enumerate()
            .find_map(|(r, c)| c.map(|c| (r, c.time_s)));
        let h = SafePointOptions::default().resolution_s;
        for continue_with in SafePointSearch::ALL {
            let opts = options(continue_with);
            let samples = study(&session, &plan, &opts).unwrap_or_else(|e| panic!("{e:#}"));
            assert!(
                !samples.is_empty() && samples.len().is_multiple_of(3),
                "seed {seed}: {samples:?}"
            );
            // The first colliding round of the plan is the first studied one.
            assert_eq!(
                Some((samples[0].round, samples[0].collision_s)),
                first_hit,
                "seed {seed}"
            );
            for round in samples.chunks(3) {
                let searches: Vec<_> = round.iter().map(|s| s.search).collect();
                assert_eq!(searches, SafePointSearch::ALL, "{round:?}");
                let n = round[0].candidates;
                for s in round {
                    assert_eq!(
                        (s.round, s.collision_s, s.candidates),
                        (round[0].round, round[0].collision_s, n)
                    );
                    assert!(
                        s.runs >= 1 && s.time_us > 0.0 && s.evaluations >= 1,
                        "{s:?}"
                    );
                    assert_eq!(s.found, s.at_s.is_finite(), "{s:?}");
                    if s.found {
                        let i = s.at_s / h;
                        assert!(
                            (i - i.round()).abs() < 1e-9 && i.round() < n as f64,
                            "{s:?}"
                        );
                        assert!(s.at_s < s.collision_s, "{s:?}");
                    }
                }
                // Linear walks back from the last candidate, one order then
                // the other: exactly n − index evaluations (plus n when the
                // first order had no safe candidate), 2n when none.
                let lin = &round[0];
                let idx = (lin.at_s / h).round() as usize;
                let want = if lin.found {
                    [n - idx, 2 * n - idx]
                } else {
                    [2 * n; 2]
                };
                assert!(want.contains(&lin.evaluations), "{lin:?}");
                // Binary: at most 2 + ⌈log2 n⌉ per order.
                let log = (n as f64).log2().ceil() as usize;
                assert!(round[1].evaluations <= 2 * (2 + log), "{:?}", round[1]);
            }
            // The hybrid strategy executed with the same search resolves the
            // same rounds with the same safe points (its plan is verified
            // collision-free as a whole, so these safe points are safe).
            let planned = session
                .execute(&plan, Strategy::Hybrid, &opts)
                .unwrap_or_else(|e| panic!("seed {seed}: {e:#}"));
            let p = &planned.plan;
            let studied: Vec<&SafePointSample> = samples
                .iter()
                .filter(|s| s.search == continue_with)
                .collect();
            let resolved: Vec<usize> = (0..p.resolutions.len())
                .filter(|&r| p.resolutions[r].is_some())
                .collect();
            assert_eq!(
                studied.iter().map(|s| s.round).collect::<Vec<_>>(),
                resolved,
                "{continue_with:?}"
            );
            for s in studied {
                let c = p.predicted[s.round].as_ref().map(|c| c.time_s);
                assert_eq!(c, Some(s.collision_s), "{s:?}");
                match &p.resolutions[s.round] {
                    Some(Resolution::SafePoint {
                        at_s, evaluations, ..
                    }) => assert_eq!(
                        (s.found, *at_s, *evaluations),
                        (true, s.at_s, s.evaluations)
                    ),
                    Some(Resolution::Alone { .. }) => assert!(!s.found, "{s:?}"),
                    other => panic!("round {}: {other:?}", s.round),
                }
            }
        }
    }

    fn sample(
        search: SafePointSearch,
        time_us: f64,
        evaluations: usize,
        at_s: f64,
    ) -> SafePointSample {
        SafePointSample {
            round: 0,
            collision_s: 3.0,
            candidates: 30,
            search,
            time_us,
            runs: 1,
            evaluations,
            found: at_s.is_finite(),
            at_s,
        }
    }

    #[test]
    fn the_table_gives_each_searchs_statistics_beside_the_papers_mean() {
        let b = SafePointSearch::Binary;
        let samples = [
            sample(b, 1000.0, 4, 1.0),
            sample(b, 2000.0, 6, 2.0),
            sample(b, 6000.0, 8, f64::NAN),
            sample(SafePointSearch::Linear, 500.0, 30, 2.5),
        ];
        let t = table(&samples);
        assert!(t.starts_with("## Safe-point study\n"), "{t}");
        let row = |name: &str| {
            t.lines()
                .find(|l| l.starts_with(&format!("| {name} |")))
                .unwrap_or_else(|| panic!("no {name} row in\n{t}"))
                .to_string()
        };
        // Times 1, 2, 6 ms: mean 3, median 2, p90 5.2, max 6; evaluations
        // mean 6, max 8; 2 found, their safe points' mean 1.5 s.
        assert_eq!(
            row("binary"),
            "| binary | 3 | 3.000 | 2.000 | 5.200 | 6.000 | 6.0 | 8 | 2 | 1.50 | 0.66 |"
        );
        assert_eq!(
            row("linear"),
            "| linear | 1 | 0.500 | 0.500 | 0.500 | 0.500 | 30.0 | 30 | 1 | 2.50 | 2.90 |"
        );
        assert_eq!(
            row("exponential"),
            "| exponential | 0 | – | – | – | – | – | – | – | – | 0.99 |"
        );
        assert!(
            t.contains("Ours: the search alone") && t.contains("MoveIt"),
            "{t}"
        );
        assert!(table(&[]).contains("No executed round needed a safe point"));
    }

    #[test]
    fn the_benchmarks_are_set_up_on_the_committed_cell() {
        let b = benches();
        let names: Vec<_> = b.iter().map(|b| b.name).collect();
        assert_eq!(
            names,
            [
                "safe_point_mp_linear",
                "safe_point_mp_binary",
                "safe_point_mp_exponential",
                "collision_verification_mp_4"
            ]
        );
        for x in &b {
            assert!(x.check().is_ok(), "{:?}", x.check());
        }
    }
}
