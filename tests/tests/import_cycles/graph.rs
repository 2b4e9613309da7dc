//! A crate root's module tree (`mod x;` and `#[path]` resolved to files,
//! test modules folded into the file that declares them) and its edges
//! "file A uses file B".

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::lex::lex;
use super::scan::{scan, Scan};

/// One source file of a crate's module tree.
pub(crate) struct SourceFile {
    pub(crate) path: PathBuf,
    /// Its module, below the crate root.
    pub(crate) module: Vec<String>,
    /// The file it counts as (its declaring file for a test module).
    pub(crate) node: PathBuf,
    pub(crate) scan: Scan,
}

/// The module tree of one crate root.
#[derive(Default)]
pub(crate) struct Tree {
    /// Module path → the node file it lives in.
    pub(crate) modules: BTreeMap<Vec<String>, PathBuf>,
    pub(crate) files: Vec<SourceFile>,
}

/// Whether `path` owns the directory it is in (a crate root or `mod.rs`), so
/// its `mod x;` files are next to it rather than in a folder of its name.
pub(crate) fn is_mod_rs(path: &Path, root: bool) -> bool {
    root || path.file_name().is_some_and(|n| n == "mod.rs")
}

/// Reads `path` as module `module` and, recursively, every file module it declares.
pub(crate) fn load(
    tree: &mut Tree,
    path: &Path,
    module: Vec<String>,
    node: Option<PathBuf>,
    mod_rs: bool,
) {
    let Ok(src) = std::fs::read_to_string(path) else {
        return; // a declared file that is not there (generated, another platform)
    };
    if tree.files.iter().any(|f| f.path == path) {
        return;
    }
    // Below a test module everything is test code of the same file.
    let merged = node.is_some();
    let node = node.unwrap_or_else(|| path.to_path_buf());
    let scan = scan(&lex(&src));
    tree.modules.insert(module.clone(), node.clone());
    for inline in &scan.inline_mods {
        tree.modules
            .insert([module.clone(), inline.clone()].concat(), node.clone());
    }
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let own = if mod_rs {
        dir.clone()
    } else {
        dir.join(path.file_stem().unwrap_or_default())
    };
    let decls = scan.decls.clone();
    tree.files.push(SourceFile {
        path: path.to_path_buf(),
        module: module.clone(),
        node: node.clone(),
        scan,
    });
    for d in decls {
        let inline_dir = d.inline.iter().fold(own.clone(), |p, m| p.join(m));
        let (file, child_mod_rs) = match &d.path_attr {
            Some(p) if d.inline.is_empty() => (dir.join(p), true),
            Some(p) => (inline_dir.join(p), true),
            None => {
                let flat = inline_dir.join(format!("{}.rs", d.name));
                if flat.exists() {
                    (flat, false)
                } else {
                    (inline_dir.join(&d.name).join("mod.rs"), true)
                }
            }
        };
        let child = [module.clone(), d.inline.clone(), vec![d.name.clone()]].concat();
        // `mod tests;` (with or without `#[path]`) and a `#[cfg(test)]
        // #[path = "x_tests.rs"]` file are the declaring file's tests; a
        // `#[cfg(test)] mod helpers;` of their own stays a file of its own.
        let test = merged || d.name == "tests" || (d.test && d.path_attr.is_some());
        load(tree, &file, child, test.then(|| node.clone()), child_mod_rs);
    }
}

/// The edges "file A uses file B" of one tree, each with the first reference behind it.
pub(crate) fn edges(tree: &Tree) -> BTreeMap<(PathBuf, PathBuf), String> {
    let mut out = BTreeMap::new();
    for f in &tree.files {
        for r in &f.scan.refs {
            let here = [f.module.clone(), r.inline.clone()].concat();
            let first = r.segments.first().map(String::as_str).unwrap_or("");
            let mut full = match first {
                "crate" | "$crate" => r.segments[1..].to_vec(),
                "self" | "super" => {
                    let mut base = here.clone();
                    let mut k = 0;
                    if first == "self" {
                        k = 1;
                    }
                    while r.segments.get(k).is_some_and(|s| s == "super") {
                        base.pop();
                        k += 1;
                    }
                    [base, r.segments[k..].to_vec()].concat()
                }
                name => {
                    let child = [here.clone(), vec![name.to_string()]].concat();
                    if !tree.modules.contains_key(&child) {
                        continue; // another crate, or an item of this module
                    }
                    [here.clone(), r.segments.clone()].concat()
                }
            };
            full.retain(|s| s != "self");
            let target = (0..=full.len())
                .rev()
                .find_map(|n| tree.modules.get(&full[..n]));
            if let Some(target) = target {
                if *target != f.node {
                    let why = format!(
                        "{}:{} `{}`",
                        f.path.display(),
                        r.line,
                        r.segments.join("::")
                    );
                    out.entry((f.node.clone(), target.clone())).or_insert(why);
                }
            }
        }
    }
    out
}
