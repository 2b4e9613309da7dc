//! `tma-hw-bridge`: the real cell behind the same channels as the sim bridge.
//!
//! Arms: drake-iiwa-driver's LCM protocol (`IIWA_STATUS` in, one
//! `IIWA_COMMAND` per status out, 7·N joints for N arms in one message).
//! Grippers: Robotiq 3-finger over Modbus TCP. Split as Drake splits its iiwa
//! interface: pure translators, unit-tested without a network —
//! [`iiwa_frame`] (wire format, no allocation), [`trajectory`] (an admitted
//! trajectory, cubic Hermite interpolation; admission itself is
//! `tma_wire`'s, shared with the sim bridge), [`limiter`] (per-cycle step bound), [`arm`]
//! (one arm's states), [`bridge`] (start-up, holds, statuses),  [`modbus`] (MBAP framing), [`robotiq`] (register
//! map), [`gripper`] (activation and commands) — and thin transport loops:
//! [`transport`] (the bridge on LCM), [`modbus_client`], [`gripper_link`].
//!
//! Emulators for tests, speaking the real protocols over loopback:
//! [`driver_emu`] (drake-iiwa-driver) and [`robotiq_emu`] (a Modbus TCP
//! server with the gripper's register map and finger motion).
#![warn(missing_docs)]

pub mod arm;
pub mod bridge;
pub mod driver_emu;
pub mod error;
pub mod gripper;
pub mod gripper_link;
pub mod iiwa_frame;
pub mod limiter;
pub mod modbus;
pub mod modbus_client;
pub mod robotiq;
pub mod robotiq_emu;
pub mod trajectory;
pub mod transport;

pub use error::{Error, Result};
/// The joint limits the bridge enforces (`tma_wire`'s, shared with the sim bridge).
pub use tma_wire::limits;
