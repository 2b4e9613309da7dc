//! The file-level import graph of a crate's `src/` tree and its cycles
//! (see `no_import_cycles.rs` for the rules): [`crate_graph`],
//! [`crate_cycles`], [`members`].

mod graph;
mod lex;
mod scan;

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use graph::{edges, is_mod_rs, load, Tree};

/// Tarjan's strongly connected components of more than one node.
fn components(
    nodes: &BTreeSet<PathBuf>,
    adj: &BTreeMap<PathBuf, Vec<PathBuf>>,
) -> Vec<Vec<PathBuf>> {
    struct T<'a> {
        adj: &'a BTreeMap<PathBuf, Vec<PathBuf>>,
        index: BTreeMap<PathBuf, usize>,
        low: BTreeMap<PathBuf, usize>,
        stack: Vec<PathBuf>,
        on: BTreeSet<PathBuf>,
        out: Vec<Vec<PathBuf>>,
    }
    fn visit(t: &mut T, v: &PathBuf) {
        let n = t.index.len();
        t.index.insert(v.clone(), n);
        t.low.insert(v.clone(), n);
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        for w in t.adj.get(v).cloned().unwrap_or_default() {
            if !t.index.contains_key(&w) {
                visit(t, &w);
                let l = t.low[v].min(t.low[&w]);
                t.low.insert(v.clone(), l);
            } else if t.on.contains(&w) {
                let l = t.low[v].min(t.index[&w]);
                t.low.insert(v.clone(), l);
            }
        }
        if t.low[v] == t.index[v] {
            let mut c = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(&w);
                let done = w == *v;
                c.push(w);
                if done {
                    break;
                }
            }
            if c.len() > 1 {
                c.sort();
                t.out.push(c);
            }
        }
    }
    let mut t = T {
        adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in nodes {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

/// Cycles of one component that together cover its edges: for every edge
/// u → v, u → v and the shortest way back to u.
fn cycles_of(comp: &[PathBuf], adj: &BTreeMap<PathBuf, Vec<PathBuf>>) -> BTreeSet<Vec<PathBuf>> {
    let inside: BTreeSet<&PathBuf> = comp.iter().collect();
    let mut out = BTreeSet::new();
    for u in comp {
        for v in adj
            .get(u)
            .into_iter()
            .flatten()
            .filter(|v| inside.contains(v))
        {
            let mut back: BTreeMap<PathBuf, PathBuf> = BTreeMap::new();
            let mut queue = VecDeque::from([v.clone()]);
            while let Some(x) = queue.pop_front() {
                if x == *u {
                    break;
                }
                for y in adj.get(&x).into_iter().flatten() {
                    if inside.contains(y) && !back.contains_key(y) && y != v {
                        back.insert(y.clone(), x.clone());
                        queue.push_back(y.clone());
                    }
                }
            }
            let mut path = vec![u.clone()];
            let mut x = u.clone();
            while x != *v {
                let Some(p) = back.get(&x) else { break };
                x = p.clone();
                path.push(x.clone());
            }
            path.reverse(); // v … u
            let mut cycle = vec![u.clone()];
            cycle.extend(path.into_iter().filter(|p| p != u));
            let start = (0..cycle.len()).min_by_key(|&k| &cycle[k]).unwrap_or(0);
            cycle.rotate_left(start);
            out.insert(cycle);
        }
    }
    out
}

/// The crate roots under `src/`: `lib.rs`, `main.rs`, `bin/*.rs`, `bin/*/main.rs`.
fn roots(src: &Path) -> Vec<PathBuf> {
    let mut r: Vec<PathBuf> = ["lib.rs", "main.rs"].iter().map(|f| src.join(f)).collect();
    if let Ok(bins) = std::fs::read_dir(src.join("bin")) {
        for b in bins.flatten() {
            let p = b.path();
            r.push(if p.is_dir() { p.join("main.rs") } else { p });
        }
    }
    r.retain(|p| p.is_file());
    r.sort();
    r
}

/// The import cycles of the crate whose sources are in `src`, as report lines
/// (`a.rs → b.rs → a.rs`, then the reference behind each edge), paths relative to `src`.
pub(crate) fn crate_cycles(src: &Path) -> Vec<String> {
    crate_graph(src).2
}

/// The files and edges of the crate whose sources are in `src`, and its
/// import cycles (see [`crate_cycles`]).
pub(crate) fn crate_graph(src: &Path) -> (usize, usize, Vec<String>) {
    let (mut files, mut edge_count, mut lines) = (0, 0, Vec::new());
    for root in roots(src) {
        let mut tree = Tree::default();
        load(&mut tree, &root, Vec::new(), None, is_mod_rs(&root, true));
        let e = edges(&tree);
        files += tree.files.len();
        edge_count += e.len();
        let mut adj: BTreeMap<PathBuf, Vec<PathBuf>> = BTreeMap::new();
        for (a, b) in e.keys() {
            adj.entry(a.clone()).or_default().push(b.clone());
        }
        let nodes: BTreeSet<PathBuf> = tree.files.iter().map(|f| f.node.clone()).collect();
        let rel = |p: &Path| p.strip_prefix(src).unwrap_or(p).display().to_string();
        for comp in components(&nodes, &adj) {
            for cycle in cycles_of(&comp, &adj) {
                let mut names: Vec<String> = cycle.iter().map(|p| rel(p)).collect();
                names.push(rel(&cycle[0]));
                let mut line = names.join(" → ");
                for k in 0..cycle.len() {
                    let (a, b) = (&cycle[k], &cycle[(k + 1) % cycle.len()]);
                    if let Some(why) = e.get(&(a.clone(), b.clone())) {
                        let why = why.replace(&format!("{}/", src.display()), "");
                        let _ = write!(line, "\n      {why}");
                    }
                }
                if !lines.contains(&line) {
                    lines.push(line);
                }
            }
        }
    }
    (files, edge_count, lines)
}

/// The workspace's member directories, from its `Cargo.toml`.
pub(crate) fn members(root: &Path) -> Vec<PathBuf> {
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).expect("workspace Cargo.toml");
    let list = manifest
        .split_once("members")
        .and_then(|(_, rest)| rest.split_once('['))
        .and_then(|(_, rest)| rest.split_once(']'))
        .map(|(list, _)| list)
        .unwrap_or("");
    list.split('"')
        .skip(1)
        .step_by(2)
        .map(|m| root.join(m))
        .collect()
}
