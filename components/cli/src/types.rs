//! `tma types`: one line per message type, `package.name 0x<fingerprint>`.

/// Prints every generated type with its fingerprint.
pub fn run() -> anyhow::Result<()> {
    for t in tma_lcmtypes::TYPES {
        println!("{} 0x{:016x}", t.name, t.fingerprint);
    }
    Ok(())
}
