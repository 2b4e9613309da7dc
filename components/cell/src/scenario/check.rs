//! [`Scenario::check`]: every problem of a task, found at once, in one
//! [`CellError::InvalidTask`] that names each piece (`pieces[2] `blue``) and
//! field (`pieces[2].place.x`):
//!
//! * no pieces; an empty id; an id used twice;
//! * a coordinate that is NaN, infinite, or beyond ±[`MAX_COORDINATE_M`];
//! * a pose whose footprint is not wholly on the table top;
//! * two pieces overlapping at pick or at place (centres closer than the
//!   footprint's diagonal), or sharing one place pose;
//! * a piece's place on another piece's pick: the task planner orders no
//!   piece before another, so the other may still lie there;
//! * a piece no arm can pick and place (each arm's reason).
//!
//! A pose with a bad number is not checked further (no overlap or reach is
//! computed from NaN), nor is the reach of a piece with a pose off the table.

use super::{distance, Reachability, Scenario, MAX_COORDINATE_M};
use crate::cell::Cell;
use crate::error::{CellError, ProblemKind, Result, TaskProblem};
use crate::simple_round::PlanarPose;
use std::path::Path;

/// Two place poses closer than this are "one place pose", m.
const SAME_POSE_M: f64 = 1e-6;

/// The diagonal of a piece's footprint: two centres closer than this may overlap, m.
pub(super) fn footprint(cell: &Cell) -> f64 {
    let size = cell.piece_size();
    size.x.hypot(size.y)
}

/// Whether the footprint of a piece at `pose` lies wholly on the table top.
pub(super) fn on_table(cell: &Cell, pose: &PlanarPose) -> bool {
    let table = cell.table();
    let yaw = table.pose.r[(1, 0)].atan2(table.pose.r[(0, 0)]);
    let (s, c) = (-yaw).sin_cos();
    let half = 0.5 * cell.piece_size();
    let (ps, pc) = pose.yaw.sin_cos();
    [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
        .iter()
        .all(|(sx, sy)| {
            let (cx, cy) = (sx * half.x, sy * half.y);
            let wx = pose.x + pc * cx - ps * cy - table.pose.p.x;
            let wy = pose.y + ps * cx + pc * cy - table.pose.p.y;
            let (tx, ty) = (c * wx - s * wy, s * wx + c * wy);
            tx.abs() <= table.half.x + 1e-9 && ty.abs() <= table.half.y + 1e-9
        })
}

/// `pieces[i] `id``, how problems name a piece.
fn name(s: &Scenario, i: usize) -> String {
    format!("pieces[{i}] `{}`", s.pieces[i].id)
}

impl Scenario {
    /// Checks the scenario against `cell` (see the module docs); `file` names
    /// the source in the error. Returns which arms handle each piece.
    pub fn check(&self, cell: &Cell, file: &Path) -> Result<Reachability> {
        let (problems, handles) = self.problems(cell);
        if problems.is_empty() {
            Ok(Reachability { handles })
        } else {
            Err(CellError::InvalidTask {
                file: file.to_path_buf(),
                problems,
            })
        }
    }

    /// Every problem of the scenario against `cell` (empty when valid), and
    /// per piece which arms handle it (all false where reach was not checked).
    pub fn problems(&self, cell: &Cell) -> (Vec<TaskProblem>, Vec<Vec<bool>>) {
        let mut out = Vec::new();
        let n = self.pieces.len();
        let problem = |kind, pieces: &[usize], field: String, message: String| TaskProblem {
            kind,
            pieces: pieces.iter().map(|&i| self.pieces[i].id.clone()).collect(),
            field,
            message,
        };
        if n == 0 {
            out.push(TaskProblem {
                kind: ProblemKind::NoPieces,
                pieces: Vec::new(),
                field: "pieces".into(),
                message: "no pieces (expected at least one)".into(),
            });
        }
        // Per pose: numbers usable (`numeric`), footprint on the table (`table`).
        let mut numeric = vec![[true; 2]; n];
        let mut table = vec![[true; 2]; n];
        for (i, p) in self.pieces.iter().enumerate() {
            if p.id.trim().is_empty() {
                out.push(problem(
                    ProblemKind::EmptyId,
                    &[i],
                    format!("pieces[{i}].id"),
                    format!(
                        "{} has an empty id (expected a name such as `bolt-1`)",
                        name(self, i)
                    ),
                ));
            }
            if let Some(j) = self.pieces[..i].iter().position(|q| q.id == p.id) {
                out.push(problem(
                    ProblemKind::DuplicateId,
                    &[j, i],
                    format!("pieces[{i}].id"),
                    format!(
                        "id `{}` is used by pieces[{j}] and pieces[{i}] (expected unique ids)",
                        p.id
                    ),
                ));
            }
            for (w, (which, pose)) in [("pick", &p.pick), ("place", &p.place)]
                .into_iter()
                .enumerate()
            {
                for (field, v, unit) in [
                    ("x", pose.x, "m"),
                    ("y", pose.y, "m"),
                    ("yaw", pose.yaw, "rad"),
                ] {
                    let (kind, why) = if !v.is_finite() {
                        (
                            ProblemKind::NotFinite,
                            format!("is {v} (expected a finite number, {unit})"),
                        )
                    } else if unit == "m" && v.abs() > MAX_COORDINATE_M {
                        (
                            ProblemKind::OutOfRange,
                            format!("= {v} m is beyond ±{MAX_COORDINATE_M} m"),
                        )
                    } else {
                        continue;
                    };
                    numeric[i][w] = false;
                    out.push(problem(
                        kind,
                        &[i],
                        format!("pieces[{i}].{which}.{field}"),
                        format!("{}: `{which}.{field}` {why}", name(self, i)),
                    ));
                }
                if numeric[i][w] && !on_table(cell, pose) {
                    table[i][w] = false;
                    let t = cell.table();
                    out.push(problem(
                        ProblemKind::OffTable,
                        &[i],
                        format!("pieces[{i}].{which}"),
                        format!(
                            "{}: {which} ({:.3}, {:.3}) puts the piece's footprint off the table top (expected within x {:.3}..{:.3} m, y {:.3}..{:.3} m)",
                            name(self, i),
                            pose.x,
                            pose.y,
                            t.pose.p.x - t.half.x,
                            t.pose.p.x + t.half.x,
                            t.pose.p.y - t.half.y,
                            t.pose.p.y + t.half.y
                        ),
                    ));
                }
            }
        }
        let across = footprint(cell);
        for i in 0..n {
            for j in 0..i {
                let (a, b) = (&self.pieces[j], &self.pieces[i]);
                if numeric[i][0] && numeric[j][0] {
                    let d = distance(&a.pick, &b.pick);
                    if d < across {
                        out.push(problem(
                            ProblemKind::OverlapAtPick,
                            &[j, i],
                            format!("pieces[{i}].pick"),
                            format!("{} and {} overlap at pick: centres {d:.3} m apart, closer than the pieces' {across:.3} m footprint", name(self, j), name(self, i)),
                        ));
                    }
                }
                if numeric[i][1] && numeric[j][1] {
                    let d = distance(&a.place, &b.place);
                    if d < SAME_POSE_M {
                        out.push(problem(
                            ProblemKind::SamePlace,
                            &[j, i],
                            format!("pieces[{i}].place"),
                            format!("{} and {} have one place pose ({:.3}, {:.3}) (expected a place per piece)", name(self, j), name(self, i), b.place.x, b.place.y),
                        ));
                    } else if d < across {
                        out.push(problem(
                            ProblemKind::OverlapAtPlace,
                            &[j, i],
                            format!("pieces[{i}].place"),
                            format!("{} and {} overlap at place: centres {d:.3} m apart, closer than the pieces' {across:.3} m footprint", name(self, j), name(self, i)),
                        ));
                    }
                }
            }
        }
        for i in 0..n {
            for j in (0..n).filter(|&j| j != i) {
                if !(numeric[i][1] && numeric[j][0]) {
                    continue;
                }
                let d = distance(&self.pieces[i].place, &self.pieces[j].pick);
                if d < across {
                    out.push(problem(
                        ProblemKind::PlaceOnPick,
                        &[i, j],
                        format!("pieces[{i}].place"),
                        format!(
                            "the place of {} is on the pick of {} (centres {d:.3} m apart, footprint {across:.3} m): the task planner orders no piece before another, so `{}` may still lie there (expected a place clear of every other piece's pick)",
                            name(self, i),
                            name(self, j),
                            self.pieces[j].id
                        ),
                    ));
                }
            }
        }
        let mut handles = vec![vec![false; cell.arms.len()]; n];
        for (i, p) in self.pieces.iter().enumerate() {
            if !(numeric[i] == [true; 2] && table[i] == [true; 2]) {
                continue;
            }
            let reasons: Vec<Option<String>> = cell
                .arms
                .iter()
                .map(|arm| cell.piece_reason(arm, p))
                .collect();
            if reasons.iter().all(Option::is_some) {
                let why = cell
                    .arms
                    .iter()
                    .zip(&reasons)
                    .map(|(a, r)| format!("{}: {}", a.name, r.as_deref().unwrap_or("")))
                    .collect::<Vec<_>>()
                    .join("; ");
                out.push(problem(
                    ProblemKind::Unreachable,
                    &[i],
                    format!("pieces[{i}]"),
                    format!("{} cannot be handled by any arm: {why}", name(self, i)),
                ));
            }
            handles[i] = reasons.iter().map(Option::is_none).collect();
        }
        (out, handles)
    }
}
