//! Tests of the LCM wrapper over `memq://` (no network) and `file://` logs.

use super::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use tma_lcmtypes::tma::Heartbeat;

fn hb(name: &str, pid: i32) -> Heartbeat {
    Heartbeat {
        utime: 42,
        name: name.into(),
        state: "ready".into(),
        pid,
        uptime_s: 1.5,
        ..Default::default()
    }
}

#[test]
fn typed_message_round_trips_over_memq() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (_, inbox) = lcm.inbox::<Heartbeat>("TMA_HEARTBEAT").unwrap();
    lcm.publish("TMA_HEARTBEAT", &hb("a", 7)).unwrap();
    assert!(lcm.handle_timeout(Duration::from_millis(500)).unwrap());
    let got = inbox.try_recv().unwrap();
    assert_eq!(got.channel, "TMA_HEARTBEAT");
    assert_eq!(got.msg, hb("a", 7));
    assert!(got.recv_utime > 0);
    assert_eq!(lcm.stats().channel("TMA_HEARTBEAT").received, 1);
}

#[test]
fn garbage_is_counted_and_the_loop_goes_on() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (_, inbox) = lcm.inbox::<Heartbeat>("HB").unwrap();
    let mut good = hb("b", 1).encode().unwrap();
    lcm.publish_raw("HB", b"not an lcm message").unwrap();
    lcm.publish_raw("HB", &good[..good.len() - 3]).unwrap();
    good[0] ^= 0xff; // wrong fingerprint
    lcm.publish_raw("HB", &good).unwrap();
    lcm.publish("HB", &hb("b", 2)).unwrap();
    assert_eq!(lcm.handle_pending().unwrap(), 4);
    let got: Vec<_> = inbox.try_iter().map(|r| r.msg.pid).collect();
    assert_eq!(got, vec![2]);
    let c = lcm.stats().channel("HB");
    assert_eq!((c.received, c.undecodable), (4, 3));
    assert!(c.last_error.unwrap().contains("tma.heartbeat_t"));
    assert_eq!(lcm.stats().total_undecodable(), 3);
}

#[test]
fn regex_subscription_matches_whole_names_and_unsubscribe_stops_it() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let s = seen.clone();
    let id = lcm
        .subscribe_raw("ARM_STATUS_.*", move |ch, _, _| {
            s.lock().unwrap().push(ch.to_string())
        })
        .unwrap();
    for ch in [
        "ARM_STATUS_LEFT",
        "ARM_STATUS_RIGHT",
        "XARM_STATUS_LEFT",
        "ARM_STATUS",
    ] {
        lcm.publish_raw(ch, b"x").unwrap();
    }
    lcm.handle_pending().unwrap();
    assert_eq!(
        *seen.lock().unwrap(),
        vec!["ARM_STATUS_LEFT", "ARM_STATUS_RIGHT"]
    );
    lcm.unsubscribe(id);
    lcm.publish_raw("ARM_STATUS_LEFT", b"x").unwrap();
    lcm.handle_pending().unwrap();
    assert_eq!(seen.lock().unwrap().len(), 2);
}

#[test]
fn a_panicking_handler_does_not_stop_the_loop() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let calls = Arc::new(AtomicUsize::new(0));
    let c = calls.clone();
    lcm.subscribe_raw("P", move |_, data, _| {
        c.fetch_add(1, Ordering::SeqCst);
        if data == b"boom" {
            panic!("handler bug");
        }
    })
    .unwrap();
    lcm.publish_raw("P", b"boom").unwrap();
    lcm.publish_raw("P", b"fine").unwrap();
    assert_eq!(lcm.handle_pending().unwrap(), 2);
    assert_eq!(calls.load(Ordering::SeqCst), 2);
}

#[test]
fn slow_handlers_still_drain_what_was_waiting() {
    // CI runs with RUST_BACKTRACE set: a panicking handler then takes longer
    // than the whole time budget, and the drain must not stop at one message.
    let mut lcm = Lcm::new("memq://").unwrap();
    lcm.subscribe_raw("S", |_, _, _| std::thread::sleep(PENDING_BUDGET * 2))
        .unwrap();
    for _ in 0..3 {
        lcm.publish_raw("S", b"x").unwrap();
    }
    assert_eq!(lcm.handle_pending().unwrap(), 3);
}

#[test]
fn bad_urls_and_channel_names_are_clear_errors() {
    let e = Lcm::new("nosuch://x").err().unwrap();
    assert!(e.to_string().contains("nosuch://x"), "{e}");
    let lcm = Lcm::new("memq://").unwrap();
    let long = "C".repeat(64);
    let e = lcm.publish_raw(&long, b"x").unwrap_err();
    assert!(matches!(e, BusError::Channel { .. }), "{e}");
    assert!(lcm.publish_raw("", b"x").is_err());
    assert!(lcm.publish_raw("A\0B", b"x").is_err());
}

#[test]
fn inconsistent_messages_are_refused_before_the_wire() {
    let lcm = Lcm::new("memq://").unwrap();
    let status = tma_lcmtypes::drake::LcmtIiwaStatus {
        num_joints: 7, // but every array is empty
        ..Default::default()
    };
    let e = lcm.publish("IIWA_STATUS", &status).unwrap_err();
    assert!(matches!(e, BusError::Encode { .. }), "{e}");
}

#[test]
fn a_file_log_replays_what_was_written_then_ends() {
    let dir = std::env::temp_dir().join(format!("tma-bus-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.lcmlog");
    {
        let w = Lcm::new(&format!("file://{}?mode=w", path.display())).unwrap();
        for pid in 0..3 {
            w.publish("TMA_HEARTBEAT", &hb("logged", pid)).unwrap();
        }
    }
    let mut r = Lcm::new(&format!("file://{}?mode=r&speed=0", path.display())).unwrap();
    let (_, inbox) = r.inbox::<Heartbeat>("TMA_HEARTBEAT").unwrap();
    let mut n = 0;
    while let Ok(true) = r.handle_timeout(Duration::from_millis(500)) {
        n += 1;
    }
    assert_eq!(n, 3);
    assert_eq!(
        inbox.try_iter().map(|m| m.msg.pid).collect::<Vec<_>>(),
        vec![0, 1, 2]
    );
    assert!(
        r.handle_timeout(Duration::from_millis(10)).is_err(),
        "end of log is reported"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fileno_becomes_readable_when_a_message_waits() {
    let mut lcm = Lcm::new("memq://").unwrap();
    lcm.subscribe_raw("F", |_, _, _| {}).unwrap();
    let fd = lcm.fileno();
    assert!(fd >= 0);
    lcm.publish_raw("F", b"x").unwrap();
    let mut pfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd for the duration of the call.
    let n = unsafe { libc::poll(&mut pfd, 1, 1000) };
    assert_eq!(n, 1);
    assert_eq!(lcm.handle_pending().unwrap(), 1);
}

#[test]
fn publisher_works_from_another_thread() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (_, inbox) = lcm.inbox::<Heartbeat>("T").unwrap();
    let p = lcm.publisher();
    std::thread::spawn(move || p.publish("T", &hb("t", 9)).unwrap())
        .join()
        .unwrap();
    assert!(lcm.handle_timeout(Duration::from_secs(1)).unwrap());
    assert_eq!(inbox.try_recv().unwrap().msg.pid, 9);
}

#[test]
fn handle_pending_returns_under_a_flood() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (_, inbox) = lcm.inbox::<Heartbeat>("F").unwrap();
    let p = lcm.publisher();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s = stop.clone();
    let flood = std::thread::spawn(move || {
        while !s.load(Ordering::Relaxed) {
            let _ = p.publish("F", &hb("f", 1));
        }
    });
    std::thread::sleep(Duration::from_millis(20));
    let t = std::time::Instant::now();
    let n = lcm.handle_pending().unwrap();
    let took = t.elapsed();
    stop.store(true, Ordering::Relaxed);
    flood.join().unwrap();
    assert!(n > 0, "it handled the flood");
    assert!(took < PENDING_BUDGET * 20, "returned after {took:?}");
    assert!(inbox.try_iter().count() > 0);
}
