//! The bus planner against a real motion planner service in a thread, on a
//! udpm URL of this test's own.

use super::*;
use crate::scenario::random_sequence;
use crate::{MpPlanner, PieceTask};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tma_motion_planner::service::Service;
use tma_motion_planner::{MotionPlanner, PlannerConfig};

fn cell() -> Cell {
    Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).expect("the committed cell")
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
    let planner =
        MotionPlanner::new(Arc::new(cell.clone()), arm, PlannerConfig::default()).expect("planner");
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
    let local = MpPlanner::new(Arc::new(c.clone()), PlannerConfig::default()).expect("planner");
    let task = random_sequence(&c, 4, 7).expect("a random task");
    let left = &c.arms[0];
    let piece: PieceTask = task.per_arm[0][0];
    let to_pick = bus.plan(left, &left.home, &Goal::Pick(&piece));
    let to_pick = to_pick.unwrap_or_else(|e| panic!("{e}"));
    // The same motion as in process, up to the rounding of the pose's quaternion on the wire.
    let here = local.plan(left, &left.home, &Goal::Pick(&piece)).unwrap();
    assert_eq!(to_pick.samples().len(), here.samples().len());
    for (a, b) in to_pick.samples().iter().zip(here.samples()) {
        assert!((a.t - b.t).abs() < 1e-9);
        assert!(a.q.iter().zip(&b.q).all(|(x, y)| (x - y).abs() < 1e-9));
    }
    let to_place = bus
        .plan(left, &to_pick.end(), &Goal::Place(&piece))
        .unwrap();
    assert_eq!(to_place.start(), to_pick.end());

    // An error reply is passed on with its text (a pick far out of reach).
    let mut far = piece;
    far.pick.x += 10.0;
    let e = bus
        .plan(left, &left.home, &Goal::Pick(&far))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("arm left answered plan request") && e.contains("error"),
        "{e}"
    );

    // No planner for the right arm: a timeout naming it.
    let right = &c.arms[1];
    let e = bus
        .plan(right, &right.home, &Goal::Home)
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
