//! [`GripperDriver`]: the Robotiq 3-finger's logic, pure. Given the last
//! input registers it says what the output registers should hold
//! ([`GripperDriver::desired`]); the link writes them when they change. That
//! one rule is the activation sequence too:
//! * major fault (`gFLT` ≥ 0x0D) → reset (`rACT` = 0) to clear it;
//! * not activated → `rACT` = 1 and wait for `gIMC` = 3;
//! * ready and a command given → `rACT`, `rGTO`, position, speed, force.
//!
//! A gripper found already active (a bridge restart while it holds a piece)
//! is not reset. `GRIPPER_COMMAND_<ARM>` maps OPEN → position 0, CLOSE → 255,
//! MOVE → `position` × 255; speed and force 0..1 → 0..255.
//!
//! `GRIPPER_STATUS_<ARM>.state`: `UNKNOWN` while not activated or the link is
//! down (the message says which), `FAULT` for a gripper fault, `MOVING` until
//! every finger stopped on the current request, `HOLDING` when stopped on an
//! object (`object_detected`), else `OPEN` (request ≤ 127) or `CLOSED`.

use crate::error::{Error, Result};
use crate::robotiq::{self, Request, Status};
use tma_lcmtypes::tma::{GripperCommand, GripperStatus};

/// One gripper's logic (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct GripperDriver {
    target: Option<(u8, u8, u8)>,
    command_id: i64,
    refused: Option<String>,
}

fn unit_byte(x: f64) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

impl GripperDriver {
    /// A driver with no command yet.
    pub fn new() -> GripperDriver {
        GripperDriver::default()
    }

    /// Takes a `GRIPPER_COMMAND`; a command with non-finite numbers or an
    /// unknown action is refused (reported on the status) and changes nothing.
    pub fn on_command(&mut self, cmd: &GripperCommand) -> Result<()> {
        self.command_id = cmd.command_id;
        let bad = |reason| Error::GripperCommand {
            command_id: cmd.command_id,
            reason,
        };
        let res = (|| {
            if !(cmd.speed.is_finite() && cmd.force.is_finite()) {
                return Err(bad("speed and force must be finite numbers in 0..1"));
            }
            let position = match cmd.action {
                GripperCommand::ACTION_OPEN => 0,
                GripperCommand::ACTION_CLOSE => 255,
                GripperCommand::ACTION_MOVE if cmd.position.is_finite() => unit_byte(cmd.position),
                GripperCommand::ACTION_MOVE => {
                    return Err(bad("MOVE needs a finite position in 0..1"))
                }
                _ => return Err(bad("unknown action")),
            };
            Ok((position, unit_byte(cmd.speed), unit_byte(cmd.force)))
        })();
        match res {
            Ok(t) => {
                self.target = Some(t);
                self.refused = None;
                Ok(())
            }
            Err(e) => {
                self.refused = Some(e.to_string());
                Err(e)
            }
        }
    }

    /// What the output registers should hold given the gripper's `status`.
    pub fn desired(&self, status: &Status) -> Request {
        if status.activated && robotiq::fault_needs_reset(status.fault) {
            return Request::default();
        }
        let mut r = Request {
            activate: true,
            ..Request::default()
        };
        if status.ready() {
            if let Some((position, speed, force)) = self.target {
                r.go = true;
                r.position = position;
                r.speed = speed;
                r.force = force;
            }
        }
        r
    }

    /// Fills `out` (arm and utime left to the caller) from the last status,
    /// or from the link error when there is one.
    pub fn fill_status(
        &self,
        status: Option<&Status>,
        link_error: Option<&str>,
        out: &mut GripperStatus,
    ) {
        out.command_id = self.command_id;
        out.object_detected = false;
        out.num_fingers = 3;
        out.finger_position.clear();
        match status {
            Some(s) => out
                .finger_position
                .extend(s.fingers.iter().map(|f| f.position as f64 / 255.0)),
            None => out.finger_position.extend([0.0; 3]),
        }
        out.message.clear();
        let (state, text): (i8, String) = match (status, link_error) {
            (_, Some(e)) => (GripperStatus::STATE_UNKNOWN, format!("link: {e}; retrying")),
            (None, None) => (GripperStatus::STATE_UNKNOWN, "connecting".into()),
            (Some(s), None) => self.classify(s),
        };
        out.state = state;
        out.message.push_str(&text);
        if let Some(r) = &self.refused {
            out.message.push_str("; ");
            out.message.push_str(r);
        }
        out.object_detected = status.is_some_and(|s| s.ready() && s.object_detected());
    }

    fn classify(&self, s: &Status) -> (i8, String) {
        if let Some(t) = robotiq::fault_text(s.fault) {
            if robotiq::fault_needs_reset(s.fault) || !s.ready() {
                return (
                    GripperStatus::STATE_FAULT,
                    format!("gFLT 0x{:02x}: {t}", s.fault),
                );
            }
        }
        if !s.activated {
            return (
                GripperStatus::STATE_UNKNOWN,
                "not activated; activating".into(),
            );
        }
        if s.imc != robotiq::IMC_READY {
            return (
                GripperStatus::STATE_UNKNOWN,
                format!("activating (gIMC {})", s.imc),
            );
        }
        let requested = self.target.map(|t| t.0);
        let echoed = requested.is_none_or(|p| s.fingers[0].requested == p && s.go);
        if !echoed || (s.go && s.motion == 0) {
            return (GripperStatus::STATE_MOVING, "moving".into());
        }
        if s.object_detected() {
            return (GripperStatus::STATE_HOLDING, "stopped on an object".into());
        }
        let closed = requested.unwrap_or(s.fingers[0].position) > 127;
        if closed {
            (GripperStatus::STATE_CLOSED, "closed".into())
        } else {
            (GripperStatus::STATE_OPEN, "open".into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robotiq::Finger;

    fn cmd(action: i8, position: f64) -> GripperCommand {
        GripperCommand {
            utime: 0,
            command_id: 4,
            arm: "left".into(),
            action,
            position,
            speed: 1.0,
            force: 0.5,
            ..Default::default()
        }
    }

    fn ready(motion: u8, requested: u8, detection: u8) -> Status {
        let f = Finger {
            detection,
            requested,
            position: 200,
            current: 0,
        };
        Status {
            activated: true,
            go: true,
            imc: 3,
            motion,
            fingers: [f; 3],
            ..Status::default()
        }
    }

    #[test]
    fn activation_then_command() {
        let mut d = GripperDriver::new();
        let cold = Status::default();
        assert_eq!(
            d.desired(&cold),
            Request {
                activate: true,
                ..Request::default()
            }
        );
        d.on_command(&cmd(GripperCommand::ACTION_CLOSE, 0.0))
            .unwrap();
        let activating = Status {
            activated: true,
            imc: 1,
            ..Status::default()
        };
        assert!(!d.desired(&activating).go, "no motion before gIMC = 3");
        let r = d.desired(&Status {
            activated: true,
            imc: 3,
            ..Status::default()
        });
        assert_eq!(
            (r.activate, r.go, r.position, r.speed, r.force),
            (true, true, 255, 255, 128)
        );
        // A major fault is cleared with a reset, then the same rules activate again.
        let faulted = Status {
            activated: true,
            imc: 3,
            fault: 0x0d,
            ..Status::default()
        };
        assert_eq!(d.desired(&faulted), Request::default());
    }

    #[test]
    fn status_states() {
        let mut d = GripperDriver::new();
        d.on_command(&cmd(GripperCommand::ACTION_CLOSE, 0.0))
            .unwrap();
        let mut out = GripperStatus::default();
        let state =
            |d: &GripperDriver, s: Option<&Status>, e: Option<&str>, out: &mut GripperStatus| {
                d.fill_status(s, e, out);
                out.state
            };
        assert_eq!(
            state(&d, Some(&ready(3, 0, 3)), None, &mut out),
            GripperStatus::STATE_MOVING,
            "request not echoed yet"
        );
        assert_eq!(
            state(&d, Some(&ready(0, 255, 0)), None, &mut out),
            GripperStatus::STATE_MOVING
        );
        assert_eq!(
            state(&d, Some(&ready(2, 255, 2)), None, &mut out),
            GripperStatus::STATE_HOLDING
        );
        assert!(out.object_detected);
        assert_eq!(out.finger_position.len(), 3);
        assert_eq!(
            state(&d, Some(&ready(3, 255, 3)), None, &mut out),
            GripperStatus::STATE_CLOSED
        );
        assert!(!out.object_detected);
        d.on_command(&cmd(GripperCommand::ACTION_OPEN, 0.0))
            .unwrap();
        assert_eq!(
            state(&d, Some(&ready(3, 0, 3)), None, &mut out),
            GripperStatus::STATE_OPEN
        );
        assert_eq!(
            state(&d, None, Some("connect refused"), &mut out),
            GripperStatus::STATE_UNKNOWN
        );
        assert!(out.message.contains("connect refused") && out.message.contains("retrying"));
        let f = Status {
            fault: 0x0f,
            ..ready(3, 0, 3)
        };
        assert_eq!(
            state(&d, Some(&f), None, &mut out),
            GripperStatus::STATE_FAULT
        );
        assert!(out.message.contains("0x0f"));
        assert!(d
            .on_command(&cmd(GripperCommand::ACTION_MOVE, f64::NAN))
            .is_err());
        assert!(d.on_command(&cmd(9, 0.0)).is_err());
        d.fill_status(Some(&ready(3, 0, 3)), None, &mut out);
        assert!(out.message.contains("unknown action"), "{}", out.message);
    }
}
