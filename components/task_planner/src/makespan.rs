//! The position-indexed MILP of the makespan objective (beyond the paper):
//! minimise Σ_r max_k (time of arm k in round r), with rounds as defined in
//! [`crate::sequence`]; the same structure minimises Σ_kr t_kr (the
//! paper's total, [`crate::Formulation::Positions`]) or max_k Σ_r t_kr
//! (the async objective: one maximum M ≥ Σ_r t_kr per arm) instead.
//!
//! Variables: z_kir ∈ {0,1}, arm k handles piece i as its r-th piece
//! (r < R, R = the longest route the [`Space`] admits); transitions
//! w_kijr ∈ [0,1] (piece i at r−1, then j at r) and returns e_kir ∈ [0,1]
//! (piece i at r is the arm's last); per-round maxima m_r ≥ 0.
//! Constraints: Σ_kr z_kir = 1; Σ_i z_kir ≤ 1; contiguity
//! Σ_i z_ki(r+1) ≤ Σ_i z_kir; transitions as a flow between consecutive
//! positions, Σ_j w_kij(r+1) + e_kir = z_kir and Σ_i w_kijr = z_kjr (r ≥ 1),
//! which forces w and e to the products of the z's at integral z, so they
//! stay continuous; m_r ≥ t_kr with
//! t_kr = Σ_i z_kir·c(P_i,D_i) + [r=0]·Σ_i z_ki0·c(H,P_i)
//!      + Σ_ij w_kijr·c(D_i,P_j) + Σ_i e_kir·c(D_i,H).
//! Symmetry: none between arms (different bases); contiguity fixes positions.

use crate::conflict::Conflict;
use crate::error::PlanError;
use crate::incumbent::total_incumbents;
use crate::milp::{is_set, Milp, SolverOptions};
use crate::problem::{Arc, Metric, Objective, Problem};
use crate::space::Space;
use highs::{Col, RowProblem};

/// The built model and the assignment columns (enough to read and cut a solution).
pub(crate) struct MakespanModel {
    milp: Milp,
    /// `z[k][i][r]`.
    z: Vec<Vec<Vec<Option<Col>>>>,
    /// `w[k][j][i][r]`: piece j at r−1, then i at r (conflict cuts read it).
    w: Vec<Vec<Vec<Vec<Option<Col>>>>>,
    /// `e[k][i][r]`: piece i at r is arm k's last.
    e: Vec<Vec<Vec<Option<Col>>>>,
    /// The LP relaxation is still to be tried (total only: the makespan's
    /// maxima keep its LP fractional, measured, so it would only cost a solve).
    try_relaxation: bool,
    /// Number of columns.
    num_cols: usize,
    /// Total only: MIP starts, best first ([`total_incumbents`]); a cut drops
    /// those it excludes, and the first left is offered before each solve.
    incumbents: Vec<(Vec<Vec<usize>>, Vec<f64>)>,
}

impl MakespanModel {
    /// Builds the model of a validated problem over `space`, minimising
    /// `objective` in `metric`.
    pub fn build(
        problem: &Problem,
        metric: Metric,
        space: &Space,
        options: &SolverOptions,
        objective: Objective,
    ) -> Result<Self, PlanError> {
        let total = objective == Objective::Total;
        let p = space.num_pieces();
        let kk = space.num_arms();
        let rounds = space.longest_route();
        let mut pb = RowProblem::default();
        // With `total`, the t_kr terms are the objective and there are no m_r.
        let unit = if total { 1.0 } else { 0.0 };
        // The maxima: m_r per round (makespan), one M (async), none (total).
        let maxima = match objective {
            Objective::Total => 0,
            Objective::Makespan => rounds,
            Objective::Async => 1,
        };
        let m: Vec<Col> = (0..maxima).map(|_| pb.add_column(1.0, 0.0..)).collect();
        let mut z = vec![vec![vec![None; rounds]; p]; kk];
        // (row terms of t_kr) per arm and round, built alongside the columns.
        let mut t: Vec<Vec<Vec<(Col, f64)>>> = vec![vec![Vec::new(); rounds]; kk];
        let mut e = vec![vec![vec![None; rounds]; p]; kk];
        let mut w = vec![vec![vec![vec![None; rounds]; p]; p]; kk];
        for k in 0..kk {
            let c = problem.table(k, metric);
            let ok = &space.allowed[k];
            let rk = space.max_load(k);
            for i in (0..p).filter(|&i| ok[i]) {
                for r in 0..rk {
                    let mut cost = c.cost(Arc::PickToPlace(i));
                    if r == 0 {
                        cost += c.cost(Arc::HomeToPick(i));
                    }
                    let col = pb.add_integer_column(unit * cost, 0.0..=1.0);
                    z[k][i][r] = Some(col);
                    t[k][r].push((col, cost));
                    let home = c.cost(Arc::PlaceToHome(i));
                    let ecol = pb.add_column(unit * home, 0.0..=1.0);
                    e[k][i][r] = Some(ecol);
                    t[k][r].push((ecol, home));
                    if r >= 1 {
                        for j in (0..p).filter(|&j| j != i && ok[j]) {
                            let link = c.cost(Arc::PlaceToPick(j, i));
                            let wcol = pb.add_column(unit * link, 0.0..=1.0);
                            w[k][j][i][r] = Some(wcol);
                            t[k][r].push((wcol, c.cost(Arc::PlaceToPick(j, i))));
                        }
                    }
                }
            }
        }
        for i in 0..p {
            let row: Vec<(Col, f64)> = z
                .iter()
                .flat_map(|zk| zk[i].iter().flatten().map(|&c| (c, 1.0)))
                .collect();
            pb.add_row(1.0..=1.0, &row);
        }
        for k in 0..kk {
            let rk = space.max_load(k);
            let at = |r: usize| -> Vec<Col> { (0..p).filter_map(|i| z[k][i][r]).collect() };
            for r in 0..rk {
                let here = at(r);
                pb.add_row(..=1.0, here.iter().map(|&c| (c, 1.0)).collect::<Vec<_>>());
                if r + 1 < rk {
                    let mut row: Vec<(Col, f64)> = at(r + 1).iter().map(|&c| (c, 1.0)).collect();
                    row.extend(here.iter().map(|&c| (c, -1.0)));
                    pb.add_row(..=0.0, &row);
                }
                for i in 0..p {
                    let Some(zi) = z[k][i][r] else { continue };
                    // Out of i at r: next piece at r+1 or home.
                    let mut out = vec![(zi, -1.0)];
                    out.extend(e[k][i][r].map(|c| (c, 1.0)));
                    if r + 1 < rk {
                        out.extend((0..p).filter_map(|j| w[k][i][j][r + 1]).map(|c| (c, 1.0)));
                    }
                    pb.add_row(0.0..=0.0, &out);
                    // Into i at r ≥ 1: from some piece at r−1.
                    if r >= 1 {
                        let mut into = vec![(zi, -1.0)];
                        into.extend((0..p).filter_map(|j| w[k][j][i][r]).map(|c| (c, 1.0)));
                        pb.add_row(0.0..=0.0, &into);
                    }
                }
                if objective == Objective::Makespan {
                    let mut row = std::mem::take(&mut t[k][r]);
                    row.push((m[r], -1.0));
                    pb.add_row(..=0.0, &row);
                }
            }
            if objective == Objective::Async {
                let mut row: Vec<(Col, f64)> = t[k].iter_mut().flat_map(std::mem::take).collect();
                row.push((m[0], -1.0));
                pb.add_row(..=0.0, &row);
            }
        }
        let num_cols = pb.num_cols();
        let mut model = Self {
            milp: Milp::new(pb, options)?,
            z,
            w,
            e,
            try_relaxation: total,
            num_cols,
            incumbents: Vec::new(),
        };
        if total {
            model.incumbents = total_incumbents(problem, metric, space)
                .into_iter()
                .filter_map(|o| model.values(&o).map(|v| (o, v)))
                .collect();
        }
        Ok(model)
    }

    /// The z, w and e values of a sequence of the model's space (the maxima
    /// m_r left at 0, so a feasible point of the total only); `None` when it
    /// uses a column the model does not have.
    pub fn values(&self, orders: &[Vec<usize>]) -> Option<Vec<f64>> {
        let mut x = vec![0.0; self.num_cols];
        for (k, o) in orders.iter().enumerate() {
            for (r, &i) in o.iter().enumerate() {
                x[self.z.get(k)?.get(i)?.get(r).copied().flatten()?.index()] = 1.0;
                if r > 0 {
                    x[self.w[k][o[r - 1]][i][r]?.index()] = 1.0;
                }
                if r + 1 == o.len() {
                    x[self.e[k][i][r]?.index()] = 1.0;
                }
            }
        }
        Some(x)
    }

    /// Solves; `Ok(None)` when no sequence is left, else per-arm orders.
    /// For the total, the first solve tries the LP relaxation: when its z are
    /// integral it is the proven optimum (w and e follow z), and the MIP is skipped.
    pub fn solve(&mut self) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        if self.try_relaxation {
            self.try_relaxation = false;
            self.milp.set_relaxation(true)?;
            let lp = self.milp.solve();
            self.milp.set_relaxation(false)?;
            let Some(x) = lp? else {
                return Ok(None);
            };
            let integral = self.z.iter().flatten().flatten().flatten().all(|c| {
                let v = x[c.index()];
                v.min(1.0 - v).abs() < 1e-9
            });
            if integral {
                return Ok(Some(self.read(&x)));
            }
        }
        if let Some((_, values)) = self.incumbents.first() {
            self.milp.set_start(values)?;
        }
        let Some(x) = self.milp.solve()? else {
            return Ok(None);
        };
        Ok(Some(self.read(&x)))
    }

    /// Some sequence cheaper than `cutoff` that no cut excludes (the first
    /// HiGHS finds), `Ok(None)` when it proves there is none.
    pub fn solve_below(&mut self, cutoff: f64) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        self.try_relaxation = false;
        Ok(self.milp.solve_below(cutoff)?.map(|x| self.read(&x)))
    }

    /// Per-arm orders of an integral z.
    fn read(&self, x: &[f64]) -> Vec<Vec<usize>> {
        let orders = self
            .z
            .iter()
            .map(|zk| {
                let rounds = zk.first().map_or(0, Vec::len);
                (0..rounds)
                    .map_while(|r| (0..zk.len()).find(|&i| zk[i][r].is_some_and(|c| is_set(x, c))))
                    .collect()
            })
            .collect();
        orders
    }

    /// Adds the no-good cut removing exactly `orders`: Σ of its p chosen
    /// z_kir ≤ p − 1 (every piece is placed once, so any other solution
    /// differs in at least one of them).
    pub fn exclude(&mut self, orders: &[Vec<usize>]) -> Result<(), PlanError> {
        self.incumbents.retain(|(o, _)| o != orders);
        let mut terms = Vec::new();
        for (k, o) in orders.iter().enumerate() {
            for (r, &i) in o.iter().enumerate() {
                let col = self.z[k][i].get(r).copied().flatten();
                terms.push((
                    col.ok_or(PlanError::Solver {
                        status: format!("arm {k}: sequence outside the model"),
                    })?,
                    1.0,
                ));
            }
        }
        self.milp
            .add_row(f64::NEG_INFINITY, terms.len() as f64 - 1.0, &terms)
    }

    /// Adds the cuts excluding every sequence that contains `conflict`, one
    /// row per round it can happen in ([`MakespanModel::conflict_row`]).
    /// Returns false (and adds nothing) when no sequence of the model can
    /// contain it.
    pub fn cut_conflict(&mut self, conflict: &Conflict) -> Result<bool, PlanError> {
        let rows: Vec<_> = conflict
            .rounds(self.rounds())
            .filter_map(|r| self.conflict_row(conflict, r))
            .collect();
        self.incumbents.retain(|(o, _)| !conflict.holds(o));
        for (terms, upper) in &rows {
            self.milp.add_row(f64::NEG_INFINITY, *upper, terms)?;
        }
        Ok(!rows.is_empty())
    }

    /// The most rounds a sequence of the model has.
    fn rounds(&self) -> usize {
        self.z.iter().flatten().map(Vec::len).max().unwrap_or(0)
    }

    /// The row Σ terms ≤ upper of a conflict cut in round `r`: the sum of its literals ≤
    /// their number − 1. Literals, each 0 or 1 at an integral z: an arm's
    /// round-r motion is z_kir (r = 0) or w_kair (from a), with e_kir (home)
    /// or z_kir − e_kir (not); standing still is 1 − Σ_i z_kir; a piece
    /// placed earlier is Σ_k Σ_{r'<r} z_kqr', picked later Σ_k Σ_{r'>r} z_kqr'.
    /// `None` when no sequence of the model contains the conflict in round `r`.
    pub fn conflict_row(&self, conflict: &Conflict, r: usize) -> Option<(Vec<(Col, f64)>, f64)> {
        let mut terms: Vec<(Col, f64)> = Vec::new();
        let (mut literals, mut constant) = (0.0, 0.0);
        for m in &conflict.motions {
            literals += 1.0;
            let zk = self.z.get(m.arm)?;
            let Some(i) = m.piece else {
                constant += 1.0;
                terms.extend(
                    zk.iter()
                        .filter_map(|zi| zi.get(r).copied().flatten())
                        .map(|c| (c, -1.0)),
                );
                continue;
            };
            let z = zk.get(i)?.get(r).copied().flatten()?;
            let e = self.e[m.arm][i][r]?;
            match (r, m.from) {
                (0, None) => terms.push((z, 1.0)),
                (0, Some(_)) | (_, None) => return None,
                (_, Some(a)) => terms.push((self.w[m.arm].get(a)?[i][r]?, 1.0)),
            }
            literals += 1.0;
            if m.home {
                terms.push((e, 1.0));
            } else {
                terms.extend([(z, 1.0), (e, -1.0)]);
            }
        }
        for &(q, placed) in &conflict.context {
            literals += 1.0;
            let before = satisfies(placed, r);
            let cols: Vec<Col> = self
                .z
                .iter()
                .flat_map(|zk| zk.get(q).into_iter().flatten().enumerate())
                .filter(|(rr, _)| before(*rr))
                .filter_map(|(_, c)| *c)
                .collect();
            if cols.is_empty() {
                return None;
            }
            terms.extend(cols.into_iter().map(|c| (c, 1.0)));
        }
        // A column may appear in two literals (z_ki0 twice): one term each.
        terms.sort_by_key(|(c, _)| c.index());
        let mut merged: Vec<(Col, f64)> = Vec::with_capacity(terms.len());
        for (c, v) in terms {
            match merged.last_mut() {
                Some((last, sum)) if last.index() == c.index() => *sum += v,
                _ => merged.push((c, v)),
            }
        }
        merged.retain(|(_, v)| *v != 0.0);
        Some((merged, literals - 1.0 - constant))
    }
}

/// The rounds r' in which a piece satisfies a condition of round `r`.
fn satisfies(placed: bool, r: usize) -> impl Fn(usize) -> bool {
    move |rr| if placed { rr < r } else { rr > r }
}
