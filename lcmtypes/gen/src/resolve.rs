//! Cross-file checks and the per-type numbers the emitter needs: fingerprints
//! exactly as `lcm-gen` computes them, and the minimum encoded size.

use crate::ast::{Dim, File, Struct, TypeRef};
use crate::error::Error;

/// A checked set of structs from all files: every referenced type exists.
#[derive(Debug, Clone)]
pub struct Types {
    /// Structs sorted by full name.
    pub structs: Vec<Struct>,
    /// `fingerprints[i]` is the wire fingerprint of `structs[i]`.
    pub fingerprints: Vec<u64>,
    /// `min_sizes[i]` is the fewest bytes `structs[i]` takes without its fingerprint.
    pub min_sizes: Vec<usize>,
    /// Rust path of the module the output is `include!`d in (`crate`, the default,
    /// or e.g. `crate::fixtures`); the runtime is always expected at `crate`.
    pub rust_root: String,
}

impl Types {
    /// Checks references between the files and computes fingerprints and sizes.
    pub fn resolve(files: Vec<File>) -> Result<Types, Error> {
        let mut structs: Vec<Struct> = files.into_iter().flat_map(|f| f.structs).collect();
        structs.sort_by_key(|s| s.full_name());
        for w in structs.windows(2) {
            if w[0].full_name() == w[1].full_name() {
                let msg = format!("type {} is also defined in {}", w[1].full_name(), w[0].file);
                return Err(Error::new(&w[1].file, w[1].line, msg));
            }
        }
        let mut types = Types {
            structs,
            fingerprints: Vec::new(),
            min_sizes: Vec::new(),
            rust_root: "crate".to_string(),
        };
        for s in &types.structs {
            for m in &s.members {
                if let TypeRef::Struct(name) = &m.ty {
                    if types.index(name).is_none() {
                        let msg = format!("unknown type `{name}` (no .lcm file given defines it)");
                        return Err(Error::new(&s.file, m.line, msg));
                    }
                }
            }
        }
        types.fingerprints = (0..types.structs.len())
            .map(|i| types.fingerprint(i, &mut Vec::new()))
            .collect();
        let mut sizes = vec![None; types.structs.len()];
        for i in 0..types.structs.len() {
            types.min_size(i, &mut sizes, &mut Vec::new())?;
        }
        types.min_sizes = sizes.into_iter().map(|s| s.unwrap_or(0)).collect();
        Ok(types)
    }

    /// Index of the struct with this full name.
    pub fn index(&self, full_name: &str) -> Option<usize> {
        self.structs
            .binary_search_by(|s| s.full_name().as_str().cmp(full_name))
            .ok()
    }

    /// LCM's recursive fingerprint: base hash plus the members' struct types'
    /// fingerprints (0 for a type already on the stack), rotated left by one.
    fn fingerprint(&self, i: usize, stack: &mut Vec<usize>) -> u64 {
        if stack.contains(&i) {
            return 0;
        }
        stack.push(i);
        let mut h = base_hash(&self.structs[i]) as u64;
        for m in &self.structs[i].members {
            if let TypeRef::Struct(name) = &m.ty {
                let j = self.index(name).unwrap_or(i);
                h = h.wrapping_add(self.fingerprint(j, stack));
            }
        }
        stack.pop();
        h.rotate_left(1)
    }

    /// Minimum wire size: members with only fixed dimensions count fully, variable arrays as empty.
    fn min_size(
        &self,
        i: usize,
        memo: &mut Vec<Option<usize>>,
        stack: &mut Vec<usize>,
    ) -> Result<usize, Error> {
        if let Some(n) = memo[i] {
            return Ok(n);
        }
        let s = &self.structs[i];
        if stack.contains(&i) {
            let msg = format!(
                "type {} contains itself outside a variable-length array",
                s.full_name()
            );
            return Err(Error::new(&s.file, s.line, msg));
        }
        stack.push(i);
        let mut total = 0usize;
        for m in &s.members {
            if m.dims.iter().any(|d| matches!(d, Dim::Var(_))) {
                continue;
            }
            let elem = match &m.ty {
                TypeRef::Primitive(p) => p.min_size(),
                TypeRef::Struct(name) => {
                    self.min_size(self.index(name).unwrap_or(i), memo, stack)?
                }
            };
            let count = m.dims.iter().fold(1usize, |acc, d| match d {
                Dim::Const { size, .. } => acc.saturating_mul(*size),
                Dim::Var(_) => 0,
            });
            total = total.saturating_add(elem.saturating_mul(count));
        }
        stack.pop();
        memo[i] = Some(total);
        Ok(total)
    }
}

fn hash_update(v: i64, c: i8) -> i64 {
    (v.wrapping_shl(8) ^ (v >> 55)).wrapping_add(c as i64)
}

fn hash_string(v: i64, s: &str) -> i64 {
    // lcm-gen passes strlen and each char through a (signed) `char`.
    let v = hash_update(v, s.len() as u8 as i8);
    s.bytes().fold(v, |v, b| hash_update(v, b as i8))
}

/// The struct's own hash (`lcm_struct_hash` in lcm-gen): member names, primitive
/// type names and dimensions; the struct's name and its constants are not part of it.
pub fn base_hash(s: &Struct) -> i64 {
    let mut v: i64 = 0x1234_5678;
    for m in &s.members {
        v = hash_string(v, &m.name);
        if let TypeRef::Primitive(p) = m.ty {
            v = hash_string(v, p.lcm_name());
        }
        v = hash_update(v, m.dims.len() as u8 as i8);
        for d in &m.dims {
            v = hash_update(v, if matches!(d, Dim::Const { .. }) { 0 } else { 1 });
            v = hash_string(v, d.size_text());
        }
    }
    v
}
