//! Regenerates `models/cell.xml` from `models/cell.toml` and the URDF:
//! `cargo run -p tma-cell --example write_mjcf [models_dir]`.

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "models".into()));
    let result = tma_cell::Cell::load(&dir)
        .and_then(|cell| tma_cell::mjcf::write(&cell, &dir.join("cell.xml")));
    match result {
        Ok(()) => println!("wrote {}", dir.join("cell.xml").display()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
