//! The task planner's transport loop: takes `TMA_TASK_REQUEST`, asks every
//! motion planner for estimates, plans (CR-BILP iterating with the GMP over
//! `TMA_SEQUENCE` / `TMA_SEQUENCE_FEEDBACK`), publishes the final sequence and
//! the result in `TMA_TASK_STATUS`. A missing motion planner or GMP is a clear
//! error after a timeout, never a hang. A publish that fails is logged
//! (channel and error) and the node goes on: a request or sequence that
//! could not be sent fails the task saying so; only a bus that cannot
//! receive ends the process.

use crate::dispatch::plan;
use crate::matrices::{problem_from_matrices, NodeMatrices};
use crate::oracle::{CollisionOracle, CollisionVerdict};
use crate::planner::Algorithm;
use crate::sequence::Sequence;
use crate::service::{
    estimate_request, matrices_from_estimate, parse_request, sequence_message, status,
    verdict_from_feedback, TaskSpec,
};
use std::collections::HashMap;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_auth::Verifier;
use tma_bus::runtime::{now_utime, Component};
use tma_bus::{BusError, Lcm, Received};
use tma_lcmtypes::{channels, tma, Message};

/// How the task planner process waits for its peers.
#[derive(Clone, Debug)]
pub struct NodeConfig {
    /// The arms whose motion planners are asked, in order.
    pub arms: Vec<String>,
    /// How long to wait for every arm's estimates.
    pub estimate_timeout: Duration,
    /// How long to wait for the GMP's verdict on one candidate sequence.
    pub feedback_timeout: Duration,
}

impl Default for NodeConfig {
    fn default() -> Self {
        Self {
            arms: channels::ARMS.iter().map(|a| a.to_string()).collect(),
            estimate_timeout: Duration::from_secs(10),
            feedback_timeout: Duration::from_secs(10),
        }
    }
}

struct Inboxes {
    requests: Receiver<Received<tma::TaskRequest>>,
    estimates: Receiver<Received<tma::Estimate>>,
    feedback: Receiver<Received<tma::SequenceFeedback>>,
}

/// Serves task requests until the component is asked to stop; `auth`
/// checks each (it must name this process's session) before anything is
/// planned, and a refused one fails at once with the reason.
pub fn run(comp: &mut Component, config: &NodeConfig, mut auth: Verifier) -> Result<(), BusError> {
    let arms_re = config
        .arms
        .iter()
        .map(|a| a.to_uppercase())
        .collect::<Vec<_>>()
        .join("|");
    let inboxes = Inboxes {
        requests: comp.lcm.inbox(channels::TASK_REQUEST)?.1,
        estimates: comp.lcm.inbox(&format!("TMA_ESTIMATE_({arms_re})"))?.1,
        feedback: comp.lcm.inbox(channels::SEQUENCE_FEEDBACK)?.1,
    };
    comp.set_state("ready");
    while !comp.should_stop() {
        comp.lcm.handle_timeout(Duration::from_millis(50))?;
        while let Ok(req) = inboxes.requests.try_recv() {
            if let Err(e) = auth.check(&req.msg, comp.session()) {
                fail(
                    &comp.lcm,
                    req.msg.request_id,
                    &format!("task request refused: {e}"),
                );
                continue;
            }
            comp.set_state("planning");
            serve(&mut comp.lcm, &inboxes, config, &req.msg)?;
            comp.set_state("ready");
        }
    }
    Ok(())
}

/// Publishes `msg` on `channel`; a failure is logged and returned, and the
/// node goes on.
fn publish_logged<M: Message>(lcm: &Lcm, channel: &str, msg: &M) -> Result<(), BusError> {
    lcm.publish(channel, msg).inspect_err(|e| {
        tracing::warn!(%channel, error = %e, "publish failed; going on");
    })
}

fn publish_status(lcm: &Lcm, s: tma::TaskStatus) {
    if !s.error.is_empty() {
        tracing::warn!(request_id = s.request_id, error = %s.error, "task failed");
    }
    let _ = publish_logged(lcm, channels::TASK_STATUS, &s);
}

fn fail(lcm: &Lcm, request_id: i64, error: &str) {
    publish_status(
        lcm,
        status(
            now_utime(),
            request_id,
            tma::TaskStatus::STATE_FAILED,
            "task planner failed",
            error,
            None,
        ),
    )
}

fn serve(
    lcm: &mut Lcm,
    inboxes: &Inboxes,
    config: &NodeConfig,
    req: &tma::TaskRequest,
) -> Result<(), BusError> {
    let spec = match parse_request(req) {
        Ok(s) => s,
        Err(e) => {
            fail(lcm, req.request_id, &e.to_string());
            return Ok(());
        }
    };
    let id = spec.request_id;
    tracing::info!(request_id = id, pieces = spec.pieces.len(), algorithm = ?spec.algorithm, "task received");
    publish_status(
        lcm,
        status(
            now_utime(),
            id,
            tma::TaskStatus::STATE_SEQUENCING,
            "asking the motion planners for estimates",
            "",
            None,
        ),
    );
    let matrices = match gather_estimates(lcm, inboxes, config, &spec)? {
        Ok(m) => m,
        Err(e) => {
            fail(lcm, id, &e);
            return Ok(());
        }
    };
    let ids: Vec<u32> = spec.pieces.iter().map(|p| p.id as u32).collect();
    let problem = match problem_from_matrices(&ids, &matrices) {
        Ok(p) => p,
        Err(e) => {
            fail(lcm, id, &e.to_string());
            return Ok(());
        }
    };
    let mut oracle = BusOracle {
        lcm: &mut *lcm,
        feedback: &inboxes.feedback,
        request_id: id,
        iteration: 0,
        timeout: config.feedback_timeout,
    };
    let result = if spec.algorithm == Algorithm::CrBilp {
        plan(&problem, spec.algorithm, &spec.options, Some(&mut oracle))
    } else {
        plan(&problem, spec.algorithm, &spec.options, None)
    };
    let plan = match result {
        Ok(p) => p,
        Err(e) => {
            fail(lcm, id, &e.to_string());
            return Ok(());
        }
    };
    let kind = if plan.collision_free == Some(false) {
        tma::Sequence::KIND_FINAL_COLLIDING
    } else {
        tma::Sequence::KIND_FINAL
    };
    let sent = publish_logged(
        lcm,
        channels::SEQUENCE,
        &sequence_message(
            now_utime(),
            id,
            plan.iterations as i32,
            kind,
            &plan.sequence,
            plan.timings.sequence_ms,
        ),
    );
    if let Err(e) = sent {
        fail(
            lcm,
            id,
            &format!("the final sequence could not be sent: {e}"),
        );
        return Ok(());
    }
    let message = format!(
        "sequence ready after {} iteration(s): estimated total {:.2} s, makespan {:.2} s",
        plan.iterations, plan.sequence.estimated_total_s, plan.sequence.makespan_s
    );
    tracing::info!(request_id = id, "{message}");
    publish_status(
        lcm,
        status(
            now_utime(),
            id,
            tma::TaskStatus::STATE_PLANNING,
            &message,
            "",
            Some(&plan),
        ),
    );
    Ok(())
}

/// Asks every arm for estimates and waits for all answers (or the timeout).
fn gather_estimates(
    lcm: &mut Lcm,
    inboxes: &Inboxes,
    config: &NodeConfig,
    spec: &TaskSpec,
) -> Result<Result<Vec<NodeMatrices>, String>, BusError> {
    for arm in &config.arms {
        let sent = publish_logged(
            lcm,
            &channels::estimate_request(arm),
            &estimate_request(now_utime(), spec.request_id, arm, &spec.pieces),
        );
        if let Err(e) = sent {
            return Ok(Err(format!(
                "the estimate request of arm {arm} could not be sent: {e}"
            )));
        }
    }
    let mut got: HashMap<String, tma::Estimate> = HashMap::new();
    let deadline = Instant::now() + config.estimate_timeout;
    while got.len() < config.arms.len() && Instant::now() < deadline {
        lcm.handle_timeout(Duration::from_millis(20))?;
        for e in inboxes.estimates.try_iter() {
            if e.msg.request_id == spec.request_id && config.arms.contains(&e.msg.arm) {
                got.insert(e.msg.arm.clone(), e.msg);
            }
        }
    }
    let missing: Vec<&str> = config
        .arms
        .iter()
        .filter(|a| !got.contains_key(*a))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        return Ok(Err(format!(
            "no estimate from the motion planner of arm(s) {} within {:.1} s; is `tma-motion-planner --arm {}` running on this LCM URL?",
            missing.join(", "),
            config.estimate_timeout.as_secs_f64(),
            missing[0]
        )));
    }
    Ok(config
        .arms
        .iter()
        .map(|a| matrices_from_estimate(&got[a], spec.pieces.len()))
        .collect())
}

/// CR-BILP's oracle over the bus: one `TMA_SEQUENCE` candidate, one `TMA_SEQUENCE_FEEDBACK` verdict.
struct BusOracle<'a> {
    lcm: &'a mut Lcm,
    feedback: &'a Receiver<Received<tma::SequenceFeedback>>,
    request_id: i64,
    iteration: i32,
    timeout: Duration,
}

impl CollisionOracle for BusOracle<'_> {
    fn check(&mut self, seq: &Sequence) -> CollisionVerdict {
        self.iteration += 1;
        let msg = sequence_message(
            now_utime(),
            self.request_id,
            self.iteration,
            tma::Sequence::KIND_CANDIDATE,
            seq,
            0.0,
        );
        if let Err(e) = publish_logged(self.lcm, channels::SEQUENCE, &msg) {
            return CollisionVerdict::Unavailable {
                reason: e.to_string(),
            };
        }
        let deadline = Instant::now() + self.timeout;
        while Instant::now() < deadline {
            if let Err(e) = self.lcm.handle_timeout(Duration::from_millis(20)) {
                return CollisionVerdict::Unavailable {
                    reason: e.to_string(),
                };
            }
            for fb in self.feedback.try_iter() {
                if fb.msg.request_id == self.request_id && fb.msg.iteration == self.iteration {
                    return verdict_from_feedback(&fb.msg);
                }
            }
        }
        CollisionVerdict::Unavailable {
            reason: format!(
                "no collision verdict from the global motion planner within {:.1} s (iteration {}); is `tma-global-motion-planner` running on this LCM URL?",
                self.timeout.as_secs_f64(),
                self.iteration
            ),
        }
    }
}
