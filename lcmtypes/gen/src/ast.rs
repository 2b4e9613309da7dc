//! The parsed form of `.lcm` files: what the parser produces and the emitter reads.

/// One LCM primitive type, as spelled in a `.lcm` file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    /// `int8_t`
    Int8,
    /// `int16_t`
    Int16,
    /// `int32_t`
    Int32,
    /// `int64_t`
    Int64,
    /// `float` (IEEE 754 single)
    Float,
    /// `double` (IEEE 754 double)
    Double,
    /// `string` (int32 length including the NUL, bytes, NUL)
    String,
    /// `boolean` (one byte, 0 or 1)
    Boolean,
    /// `byte` (one unsigned byte)
    Byte,
}

impl Primitive {
    /// Every primitive, for lookups by name.
    pub const ALL: [Primitive; 9] = [
        Primitive::Int8,
        Primitive::Int16,
        Primitive::Int32,
        Primitive::Int64,
        Primitive::Float,
        Primitive::Double,
        Primitive::String,
        Primitive::Boolean,
        Primitive::Byte,
    ];

    /// The LCM spelling, which is also what the fingerprint hashes.
    pub fn lcm_name(self) -> &'static str {
        match self {
            Primitive::Int8 => "int8_t",
            Primitive::Int16 => "int16_t",
            Primitive::Int32 => "int32_t",
            Primitive::Int64 => "int64_t",
            Primitive::Float => "float",
            Primitive::Double => "double",
            Primitive::String => "string",
            Primitive::Boolean => "boolean",
            Primitive::Byte => "byte",
        }
    }

    /// Looks a primitive up by its LCM spelling.
    pub fn from_lcm_name(name: &str) -> Option<Primitive> {
        Primitive::ALL.into_iter().find(|p| p.lcm_name() == name)
    }

    /// Whether LCM allows a member of this type as an array size.
    pub fn is_integer(self) -> bool {
        matches!(
            self,
            Primitive::Int8 | Primitive::Int16 | Primitive::Int32 | Primitive::Int64
        )
    }

    /// The fewest bytes one value takes on the wire (a string is at least length + NUL).
    pub fn min_size(self) -> usize {
        match self {
            Primitive::Int8 | Primitive::Boolean | Primitive::Byte => 1,
            Primitive::Int16 => 2,
            Primitive::Int32 | Primitive::Float => 4,
            Primitive::Int64 | Primitive::Double => 8,
            Primitive::String => 5,
        }
    }
}

/// The type of a member: a primitive or another struct, by full name `package.name`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TypeRef {
    /// One of LCM's built-in types.
    Primitive(Primitive),
    /// A struct type, fully qualified (`tma.pose_t`, or just `pose_t` with no package).
    Struct(String),
}

/// One array dimension of a member.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Dim {
    /// A size fixed in the definition; `text` is the spelling the fingerprint hashes.
    Const {
        /// The number of elements.
        size: usize,
        /// The literal as written (`7`, `0x7`).
        text: String,
    },
    /// A size held by an earlier integer member of the same struct.
    Var(String),
}

impl Dim {
    /// The size string the fingerprint hashes.
    pub fn size_text(&self) -> &str {
        match self {
            Dim::Const { text, .. } => text,
            Dim::Var(name) => name,
        }
    }
}

/// A data member of a struct.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Member name, as in the `.lcm` file.
    pub name: String,
    /// Element type.
    pub ty: TypeRef,
    /// Array dimensions, outermost first; empty for a scalar.
    pub dims: Vec<Dim>,
    /// Comments written just before the member (or after it on the same line).
    pub doc: Vec<String>,
    /// Line of the member name.
    pub line: usize,
}

/// The value of a `const` member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConstValue {
    /// An integer constant, range-checked against its type.
    Int(i64),
    /// A floating-point constant.
    Float(f64),
}

/// A `const` member: part of the API, not of the wire format or the fingerprint.
#[derive(Debug, Clone, PartialEq)]
pub struct Const {
    /// Constant name.
    pub name: String,
    /// Its type (an integer or floating-point primitive).
    pub ty: Primitive,
    /// Its value.
    pub value: ConstValue,
    /// Comments written just before it (or after it on the same line).
    pub doc: Vec<String>,
}

/// One `struct` of a `.lcm` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Struct {
    /// Package from the last `package` statement ("" without one).
    pub package: String,
    /// Short name as written (`heartbeat_t`).
    pub name: String,
    /// Data members in wire order.
    pub members: Vec<Member>,
    /// Constants in declaration order.
    pub consts: Vec<Const>,
    /// Comments written just before `struct`.
    pub doc: Vec<String>,
    /// File the struct came from.
    pub file: String,
    /// Line of the struct name.
    pub line: usize,
}

impl Struct {
    /// Full LCM name, `package.name` (just `name` without a package).
    pub fn full_name(&self) -> String {
        if self.package.is_empty() {
            self.name.clone()
        } else {
            format!("{}.{}", self.package, self.name)
        }
    }

    /// Whether `member` sizes some array of this struct (so it must stay consistent with it).
    pub fn is_size_field(&self, member: &str) -> bool {
        self.members.iter().any(|m| {
            m.dims
                .iter()
                .any(|d| matches!(d, Dim::Var(v) if v == member))
        })
    }
}

/// The parse of one `.lcm` file.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// Path as given to the parser, used in error messages.
    pub path: String,
    /// Structs in file order.
    pub structs: Vec<Struct>,
}
