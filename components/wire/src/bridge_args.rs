//! [`BridgeArgs`]: the flags both bridges take, with one set of defaults:
//! the admission limits ([`AdmissionConfig::default`], each may be tightened)
//! and the planner whose heartbeat they watch.

use crate::admission::{AdmissionConfig, DEFAULT_POSITION_MARGIN_DEG};

/// The process whose `TMA_HEARTBEAT` the bridges watch by default.
pub const GMP_NAME: &str = "tma-global-motion-planner";
/// Its silence (wall clock) after which the bridges hold, s.
pub const GMP_TIMEOUT_S: f64 = 1.0;

/// The flags `tma-sim-bridge` and `tma-hw-bridge` share.
#[derive(clap::Args, Clone, Debug, PartialEq)]
pub struct BridgeArgs {
    /// Process whose TMA_HEARTBEAT must keep coming once it was seen (the launch file's name of the GMP)
    #[arg(long, default_value = GMP_NAME)]
    pub gmp_name: String,
    /// Hold (brake every arm) when its heartbeat was missing this long, wall-clock s
    #[arg(long, default_value_t = GMP_TIMEOUT_S)]
    pub gmp_timeout_s: f64,
    /// Refuse trajectories whose first point is farther from the measured position, rad
    #[arg(long, default_value_t = AdmissionConfig::default().start_tolerance_rad)]
    pub start_tolerance_rad: f64,
    /// Refuse trajectories whose start_utime is further before the bridge clock, s
    #[arg(long, default_value_t = AdmissionConfig::default().max_age_s)]
    pub max_trajectory_age_s: f64,
    /// Refuse trajectories whose start_utime is further ahead of the bridge clock, s
    #[arg(long, default_value_t = AdmissionConfig::default().max_ahead_s)]
    pub max_ahead_s: f64,
    /// Refuse trajectories longer than this, s
    #[arg(long, default_value_t = AdmissionConfig::default().max_duration_s)]
    pub max_duration_s: f64,
    /// Refuse trajectories within this of a joint's URDF range ends, deg (drake-iiwa-driver clamps 1° inside)
    #[arg(long, default_value_t = DEFAULT_POSITION_MARGIN_DEG)]
    pub position_margin_deg: f64,
    /// Scale of the URDF velocity limits admitted (≤ 1 for a careful first run)
    #[arg(long, default_value_t = AdmissionConfig::default().velocity_scale)]
    pub velocity_scale: f64,
}

impl BridgeArgs {
    /// The admission settings of the flags (checked by [`crate::Admission::new`]).
    pub fn admission(&self) -> AdmissionConfig {
        AdmissionConfig {
            position_margin_rad: self.position_margin_deg.to_radians(),
            velocity_scale: self.velocity_scale,
            start_tolerance_rad: self.start_tolerance_rad,
            max_age_s: self.max_trajectory_age_s,
            max_ahead_s: self.max_ahead_s,
            max_duration_s: self.max_duration_s,
        }
    }

    /// `--gmp-timeout-s`, or why it is not a positive number of seconds.
    pub fn gmp_timeout_s(&self) -> Result<f64, String> {
        let t = self.gmp_timeout_s;
        if t.is_finite() && t > 0.0 {
            Ok(t)
        } else {
            Err(format!(
                "--gmp-timeout-s {t}: expected a positive number of seconds"
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        b: BridgeArgs,
    }

    #[test]
    fn the_defaults_are_the_admissions() {
        let a = Cli::parse_from(["x"]).b;
        assert_eq!(a.admission(), AdmissionConfig::default());
        assert_eq!(
            (a.gmp_name.as_str(), a.gmp_timeout_s()),
            (GMP_NAME, Ok(GMP_TIMEOUT_S))
        );
        let a = Cli::parse_from(["x", "--velocity-scale", "0.25", "--gmp-timeout-s", "0"]).b;
        assert_eq!(a.admission().velocity_scale, 0.25);
        assert!(a.gmp_timeout_s().is_err());
    }
}
