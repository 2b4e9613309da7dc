//! The drake-iiwa-driver wire format without allocation: [`StatusFrame`]
//! decodes `lcmt_iiwa_status` bytes into buffers sized once, and
//! [`encode_command`] writes `lcmt_iiwa_command` into a reused buffer. Both
//! are byte-for-byte what the generated `tma_lcmtypes::drake` types read and
//! write (tested against them); they exist because the generated decoder
//! allocates seven `Vec`s per message and the control loop must not.

use crate::error::{Error, Result};
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::Message;

/// One decoded `lcmt_iiwa_status`, 7·N joints for N arms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StatusFrame {
    /// The driver's clock, µs.
    pub utime: i64,
    /// Measured positions, rad.
    pub position: Vec<f64>,
    /// Estimated velocities, rad/s.
    pub velocity: Vec<f64>,
    /// What the driver last commanded, rad.
    pub commanded: Vec<f64>,
    /// Measured torques, N·m.
    pub torque: Vec<f64>,
    capacity: usize,
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N]> {
        let end = self.pos + N;
        let b = self.buf.get(self.pos..end).ok_or(Error::Status {
            field,
            reason: String::new(),
        })?;
        self.pos = end;
        let mut a = [0u8; N];
        a.copy_from_slice(b);
        Ok(a)
    }
    fn i64(&mut self, field: &'static str) -> Result<i64> {
        self.take::<8>(field).map(i64::from_be_bytes)
    }
    fn i32(&mut self, field: &'static str) -> Result<i32> {
        self.take::<4>(field).map(i32::from_be_bytes)
    }
    fn f64s(&mut self, n: usize, out: Option<&mut Vec<f64>>, field: &'static str) -> Result<()> {
        let bytes = n * 8;
        let b = self
            .buf
            .get(self.pos..self.pos + bytes)
            .ok_or(Error::Status {
                field,
                reason: String::new(),
            })?;
        self.pos += bytes;
        if let Some(out) = out {
            out.clear();
            out.extend(b.chunks_exact(8).map(|c| {
                let mut a = [0u8; 8];
                a.copy_from_slice(c);
                f64::from_be_bytes(a)
            }));
        }
        Ok(())
    }
}

impl StatusFrame {
    /// A frame for `joints` joints (7·N), its buffers allocated now.
    pub fn with_joints(joints: usize) -> StatusFrame {
        StatusFrame {
            utime: 0,
            position: Vec::with_capacity(joints),
            velocity: Vec::with_capacity(joints),
            commanded: Vec::with_capacity(joints),
            torque: Vec::with_capacity(joints),
            capacity: joints,
        }
    }

    /// Joints this frame expects.
    pub fn joints(&self) -> usize {
        self.capacity
    }

    /// Decodes `bytes` in place. Refuses (and leaves the frame unusable until
    /// the next good decode) a wrong fingerprint, a joint count other than
    /// [`StatusFrame::joints`], truncated or trailing bytes. Allocates nothing,
    /// except for the error text of a bad message.
    pub fn decode(&mut self, bytes: &[u8]) -> Result<()> {
        let truncated = |e: Error| match e {
            Error::Status { field, .. } => Error::Status {
                field,
                reason: format!("message ends inside it ({} bytes)", bytes.len()),
            },
            e => e,
        };
        let mut r = Reader { buf: bytes, pos: 0 };
        let fp = r.i64("fingerprint").map_err(truncated)? as u64;
        if fp != LcmtIiwaStatus::FINGERPRINT {
            return Err(Error::Status {
                field: "fingerprint",
                reason: format!(
                    "0x{fp:016x} is not lcmt_iiwa_status (0x{:016x})",
                    LcmtIiwaStatus::FINGERPRINT
                ),
            });
        }
        let utime = r.i64("utime").map_err(truncated)?;
        let n = r.i32("num_joints").map_err(truncated)?;
        if usize::try_from(n).ok() != Some(self.capacity) {
            return Err(Error::Status {
                field: "num_joints",
                reason: format!(
                    "{n} joints, expected {} (7 per arm; check the driver's --num_robots)",
                    self.capacity
                ),
            });
        }
        let n = self.capacity;
        let mut res = r.f64s(n, Some(&mut self.position), "joint_position_measured");
        res = res.and_then(|_| r.f64s(n, Some(&mut self.velocity), "joint_velocity_estimated"));
        res = res.and_then(|_| r.f64s(n, Some(&mut self.commanded), "joint_position_commanded"));
        res = res.and_then(|_| r.f64s(n, None, "joint_position_ipo"));
        res = res.and_then(|_| r.f64s(n, Some(&mut self.torque), "joint_torque_measured"));
        res = res.and_then(|_| r.f64s(n, None, "joint_torque_commanded"));
        res = res.and_then(|_| r.f64s(n, None, "joint_torque_external"));
        res.map_err(truncated)?;
        if r.pos != bytes.len() {
            return Err(Error::Status {
                field: "length",
                reason: format!("{} bytes after the message", bytes.len() - r.pos),
            });
        }
        if self.position.iter().any(|x| !x.is_finite()) {
            return Err(Error::Status {
                field: "joint_position_measured",
                reason: "not finite".into(),
            });
        }
        self.utime = utime;
        Ok(())
    }
}

/// Writes an `lcmt_iiwa_command` with positions `q` and no torques into `buf`
/// (cleared first; its capacity is reused, so nothing is allocated once it has
/// grown to one message).
pub fn encode_command(utime: i64, q: &[f64], buf: &mut Vec<u8>) {
    buf.clear();
    buf.extend_from_slice(&LcmtIiwaCommand::FINGERPRINT.to_be_bytes());
    buf.extend_from_slice(&utime.to_be_bytes());
    buf.extend_from_slice(&(q.len() as i32).to_be_bytes());
    for x in q {
        buf.extend_from_slice(&x.to_be_bytes());
    }
    buf.extend_from_slice(&0i32.to_be_bytes());
}

/// Bytes of one command for `joints` joints.
pub fn command_len(joints: usize) -> usize {
    8 + 8 + 4 + 8 * joints + 4
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(n: usize) -> LcmtIiwaStatus {
        let v = |k: f64| (0..n).map(|i| k + i as f64 * 0.01).collect::<Vec<_>>();
        LcmtIiwaStatus {
            utime: 123_456,
            num_joints: n as i32,
            joint_position_measured: v(0.1),
            joint_velocity_estimated: v(0.2),
            joint_position_commanded: v(0.3),
            joint_position_ipo: v(0.4),
            joint_torque_measured: v(0.5),
            joint_torque_commanded: v(0.6),
            joint_torque_external: v(0.7),
        }
    }

    #[test]
    fn decodes_what_the_generated_type_encodes() {
        let s = status(14);
        let mut f = StatusFrame::with_joints(14);
        f.decode(&s.encode().unwrap()).unwrap();
        assert_eq!(f.utime, 123_456);
        assert_eq!(f.position, s.joint_position_measured);
        assert_eq!(f.velocity, s.joint_velocity_estimated);
        assert_eq!(f.commanded, s.joint_position_commanded);
        assert_eq!(f.torque, s.joint_torque_measured);
    }

    #[test]
    fn refuses_wrong_count_truncation_trailing_and_other_types() {
        let mut f = StatusFrame::with_joints(14);
        let e = f.decode(&status(7).encode().unwrap()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::Status {
                    field: "num_joints",
                    ..
                }
            ),
            "{e}"
        );
        let bytes = status(14).encode().unwrap();
        for cut in [0, 7, 19, 100, bytes.len() - 1] {
            let e = f.decode(&bytes[..cut]).unwrap_err();
            assert!(matches!(e, Error::Status { .. }), "{cut}: {e}");
        }
        let mut long = bytes.clone();
        long.push(0);
        assert!(matches!(
            f.decode(&long),
            Err(Error::Status {
                field: "length",
                ..
            })
        ));
        let cmd = LcmtIiwaCommand::default().encode().unwrap();
        assert!(matches!(
            f.decode(&cmd),
            Err(Error::Status {
                field: "fingerprint",
                ..
            })
        ));
        let mut nan = status(14);
        nan.joint_position_measured[3] = f64::NAN;
        assert!(f.decode(&nan.encode().unwrap()).is_err());
    }

    #[test]
    fn command_is_what_the_generated_type_decodes() {
        let q: Vec<f64> = (0..14).map(|i| i as f64 * 0.1 - 0.5).collect();
        let mut buf = Vec::new();
        encode_command(42, &q, &mut buf);
        assert_eq!(buf.len(), command_len(14));
        let c = LcmtIiwaCommand::decode(&buf).unwrap();
        assert_eq!(c.utime, 42);
        assert_eq!(c.joint_position, q);
        assert_eq!(c.num_torques, 0);
        assert_eq!(
            buf,
            LcmtIiwaCommand {
                utime: 42,
                num_joints: 14,
                joint_position: q,
                num_torques: 0,
                joint_torque: vec![],
            }
            .encode()
            .unwrap()
        );
    }
}
