//! The asynchronous limit in `tables.md`: per configuration the
//! interference-free asynchronous makespan ([`ConfigResult::async_bound_s`]:
//! the least, over the feasible sequences of the experiment's space, of the
//! longest arm's estimated total), and per algorithm × strategy how far the
//! execution is from it. No strategy beats it with these motions: it is
//! each arm working alone, never waiting.

use crate::experiment::configuration::{ConfigResult, VARIANTS};
use crate::experiment::stats::mean;
use crate::experiment::tables_execution::{executed_s, execution, fmt};
use std::fmt::Write;
use tma_global_motion_planner::Strategy;

/// Per configuration with a limit, the executed time of `label` by `s`, and the limit.
fn pairs(results: &[ConfigResult], v: usize, s: Strategy, mujoco: bool) -> Vec<(f64, f64)> {
    results
        .iter()
        .filter(|c| c.async_bound_s.is_finite() && c.async_bound_s > 0.0)
        .filter_map(|c| {
            let r = c.runs.get(v).filter(|r| r.error.is_none())?;
            let e = execution(r, s)?;
            Some((executed_s(e, mujoco), c.async_bound_s))
        })
        .filter(|(x, _)| x.is_finite())
        .collect()
}

/// The mean executed time and the mean gap to the limit (executed / limit − 1).
fn gap(p: &[(f64, f64)]) -> (f64, f64) {
    let exec: Vec<f64> = p.iter().map(|x| x.0).collect();
    let gaps: Vec<f64> = p.iter().map(|(x, b)| x / b - 1.0).collect();
    (mean(&exec), mean(&gaps))
}

/// The table, and the best reachability-respecting algorithm's async
/// execution against R-BILP + sequential and the limit.
pub fn limit_table(
    out: &mut String,
    results: &[ConfigResult],
    strategies: &[Strategy],
    mujoco: bool,
) {
    let bounds: Vec<f64> = results
        .iter()
        .map(|c| c.async_bound_s)
        .filter(|b| b.is_finite())
        .collect();
    if bounds.is_empty() {
        return;
    }
    let _ = writeln!(out, "## The asynchronous limit: gap of every strategy\n");
    let _ = writeln!(
        out,
        "Limit: per configuration, the least over the feasible sequences of the experiment's space of the longest arm's estimated total (each arm alone, never waiting); mean {} s over {} configurations. Per algorithm × strategy: mean executed time ({}), s, and the mean gap executed / limit − 1.\n",
        fmt(mean(&bounds)),
        bounds.len(),
        if mujoco { "MuJoCo's" } else { "planned" }
    );
    let mut head = "| algorithm |".to_string();
    for s in strategies {
        let _ = write!(head, " {} | gap |", s.name());
    }
    let _ = writeln!(out, "{head}");
    let _ = writeln!(out, "|---|{}", "---|---|".repeat(strategies.len()));
    for (v, (label, ..)) in VARIANTS.iter().enumerate() {
        let mut row = format!("| {label} |");
        let mut any = false;
        for &s in strategies {
            let (x, g) = gap(&pairs(results, v, s, mujoco));
            any |= x.is_finite();
            let g = if g.is_finite() {
                format!("{:.1} %", 100.0 * g)
            } else {
                "–".into()
            };
            let _ = write!(row, " {} | {g} |", fmt(x));
        }
        if any {
            let _ = writeln!(out, "{row}");
        }
    }
    let _ = writeln!(out);
    if !strategies.contains(&Strategy::Async) || !strategies.contains(&Strategy::Sequential) {
        return;
    }
    let index = |label: &str| VARIANTS.iter().position(|v| v.0 == label);
    let Some(rbilp) = index("r-bilp") else { return };
    let (baseline, _) = gap(&pairs(results, rbilp, Strategy::Sequential, mujoco));
    let best = VARIANTS
        .iter()
        .enumerate()
        .filter(|(_, v)| v.0 != "bilp")
        .map(|(i, v)| (v.0, gap(&pairs(results, i, Strategy::Async, mujoco))))
        .filter(|(_, (x, _))| x.is_finite())
        .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
    if let Some((label, (x, g))) = best {
        let _ = writeln!(
            out,
            "Best reachability-respecting algorithm under `async`: **{label}**, {} s: {:.1} % shorter than R-BILP + sequential ({} s), {:.1} % above the limit. At the limit itself (mean {} s) a plan would be {:.1} % shorter: no strategy saves more with these motions.\n",
            fmt(x),
            100.0 * (baseline - x) / baseline,
            fmt(baseline),
            100.0 * g,
            fmt(mean(&bounds)),
            100.0 * (baseline - mean(&bounds)) / baseline
        );
    }
}
