//! [`Error`]: everything this crate refuses or fails at, with the numbers that
//! explain it. Trajectory refusals are reported verbatim (their `Display`) on
//! `ARM_STATUS_<ARM>`; link errors on `GRIPPER_STATUS_<ARM>`.

/// What went wrong; the variant says where, the fields say by how much.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The trajectory names another arm.
    #[error("trajectory is for arm {found:?}, this is {expected:?}")]
    WrongArm {
        /// This bridge arm's name.
        expected: String,
        /// The `arm` field of the message.
        found: String,
    },
    /// The trajectory does not have one value per joint.
    #[error("trajectory has {found} joints, the arm has {expected}")]
    WrongJointCount {
        /// Joints of the arm.
        expected: usize,
        /// `num_joints` of the message.
        found: i64,
    },
    /// The trajectory has no points.
    #[error("trajectory has no points")]
    NoPoints,
    /// A row of positions or velocities has the wrong length.
    #[error("trajectory {field}[{point}] has {len} values")]
    Shape {
        /// `position` or `velocity`.
        field: &'static str,
        /// The point.
        point: usize,
        /// Its length.
        len: usize,
    },
    /// A time, position or velocity is NaN or infinite.
    #[error("trajectory point {point} is not finite")]
    NotFinite {
        /// The point.
        point: usize,
    },
    /// Times must start at 0 or later and strictly increase.
    #[error("trajectory time_s[{point}] = {t} s does not come after {previous} s")]
    TimesNotIncreasing {
        /// The point.
        point: usize,
        /// Its time, s.
        t: f64,
        /// The previous time (or 0 for the first point), s.
        previous: f64,
    },
    /// Longer than the bridge accepts.
    #[error("trajectory lasts {duration_s:.1} s, more than {max_s:.1} s")]
    TooLong {
        /// Its duration, s.
        duration_s: f64,
        /// The limit, s.
        max_s: f64,
    },
    /// `start_utime` lies too far in the past.
    #[error("trajectory is stale: it started {age_s:.3} s ago, more than {max_age_s:.3} s")]
    Stale {
        /// How long ago it started, s.
        age_s: f64,
        /// The limit, s.
        max_age_s: f64,
    },
    /// `start_utime` lies too far in the future.
    #[error("trajectory starts in {ahead_s:.1} s, more than {max_s:.1} s ahead")]
    TooFarAhead {
        /// How far ahead, s.
        ahead_s: f64,
        /// The limit, s.
        max_s: f64,
    },
    /// The first point is not where the arm is.
    #[error("trajectory starts away from the arm: joint {joint} starts at {start:.4} rad, measured {measured:.4} rad (tolerance {tolerance:.4})")]
    StartsAway {
        /// Joint index, 0-based.
        joint: usize,
        /// The first point's position, rad.
        start: f64,
        /// The measured position, rad.
        measured: f64,
        /// The tolerance, rad.
        tolerance: f64,
    },
    /// The trajectory leaves the joint range.
    #[error("trajectory breaks the position limit of joint {joint}: {value:.4} rad at t = {t:.3} s, range [{min:.4}, {max:.4}]")]
    PositionLimit {
        /// Joint index.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The position, rad.
        value: f64,
        /// Lower limit, rad.
        min: f64,
        /// Upper limit, rad.
        max: f64,
    },
    /// The trajectory moves a joint too fast.
    #[error("trajectory breaks the velocity limit of joint {joint}: {value:.4} rad/s at t = {t:.3} s, limit {max:.4}")]
    VelocityLimit {
        /// Joint index.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The speed, rad/s.
        value: f64,
        /// The limit, rad/s.
        max: f64,
    },
    /// The trajectory accelerates a joint too hard.
    #[error("trajectory breaks the acceleration limit of joint {joint}: {value:.3} rad/s² at t = {t:.3} s, limit {max:.3}")]
    AccelerationLimit {
        /// Joint index.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The acceleration, rad/s².
        value: f64,
        /// The limit, rad/s².
        max: f64,
    },
    /// `tma-cell` refused the samples as a curve (after this crate's own checks passed).
    #[error("trajectory is not a valid curve: {reason}")]
    Curve {
        /// `tma-cell`'s reason.
        reason: String,
    },
    /// The bridge is holding and takes no trajectory until the reason is gone.
    #[error("refused while holding: {reason}")]
    Holding {
        /// Why it holds.
        reason: String,
    },
    /// No `IIWA_STATUS` has arrived yet, so nothing is known about the arm.
    #[error("no IIWA_STATUS received yet")]
    NoStatus,
    /// An `IIWA_STATUS` the translator cannot read.
    #[error("IIWA_STATUS {field}: {reason}")]
    Status {
        /// The field (or `fingerprint`, `length`).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// Reading or writing the Modbus TCP connection failed (includes timeouts).
    #[error("modbus {op} with {addr}: {source}")]
    ModbusIo {
        /// What was being done (`connect`, `write`, `read`).
        op: &'static str,
        /// The server address.
        addr: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The server answered with a Modbus exception.
    #[error("modbus exception {code} ({name}) to function {function}")]
    ModbusException {
        /// The function asked for.
        function: u8,
        /// The exception code.
        code: u8,
        /// Its name in the Modbus specification.
        name: &'static str,
    },
    /// A Modbus frame that does not follow the protocol.
    #[error("modbus frame: {reason}")]
    ModbusFrame {
        /// What is wrong.
        reason: String,
    },
    /// A gripper command the bridge cannot carry out.
    #[error("gripper command {command_id}: {reason}")]
    GripperCommand {
        /// The command's id.
        command_id: i64,
        /// Why.
        reason: &'static str,
    },
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
