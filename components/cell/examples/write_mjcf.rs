//! Writes the MJCF of the cell and one task, as the sim bridge builds it:
//! `cargo run -p tma-cell --example write_mjcf [models_dir] [out.xml] [seed]`
//! (defaults `models`, `out/cell.xml`, seed 0: the default random task of
//! `tma-sim-bridge`). `tma model mjcf` does the same with every task option.

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "models".into()));
    let out = std::path::PathBuf::from(args.next().unwrap_or_else(|| "out/cell.xml".into()));
    let seed = match args.next().map(|s| s.parse::<u64>()) {
        None => 0,
        Some(Ok(s)) => s,
        Some(Err(e)) => {
            eprintln!("seed: {e} (expected a number)");
            std::process::exit(2);
        }
    };
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        if let Err(e) = std::fs::create_dir_all(parent) {
            eprintln!("{}: {e}", parent.display());
            std::process::exit(1);
        }
    }
    let result = tma_cell::Cell::load(&dir).and_then(|cell| {
        let task =
            tma_cell::scenario::Scenario::random(&cell, tma_cell::scenario::DEFAULT_PIECES, seed)?;
        tma_cell::mjcf::write(&cell, &task, &out)
    });
    match result {
        Ok(()) => println!("wrote {}", out.display()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
