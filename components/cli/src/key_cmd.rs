//! `tma key new [--key-file PATH] [--force]`: makes the cell's key, the
//! shared secret that signs and checks every command (`tma_auth`). Copy the
//! file (mode 600) to every machine of the cell.

use std::path::PathBuf;

/// Flags of `tma key`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// Write a fresh random key (32 bytes as hex, mode 600)
    New {
        /// Where [default: $TMA_KEY_FILE, else ~/.config/tma/cell.key]
        #[arg(long)]
        key_file: Option<PathBuf>,
        /// Replace a key already there
        #[arg(long)]
        force: bool,
    },
}

/// Runs `tma key`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::New { key_file, force } => {
            let path = tma_auth::key_path(key_file.as_deref());
            tma_auth::Key::write_new(&path, force)?;
            println!("{}", path.display());
            eprintln!("tma key: a new cell key at {}; copy it to every machine of the cell (the processes read it there, or from --key-file)", path.display());
            Ok(())
        }
    }
}
