//! [`ObjType`]: the kinds of named model objects the wrapper looks up.

use super::sys;

/// A kind of named object in a model (a subset of `mjtObj`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObjType {
    /// `mjOBJ_BODY`.
    Body,
    /// `mjOBJ_JOINT`.
    Joint,
    /// `mjOBJ_GEOM`.
    Geom,
    /// `mjOBJ_SITE`.
    Site,
    /// `mjOBJ_ACTUATOR`.
    Actuator,
    /// `mjOBJ_EQUALITY`.
    Equality,
}

impl ObjType {
    /// The `mjtObj` value.
    pub(crate) fn raw(self) -> i32 {
        (match self {
            ObjType::Body => sys::mjtObj__mjOBJ_BODY,
            ObjType::Joint => sys::mjtObj__mjOBJ_JOINT,
            ObjType::Geom => sys::mjtObj__mjOBJ_GEOM,
            ObjType::Site => sys::mjtObj__mjOBJ_SITE,
            ObjType::Actuator => sys::mjtObj__mjOBJ_ACTUATOR,
            ObjType::Equality => sys::mjtObj__mjOBJ_EQUALITY,
        }) as i32
    }

    /// Lower-case name for messages.
    pub fn label(self) -> &'static str {
        match self {
            ObjType::Body => "body",
            ObjType::Joint => "joint",
            ObjType::Geom => "geom",
            ObjType::Site => "site",
            ObjType::Actuator => "actuator",
            ObjType::Equality => "equality",
        }
    }
}
