//! The Robotiq 3-finger (S-model) register map, pure. Both directions are 16
//! bytes in 8 Modbus registers from address 0, two bytes per register, the
//! lower-numbered byte in the high half.
//!
//! Output (robot → gripper, function 16): byte 0 `rACT` (bit 0, activate),
//! `rMOD` (bits 1–2, grasp mode: basic, pinch, wide, scissor), `rGTO` (bit 3,
//! go to the request), `rATR` (bit 4, automatic release); byte 1 `rGLV`,
//! `rICF` (bit 2, individual finger control), `rICS` (bit 3, individual
//! scissor); byte 2 reserved; bytes 3–5 `rPRA`/`rSPA`/`rFRA` (position,
//! speed, force of finger A, or of all fingers without `rICF`), 6–8 finger B,
//! 9–11 finger C, 12–14 scissor.
//!
//! Input (gripper → robot, function 4): byte 0 `gACT` (bit 0), `gMOD` (1–2),
//! `gGTO` (3), `gIMC` (4–5: 0 reset, 1 activating, 2 changing mode, 3 ready),
//! `gSTA` (6–7: 0 moving, 1 one or two fingers stopped early, 2 all stopped
//! early, 3 all at the request); byte 1 `gDTA`/`gDTB`/`gDTC`/`gDTS` (2 bits
//! each: 0 moving, 1 stopped by contact opening, 2 stopped by contact
//! closing, 3 at the request); byte 2 `gFLT` (fault code); then per finger
//! A, B, C, scissor: echo of the requested position, position, current.

/// Registers in each direction.
pub const REGISTERS: usize = 8;

/// Grasp modes (`rMOD`/`gMOD`).
pub mod mode {
    /// Basic (all fingers in line with the palm).
    pub const BASIC: u8 = 0;
    /// Pinch.
    pub const PINCH: u8 = 1;
    /// Wide.
    pub const WIDE: u8 = 2;
    /// Scissor.
    pub const SCISSOR: u8 = 3;
}

/// `gIMC`: activation and mode change completed.
pub const IMC_READY: u8 = 3;
/// `gDTx`: stopped by contact while closing.
pub const DT_CONTACT_CLOSING: u8 = 2;
/// `gDTx`: stopped by contact while opening.
pub const DT_CONTACT_OPENING: u8 = 1;
/// `gDTx`: at the requested position.
pub const DT_AT_REQUEST: u8 = 3;

/// What the robot asks of the gripper (output registers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Request {
    /// `rACT`: activate (false resets and clears faults).
    pub activate: bool,
    /// `rMOD`: grasp mode, 0..=3.
    pub mode: u8,
    /// `rGTO`: move to the request.
    pub go: bool,
    /// `rATR`: automatic release (opens slowly, then needs a reset).
    pub auto_release: bool,
    /// `rPRA`: position, 0 open .. 255 closed.
    pub position: u8,
    /// `rSPA`: speed, 0 .. 255.
    pub speed: u8,
    /// `rFRA`: force, 0 .. 255.
    pub force: u8,
}

fn pack(bytes: &[u8; 2 * REGISTERS]) -> [u16; REGISTERS] {
    std::array::from_fn(|k| u16::from_be_bytes([bytes[2 * k], bytes[2 * k + 1]]))
}

fn unpack(regs: &[u16; REGISTERS]) -> [u8; 2 * REGISTERS] {
    let mut b = [0u8; 2 * REGISTERS];
    for (k, r) in regs.iter().enumerate() {
        b[2 * k..2 * k + 2].copy_from_slice(&r.to_be_bytes());
    }
    b
}

impl Request {
    /// The output registers (all fingers together: `rICF` = 0).
    pub fn to_registers(&self) -> [u16; REGISTERS] {
        let mut b = [0u8; 2 * REGISTERS];
        b[0] = u8::from(self.activate)
            | (self.mode & 3) << 1
            | u8::from(self.go) << 3
            | u8::from(self.auto_release) << 4;
        b[3] = self.position;
        b[4] = self.speed;
        b[5] = self.force;
        pack(&b)
    }

    /// Reads output registers back (what a gripper does with a write).
    pub fn from_registers(regs: &[u16; REGISTERS]) -> Request {
        let b = unpack(regs);
        Request {
            activate: b[0] & 1 != 0,
            mode: (b[0] >> 1) & 3,
            go: b[0] & 8 != 0,
            auto_release: b[0] & 16 != 0,
            position: b[3],
            speed: b[4],
            force: b[5],
        }
    }
}

/// One finger's input bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Finger {
    /// `gDTx`: 0 moving, 1/2 stopped by contact opening/closing, 3 at the request.
    pub detection: u8,
    /// `gPRx`: echo of the requested position.
    pub requested: u8,
    /// `gPOx`: position, 0 open .. 255 closed.
    pub position: u8,
    /// `gCUx`: motor current, ×10 mA.
    pub current: u8,
}

/// What the gripper reports (input registers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Status {
    /// `gACT`.
    pub activated: bool,
    /// `gMOD`.
    pub mode: u8,
    /// `gGTO`.
    pub go: bool,
    /// `gIMC`: 0 reset, 1 activating, 2 changing mode, 3 ready.
    pub imc: u8,
    /// `gSTA`: 0 moving, 1 one or two fingers stopped early, 2 all stopped early, 3 all at the request.
    pub motion: u8,
    /// `gFLT`.
    pub fault: u8,
    /// Fingers A, B, C.
    pub fingers: [Finger; 3],
    /// The scissor axis.
    pub scissor: Finger,
}

impl Status {
    /// Decodes the input registers.
    pub fn from_registers(regs: &[u16; REGISTERS]) -> Status {
        let b = unpack(regs);
        let finger = |k: usize, shift: u8| Finger {
            detection: (b[1] >> shift) & 3,
            requested: b[3 + 3 * k],
            position: b[4 + 3 * k],
            current: b[5 + 3 * k],
        };
        Status {
            activated: b[0] & 1 != 0,
            mode: (b[0] >> 1) & 3,
            go: b[0] & 8 != 0,
            imc: (b[0] >> 4) & 3,
            motion: (b[0] >> 6) & 3,
            fault: b[2],
            fingers: [finger(0, 0), finger(1, 2), finger(2, 4)],
            scissor: finger(3, 6),
        }
    }

    /// Encodes the input registers (what the emulator serves).
    pub fn to_registers(&self) -> [u16; REGISTERS] {
        let mut b = [0u8; 2 * REGISTERS];
        b[0] = u8::from(self.activated)
            | (self.mode & 3) << 1
            | u8::from(self.go) << 3
            | (self.imc & 3) << 4
            | (self.motion & 3) << 6;
        let all = [
            self.fingers[0],
            self.fingers[1],
            self.fingers[2],
            self.scissor,
        ];
        for (k, f) in all.iter().enumerate() {
            b[1] |= (f.detection & 3) << (2 * k);
            b[3 + 3 * k] = f.requested;
            b[4 + 3 * k] = f.position;
            b[5 + 3 * k] = f.current;
        }
        b[2] = self.fault;
        pack(&b)
    }

    /// True when activated and ready for motion (`gIMC` = 3).
    pub fn ready(&self) -> bool {
        self.activated && self.imc == IMC_READY
    }

    /// True when some finger stopped on a contact.
    pub fn object_detected(&self) -> bool {
        self.fingers
            .iter()
            .any(|f| f.detection == DT_CONTACT_CLOSING || f.detection == DT_CONTACT_OPENING)
    }
}

/// What a `gFLT` code means; `None` for no fault.
pub fn fault_text(code: u8) -> Option<&'static str> {
    Some(match code {
        0x00 => return None,
        0x05 => "action delayed: activation must complete first",
        0x06 => "action delayed: mode change must complete first",
        0x07 => "the activation bit must be set before an action",
        0x09 => "communication chip not ready (booting?)",
        0x0A => "mode change fault: interference on the scissor axis (< 20 s)",
        0x0B => "automatic release in progress",
        0x0D => "activation fault: check for interference",
        0x0E => "mode change fault: interference on the scissor axis (> 20 s)",
        0x0F => "automatic release completed: reset and activation required",
        _ => "unknown fault",
    })
}

/// True for the faults after which the gripper needs a reset (`rACT` 0 then 1).
pub fn fault_needs_reset(code: u8) -> bool {
    code >= 0x0D
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_bytes_follow_the_register_map() {
        let r = Request {
            activate: true,
            mode: mode::BASIC,
            go: true,
            auto_release: false,
            position: 0xff,
            speed: 0x80,
            force: 0x40,
        };
        let regs = r.to_registers();
        // rACT | rGTO = 0x09 in the high byte of register 0; rPRA is byte 3
        // (low half of register 1), rSPA/rFRA register 2.
        assert_eq!(regs, [0x0900, 0x00ff, 0x8040, 0, 0, 0, 0, 0]);
        assert_eq!(Request::from_registers(&regs), r);
        let r2 = Request {
            mode: mode::SCISSOR,
            auto_release: true,
            ..r
        };
        assert_eq!(r2.to_registers()[0], 0x1f00);
        assert_eq!(Request::from_registers(&r2.to_registers()), r2);
    }

    #[test]
    fn status_bytes_follow_the_register_map() {
        // gACT 1, gGTO 1, gIMC 3, gSTA 2 = 0b1011_1001; A and C stopped on
        // contact closing (2), B at request (3); fault 0.
        let regs = [
            0xb900 | 0b0010_1110,
            0x00ff,
            0x8a01,
            0xff80,
            0x0200,
            0x8a05,
            0,
            0,
        ];
        let s = Status::from_registers(&regs);
        assert!(s.activated && s.go && s.ready());
        assert_eq!((s.imc, s.motion, s.fault), (3, 2, 0));
        assert_eq!(
            s.fingers[0],
            Finger {
                detection: 2,
                requested: 0xff,
                position: 0x8a,
                current: 1
            }
        );
        assert_eq!(s.fingers[1].detection, 3);
        assert_eq!(s.fingers[1].position, 0x80);
        assert_eq!(
            s.fingers[2],
            Finger {
                detection: 2,
                requested: 0x00,
                position: 0x8a,
                current: 5
            }
        );
        assert!(s.object_detected());
        assert_eq!(s.to_registers(), regs);
        assert_eq!(fault_text(0), None);
        assert!(fault_text(0x0f).is_some_and(|t| t.contains("reset")));
        assert!(fault_needs_reset(0x0d) && !fault_needs_reset(0x07));
    }
}
