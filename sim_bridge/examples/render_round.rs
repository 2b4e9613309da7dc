//! Renders a pick-and-place of the generated cell as PNG frames and a contact sheet.
//!
//! `cargo run --release -p tma-sim-bridge --example render_round -- OUT_DIR`
//! The left arm picks the red piece in the pick area and places it in its slot
//! (`tma_cell`'s reference round), headless (EGL surfaceless, Mesa), through
//! [`tma_sim_bridge::render::render_scenario`] (what `tma render` calls).

use std::path::PathBuf;

use tma_cell::scenario::{Scenario, ScenarioPiece};
use tma_cell::simple_round::PlanarPose;
use tma_sim_bridge::render::render_scenario;

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "render_out".into()),
    );
    let models = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models");
    let scenario = Scenario {
        pieces: vec![ScenarioPiece {
            id: "red".into(),
            pick: PlanarPose {
                x: -0.12,
                y: 0.08,
                yaw: 0.4,
            },
            place: PlanarPose {
                x: -0.1,
                y: 0.4,
                yaw: 0.0,
            },
        }],
    };
    match render_scenario(&models, &scenario, &out) {
        Ok(files) => println!("{} files in {}", files.len(), out.display()),
        Err(e) => {
            eprintln!("render_round: {e}");
            std::process::exit(1);
        }
    }
}
