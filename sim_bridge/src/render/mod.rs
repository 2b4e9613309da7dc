//! Offscreen pictures of the cell: MuJoCo's renderer on a headless EGL context, written as PNG.
//!
//! Entry points: [`Renderer::new`] (EGL surfaceless, Mesa; no display needed),
//! [`Renderer::render`] → [`Image`], [`Image::write_png`], and
//! [`contact_sheet`] to tile frames of a run into one picture;
//! [`render_scenario`] for `tma render` (a scenario and one pick-and-place).

mod egl;
mod error;
mod image;
pub mod png;
mod renderer;
mod scenario;

pub use error::RenderError;
pub use image::{contact_sheet, Image};
pub use renderer::{Camera, Renderer};
pub use scenario::{render_scenario, RenderScenarioError, FRAMES};
