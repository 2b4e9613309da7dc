//! Every fingerprint equals what LCM's own C code (made by `lcm-gen -c`) computes.

use super::harness::{all_types, c_name, compile_and_run_c, temp_dir};
use crate::{drake, Message, TYPES};
use std::collections::BTreeMap;

#[test]
fn drake_test_vectors_hold() {
    assert_eq!(drake::LcmtIiwaCommand::FINGERPRINT, 0xddc7c7738c815334);
    assert_eq!(drake::LcmtIiwaStatus::FINGERPRINT, 0xf16fb804284abca3);
}

#[test]
fn every_fingerprint_matches_lcm_gen_c() {
    let dir = temp_dir("fingerprints");
    let types = all_types();
    let mut main = String::from("#include <stdio.h>\n");
    for t in &types {
        main += &format!("#include \"{}.h\"\n", c_name(t.name));
    }
    main += "int main(void) {\n";
    for t in &types {
        main += &format!(
            "    printf(\"%s %016llx\\n\", \"{}\", (unsigned long long)__{}_get_hash());\n",
            t.name,
            c_name(t.name)
        );
    }
    main += "    return 0;\n}\n";
    let out = compile_and_run_c(&dir, &main, &[]);
    let c: BTreeMap<&str, u64> = out
        .lines()
        .filter_map(|l| l.split_once(' '))
        .map(|(n, h)| (n, u64::from_str_radix(h, 16).expect("hex fingerprint")))
        .collect();
    assert_eq!(c.len(), types.len(), "C printed {out}");
    for t in types {
        assert_eq!(
            Some(&t.fingerprint),
            c.get(t.name),
            "{}: Rust 0x{:016x}",
            t.name,
            t.fingerprint
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn registry_is_sorted_and_unique() {
    assert!(TYPES.windows(2).all(|w| w[0].name < w[1].name));
    let mut fps: Vec<u64> = TYPES.iter().map(|t| t.fingerprint).collect();
    fps.sort_unstable();
    fps.dedup();
    assert_eq!(fps.len(), TYPES.len(), "two types share a fingerprint");
}
