//! The wrapper's error type.

/// What can go wrong in the MuJoCo wrapper.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MjError {
    /// The linked `libmujoco` is not the 2.2.2 this crate was written and tested against.
    #[error("libmujoco version {found} found, this crate needs {expected} (MuJoCo 2.2.2)")]
    Version {
        /// `mj_version()` of the linked library.
        found: i32,
        /// The version required.
        expected: i32,
    },
    /// `mj_loadXML` refused the model; `message` is the loader's own error text.
    #[error("MuJoCo cannot load {source_name}: {message}")]
    Load {
        /// The file path, or `<string>` for a model given as text.
        source_name: String,
        /// MuJoCo's error text (names the element and line when the parser knows them).
        message: String,
    },
    /// The path or the XML text contains an interior NUL byte, so it cannot reach C.
    #[error("{what} contains a NUL byte")]
    Nul {
        /// Which argument.
        what: &'static str,
    },
    /// MuJoCo raised an error (`mju_error`) during a call; the call was abandoned.
    ///
    /// The `Data` involved is poisoned until [`super::Model::reset`] (its internal
    /// stack may be left marked), the `Model` is untouched.
    #[error("MuJoCo error in {call}: {message}")]
    Engine {
        /// The wrapper call during which MuJoCo failed.
        call: &'static str,
        /// MuJoCo's message.
        message: String,
    },
    /// A `Data` was used after an engine error without a reset.
    #[error("the mjData is poisoned by an earlier MuJoCo error; reset it first")]
    Poisoned,
    /// A `Data` was used with a `Model` it was not made for (different sizes).
    #[error("this mjData was made for another model")]
    ModelMismatch,
    /// An id is out of range for the model.
    #[error("{kind} id {id} out of range (the model has {count})")]
    BadId {
        /// Which kind of object.
        kind: &'static str,
        /// The id given.
        id: usize,
        /// How many the model has.
        count: usize,
    },
    /// The model has no object of this kind with this name.
    #[error("the model has no {kind} named {name:?}")]
    MissingName {
        /// Which kind of object.
        kind: &'static str,
        /// The name looked up.
        name: String,
    },
    /// An equality constraint of the wrong type was used as a weld.
    #[error("equality {id} is not a weld between two bodies")]
    NotAWeld {
        /// The equality's id.
        id: usize,
    },
}
