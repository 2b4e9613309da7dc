//! Every LCM channel of TMA-rs (DESIGN.md, "Processes and channels") and the
//! type each carries. Per-arm channels end in the upper-cased arm name:
//! [`arm_status`]`("left")` is `"ARM_STATUS_LEFT"`.

/// The arms of the two-iiwa cell, as they appear in messages (`arm` fields).
pub const ARMS: [&str; 2] = ["left", "right"];

/// `tma` → task planner: a task ([`crate::tma::TaskRequest`]).
pub const TASK_REQUEST: &str = "TMA_TASK_REQUEST";
/// Task planner → global motion planner: a candidate or final sequence ([`crate::tma::Sequence`]).
pub const SEQUENCE: &str = "TMA_SEQUENCE";
/// Global motion planner → task planner: collision verdict ([`crate::tma::SequenceFeedback`]).
pub const SEQUENCE_FEEDBACK: &str = "TMA_SEQUENCE_FEEDBACK";
/// Global motion planner → all: the timed plan of both arms ([`crate::tma::ExecutionPlan`]).
pub const EXECUTION_PLAN: &str = "TMA_EXECUTION_PLAN";
/// Global motion planner → `tma`: progress and result ([`crate::tma::TaskStatus`]).
pub const TASK_STATUS: &str = "TMA_TASK_STATUS";
/// Sim bridge → all: pieces and contacts ([`crate::tma::CellState`]).
pub const CELL_STATE: &str = "CELL_STATE";
/// Every process: liveness ([`crate::tma::Heartbeat`]).
pub const HEARTBEAT: &str = "TMA_HEARTBEAT";
/// Any process → bridges: emergency stop ([`crate::tma::Estop`]). Not in DESIGN.md's table; added with the types.
pub const ESTOP: &str = "TMA_ESTOP";
/// Hardware bridge → drake-iiwa-driver ([`crate::drake::LcmtIiwaCommand`]).
pub const IIWA_COMMAND: &str = "IIWA_COMMAND";
/// drake-iiwa-driver → hardware bridge ([`crate::drake::LcmtIiwaStatus`]).
pub const IIWA_STATUS: &str = "IIWA_STATUS";

fn per_arm(prefix: &str, arm: &str) -> String {
    format!("{prefix}{}", arm.to_ascii_uppercase())
}

/// One channel (or per-arm channel family) and the LCM type it carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Channel name, or for a per-arm family its prefix (`"ARM_STATUS_"`).
    pub name: &'static str,
    /// Whether the upper-cased arm name follows `name`.
    pub per_arm: bool,
    /// Full LCM type name of its messages.
    pub type_name: &'static str,
}

macro_rules! arm_channels {
    ($($(#[$doc:meta])* $f:ident => $prefix:literal),* $(,)?) => {$(
        $(#[$doc])*
        pub fn $f(arm: &str) -> String {
            per_arm($prefix, arm)
        }
    )*};
}

arm_channels! {
    /// Task planner → motion planner of `arm`: nodes to estimate ([`crate::tma::EstimateRequest`]).
    estimate_request => "TMA_ESTIMATE_REQUEST_",
    /// Motion planner of `arm` → task planner: reachability and costs ([`crate::tma::Estimate`]).
    estimate => "TMA_ESTIMATE_",
    /// Global motion planner → motion planner of `arm`: segments to plan ([`crate::tma::PlanRequest`]).
    plan_request => "TMA_PLAN_REQUEST_",
    /// Motion planner of `arm` → global motion planner: trajectories ([`crate::tma::Plan`]).
    plan => "TMA_PLAN_",
    /// Global motion planner → bridge: trajectory to execute ([`crate::tma::JointTrajectory`]).
    arm_trajectory => "ARM_TRAJECTORY_",
    /// Bridge → all: joints and trajectory progress of `arm` ([`crate::tma::ArmStatus`]).
    arm_status => "ARM_STATUS_",
    /// Global motion planner → bridge: gripper of `arm` ([`crate::tma::GripperCommand`]).
    gripper_command => "GRIPPER_COMMAND_",
    /// Bridge → global motion planner: gripper of `arm` ([`crate::tma::GripperStatus`]).
    gripper_status => "GRIPPER_STATUS_",
}

const fn fixed(name: &'static str, type_name: &'static str) -> Channel {
    Channel {
        name,
        per_arm: false,
        type_name,
    }
}

const fn arm(name: &'static str, type_name: &'static str) -> Channel {
    Channel {
        name,
        per_arm: true,
        type_name,
    }
}

/// Every channel and family with its type.
pub const CHANNELS: &[Channel] = &[
    fixed(TASK_REQUEST, "tma.task_request_t"),
    arm("TMA_ESTIMATE_REQUEST_", "tma.estimate_request_t"),
    arm("TMA_ESTIMATE_", "tma.estimate_t"),
    fixed(SEQUENCE, "tma.sequence_t"),
    fixed(SEQUENCE_FEEDBACK, "tma.sequence_feedback_t"),
    arm("TMA_PLAN_REQUEST_", "tma.plan_request_t"),
    arm("TMA_PLAN_", "tma.plan_t"),
    fixed(EXECUTION_PLAN, "tma.execution_plan_t"),
    fixed(TASK_STATUS, "tma.task_status_t"),
    arm("ARM_TRAJECTORY_", "tma.joint_trajectory_t"),
    arm("ARM_STATUS_", "tma.arm_status_t"),
    arm("GRIPPER_COMMAND_", "tma.gripper_command_t"),
    arm("GRIPPER_STATUS_", "tma.gripper_status_t"),
    fixed(CELL_STATE, "tma.cell_state_t"),
    fixed(HEARTBEAT, "tma.heartbeat_t"),
    fixed(ESTOP, "tma.estop_t"),
    fixed(IIWA_COMMAND, "drake.lcmt_iiwa_command"),
    fixed(IIWA_STATUS, "drake.lcmt_iiwa_status"),
];

/// The LCM type a channel carries; per-arm channels match any arm name made of
/// `A-Z0-9` (no `_`, so `TMA_ESTIMATE_REQUEST_LEFT` is not an estimate of arm `REQUEST_LEFT`).
pub fn type_for_channel(channel: &str) -> Option<&'static str> {
    CHANNELS.iter().find_map(|c| {
        let hit = if c.per_arm {
            channel.strip_prefix(c.name).is_some_and(|arm| {
                !arm.is_empty()
                    && arm
                        .bytes()
                        .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit())
            })
        } else {
            channel == c.name
        };
        hit.then_some(c.type_name)
    })
}

/// Every concrete channel name for the given arms, sorted.
pub fn all_channels(arms: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = CHANNELS
        .iter()
        .flat_map(|c| {
            let arms: Vec<String> = if c.per_arm {
                arms.iter().map(|a| per_arm(c.name, a)).collect()
            } else {
                vec![c.name.to_string()]
            };
            arms
        })
        .collect();
    names.sort();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_arm_names_are_upper_case() {
        assert_eq!(arm_status("left"), "ARM_STATUS_LEFT");
        assert_eq!(estimate_request("right"), "TMA_ESTIMATE_REQUEST_RIGHT");
        assert_eq!(arm_trajectory("left"), "ARM_TRAJECTORY_LEFT");
    }

    #[test]
    fn every_channel_resolves_to_a_generated_type() {
        for name in all_channels(&ARMS) {
            let ty = type_for_channel(&name).unwrap_or_else(|| panic!("{name} has no type"));
            assert!(
                crate::type_named(ty).is_some(),
                "{name}: {ty} is not generated"
            );
        }
        assert_eq!(
            type_for_channel("TMA_ESTIMATE_REQUEST_LEFT"),
            Some("tma.estimate_request_t")
        );
        assert_eq!(
            type_for_channel("TMA_ESTIMATE_LEFT"),
            Some("tma.estimate_t")
        );
        assert_eq!(
            type_for_channel("TMA_PLAN_REQUEST_RIGHT"),
            Some("tma.plan_request_t")
        );
        assert_eq!(type_for_channel("TMA_PLAN_RIGHT"), Some("tma.plan_t"));
        assert_eq!(type_for_channel("ARM_STATUS_"), None);
        assert_eq!(type_for_channel("NOPE"), None);
    }

    #[test]
    fn every_type_but_nested_ones_has_a_channel() {
        let nested = [
            "tma.pose_t",
            "tma.piece_t",
            "tma.node_t",
            "tma.node_reach_t",
            "tma.arm_sequence_t",
            "tma.motion_segment_t",
            "tma.obstacle_t",
            "tma.execution_step_t",
            "tma.piece_state_t",
            "tma.contact_t",
            "tma.conflict_t",
            "tma.round_motion_t",
            "tma.piece_condition_t",
            "tma.auth_t",
        ];
        for t in crate::TYPES {
            let carried = CHANNELS.iter().any(|c| c.type_name == t.name);
            assert!(
                carried || nested.contains(&t.name),
                "{} is carried by no channel",
                t.name
            );
        }
    }
}
