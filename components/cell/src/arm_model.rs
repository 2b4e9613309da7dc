//! [`ArmModel`]: one iiwa with its gripper, read from a URDF with `urdf-rs`.
//!
//! The model is the arm in its own base frame: seven revolute joints `joint1` …
//! `joint7` (each turning about the z axis of its child link), the fixed flange
//! joint to the gripper's `palm`, three prismatic finger joints and the fixed
//! `tcp_joint`. Collision geometry is one capsule per `<collision>` element,
//! attached to a [frame index](FrameId). Fingers are modelled at their open
//! position (joint value 0): the conservative envelope for planning.

use crate::error::{CellError, Result};
use crate::frame::Frame;
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// Number of arm joints.
pub const DOF: usize = 7;

/// Joint angles of one arm, radians, `joint1` first.
pub type JointVector = [f64; DOF];

/// Index of a frame computed by forward kinematics.
///
/// `0` is `link0` (the base), `k` in `1..=7` is `link k` (the frame at the origin
/// of joint k, turning with it), [`FrameId::PALM`] is the flange / gripper palm,
/// [`FrameId::TCP`] the tool centre point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

impl FrameId {
    /// The flange, which is also the gripper palm's frame.
    pub const PALM: FrameId = FrameId(8);
    /// The tool centre point.
    pub const TCP: FrameId = FrameId(9);
    /// Number of frames FK computes.
    pub const COUNT: usize = 10;

    /// The URDF link name of this frame.
    pub fn link_name(self) -> &'static str {
        FRAME_LINKS[self.0]
    }
}

/// URDF link names, indexed by [`FrameId`].
pub const FRAME_LINKS: [&str; FrameId::COUNT] = [
    "link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "palm", "tcp",
];

/// Joint names the model requires, in chain order.
pub const JOINT_NAMES: [&str; DOF] = [
    "joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7",
];

/// Finger links and their joints, as the gripper is modelled.
pub const FINGERS: [(&str, &str); 3] = [
    ("finger_a", "finger_a_joint"),
    ("finger_b", "finger_b_joint"),
    ("finger_c", "finger_c_joint"),
];

/// One revolute arm joint.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF name (`joint1` … `joint7`).
    pub name: String,
    /// Fixed transform from the parent link frame to this joint's frame at angle 0.
    pub origin: Frame,
    /// Lower position limit, rad.
    pub lower: f64,
    /// Upper position limit, rad.
    pub upper: f64,
    /// Velocity limit, rad/s.
    pub velocity: f64,
    /// Acceleration limit, rad/s² (URDF 1.2 `acceleration` attribute).
    pub acceleration: f64,
    /// Effort limit, N·m.
    pub effort: f64,
}

/// One prismatic finger joint of the gripper.
#[derive(Clone, Debug)]
pub struct FingerJoint {
    /// URDF joint name.
    pub name: String,
    /// URDF child link name.
    pub link: String,
    /// Transform from the palm frame to the finger frame at value 0 (open).
    pub origin: Frame,
    /// Unit axis of motion in the palm frame (closing direction).
    pub axis: Vector3<f64>,
    /// Travel limits, m.
    pub lower: f64,
    /// Upper travel limit, m.
    pub upper: f64,
    /// Effort limit, N.
    pub effort: f64,
}

/// A capsule attached to a frame: the segment `a`–`b` (in that frame), inflated by `radius`.
#[derive(Clone, Debug)]
pub struct LinkCapsule {
    /// URDF link the capsule belongs to (`link3`, `palm`, `finger_a`, …).
    pub link: String,
    /// Frame it moves with. Fingers ride on [`FrameId::PALM`].
    pub frame: FrameId,
    /// One end of the segment, in the frame, m.
    pub a: Vector3<f64>,
    /// Other end, m.
    pub b: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

/// Mass properties of a link (for the MJCF), in the link frame.
#[derive(Clone, Debug)]
pub struct Inertial {
    /// URDF link name.
    pub link: String,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Diagonal of the inertia tensor about the centre of mass, kg·m².
    pub diag: Vector3<f64>,
}

/// The arm + gripper model, in the arm's base frame.
#[derive(Clone, Debug)]
pub struct ArmModel {
    /// The URDF file it came from.
    pub source: PathBuf,
    /// The seven arm joints.
    pub joints: [Joint; DOF],
    /// Flange (link7 → palm) transform.
    pub flange: Frame,
    /// Palm → TCP transform.
    pub tool: Frame,
    /// Gripper finger joints.
    pub fingers: Vec<FingerJoint>,
    /// Collision capsules, in [`FrameId`] order of attachment.
    pub capsules: Vec<LinkCapsule>,
    /// Mass properties per link that has them.
    pub inertials: Vec<Inertial>,
}

impl ArmModel {
    /// Reads and checks a URDF file.
    pub fn load(path: &Path) -> Result<ArmModel> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses URDF text; `path` is used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<ArmModel> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| CellError::Syntax {
            file: path.to_path_buf(),
            format: "URDF",
            message: e.to_string(),
        })?;
        let file = || path.to_path_buf();
        let known: Vec<&str> = JOINT_NAMES
            .iter()
            .copied()
            .chain(["flange_joint", "tcp_joint"])
            .chain(FINGERS.iter().map(|f| f.1))
            .collect();
        for j in &robot.joints {
            if !known.contains(&j.name.as_str()) {
                return Err(CellError::UnknownJoint {
                    file: file(),
                    field: "robot.joint".into(),
                    joint: j.name.clone(),
                    expected: known.join(", "),
                });
            }
        }
        let find =
            |name: &str| {
                robot.joints.iter().find(|j| j.name == name).ok_or_else(|| {
                    CellError::MissingField {
                        file: file(),
                        field: format!("joint `{name}`"),
                        expected: "a joint of that name".into(),
                    }
                })
            };
        let check_link = |j: &urdf_rs::Joint, parent: &str, child: &str| -> Result<()> {
            if j.parent.link != parent || j.child.link != child {
                return Err(CellError::InvalidField {
                    file: file(),
                    field: format!("joint `{}` parent/child", j.name),
                    expected: format!("{parent} → {child}"),
                    found: format!("{} → {}", j.parent.link, j.child.link),
                });
            }
            Ok(())
        };
        let origin = |j: &urdf_rs::Joint| Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
        let mut joints = Vec::with_capacity(DOF);
        for (k, name) in JOINT_NAMES.iter().enumerate() {
            let j = find(name)?;
            check_link(j, FRAME_LINKS[k], FRAME_LINKS[k + 1])?;
            if !matches!(j.joint_type, urdf_rs::JointType::Revolute) {
                return Err(CellError::InvalidField {
                    file: file(),
                    field: format!("joint `{name}` type"),
                    expected: "revolute".into(),
                    found: format!("{:?}", j.joint_type),
                });
            }
            let axis = Vector3::from(j.axis.xyz.0);
            if (axis - Vector3::z()).norm() > 1e-12 {
                return Err(CellError::InvalidField {
                    file: file(),
                    field: format!("joint `{name}` axis"),
                    expected: "0 0 1 (every arm joint turns about its child link's z)".into(),
                    found: format!("{} {} {}", axis.x, axis.y, axis.z),
                });
            }
            let l = &j.limit;
            let bad = |what: &str, v: f64| CellError::InvalidField {
                file: file(),
                field: format!("joint `{name}` limit {what}"),
                expected: "a finite value, lower < upper, positive velocity/acceleration".into(),
                found: v.to_string(),
            };
            if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
                return Err(bad("lower/upper", l.lower));
            }
            if !(l.velocity.is_finite() && l.velocity > 0.0) {
                return Err(bad("velocity (rad/s)", l.velocity));
            }
            if !(l.acceleration.is_finite() && l.acceleration > 0.0) {
                return Err(bad("acceleration (rad/s^2)", l.acceleration));
            }
            joints.push(Joint {
                name: name.to_string(),
                origin: origin(j),
                lower: l.lower,
                upper: l.upper,
                velocity: l.velocity,
                acceleration: l.acceleration,
                effort: l.effort,
            });
        }
        let flange_j = find("flange_joint")?;
        check_link(flange_j, "link7", "palm")?;
        let tcp_j = find("tcp_joint")?;
        check_link(tcp_j, "palm", "tcp")?;
        let mut fingers = Vec::new();
        for (link, jname) in FINGERS {
            let j = find(jname)?;
            check_link(j, "palm", link)?;
            fingers.push(FingerJoint {
                name: jname.into(),
                link: link.into(),
                origin: origin(j),
                axis: Vector3::from(j.axis.xyz.0).normalize(),
                lower: j.limit.lower,
                upper: j.limit.upper,
                effort: j.limit.effort,
            });
        }
        let mut capsules = Vec::new();
        let mut inertials = Vec::new();
        for link in &robot.links {
            let (frame, pre) = if let Some(i) = FRAME_LINKS.iter().position(|n| *n == link.name) {
                (FrameId(i), Frame::IDENTITY)
            } else if let Some(f) = fingers.iter().find(|f| f.link == link.name) {
                (FrameId::PALM, f.origin)
            } else {
                return Err(CellError::InvalidField {
                    file: file(),
                    field: format!("link `{}`", link.name),
                    expected: format!("one of {}, finger_a/b/c", FRAME_LINKS.join(", ")),
                    found: link.name.clone(),
                });
            };
            for c in &link.collision {
                let local = pre.compose(&Frame::from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0));
                let (half, radius) = match c.geometry {
                    urdf_rs::Geometry::Capsule { radius, length } => (0.5 * length, radius),
                    urdf_rs::Geometry::Sphere { radius } => (0.0, radius),
                    _ => {
                        return Err(CellError::InvalidField {
                            file: file(),
                            field: format!("link `{}` collision geometry", link.name),
                            expected: "capsule or sphere".into(),
                            found: format!("{:?}", c.geometry),
                        })
                    }
                };
                let axis = local.z_axis() * half;
                capsules.push(LinkCapsule {
                    link: link.name.clone(),
                    frame,
                    a: local.p - axis,
                    b: local.p + axis,
                    radius,
                });
            }
            let inertia = &link.inertial;
            if inertia.mass.value > 0.0 {
                inertials.push(Inertial {
                    link: link.name.clone(),
                    mass: inertia.mass.value,
                    com: Vector3::from(inertia.origin.xyz.0),
                    diag: Vector3::new(
                        inertia.inertia.ixx,
                        inertia.inertia.iyy,
                        inertia.inertia.izz,
                    ),
                });
            }
        }
        capsules.sort_by_key(|c| c.frame);
        let joints: [Joint; DOF] = joints.try_into().map_err(|_| CellError::MissingField {
            file: file(),
            field: "joints".into(),
            expected: "seven arm joints".into(),
        })?;
        let model = ArmModel {
            source: path.to_path_buf(),
            joints,
            flange: origin(flange_j),
            tool: origin(tcp_j),
            fingers,
            capsules,
            inertials,
        };
        model.check_structure()?;
        Ok(model)
    }

    /// Checks the joint-frame convention that the analytic IK relies on (shoulder
    /// and wrist axes intersecting, the drake/iiwa_description rotations), so a
    /// different URDF fails here, loudly, rather than in IK.
    fn check_structure(&self) -> Result<()> {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let pi = std::f64::consts::PI;
        let expected: [([f64; 3], [bool; 3]); DOF] = [
            ([0.0, 0.0, 0.0], [true, true, false]),
            ([half_pi, 0.0, pi], [true, true, false]),
            ([half_pi, 0.0, pi], [true, false, true]),
            ([half_pi, 0.0, 0.0], [true, true, false]),
            ([-half_pi, pi, 0.0], [true, false, true]),
            ([half_pi, 0.0, 0.0], [true, true, false]),
            ([-half_pi, pi, 0.0], [true, false, true]),
        ];
        for (j, (rpy, zero)) in self.joints.iter().zip(expected) {
            let r = Frame::from_xyz_rpy([0.0; 3], rpy).r;
            let off = j.origin.p;
            let ok_rot = (j.origin.r - r).abs().max() < 1e-9;
            let ok_pos = (0..3).all(|i| !zero[i] || off[i].abs() < 1e-12);
            if !ok_rot || !ok_pos {
                return Err(CellError::InvalidField {
                    file: self.source.clone(),
                    field: format!("joint `{}` origin", j.name),
                    expected: format!(
                        "rpy {:.4} {:.4} {:.4} with the offset along the link axis (iiwa convention)",
                        rpy[0], rpy[1], rpy[2]
                    ),
                    found: format!("xyz {:?}", off.as_slice()),
                });
            }
        }
        if self.flange.p.xy().norm() > 1e-12
            || (self.flange.r - Matrix3::identity()).abs().max() > 1e-12
        {
            return Err(CellError::InvalidField {
                file: self.source.clone(),
                field: "joint `flange_joint` origin".into(),
                expected: "a pure offset along link7's z".into(),
                found: format!("xyz {:?}", self.flange.p.as_slice()),
            });
        }
        Ok(())
    }

    /// Index of a joint by URDF name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Checks `q` against the position limits.
    pub fn check_limits(&self, q: &JointVector) -> Result<()> {
        for (j, &v) in self.joints.iter().zip(q) {
            if !(j.lower..=j.upper).contains(&v) {
                return Err(CellError::OutOfLimit {
                    joint: j.name.clone(),
                    value: v,
                    min: j.lower,
                    max: j.upper,
                });
            }
        }
        Ok(())
    }

    /// Whether `q` is within the position limits.
    pub fn within_limits(&self, q: &JointVector) -> bool {
        self.joints
            .iter()
            .zip(q)
            .all(|(j, v)| (j.lower..=j.upper).contains(v))
    }

    /// The same model with every joint's position range narrowed by `margin`
    /// rad at both ends (what the planners use: they plan inside the range the
    /// bridges admit). Errors when a range would close.
    pub fn with_position_margin(mut self, margin: f64) -> Result<ArmModel> {
        for j in &mut self.joints {
            let (lower, upper) = (j.lower + margin, j.upper - margin);
            if !(margin >= 0.0 && lower < upper) {
                return Err(CellError::OutOfLimit {
                    joint: j.name.clone(),
                    value: margin,
                    min: 0.0,
                    max: 0.5 * (j.upper - j.lower),
                });
            }
            (j.lower, j.upper) = (lower, upper);
        }
        Ok(self)
    }

    /// Velocity limits, rad/s.
    pub fn velocity_limits(&self) -> JointVector {
        std::array::from_fn(|k| self.joints[k].velocity)
    }

    /// Acceleration limits, rad/s².
    pub fn acceleration_limits(&self) -> JointVector {
        std::array::from_fn(|k| self.joints[k].acceleration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn urdf_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/iiwa14.urdf")
    }

    fn urdf_text() -> String {
        std::fs::read_to_string(urdf_path()).unwrap_or_default()
    }

    #[test]
    fn loads_the_iiwa_with_its_published_numbers() {
        let m = ArmModel::load(&urdf_path()).map_err(|e| e.to_string());
        let m = m.as_ref().map_err(String::as_str);
        assert!(m.is_ok(), "{m:?}");
        let Ok(m) = m else { return };
        let deg = |r: f64| r.to_degrees();
        let limits: Vec<f64> = m.joints.iter().map(|j| deg(j.upper).round()).collect();
        assert_eq!(limits, [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]);
        let speeds: Vec<f64> = m.joints.iter().map(|j| deg(j.velocity).round()).collect();
        assert_eq!(speeds, [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0]);
        let d1 = m.joints[0].origin.p.z + m.joints[1].origin.p.z;
        let d3 = m.joints[2].origin.p.y + m.joints[3].origin.p.z;
        let d5 = m.joints[4].origin.p.y + m.joints[5].origin.p.z;
        let d7 = m.joints[6].origin.p.y + m.flange.p.z;
        for (got, want) in [(d1, 0.36), (d3, 0.42), (d5, 0.40), (d7, 0.126)] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!(m.capsules.len(), 12, "8 links + palm + 3 fingers");
        assert!(m.capsules.iter().all(|c| c.radius >= 0.018));
    }

    #[test]
    fn unknown_joint_is_named() {
        let text = urdf_text().replace("name=\"joint5\"", "name=\"joint_five\"");
        let err = ArmModel::parse(&text, Path::new("bad.urdf"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.contains("bad.urdf") && err.contains("joint_five") && err.contains("joint5"),
            "{err}"
        );
    }

    #[test]
    fn missing_acceleration_is_reported() {
        let text = urdf_text().replace(
            "velocity=\"1.3089969389957472\" acceleration=\"10\"",
            "velocity=\"1.3089969389957472\"",
        );
        let err = ArmModel::parse(&text, Path::new("x.urdf"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.contains("joint4") && err.contains("acceleration"),
            "{err}"
        );
    }

    #[test]
    fn urdf_without_a_velocity_limit_names_file_and_field() {
        let text = urdf_text().replacen(" velocity=\"1.4835298641951802\"", "", 1);
        let err = ArmModel::parse(&text, Path::new("nov.urdf"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.contains("nov.urdf") && err.contains("velocity"),
            "{err}"
        );
    }

    #[test]
    fn wrong_axis_is_reported() {
        let text = urdf_text().replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 1 0\"/>", 1);
        let err = ArmModel::parse(&text, Path::new("x.urdf"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.contains("joint1 axis") || err.contains("`joint1` axis"),
            "{err}"
        );
    }
}
