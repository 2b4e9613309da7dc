//! Renders a pick-and-place of the generated cell as PNG frames and a contact sheet.
//!
//! `cargo run --release -p tma-sim-bridge --example render_round -- OUT_DIR [FRAMES]`
//! The left arm picks the red piece in the pick area and places it in its slot
//! (`tma_cell`'s reference round), headless (EGL surfaceless, Mesa).

use std::path::{Path, PathBuf};

use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_sim_bridge::physics::{ArmSpec, ArmTrajectory, CellSim, GripperCommand, SimOptions};
use tma_sim_bridge::render::{contact_sheet, Camera, Renderer};

fn run(out: &Path, frames: usize) -> Result<(), Box<dyn std::error::Error>> {
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let cell = Cell::load(&models)?;
    let specs = [ArmSpec::standard("left"), ArmSpec::standard("right")];
    let mut sim = CellSim::from_file(models.join("cell.xml"), &specs, SimOptions::default())?;
    for (k, name) in ["left", "right"].iter().enumerate() {
        sim.set_arm_joints(k, &cell.arm(name)?.home)?;
    }
    let red = sim
        .layout()
        .piece_index("piece_red")
        .ok_or("no piece_red")?;
    let (pick, place) = (
        PlanarPose {
            x: -0.12,
            y: 0.08,
            yaw: 0.4,
        },
        PlanarPose {
            x: -0.1,
            y: 0.4,
            yaw: 0.0,
        },
    );
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    sim.set_piece_planar(red, pick.x, pick.y, z, pick.yaw)?;
    let round = cell.simple_round(cell.arm("left")?, &pick, &place)?;
    sim.execute(0, ArmTrajectory::from(&round.trajectory), 0.0, 1)?;
    let mut r = Renderer::new(sim.model(), 480, 360)?;
    r.camera = Camera {
        lookat: [0.0, 0.1, 0.35],
        distance: 2.3,
        azimuth: 100.0,
        elevation: -28.0,
    };
    std::fs::create_dir_all(out)?;
    let end = round.trajectory.end_time() + 0.5;
    let (mut grasped, mut released) = (false, false);
    let mut images = Vec::new();
    for i in 0..frames {
        let t = end * i as f64 / (frames - 1).max(1) as f64;
        while sim.time() < t {
            if !grasped && sim.time() >= round.carrying.0 {
                sim.gripper(0, GripperCommand::Close)?;
                grasped = true;
            }
            if !released && sim.time() >= round.carrying.1 {
                sim.gripper(0, GripperCommand::Open)?;
                released = true;
            }
            sim.step()?;
        }
        let (model, data) = sim.model_and_data_mut();
        let img = r.render(model, data)?;
        img.write_png(&out.join(format!("frame_{i:03}.png")))?;
        images.push(img);
    }
    contact_sheet(&images, 4)
        .ok_or("no frames")?
        .write_png(&out.join("sheet.png"))?;
    println!("{} frames and sheet.png in {}", images.len(), out.display());
    Ok(())
}

fn main() {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "render_out".into()));
    let frames = args.next().and_then(|s| s.parse().ok()).unwrap_or(12);
    if let Err(e) = run(&out, frames) {
        eprintln!("render_round: {e}");
        std::process::exit(1);
    }
}
