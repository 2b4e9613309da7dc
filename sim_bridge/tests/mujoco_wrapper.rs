//! The safe MuJoCo layer against small hand-written models.

mod common;

use std::sync::Arc;

use tma_sim_bridge::mujoco::{Data, MjError, Model, ObjType};

fn one_arm() -> Model {
    match Model::from_xml_str(common::ONE_ARM) {
        Ok(m) => m,
        Err(e) => panic!("fixture does not load: {e}"),
    }
}

#[test]
fn loads_from_string_with_sizes_and_names() {
    let m = one_arm();
    assert_eq!(m.nq(), 2 + 7);
    assert_eq!(m.nv(), 2 + 6);
    assert_eq!(m.nu(), 2);
    assert_eq!(m.neq(), 1);
    assert_eq!(m.nbody(), 5);
    let hand = m.name_to_id(ObjType::Body, "hand").expect("hand");
    assert_eq!(m.id_to_name(ObjType::Body, hand), Some("hand"));
    assert_eq!(m.name_to_id(ObjType::Joint, "j2"), Some(1));
    assert_eq!(m.name_to_id(ObjType::Actuator, "a2"), Some(1));
    assert_eq!(m.name_to_id(ObjType::Equality, "grasp"), Some(0));
    assert!(m.name_to_id(ObjType::Geom, "box_geom").is_some());
    assert_eq!(m.name_to_id(ObjType::Body, "nope"), None);
    assert!(matches!(
        m.require(ObjType::Joint, "nope"),
        Err(MjError::MissingName { .. })
    ));
    assert_eq!(m.jnt_range()[2..4], [-2.0, 2.0]);
    assert!(!m.is_eq_active(0));
}

#[test]
fn bad_xml_reports_the_loaders_text() {
    let err = Model::from_xml_str(
        "<mujoco><worldbody><body><geom type=\"sphere\"/></body></worldbdy></mujoco>",
    )
    .expect_err("malformed XML must not load");
    match err {
        MjError::Load {
            source_name,
            message,
        } => {
            assert_eq!(source_name, "<string>");
            assert!(!message.is_empty());
        }
        other => panic!("unexpected {other:?}"),
    }
    let err = Model::from_xml_str(r#"<mujoco><worldbody><geom type="box"/></worldbody></mujoco>"#)
        .expect_err("a box without size must not compile");
    assert!(matches!(err, MjError::Load { .. }), "{err:?}");
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let err = Model::from_xml_file("/nonexistent/cell.xml").expect_err("no such file");
    match err {
        MjError::Load { source_name, .. } => assert!(source_name.contains("/nonexistent/cell.xml")),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn loads_from_file() {
    let dir = std::env::temp_dir().join(format!("tma_sim_wrapper_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("one_arm.xml");
    std::fs::write(&path, common::ONE_ARM).expect("write");
    let m = Model::from_xml_file(&path).expect("loads");
    assert_eq!(m.nu(), 2);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn box_falls_and_settles_on_the_floor_with_contacts() {
    let m = one_arm();
    let mut d = Data::new(&m).expect("data");
    let b = m.name_to_id(ObjType::Body, "box").expect("box");
    let floor = m.name_to_id(ObjType::Geom, "floor").expect("floor");
    let boxg = m.name_to_id(ObjType::Geom, "box_geom").expect("box geom");
    for _ in 0..1500 {
        m.step(&mut d).expect("step");
    }
    assert!((d.time() - 3.0).abs() < 1e-9);
    let z = d.xpos(b).expect("xpos")[2];
    assert!(
        (z - 0.03).abs() < 2e-3,
        "box rests at half its height, z = {z}"
    );
    let touching: Vec<_> = d
        .contacts()
        .filter(|c| (c.geom1 == floor && c.geom2 == boxg) || (c.geom1 == boxg && c.geom2 == floor))
        .collect();
    assert!(
        touching.len() >= 3,
        "a resting box has several floor contacts, got {}",
        touching.len()
    );
    assert!(d.xpos(99).is_err());
}

#[test]
fn weld_activated_in_place_holds_without_snap_and_plain_activation_snaps() {
    let run = |rewrite: bool| -> (f64, f64) {
        let mut m = one_arm();
        let mut d = Data::new(&m).expect("data");
        let hand = m.name_to_id(ObjType::Body, "hand").expect("hand");
        let b = m.name_to_id(ObjType::Body, "box").expect("box");
        // Let the box land, with the arm turned away from its reference pose.
        d.qpos_mut()[0] = 1.0;
        for _ in 0..500 {
            m.step(&mut d).expect("step");
        }
        m.kinematics(&mut d).expect("kinematics");
        let before = d.xpos(b).expect("xpos");
        if rewrite {
            m.activate_weld_in_place(&mut d, 0).expect("weld");
        } else {
            m.set_eq_active(0, true).expect("weld");
        }
        assert!(m.is_eq_active(0));
        let rel0 = m.weld_relpose_now(&d, 0).expect("relpose");
        for _ in 0..50 {
            m.step(&mut d).expect("step");
        }
        m.kinematics(&mut d).expect("kinematics");
        let after = d.xpos(b).expect("xpos");
        let jump = (0..3)
            .map(|i| (after[i] - before[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let rel = m.weld_relpose_now(&d, 0).expect("relpose");
        let drift = (0..3)
            .map(|i| (rel[i] - rel0[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let _ = hand;
        (jump, drift)
    };
    let (jump, drift) = run(true);
    // The arm is unpowered and sags a little with the box on it; 0.1 s is too short for much.
    assert!(jump < 0.03, "box moved {jump} m on activation");
    assert!(drift < 2e-3, "relative pose drifted {drift} m while welded");
    let (jump_plain, _) = run(false);
    assert!(
        jump_plain > 0.1,
        "without the rewrite the box snaps ({jump_plain} m)"
    );
}

#[test]
fn data_refuses_another_models_and_errors_poison_until_reset() {
    let m = one_arm();
    let other = Model::from_xml_str(r#"<mujoco><worldbody><body><freejoint/><geom type="sphere" size="0.1"/></body></worldbody></mujoco>"#)
        .expect("tiny model");
    let mut d = Data::new(&m).expect("data");
    assert_eq!(other.step(&mut d), Err(MjError::ModelMismatch));
    let copy = m.try_clone().expect("copy");
    copy.step(&mut d).expect("a copy shares the layout");

    // Boxes that land in a pile need far more than a 1000-value stack: MuJoCo raises
    // "Stack overflow" (mju_error), which must come back as Err, not exit the process.
    let boxes: String = (0..8)
        .map(|i| format!(r#"<body pos="0.{i} 0 {z}"><freejoint/><geom type="box" size="0.05 0.05 0.05"/></body>"#, z = 0.2 + 0.11 * i as f64))
        .collect();
    let small = format!(
        r#"<mujoco><size njmax="2000" nconmax="500" nstack="1000"/><worldbody><geom type="plane" size="2 2 0.1"/>{boxes}</worldbody></mujoco>"#
    );
    let ms = Model::from_xml_str(&small).expect("loads");
    let mut ds = Data::new(&ms).expect("data");
    let mut failed = None;
    for _ in 0..1000 {
        if let Err(e) = ms.step(&mut ds) {
            failed = Some(e);
            break;
        }
    }
    let e = failed.expect("the step must fail on a 1000-value stack");
    assert!(matches!(e, MjError::Engine { .. }), "{e:?}");
    assert_eq!(ms.step(&mut ds), Err(MjError::Poisoned));
    ms.reset(&mut ds).expect("reset");
    assert!(ds.qpos().iter().all(|v| v.is_finite()));
}

#[test]
fn one_model_shared_by_threads_each_with_its_data() {
    let m = Arc::new(one_arm());
    let handles: Vec<_> = (0..2)
        .map(|k| {
            let m = Arc::clone(&m);
            std::thread::spawn(move || {
                let mut d = Data::new(&m).expect("data");
                d.qpos_mut()[0] = 0.5 * k as f64;
                for _ in 0..200 {
                    m.step(&mut d).expect("step");
                }
                d.qpos()[0]
            })
        })
        .collect();
    let q: Vec<f64> = handles
        .into_iter()
        .map(|h| h.join().expect("thread"))
        .collect();
    assert!(q.iter().all(|v| v.is_finite()));
    assert!(
        (q[1] - q[0]).abs() > 0.1,
        "threads kept their own state: {q:?}"
    );
}
