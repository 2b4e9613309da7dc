//! [`Monitor`]: follows the bridges while a plan runs (no I/O) and says
//! when to stop: an `ARM_STATUS_<ARM>` silent for the bridge timeout (wall
//! clock), an arm that refused its trajectory, an arm further than the
//! tracking tolerance from the plan at the same bridge time, or a gripper
//! fault on one of the plan's commands. It also counts the pieces placed
//! (opens the grippers confirmed) and when each arm finished.

use std::collections::HashMap;
use std::fmt;
use std::time::{Duration, Instant};
use tma_cell::trajectory::JointTrajectory;
use tma_lcmtypes::{channels, tma};

/// Why execution stops.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// No `ARM_STATUS_<ARM>` for the bridge timeout.
    Silent {
        /// The arm.
        arm: String,
        /// The timeout, s.
        secs: f64,
    },
    /// The bridge refused the arm's trajectory.
    Refused {
        /// The arm.
        arm: String,
        /// The bridge's message.
        message: String,
    },
    /// The arm is too far from the plan.
    Tracking {
        /// The arm.
        arm: String,
        /// The joint (0-based).
        joint: usize,
        /// |measured − planned|, rad.
        error_rad: f64,
        /// The tolerance, rad.
        tolerance_rad: f64,
        /// Plan time, s.
        time_s: f64,
    },
    /// A gripper reported a fault on a plan command.
    Gripper {
        /// The arm.
        arm: String,
        /// The bridge's message.
        message: String,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Silent { arm, secs } => write!(
                f,
                "bridge stopped answering: no {} for {secs:.1} s",
                channels::arm_status(arm)
            ),
            Failure::Refused { arm, message } => write!(f, "the bridge refused the trajectory of arm {arm}: {message}"),
            Failure::Tracking { arm, joint, error_rad, tolerance_rad, time_s } => write!(
                f,
                "arm {arm} left its plan: joint {joint} is {error_rad:.3} rad from it at {time_s:.2} s into the plan (tolerance {tolerance_rad} rad); motion stopped"
            ),
            Failure::Gripper { arm, message } => write!(f, "gripper of arm {arm} failed: {message}"),
        }
    }
}

struct Tracked {
    name: String,
    id: i64,
    plan: JointTrajectory,
    heard: Instant,
    last: Option<tma::ArmStatus>,
    finished_s: Option<f64>,
}

/// The watch over one plan's execution (see the module docs).
pub struct Monitor {
    arms: Vec<Tracked>,
    start_s: f64,
    tolerance_rad: f64,
    silence: Duration,
    opens: HashMap<i64, bool>,
    ours: Vec<i64>,
    /// Largest tracking error seen, rad.
    pub worst_rad: f64,
}

impl Monitor {
    /// Watches `arms` (name, trajectory id, plan from t = 0) started at bridge time `start_s`.
    /// `opens` are the plan's open commands, `commands` every gripper command id.
    pub fn new(
        arms: &[(String, i64, JointTrajectory)],
        start_s: f64,
        tolerance_rad: f64,
        silence: Duration,
        opens: &[i64],
        commands: &[i64],
        now: Instant,
    ) -> Self {
        Self {
            arms: arms
                .iter()
                .map(|(name, id, plan)| Tracked {
                    name: name.clone(),
                    id: *id,
                    plan: plan.clone(),
                    heard: now,
                    last: None,
                    finished_s: None,
                })
                .collect(),
            start_s,
            tolerance_rad,
            silence,
            opens: opens.iter().map(|&i| (i, false)).collect(),
            ours: commands.to_vec(),
            worst_rad: 0.0,
        }
    }

    /// Takes one arm status (other arms' are ignored).
    pub fn on_status(&mut self, st: &tma::ArmStatus, now: Instant) -> Result<(), Failure> {
        let Some(a) = self.arms.iter_mut().find(|a| a.name == st.arm) else {
            return Ok(());
        };
        a.heard = now;
        a.last = Some(st.clone());
        if st.trajectory_id == a.id && st.state == tma::ArmStatus::STATE_REFUSED {
            return Err(Failure::Refused {
                arm: a.name.clone(),
                message: st.message.clone(),
            });
        }
        let t = st.bridge_time_s - self.start_s;
        if !t.is_finite() || st.position.len() != 7 {
            return Ok(());
        }
        let planned = a.plan.position(t.max(0.0));
        let (joint, err) = st
            .position
            .iter()
            .zip(planned.iter())
            .map(|(m, p)| (m - p).abs())
            .enumerate()
            .fold((0, 0.0), |b, (j, e)| if e > b.1 { (j, e) } else { b });
        self.worst_rad = self.worst_rad.max(err);
        if err > self.tolerance_rad {
            return Err(Failure::Tracking {
                arm: a.name.clone(),
                joint,
                error_rad: err,
                tolerance_rad: self.tolerance_rad,
                time_s: t,
            });
        }
        let done = st.trajectory_id == a.id
            && st.state == tma::ArmStatus::STATE_IDLE
            && st.progress >= 1.0;
        if done && a.finished_s.is_none() {
            a.finished_s = Some(t);
        }
        Ok(())
    }

    /// Takes one gripper status: confirms opens, reports faults of our commands.
    pub fn on_gripper(&mut self, st: &tma::GripperStatus) -> Result<(), Failure> {
        if !self.ours.contains(&st.command_id) {
            return Ok(());
        }
        if st.state == tma::GripperStatus::STATE_FAULT {
            return Err(Failure::Gripper {
                arm: st.arm.clone(),
                message: st.message.clone(),
            });
        }
        if st.state == tma::GripperStatus::STATE_OPEN {
            if let Some(done) = self.opens.get_mut(&st.command_id) {
                *done = true;
            }
        }
        Ok(())
    }

    /// An arm whose status has been silent longer than the timeout.
    pub fn check_silence(&self, now: Instant) -> Result<(), Failure> {
        match self
            .arms
            .iter()
            .find(|a| now.duration_since(a.heard) > self.silence)
        {
            Some(a) => Err(Failure::Silent {
                arm: a.name.clone(),
                secs: self.silence.as_secs_f64(),
            }),
            None => Ok(()),
        }
    }

    /// The latest bridge time heard, s.
    pub fn bridge_time(&self) -> Option<f64> {
        self.arms
            .iter()
            .filter_map(|a| a.last.as_ref())
            .map(|s| s.bridge_time_s)
            .reduce(f64::max)
    }

    /// Per arm, its last measured position (for stopping it there).
    pub fn positions(&self) -> Vec<(String, Vec<f64>)> {
        self.arms
            .iter()
            .filter_map(|a| {
                a.last
                    .as_ref()
                    .map(|s| (a.name.clone(), s.position.clone()))
            })
            .collect()
    }

    /// Opens confirmed so far.
    pub fn placed(&self) -> usize {
        self.opens.values().filter(|d| **d).count()
    }

    /// When the last arm finished its trajectory, s of plan time; `None` until all have.
    pub fn finished_s(&self) -> Option<f64> {
        self.arms
            .iter()
            .map(|a| a.finished_s)
            .try_fold(0.0, |m, f| f.map(|f| f64::max(m, f)))
    }
}

#[cfg(test)]
#[path = "monitor_tests.rs"]
mod tests;
