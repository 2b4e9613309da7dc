//! Prints which arm reaches each point of the table (top-down grasp at piece
//! height, yaw 0 or π): `L` left only, `R` right only, `B` both, `.` neither.
//! Used to calibrate `models/cell.toml`; run
//! `cargo run --release -p tma-cell --example reach_map [models_dir]`.

use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "models".into());
    let cell = match Cell::load(&dir) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let a = &cell.pick_area();
    println!(
        "pick area x [{}, {}], y [{}, {}]; slots marked by their initial",
        a.x_min, a.x_max, a.y_min, a.y_max
    );
    let mut y = 0.5;
    while y >= -0.5 - 1e-9 {
        let mut line = format!("{y:+.2} ");
        let mut x = -0.6;
        while x <= 0.6 + 1e-9 {
            let p = PlanarPose { x, y, yaw: 0.0 };
            let reach: Vec<bool> = cell
                .arms
                .iter()
                .map(|arm| cell.reach_piece(arm, &p, &arm.home).is_ok())
                .collect();
            let slot = cell
                .config
                .slots
                .iter()
                .find(|s| (s.x - x).abs() < 0.025 && (s.y - y).abs() < 0.025);
            let inside = a.contains(x, y);
            let ch = match (reach[0], reach[1]) {
                (true, true) => 'B',
                (true, false) => 'L',
                (false, true) => 'R',
                (false, false) => '.',
            };
            let ch = match slot {
                Some(s) => {
                    s.id.chars()
                        .next()
                        .unwrap_or('?')
                        .to_ascii_uppercase()
                        .to_string()
                }
                None if inside => ch.to_string(),
                None => ch.to_ascii_lowercase().to_string(),
            };
            line.push_str(&ch);
            x += 0.05;
        }
        println!("{line}");
        y -= 0.05;
    }
}
