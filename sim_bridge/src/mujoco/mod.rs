//! A small safe layer over MuJoCo 2.2.2 (Debian's `libmujoco`), bindings by `bindgen`.
//!
//! Entry points: [`Model::from_xml_file`] / [`Model::from_xml_str`] (which also
//! check `mj_version() == 222` and install the error and warning hooks, see
//! [`handlers`]), [`Data::new`], then `model.step(&mut data)` and friends —
//! MuJoCo's shape: read-only model first, mutable data second. [`Model`] is
//! shareable (`Send + Sync`); [`Data`] is one per thread (`Send`). Equality
//! toggles and weld rewrites ([`Model::activate_weld_in_place`]) take
//! `&mut Model`, since MuJoCo 2.2 keeps `eq_active` in the model.
//! The raw bindings are in [`sys`] for anything not wrapped.

mod compute;
mod contact;
mod data;
mod error;
pub mod handlers;
mod model;
mod objtype;
mod raw;
pub mod sys;
mod weld;

pub use contact::Contact;
pub use data::Data;
pub use error::MjError;
pub use model::{Model, EQ_DATA_LEN};
pub use objtype::ObjType;
