//! [`BusPlanner`]: the motion planner processes as the GMP's [`ArmPlanner`],
//! over LCM: one `TMA_PLAN_REQUEST_<ARM>` (`tma.plan_request_t`, one
//! `motion_segment_t` made from [`motion_for`]) per motion, answered on
//! `TMA_PLAN_<ARM>` (`tma.plan_t`) and matched by `request_id`. (Its test
//! against a real motion planner service is in `tma-cli`'s pipeline, which
//! runs the motion planners in process.)
//!
//! The planner has its own LCM instance (so waiting for a plan never takes
//! messages from the node's loop). A planner that does not answer within the
//! timeout, an error reply, or a malformed reply is a [`GmpError::Planning`]
//! naming the arm and the motion. Wrap it in a
//! [`crate::planner::cache::CachedPlanner`]: the
//! trajectories come back bit-exact, so a cached end configuration keys the
//! next motion as in process.

use crate::error::{GmpError, Result};
use crate::planner::{motion_for, ArmPlanner, Goal};
use std::collections::HashMap;
use std::sync::mpsc::Receiver;
use std::sync::Mutex;
use std::time::{Duration, Instant};
use tma_bus::runtime::now_utime;
use tma_bus::{BusError, Lcm, Received};
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};
use tma_lcmtypes::{channels, tma};
use tma_wire::convert::trajectory_from_msg;
use tma_wire::motion::motion_segment;

/// The plan request for one motion of `arm` from `from` to `goal` in `scene`.
pub fn plan_request(
    cell: &Cell,
    arm: &str,
    request_id: i64,
    from: &JointVector,
    goal: &Goal,
    scene: &Scene,
) -> tma::PlanRequest {
    let piece_id = match goal {
        Goal::Pick(p) | Goal::Place(p) => p.id as i32,
        _ => -1,
    };
    tma::PlanRequest {
        utime: now_utime(),
        request_id,
        arm: arm.to_string(),
        start_q: *from,
        num_segments: 1,
        segments: vec![motion_segment(&motion_for(cell, goal), piece_id, scene)],
    }
}

/// The one trajectory of a plan reply; `Err` is the reason, for [`GmpError::Planning`].
pub fn trajectory_from_plan(reply: &tma::Plan) -> std::result::Result<JointTrajectory, String> {
    if !reply.error.is_empty() {
        return Err(format!(
            "motion planner of arm {} answered plan request {} with an error: {}",
            reply.arm, reply.request_id, reply.error
        ));
    }
    if reply.num_segments != 1 || reply.segments.len() != 1 {
        return Err(format!(
            "motion planner of arm {} answered plan request {} with {} segments (expected 1)",
            reply.arm,
            reply.request_id,
            reply.segments.len()
        ));
    }
    trajectory_from_msg(&reply.segments[0], "segments[0]").map_err(|e| {
        format!(
            "motion planner of arm {} answered plan request {} with a bad trajectory: {e}",
            reply.arm, reply.request_id
        )
    })
}

struct Link {
    lcm: Lcm,
    replies: HashMap<String, Receiver<Received<tma::Plan>>>,
    next_id: i64,
}

/// The motion planner processes over the bus (see the module docs).
pub struct BusPlanner<'c> {
    cell: &'c Cell,
    timeout: Duration,
    link: Mutex<Link>,
}

impl<'c> BusPlanner<'c> {
    /// A planner for every arm of `cell` on its own LCM instance at `url`,
    /// waiting `timeout` for each reply.
    pub fn new(
        cell: &'c Cell,
        url: &str,
        timeout: Duration,
    ) -> std::result::Result<Self, BusError> {
        let mut lcm = Lcm::new(url)?;
        let mut replies = HashMap::new();
        for arm in &cell.arms {
            let (_, rx) = lcm.inbox::<tma::Plan>(&channels::plan(&arm.name))?;
            replies.insert(arm.name.clone(), rx);
        }
        // Ids from the clock, so replies meant for an earlier GMP never match.
        let next_id = now_utime();
        Ok(Self {
            cell,
            timeout,
            link: Mutex::new(Link {
                lcm,
                replies,
                next_id,
            }),
        })
    }

    fn ask(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> std::result::Result<JointTrajectory, String> {
        let mut link = self
            .link
            .lock()
            .map_err(|_| "the bus planner's lock is poisoned".to_string())?;
        link.next_id += 1;
        let id = link.next_id;
        let req = plan_request(self.cell, &arm.name, id, from, goal, scene);
        link.lcm
            .publish(&channels::plan_request(&arm.name), &req)
            .map_err(|e| format!("plan request {id} not sent: {e}"))?;
        let deadline = Instant::now() + self.timeout;
        while Instant::now() < deadline {
            link.lcm
                .handle_timeout(Duration::from_millis(20))
                .map_err(|e| e.to_string())?;
            let rx = link
                .replies
                .get(&arm.name)
                .ok_or_else(|| format!("the cell has no arm `{}`", arm.name))?;
            if let Some(r) = rx
                .try_iter()
                .find(|r| r.msg.request_id == id && r.msg.arm == arm.name)
            {
                return trajectory_from_plan(&r.msg);
            }
        }
        Err(format!(
            "motion planner of arm {} did not answer plan request {id} within {:.1} s; is `tma-motion-planner --arm {}` running on this LCM URL?",
            arm.name,
            self.timeout.as_secs_f64(),
            arm.name
        ))
    }
}

impl ArmPlanner for BusPlanner<'_> {
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> Result<JointTrajectory> {
        self.ask(arm, from, goal, scene)
            .map_err(|reason| GmpError::Planning {
                arm: arm.name.clone(),
                motion: goal.describe(),
                reason,
            })
    }
}
