//! No crate of the workspace has a file-level import cycle.
//!
//! For every crate's `src/` tree (its `lib.rs`, `main.rs` and `src/bin/*`
//! roots) the graph "file A uses file B" is built from the code with
//! comments and strings removed: `use` trees and paths that start with
//! `crate::`, `self::`, `super::` or the name of a child module, each
//! resolved through the module tree (`mod x;`, `#[path]`) to the file of the
//! deepest module it names. A `mod x;` declaration is not an edge (a parent
//! owning its children is not a use); a `super::` path is one, to the
//! parent's file; a test module (`mod tests;`, or `#[cfg(test)] #[path =
//! "x_tests.rs"]`) is part of the file that declares it, while a
//! `#[cfg(test)]` helper module of its own stays a file. The cycles are the
//! strongly connected components (Tarjan) of more than one file, each
//! listed as cycles `a.rs → b.rs → a.rs` that together cover its edges,
//! with the reference behind every edge.
//!
//! Why: files that use each other are one concept spread over several
//! files; neither can be read, tested or moved without the other.

mod import_cycles;

use import_cycles::{crate_cycles, crate_graph, members};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[test]
fn no_crate_has_a_file_level_import_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .to_path_buf();
    let (mut report, mut summary) = (String::new(), String::new());
    let mut count = 0;
    for m in members(&root) {
        let (files, edges, cycles) = crate_graph(&m.join("src"));
        let name = m.strip_prefix(&root).unwrap_or(&m).display().to_string();
        let _ = writeln!(
            summary,
            "{name}/src: {files} files, {edges} uses, {} cycle(s)",
            cycles.len()
        );
        if !cycles.is_empty() {
            let _ = writeln!(report, "{name}/src: {} cycle(s)", cycles.len());
            for c in &cycles {
                let _ = writeln!(report, "  {c}");
            }
            count += cycles.len();
        }
    }
    eprintln!("{summary}");
    assert!(count == 0, "{count} file-level import cycle(s):\n{report}");
}

/// A temporary source tree, removed on drop.
struct TempTree(PathBuf);

impl TempTree {
    fn new(name: &str, files: &[(&str, &str)]) -> TempTree {
        let dir = std::env::temp_dir().join(format!("tma-cycles-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (path, text) in files {
            let p = dir.join(path);
            std::fs::create_dir_all(p.parent().expect("a parent")).expect("mkdir");
            std::fs::write(p, text).expect("write");
        }
        TempTree(dir)
    }
}

impl Drop for TempTree {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn three_files_using_each_other_in_a_ring_are_a_cycle() {
    let t = TempTree::new(
        "ring",
        &[
            ("lib.rs", "pub mod a;\npub mod b;\npub mod c;\n"),
            ("a.rs", "use crate::b::B;\npub struct A;\n"),
            ("b.rs", "pub struct B(pub crate::c::C);\n"),
            (
                "c/mod.rs",
                "// use crate::b; (a comment)\nuse super::a::A;\npub struct C;\n",
            ),
        ],
    );
    let cycles = crate_cycles(&t.0);
    assert_eq!(cycles.len(), 1, "{cycles:#?}");
    let first = cycles[0].lines().next().unwrap_or_default();
    assert_eq!(first, "a.rs → b.rs → c/mod.rs → a.rs");
    assert!(
        cycles[0].contains("c/mod.rs:2 `super::a::A`"),
        "{}",
        cycles[0]
    );
}

#[test]
fn declarations_strings_tests_and_defining_files_are_no_cycle() {
    let t = TempTree::new(
        "clean",
        &[
            // lib.rs owns its children (`mod`) and re-exports a leaf.
            (
                "lib.rs",
                "pub mod a;\npub mod b;\npub use b::B;\nconst S: &str = \"crate::a::X\";\n",
            ),
            (
                "a.rs",
                "use crate::b::B;\n#[cfg(test)]\n#[path = \"a_tests.rs\"]\nmod tests;\n",
            ),
            (
                "b.rs",
                "pub struct B;\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
            ),
            // A test file is part of a.rs, so its `super::` is no edge.
            ("a_tests.rs", "use super::*;\nuse crate::b::B;\n"),
        ],
    );
    assert!(crate_cycles(&t.0).is_empty());
    // A test module's uses count as its parent's: b.rs → a.rs closes a cycle.
    std::fs::write(
        t.0.join("b.rs"),
        "pub struct B;\n#[cfg(test)]\n#[path = \"b_tests.rs\"]\nmod tests;\n",
    )
    .expect("write");
    std::fs::write(t.0.join("b_tests.rs"), "use crate::a;\n").expect("write");
    let cycles = crate_cycles(&t.0);
    assert_eq!(cycles.len(), 1, "{cycles:#?}");
    assert!(cycles[0].starts_with("a.rs → b.rs → a.rs"), "{}", cycles[0]);
    // A child using its parent's re-export through `super::` is an edge to the parent.
    let t = TempTree::new(
        "parent",
        &[
            ("lib.rs", "pub mod p;\n"),
            (
                "p/mod.rs",
                "mod error;\nmod x;\npub use error::E;\npub use x::X;\n",
            ),
            ("p/error.rs", "pub struct E;\n"),
            ("p/x.rs", "use super::E;\npub struct X;\n"),
        ],
    );
    let cycles = crate_cycles(&t.0);
    assert_eq!(cycles.len(), 1, "{cycles:#?}");
    assert!(
        cycles[0].starts_with("p/mod.rs → p/x.rs → p/mod.rs"),
        "{}",
        cycles[0]
    );
}
