//! Steady-state stepping allocates nothing: a control loop at 500 Hz must not
//! touch the allocator. A counting global allocator proves it for this binary.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use tma_sim_bridge::mujoco::Model;
use tma_sim_bridge::physics::{ArmSpec, ArmTrajectory, CellSim, SimOptions};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_tracking_and_reading_contacts_allocate_nothing() {
    let model = Model::from_xml_str(&common::two_arms()).expect("fixture");
    let specs = [
        ArmSpec::new("left", "left_base", "left_hand"),
        ArmSpec::new("right", "right_base", "right_hand"),
    ];
    let mut sim = CellSim::new(model, &specs, SimOptions::default()).expect("layout");
    let home = [0.0, -0.8, 1.6];
    sim.set_arm_joints(0, &home).expect("home");
    sim.set_arm_joints(1, &home).expect("home");
    let t = ArmTrajectory::smooth_move(&home, &[0.5, -0.5, 1.3], 2.0, 41).expect("trajectory");
    sim.execute(0, t, 0.0, 1).expect("accepted");
    let mut contacts = Vec::with_capacity(256);
    let mut q = [0.0; 3];
    for _ in 0..100 {
        sim.step().expect("step");
    }
    let before = ALLOCS.load(Ordering::Relaxed);
    for _ in 0..500 {
        sim.step().expect("step");
        sim.contacts_into(&mut contacts);
        sim.arm_joints_into(0, &mut q).expect("joints");
        let _ = sim.progress(0);
    }
    let after = ALLOCS.load(Ordering::Relaxed);
    assert!(
        !contacts.is_empty(),
        "pieces rest on the table, so there is contact work"
    );
    assert_eq!(
        after - before,
        0,
        "allocations during 500 steady-state steps"
    );
    // A braking stop (set up with an allocation) then steps without any,
    // through its end into the hold.
    sim.run_until(sim.time() + 2.0).expect("steps");
    sim.arm_joints_into(0, &mut q).expect("joints");
    let t = ArmTrajectory::smooth_move(&q, &home, 2.0, 41).expect("trajectory");
    sim.execute(0, t, sim.time(), 2).expect("accepted");
    sim.run_until(sim.time() + 1.0).expect("steps");
    sim.brake(0, &[8.0, 8.0, 10.0]).expect("brake");
    assert!(
        sim.braking_until(0).is_some(),
        "braking from a moving setpoint"
    );
    let before = ALLOCS.load(Ordering::Relaxed);
    for _ in 0..200 {
        sim.step().expect("step");
        let _ = sim.progress(0);
    }
    assert!(sim.braking_until(0).is_none(), "the stop ended");
    let after = ALLOCS.load(Ordering::Relaxed);
    assert_eq!(after - before, 0, "allocations during 200 braking steps");
}
