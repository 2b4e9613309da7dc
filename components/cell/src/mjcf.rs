//! Generated MJCF of the cell and one task for MuJoCo 2.2.2.
//!
//! [`generate`] writes, from the cell file and a [`Scenario`], both arms with
//! their 2 × 7 hinge joints (the URDF limits as `range`, `autolimits`),
//! position servos as `<general>` actuators (no `kv`, no `gravcomp`: MuJoCo
//! 2.2.2 has neither; the bridge compensates gravity from `qfrc_bias`), the
//! grippers with their slide fingers and servos, the table, fixtures and
//! exactly the task's pieces: each a free body resting at its pick pose (box
//! size from the cell file), a place marker at its place pose and, per arm ×
//! piece, an inactive weld used to hold it when grasped. Nothing else lies on
//! the table. The sim bridge builds its model with it at start and again for
//! a task with other pieces; nothing reads a committed MJCF (`tma model
//! mjcf` writes one for people and MuJoCo's viewer).
//!
//! Integration is MuJoCo's semi-implicit Euler with sparse constraint
//! Jacobians at [`TIMESTEP_S`] = 5 ms, the `ARM_STATUS` period. Euler treats
//! joint damping implicitly, so each position servo keeps only its stiffness
//! in the actuator (`biasprm="0 -kp 0"`) and its damping is the joint's
//! (0.5 plus the servo's kd): the same PD in continuous time, with the
//! damping no longer limiting the step (see [`ARM_KP`]); 2.5 × fewer steps
//! than at 2 ms. The bridge's servo takes such a joint's damping as the
//! servo's, for its velocity feed-forward. [`MjcfOptions::reference`] writes
//! the model of before (2 ms, damping in the actuators). 2.2's `implicit`
//! integrator would factor a dense nv × nv matrix every step (about half a
//! step), and the dense Jacobians of `jacobian="auto"` (below nv = 60) would
//! multiply out the pieces' table contacts, which touch only their own dofs.
//!
//! # Names ↔ this crate's frames
//! | MJCF | meaning |
//! |---|---|
//! | body `<arm>_link<k>`, k = 0…7 | frame [`FrameId`]`(k)` of arm `<arm>` ([`crate::Arm::fk`]) |
//! | body `<arm>_palm` | [`FrameId::PALM`] (flange) |
//! | site `<arm>_tcp` | [`FrameId::TCP`] |
//! | joint / actuator `<arm>_joint<k>` | joint k (qpos order: left 1…7, left fingers, right 1…7, right fingers, pieces) |
//! | body `<arm>_finger_<f>` (f = a, b, c), joint `<arm>_finger_<f>_joint`, actuator `<arm>_finger_<f>` | gripper fingers, 0 = open |
//! | body / free joint / geom `piece_<id>` | the task's piece `id` (initially resting at its pick pose) |
//! | site `place_<id>` | the place pose of piece `id` (a flat marker on the table) |
//! | equality weld `grasp_<arm>_<id>` | `<arm>_palm` holds `piece_<id>`; inactive at load |
//! | geom `<arm>_<link>` | the collision capsule of that link, as in the planner's model |

use crate::arm_model::{FrameId, DOF, FRAME_LINKS};
use crate::cell::{Arm, Cell};
use crate::error::{CellError, Result};
use crate::frame::Frame;
use crate::scenario::Scenario;
use crate::simple_round::PlanarPose;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use std::fmt::Write;
use std::path::Path;

/// Servo stiffness per arm joint, N·m/rad: stiff enough to track a 0.1-scaled
/// trajectory within a few milliradians with the bridge's gravity compensation.
///
/// Under Euler the stiffness is explicit and the damping ([`ARM_KD`], in the
/// joint) implicit: the linearised servo loop of both arms and grippers at
/// [`TIMESTEP_S`] (full inertia with [`ARMATURE`], random configurations;
/// `sim_bridge/tests/servo_stability.rs`) is stable up to about 30 × these
/// stiffnesses (unstable at 40 ×), dt²·kp/4 < M_jj + dt·d_jj per joint. With
/// the damping explicit (before), dt·kd/2 + dt²·kp/4 < M_jj allowed 2 ms at
/// 1.7 × the gains, and 5 ms not at all (spectral radius 2.1, tested too).
pub const ARM_KP: [f64; DOF] = [2000.0, 2000.0, 1000.0, 1000.0, 500.0, 200.0, 100.0];
/// Servo damping per arm joint, N·m·s/rad (added to the joint's own damping, see
/// [`ARM_KP`]; in `biasprm` with [`MjcfOptions::reference`]).
pub const ARM_KD: [f64; DOF] = [100.0, 100.0, 50.0, 50.0, 25.0, 10.0, 5.0];
/// Finger servo stiffness, N/m, and damping, N·s/m (the damping as the arm's).
pub const FINGER_KP_KD: (f64, f64) = (500.0, 20.0);
/// The joints' own damping, N·m·s/rad or N·s/m.
pub const JOINT_DAMPING: f64 = 0.5;
/// The physics step, s: the period of `ARM_STATUS` (200 Hz), so every step is
/// a status step and `CELL_STATE` (50 Hz) comes every fourth.
pub const TIMESTEP_S: f64 = 0.005;

/// How the model integrates (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MjcfOptions {
    /// `<option timestep>`, s.
    pub timestep_s: f64,
    /// Each position servo's damping in its joint's `damping` (implicit under
    /// Euler) rather than in the actuator's `biasprm` (explicit).
    pub servo_damping_in_joints: bool,
}

impl Default for MjcfOptions {
    /// [`TIMESTEP_S`], servo damping in the joints: the model the sim bridge runs.
    fn default() -> Self {
        MjcfOptions {
            timestep_s: TIMESTEP_S,
            servo_damping_in_joints: true,
        }
    }
}

impl MjcfOptions {
    /// The model before issue #15's speed-up: 2 ms, the servo damping
    /// explicit in the actuators (for side-by-side comparisons).
    pub fn reference() -> Self {
        MjcfOptions {
            timestep_s: 0.002,
            servo_damping_in_joints: false,
        }
    }
}

/// Reflected rotor inertia per arm joint, kg·m² (stabilises the light distal links).
pub const ARMATURE: f64 = 0.1;
/// Mass of one piece, kg.
pub const PIECE_MASS: f64 = 0.1;

/// Formats a number exactly (shortest round-trip form), with values below 1e-15 as 0.
fn num(x: f64) -> String {
    if x.abs() < 1e-15 {
        "0".into()
    } else {
        format!("{x}")
    }
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

fn quat(f: &Frame) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(f.r));
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    format!("{} {} {} {}", num(q.w), num(q.i), num(q.j), num(q.k))
}

fn pose_attrs(f: &Frame) -> String {
    format!("pos=\"{}\" quat=\"{}\"", vec3(&f.p), quat(f))
}

/// The MJCF text of `cell` holding exactly the pieces of `scenario` (see the
/// module doc). Piece ids go into names XML-escaped, so any id is safe; the
/// caller checks the scenario (`Scenario::check`) when it must be sound.
pub fn generate(cell: &Cell, scenario: &Scenario) -> String {
    generate_with(cell, scenario, &MjcfOptions::default())
}

/// [`generate`] integrating as `options` say.
pub fn generate_with(cell: &Cell, scenario: &Scenario, options: &MjcfOptions) -> String {
    let mut x = String::new();
    let c = &cell.config;
    let _ = writeln!(
        x,
        "<!-- Generated by tma_cell::mjcf::generate from {} and {} for a task of {} piece(s).",
        file_name(&c.source),
        file_name(&c.urdf),
        scenario.pieces.len()
    );
    let _ = writeln!(
        x,
        "     Do not edit: `tma model mjcf` writes it again from the cell file and the task. -->"
    );
    x.push_str("<mujoco model=\"tma_cell\">\n");
    x.push_str("  <compiler angle=\"radian\" autolimits=\"true\"/>\n");
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" integrator=\"Euler\" jacobian=\"sparse\" gravity=\"0 0 -9.81\"/>",
        num(options.timestep_s)
    );
    let _ = writeln!(x, "  <default>\n    <joint armature=\"{}\" damping=\"{}\"/>\n    <geom condim=\"3\" friction=\"1 0.005 0.0001\"/>\n  </default>", num(ARMATURE), num(JOINT_DAMPING));
    x.push_str("  <worldbody>\n");
    x.push_str("    <light name=\"top\" pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>\n");
    for (i, b) in std::iter::once(&c.table).chain(&c.fixtures).enumerate() {
        let rgba = if i == 0 {
            "0.55 0.45 0.35 1"
        } else {
            "0.5 0.5 0.5 1"
        };
        let _ = writeln!(
            x,
            "    <geom name=\"{}\" type=\"box\" {} size=\"{}\" rgba=\"{rgba}\"/>",
            b.name,
            pose_attrs(&b.pose),
            vec3(&b.half)
        );
    }
    let top = cell.table_top();
    let half = cell.piece_size() * 0.5;
    for p in &scenario.pieces {
        let f = planar(&p.place, top + 0.0005);
        let _ = writeln!(
            x,
            "    <site name=\"place_{}\" type=\"box\" {} size=\"{} {} 0.0005\" rgba=\"{} 0.4\"/>",
            escape(&p.id),
            pose_attrs(&f),
            num(half.x),
            num(half.y),
            piece_rgb(&p.id)
        );
    }
    for arm in &cell.arms {
        write_arm(&mut x, arm, options.servo_damping_in_joints);
    }
    for p in &scenario.pieces {
        let id = escape(&p.id);
        let f = planar(&p.pick, top + half.z);
        let _ = writeln!(x, "    <body name=\"piece_{id}\" {}>", pose_attrs(&f));
        let _ = writeln!(x, "      <freejoint name=\"piece_{id}\"/>");
        let _ = writeln!(
            x,
            "      <geom name=\"piece_{id}\" type=\"box\" size=\"{}\" mass=\"{}\" rgba=\"{} 1\"/>",
            vec3(&half),
            num(PIECE_MASS),
            piece_rgb(&p.id)
        );
        x.push_str("    </body>\n");
    }
    x.push_str("  </worldbody>\n  <contact>\n");
    for arm in &cell.arms {
        for (a, b) in excluded_pairs(arm) {
            let _ = writeln!(
                x,
                "    <exclude body1=\"{n}_{a}\" body2=\"{n}_{b}\"/>",
                n = arm.name
            );
        }
    }
    x.push_str("  </contact>\n  <actuator>\n");
    // A servo's damping: in its joint (written with the joint) or here.
    let actuator_kd = |kd: f64| {
        if options.servo_damping_in_joints {
            0.0
        } else {
            kd
        }
    };
    for arm in &cell.arms {
        for (k, j) in arm.model.joints.iter().enumerate() {
            let _ = writeln!(
                x,
                "    <general name=\"{n}_{j}\" joint=\"{n}_{j}\" ctrlrange=\"{lo} {hi}\" forcerange=\"{fmin} {fmax}\" gainprm=\"{kp}\" biastype=\"affine\" biasprm=\"0 {mkp} {mkd}\"/>",
                n = arm.name,
                j = j.name,
                lo = num(j.lower),
                hi = num(j.upper),
                fmin = num(-j.effort),
                fmax = num(j.effort),
                kp = num(ARM_KP[k]),
                mkp = num(-ARM_KP[k]),
                mkd = num(-actuator_kd(ARM_KD[k])),
            );
        }
        for f in &arm.model.fingers {
            let (kp, kd) = FINGER_KP_KD;
            let _ = writeln!(
                x,
                "    <general name=\"{n}_{l}\" joint=\"{n}_{j}\" ctrlrange=\"{lo} {hi}\" forcerange=\"{fmin} {fmax}\" gainprm=\"{kp}\" biastype=\"affine\" biasprm=\"0 {mkp} {mkd}\"/>",
                n = arm.name,
                l = f.link,
                j = f.name,
                lo = num(f.lower),
                hi = num(f.upper),
                fmin = num(-f.effort),
                fmax = num(f.effort),
                kp = num(kp),
                mkp = num(-kp),
                mkd = num(-actuator_kd(kd)),
            );
        }
    }
    x.push_str("  </actuator>\n  <equality>\n");
    for arm in &cell.arms {
        for p in &scenario.pieces {
            let _ = writeln!(x, "    <weld name=\"grasp_{a}_{p}\" body1=\"{a}_palm\" body2=\"piece_{p}\" active=\"false\"/>", a = arm.name, p = escape(&p.id));
        }
    }
    x.push_str("  </equality>\n</mujoco>\n");
    x
}

/// Link pairs of one arm that the planner does not check for self-collision
/// although they are not parent and child (they touch at every configuration,
/// e.g. palm and link6): MuJoCo would otherwise fight those contacts forever.
fn excluded_pairs(arm: &Arm) -> Vec<(String, String)> {
    let m = &arm.model;
    let mut out: Vec<(String, String)> = Vec::new();
    for i in 0..m.capsules.len() {
        for j in i + 1..m.capsules.len() {
            let (ci, cj) = (&m.capsules[i], &m.capsules[j]);
            let adjacent = ci.frame.0.abs_diff(cj.frame.0) < 2;
            let same_body = ci.link == cj.link;
            // MuJoCo excludes parent–child bodies itself (fingers are children of
            // the palm), except where the parent is welded to the world: link0
            // has no joint, so link0–link1 must be excluded here.
            let on_base = ci.frame.0 == 0 || cj.frame.0 == 0;
            let parent_child = adjacent
                && !on_base
                && (ci.frame != cj.frame || ci.link == "palm" || cj.link == "palm");
            if same_body || parent_child || arm.self_pairs.contains(&(i, j)) {
                continue;
            }
            let pair = (ci.link.clone(), cj.link.clone());
            if !out.contains(&pair) {
                out.push(pair);
            }
        }
    }
    out
}

/// A piece's frame upright at height `z`, turned by its yaw.
fn planar(p: &PlanarPose, z: f64) -> Frame {
    Frame::from_xyz_rpy([p.x, p.y, z], [0.0, 0.0, p.yaw])
}

/// `text` safe inside a double-quoted XML attribute.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Display colour of a piece id (named colours, grey otherwise).
fn piece_rgb(id: &str) -> &'static str {
    match id {
        "red" => "0.85 0.1 0.1",
        "green" => "0.1 0.7 0.2",
        "blue" => "0.1 0.3 0.85",
        "yellow" => "0.9 0.8 0.1",
        "orange" => "0.95 0.5 0.1",
        "purple" => "0.55 0.2 0.7",
        _ => "0.6 0.6 0.6",
    }
}

/// A joint's `damping` attribute: its own plus the servo's `kd` when the
/// servo's damping is in the joints, nothing (the default) otherwise.
fn joint_damping(kd: f64, in_joints: bool) -> String {
    if in_joints {
        format!(" damping=\"{}\"", num(JOINT_DAMPING + kd))
    } else {
        String::new()
    }
}

fn write_arm(x: &mut String, arm: &Arm, damping_in_joints: bool) {
    let m = &arm.model;
    let n = &arm.name;
    let capsules = |x: &mut String, frame: FrameId, indent: &str| {
        for c in m
            .capsules
            .iter()
            .filter(|c| c.frame == frame && !m.fingers.iter().any(|f| f.link == c.link))
        {
            let _ = writeln!(x, "{indent}<geom name=\"{n}_{}\" type=\"capsule\" fromto=\"{} {}\" size=\"{}\" rgba=\"0.9 0.45 0.1 1\"/>", c.link, vec3(&c.a), vec3(&c.b), num(c.radius));
        }
    };
    let inertial = |x: &mut String, link: &str, indent: &str| {
        if let Some(i) = m.inertials.iter().find(|i| i.link == link) {
            let _ = writeln!(
                x,
                "{indent}<inertial pos=\"{}\" mass=\"{}\" diaginertia=\"{}\"/>",
                vec3(&i.com),
                num(i.mass),
                vec3(&i.diag)
            );
        }
    };
    let _ = writeln!(x, "    <body name=\"{n}_link0\" {}>", pose_attrs(&arm.base));
    inertial(x, "link0", "      ");
    capsules(x, FrameId(0), "      ");
    let mut indent = String::from("      ");
    for (k, j) in m.joints.iter().enumerate() {
        let link = FRAME_LINKS[k + 1];
        let _ = writeln!(
            x,
            "{indent}<body name=\"{n}_{link}\" {}>",
            pose_attrs(&j.origin)
        );
        indent.push_str("  ");
        let _ = writeln!(
            x,
            "{indent}<joint name=\"{n}_{}\" type=\"hinge\" axis=\"0 0 1\" range=\"{} {}\"{}/>",
            j.name,
            num(j.lower),
            num(j.upper),
            joint_damping(ARM_KD[k], damping_in_joints)
        );
        inertial(x, link, &indent);
        capsules(x, FrameId(k + 1), &indent);
    }
    let _ = writeln!(
        x,
        "{indent}<body name=\"{n}_palm\" {}>",
        pose_attrs(&m.flange)
    );
    indent.push_str("  ");
    inertial(x, "palm", &indent);
    capsules(x, FrameId::PALM, &indent);
    let _ = writeln!(
        x,
        "{indent}<site name=\"{n}_tcp\" {} size=\"0.005\"/>",
        pose_attrs(&m.tool)
    );
    for f in &m.fingers {
        let _ = writeln!(
            x,
            "{indent}<body name=\"{n}_{}\" {}>",
            f.link,
            pose_attrs(&f.origin)
        );
        let _ = writeln!(x, "{indent}  <joint name=\"{n}_{}\" type=\"slide\" axis=\"{}\" range=\"{} {}\" armature=\"0.01\"{}/>", f.name, vec3(&f.axis), num(f.lower), num(f.upper), joint_damping(FINGER_KP_KD.1, damping_in_joints));
        inertial(x, &f.link, &format!("{indent}  "));
        let inv = f.origin.inverse();
        for c in m.capsules.iter().filter(|c| c.link == f.link) {
            let _ = writeln!(x, "{indent}  <geom name=\"{n}_{}\" type=\"capsule\" fromto=\"{} {}\" size=\"{}\" rgba=\"0.2 0.2 0.2 1\"/>", c.link, vec3(&inv.point(&c.a)), vec3(&inv.point(&c.b)), num(c.radius));
        }
        let _ = writeln!(x, "{indent}</body>");
    }
    for _ in 0..DOF + 2 {
        indent.truncate(indent.len() - 2);
        let _ = writeln!(x, "{indent}</body>");
    }
}

/// Writes [`generate`]'s output to `path`.
pub fn write(cell: &Cell, scenario: &Scenario, path: &Path) -> Result<()> {
    std::fs::write(path, generate(cell, scenario)).map_err(|source| CellError::Io {
        file: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;
    use crate::scenario::ScenarioPiece;

    fn pose(x: f64, y: f64, yaw: f64) -> PlanarPose {
        PlanarPose { x, y, yaw }
    }

    /// A task of `ids`, picked in a row at y = 0 and placed in a row at y = 0.35.
    fn task(ids: &[&str]) -> Scenario {
        let pieces = ids
            .iter()
            .enumerate()
            .map(|(i, id)| ScenarioPiece {
                id: id.to_string(),
                pick: pose(-0.2 + 0.13 * i as f64, 0.0, 0.1 * i as f64),
                place: pose(-0.2 + 0.13 * i as f64, 0.35, 0.0),
            })
            .collect();
        Scenario { pieces }
    }

    /// The names of `<tag name="…"` elements in `text`, in order.
    fn names(text: &str, tag: &str) -> Vec<String> {
        let open = format!("<{tag} name=\"");
        text.split(&open)
            .skip(1)
            .filter_map(|rest| rest.split('"').next())
            .map(str::to_string)
            .collect()
    }

    #[test]
    fn a_one_and_a_three_piece_task_have_exactly_their_pieces_markers_and_welds() {
        for ids in [&["red"][..], &["p1", "green", "blue"][..]] {
            let text = generate(cell(), &task(ids));
            let want = |prefix: &str| -> Vec<String> {
                ids.iter().map(|id| format!("{prefix}{id}")).collect()
            };
            assert_eq!(names(&text, "freejoint"), want("piece_"), "{ids:?}");
            assert_eq!(
                names(&text, "body")
                    .into_iter()
                    .filter(|n| n.starts_with("piece_"))
                    .collect::<Vec<_>>(),
                want("piece_")
            );
            assert_eq!(names(&text, "site").len(), ids.len() + 2, "places and TCPs");
            assert!(want("place_")
                .iter()
                .all(|s| names(&text, "site").contains(s)));
            assert!(!text.contains("slot_"), "no cell slots in a task's model");
            let mut welds = want("grasp_left_");
            welds.extend(want("grasp_right_"));
            assert_eq!(names(&text, "weld"), welds);
            assert_eq!(text.matches("active=\"false\"").count(), 2 * ids.len());
        }
    }

    #[test]
    fn pieces_rest_at_their_pick_pose_on_the_table_and_colours_go_by_name() {
        let c = cell();
        let s = task(&["red", "p2"]);
        let text = generate(c, &s);
        let z = c.table_top() + 0.5 * c.piece_size().z;
        let body = format!(
            "<body name=\"piece_p2\" {}>",
            pose_attrs(&planar(&s.pieces[1].pick, z))
        );
        assert!(text.contains(&body), "{body} in\n{text}");
        assert!(text.contains("rgba=\"0.85 0.1 0.1 1\""), "red is red");
        assert!(text.contains("rgba=\"0.6 0.6 0.6 1\""), "p2 is grey");
    }

    #[test]
    fn odd_piece_ids_are_escaped() {
        let text = generate(cell(), &task(&["a\"<b>&'"]));
        assert!(text.contains("piece_a&quot;&lt;b&gt;&amp;&apos;"));
        assert!(!text.contains("a\"<b"));
    }

    #[test]
    fn an_edited_cell_file_gives_a_model_with_the_edit() {
        let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let dir = std::env::temp_dir().join(format!("tma-mjcf-edit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let toml = std::fs::read_to_string(models.join("cell.toml")).unwrap_or_default();
        let moved = toml.replacen(
            "base_xyz_m = [-0.7, 0.0, 0.0]",
            "base_xyz_m = [-0.65, 0.0, 0.0]",
            1,
        );
        assert_ne!(
            moved, toml,
            "the left base is at x = -0.7 in models/cell.toml"
        );
        let urdf = cell().config.urdf.clone();
        let copied = std::fs::write(dir.join("cell.toml"), moved)
            .and_then(|()| std::fs::copy(&urdf, dir.join(urdf.file_name().unwrap_or_default())));
        assert!(copied.is_ok(), "{copied:?}");
        let edited = Cell::load(&dir).unwrap_or_else(|e| panic!("edited cell: {e}"));
        let _ = std::fs::remove_dir_all(&dir);
        let s = task(&["red"]);
        let at = |text: &str| {
            text.lines()
                .find(|l| l.contains("<body name=\"left_link0\""))
                .map(str::to_string)
                .unwrap_or_default()
        };
        assert!(at(&generate(cell(), &s)).contains("pos=\"-0.7 0 0\""));
        assert!(
            at(&generate(&edited, &s)).contains("pos=\"-0.65 0 0\""),
            "{}",
            at(&generate(&edited, &s))
        );
    }

    #[test]
    fn the_servo_damping_is_in_the_joints_at_5_ms_and_in_the_actuators_in_the_reference() {
        let s = task(&["red", "green"]);
        let text = generate(cell(), &s);
        assert!(text.contains("<option timestep=\"0.005\" integrator=\"Euler\""));
        let generals: Vec<&str> = text.lines().filter(|l| l.contains("<general ")).collect();
        // 7 joints and 3 fingers per arm, none damping in its actuator.
        assert_eq!(generals.len(), 20);
        assert!(generals.iter().all(|l| l.ends_with(" 0\"/>")));
        // Both arms: joints 1 and 2 (kd 100), 3 and 4 (50); the 3 fingers (20).
        for (d, n) in [("100.5", 4), ("50.5", 4), ("20.5", 6)] {
            assert_eq!(text.matches(&format!(" damping=\"{d}\"")).count(), n, "{d}");
        }
        let before = generate_with(cell(), &s, &MjcfOptions::reference());
        assert!(before.contains("<option timestep=\"0.002\" integrator=\"Euler\""));
        assert_eq!(before.matches(" damping=").count(), 1, "the default's only");
        assert_eq!(before.matches("biasprm=\"0 -2000 -100\"").count(), 4);
        assert_eq!(before.matches("biasprm=\"0 -500 -20\"").count(), 6);
    }

    #[test]
    fn has_fourteen_limited_hinges_and_one_weld_per_arm_and_piece() {
        let s = task(&["red", "green", "blue", "yellow"]);
        let text = generate(cell(), &s);
        assert_eq!(text.matches("type=\"hinge\"").count(), 14);
        // The ±120° joints, narrowed by the cell file's planning margin.
        let m = cell().config.joint_limit_margin_rad;
        let r = 120f64.to_radians() - m;
        assert!(m > 0.0);
        assert_eq!(
            text.matches(&format!(" range=\"{} {}\"", num(-r), num(r)))
                .count(),
            6
        );
        assert_eq!(text.matches("<weld ").count(), 2 * s.pieces.len());
        assert_eq!(text.matches("<freejoint").count(), s.pieces.len());
        assert!(
            !text.contains("gravcomp")
                && !text.contains(" kv=")
                && text.contains("integrator=\"Euler\" jacobian=\"sparse\"")
        );
        // Balanced nesting.
        assert_eq!(
            text.matches("<body ").count(),
            text.matches("</body>").count()
        );
    }
}
