//! `encode_into` with a reused buffer allocates nothing: what a 200 Hz control
//! loop (the hardware bridge's IIWA_COMMAND) needs.

use crate::drake::LcmtIiwaCommand;
use crate::tma::JointTrajectory;
use crate::Message;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Forwards to the system allocator, counting allocations per thread.
struct Counting;

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call forwards unchanged to `System`, which upholds the contract.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn encode_into_a_reused_buffer_allocates_nothing() {
    let cmd = LcmtIiwaCommand {
        utime: 1,
        num_joints: 14,
        joint_position: vec![0.5; 14],
        num_torques: 0,
        joint_torque: vec![],
    };
    let traj = JointTrajectory {
        arm: "left".into(),
        num_points: 3,
        num_joints: 7,
        time_s: vec![0.0, 0.5, 1.0],
        position: vec![vec![0.1; 7]; 3],
        velocity: vec![vec![0.0; 7]; 3],
        ..Default::default()
    };
    let mut buf = Vec::with_capacity(4096);
    cmd.encode_into(&mut buf).unwrap();
    let before = allocations();
    for i in 0..1000 {
        buf.clear();
        cmd.encode_into(&mut buf).unwrap();
        buf.clear();
        traj.encode_into(&mut buf).unwrap();
        assert!(buf.len() > i.min(1));
    }
    assert_eq!(allocations(), before, "encode_into allocated");
    drop(std::hint::black_box(vec![1u8; 10]));
    assert!(allocations() > before, "the counter counts");
}
