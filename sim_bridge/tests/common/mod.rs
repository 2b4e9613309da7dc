//! Small MJCF fixtures for the tests, written to exercise what the cell uses.
#![allow(dead_code)]

use tma_sim_bridge::physics::{CellSim, ContactKind};

/// Largest absolute difference of two equally long vectors.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// An arm's home with joint 2 at ±1.2 rad and joint 4 straight, the sign that
/// moves its TCP towards x = 0: the arm leans towards the other one.
pub fn lean_towards_the_middle(arm: &tma_cell::Arm) -> [f64; 7] {
    let lean = |sign: f64| {
        let mut q = arm.home;
        q[1] = sign * 1.2;
        q[3] = 0.0;
        q
    };
    if arm.fk_tcp(&lean(1.0)).p.x.abs() < arm.fk_tcp(&lean(-1.0)).p.x.abs() {
        lean(1.0)
    } else {
        lean(-1.0)
    }
}

/// Steps until the first arm–arm contact or simulated time `until`; the two
/// body names of that contact, sorted.
pub fn first_arm_arm_contact(s: &mut CellSim, until: f64) -> Option<[String; 2]> {
    while s.time() < until {
        s.step().expect("step");
        if let Some(c) = s
            .contacts()
            .into_iter()
            .find(|c| c.kind == ContactKind::ArmArm)
        {
            let mut names = [
                s.body_name(c.body1).to_string(),
                s.body_name(c.body2).to_string(),
            ];
            names.sort();
            return Some(names);
        }
    }
    None
}

/// One 2-link arm with a hand, a free box, and an inactive weld hand–box.
pub const ONE_ARM: &str = r#"
<mujoco model="one_arm">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicit"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="arm_base" pos="0 0 0.5">
      <joint name="j1" type="hinge" axis="0 0 1" range="-3 3" limited="true" damping="0.5"/>
      <geom name="link1_geom" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="link2" pos="0.3 0 0">
        <joint name="j2" type="hinge" axis="0 1 0" range="-2 2" limited="true" damping="0.5"/>
        <geom name="link2_geom" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <body name="hand" pos="0.3 0 0">
          <geom name="hand_geom" type="box" size="0.02 0.02 0.02"/>
        </body>
      </body>
    </body>
    <body name="box" pos="0.6 0 0.3">
      <freejoint name="box_free"/>
      <geom name="box_geom" type="box" size="0.03 0.03 0.03" mass="0.2"/>
    </body>
  </worldbody>
  <actuator>
    <general name="a1" joint="j1"/>
    <general name="a2" joint="j2"/>
  </actuator>
  <equality>
    <weld name="grasp" body1="hand" body2="box" active="false"/>
  </equality>
</mujoco>
"#;

fn arm(prefix: &str, x: f64, yaw: f64) -> String {
    format!(
        r#"
    <body name="{p}_base" pos="{x} 0 0.4" euler="0 0 {yaw}">
      <geom name="{p}_base_geom" type="cylinder" size="0.06 0.03" pos="0 0 0.03"/>
      <body name="{p}_link1" pos="0 0 0.06">
        <joint name="{p}_j1" type="hinge" axis="0 0 1" range="-2.9 2.9" limited="true" damping="0.5" armature="0.01"/>
        <geom name="{p}_link1_geom" type="capsule" fromto="0 0 0.05 0 0 0.3" size="0.04" mass="2"/>
        <body name="{p}_link2" pos="0 0 0.3">
          <joint name="{p}_j2" type="hinge" axis="0 1 0" range="-2 2" limited="true" damping="0.5" armature="0.01"/>
          <geom name="{p}_link2_geom" type="capsule" fromto="0 0 0 0.3 0 0" size="0.035" mass="1.5"/>
          <body name="{p}_link3" pos="0.3 0 0">
            <joint name="{p}_j3" type="hinge" axis="0 1 0" range="-2 2" limited="true" damping="0.3" armature="0.01"/>
            <geom name="{p}_link3_geom" type="capsule" fromto="0 0 0 0.25 0 0" size="0.03" mass="1"/>
            <body name="{p}_hand" pos="0.25 0 0">
              <geom name="{p}_palm" type="box" size="0.02 0.04 0.01" pos="0.02 0 0" mass="0.2"/>
              <site name="{p}_tcp" pos="0.065 0 0" size="0.005"/>
              <body name="{p}_finger_a" pos="0.04 0.03 0">
                <joint name="{p}_fa" type="slide" axis="0 1 0" range="-0.025 0" limited="true"/>
                <geom name="{p}_finger_a_geom" type="box" size="0.02 0.005 0.01" pos="0.02 0 0" mass="0.05"/>
              </body>
              <body name="{p}_finger_b" pos="0.04 -0.03 0">
                <joint name="{p}_fb" type="slide" axis="0 -1 0" range="-0.025 0" limited="true"/>
                <geom name="{p}_finger_b_geom" type="box" size="0.02 0.005 0.01" pos="0.02 0 0" mass="0.05"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>"#,
        p = prefix
    )
}

fn arm_actuators(p: &str) -> String {
    format!(
        r#"
    <general name="{p}_a1" joint="{p}_j1" ctrllimited="true" ctrlrange="-150 150"/>
    <general name="{p}_a2" joint="{p}_j2" ctrllimited="true" ctrlrange="-150 150"/>
    <general name="{p}_a3" joint="{p}_j3" ctrllimited="true" ctrlrange="-80 80"/>
    <position name="{p}_grip_a" joint="{p}_fa" kp="200" ctrllimited="true" ctrlrange="-0.025 0"/>
    <position name="{p}_grip_b" joint="{p}_fb" kp="200" ctrllimited="true" ctrlrange="-0.025 0"/>"#
    )
}

/// Two 3-link arms facing each other across a table, grippers with two
/// slide fingers, two free pieces, and inactive welds hand–piece for each pair.
pub fn two_arms() -> String {
    format!(
        r#"
<mujoco model="two_arms">
  <compiler angle="radian"/>
  <option timestep="0.002" integrator="implicit"/>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1"/>
    <body name="table" pos="0 0 0.2">
      <geom name="table_top" type="box" size="0.8 0.5 0.2"/>
    </body>
    {left}
    {right}
    <body name="piece_red" pos="0.1 0.2 0.43">
      <freejoint name="piece_red_free"/>
      <geom name="piece_red_geom" type="box" size="0.025 0.025 0.025" mass="0.1"/>
    </body>
    <body name="piece_blue" pos="-0.1 -0.2 0.43">
      <freejoint name="piece_blue_free"/>
      <geom name="piece_blue_geom" type="box" size="0.025 0.025 0.025" mass="0.1"/>
    </body>
  </worldbody>
  <actuator>{la}{ra}
  </actuator>
  <equality>
    <weld name="grasp_left_red" body1="left_hand" body2="piece_red" active="false"/>
    <weld name="grasp_left_blue" body1="left_hand" body2="piece_blue" active="false"/>
    <weld name="grasp_right_red" body1="right_hand" body2="piece_red" active="false"/>
    <weld name="grasp_right_blue" body1="right_hand" body2="piece_blue" active="false"/>
  </equality>
</mujoco>
"#,
        left = arm("left", -0.6, 0.0),
        right = arm("right", 0.6, std::f64::consts::PI),
        la = arm_actuators("left"),
        ra = arm_actuators("right"),
    )
}

/// [`two_arms`] with the arm joints on position servos (`<general>` with an
/// affine bias, as `tma-cell` generates) instead of torque motors.
pub fn two_arms_position_servos() -> String {
    let mut xml = two_arms();
    for p in ["left", "right"] {
        for (j, kp) in [("1", 800.0), ("2", 800.0), ("3", 300.0)] {
            let range = if j == "1" { "-2.9 2.9" } else { "-2 2" };
            let from = format!(
                r#"<general name="{p}_a{j}" joint="{p}_j{j}" ctrllimited="true" ctrlrange="{}"/>"#,
                if j == "3" { "-80 80" } else { "-150 150" }
            );
            let to = format!(
                r#"<general name="{p}_a{j}" joint="{p}_j{j}" ctrllimited="true" ctrlrange="{range}" gainprm="{kp}" biastype="affine" biasprm="0 -{kp} -{kv}"/>"#,
                kv = kp / 20.0
            );
            assert!(xml.contains(&from), "fixture changed: {from}");
            xml = xml.replace(&from, &to);
        }
    }
    xml
}

/// The workspace's `models/` (the cell file and the URDF).
pub fn models() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// The cell of `models/cell.toml`.
pub fn cell() -> tma_cell::Cell {
    tma_cell::Cell::load(models()).expect("models/cell.toml")
}

/// A task of the cell file's slots, each piece lying on its own slot (picked
/// and placed there): the four pieces of the paper's cell where a model of
/// the slots would have them.
pub fn slots_task(cell: &tma_cell::Cell) -> tma_cell::scenario::Scenario {
    use tma_cell::simple_round::PlanarPose;
    let pieces = cell
        .config
        .slots
        .iter()
        .map(|s| {
            let at = PlanarPose {
                x: s.x,
                y: s.y,
                yaw: s.yaw,
            };
            tma_cell::scenario::ScenarioPiece {
                id: s.id.clone(),
                pick: at,
                place: at,
            }
        })
        .collect();
    tma_cell::scenario::Scenario { pieces }
}

/// The MJCF the bridge generates for `task` in `cell`, loaded with `options`
/// (the arms at the model's zero configuration).
pub fn generated(
    cell: &tma_cell::Cell,
    task: &tma_cell::scenario::Scenario,
    options: tma_sim_bridge::physics::SimOptions,
) -> CellSim {
    let specs = [
        tma_sim_bridge::physics::ArmSpec::standard("left"),
        tma_sim_bridge::physics::ArmSpec::standard("right"),
    ];
    let model = tma_sim_bridge::bridge::setup::model(cell, task).expect("the generated MJCF loads");
    CellSim::new(model, &specs, options).expect("the generated cell")
}
