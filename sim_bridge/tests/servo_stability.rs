//! The generated cell integrates with `integrator="Euler"`: joint damping is
//! implicit there, the actuators' `biasprm` damping and every stiffness
//! explicit in time. The generated model puts each servo's damping into its
//! joint (`tma_cell::mjcf`). The linearised servo loop of both arms and
//! grippers, M q̈ = −K q − D q̇ with one Euler step per timestep (MuJoCo's full
//! inertia with armature; the joint damping's h·D added to M as `mj_Euler`
//! does), must be stable at the cell's timestep at every configuration, with
//! the margin `tma_cell::mjcf::ARM_KP` states; and the same servos with their
//! damping explicit (as before) would not be stable at that timestep.

mod common;

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use tma_cell::mjcf::MjcfOptions;
use tma_sim_bridge::physics::{ArmSpec, CellSim, SimOptions};

/// Largest |eigenvalue| of one Euler step of the servo loop at the current
/// configuration, with the stiffnesses scaled by `kp_scale`.
fn spectral_radius(s: &CellSim, kp_scale: f64) -> f64 {
    let m = s.model();
    let (nv, h) = (m.nv(), m.timestep());
    // (dof, kp, explicit kd, implicit kd) of every actuator: arm joints and fingers.
    let servos: Vec<(usize, f64, f64, f64)> = (0..m.nu())
        .map(|a| {
            let joint = m.actuator_trnid()[2 * a] as usize;
            let dof = m.jnt_dofadr()[joint] as usize;
            let kp = m.actuator_gainprm()[10 * a];
            let explicit = -m.actuator_biasprm()[10 * a + 2];
            (dof, kp_scale * kp, explicit, m.dof_damping()[dof])
        })
        .collect();
    let n = servos.len();
    let full = m.full_inertia(s.data()).expect("mj_fullM");
    // The pieces' free joints are not coupled to the arms in M, so the
    // actuated block is the whole servo loop.
    let mut mass = DMatrix::from_fn(n, n, |i, j| full[servos[i].0 * nv + servos[j].0]);
    for (i, s) in servos.iter().enumerate() {
        mass[(i, i)] += h * s.3;
    }
    let inv = mass.try_inverse().expect("positive definite inertia");
    let k = DMatrix::from_diagonal(&servos.iter().map(|s| s.1).collect::<Vec<_>>().into());
    let d = DMatrix::from_diagonal(&servos.iter().map(|s| s.2 + s.3).collect::<Vec<_>>().into());
    let (mk, md) = (&inv * k, &inv * d);
    let eye = DMatrix::<f64>::identity(n, n);
    // v' = v − h (M + hD_joint)⁻¹ (K q + D v);  q' = q + h v'.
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

/// The largest spectral radius at each stiffness scale over 100 random configurations.
fn worst(s: &mut CellSim, scales: &[f64]) -> Vec<f64> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut out = vec![0.0f64; scales.len()];
    for _ in 0..100 {
        for k in 0..2 {
            let q: Vec<f64> = s.layout().arms[k]
                .limits
                .iter()
                .map(|&(lo, hi)| rng.gen_range(lo..hi))
                .collect();
            s.set_arm_joints(k, &q).expect("configuration");
        }
        for (o, &scale) in out.iter_mut().zip(scales) {
            *o = o.max(spectral_radius(s, scale));
        }
    }
    out
}

#[test]
fn the_servo_loop_is_stable_under_euler_at_the_cell_timestep() {
    let cell = common::cell();
    let mut s = common::generated(&cell, &common::slots_task(&cell), SimOptions::default());
    assert_eq!(s.model().integrator(), 0, "Euler");
    assert_eq!(s.model().timestep(), tma_cell::mjcf::TIMESTEP_S);
    let scales = [1.0, 10.0, 100.0];
    let r = worst(&mut s, &scales);
    println!("servo loop spectral radius at {scales:?} × the stiffness: {r:?}");
    assert!(r[0] < 1.0, "unstable at the cell's gains: {}", r[0]);
    assert!(
        r[1] < 1.0,
        "less margin than stated: {} at 10 × the stiffness",
        r[1]
    );
    assert!(
        r[2] > 1.0,
        "the check sees instability at 100 × the stiffness"
    );
}

#[test]
fn with_the_servo_damping_explicit_the_same_timestep_would_be_unstable() {
    let cell = common::cell();
    let explicit = MjcfOptions {
        servo_damping_in_joints: false,
        ..MjcfOptions::default()
    };
    let model =
        tma_sim_bridge::bridge::setup::model_with(&cell, &common::slots_task(&cell), &explicit)
            .expect("the generated MJCF loads");
    let specs = [ArmSpec::standard("left"), ArmSpec::standard("right")];
    let mut s = CellSim::new(model, &specs, SimOptions::default()).expect("the cell");
    let r = worst(&mut s, &[1.0]);
    println!(
        "explicit servo damping at {} s: spectral radius {:.4}",
        s.model().timestep(),
        r[0]
    );
    assert!(r[0] > 1.0, "explicit damping stable at 5 ms: {}", r[0]);
}
