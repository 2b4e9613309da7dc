//! Writes the C side of the cross-implementation test: for every type, fill a
//! value from the same SplitMix64 draws as `wire::Random`, encode it with
//! LCM's generated C; decode the Rust-encoded bytes and encode them again.
//! Also prints every constant as C's `#define` sees it.

use super::harness::c_name;
use tma_lcmgen::ast::{ConstValue, Dim, Member, Primitive, Struct, TypeRef};
use tma_lcmgen::Types;

fn c_prim(p: Primitive) -> &'static str {
    match p {
        Primitive::Int8 | Primitive::Boolean => "int8_t",
        Primitive::Int16 => "int16_t",
        Primitive::Int32 => "int32_t",
        Primitive::Int64 => "int64_t",
        Primitive::Float => "float",
        Primitive::Double => "double",
        Primitive::String => "char*",
        Primitive::Byte => "uint8_t",
    }
}

fn c_leaf(m: &Member, expr: &str) -> String {
    match &m.ty {
        TypeRef::Primitive(Primitive::Float) => format!("{expr} = rng_f32();"),
        TypeRef::Primitive(Primitive::Double) => format!("{expr} = rng_f64();"),
        TypeRef::Primitive(Primitive::String) => format!("{expr} = rng_string();"),
        TypeRef::Primitive(Primitive::Boolean) => format!("{expr} = (int8_t)(rng_next() & 1);"),
        TypeRef::Primitive(p) => format!("{expr} = ({})rng_next();", c_prim(*p)),
        TypeRef::Struct(n) => format!("fill_{}(&{expr});", c_name(n)),
    }
}

/// Fill statements for one member: C uses a pointer per level once any dimension is variable.
fn c_fill(m: &Member, level: usize, expr: &str) -> String {
    let Some(d) = m.dims.get(level) else {
        return c_leaf(m, expr);
    };
    let n = match d {
        Dim::Const { size, .. } => size.to_string(),
        Dim::Var(v) => format!("v->{v}"),
    };
    let alloc = if m.dims.iter().any(|d| matches!(d, Dim::Var(_))) {
        format!("{expr} = malloc(sizeof(*{expr}) * ({n}) + 1); ")
    } else {
        String::new()
    };
    let inner = c_fill(m, level + 1, &format!("{expr}[i{level}]"));
    format!("{alloc}for (int i{level} = 0; i{level} < {n}; i{level}++) {{ {inner} }}")
}

fn fill_fn(s: &Struct) -> String {
    let c = c_name(&s.full_name());
    let mut body = String::new();
    for m in &s.members {
        let stmt = match &m.ty {
            TypeRef::Primitive(p) if s.is_size_field(&m.name) => {
                format!("v->{} = ({})(rng_next() % 4);", m.name, c_prim(*p))
            }
            _ => c_fill(m, 0, &format!("v->{}", m.name)),
        };
        body += &format!("    {stmt}\n");
    }
    format!("static void fill_{c}({c} *v) {{\n{body}}}\n")
}

fn c_string_literal(s: &str) -> String {
    let escaped: String = s.bytes().map(|b| format!("\\{b:03o}")).collect();
    format!("\"{escaped}\"")
}

const PRELUDE: &str = r#"#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
static uint64_t rng_state;
static uint64_t rng_next(void) {
    rng_state += 0x9E3779B97F4A7C15ULL;
    uint64_t z = rng_state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static float rng_f32(void) { uint32_t b = (uint32_t)rng_next(); float f; memcpy(&f, &b, 4); return isnan(f) ? 0.5f : f; }
static double rng_f64(void) { uint64_t b = rng_next(); double f; memcpy(&f, &b, 8); return isnan(f) ? 0.5 : f; }
static char *rng_string(void) {
    uint64_t n = rng_next() % 6;
    char *s = calloc(1, 6 * 4 + 1);
    for (uint64_t i = 0; i < n; i++) strcat(s, PIECES[rng_next() % NPIECES]);
    return s;
}
static void die(const char *what, const char *path) { fprintf(stderr, "%s: %s\n", what, path); exit(1); }
static unsigned char *read_file(const char *path, int *len) {
    FILE *f = fopen(path, "rb");
    if (!f) die("cannot open", path);
    fseek(f, 0, SEEK_END); *len = (int)ftell(f); fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc(*len + 1);
    if (fread(buf, 1, *len, f) != (size_t)*len) die("cannot read", path);
    fclose(f);
    return buf;
}
static void write_file(const char *path, const void *buf, int len) {
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(buf, 1, len, f) != (size_t)len) die("cannot write", path);
    fclose(f);
}
"#;

fn run_fn(s: &Struct) -> String {
    let (full, c) = (s.full_name(), c_name(&s.full_name()));
    format!(
        r#"static void run_{c}(const char *dir, int seeds) {{
    char path[4096];
    for (int seed = 0; seed < seeds; seed++) {{
        {c} v; memset(&v, 0, sizeof v); rng_state = (uint64_t)seed; fill_{c}(&v);
        int n = {c}_encoded_size(&v); void *buf = malloc(n + 1);
        snprintf(path, sizeof path, "%s/c_{full}_%d.bin", dir, seed);
        if ({c}_encode(buf, 0, n, &v) != n) die("encode failed", path);
        write_file(path, buf, n);
        snprintf(path, sizeof path, "%s/rust_{full}_%d.bin", dir, seed);
        int len; unsigned char *in = read_file(path, &len);
        {c} d; memset(&d, 0, sizeof d);
        if ({c}_decode(in, 0, len, &d) != len) die("C cannot decode the Rust bytes", path);
        n = {c}_encoded_size(&d); buf = malloc(n + 1);
        if ({c}_encode(buf, 0, n, &d) != n) die("re-encode failed", path);
        snprintf(path, sizeof path, "%s/cre_{full}_%d.bin", dir, seed);
        write_file(path, buf, n);
        {c}_decode_cleanup(&d);
    }}
}}
"#
    )
}

fn print_consts(s: &Struct) -> String {
    let prefix = c_name(&s.full_name()).to_ascii_uppercase();
    s.consts
        .iter()
        .map(|k| {
            let (fmt, cast) = match k.value {
                ConstValue::Int(_) => ("%lld", "long long"),
                ConstValue::Float(_) => ("%.17g", "double"),
            };
            format!(
                "    printf(\"const {}.{} {fmt}\\n\", ({cast})({prefix}_{}));\n",
                s.full_name(),
                k.name,
                k.name
            )
        })
        .collect()
}

/// The whole C program: `main DIR` writes `c_*` and `cre_*` files for `seeds` seeds.
pub fn program(types: &Types, pieces: &[&str], seeds: u64) -> String {
    let mut out = String::new();
    for s in &types.structs {
        out += &format!("#include \"{}.h\"\n", c_name(&s.full_name()));
    }
    let lits: Vec<String> = pieces.iter().map(|p| c_string_literal(p)).collect();
    out += &format!("static const char *PIECES[] = {{{}}};\n", lits.join(", "));
    out += &format!("#define NPIECES {}\n", pieces.len());
    out += PRELUDE;
    for s in &types.structs {
        let c = c_name(&s.full_name());
        out += &format!("static void fill_{c}({c} *v);\n");
    }
    for s in &types.structs {
        out += &fill_fn(s);
        out += &run_fn(s);
    }
    out += "int main(int argc, char **argv) {\n    if (argc < 2) return 2;\n";
    for s in &types.structs {
        out += &format!("    run_{}(argv[1], {seeds});\n", c_name(&s.full_name()));
        out += &print_consts(s);
    }
    out += "    return 0;\n}\n";
    out
}
