//! LCM's receive queue over a real udpm socket: a burst the subscriber has not
//! yet handled is kept (LCM's own default of 30 queued messages per
//! subscription dropped the rest, which a sim at 50× real time overran).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tma_bus::Lcm;
use tma_integration_tests::unique_url;

/// Subscribes on a fresh URL (with `capacity`, or the bus default), publishes
/// `n` messages from another instance before handling any, then counts.
fn received_of_burst(n: usize, capacity: Option<usize>) -> usize {
    let url = unique_url();
    let mut rx = Lcm::new(&url).expect("open the subscriber");
    let got = Arc::new(AtomicUsize::new(0));
    let g = got.clone();
    let id = rx
        .subscribe_raw("BURST", move |_, _, _| {
            g.fetch_add(1, Ordering::SeqCst);
        })
        .expect("subscribe");
    if let Some(c) = capacity {
        rx.set_queue_capacity(id, c);
    }
    let tx = Lcm::new(&url).expect("open the publisher");
    for i in 0..n {
        tx.publish_raw("BURST", &(i as u32).to_le_bytes())
            .expect("publish");
        if i % 100 == 99 {
            // Let LCM's receive thread drain the socket (the kernel buffer is
            // not what is under test).
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    rx.handle_pending().expect("handle");
    got.load(Ordering::SeqCst)
}

#[test]
fn a_burst_the_subscriber_has_not_handled_yet_is_kept() {
    assert_eq!(received_of_burst(1_000, None), 1_000);
}

#[test]
fn lcms_own_default_of_30_drops_the_same_burst() {
    // Shows what the bus default fixes: the same burst at LCM's default.
    let got = received_of_burst(1_000, Some(30));
    assert!(got <= 40, "a queue of 30 kept {got} of 1000");
}
