//! What the bridge listens to and which handler each message goes to; bad
//! bytes are logged and dropped, never fatal.

use tma_lcmtypes::channels;
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{
    Estop, ExecutionPlan, GripperCommand as GripperMsg, Heartbeat, JointTrajectory,
};
use tma_lcmtypes::Message;

use super::SimBridge;

impl SimBridge {
    /// Every channel the bridge listens to, as one LCM regex.
    pub fn listen_pattern(&self) -> String {
        let mut names: Vec<String> = Vec::new();
        if self.options.bridge_channels {
            for a in &self.arms {
                names.push(a.trajectory.clone());
                names.push(a.gripper_command.clone());
            }
            names.push(channels::HEARTBEAT.to_string());
            names.push(channels::ESTOP.to_string());
            names.push(channels::EXECUTION_PLAN.to_string());
            if self.follow.is_some() {
                names.push(channels::TASK_REQUEST.to_string());
            }
        }
        if self.options.iiwa_driver {
            names.push(channels::IIWA_COMMAND.to_string());
        }
        format!("({})", names.join("|"))
    }

    /// Handles one message received now (the wall clock); see [`SimBridge::on_message_at`].
    pub fn on_message(&mut self, channel: &str, bytes: &[u8]) {
        self.on_message_at(channel, bytes, tma_bus::runtime::now_utime());
    }

    /// Handles one message received at wall time `utime` (µs since the
    /// epoch; it times the planner's heartbeats). Bad bytes and bad content
    /// are logged, never fatal.
    pub fn on_message_at(&mut self, channel: &str, bytes: &[u8], utime: i64) {
        if self.options.iiwa_driver && channel == channels::IIWA_COMMAND {
            match LcmtIiwaCommand::decode(bytes) {
                Ok(m) => self.on_iiwa_command(&m),
                Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
            }
            return;
        }
        if !self.options.bridge_channels {
            return;
        }
        if channel == channels::HEARTBEAT {
            match Heartbeat::decode(bytes) {
                Ok(hb) => {
                    self.auth.on_heartbeat(&hb);
                    self.holds.on_heartbeat(&hb, utime);
                    self.update_holds(utime);
                    // A task request that came before the task planner was heard.
                    if let Some(req) = self.auth.take_waiting() {
                        self.on_task_request(&req);
                    }
                }
                Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
            }
            return;
        }
        if channel == channels::ESTOP {
            match Estop::decode(bytes) {
                // An engage is obeyed whatever it carries; a release only if authentic.
                Ok(e) if e.engaged || self.auth.command("e-stop release", &e) => {
                    self.on_estop(&e, utime)
                }
                Ok(_) => {}
                Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
            }
            return;
        }
        if channel == channels::TASK_REQUEST {
            return self.on_task_request(bytes);
        }
        if channel == channels::EXECUTION_PLAN {
            match ExecutionPlan::decode(bytes) {
                Ok(p) => self.awaited.on_plan(&p, &self.names),
                Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
            }
            return;
        }
        for k in 0..self.arms.len() {
            if channel == self.arms[k].trajectory {
                match JointTrajectory::decode(bytes) {
                    Ok(m) if self.auth.command("trajectory", &m) => self.on_trajectory(k, &m),
                    Ok(_) => {}
                    Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
                }
                return;
            }
            if channel == self.arms[k].gripper_command {
                match GripperMsg::decode(bytes) {
                    Ok(m) if self.auth.command("gripper command", &m) => self.on_gripper(k, &m),
                    Ok(_) => {}
                    Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
                }
                return;
            }
        }
        tracing::debug!(%channel, "not ours");
    }
}
