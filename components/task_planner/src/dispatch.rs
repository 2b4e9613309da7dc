//! [`plan`]: one entry point for every [`Algorithm`], what the task-planner
//! process and `tma plan` call. It sits above the planner and CR-BILP.

use crate::crbilp::crbilp;
use crate::error::PlanError;
use crate::oracle::{CollisionOracle, CollisionVerdict};
use crate::planner::{baseline, bilp, ms, rbilp, Algorithm, Baseline, Options, Plan};
use crate::problem::Problem;
use std::time::Instant;

/// Runs `algorithm`. CR-BILP needs `oracle`; for the others an oracle, when
/// given, checks the result once (`collision_free` is then set), which is how
/// the paper's Table 2 counts colliding R-BILP sequences.
pub fn plan(
    problem: &Problem,
    algorithm: Algorithm,
    options: &Options,
    oracle: Option<&mut dyn CollisionOracle>,
) -> Result<Plan, PlanError> {
    let mut result = match algorithm {
        Algorithm::CrBilp => {
            return crbilp(problem, options, oracle.ok_or(PlanError::MissingOracle)?)
        }
        Algorithm::Bilp => bilp(problem, options)?,
        Algorithm::RBilp => rbilp(problem, options)?,
        Algorithm::Bseq => baseline(problem, Baseline::Best, options)?,
        Algorithm::Wseq => baseline(problem, Baseline::Worst, options)?,
        Algorithm::Rseq => baseline(problem, Baseline::Random, options)?,
    };
    if let Some(oracle) = oracle {
        let t = Instant::now();
        let verdict = oracle.check(&result.sequence);
        result.timings.collision_check_ms = ms(t);
        match verdict {
            CollisionVerdict::Free => result.collision_free = Some(true),
            CollisionVerdict::Collision(found)
            | CollisionVerdict::Delayed {
                collisions: found, ..
            } => {
                result.collision_free = Some(false);
                result.collisions.extend(found);
            }
            CollisionVerdict::Unavailable { reason } => {
                return Err(PlanError::Oracle {
                    iteration: 1,
                    reason,
                })
            }
        }
    }
    Ok(result)
}
