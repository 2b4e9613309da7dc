//! RRT-Connect in joint space with shortcutting, for transfers whose straight
//! joint line is not clear of the environment.
//!
//! Two trees grow from the start and the goal; each iteration extends one tree
//! by at most [`crate::PlannerConfig::rrt_step_rad`] towards a uniform random
//! configuration within the joint limits, then greedily connects the other tree
//! to the new node; the trees swap roles every iteration (Kuffner & LaValle,
//! 2000). Edges are certified by [`Checker::segment`]. The path found is then
//! shortcut: random pairs of its waypoints are joined directly when the straight
//! segment between them is clear. The random generator is seeded from the
//! configuration and the two end configurations, so the same query always gives
//! the same path (which keeps estimates and plans identical). The search stops
//! with [`PlanError::NoPath`] at the time limit.

use crate::clearance::Checker;
use crate::config::PlannerConfig;
use crate::error::{PlanError, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;
use tma_cell::ik::joint_distance;
use tma_cell::{JointVector, DOF};

/// Most random samples drawn in one search (bounds memory when the time limit is large).
const MAX_SAMPLES: usize = 50_000;

struct Tree {
    nodes: Vec<JointVector>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: JointVector) -> Tree {
        Tree {
            nodes: vec![root],
            parents: vec![usize::MAX],
        }
    }

    fn nearest(&self, q: &JointVector) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = joint_distance(n, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    fn push(&mut self, q: JointVector, parent: usize) -> usize {
        self.nodes.push(q);
        self.parents.push(parent);
        self.nodes.len() - 1
    }

    /// Root-to-node configurations.
    fn branch(&self, mut i: usize) -> Vec<JointVector> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i]);
            i = self.parents[i];
        }
        out.reverse();
        out
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

fn extend(tree: &mut Tree, target: &JointVector, step: f64, checker: &Checker) -> Extend {
    let near = tree.nearest(target);
    let from = tree.nodes[near];
    let d = joint_distance(&from, target);
    let (to, reached) = if d <= step {
        (*target, true)
    } else {
        (
            std::array::from_fn(|k| from[k] + (target[k] - from[k]) * step / d),
            false,
        )
    };
    if checker.segment(&from, &to).is_err() {
        return Extend::Trapped;
    }
    let i = tree.push(to, near);
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// A seed that depends on the configuration's seed and the query's two ends.
pub fn query_seed(base: u64, a: &JointVector, b: &JointVector) -> u64 {
    let mut h = base ^ 0x9e37_79b9_7f4a_7c15;
    for x in a.iter().chain(b) {
        h = (h ^ x.to_bits())
            .wrapping_mul(0x100_0000_01b3)
            .rotate_left(29);
    }
    h
}

/// A collision-free joint path from `start` to `goal` (both included), within
/// the position limits `lower ..= upper`, shortcut.
pub fn rrt_connect(
    checker: &Checker,
    lower: &JointVector,
    upper: &JointVector,
    start: &JointVector,
    goal: &JointVector,
    cfg: &PlannerConfig,
) -> Result<Vec<JointVector>> {
    checker.clearance(start)?;
    checker.clearance(goal)?;
    let began = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(query_seed(cfg.rrt_seed, start, goal));
    let mut a = Tree::new(*start);
    let mut b = Tree::new(*goal);
    let mut a_is_start = true;
    let mut samples = 0;
    while began.elapsed().as_secs_f64() < cfg.rrt_time_limit_s && samples < MAX_SAMPLES {
        samples += 1;
        let q: JointVector = std::array::from_fn(|k| rng.gen_range(lower[k]..=upper[k]));
        let new = match extend(&mut a, &q, cfg.rrt_step_rad, checker) {
            Extend::Trapped => None,
            Extend::Reached(i) | Extend::Advanced(i) => Some(i),
        };
        if let Some(i) = new {
            let target = a.nodes[i];
            loop {
                match extend(&mut b, &target, cfg.rrt_step_rad, checker) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(j) => {
                        let (from_start, from_goal) = if a_is_start {
                            (a.branch(i), b.branch(j))
                        } else {
                            (b.branch(j), a.branch(i))
                        };
                        let mut path = from_start;
                        path.extend(from_goal.into_iter().rev().skip(1));
                        return Ok(shortcut(path, checker, cfg.rrt_shortcut_attempts, &mut rng));
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(PlanError::NoPath {
        elapsed_s: began.elapsed().as_secs_f64(),
        time_limit_s: cfg.rrt_time_limit_s,
        samples,
    })
}

/// Removes waypoints between random pairs joined by a clear straight segment,
/// then drops collinear repeats.
pub fn shortcut(
    mut path: Vec<JointVector>,
    checker: &Checker,
    attempts: usize,
    rng: &mut impl Rng,
) -> Vec<JointVector> {
    for _ in 0..attempts {
        if path.len() <= 2 {
            break;
        }
        let i = rng.gen_range(0..path.len() - 2);
        let j = rng.gen_range(i + 2..path.len());
        if checker.segment(&path[i], &path[j]).is_ok() {
            path.drain(i + 1..j);
        }
    }
    path.dedup_by(|a, b| (0..DOF).all(|k| a[k] == b[k]));
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_cell::{cell_with_post, sweep};

    #[test]
    fn finds_a_clear_path_around_a_post_and_is_repeatable() {
        let c = cell_with_post();
        let arm = &c.arms[0];
        let k = Checker::new(c, arm);
        // Sweep joint 1 across the post in front of the arm.
        let (a, b) = sweep(|q| k.clearance(q).is_ok());
        assert!(k.segment(&a, &b).is_err(), "the direct sweep hits the post");
        let lower = arm.model.joints.each_ref().map(|j| j.lower);
        let upper = arm.model.joints.each_ref().map(|j| j.upper);
        let cfg = PlannerConfig {
            rrt_time_limit_s: 5.0,
            ..PlannerConfig::from_cell(c)
        };
        let p = rrt_connect(&k, &lower, &upper, &a, &b, &cfg).map_err(|e| e.to_string());
        let Ok(p) = p else { panic!("{p:?}") };
        assert_eq!((p.first(), p.last()), (Some(&a), Some(&b)));
        assert!(k.polyline(&p).is_ok());
        let again = rrt_connect(&k, &lower, &upper, &a, &b, &cfg).map_err(|e| e.to_string());
        assert_eq!(again.as_ref().ok(), Some(&p), "same query, same path");
    }

    #[test]
    fn gives_up_at_the_time_limit() {
        let c = cell_with_post();
        let arm = &c.arms[0];
        let k = Checker::new(c, arm);
        let (a, b) = sweep(|q| k.clearance(q).is_ok());
        // Limits so tight that no detour exists: joints 2–7 pinned.
        let lower = [-1.0, 0.6, 0.0, -1.2, 0.0, 1.2, 0.0];
        let upper = [1.0, 0.6, 0.0, -1.2, 0.0, 1.2, 0.0];
        let cfg = PlannerConfig {
            rrt_time_limit_s: 0.05,
            ..PlannerConfig::from_cell(c)
        };
        let e = rrt_connect(&k, &lower, &upper, &a, &b, &cfg);
        assert!(
            matches!(e, Err(PlanError::NoPath { time_limit_s, .. }) if time_limit_s == 0.05),
            "{e:?}"
        );
    }
}
