//! Cross-implementation round trips: LCM's own C and Java code (from
//! `lcm-gen`) decode what Rust encodes into the same values, and Rust decodes
//! what they encode. Values come from the same seeded draws on both sides.

use super::c_harness;
use super::harness::{all_random, compile_and_run_c, lcm_files, run, temp_dir};
use crate::wire::STRING_PIECES;
use std::path::Path;
use std::process::Command;

const SEEDS: u64 = 24;

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Writes `rust_<type>_<seed>.bin` for every type and seed.
fn write_rust_bytes(dir: &Path) {
    for t in all_random() {
        for seed in 0..SEEDS {
            let bytes = (t.encode)(seed).unwrap_or_else(|e| panic!("{} seed {seed}: {e}", t.name));
            std::fs::write(dir.join(format!("rust_{}_{seed}.bin", t.name)), bytes).expect("write");
        }
    }
}

#[test]
fn c_and_rust_agree_on_every_type() {
    let dir = temp_dir("cross-c");
    write_rust_bytes(&dir);
    let types = tma_lcmgen::load(&lcm_files()).expect("load .lcm files");
    let main = c_harness::program(&types, STRING_PIECES, SEEDS);
    let out = compile_and_run_c(&dir, &main, &[&dir]);
    for t in all_random() {
        for seed in 0..SEEDS {
            let rust = read(&dir, &format!("rust_{}_{seed}.bin", t.name));
            let c = read(&dir, &format!("c_{}_{seed}.bin", t.name));
            let cre = read(&dir, &format!("cre_{}_{seed}.bin", t.name));
            assert_eq!(
                cre, rust,
                "{} seed {seed}: C decoded and re-encoded Rust's bytes differently",
                t.name
            );
            assert_eq!(
                c, rust,
                "{} seed {seed}: C and Rust encode the same value differently",
                t.name
            );
            assert_eq!(
                (t.decodes_to)(&c, seed),
                Ok(true),
                "{} seed {seed}: Rust decodes C's bytes",
                t.name
            );
        }
    }
    // Constants: what C's #define holds is what the generator parsed.
    let mut seen = 0;
    for line in out.lines().filter_map(|l| l.strip_prefix("const ")) {
        let (name, value) = line.split_once(' ').expect("const line");
        let (ty, cname) = name.rsplit_once('.').expect("type.CONST");
        let s = &types.structs[types.index(ty).expect("type")];
        let k = s.consts.iter().find(|k| k.name == cname).expect("const");
        match k.value {
            tma_lcmgen::ast::ConstValue::Int(v) => {
                assert_eq!(value.parse::<i64>(), Ok(v), "{name}")
            }
            tma_lcmgen::ast::ConstValue::Float(v) => {
                assert_eq!(value.parse::<f64>(), Ok(v), "{name}")
            }
        }
        seen += 1;
    }
    assert_eq!(
        seen,
        types.structs.iter().map(|s| s.consts.len()).sum::<usize>()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

const JAVA_ROUNDTRIP: &str = r#"import java.nio.file.*;
import java.io.*;
public class Roundtrip {
    public static void main(String[] a) throws Exception {
        int seeds = Integer.parseInt(a[1]);
        for (int i = 2; i < a.length; i++) {
            Class<?> c = Class.forName(a[i]);
            for (int s = 0; s < seeds; s++) {
                byte[] in = Files.readAllBytes(Paths.get(a[0], "rust_" + a[i] + "_" + s + ".bin"));
                lcm.lcm.LCMEncodable m = (lcm.lcm.LCMEncodable) c.getConstructor(byte[].class).newInstance((Object) in);
                ByteArrayOutputStream out = new ByteArrayOutputStream();
                m.encode(new DataOutputStream(out));
                Files.write(Paths.get(a[0], "jre_" + a[i] + "_" + s + ".bin"), out.toByteArray());
            }
        }
    }
}
"#;

const LCM_JAR: &str = "/usr/share/java/lcm.jar";

#[test]
fn java_decodes_rust_bytes_and_rust_decodes_java_bytes() {
    let dir = temp_dir("cross-java");
    write_rust_bytes(&dir);
    let src = dir.join("src");
    run(Command::new("lcm-gen")
        .arg("-j")
        .arg("--jpath")
        .arg(&src)
        .args(lcm_files()));
    std::fs::write(src.join("Roundtrip.java"), JAVA_ROUNDTRIP).expect("write java");
    let mut java_files = Vec::new();
    let mut stack = vec![src.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("list java").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "java") {
                java_files.push(p);
            }
        }
    }
    let classes = dir.join("classes");
    run(Command::new("javac")
        .arg("-nowarn")
        .arg("-cp")
        .arg(LCM_JAR)
        .arg("-d")
        .arg(&classes)
        .args(&java_files));
    let cp = format!("{LCM_JAR}:{}", classes.display());
    let names: Vec<&str> = all_random().iter().map(|t| t.name).collect();
    run(Command::new("java")
        .arg("-cp")
        .arg(&cp)
        .arg("Roundtrip")
        .arg(&dir)
        .arg(SEEDS.to_string())
        .args(&names));
    for t in all_random() {
        for seed in 0..SEEDS {
            let rust = read(&dir, &format!("rust_{}_{seed}.bin", t.name));
            let java = read(&dir, &format!("jre_{}_{seed}.bin", t.name));
            assert_eq!(
                java, rust,
                "{} seed {seed}: Java decoded and re-encoded Rust's bytes differently",
                t.name
            );
            assert_eq!(
                (t.decodes_to)(&java, seed),
                Ok(true),
                "{} seed {seed}: Rust decodes Java's bytes",
                t.name
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
