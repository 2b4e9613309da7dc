//! [`Cell`] and [`Arm`]: the loaded cell, the entry point of the crate.

use crate::arm_model::{ArmModel, JointVector};
use crate::config::{BoxObstacle, CellConfig, PickArea, Slot};
use crate::environment::Environment;
use crate::error::{CellError, Result};
use crate::fk::ArmFrames;
use crate::frame::Frame;
use nalgebra::Vector3;
use std::path::Path;
use std::sync::Arc;

/// One arm placed in the cell: the shared [`ArmModel`] plus its base pose and home.
#[derive(Clone, Debug)]
pub struct Arm {
    /// `left` or `right`.
    pub name: String,
    /// Position in [`Cell::arms`].
    pub index: usize,
    /// Base frame in the world.
    pub base: Frame,
    /// Home configuration, rad.
    pub home: JointVector,
    /// The arm + gripper model.
    pub model: Arc<ArmModel>,
    /// Capsule pairs checked for self-collision ([`ArmModel::self_collision_pairs`]).
    pub self_pairs: Arc<Vec<(usize, usize)>>,
}

impl Arm {
    /// World frames of every link, the palm and the TCP at `q`.
    pub fn fk(&self, q: &JointVector) -> ArmFrames {
        self.model.fk(&self.base, q)
    }

    /// World pose of the TCP at `q`.
    pub fn fk_tcp(&self, q: &JointVector) -> Frame {
        self.model.fk_tcp(&self.base, q)
    }
}

/// The whole cell: arms, environment, pieces, pick area, slots and parameters.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The arms, in cell-file order (`left`, `right`).
    pub arms: Vec<Arm>,
    /// Everything the cell file says.
    pub config: CellConfig,
    /// The static obstacles (table and fixtures) as collision shapes.
    pub environment: Environment,
}

impl Cell {
    /// Loads `models_dir/cell.toml` and the URDF it names.
    pub fn load(models_dir: impl AsRef<Path>) -> Result<Cell> {
        let cell = models_dir.as_ref().join("cell.toml");
        let config = CellConfig::load(&cell)?;
        let model = ArmModel::load(&config.urdf)?;
        Self::from_parts(config, model)
    }

    /// Loads a cell file and an explicit URDF (overriding the file's `model.urdf`).
    pub fn from_files(cell_toml: impl AsRef<Path>, urdf: impl AsRef<Path>) -> Result<Cell> {
        let mut config = CellConfig::load(cell_toml.as_ref())?;
        config.urdf = urdf.as_ref().to_path_buf();
        let model = ArmModel::load(&config.urdf)?;
        Self::from_parts(config, model)
    }

    /// Builds a cell from an already parsed file and the URDF's model; the
    /// cell's arms get the model with its position ranges narrowed by the
    /// file's `joint_limit_margin_deg`, so everything planned (and the MJCF's
    /// joint ranges) stays inside what the bridges admit.
    pub fn from_parts(config: CellConfig, model: ArmModel) -> Result<Cell> {
        let model = model.with_position_margin(config.joint_limit_margin_rad)?;
        config.check_against(&model)?;
        let self_pairs = Arc::new(model.self_collision_pairs());
        let model = Arc::new(model);
        let arms = config
            .arms
            .iter()
            .enumerate()
            .map(|(index, p)| Arm {
                name: p.name.clone(),
                index,
                base: p.base,
                home: p.home,
                model: model.clone(),
                self_pairs: self_pairs.clone(),
            })
            .collect();
        let environment = Environment::new(&config);
        Ok(Cell {
            arms,
            config,
            environment,
        })
    }

    /// The arm called `name`.
    pub fn arm(&self, name: &str) -> Result<&Arm> {
        self.arms
            .iter()
            .find(|a| a.name == name)
            .ok_or_else(|| CellError::UnknownArm {
                name: name.into(),
                expected: self
                    .arms
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The shared arm model.
    pub fn model(&self) -> &ArmModel {
        &self.arms[0].model
    }

    /// The place slot of piece `id`, if the cell has one.
    pub fn slot(&self, id: &str) -> Option<&Slot> {
        self.config.slots.iter().find(|s| s.id == id)
    }

    /// The pick area.
    pub fn pick_area(&self) -> &PickArea {
        &self.config.pick_area
    }

    /// The table box.
    pub fn table(&self) -> &BoxObstacle {
        &self.config.table
    }

    /// Height of the table top, m.
    pub fn table_top(&self) -> f64 {
        self.config.table_top()
    }

    /// Piece box size, m.
    pub fn piece_size(&self) -> Vector3<f64> {
        self.config.piece_size
    }

    /// Arm–arm safety margin, m (`safety.margin_m`).
    pub fn margin(&self) -> f64 {
        self.config.margin
    }

    /// World pose of the TCP that grasps a piece lying at `(x, y)` with `yaw`:
    /// the TCP at the piece's centre, its z axis pointing down, its x axis (finger
    /// A) along the piece's yaw.
    pub fn grasp_pose(&self, x: f64, y: f64, yaw: f64) -> Frame {
        let z = self.table_top() + 0.5 * self.config.piece_size.z;
        top_down(x, y, z, yaw)
    }

    /// The grasp pose lifted by the approach height (pre-grasp and retreat).
    pub fn approach_pose(&self, x: f64, y: f64, yaw: f64) -> Frame {
        let mut f = self.grasp_pose(x, y, yaw);
        f.p.z += self.config.approach_height;
        f
    }
}

/// A TCP pose at `(x, y, z)` pointing straight down with the given yaw:
/// `R = Rz(yaw)·Rx(π)`.
pub fn top_down(x: f64, y: f64, z: f64, yaw: f64) -> Frame {
    let r = Frame::rot_z(yaw).r * Frame::from_xyz_rpy([0.0; 3], [std::f64::consts::PI, 0.0, 0.0]).r;
    Frame::new(r, Vector3::new(x, y, z))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::sync::OnceLock;

    /// The committed cell, loaded once per test binary.
    pub(crate) fn cell() -> &'static Cell {
        static CELL: OnceLock<Cell> = OnceLock::new();
        CELL.get_or_init(|| {
            match Cell::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")) {
                Ok(c) => c,
                Err(e) => panic!("committed cell does not load: {e}"),
            }
        })
    }

    /// Distance from `p` to the axis-aligned box of half-extents `h` at the origin.
    fn point_box_distance(p: Vector3<f64>, h: Vector3<f64>) -> f64 {
        p.abs().zip_map(&h, |a, b| (a - b).max(0.0)).norm()
    }

    #[test]
    fn the_palm_clears_the_top_of_a_piece_grasped_at_its_centre() {
        // In MuJoCo a palm reaching into the grasped piece pressed it into the
        // table and pushed released pieces off their slots.
        let c = cell();
        let model = &c.arms[0].model;
        let half = 0.5 * c.piece_size();
        let centre = model.tool.p; // the piece's centre at the TCP, palm frame
        for cap in model.capsules.iter().filter(|k| k.link == "palm") {
            let clearance = (0..=200)
                .map(|i| {
                    let p = cap.a + (cap.b - cap.a) * (i as f64 / 200.0);
                    point_box_distance(p - centre, half)
                })
                .fold(f64::INFINITY, f64::min)
                - cap.radius;
            assert!(
                clearance >= 0.005,
                "palm capsule {:?}–{:?} r {} is {clearance:.4} m from the piece's top",
                cap.a,
                cap.b,
                cap.radius
            );
        }
    }

    #[test]
    fn arms_are_found_by_name_and_face_each_other() {
        let c = cell();
        let (Ok(l), Ok(r)) = (c.arm("left"), c.arm("right")) else {
            panic!("arms missing")
        };
        let gap = (l.base.p - r.base.p).norm();
        assert!((1.3..=1.5).contains(&gap), "bases {gap} m apart");
        assert!(
            l.base.x_axis().dot(&(r.base.p - l.base.p)) > 0.0,
            "left faces right"
        );
        assert!(
            r.base.x_axis().dot(&(l.base.p - r.base.p)) > 0.0,
            "right faces left"
        );
        let e = c
            .arm("middle")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("middle") && e.contains("left"), "{e}");
    }

    #[test]
    fn grasp_pose_points_down_with_the_yaw() {
        let g = cell().grasp_pose(0.1, 0.2, 0.5);
        assert!((g.z_axis() + Vector3::z()).norm() < 1e-12);
        assert!((g.x_axis() - Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0)).norm() < 1e-12);
        assert!((g.p.z - 0.03).abs() < 1e-12);
    }
}
