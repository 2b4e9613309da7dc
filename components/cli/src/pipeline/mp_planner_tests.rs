//! The real motion planners in process and on the bus, as the GMP uses
//! them (moved from the GMP crate, which links no motion planner): every
//! round of a random task planned from rest to rest; the GMP's bus planner
//! against a motion planner service in a thread, on a udpm URL of this
//! test's own; the real planners' plans as the GMP dispatches them (sizes,
//! gripper commands inside the dwells).

use super::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use tma_bus::runtime::now_utime;
use tma_bus::Lcm;
use tma_cell::table_pieces::Scene;
use tma_global_motion_planner::execution::dispatch::{Dispatch, Dwells};
use tma_global_motion_planner::node::messages::execution_plan;
use tma_global_motion_planner::plan::table::TablePlan;
use tma_global_motion_planner::scenario::random_sequence;
use tma_global_motion_planner::{
    plan_rounds, plan_sequence, BusPlanner, PieceTask, Strategy, StrategyOptions,
};
use tma_lcmtypes::{channels, tma, Message};
use tma_motion_planner::service::Service;

fn cell() -> Cell {
    Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).expect("the committed cell")
}

#[test]
fn real_planner_plans_every_round_of_a_random_task_from_rest_to_rest() {
    let cell = Arc::new(cell());
    let planner = MpPlanner::new(cell.clone(), PlannerConfig::from_cell(&cell)).unwrap();
    let task = random_sequence(&cell, 4, 7).expect("a reachable random task");
    let rounds = plan_rounds(&cell, &task, &planner).unwrap();
    assert_eq!(rounds.rounds.len(), task.rounds());
    for arm in &cell.arms {
        let q = arm.home;
        let t = planner
            .plan(arm, &q, &Goal::Home, &Scene::default())
            .unwrap();
        let near =
            |a: JointVector, b: JointVector| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9);
        assert!(near(t.start(), q) && near(t.end(), q));
    }
}

fn url() -> String {
    let x = (now_utime() as u64 ^ u64::from(std::process::id()) << 20) as u32;
    format!(
        "udpm://239.255.{}.{}:{}?ttl=0",
        (x >> 8) & 0xff,
        (x & 0xfe) | 1,
        20000 + (x >> 16) % 30000
    )
}

/// Serves `arm`'s plan requests on `url` until `stop`.
fn serve(cell: &Cell, arm: &str, url: &str, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    let planner = MotionPlanner::new(Arc::new(cell.clone()), arm, PlannerConfig::from_cell(cell))
        .expect("planner");
    let mut service = Service::new(planner);
    let mut lcm = Lcm::new(url).expect("lcm");
    let (_, rx) = lcm
        .inbox::<tma::PlanRequest>(&channels::plan_request(arm))
        .expect("subscribe");
    let out = channels::plan(arm);
    std::thread::spawn(move || {
        while !stop.load(Ordering::Relaxed) {
            lcm.handle_timeout(Duration::from_millis(20))
                .expect("handle");
            for r in rx.try_iter() {
                lcm.publish(&out, &service.plan(&r.msg)).expect("publish");
            }
        }
    })
}

#[test]
fn bus_plans_equal_in_process_plans_and_errors_name_the_arm() {
    let c = cell();
    let url = url();
    let stop = Arc::new(AtomicBool::new(false));
    let server = serve(&c, "left", &url, stop.clone());
    let bus = BusPlanner::new(&c, &url, Duration::from_millis(800)).expect("bus planner");
    let local = MpPlanner::new(Arc::new(c.clone()), PlannerConfig::from_cell(&c)).expect("planner");
    let task = random_sequence(&c, 4, 7).expect("a random task");
    let left = &c.arms[0];
    let piece: PieceTask = task.per_arm[0][0];
    // The other pieces as obstacles: they go over the bus too.
    let table = TablePlan::new(&c, &task);
    let scene = table.round_scene(0, 0, 0, false);
    assert!(!scene.pieces.is_empty());
    let to_pick = bus.plan(left, &left.home, &Goal::Pick(&piece), &scene);
    let to_pick = to_pick.unwrap_or_else(|e| panic!("{e}"));
    // The same motion as in process, up to the rounding of the pose's quaternion on the wire.
    let here = local
        .plan(left, &left.home, &Goal::Pick(&piece), &scene)
        .unwrap();
    assert_eq!(to_pick.samples().len(), here.samples().len());
    for (a, b) in to_pick.samples().iter().zip(here.samples()) {
        assert!((a.t - b.t).abs() < 1e-9);
        assert!(a.q.iter().zip(&b.q).all(|(x, y)| (x - y).abs() < 1e-9));
    }
    let to_place = bus
        .plan(
            left,
            &to_pick.end(),
            &Goal::Place(&piece),
            &table.round_scene(0, 0, 0, true),
        )
        .unwrap();
    assert_eq!(to_place.start(), to_pick.end());

    // An error reply is passed on with its text (a pick far out of reach).
    let mut far = piece;
    far.pick.x += 10.0;
    let e = bus
        .plan(left, &left.home, &Goal::Pick(&far), &scene)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("arm left answered plan request") && e.contains("error"),
        "{e}"
    );

    // No planner for the right arm: a timeout naming it.
    let right = &c.arms[1];
    let e = bus
        .plan(right, &right.home, &Goal::Home, &Scene::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("motion planner of arm right did not answer plan request")
            && e.contains("0.8 s"),
        "{e}"
    );
    stop.store(true, Ordering::Relaxed);
    server.join().expect("server thread");
}

#[test]
fn a_planner_lost_while_its_answer_is_awaited_fails_the_request_at_once() {
    let c = cell();
    let url = url();
    let peers = ["motion-planner-right".to_string()];
    let bus = BusPlanner::new(&c, &url, Duration::from_secs(20))
        .expect("bus planner")
        .watching(&peers, Duration::from_millis(500));
    // A planner that beats but never answers, then dies and comes back.
    let beat = |session: i64| tma::Heartbeat {
        utime: now_utime(),
        name: "motion-planner-right".into(),
        state: "ready".into(),
        session,
        ..Default::default()
    };
    let lcm = Lcm::new(&url).expect("lcm");
    lcm.publish(channels::HEARTBEAT, &beat(1)).expect("publish");
    std::thread::sleep(Duration::from_millis(50));
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let beater = std::thread::spawn(move || {
        for k in 0.. {
            if s.load(Ordering::Relaxed) {
                return;
            }
            // The same session for 0.3 s, then a new one: a restart.
            let session = if k < 3 { 1 } else { 2 };
            lcm.publish(channels::HEARTBEAT, &beat(session))
                .expect("publish");
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    let right = &c.arms[1];
    let t = std::time::Instant::now();
    let e = bus
        .plan(right, &right.home, &Goal::Home, &Scene::default())
        .unwrap_err()
        .to_string();
    let took = t.elapsed();
    stop.store(true, Ordering::Relaxed);
    beater.join().expect("beater");
    assert!(
        e.contains("motion-planner-right died and was started again")
            && e.contains("of arm right waited for it"),
        "{e}"
    );
    assert!(
        took < Duration::from_secs(3),
        "failed after {took:?}, not at once"
    );
}

#[test]
fn real_plans_fit_one_udp_message_per_arm_and_grip_inside_the_dwells() {
    let c = Arc::new(cell());
    let planner = MpPlanner::new(c.clone(), PlannerConfig::from_cell(&c)).unwrap();
    let task = random_sequence(&c, 4, 7).expect("a random task");
    let plan = plan_sequence(
        &c,
        &planner,
        &task,
        Strategy::Hybrid,
        &StrategyOptions::default(),
    )
    .unwrap()
    .plan;
    let d = Dispatch::new(&plan, 1.0, Dwells::from_cell(&c), 0);
    for (_, m) in d.trajectories() {
        let bytes = m.encode().unwrap().len();
        eprintln!(
            "ARM_TRAJECTORY_{}: {} points, {bytes} bytes, {:.2} s",
            m.arm,
            m.num_points,
            m.time_s.last().unwrap()
        );
        assert!(bytes < 150_000, "{bytes} bytes");
    }
    let msg = execution_plan(1, &plan, 0);
    eprintln!(
        "TMA_EXECUTION_PLAN: {} steps, {} bytes",
        msg.num_steps,
        msg.encode().unwrap().len()
    );
    for (name, _, t) in &d.arms {
        let a = plan.arms.iter().find(|a| &a.arm == name).unwrap();
        for (g, e) in d.gripper.iter().filter(|g| &g.arm == name).zip(&a.gripper) {
            let (p, q) = (t.position(g.at_s), t.position(e.time_s));
            let moved = p
                .iter()
                .zip(&q)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                moved < 1e-6,
                "{name}: {:?} of piece {} at {:.2} s is {moved} rad from its pose",
                g.action,
                g.piece,
                g.at_s
            );
        }
    }
}
