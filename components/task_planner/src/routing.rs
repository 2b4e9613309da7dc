//! The routing MILP of BILP and R-BILP (DESIGN.md, "The TP model"), total objective.
//!
//! Variables per arm k, only for pieces the [`Space`] allows it:
//! y_ki (arm k handles piece i), arcs x_k(H,P_i), x_k(D_i,P_j), x_k(D_i,H) and
//! the idle arc x_k(H,H). Constraints: Σ_k y_ki = 1; leave home once and come
//! back once, or idle; flow into P_i and out of D_i equal y_ki; balance
//! Σ_i y_ki ≤ cap·(1 − x_k(H,H)); an idle arm handles nothing,
//! y_ki + x_k(H,H) ≤ 1.
//!
//! Subtours, exact for any number of pieces, either way ([`Subtours`]):
//! * cutting planes (default): subtour elimination constraints (SECs) on
//!   X_ij = Σ_k x_k(D_i,P_j), Σ_{i≠j∈S} X_ij ≤ |S| − 1, and per arm the
//!   generalised Σ_{i≠j∈S} x_k(D_i,P_j) ≤ Σ_{i∈S∖{t}} y_ki, separated
//!   exactly on the LP relaxation ([`crate::separation`]) until none is
//!   violated; an integral LP optimum is then the proven optimum, otherwise
//!   the MIP is solved and every cycle in its solution cut until none is left.
//! * lifted MTZ: one order variable u_i per piece (a piece sits on one arm,
//!   so one u suffices) in the Desrochers–Laporte form, with L the longest
//!   route: u_i − u_j + L·X_ij + (L−2)·X_ji ≤ L − 1, 1 ≤ u_i ≤ L, and u_i = 1
//!   exactly when P_i is first (u_i ≤ L − (L−1)·Σ_k x_k(H,P_i),
//!   u_i ≥ 2 − Σ_k x_k(H,P_i)). One MIP solve, but a weak relaxation.
//!
//! Every MIP solve gets a heuristic sequence as its start ([`crate::incumbent`]).

use crate::error::PlanError;
use crate::incumbent::total_incumbents;
use crate::milp::{is_set, Milp, SolverOptions, Subtours};
use crate::problem::{Arc, Metric, Problem};
use crate::separation::violated_sets;
use crate::space::Space;
use highs::{Col, RowProblem};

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
    /// `y[k][i]`: arm k handles piece i.
    y: Vec<Vec<Option<Col>>>,
    /// MTZ order variables (empty when lazy).
    u: Vec<Col>,
    /// Number of columns.
    num_cols: usize,
    /// Subtours are cut lazily (no MTZ rows).
    lazy: bool,
    /// The root LP has been cut (lazy only; once per model).
    root_cuts_done: bool,
    /// MIP starts, best first: heuristic sequences and their column values.
    /// The first is offered before each solve; a no-good cut drops its sequence.
    incumbents: Vec<(Vec<Vec<usize>>, Vec<f64>)>,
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
                // An idle arm handles nothing (without it the LP, and the
                // MIP without MTZ, may park pieces on a cycle of an idle arm).
                pb.add_row(..=1.0, [(yki, 1.0), (idle[k], 1.0)]);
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
                // Σ_i y_ki ≤ cap·(1 − x_k(H,H)): the cap binds only a working
                // arm. Same integer points as Σ_i y_ki ≤ cap, but the LP can
                // no longer run half of an over-long route on each arm
                // (measured: BILP's root gap on bilp_4 closes).
                let mut load: Vec<(Col, f64)> = y[k].iter().flatten().map(|&c| (c, 1.0)).collect();
                load.push((idle[k], cap as f64));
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
        let num_cols = pb.num_cols();
        let mut model = Self {
            milp: Milp::new(pb, options)?,
            start,
            link,
            end,
            idle,
            y,
            u,
            num_cols,
            lazy: !mtz,
            root_cuts_done: false,
            incumbents: Vec::new(),
        };
        model.incumbents = total_incumbents(problem, metric, space)
            .into_iter()
            .filter_map(|o| model.values(&o).map(|v| (o, v)))
            .collect();
        Ok(model)
    }

    /// The column values of a sequence of the model's space, `None` when it
    /// uses a column the model does not have.
    fn values(&self, orders: &[Vec<usize>]) -> Option<Vec<f64>> {
        let mut x = vec![0.0; self.num_cols];
        for (k, o) in orders.iter().enumerate() {
            let (Some(&f), Some(&l)) = (o.first(), o.last()) else {
                x[self.idle[k].index()] = 1.0;
                continue;
            };
            x[self.start[k][f]?.index()] = 1.0;
            x[self.end[k][l]?.index()] = 1.0;
            for (pos, &i) in o.iter().enumerate() {
                x[self.y[k][i]?.index()] = 1.0;
                if let Some(u) = self.u.get(i) {
                    x[u.index()] = (pos + 1) as f64;
                }
            }
            for w in o.windows(2) {
                x[self.link[k][w[0]][w[1]]?.index()] = 1.0;
            }
        }
        Some(x)
    }

    /// Solves; `Ok(None)` when no sequence is left (infeasible), else per-arm
    /// orders. With lazy subtours, re-solves after cutting every cycle found
    /// (Σ_k Σ_{i≠j ∈ S} x_k(D_i,P_j) ≤ |S| − 1) until the routes are paths.
    pub fn solve(&mut self) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        if self.lazy && !self.root_cuts_done {
            self.root_cuts_done = true;
            match self.cut_relaxation()? {
                None => return Ok(None),
                // An integral LP optimum without subtours is the MIP optimum.
                Some(x) if x.iter().all(|v| v.min(1.0 - v).abs() < 1e-9) => {
                    let (orders, cycles) = self.read(&x)?;
                    if cycles.is_empty() {
                        return Ok(Some(orders));
                    }
                }
                Some(_) => {}
            }
        }
        loop {
            if let Some((_, values)) = self.incumbents.first() {
                self.milp.set_start(values)?;
            }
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
                self.cut_subtour(&cycle)?;
            }
        }
    }

    /// Adds Σ_k Σ_{i≠j ∈ S} x_k(D_i,P_j) ≤ |S| − 1.
    fn cut_subtour(&mut self, set: &[usize]) -> Result<(), PlanError> {
        let mut terms = Vec::new();
        for links in &self.link {
            for &i in set {
                terms.extend(set.iter().filter_map(|&j| links[i][j]).map(|c| (c, 1.0)));
            }
        }
        self.milp
            .add_row(f64::NEG_INFINITY, set.len() as f64 - 1.0, &terms)
    }

    /// Adds arm k's generalised SEC Σ_{i≠j∈S} x_k(D_i,P_j) − Σ_{i∈S∖{t}} y_ki ≤ 0.
    fn cut_arm_subtour(&mut self, k: usize, set: &[usize], t: usize) -> Result<(), PlanError> {
        let mut terms = Vec::new();
        for &i in set {
            terms.extend(
                set.iter()
                    .filter_map(|&j| self.link[k][i][j])
                    .map(|c| (c, 1.0)),
            );
            if i != t {
                terms.extend(self.y[k][i].map(|c| (c, -1.0)));
            }
        }
        self.milp.add_row(f64::NEG_INFINITY, 0.0, &terms)
    }

    /// Root cutting planes: solves the LP relaxation and adds every violated
    /// subtour constraint ([`crate::separation`]) until none is left, so the
    /// MIP starts from the subtour-free LP bound. Returns the final LP
    /// solution, `None` when the LP is infeasible.
    fn cut_relaxation(&mut self) -> Result<Option<Vec<f64>>, PlanError> {
        self.milp.set_relaxation(true)?;
        let p = self.start.first().map_or(0, Vec::len);
        let value = |x: &[f64], c: Option<Col>| c.map_or(0.0, |c| x[c.index()]);
        let last = loop {
            let Some(x) = self.milp.solve()? else {
                break None;
            };
            let sum = |cols: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..p).map(cols).collect() };
            let mut found = 0;
            // Aggregated over arms (demand 1), then per arm (demand y_k).
            for arm in std::iter::once(None).chain((0..self.idle.len()).map(Some)) {
                let arms: Vec<usize> = arm.map_or((0..self.idle.len()).collect(), |k| vec![k]);
                let home = sum(&|i| arms.iter().map(|&k| value(&x, self.start[k][i])).sum());
                let link: Vec<Vec<f64>> = (0..p)
                    .map(|i| sum(&|j| arms.iter().map(|&k| value(&x, self.link[k][i][j])).sum()))
                    .collect();
                let demand = match arm {
                    None => vec![1.0; p],
                    Some(k) => sum(&|i| value(&x, self.y[k][i])),
                };
                let sets = violated_sets(&home, &link, &demand);
                for (set, t) in sets {
                    found += 1;
                    match arm {
                        None => self.cut_subtour(&set)?,
                        Some(k) => self.cut_arm_subtour(k, &set, t)?,
                    }
                }
            }
            if found == 0 {
                break Some(x);
            }
        };
        self.milp.set_relaxation(false)?;
        Ok(last)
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
        self.incumbents.retain(|(o, _)| o != orders);
        let terms: Vec<(Col, f64)> = chosen.iter().map(|&c| (c, 1.0)).collect();
        self.milp
            .add_row(f64::NEG_INFINITY, chosen.len() as f64 - 1.0, &terms)
    }
}
