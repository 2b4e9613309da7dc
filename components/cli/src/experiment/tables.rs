//! `tables.md`: the paper's Section 4 tables on our cell, with the paper's
//! numbers (DESIGN.md) beside ours where it reports them, and with
//! `--mujoco` the plans as MuJoCo executed them.

use crate::experiment::configuration::{is_skipped, ConfigResult, Execution, VariantRun, VARIANTS};
use crate::experiment::stats::{mean, quantile, wilcoxon};
use std::collections::BTreeMap;
use std::fmt::Write;
use tma_global_motion_planner::Strategy;

/// The paper's Table 4 (mean total s): (label, sequential, hybrid, parallel).
const PAPER_TABLE4: [(&str, [Option<f64>; 3]); 4] = [
    ("r-bilp", [Some(59.93), Some(41.31), Some(38.32)]),
    ("cr-bilp", [None, Some(36.33), Some(36.33)]),
    ("rseq", [Some(61.32), Some(43.45), Some(40.16)]),
    ("wseq", [Some(62.81), Some(44.55), Some(41.22)]),
];

/// The paper's Table 1 sequence calculation times, ms.
const PAPER_TABLE1: [(&str, &str); 3] = [
    ("bilp", "4.43"),
    ("r-bilp", "4.81"),
    ("cr-bilp", "4.87 + 1128 check"),
];

fn variant(label: &str) -> usize {
    VARIANTS.iter().position(|v| v.0 == label).unwrap_or(0)
}

fn runs<'a>(results: &'a [ConfigResult], label: &str) -> Vec<&'a VariantRun> {
    let v = variant(label);
    results
        .iter()
        .filter_map(|c| c.runs.get(v))
        .filter(|r| r.error.is_none())
        .collect()
}

fn executed(r: &VariantRun, s: Strategy) -> Option<f64> {
    r.executions
        .iter()
        .find(|e| e.strategy == s)
        .map(|e| e.makespan_s)
        .filter(|x| x.is_finite())
}

fn fmt(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "–".into()
    }
}

/// Share of configurations whose R-BILP sequence collides (of those checked).
pub fn rbilp_collision_share(results: &[ConfigResult]) -> (usize, usize) {
    let rs = runs(results, "r-bilp");
    let checked: Vec<bool> = rs.iter().filter_map(|r| r.collision_free).collect();
    (checked.iter().filter(|f| !**f).count(), checked.len())
}

fn table1(out: &mut String, results: &[ConfigResult]) {
    let _ = writeln!(
        out,
        "## Table 1: sequence calculation and collision check times\n"
    );
    let _ = writeln!(out, "| algorithm | sequence ms (mean) | sequence ms (median) | collision check ms (mean) | iterations (mean) | paper ms |");
    let _ = writeln!(out, "|---|---|---|---|---|---|");
    for (label, ..) in VARIANTS {
        let rs = runs(results, label);
        let mut seq: Vec<f64> = rs.iter().map(|r| r.sequence_ms).collect();
        seq.sort_by(f64::total_cmp);
        let check: Vec<f64> = rs.iter().map(|r| r.collision_check_ms).collect();
        let it: Vec<f64> = rs.iter().map(|r| r.iterations as f64).collect();
        let paper = PAPER_TABLE1
            .iter()
            .find(|p| p.0 == label)
            .map_or("", |p| p.1);
        let _ = writeln!(
            out,
            "| {label} | {:.3} | {:.3} | {:.2} | {:.2} | {paper} |",
            mean(&seq),
            crate::experiment::stats::quantile(&seq, 0.5),
            mean(&check),
            mean(&it)
        );
    }
    crbilp_outcomes(out, results);
    let est: Vec<f64> = results
        .iter()
        .map(|c| c.estimate_ms)
        .filter(|x| x.is_finite())
        .collect();
    let _ = writeln!(out, "\nBoth motion planners' estimates (every arc of the task graph): mean {:.1} ms per configuration.\n", mean(&est));
}

/// How each CR-BILP variant's loops ended: a collision-free sequence, the
/// proof that none exists in the space (the fallback), or the guard.
fn crbilp_outcomes(out: &mut String, results: &[ConfigResult]) {
    let _ = writeln!(out, "\n| CR-BILP | runs | collision-free found | proved none (fallback) | guard reached (fallback) | iterations max | conflict cuts (mean) |");
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for label in ["cr-bilp", "cr-bilp/makespan"] {
        let rs = runs(results, label);
        let free = rs.iter().filter(|r| r.collision_free == Some(true)).count();
        let proved = rs.iter().filter(|r| r.exhausted).count();
        let cuts: Vec<f64> = rs.iter().map(|r| r.conflict_cuts as f64).collect();
        let max_it = rs.iter().map(|r| r.iterations).max().unwrap_or(0);
        let _ = writeln!(
            out,
            "| {label} | {} | {free} | {proved} | {} | {max_it} | {:.2} |",
            rs.len(),
            rs.len() - free - proved,
            mean(&cuts)
        );
    }
}

fn section42(out: &mut String, results: &[ConfigResult]) {
    let _ = writeln!(
        out,
        "## Section 4.2: estimated total time against the enumerated baselines\n"
    );
    let _ = writeln!(out, "RSEQ×500: the mean of 500 random feasible sequences per configuration. Improvement = (baseline − ours) / baseline; Wilcoxon signed-rank test over the configurations (two-sided, normal approximation).\n");
    let _ = writeln!(
        out,
        "| ours | baseline | ours mean s | baseline mean s | improvement | W+ | n | z | p |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
    let ok: Vec<&ConfigResult> = results.iter().filter(|c| c.error.is_none()).collect();
    let total = |c: &ConfigResult, label: &str| {
        c.runs
            .get(variant(label))
            .map_or(f64::NAN, |r| r.estimated_total_s)
    };
    for ours in ["r-bilp", "cr-bilp"] {
        for base in ["bseq", "wseq", "rseq", "rseq×500"] {
            let (a, b): (Vec<f64>, Vec<f64>) = ok
                .iter()
                .map(|c| {
                    let b = if base == "rseq×500" {
                        c.random_mean_s
                    } else {
                        total(c, base)
                    };
                    (total(c, ours), b)
                })
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .unzip();
            let (ma, mb) = (mean(&a), mean(&b));
            let w = wilcoxon(&a, &b);
            let _ = writeln!(
                out,
                "| {ours} | {base} | {} | {} | {:.1} % | {:.1} | {} | {:.2} | {:.3e} |",
                fmt(ma),
                fmt(mb),
                100.0 * (mb - ma) / mb,
                w.w_plus,
                w.n,
                w.z,
                w.p
            );
        }
    }
    let _ = writeln!(out);
}

fn tables23(out: &mut String, results: &[ConfigResult]) {
    // The paper's two and three processes (rounds) for 4 pieces; with more
    // pieces, every round count that occurs.
    let mut counts: Vec<usize> = results
        .iter()
        .flat_map(|c| c.runs.iter().map(|r| r.rounds))
        .filter(|&n| n > 0)
        .collect();
    counts.sort_unstable();
    counts.dedup();
    let paper = counts.iter().all(|n| [2, 3].contains(n));
    if paper {
        counts = vec![2, 3];
    }
    let across = if paper {
        "two / three processes".to_string()
    } else {
        "rounds".to_string()
    };
    for (n, s) in [(2, Strategy::Hybrid), (3, Strategy::Parallel)] {
        let _ = writeln!(
            out,
            "## Table {n}: collision / no collision × {across}, {} strategy\n",
            s.name()
        );
        let _ = writeln!(out, "Cells: configurations (share of all) and their mean executed total time, s. Paper (R-BILP): 46.6 % collide; CR-BILP: 0 %.\n");
        let mut head = "| algorithm |".to_string();
        for k in &counts {
            let _ = write!(head, " {k} proc. collision | {k} proc. no collision |");
        }
        let _ = writeln!(out, "{head}");
        let _ = writeln!(out, "|---|{}", "---|---|".repeat(counts.len()));
        for label in ["r-bilp", "cr-bilp", "r-bilp/makespan", "cr-bilp/makespan"] {
            let rs = runs(results, label);
            let total = rs.len().max(1) as f64;
            let mut row = format!("| {label} ");
            for &rounds in &counts {
                for collides in [true, false] {
                    let cell: Vec<f64> = rs
                        .iter()
                        .filter(|r| r.rounds == rounds && r.collision_free == Some(!collides))
                        .filter_map(|r| executed(r, s))
                        .collect();
                    let _ = write!(
                        row,
                        "| {} ({:.1} %) {} s ",
                        cell.len(),
                        100.0 * cell.len() as f64 / total,
                        fmt(mean(&cell))
                    );
                }
            }
            let _ = writeln!(out, "{row}|");
        }
        let _ = writeln!(out);
    }
}

fn table4(out: &mut String, results: &[ConfigResult], strategies: &[Strategy]) {
    let _ = writeln!(
        out,
        "## Table 4: mean executed total time per algorithm × strategy, s\n"
    );
    let _ = writeln!(out, "Paper values in brackets (sequential / hybrid / parallel); coordinated and the makespan objective are ours.\n");
    let mut head = "| algorithm |".to_string();
    for s in strategies {
        let _ = write!(head, " {} |", s.name());
    }
    let _ = writeln!(out, "{head} best vs sequential |");
    let _ = writeln!(out, "|---|{}---|", "---|".repeat(strategies.len()));
    for (label, ..) in VARIANTS {
        let rs = runs(results, label);
        let paper = PAPER_TABLE4.iter().find(|p| p.0 == label).map(|p| p.1);
        let mut row = format!("| {label} |");
        let mut means = Vec::new();
        for s in strategies {
            let xs: Vec<f64> = rs.iter().filter_map(|r| executed(r, *s)).collect();
            let m = mean(&xs);
            means.push((*s, m));
            let p = match (paper, *s) {
                (Some(p), Strategy::Sequential) => p[0],
                (Some(p), Strategy::Hybrid) => p[1],
                (Some(p), Strategy::Parallel) => p[2],
                _ => None,
            };
            let _ = write!(
                row,
                " {}{} |",
                fmt(m),
                p.map_or(String::new(), |p| format!(" ({p:.2})"))
            );
        }
        let seq = means
            .iter()
            .find(|m| m.0 == Strategy::Sequential)
            .map_or(f64::NAN, |m| m.1);
        let best = means
            .iter()
            .filter(|m| m.0 != Strategy::Sequential)
            .map(|m| m.1)
            .fold(f64::NAN, f64::min);
        let _ = writeln!(out, "{row} {:.1} % |", 100.0 * (seq - best) / seq);
    }
    let _ = writeln!(out);
}

fn pct(n: usize, of: usize) -> String {
    format!("{n} ({:.1} %)", 100.0 * n as f64 / of.max(1) as f64)
}

fn mujoco_table(out: &mut String, results: &[ConfigResult], strategies: &[Strategy]) {
    let _ = writeln!(out, "## Executed in MuJoCo\n");
    let mut wall: Vec<f64> = results
        .iter()
        .flat_map(|c| c.mujoco_wall_s.clone())
        .collect();
    wall.sort_by(f64::total_cmp);
    let _ = writeln!(out, "Every plan above also ran in MuJoCo, in process: the GMP's dispatch (one trajectory per arm from the same start on the bridge clock, gripper commands inside the dwells) into the sim bridge's library, followed by the GMP's monitor, and `CELL_STATE` judged as `tma run` judges it. Executed: simulated time from the plan's start until the last arm is idle after its trajectory (means over finished runs; planned makespan over the same runs). The sequential, hybrid, parallel and coordinated plans are all verified collision-free by the GMP, so every arm–arm contact counted here is a finding. {} plans simulated (a plan shared by several rows once), wall time per plan median {:.2} s, {:.1} s in all (summed over threads).\n", wall.len(), quantile(&wall, 0.5), wall.iter().sum::<f64>());
    let _ = writeln!(out, "| algorithm | strategy | runs | finished | executed s (mean) | planned makespan s (mean) | executed / planned | runs with arm–arm contact | runs with an unplanned piece contact | all pieces placed | not finished |");
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut errors: BTreeMap<String, usize> = BTreeMap::new();
    for (label, ..) in VARIANTS {
        let rs = runs(results, label);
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

/// Configurations whose enumerated baselines (BSEQ, WSEQ) were skipped
/// because the task has more feasible sequences than the enumeration limit.
pub fn skipped_configurations(results: &[ConfigResult]) -> usize {
    results
        .iter()
        .filter(|c| c.runs.iter().any(is_skipped))
        .count()
}

/// The paragraph saying which baselines were skipped and how RSEQ was drawn;
/// `None` when nothing was skipped (every 4-piece experiment).
pub fn skipped_note(results: &[ConfigResult]) -> Option<String> {
    let n = skipped_configurations(results);
    (n > 0).then(|| {
        format!(
            "**Enumerated baselines:** BSEQ and WSEQ skipped in {n} of {} configurations: their tasks have more feasible sequences than the task planner's enumeration limit ({}), so they have no BSEQ or WSEQ rows and no such comparison in Section 4.2. RSEQ and RSEQ×500 there are sampled uniformly without enumeration, and that RSEQ sequence is not collision-checked.",
            results.len(),
            tma_task_planner::enumerate::DEFAULT_LIMIT
        )
    })
}

/// The whole `tables.md`; with `mujoco`, the table of the plans as MuJoCo executed them.
pub fn tables(
    results: &[ConfigResult],
    strategies: &[Strategy],
    mujoco: bool,
    header: &str,
) -> String {
    let mut out = format!("# Experiment results\n\n{header}\n\n");
    let (colliding, checked) = rbilp_collision_share(results);
    let failed = results.iter().filter(|c| c.error.is_some()).count();
    let _ = writeln!(
        out,
        "**Calibration:** the R-BILP sequence collides under simultaneous execution in {colliding} of {checked} configurations ({:.1} %; paper 46.6 %, target 30–60 %). Configurations that could not be set up: {failed}.\n",
        100.0 * colliding as f64 / checked.max(1) as f64
    );
    if let Some(note) = skipped_note(results) {
        let _ = writeln!(out, "{note}\n");
    }
    table1(&mut out, results);
    section42(&mut out, results);
    tables23(&mut out, results);
    table4(&mut out, results, strategies);
    if mujoco {
        mujoco_table(&mut out, results, strategies);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::configuration::SKIPPED;

    fn run(variant: usize, error: Option<String>) -> VariantRun {
        VariantRun {
            variant,
            valid: error.is_none(),
            estimated_total_s: if error.is_none() { 60.0 } else { f64::NAN },
            makespan_s: f64::NAN,
            rounds: 2,
            iterations: 1,
            collision_free: None,
            conflict_cuts: 0,
            exhausted: false,
            sequence_ms: 1.0,
            collision_check_ms: 0.0,
            executions: Vec::new(),
            error,
        }
    }

    fn config(skip: bool) -> ConfigResult {
        ConfigResult {
            config: 0,
            seed: 0,
            estimate_ms: 1.0,
            random_mean_s: 70.0,
            runs: (0..VARIANTS.len())
                .map(|v| {
                    let skipped = skip && matches!(VARIANTS[v].0, "bseq" | "wseq");
                    run(
                        v,
                        skipped.then(|| format!("{SKIPPED} 4.8e8 feasible sequences")),
                    )
                })
                .collect(),
            mujoco_wall_s: Vec::new(),
            error: None,
        }
    }

    #[test]
    fn skipped_baselines_are_said_in_the_tables_and_only_then() {
        let strategies = [Strategy::Sequential];
        let both = [config(true), config(false)];
        assert_eq!(skipped_configurations(&both), 1);
        let t = tables(&both, &strategies, false, "h");
        assert!(
            t.contains("BSEQ and WSEQ skipped in 1 of 2 configurations"),
            "{t}"
        );
        assert!(t.contains("RSEQ and RSEQ×500 there are sampled"), "{t}");
        let t = tables(&[config(false)], &strategies, false, "h");
        assert!(!t.contains("Enumerated baselines") && skipped_note(&[config(false)]).is_none());
    }
}
