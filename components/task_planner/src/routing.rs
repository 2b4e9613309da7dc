//! The routing MILP of BILP and R-BILP (DESIGN.md, "The TP model"), total objective.
//!
//! Variables per arm k, only for pieces the [`Space`] allows it:
//! y_ki (arm k handles piece i), arcs x_k(H,P_i), x_k(D_i,P_j), x_k(D_i,H) and
//! the idle arc x_k(H,H). Constraints: Σ_k y_ki = 1; leave home once and come
//! back once, or idle; flow into P_i and out of D_i equal y_ki; balance
//! Σ_i y_ki ≤ cap. Subtours are eliminated with one order variable u_i per
//! piece (a piece sits on one arm, so one u suffices) in the lifted
//! Desrochers–Laporte form of MTZ, with
//! X_ij = Σ_k x_k(D_i,P_j) and L the longest route:
//! u_i − u_j + L·X_ij + (L−2)·X_ji ≤ L − 1, 1 ≤ u_i ≤ L, and u_i = 1 exactly
//! when P_i is first (u_i ≤ L − (L−1)·Σ_k x_k(H,P_i), u_i ≥ 2 − Σ_k x_k(H,P_i)).
//! It is exact for any number of pieces.

use crate::error::PlanError;
use crate::milp::{is_set, Milp, SolverOptions};
use crate::problem::{Arc, Metric, Problem};
use crate::space::Space;
use highs::{Col, RowProblem};
use serde::Serialize;

/// How the routing MILP eliminates subtours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Subtours {
    /// Lifted MTZ order variables: one solve.
    #[default]
    Mtz,
    /// Cycle cuts added after each solve that has a cycle, until none.
    Lazy,
}

/// The built model and the columns needed to read a solution and to cut it.
pub(crate) struct RoutingModel {
    milp: Milp,
    /// `start[k][i]`: x_k(H, P_i).
    start: Vec<Vec<Option<Col>>>,
    /// `link[k][i][j]`: x_k(D_i, P_j).
    link: Vec<Vec<Vec<Option<Col>>>>,
    /// `end[k][i]`: x_k(D_i, H).
    end: Vec<Vec<Option<Col>>>,
    /// `idle[k]`: x_k(H, H).
    idle: Vec<Col>,
    /// Subtours are cut lazily (no MTZ rows).
    lazy: bool,
}

impl RoutingModel {
    /// Builds the model of a validated problem over `space`, minimising `metric`.
    pub fn build(
        problem: &Problem,
        metric: Metric,
        space: &Space,
        options: &SolverOptions,
    ) -> Result<Self, PlanError> {
        let p = space.num_pieces();
        let kk = space.num_arms();
        let mut pb = RowProblem::default();
        let bin = |pb: &mut RowProblem, cost: f64| pb.add_integer_column(cost, 0.0..=1.0);
        let mut y = vec![vec![None; p]; kk];
        let mut start = vec![vec![None; p]; kk];
        let mut end = vec![vec![None; p]; kk];
        let mut link = vec![vec![vec![None; p]; p]; kk];
        let mut idle = Vec::with_capacity(kk);
        for k in 0..kk {
            let t = problem.table(k, metric);
            let ok = &space.allowed[k];
            idle.push(bin(&mut pb, 0.0));
            for i in (0..p).filter(|&i| ok[i]) {
                y[k][i] = Some(bin(&mut pb, t.cost(Arc::PickToPlace(i))));
                start[k][i] = Some(bin(&mut pb, t.cost(Arc::HomeToPick(i))));
                end[k][i] = Some(bin(&mut pb, t.cost(Arc::PlaceToHome(i))));
                for j in (0..p).filter(|&j| j != i && ok[j]) {
                    link[k][i][j] = Some(bin(&mut pb, t.cost(Arc::PlaceToPick(i, j))));
                }
            }
        }
        // Longest possible route, for MTZ.
        let longest = space.longest_route().max(2) as f64;
        let mtz = options.subtours == Subtours::Mtz;
        let u: Vec<Col> = if mtz {
            (0..p).map(|_| pb.add_column(0.0, 1.0..=longest)).collect()
        } else {
            Vec::new()
        };

        for i in 0..p {
            let assign: Vec<(Col, f64)> =
                y.iter().filter_map(|yk| yk[i]).map(|c| (c, 1.0)).collect();
            pb.add_row(1.0..=1.0, &assign);
        }
        for k in 0..kk {
            let leave: Vec<(Col, f64)> = std::iter::once(idle[k])
                .chain(start[k].iter().flatten().copied())
                .map(|c| (c, 1.0))
                .collect();
            pb.add_row(1.0..=1.0, &leave);
            let back: Vec<(Col, f64)> = std::iter::once(idle[k])
                .chain(end[k].iter().flatten().copied())
                .map(|c| (c, 1.0))
                .collect();
            pb.add_row(1.0..=1.0, &back);
            for i in 0..p {
                let Some(yki) = y[k][i] else { continue };
                // Into P_i: from home or from some D_j.
                let mut into = vec![(yki, -1.0)];
                into.extend(start[k][i].map(|c| (c, 1.0)));
                into.extend((0..p).filter_map(|j| link[k][j][i]).map(|c| (c, 1.0)));
                pb.add_row(0.0..=0.0, &into);
                // Out of D_i: to home or to some P_j.
                let mut out = vec![(yki, -1.0)];
                out.extend(end[k][i].map(|c| (c, 1.0)));
                out.extend(link[k][i].iter().flatten().map(|&c| (c, 1.0)));
                pb.add_row(0.0..=0.0, &out);
            }
            if let Some(cap) = space.cap {
                let load: Vec<(Col, f64)> = y[k].iter().flatten().map(|&c| (c, 1.0)).collect();
                pb.add_row(..=cap as f64, &load);
            }
        }
        // Lifted MTZ on the aggregated arcs.
        let l = longest;
        for i in (0..p).filter(|_| mtz) {
            let firsts: Vec<Col> = (0..kk).filter_map(|k| start[k][i]).collect();
            let mut upper = vec![(u[i], 1.0)];
            upper.extend(firsts.iter().map(|&c| (c, l - 1.0)));
            pb.add_row(..=l, &upper);
            let mut lower = vec![(u[i], 1.0)];
            lower.extend(firsts.iter().map(|&c| (c, 1.0)));
            pb.add_row(2.0.., &lower);
            for j in (0..p).filter(|&j| j != i) {
                let mut row = vec![(u[i], 1.0), (u[j], -1.0)];
                row.extend((0..kk).filter_map(|k| link[k][i][j]).map(|c| (c, l)));
                row.extend((0..kk).filter_map(|k| link[k][j][i]).map(|c| (c, l - 2.0)));
                if row.len() > 2 {
                    pb.add_row(..=l - 1.0, &row);
                }
            }
        }
        Ok(Self {
            milp: Milp::new(pb, options)?,
            start,
            link,
            end,
            idle,
            lazy: !mtz,
        })
    }

    /// Solves; `Ok(None)` when no sequence is left (infeasible), else per-arm
    /// orders. With lazy subtours, re-solves after cutting every cycle found
    /// (Σ_k Σ_{i≠j ∈ S} x_k(D_i,P_j) ≤ |S| − 1) until the routes are paths.
    pub fn solve(&mut self) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        loop {
            let Some(x) = self.milp.solve()? else {
                return Ok(None);
            };
            let (orders, cycles) = self.read(&x)?;
            if cycles.is_empty() {
                return Ok(Some(orders));
            }
            if !self.lazy {
                return Err(PlanError::Solver {
                    status: "subtour despite MTZ".into(),
                });
            }
            for cycle in cycles {
                let mut terms = Vec::new();
                for links in &self.link {
                    for &i in &cycle {
                        terms.extend(cycle.iter().filter_map(|&j| links[i][j]).map(|c| (c, 1.0)));
                    }
                }
                self.milp
                    .add_row(f64::NEG_INFINITY, cycle.len() as f64 - 1.0, &terms)?;
            }
        }
    }

    /// The routes from home of a solution, and the cycles not through home.
    #[allow(clippy::type_complexity)]
    fn read(&self, x: &[f64]) -> Result<(Vec<Vec<usize>>, Vec<Vec<usize>>), PlanError> {
        let kk = self.idle.len();
        let p = self.start.first().map_or(0, Vec::len);
        let next =
            |k: usize, i: usize| (0..p).find(|&j| self.link[k][i][j].is_some_and(|c| is_set(x, c)));
        let mut orders = Vec::with_capacity(kk);
        let mut cycles = Vec::new();
        let mut seen = vec![false; p];
        for k in 0..kk {
            let mut order = Vec::new();
            if !is_set(x, self.idle[k]) {
                let mut cur = (0..p).find(|&i| self.start[k][i].is_some_and(|c| is_set(x, c)));
                while let Some(i) = cur {
                    if order.len() > p || seen[i] {
                        return Err(PlanError::Solver {
                            status: format!("arm {k}: route does not return home"),
                        });
                    }
                    seen[i] = true;
                    order.push(i);
                    cur = next(k, i);
                }
                let last = order.last().copied();
                if !last.is_some_and(|i| self.end[k][i].is_some_and(|c| is_set(x, c))) {
                    return Err(PlanError::Solver {
                        status: format!("arm {k}: route does not end at home"),
                    });
                }
            }
            orders.push(order);
        }
        // Pieces not on a route from home sit on cycles of links.
        for k in 0..kk {
            for i0 in 0..p {
                if seen[i0] || next(k, i0).is_none() {
                    continue;
                }
                let mut cycle = Vec::new();
                let mut cur = Some(i0);
                while let Some(i) = cur.filter(|&i| !seen[i]) {
                    seen[i] = true;
                    cycle.push(i);
                    cur = next(k, i);
                }
                cycles.push(cycle);
            }
        }
        Ok((orders, cycles))
    }

    /// Adds the no-good cut that removes exactly `orders`: Σ over its chosen
    /// arcs (idle arcs included) of x ≤ |chosen| − 1. The chosen arcs form
    /// complete routes saturating every degree constraint, so the only
    /// solution containing all of them is `orders` itself.
    pub fn exclude(&mut self, orders: &[Vec<usize>]) -> Result<(), PlanError> {
        let mut chosen = Vec::new();
        for (k, o) in orders.iter().enumerate() {
            let missing = || PlanError::Solver {
                status: format!("arm {k}: sequence outside the model"),
            };
            match (o.first(), o.last()) {
                (Some(&f), Some(&l)) => {
                    chosen.push(self.start[k][f].ok_or_else(missing)?);
                    for w in o.windows(2) {
                        chosen.push(self.link[k][w[0]][w[1]].ok_or_else(missing)?);
                    }
                    chosen.push(self.end[k][l].ok_or_else(missing)?);
                }
                _ => chosen.push(self.idle[k]),
            }
        }
        let terms: Vec<(Col, f64)> = chosen.iter().map(|&c| (c, 1.0)).collect();
        self.milp
            .add_row(f64::NEG_INFINITY, chosen.len() as f64 - 1.0, &terms)
    }
}
