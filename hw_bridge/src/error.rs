//! [`Error`]: everything this crate refuses or fails at, with the numbers that
//! explain it (trajectory refusals are `tma_wire`'s [`tma_wire::Refusal`]). Trajectory refusals are reported verbatim (their `Display`) on
//! `ARM_STATUS_<ARM>`; link errors on `GRIPPER_STATUS_<ARM>`.

/// What went wrong; the variant says where, the fields say by how much.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The trajectory failed the bridges' shared admission check (`tma_wire::admission`).
    #[error("{0}")]
    Refused(#[from] tma_wire::Refusal),
    /// The command is not authenticated (unsigned, forged or replayed).
    #[error("refused: {0}")]
    Auth(#[from] tma_auth::AuthRefusal),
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
