//! Unit tests of the parser's errors, the fingerprint and naming.

use crate::ast::{ConstValue, Dim, Primitive, TypeRef};
use crate::{emit_rust, parse, rust_type_name, Types};

fn err(src: &str) -> String {
    match parse("t.lcm", src) {
        Ok(f) => match Types::resolve(vec![f]).and_then(|t| emit_rust(&t)) {
            Ok(_) => panic!("accepted: {src}"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

#[test]
fn missing_semicolon_names_line_and_expected_token() {
    let e = err("package p;\nstruct a_t {\n  int32_t x\n}\n");
    assert_eq!(
        e,
        "t.lcm:4: expected `;` or `,` after the member, found `}`"
    );
}

#[test]
fn end_of_file_inside_a_struct() {
    assert_eq!(
        err("struct a_t {\n  int32_t x;\n"),
        "t.lcm:2: expected a member or `}`, found end of file"
    );
}

#[test]
fn top_level_garbage() {
    assert_eq!(
        err("package p;\n\nstruc a_t {}"),
        "t.lcm:3: expected `package` or `struct`, found `struc`"
    );
    assert_eq!(
        err("package p\nstruct a_t {}"),
        "t.lcm:2: expected `;`, found `struct`"
    );
    assert!(err("enum e { A }").starts_with("t.lcm:1: enums are not supported"));
}

#[test]
fn array_size_errors() {
    let e = err("struct a_t {\n  double x[n];\n}");
    assert_eq!(
        e,
        "t.lcm:2: unknown array size `n`: sizes must be declared before the array"
    );
    let e = err("struct a_t {\n  double n;\n  double x[n];\n}");
    assert_eq!(e, "t.lcm:3: array size `n` must be a scalar integer member");
    let e = err("struct a_t {\n  int32_t n[2];\n  double x[n];\n}");
    assert_eq!(e, "t.lcm:3: array size `n` must be a scalar integer member");
    assert_eq!(
        err("struct a_t { double x[0]; }"),
        "t.lcm:1: expected a positive array size, found `0`"
    );
    let e = err("struct a_t { double x[]; }");
    assert_eq!(
        e,
        "t.lcm:1: expected an array size (a number or an earlier integer member), found `]`"
    );
    assert_eq!(
        err("struct a_t { double x[3; }"),
        "t.lcm:1: expected `]`, found `;`"
    );
}

#[test]
fn const_errors() {
    let e = err("struct a_t {\n  const string S = 1;\n}");
    assert_eq!(e, "t.lcm:2: expected a const type (int8_t, int16_t, int32_t, int64_t, float, double), found `string`");
    assert_eq!(
        err("struct a_t { const int8_t A = 128; }"),
        "t.lcm:1: value 128 is out of range for int8_t"
    );
    assert_eq!(
        err("struct a_t { const int32_t A = 1.5; }"),
        "t.lcm:1: expected an integer value, found `1.5`"
    );
    assert_eq!(
        err("struct a_t { const float A = 1e39; }"),
        "t.lcm:1: value 1e39 is out of range for float"
    );
    assert_eq!(
        err("struct a_t { const double A 1; }"),
        "t.lcm:1: expected `=`, found `1`"
    );
}

#[test]
fn name_errors() {
    assert!(err("struct a_t { int32_t x; double x; }").contains("duplicate member name `x`"));
    assert!(
        err("struct a_t { int32_t X; const int8_t X = 1; }").contains("duplicate member name `X`")
    );
    assert_eq!(
        err("struct a_t { int32_t 9x; }"),
        "t.lcm:1: expected a member name ([A-Za-z_][A-Za-z0-9_]*), found `9x`"
    );
    assert_eq!(
        err("struct a_t {\n int32_t self;\n}"),
        "t.lcm:2: member name `self` is reserved in Rust"
    );
}

#[test]
fn resolve_errors() {
    let e = err("package p;\nstruct a_t {\n  b_t inner;\n}");
    assert_eq!(
        e,
        "t.lcm:3: unknown type `p.b_t` (no .lcm file given defines it)"
    );
    let e = err("struct a_t { a_t again; }");
    assert_eq!(
        e,
        "t.lcm:1: type a_t contains itself outside a variable-length array"
    );
    let files = vec![
        parse("a.lcm", "struct a_t {}").unwrap(),
        parse("b.lcm", "struct a_t {}").unwrap(),
    ];
    assert_eq!(
        Types::resolve(files).unwrap_err().to_string(),
        "b.lcm:1: type a_t is also defined in a.lcm"
    );
    assert!(err("struct a_t {}\nstruct a {}").contains("both become Rust type A"));
}

#[test]
fn unterminated_comment() {
    assert_eq!(
        err("struct a_t {\n/* x\n"),
        "t.lcm:2: expected `*/` to close the comment opened here, found end of file"
    );
}

#[test]
fn a_recursive_type_through_a_variable_array_is_fine() {
    let f = parse("t.lcm", "struct tree_t { int32_t n; tree_t kids[n]; }").unwrap();
    let t = Types::resolve(vec![f]).unwrap();
    assert_eq!(t.min_sizes, [4]);
    assert!(emit_rust(&t)
        .unwrap()
        .contains("pub kids: ::std::vec::Vec<crate::Tree>"));
}

const DRAKE_STATUS: &str = "package drake;
struct lcmt_iiwa_status {
  int64_t utime;
  int32_t num_joints;
  double joint_position_measured[num_joints];
  double joint_velocity_estimated[num_joints];
  double joint_position_commanded[num_joints];
  double joint_position_ipo[num_joints];
  double joint_torque_measured[num_joints];
  double joint_torque_commanded[num_joints];
  double joint_torque_external[num_joints];
}";

#[test]
fn fingerprints_match_the_drake_test_vectors() {
    let cmd = "package drake; struct lcmt_iiwa_command { int64_t utime; int32_t num_joints;
        double joint_position[num_joints]; int32_t num_torques; double joint_torque[num_torques]; }";
    let files = vec![
        parse("c.lcm", cmd).unwrap(),
        parse("s.lcm", DRAKE_STATUS).unwrap(),
    ];
    let t = Types::resolve(files).unwrap();
    assert_eq!(t.fingerprints, [0xddc7c7738c815334, 0xf16fb804284abca3]);
}

#[test]
fn fingerprint_ignores_names_comments_and_consts_but_not_members() {
    let fp = |src: &str| {
        Types::resolve(vec![parse("t.lcm", src).unwrap()])
            .unwrap()
            .fingerprints[0]
    };
    let base = fp("struct a_t { int32_t n; double x[n][3]; }");
    assert_eq!(base, fp("package q; /* doc */ struct b_t { int32_t n; const int8_t K = 1; double x[n][3]; // m\n }"));
    assert_ne!(base, fp("struct a_t { int32_t n; double x[n][4]; }"));
    assert_ne!(base, fp("struct a_t { int32_t n; float x[n][3]; }"));
    assert_ne!(base, fp("struct a_t { int32_t m; double x[m][3]; }"));
    // The literal's spelling is hashed, as lcm-gen does: 3 and 0x3 differ.
    assert_ne!(base, fp("struct a_t { int32_t n; double x[n][0x3]; }"));
}

#[test]
fn members_consts_dims_and_docs_are_parsed() {
    let src = "package tma;\n// The doc.\nstruct a_t {\n  // Count.\n  int16_t n; // trailing\n  \
               double p[n][7], q;\n  pose_t pose;\n  drake.x_t other;\n  const int8_t A = -0x7f, B = 010;\n}";
    let f = parse("t.lcm", src).unwrap();
    let s = &f.structs[0];
    assert_eq!(
        (s.package.as_str(), s.name.as_str(), s.doc.as_slice()),
        ("tma", "a_t", &["The doc.".to_string()][..])
    );
    assert_eq!(s.members[0].doc, ["Count.", "trailing"]);
    assert_eq!(
        s.members[1].dims,
        [
            Dim::Var("n".into()),
            Dim::Const {
                size: 7,
                text: "7".into()
            }
        ]
    );
    assert_eq!(
        (s.members[2].name.as_str(), s.members[2].dims.len()),
        ("q", 0)
    );
    assert_eq!(s.members[3].ty, TypeRef::Struct("tma.pose_t".into()));
    assert_eq!(s.members[4].ty, TypeRef::Struct("drake.x_t".into()));
    assert_eq!(s.consts[0].value, ConstValue::Int(-127));
    assert_eq!(
        (s.consts[1].ty, s.consts[1].value),
        (Primitive::Int8, ConstValue::Int(8))
    );
}

#[test]
fn rust_names() {
    assert_eq!(rust_type_name("heartbeat_t"), "Heartbeat");
    assert_eq!(rust_type_name("lcmt_iiwa_status"), "LcmtIiwaStatus");
    assert_eq!(rust_type_name("task_request_t"), "TaskRequest");
    assert_eq!(rust_type_name("_t"), "T");
    let t = Types::resolve(vec![parse("t.lcm", "struct a_t { int32_t type; }").unwrap()]).unwrap();
    assert!(emit_rust(&t).unwrap().contains("pub r#type: i32,"));
}

#[test]
fn comments_become_docs_with_markdown_escaped_outside_code() {
    let t = Types::resolve(vec![parse(
        "t.lcm",
        "struct a_t {\n // m[u][v] on <ARM>, `a[b]`\n int8_t x; }",
    )
    .unwrap()])
    .unwrap();
    let out = emit_rust(&t).unwrap();
    assert!(
        out.contains(r#"#[doc = " m\\[u\\]\\[v\\] on \\<ARM\\>, `a[b]`"]"#),
        "{out}"
    );
}
