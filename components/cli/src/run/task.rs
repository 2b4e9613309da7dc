//! The task `tma run` sends: the scenario's pieces as a `TMA_TASK_REQUEST`,
//! and the names of its enumerations on the command line.
//!
//! Pieces are numbered `1..=n` in scenario order and carry the cell's grasp
//! poses, exactly as `tma-sim-bridge` numbers the pieces it places
//! (`CELL_STATE` ids) and the global motion planner's scenarios do, so the
//! bus agrees on which piece is which.

use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_lcmtypes::tma::{Piece, TaskRequest};
use tma_wire::convert::pose_from_frame;

/// One enumeration of `task_request_t`: its command-line names and codes.
pub struct Names {
    /// The flag, for error messages (`--algorithm`).
    pub flag: &'static str,
    /// (name, code) pairs, the code being the message's constant.
    pub values: &'static [(&'static str, i8)],
}

impl Names {
    /// The code of `name`, or an error naming the flag and every accepted name.
    pub fn parse(&self, name: &str) -> Result<i8, String> {
        self.values
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, c)| c)
            .ok_or_else(|| {
                let all: Vec<&str> = self.values.iter().map(|(n, _)| *n).collect();
                format!(
                    "{}: expected one of {}, got {name:?}",
                    self.flag,
                    all.join(", ")
                )
            })
    }

    /// The name of `code` (`"?<code>"` for a code this build does not know).
    pub fn name(&self, code: i8) -> String {
        self.values
            .iter()
            .find(|&&(_, c)| c == code)
            .map_or_else(|| format!("?{code}"), |(n, _)| n.to_string())
    }
}

/// `--algorithm`: the task planner's algorithms.
pub const ALGORITHMS: Names = Names {
    flag: "--algorithm",
    values: &[
        ("bilp", TaskRequest::ALGORITHM_BILP),
        ("r-bilp", TaskRequest::ALGORITHM_R_BILP),
        ("cr-bilp", TaskRequest::ALGORITHM_CR_BILP),
        ("bseq", TaskRequest::ALGORITHM_BSEQ),
        ("wseq", TaskRequest::ALGORITHM_WSEQ),
        ("rseq", TaskRequest::ALGORITHM_RSEQ),
    ],
};

/// `--strategy`: the global motion planner's execution strategies.
pub const STRATEGIES: Names = Names {
    flag: "--strategy",
    values: &[
        ("sequential", TaskRequest::STRATEGY_SEQUENTIAL),
        ("hybrid", TaskRequest::STRATEGY_HYBRID),
        ("parallel", TaskRequest::STRATEGY_PARALLEL),
        ("coordinated", TaskRequest::STRATEGY_COORDINATED),
        ("async", TaskRequest::STRATEGY_ASYNC),
    ],
};

/// `--safe-point`: the hybrid strategy's safe-point searches.
pub const SAFE_POINTS: Names = Names {
    flag: "--safe-point",
    values: &[
        ("binary", TaskRequest::SAFE_POINT_BINARY),
        ("linear", TaskRequest::SAFE_POINT_LINEAR),
        ("exponential", TaskRequest::SAFE_POINT_EXPONENTIAL),
    ],
};

/// `--objective`: what the task planner minimises.
pub const OBJECTIVES: Names = Names {
    flag: "--objective",
    values: &[
        ("default", TaskRequest::OBJECTIVE_DEFAULT),
        ("time", TaskRequest::OBJECTIVE_TIME),
        ("distance", TaskRequest::OBJECTIVE_DISTANCE),
        ("makespan", TaskRequest::OBJECTIVE_MAKESPAN),
        ("async", TaskRequest::OBJECTIVE_ASYNC),
    ],
};

/// `--balance`: the task planner's balance constraint (what the bus carries).
pub const BALANCES: Names = Names {
    flag: "--balance",
    values: &[
        ("auto", TaskRequest::BALANCE_AUTO),
        ("off", TaskRequest::BALANCE_OFF),
        ("strict", TaskRequest::BALANCE_STRICT),
    ],
};

/// The planning choices of one task, as message codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskChoice {
    /// `task_request_t::ALGORITHM_*`.
    pub algorithm: i8,
    /// `task_request_t::STRATEGY_*`.
    pub strategy: i8,
    /// `task_request_t::SAFE_POINT_*`.
    pub safe_point: i8,
    /// `task_request_t::OBJECTIVE_*`.
    pub objective: i8,
    /// `task_request_t::BALANCE_*`.
    pub balance: i8,
    /// Seed of the planner's random choices (RSEQ).
    pub seed: u64,
}

impl TaskChoice {
    /// The choice from command-line names (each checked, errors name the flag).
    pub fn parse(
        algorithm: &str,
        strategy: &str,
        safe_point: &str,
        objective: &str,
        balance: &str,
        seed: u64,
    ) -> Result<Self, String> {
        Ok(Self {
            algorithm: ALGORITHMS.parse(algorithm)?,
            strategy: STRATEGIES.parse(strategy)?,
            safe_point: SAFE_POINTS.parse(safe_point)?,
            objective: OBJECTIVES.parse(objective)?,
            balance: BALANCES.parse(balance)?,
            seed,
        })
    }
}

/// The pieces of `scenario` as the bus numbers them (ids `1..=n`, grasp poses).
pub fn pieces(cell: &Cell, scenario: &Scenario) -> Vec<Piece> {
    scenario
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| Piece {
            id: tma_wire::bus_piece_id(i),
            name: p.id.clone(),
            pick: pose_from_frame(&cell.grasp_pose(p.pick.x, p.pick.y, p.pick.yaw)),
            place: pose_from_frame(&cell.grasp_pose(p.place.x, p.place.y, p.place.yaw)),
        })
        .collect()
}

/// The task request for `scenario` with `choice` (executed, not plan-only).
pub fn task_request(
    cell: &Cell,
    scenario: &Scenario,
    request_id: i64,
    choice: &TaskChoice,
    utime: i64,
) -> TaskRequest {
    let pieces = pieces(cell, scenario);
    TaskRequest {
        utime,
        request_id,
        algorithm: choice.algorithm,
        objective: choice.objective,
        strategy: choice.strategy,
        safe_point: choice.safe_point,
        balance: choice.balance,
        plan_only: false,
        num_pieces: pieces.len() as i32,
        pieces,
        max_iterations: 0,
        time_limit_s: 0.0,
        seed: choice.seed as i64,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_lcmtypes::Message;

    fn cell() -> Cell {
        Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).unwrap()
    }

    #[test]
    fn names_round_trip_and_bad_names_list_the_choices() {
        for n in [&ALGORITHMS, &STRATEGIES, &SAFE_POINTS, &OBJECTIVES] {
            for &(name, code) in n.values {
                assert_eq!(n.parse(name), Ok(code));
                assert_eq!(n.name(code), name);
            }
        }
        let e = STRATEGIES.parse("zigzag").unwrap_err();
        assert!(
            e.contains("--strategy") && e.contains("coordinated") && e.contains("zigzag"),
            "{e}"
        );
        assert_eq!(ALGORITHMS.name(42), "?42");
    }

    #[test]
    fn the_request_numbers_pieces_as_the_sim_bridge_does() {
        let cell = cell();
        let sc = Scenario::random(&cell, 4, 11).unwrap();
        let choice =
            TaskChoice::parse("cr-bilp", "coordinated", "binary", "default", "auto", 11).unwrap();
        let req = task_request(&cell, &sc, 7, &choice, 0);
        assert!(req.encode().is_ok());
        assert_eq!(req.num_pieces, 4);
        for (i, (p, s)) in req.pieces.iter().zip(&sc.pieces).enumerate() {
            assert_eq!(p.id, i as i32 + 1);
            assert_eq!(p.name, s.id);
            assert!((p.pick.position[0] - s.pick.x).abs() < 1e-12);
            assert!((p.place.position[1] - s.place.y).abs() < 1e-12);
        }
        assert_eq!(req.algorithm, TaskRequest::ALGORITHM_CR_BILP);
        assert_eq!(req.strategy, TaskRequest::STRATEGY_COORDINATED);
    }
}
