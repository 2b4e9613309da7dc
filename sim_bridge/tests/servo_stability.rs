//! The generated cell integrates with `integrator="Euler"`: joint damping is
//! implicit there, but the servos' damping (the actuators' `biasprm`) is
//! explicit in time. The linearised servo loop of both arms and grippers,
//! M q̈ = −K q − D q̇ with one semi-implicit Euler step per timestep (MuJoCo's
//! full inertia with armature, plus dt × joint damping as `mj_Euler` adds),
//! must be stable at the cell's timestep at every configuration; the margin
//! stated by `tma_cell::mjcf::ARM_KP` (about 1.7 × the gains) is checked too.

mod common;

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use tma_sim_bridge::physics::{CellSim, SimOptions};

/// Largest |eigenvalue| of one Euler step of the servo loop at the current
/// configuration, with the servo gains scaled by `scale`.
fn spectral_radius(s: &CellSim, scale: f64) -> f64 {
    let m = s.model();
    let (nv, h) = (m.nv(), m.timestep());
    // (dof, kp, kd) of every actuator: arm joints and fingers.
    let servos: Vec<(usize, f64, f64)> = (0..m.nu())
        .map(|a| {
            let joint = m.actuator_trnid()[2 * a] as usize;
            let dof = m.jnt_dofadr()[joint] as usize;
            let (kp, kd) = (
                m.actuator_gainprm()[10 * a],
                -m.actuator_biasprm()[10 * a + 2],
            );
            (dof, scale * kp, scale * kd)
        })
        .collect();
    let n = servos.len();
    let full = m.full_inertia(s.data()).expect("mj_fullM");
    // The pieces' free joints are not coupled to the arms in M, so the
    // actuated block is the whole servo loop.
    let mut mass = DMatrix::from_fn(n, n, |i, j| full[servos[i].0 * nv + servos[j].0]);
    for (i, &(dof, _, _)) in servos.iter().enumerate() {
        mass[(i, i)] += h * m.dof_damping()[dof];
    }
    let inv = mass.try_inverse().expect("positive definite inertia");
    let k = DMatrix::from_diagonal(&servos.iter().map(|s| s.1).collect::<Vec<_>>().into());
    let d = DMatrix::from_diagonal(&servos.iter().map(|s| s.2).collect::<Vec<_>>().into());
    let (mk, md) = (&inv * k, &inv * d);
    let eye = DMatrix::<f64>::identity(n, n);
    // v' = v − h M⁻¹(K q + D v);  q' = q + h v'.
    let v_from_q = -h * &mk;
    let v_from_v = &eye - h * &md;
    let q_from_q = &eye + h * &v_from_q;
    let q_from_v = h * &v_from_v;
    let mut step = DMatrix::<f64>::zeros(2 * n, 2 * n);
    step.view_mut((0, 0), (n, n)).copy_from(&q_from_q);
    step.view_mut((0, n), (n, n)).copy_from(&q_from_v);
    step.view_mut((n, 0), (n, n)).copy_from(&v_from_q);
    step.view_mut((n, n), (n, n)).copy_from(&v_from_v);
    step.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_servo_loop_is_stable_under_euler_at_the_cell_timestep() {
    let cell = common::cell();
    let mut s = common::generated(&cell, &common::slots_task(&cell), SimOptions::default());
    assert_eq!(s.model().integrator(), 0, "Euler");
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut at_gains, mut at_1_5, mut at_2_5): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..100 {
        for k in 0..2 {
            let q: Vec<f64> = s.layout().arms[k]
                .limits
                .iter()
                .map(|&(lo, hi)| rng.gen_range(lo..hi))
                .collect();
            s.set_arm_joints(k, &q).expect("configuration");
        }
        at_gains = at_gains.max(spectral_radius(&s, 1.0));
        at_1_5 = at_1_5.max(spectral_radius(&s, 1.5));
        at_2_5 = at_2_5.max(spectral_radius(&s, 2.5));
    }
    println!(
        "servo loop spectral radius: {at_gains:.4} at the gains, {at_1_5:.4} at 1.5x, {at_2_5:.4} at 2.5x"
    );
    assert!(at_gains < 1.0, "unstable at the cell's gains: {at_gains}");
    assert!(at_1_5 < 1.0, "less margin than stated: {at_1_5} at 1.5x");
    assert!(at_2_5 > 1.0, "the check sees instability at 2.5x the gains");
}
