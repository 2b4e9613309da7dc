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
use crate::node::readiness::BridgeReadiness;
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
    /// The planner process of each arm, watched while its answer is awaited,
    /// and its peer timeout.
    planners: HashMap<String, String>,
    peer_timeout: Duration,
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
            planners: HashMap::new(),
            peer_timeout: Duration::from_secs(1),
            link: Mutex::new(Link {
                lcm,
                replies,
                next_id,
            }),
        })
    }

    /// Watches, while an arm's answer is awaited, the one of `peers` named
    /// for that arm (`…-<arm>`, as `tma-motion-planner-left` and the launch
    /// files' `motion-planner-left`): lost as in
    /// [`BridgeReadiness::lost_peer`] with `timeout`, the request fails at
    /// once instead of after the plan timeout.
    pub fn watching(mut self, peers: &[String], timeout: Duration) -> Self {
        for arm in &self.cell.arms {
            let suffix = format!("-{}", arm.name);
            if let Some(p) = peers.iter().find(|p| p.ends_with(&suffix)) {
                self.planners.insert(arm.name.clone(), p.clone());
            }
        }
        self.peer_timeout = timeout;
        self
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
        // The arm's planner as heard while waiting (only then: a queue of
        // old heartbeats would speak of another time).
        let watched: Vec<String> = self.planners.get(&arm.name).cloned().into_iter().collect();
        let (sub, beats) = link
            .lcm
            .inbox::<tma::Heartbeat>(channels::HEARTBEAT)
            .map_err(|e| e.to_string())?;
        let mut heard = BridgeReadiness::new(&[], Instant::now());
        let mut first: Option<Vec<(String, i64)>> = None;
        let answer = loop {
            if Instant::now() >= deadline {
                break None;
            }
            if let Err(e) = link.lcm.handle_timeout(Duration::from_millis(20)) {
                break Some(Err(e.to_string()));
            }
            let now = Instant::now();
            for h in beats.try_iter() {
                heard.on_heartbeat(&h.msg, now);
            }
            let sessions = heard.peer_sessions(&watched);
            if first.is_none() && sessions.iter().all(|(_, s)| *s != 0) {
                first = Some(sessions);
            }
            let lost = first
                .as_ref()
                .and_then(|f| heard.lost_peer(f, now, self.peer_timeout));
            if let Some(lost) = lost {
                break Some(Err(format!(
                    "{lost} while plan request {id} of arm {} waited for it",
                    arm.name
                )));
            }
            let rx = link.replies.get(&arm.name);
            let reply = match rx {
                Some(rx) => rx
                    .try_iter()
                    .find(|r| r.msg.request_id == id && r.msg.arm == arm.name),
                None => break Some(Err(format!("the cell has no arm `{}`", arm.name))),
            };
            if let Some(r) = reply {
                break Some(trajectory_from_plan(&r.msg));
            }
        };
        link.lcm.unsubscribe(sub);
        answer.unwrap_or_else(|| Err(format!(
            "motion planner of arm {} did not answer plan request {id} within {:.1} s; is `tma-motion-planner --arm {}` running on this LCM URL?",
            arm.name,
            self.timeout.as_secs_f64(),
            arm.name
        )))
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
