//! Time and distance estimates between the nodes of the task planner's graph.
//!
//! # What an estimate covers
//! `time(u → v)` is the duration of the motion the arm makes from *having
//! finished at node u* to *having finished at node v*:
//!
//! | leg | when |
//! |---|---|
//! | lift from u's grasp to u's approach (straight up, Cartesian) | u is a pick or place |
//! | transfer from u's approach (or home) to v's approach (or home), joint space | always |
//! | descend from v's approach to v's grasp (straight down, Cartesian) | v is a pick or place |
//! | dwell at v's grasp: grasp dwell at a pick, release dwell at a place | v is a pick or place |
//!
//! So `H → P_j` = transfer + descend + grasp dwell, `P_i → D_i` = lift +
//! transport + descend + release dwell, `D_i → P_j` = retreat + transfer +
//! descend + grasp dwell, `D_i → H` = retreat + transfer, `H → H` = 0. A
//! route's total is therefore the sum of its arcs with nothing left out. These
//! are exactly the legs of the planned segment (see [`crate::planner`]), from
//! the same cached trajectories added in the same order, so **the estimate of
//! `u → v` equals the duration of the plan of the motion to v started at u's
//! final configuration**, bit for bit.
//!
//! `distance(u → v)`, the BILP objective, is the straight-line distance
//! between the two nodes' TCP positions, for every arc, reachable or not: the
//! paper's BILP knows neither reachability nor motions (that is what R-BILP
//! adds). Path lengths would exist only for the arcs the arm can make and are
//! longer than straight lines, so mixing the two would steer BILP towards the
//! arcs it cannot make. [`ArcEstimate::distance_m`] is the TCP path length.

use crate::clearance::Scene;
use crate::error::{PlanError, Result};
use crate::planner::{MotionPlanner, NodeMotion, NodeSpec};
use std::sync::Arc;

/// Reachability and the time and distance matrices of one estimate request.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimates {
    /// Per node, in request order: `Ok` or why the arm cannot take it.
    pub reach: Vec<std::result::Result<(), PlanError>>,
    /// `time_s[u][v]`, s; `None` when u or v is unreachable or no clear transfer exists.
    pub time_s: Vec<Vec<Option<f64>>>,
    /// `distance_m[u][v]`: the straight-line TCP distance between the nodes, m.
    pub distance_m: Vec<Vec<f64>>,
}

/// The estimate of one arc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcEstimate {
    /// Duration, s.
    pub time_s: f64,
    /// TCP path length, m.
    pub distance_m: f64,
}

impl MotionPlanner {
    /// Estimates between every pair of `nodes` (see the module docs).
    pub fn estimate(&mut self, nodes: &[NodeSpec]) -> Estimates {
        let motions: Vec<Result<Arc<NodeMotion>>> = nodes.iter().map(|n| self.node(n)).collect();
        let n = nodes.len();
        let mut time_s = vec![vec![None; n]; n];
        let home = self.arm().fk_tcp(&self.arm().home).p;
        let at: Vec<_> = nodes
            .iter()
            .map(|s| match s.kind {
                crate::planner::NodeKind::Home => home,
                _ => s.pose.p,
            })
            .collect();
        let distance_m: Vec<Vec<f64>> = (0..n)
            .map(|u| (0..n).map(|v| (at[u] - at[v]).norm()).collect())
            .collect();
        for (u, mu) in motions.iter().enumerate() {
            let Ok(mu) = mu else { continue };
            for (v, mv) in motions.iter().enumerate() {
                let Ok(mv) = mv else { continue };
                if let Ok(a) = self.arc(mu, mv) {
                    time_s[u][v] = Some(a.time_s);
                }
            }
        }
        let reach = motions.into_iter().map(|m| m.map(|_| ())).collect();
        Estimates {
            reach,
            time_s,
            distance_m,
        }
    }

    /// The estimate of `from → to` for two computed nodes.
    pub fn arc(&mut self, from: &NodeMotion, to: &NodeMotion) -> Result<ArcEstimate> {
        let (transfer, transfer_m) =
            self.transfer(&from.approach_q, &to.approach_q, &Scene::default())?;
        // Same legs, same order as MotionPlanner::plan_one: lift, transfer, descend, dwell.
        let mut t = 0.0;
        t += from.descend.end_time();
        t += transfer.end_time();
        t += to.descend.end_time();
        t += to.dwell_s;
        Ok(ArcEstimate {
            time_s: t,
            distance_m: from.descend_length_m + transfer_m + to.descend_length_m,
        })
    }
}
