//! A thin incremental wrapper over a HiGHS MILP: build once, solve, add rows
//! (no-good or subtour cuts), solve again on the same HiGHS instance.

use crate::error::PlanError;
use highs::{Col, HighsModelStatus, HighsOptionValue, Model, RowProblem, Sense};
use serde::Serialize;

/// HiGHS settings for every solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolverOptions {
    /// Wall-time limit of one solve, seconds; hitting it is a
    /// [`PlanError::Solver`] (the planner reports only proven optima).
    pub time_limit_s: f64,
    /// HiGHS threads. 1 by default: these models are small and threads cost
    /// more start-up than they save.
    pub threads: u32,
    /// HiGHS presolve of MIP solves (the LP relaxations solved first run
    /// without it, warm-started; measured: presolve triples their time).
    pub presolve: bool,
    /// Print HiGHS's log to the console (diagnosis only).
    pub log: bool,
    /// Subtour elimination of the routing MILP.
    pub subtours: Subtours,
    /// Which MILP models the total objective.
    pub formulation: Formulation,
}

/// The MILP of the total objective. Both are exact; they differ in speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// Positions when every route is short (the longest route the space
    /// admits is at most [`Formulation::SHORT_ROUTE`] pieces), else routing.
    #[default]
    Auto,
    /// Arc variables per arm with subtour elimination ([`Subtours`]).
    Routing,
    /// One binary per (arm, piece, position), the makespan model's
    /// structure: its LP relaxation cannot split a route beyond the cap, so
    /// on short routes it is usually integral (bilp_4: 9 ms → 0.7 ms median),
    /// but it grows with p²·R (rbilp_15: 40 ms → 0.5 s).
    Positions,
}

impl Formulation {
    /// [`Formulation::Auto`]'s threshold, measured on the synthetic cell:
    /// positions win up to 6 pieces on 2 arms (cap 3), routing from 8.
    pub const SHORT_ROUTE: usize = 3;
}

/// How the routing MILP eliminates subtours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Subtours {
    /// Lifted MTZ order variables: one MIP solve.
    Mtz,
    /// SECs separated on the LP relaxation, then cycle cuts after each MIP
    /// solve that has a cycle, until none. Faster on every bench instance
    /// (the relaxation is much tighter than MTZ's).
    #[default]
    Lazy,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            time_limit_s: 60.0,
            threads: 1,
            presolve: true,
            log: false,
            subtours: Subtours::Lazy,
            formulation: Formulation::Auto,
        }
    }
}

/// A HiGHS model kept across solves.
pub(crate) struct Milp {
    /// `None` only transiently while HiGHS owns it during a solve.
    model: Option<Model>,
    /// The presolve setting of MIP solves.
    presolve: bool,
}

impl Milp {
    /// Hands the problem to HiGHS with `options` and proven-optimal gaps.
    pub fn new(problem: RowProblem, options: &SolverOptions) -> Result<Self, PlanError> {
        let mut model = Model::try_new(problem).map_err(|s| PlanError::Solver {
            status: format!("{s:?}"),
        })?;
        model.set_sense(Sense::Minimise);
        option(&mut model, "threads", options.threads.max(1) as i32)?;
        option(
            &mut model,
            "presolve",
            if options.presolve { "on" } else { "off" },
        )?;
        option(&mut model, "time_limit", options.time_limit_s)?;
        // Proven optimum: the default relative gap (1e-4) could stop at a
        // near-optimal solution and break BSEQ == R-BILP.
        option(&mut model, "mip_rel_gap", 0.0)?;
        option(&mut model, "mip_abs_gap", 1e-9)?;
        // Measured on the bench instances: the feasibility-jump heuristic
        // costs more than it saves on these small models (rbilp_4 median of
        // per-instance minima 1.8 ms → 0.8 ms).
        option(&mut model, "mip_heuristic_run_feasibility_jump", false)?;
        if options.log {
            option(&mut model, "output_flag", true)?;
            option(&mut model, "log_to_console", true)?;
        }
        Ok(Self {
            model: Some(model),
            presolve: options.presolve,
        })
    }

    /// Solves; `Ok(None)` when infeasible, the column values when optimal.
    pub fn solve(&mut self) -> Result<Option<Vec<f64>>, PlanError> {
        self.run(false)
    }

    /// Solves for any solution with objective below `cutoff` (HiGHS's
    /// `objective_bound`), stopping at the first it finds: `Ok(None)` when
    /// it proves there is none. Cheaper than an optimum: nothing is proven
    /// about the solution found, only about its absence.
    pub fn solve_below(&mut self, cutoff: f64) -> Result<Option<Vec<f64>>, PlanError> {
        let model = self.model_mut()?;
        option(model, "objective_bound", cutoff)?;
        option(model, "mip_max_improving_sols", 1)?;
        let out = self.run(true);
        if let Ok(model) = self.model_mut() {
            option(model, "objective_bound", f64::INFINITY)?;
            option(model, "mip_max_improving_sols", i32::MAX)?;
        }
        out
    }

    /// One HiGHS solve; with `first`, a solution at the solution limit or a
    /// proof that none beats the objective bound are answers too.
    fn run(&mut self, first: bool) -> Result<Option<Vec<f64>>, PlanError> {
        let model = self.model.take().ok_or_else(lost)?;
        let solved = model.try_solve().map_err(|s| PlanError::Solver {
            status: format!("{s:?}"),
        })?;
        let out = match solved.status() {
            HighsModelStatus::Optimal => Ok(Some(solved.get_solution().columns().to_vec())),
            HighsModelStatus::ReachedSolutionLimit if first => {
                Ok(Some(solved.get_solution().columns().to_vec()))
            }
            HighsModelStatus::Infeasible => Ok(None),
            HighsModelStatus::ObjectiveBound if first => Ok(None),
            other => Err(PlanError::Solver {
                status: format!("{other:?}"),
            }),
        };
        self.model = Some(Model::from(solved));
        out
    }

    /// The model between solves.
    fn model_mut(&mut self) -> Result<&mut Model, PlanError> {
        self.model.as_mut().ok_or_else(lost)
    }

    /// Switches the next solves to the LP relaxation (warm-started dual
    /// simplex, no presolve) or back to the MIP.
    pub fn set_relaxation(&mut self, on: bool) -> Result<(), PlanError> {
        let presolve = self.presolve && !on;
        let model = self.model_mut()?;
        option(model, "solve_relaxation", on)?;
        option(model, "presolve", if presolve { "on" } else { "off" })
    }

    /// Offers HiGHS a feasible solution (every column's value) as the
    /// incumbent of the next solve; it prunes with it and still proves the optimum.
    pub fn set_start(&mut self, cols: &[f64]) -> Result<(), PlanError> {
        let model = self.model_mut()?;
        model
            .try_set_solution(Some(cols), None, None, None)
            .map_err(|s| PlanError::Solver {
                status: format!("setting the MIP start: {s:?}"),
            })
    }

    /// Adds the row `lower ≤ Σ coef·col ≤ upper` for the next solve.
    pub fn add_row(
        &mut self,
        lower: f64,
        upper: f64,
        terms: &[(Col, f64)],
    ) -> Result<(), PlanError> {
        let model = self.model_mut()?;
        model
            .try_add_row(lower..=upper, terms.iter().copied())
            .map_err(|s| PlanError::Solver {
                status: format!("adding a cut: {s:?}"),
            })?;
        Ok(())
    }
}

fn option<V: HighsOptionValue>(model: &mut Model, name: &str, value: V) -> Result<(), PlanError> {
    model
        .try_set_option(name, value)
        .map_err(|_| PlanError::Solver {
            status: format!("HiGHS refused option {name}"),
        })
}

/// The error once a failed solve has lost the HiGHS model.
fn lost() -> PlanError {
    PlanError::Solver {
        status: "model lost after a failed solve".into(),
    }
}

/// Whether a binary column is set in a solution.
pub(crate) fn is_set(values: &[f64], col: Col) -> bool {
    values.get(col.index()).is_some_and(|&v| v > 0.5)
}
