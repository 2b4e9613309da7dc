//! What the cell reports about an arm: [`ArmStatus`] and [`TrajectoryProgress`].

/// Open or closed, as commanded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GripperCommand {
    /// Fingers open (the start state); nothing is held.
    #[default]
    Open,
    /// Fingers closed; a piece in reach is held by its weld.
    Close,
}

/// How far the current trajectory has run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryProgress {
    /// The id given with the trajectory.
    pub id: i64,
    /// Simulated time at which its first sample is due, s.
    pub start_time: f64,
    /// Time since `start_time`, s (negative before it starts).
    pub elapsed: f64,
    /// Its duration, s.
    pub duration: f64,
    /// `elapsed / duration` clamped to `[0, 1]` (1 for a zero-length trajectory once started).
    pub fraction: f64,
    /// Whether its last sample's time has passed.
    pub finished: bool,
}

/// One arm's measured state.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmStatus {
    /// Simulated time, s.
    pub time: f64,
    /// Measured joint positions, rad.
    pub q: Vec<f64>,
    /// Measured joint velocities, rad/s.
    pub qd: Vec<f64>,
    /// The servo's current setpoint, rad.
    pub q_setpoint: Vec<f64>,
    /// The trajectory being tracked, if any.
    pub trajectory: Option<TrajectoryProgress>,
    /// Last gripper command.
    pub gripper: GripperCommand,
    /// The piece held by this arm's weld, if any.
    pub holding: Option<usize>,
}
