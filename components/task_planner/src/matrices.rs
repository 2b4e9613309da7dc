//! From a motion planner's node-to-node estimates to a [`Problem`].
//!
//! Both the bus process (from `tma.estimate_t`) and in-process callers (from
//! the motion planner library) describe one arm by [`NodeMatrices`] over the
//! node order of [`node_index`]: home, then pick and place of every piece.
//! Missing entries (`None`) are motions the arm cannot make; a piece whose
//! pick, pick-and-place or return is missing is not reachable by that arm. A
//! missing transfer D_i → P_j between two reachable pieces costs
//! [`NO_TRANSFER_S`], so the optimum avoids it whenever any other order exists.

use crate::error::PlanError;
use crate::problem::{Arc, ArmInput, CostTable, PieceId, Problem, Reach};

/// Cost of a place-to-pick transfer the motion planner found no motion for, s.
pub const NO_TRANSFER_S: f64 = 1.0e4;

/// One of the nodes of an arm's graph, by piece index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeSlot {
    /// The arm's home.
    Home,
    /// Pick of the piece at this index.
    Pick(usize),
    /// Place of the piece at this index.
    Place(usize),
}

/// The position of a node in the matrices: home 0, pick i at 1 + 2i, place i at 2 + 2i.
pub fn node_index(slot: NodeSlot) -> usize {
    match slot {
        NodeSlot::Home => 0,
        NodeSlot::Pick(i) => 1 + 2 * i,
        NodeSlot::Place(i) => 2 + 2 * i,
    }
}

/// How many nodes a task of `pieces` pieces has.
pub fn node_count(pieces: usize) -> usize {
    1 + 2 * pieces
}

/// One arm's estimates over the nodes of [`node_index`].
#[derive(Clone, Debug, PartialEq)]
pub struct NodeMatrices {
    /// The arm's name.
    pub arm: String,
    /// Per node: the arm reaches it.
    pub reachable: Vec<bool>,
    /// `time_s[u][v]`, s; `None` where the arm cannot move from u to v.
    pub time_s: Vec<Vec<Option<f64>>>,
    /// `distance_m[u][v]`, m (BILP): every arc, reachable or not (the motion
    /// planners send straight-line node distances).
    pub distance_m: Vec<Vec<Option<f64>>>,
}

fn check_shape(m: &NodeMatrices, n: usize) -> Result<(), PlanError> {
    let bad = |field: &str, len: usize| PlanError::WrongLength {
        arm: m.arm.clone(),
        field: format!("estimates.{field}"),
        expected: n,
        found: len,
    };
    if m.reachable.len() != n {
        return Err(bad("reachable", m.reachable.len()));
    }
    for (name, mat) in [("time_s", &m.time_s), ("distance_m", &m.distance_m)] {
        if mat.len() != n {
            return Err(bad(name, mat.len()));
        }
        if let Some(row) = mat.iter().find(|r| r.len() != n) {
            return Err(bad(&format!("{name} row"), row.len()));
        }
    }
    Ok(())
}

fn table(m: &[Vec<Option<f64>>], p: usize, missing_transfer: f64) -> CostTable {
    let at = |a: NodeSlot, b: NodeSlot| m[node_index(a)][node_index(b)];
    CostTable::from_fn(p, |arc| match arc {
        Arc::HomeToPick(i) => at(NodeSlot::Home, NodeSlot::Pick(i)).unwrap_or(f64::NAN),
        Arc::PickToPlace(i) => at(NodeSlot::Pick(i), NodeSlot::Place(i)).unwrap_or(f64::NAN),
        Arc::PlaceToPick(i, j) => {
            at(NodeSlot::Place(i), NodeSlot::Pick(j)).unwrap_or(missing_transfer)
        }
        Arc::PlaceToHome(i) => at(NodeSlot::Place(i), NodeSlot::Home).unwrap_or(f64::NAN),
        Arc::Idle => 0.0,
    })
}

/// The planner's problem for `pieces` (ids in task order) and one matrix set per arm.
pub fn problem_from_matrices(
    pieces: &[PieceId],
    arms: &[NodeMatrices],
) -> Result<Problem, PlanError> {
    let p = pieces.len();
    let n = node_count(p);
    let mut out = Vec::with_capacity(arms.len());
    for m in arms {
        check_shape(m, n)?;
        let t = &m.time_s;
        let ok = |a: NodeSlot, b: NodeSlot| t[node_index(a)][node_index(b)].is_some();
        let reach = Reach {
            pick: (0..p)
                .map(|i| {
                    m.reachable[node_index(NodeSlot::Pick(i))]
                        && ok(NodeSlot::Home, NodeSlot::Pick(i))
                        && ok(NodeSlot::Pick(i), NodeSlot::Place(i))
                })
                .collect(),
            place: (0..p)
                .map(|i| {
                    m.reachable[node_index(NodeSlot::Place(i))]
                        && ok(NodeSlot::Place(i), NodeSlot::Home)
                })
                .collect(),
        };
        // Distance of a missing transfer: scaled like the time penalty (1 m/s).
        out.push(ArmInput {
            name: m.arm.clone(),
            reach,
            time: table(&m.time_s, p, NO_TRANSFER_S),
            distance: Some(table(&m.distance_m, p, NO_TRANSFER_S)),
        });
    }
    Ok(Problem {
        pieces: pieces.to_vec(),
        arms: out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dispatch::plan;
    use crate::planner::{Algorithm, Options};

    /// Two arms, three pieces; arm "b" cannot place piece 2; times grow with index distance.
    fn matrices(arm: &str, blocked_place: Option<usize>) -> NodeMatrices {
        let n = node_count(3);
        let mut time_s = vec![vec![Some(0.0); n]; n];
        for (u, row) in time_s.iter_mut().enumerate() {
            for (v, x) in row.iter_mut().enumerate() {
                *x = Some(1.0 + (u as f64 - v as f64).abs());
            }
        }
        let mut reachable = vec![true; n];
        if let Some(i) = blocked_place {
            let place = node_index(NodeSlot::Place(i));
            reachable[place] = false;
            for row in time_s.iter_mut() {
                row[place] = None;
            }
            time_s[place].fill(None);
        }
        NodeMatrices {
            arm: arm.into(),
            reachable,
            distance_m: time_s.clone(),
            time_s,
        }
    }

    #[test]
    fn node_layout_is_home_then_pick_place_pairs() {
        assert_eq!(node_index(NodeSlot::Home), 0);
        assert_eq!(node_index(NodeSlot::Pick(0)), 1);
        assert_eq!(node_index(NodeSlot::Place(0)), 2);
        assert_eq!(node_index(NodeSlot::Pick(2)), 5);
        assert_eq!(node_count(2), 5);
    }

    #[test]
    fn missing_motions_become_unreachable_pieces_and_the_plan_respects_them() {
        let arms = [matrices("a", None), matrices("b", Some(2))];
        let pb = problem_from_matrices(&[10, 11, 12], &arms).unwrap();
        assert_eq!(pb.arms[1].reach.place, vec![true, true, false]);
        // Without a place there is no pick-and-place either.
        assert_eq!(pb.arms[1].reach.pick, vec![true, true, false]);
        assert_eq!(pb.arms[0].reach.pick, vec![true, true, true]);
        let plan = plan(&pb, Algorithm::RBilp, &Options::default(), None).unwrap();
        let b = plan.sequence.arms.iter().find(|a| a.arm == "b").unwrap();
        assert!(
            !b.pieces.contains(&12),
            "arm b got piece 12 it cannot place: {:?}",
            plan.sequence
        );
        assert_eq!(
            plan.sequence
                .arms
                .iter()
                .map(|a| a.pieces.len())
                .sum::<usize>(),
            3
        );
    }

    #[test]
    fn a_wrongly_sized_matrix_names_the_arm_and_field() {
        let mut m = matrices("a", None);
        m.time_s.pop();
        let e = problem_from_matrices(&[1, 2, 3], &[m])
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"a\"") && e.contains("time_s"), "{e}");
    }
}
