//! The control loop allocates nothing in steady state: a counting global
//! allocator around [`Bridge::on_status`] (decode 14 joints, step both arms
//! through a trajectory, encode the command) and [`Bridge::arm_status`]
//! (fill and encode both `ARM_STATUS`), for 2000 driver cycles.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use tma_hw_bridge::bridge::{Bridge, BridgeConfig};
use tma_hw_bridge::driver_emu::{DriverConfig, DriverModel};
use tma_lcmtypes::tma::JointTrajectory;
use tma_lcmtypes::Message;

struct Counting;
static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: `p` came from `System.alloc` with `l`.
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as above.
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Status bytes as the emulated driver sends them, holding `q`.
fn status(utime: i64, q: &[f64]) -> Vec<u8> {
    let cfg = DriverConfig {
        initial: q.to_vec(),
        unsynced_statuses: 0,
        ..DriverConfig::two_arms()
    };
    DriverModel::new(cfg).step(0.005, utime).encode().unwrap()
}

#[test]
fn steady_state_cycles_allocate_nothing() {
    let q: Vec<f64> = (0..14).map(|i| 0.1 + 0.03 * i as f64).collect();
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    let (mut u, wall) = (1_000_000i64, 1_700_000_000_000_000i64);
    for _ in 0..100 {
        b.on_status(&status(u, &q), wall).unwrap();
        u += 5000;
    }
    for (k, arm) in ["left", "right"].iter().enumerate() {
        let from = q[7 * k..7 * k + 7].to_vec();
        let mut to = from.clone();
        to[2] += 0.5;
        let t = JointTrajectory {
            utime: 0,
            trajectory_id: 1 + k as i64,
            arm: arm.to_string(),
            start_utime: 0,
            num_points: 2,
            num_joints: 7,
            time_s: vec![0.0, 20.0],
            position: vec![from, to],
            velocity: vec![vec![0.0; 7]; 2],
            ..Default::default()
        };
        b.on_trajectory(k, &t, wall).unwrap();
    }
    // Pre-encode the statuses (the bus hands the bridge bytes it owns).
    let frames: Vec<Vec<u8>> = (0..2000).map(|k| status(u + 5000 * k, &q)).collect();
    // One warm-up cycle lets message texts reach their length.
    b.on_status(&frames[0], wall).unwrap();
    b.arm_status(0, wall).unwrap();
    b.arm_status(1, wall).unwrap();
    COUNTING.store(true, Ordering::SeqCst);
    let mut sent = 0usize;
    for f in &frames[1..] {
        if let Some(cmd) = b.on_status(f, wall).unwrap() {
            sent += cmd.len();
        }
        sent += b.arm_status(0, wall).unwrap().len();
        sent += b.arm_status(1, wall).unwrap().len();
    }
    COUNTING.store(false, Ordering::SeqCst);
    assert!(sent > 0);
    assert_eq!(
        b.arm(0).state(),
        tma_lcmtypes::tma::ArmStatus::STATE_EXECUTING
    );
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst),
        0,
        "allocations in the control loop"
    );
}
