//! The crate's one error type.
//!
//! Every error that comes from input (a cell file, a URDF, a scenario) names the
//! file, the field and what was expected, so a person can fix the input without
//! reading this crate.

use std::path::PathBuf;

/// Everything that can go wrong in `tma-cell`.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// A file could not be read at all.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A file is not valid TOML, JSON or XML.
    #[error("{file}: not valid {format}: {message}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// `TOML`, `JSON` or `URDF`.
        format: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A required field is absent.
    #[error("{file}: missing field `{field}` (expected {expected})")]
    MissingField {
        /// The file.
        file: PathBuf,
        /// Dotted path of the field, e.g. `arms[0].base_xyz_m`.
        field: String,
        /// What should be there, e.g. `3 numbers, metres`.
        expected: String,
    },
    /// A field is present but has the wrong type, size or value.
    #[error("{file}: field `{field}`: expected {expected}, found {found}")]
    InvalidField {
        /// The file.
        file: PathBuf,
        /// Dotted path of the field.
        field: String,
        /// What should be there.
        expected: String,
        /// What is there.
        found: String,
    },
    /// A key the reader does not know. When its stem matches a known key with
    /// another unit suffix (`margin_mm` for `margin_m`), `expected` names that key.
    #[error("{file}: unknown field `{field}` (expected {expected})")]
    UnknownField {
        /// The file.
        file: PathBuf,
        /// Dotted path of the unknown field.
        field: String,
        /// The key(s) accepted at that place.
        expected: String,
    },
    /// A joint named in the input does not exist in the arm model, or a joint
    /// the model needs is missing from the URDF.
    #[error("{file}: unknown joint `{joint}` in `{field}` (expected one of {expected})")]
    UnknownJoint {
        /// The file.
        file: PathBuf,
        /// Where the name appeared.
        field: String,
        /// The name.
        joint: String,
        /// The joints that exist.
        expected: String,
    },
    /// An arm name (`left`, `right`) that the cell does not have.
    #[error("unknown arm `{name}` (the cell has {expected})")]
    UnknownArm {
        /// The name asked for.
        name: String,
        /// The arms that exist.
        expected: String,
    },
    /// A joint value outside its limits.
    #[error("joint `{joint}` = {value:.6} rad is outside [{min:.6}, {max:.6}]")]
    OutOfLimit {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// A task (scenario) with problems: every one found, each naming the
    /// piece(s) and the field, from [`crate::scenario::Scenario::check`].
    /// Nothing is planned or moved for such a task.
    #[error("{file}: invalid task, {} (nothing was planned or moved):{}", count(.problems), list(.problems))]
    InvalidTask {
        /// The scenario file (or `<generated>`, or the bus request).
        file: PathBuf,
        /// Every problem, in the order [`crate::scenario::Scenario::check`] found them.
        problems: Vec<TaskProblem>,
    },
    /// A scenario that cannot be made or used (more random pieces than the
    /// cell file has places for, a round without its pieces, ...).
    #[error("{file}: {message}")]
    InvalidScenario {
        /// The scenario file (or `<generated>`).
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A trajectory that breaks its invariants (times not increasing, sizes differ, NaN).
    #[error("invalid trajectory: {message}")]
    InvalidTrajectory {
        /// What is wrong.
        message: String,
    },
    /// The random generator could not place the pieces.
    #[error("cannot place {count} pieces in the pick area after {attempts} attempts")]
    GeneratorExhausted {
        /// Pieces asked for.
        count: usize,
        /// Attempts made.
        attempts: usize,
    },
}

/// What kind of problem a [`TaskProblem`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProblemKind {
    /// The task has no pieces.
    NoPieces,
    /// A piece id is empty.
    EmptyId,
    /// Two pieces share an id.
    DuplicateId,
    /// A coordinate is NaN or infinite.
    NotFinite,
    /// A coordinate is beyond ±[`crate::scenario::MAX_COORDINATE_M`].
    OutOfRange,
    /// A piece's footprint at a pose is not wholly on the table top.
    OffTable,
    /// Two pieces overlap where they lie (pick poses).
    OverlapAtPick,
    /// Two pieces overlap where they go (place poses).
    OverlapAtPlace,
    /// Two pieces have the same place pose.
    SamePlace,
    /// A piece's place overlaps another piece's pick: it may still lie there
    /// (the task planner orders no piece before another).
    PlaceOnPick,
    /// No arm can both pick and place the piece.
    Unreachable,
}

/// One problem of a task: what, which pieces, which field.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskProblem {
    /// The kind (tools may accept some, e.g. BILP accepts `Unreachable`).
    pub kind: ProblemKind,
    /// Ids of the pieces involved, in scenario order.
    pub pieces: Vec<String>,
    /// The field, e.g. `pieces[2].place.x`.
    pub field: String,
    /// What is wrong and what was expected, naming the pieces.
    pub message: String,
}

impl std::fmt::Display for TaskProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

fn count(problems: &[TaskProblem]) -> String {
    match problems.len() {
        1 => "1 problem".into(),
        n => format!("{n} problems"),
    }
}

fn list(problems: &[TaskProblem]) -> String {
    problems.iter().map(|p| format!("\n  * {p}")).collect()
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, CellError>;
