//! The executed part of `tables.md`: the paper's Tables 2–3 (collision ×
//! processes per algorithm, hybrid and parallel) and Table 4 (total time
//! per algorithm × strategy) with the paper's definitions, and with
//! `--mujoco` the plans as MuJoCo executed them.
//!
//! The paper's Table 4 "includes both the planning time for the robotic arm
//! movements based on the TP sequence and the task simulation time"; its
//! Tables 2–3 are simulation times alone (their means are Table 4's less
//! 1.16 s hybrid and 1.01 s parallel). Ours likewise: Table 4's total is
//! planning (both motion planners' estimates, the task planner with its
//! collision checks, the GMP's strategy) plus execution (MuJoCo's executed
//! time with `--mujoco`, else the GMP's planned makespan), with the
//! execution alone beside it.

use crate::experiment::configuration::{ConfigResult, Execution, VariantRun, VARIANTS};
use crate::experiment::stats::{mean, quantile};
use std::collections::BTreeMap;
use std::fmt::Write;
use tma_global_motion_planner::Strategy;

/// The paper's Table 4 (mean total s): (label, sequential, hybrid, parallel).
const PAPER_TABLE4: [(&str, [f64; 3]); 5] = [
    ("r-bilp", [59.93, 41.31, 38.32]),
    ("cr-bilp", [59.93, 36.33, 36.33]),
    ("bseq", [59.94, 41.31, 38.32]),
    ("rseq", [61.32, 43.45, 40.16]),
    ("wseq", [62.81, 44.55, 41.22]),
];

/// One cell of the paper's Tables 2–3: configurations (`None` in Table 3,
/// which gives times only) and mean simulation time, s (`None`: no case).
type PaperCell = (Option<u32>, Option<f64>);

/// One algorithm's row of the paper's Tables 2–3: no collision with 2 and 3
/// processes, collision with 2 and 3, and the mean time.
type PaperRow = (&'static str, [PaperCell; 4], f64);

/// The paper's Table 2 (hybrid) and 3 (parallel).
const PAPER_TABLES23: [(Strategy, [PaperRow; 5]); 2] = [
    (
        Strategy::Hybrid,
        [
            (
                "r-bilp",
                [
                    (Some(533), Some(34.56)),
                    (Some(1), Some(47.53)),
                    (Some(466), Some(47.63)),
                    (Some(0), None),
                ],
                40.15,
            ),
            (
                "rseq",
                [
                    (Some(483), Some(35.62)),
                    (Some(30), Some(49.51)),
                    (Some(473), Some(49.05)),
                    (Some(14), Some(66.41)),
                ],
                42.22,
            ),
            (
                "wseq",
                [
                    (Some(490), Some(36.00)),
                    (Some(0), None),
                    (Some(424), Some(49.23)),
                    (Some(86), Some(66.86)),
                ],
                43.36,
            ),
            (
                "bseq",
                [
                    (Some(533), Some(34.56)),
                    (Some(1), Some(47.53)),
                    (Some(466), Some(47.64)),
                    (Some(0), None),
                ],
                40.15,
            ),
            (
                "cr-bilp",
                [
                    (Some(988), Some(35.21)),
                    (Some(12), Some(47.64)),
                    (Some(0), None),
                    (Some(0), None),
                ],
                35.34,
            ),
        ],
    ),
    (
        Strategy::Parallel,
        [
            (
                "r-bilp",
                [
                    (None, Some(34.57)),
                    (None, Some(55.93)),
                    (None, Some(40.68)),
                    (None, None),
                ],
                37.31,
            ),
            (
                "rseq",
                [
                    (None, Some(35.60)),
                    (None, Some(49.46)),
                    (None, Some(41.85)),
                    (None, Some(58.69)),
                ],
                39.08,
            ),
            (
                "wseq",
                [
                    (None, Some(35.97)),
                    (None, None),
                    (None, Some(42.22)),
                    (None, Some(59.19)),
                ],
                40.18,
            ),
            (
                "bseq",
                [
                    (None, Some(34.57)),
                    (None, Some(55.93)),
                    (None, Some(40.68)),
                    (None, None),
                ],
                37.31,
            ),
            (
                "cr-bilp",
                [
                    (None, Some(35.22)),
                    (None, Some(47.59)),
                    (None, None),
                    (None, None),
                ],
                35.35,
            ),
        ],
    ),
];

/// Index of `label` in [`VARIANTS`] (0 when unknown).
pub(crate) fn variant(label: &str) -> usize {
    VARIANTS.iter().position(|v| v.0 == label).unwrap_or(0)
}

/// Every run of `label` without error.
pub(crate) fn runs<'a>(results: &'a [ConfigResult], label: &str) -> Vec<&'a VariantRun> {
    let v = variant(label);
    results
        .iter()
        .filter_map(|c| c.runs.get(v))
        .filter(|r| r.error.is_none())
        .collect()
}

/// Two decimals, `–` when not finite.
pub(crate) fn fmt(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "–".into()
    }
}

/// Two decimals' share: `n (x.y %)`.
pub(crate) fn pct(n: usize, of: usize) -> String {
    format!("{n} ({:.1} %)", 100.0 * n as f64 / of.max(1) as f64)
}

/// The execution of `r` by `s`, if it was planned.
pub(crate) fn execution(r: &VariantRun, s: Strategy) -> Option<&Execution> {
    r.executions
        .iter()
        .find(|e| e.strategy == s && e.makespan_s.is_finite())
}

/// How long the execution took: MuJoCo's executed time when it ran (and
/// finished), else the planned makespan.
pub(crate) fn executed_s(e: &Execution, mujoco: bool) -> f64 {
    match (&e.mujoco, mujoco) {
        (Some(m), true) => m.executed_s,
        _ => e.makespan_s,
    }
}

/// Planning of one execution, s: the configuration's estimates, the task
/// planner's sequence and checks (its own for this strategy if it planned
/// one), the GMP's strategy.
fn planning_s(c: &ConfigResult, r: &VariantRun, e: &Execution) -> f64 {
    let (seq, check) = e
        .own
        .as_ref()
        .map_or((r.sequence_ms, r.collision_check_ms), |o| {
            (o.sequence_ms, o.collision_check_ms)
        });
    (c.estimate_ms + seq + check + e.gmp_ms) / 1e3
}

/// (configuration, run) of every run of `label` without error.
fn config_runs<'a>(
    results: &'a [ConfigResult],
    label: &str,
) -> Vec<(&'a ConfigResult, &'a VariantRun)> {
    let v = VARIANTS.iter().position(|x| x.0 == label);
    results
        .iter()
        .filter_map(|c| v.and_then(|v| c.runs.get(v)).map(|r| (c, r)))
        .filter(|(_, r)| r.error.is_none())
        .collect()
}

fn paper_cell((n, t): PaperCell) -> String {
    let n = n.map_or(String::new(), |n| {
        format!("{n} ({:.1} %) ", f64::from(n) / 10.0)
    });
    format!("{n}{}", t.map_or("–".into(), |t| format!("{t:.2} s")))
}

/// Tables 2 (hybrid) and 3 (parallel) in the paper's columns, every
/// algorithm a row, the paper's rows beneath.
pub fn tables23(out: &mut String, results: &[ConfigResult], mujoco: bool) {
    // The paper's two and three processes (rounds) for 4 pieces; with more
    // pieces, every round count that occurs.
    let mut counts: Vec<usize> = results
        .iter()
        .flat_map(|c| {
            c.runs
                .iter()
                .filter(|r| !r.executions.is_empty())
                .map(|r| r.rounds)
        })
        .filter(|&n| n > 0)
        .collect();
    counts.sort_unstable();
    counts.dedup();
    let paper = counts.iter().all(|n| [2, 3].contains(n));
    if paper {
        counts = vec![2, 3];
    }
    for (n, s) in [(2, Strategy::Hybrid), (3, Strategy::Parallel)] {
        let _ = writeln!(
            out,
            "## Table {n}: collision analysis and execution times, {} strategy\n",
            s.name()
        );
        let _ = writeln!(out, "The paper's columns: configurations whose sequence has no collision / a collision under simultaneous execution (the GMP's check), by processes (rounds), each with its share of the algorithm's configurations and their mean execution time, s ({}, planning not included, as the paper's); then the mean over all. \"not executed\": BILP's invalid sequences and plans that failed. The paper's rows (its Table {n}) follow ours.\n", if mujoco { "MuJoCo's executed time" } else { "the GMP's planned makespan" });
        let mut head = "| algorithm |".to_string();
        let mut rule = "|---|".to_string();
        for collides in [false, true] {
            for k in &counts {
                let what = if collides {
                    "collision"
                } else {
                    "no collision"
                };
                let _ = write!(head, " {what} ({k} proc.) |");
                rule.push_str("---|");
            }
        }
        let _ = writeln!(out, "{head} mean s | not executed |");
        let _ = writeln!(out, "{rule}---|---|");
        for (label, ..) in VARIANTS {
            let rs = config_runs(results, label);
            if rs.is_empty() {
                continue;
            }
            let mut row = format!("| {label} ");
            for collides in [false, true] {
                for &rounds in &counts {
                    let cell: Vec<f64> = rs
                        .iter()
                        .filter(|(_, r)| r.rounds == rounds && r.collision_free == Some(!collides))
                        .filter_map(|(_, r)| execution(r, s).map(|e| executed_s(e, mujoco)))
                        .filter(|x| x.is_finite())
                        .collect();
                    let _ = write!(
                        row,
                        "| {} {} s ",
                        pct(cell.len(), rs.len()),
                        fmt(mean(&cell))
                    );
                }
            }
            let all: Vec<f64> = rs
                .iter()
                .filter_map(|(_, r)| execution(r, s).map(|e| executed_s(e, mujoco)))
                .filter(|x| x.is_finite())
                .collect();
            let _ = writeln!(
                out,
                "{row}| {} | {} |",
                fmt(mean(&all)),
                rs.len() - all.len()
            );
        }
        if paper {
            let rows = PAPER_TABLES23.iter().find(|t| t.0 == s).map(|t| t.1);
            for (label, cells, m) in rows.into_iter().flatten() {
                // The paper's order is no collision 2, 3, collision 2, 3.
                let cells: Vec<String> = cells.iter().map(|c| paper_cell(*c)).collect();
                let _ = writeln!(
                    out,
                    "| *paper: {label}* | {} | {m:.2} | |",
                    cells.join(" | ")
                );
            }
        }
        let _ = writeln!(out);
    }
}

/// Table 4: per algorithm × strategy the mean total (planning + execution),
/// the paper's beside it, and the execution alone.
pub fn table4(out: &mut String, results: &[ConfigResult], strategies: &[Strategy], mujoco: bool) {
    let _ = writeln!(
        out,
        "## Table 4: mean total time per algorithm × strategy, s\n"
    );
    let _ = writeln!(out, "Total = planning (both motion planners' estimates, the task planner with its collision checks, the GMP's strategy; measured, in process) + execution ({}); the paper's Table 4 in brackets (sequential / hybrid / parallel; its planning includes MoveIt and messaging, about 1 s). \"exec.\": the execution alone. Under the sequential strategy CR-BILP verifies its candidates for that strategy, where the arms never meet, so it keeps its first candidate, R-BILP's sequence (the paper: the same sequence). Under async it verifies them for async: free when the delays cost at most 1 %, and with the async objective the answer is the least delayed makespan of its candidates. Coordinated, async, the makespan and async objectives and the capped rows are ours.\n", if mujoco { "MuJoCo's executed time" } else { "the GMP's planned makespan, which MuJoCo executes within 0.1 %" });
    let mut head = "| algorithm |".to_string();
    for s in strategies {
        let _ = write!(head, " {} | exec. |", s.name());
    }
    let _ = writeln!(out, "{head} planning s (mean) | best vs sequential |");
    let _ = writeln!(out, "|---|{}---|---|", "---|---|".repeat(strategies.len()));
    for (label, ..) in VARIANTS {
        let rs = config_runs(results, label);
        if rs.is_empty() {
            continue;
        }
        let paper = PAPER_TABLE4.iter().find(|p| p.0 == label).map(|p| p.1);
        let mut row = format!("| {label} |");
        let mut totals = Vec::new();
        let mut planning = Vec::new();
        for &s in strategies {
            let (total, exec): (Vec<f64>, Vec<f64>) = rs
                .iter()
                .filter_map(|(c, r)| execution(r, s).map(|e| (c, r, e)))
                .map(|(c, r, e)| {
                    let p = planning_s(c, r, e);
                    planning.push(p);
                    (p + executed_s(e, mujoco), executed_s(e, mujoco))
                })
                .filter(|(t, _)| t.is_finite())
                .unzip();
            let m = mean(&total);
            totals.push((s, m));
            let p = match (paper, s) {
                (Some(p), Strategy::Sequential) => Some(p[0]),
                (Some(p), Strategy::Hybrid) => Some(p[1]),
                (Some(p), Strategy::Parallel) => Some(p[2]),
                _ => None,
            };
            let _ = write!(
                row,
                " {}{} | {} |",
                fmt(m),
                p.map_or(String::new(), |p| format!(" ({p:.2})")),
                fmt(mean(&exec))
            );
        }
        let seq = totals
            .iter()
            .find(|m| m.0 == Strategy::Sequential)
            .map_or(f64::NAN, |m| m.1);
        let best = totals
            .iter()
            .filter(|m| m.0 != Strategy::Sequential)
            .map(|m| m.1)
            .fold(f64::NAN, f64::min);
        let gain = 100.0 * (seq - best) / seq;
        let gain = if gain.is_finite() {
            format!("{gain:.1} %")
        } else {
            "–".into()
        };
        let planning = mean(&planning);
        let planning = if planning.is_finite() {
            format!("{planning:.3}")
        } else {
            "–".into()
        };
        let _ = writeln!(out, "{row} {planning} | {gain} |");
    }
    let _ = writeln!(out);
}

/// The plans as MuJoCo executed them, per algorithm × strategy.
pub fn mujoco_table(out: &mut String, results: &[ConfigResult], strategies: &[Strategy]) {
    let _ = writeln!(out, "## Executed in MuJoCo\n");
    let mut wall: Vec<f64> = results
        .iter()
        .flat_map(|c| c.mujoco_wall_s.clone())
        .collect();
    wall.sort_by(f64::total_cmp);
    let _ = writeln!(out, "Every plan above also ran in MuJoCo, in process: the GMP's dispatch (one trajectory per arm from the same start on the bridge clock, gripper commands inside the dwells) into the sim bridge's library, followed by the GMP's monitor, and `CELL_STATE` judged as `tma run` judges it. Executed: simulated time from the plan's start until the last arm is idle after its trajectory (means over finished runs; planned makespan over the same runs). Every strategy's plan is verified collision-free by the GMP, so every arm–arm contact counted here is a finding. {} plans simulated (a plan shared by several rows once), wall time per plan median {:.2} s, {:.1} s in all (summed over threads).\n", wall.len(), quantile(&wall, 0.5), wall.iter().sum::<f64>());
    let _ = writeln!(out, "| algorithm | strategy | runs | finished | executed s (mean) | planned makespan s (mean) | executed / planned | runs with arm–arm contact | runs with an unplanned piece contact | all pieces placed | not finished |");
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut errors: BTreeMap<String, usize> = BTreeMap::new();
    for (label, ..) in VARIANTS {
        let rs = runs(results, label);
        if rs.is_empty() {
            continue;
        }
        for &s in strategies {
            let es: Vec<&Execution> = rs
                .iter()
                .flat_map(|r| r.executions.iter().filter(|e| e.strategy == s))
                .filter(|e| e.mujoco.is_some())
                .collect();
            let ms: Vec<_> = es.iter().filter_map(|e| e.mujoco.as_ref()).collect();
            let (exec, planned): (Vec<f64>, Vec<f64>) = es
                .iter()
                .filter_map(|e| e.mujoco.as_ref().map(|m| (m.executed_s, e.makespan_s)))
                .filter(|(x, _)| x.is_finite())
                .unzip();
            let contact = ms.iter().filter(|m| m.arm_arm_contacts > 0).count();
            let touched = ms.iter().filter(|m| m.unplanned_piece_contacts > 0).count();
            let placed = ms
                .iter()
                .filter(|m| m.pieces_placed == m.pieces_total)
                .count();
            let failed: Vec<&String> = ms.iter().filter_map(|m| m.error.as_ref()).collect();
            for e in &failed {
                *errors
                    .entry(format!("{label} + {}: {e}", s.name()))
                    .or_default() += 1;
            }
            let (me, mp) = (mean(&exec), mean(&planned));
            let _ = writeln!(
                out,
                "| {label} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                s.name(),
                ms.len(),
                exec.len(),
                fmt(me),
                fmt(mp),
                if (me / mp).is_finite() {
                    format!("{:.3}", me / mp)
                } else {
                    "–".into()
                },
                pct(contact, ms.len()),
                pct(touched, ms.len()),
                pct(placed, ms.len()),
                failed.len()
            );
        }
    }
    if !errors.is_empty() {
        let _ = writeln!(
            out,
            "\nWhy runs did not finish (first 10 distinct reasons):\n"
        );
        for (e, n) in errors.iter().take(10) {
            let _ = writeln!(out, "* {n}× {e}");
        }
    }
    let _ = writeln!(out);
}
