//! Pieces at rest on the table held still without their table contacts
//! ("sleeping", as physics engines call it): MuJoCo 2.2 has no islands, so four
//! pieces resting on the table are 16 box–box contacts and 64 constraint rows in
//! every step although nothing about them changes.
//!
//! A piece falls asleep at the end of a step when it is not held, has moved
//! less than [`STILL_LINEAR_M_S`] / [`STILL_ANGULAR_RAD_S`] for
//! [`STILL_FOR_S`], and every contact it has (at least one, at most
//! [`MAX_RESTING_CONTACTS`]) is with the environment. Then its velocity is set
//! to zero, its contacts with the environment are switched off (a collision
//! bit no geom of the model uses, see [`RestingPieces::new`]), and while it
//! sleeps the servo step applies `qfrc_applied = qfrc_bias` on its six dofs:
//! with zero velocity and no constraint on it, its acceleration is exactly zero,
//! so it stays where the table held it. Its contacts with the environment, as
//! they were when it fell asleep, are still reported ([`RestingPieces::contacts`]).
//!
//! Arms, grippers and other pieces still collide with a sleeping piece; any
//! contact wakes it after the collision pass that found it (that step keeps
//! the support, and the table contacts return with the next collision pass),
//! and so do a grasp, placing the piece, and a reset ([`RestingPieces::wake`]).
//! Environment geoms do not wake pieces: they are the world's, static.

use super::contacts::{classify_contact, CellContact, ContactKind};
use super::layout::{BodyOwner, CellLayout};
use crate::mujoco::{Data, MjError, Model};

/// A piece slower than this (m/s) ...
pub const STILL_LINEAR_M_S: f64 = 1e-3;
/// ... and turning slower than this (rad/s) ...
pub const STILL_ANGULAR_RAD_S: f64 = 1e-2;
/// ... for this long (simulated s) may fall asleep.
pub const STILL_FOR_S: f64 = 0.25;
/// A piece with more contacts than this stays awake (their copies have fixed room).
pub const MAX_RESTING_CONTACTS: usize = 8;

struct Piece {
    /// The piece's geoms with their own (contype, conaffinity) bits.
    geoms: Vec<(usize, i32, i32)>,
    /// Steps in a row below the stillness thresholds.
    still_steps: usize,
    asleep: bool,
    /// Supported this step (asleep at the start of it).
    supported: bool,
    /// Touched in this step's collision pass while asleep.
    touched: bool,
    /// Its contacts when it fell asleep (capacity [`MAX_RESTING_CONTACTS`]).
    contacts: Vec<CellContact>,
}

/// The sleep state of every piece (see the module doc).
pub struct RestingPieces {
    /// The collision bit of sleeping pieces; `None`: sleeping is off, or every
    /// bit is in use (then nothing sleeps).
    bit: Option<i32>,
    still_steps_needed: usize,
    pieces: Vec<Piece>,
}

impl RestingPieces {
    /// Finds a collision bit no geom uses and adds it to the affinity of every
    /// geom that is not the environment's, so that arms and pieces still
    /// collide with a sleeping piece (whose type and affinity become that bit).
    /// With `enabled` false the model is left alone and no piece ever sleeps.
    pub fn new(model: &mut Model, layout: &CellLayout, enabled: bool) -> Result<Self, MjError> {
        let used = model
            .geom_contype()
            .iter()
            .chain(model.geom_conaffinity())
            .fold(0i32, |a, &b| a | b);
        let bit = (0..31)
            .map(|k| 1i32 << k)
            .find(|b| enabled && used & b == 0);
        let owner_of = |g: usize| {
            let b = model.geom_bodyid()[g].max(0) as usize;
            layout
                .owner
                .get(b)
                .copied()
                .unwrap_or(BodyOwner::Environment)
        };
        let owners: Vec<BodyOwner> = (0..model.ngeom()).map(owner_of).collect();
        let mut pieces: Vec<Piece> = layout
            .pieces
            .iter()
            .map(|_| Piece {
                geoms: Vec::new(),
                still_steps: 0,
                asleep: false,
                supported: false,
                touched: false,
                contacts: Vec::with_capacity(MAX_RESTING_CONTACTS),
            })
            .collect();
        for (g, &owner) in owners.iter().enumerate() {
            let (ct, ca) = (model.geom_contype()[g], model.geom_conaffinity()[g]);
            let Some(bit) = bit else { break };
            if owner == BodyOwner::Environment {
                continue;
            }
            model.set_geom_collision_bits(g, ct, ca | bit)?;
            if let BodyOwner::Piece(i) = owner {
                if let Some(p) = pieces.get_mut(i) {
                    p.geoms.push((g, ct, ca | bit));
                }
            }
        }
        let dt = model.timestep().max(1e-6);
        Ok(RestingPieces {
            bit,
            still_steps_needed: (STILL_FOR_S / dt).ceil() as usize,
            pieces,
        })
    }

    /// Whether piece `i` sleeps.
    pub fn is_asleep(&self, i: usize) -> bool {
        self.pieces.get(i).is_some_and(|p| p.asleep)
    }

    /// Wakes piece `i` (its environment contacts come back with the next
    /// collision pass) and restarts its stillness count.
    pub fn wake(&mut self, model: &mut Model, i: usize) -> Result<(), MjError> {
        let Some(p) = self.pieces.get_mut(i) else {
            return Ok(());
        };
        p.still_steps = 0;
        if p.asleep {
            p.asleep = false;
            p.contacts.clear();
            for &(g, ct, ca) in &p.geoms {
                model.set_geom_collision_bits(g, ct, ca)?;
            }
        }
        Ok(())
    }

    /// After `mj_step1`: wakes every sleeping piece that something touches, and
    /// applies the support (`qfrc_bias`) to the pieces that slept at the start
    /// of this step, zero to the others.
    pub fn support(
        &mut self,
        model: &mut Model,
        data: &mut Data,
        layout: &CellLayout,
    ) -> Result<(), MjError> {
        for p in &mut self.pieces {
            p.supported = p.asleep;
        }
        if self.pieces.iter().any(|p| p.asleep) {
            let geom_body = model.geom_bodyid();
            for c in data.contacts() {
                for g in [c.geom1, c.geom2] {
                    let body = geom_body.get(g).map_or(0, |&b| b.max(0) as usize);
                    if let Some(&BodyOwner::Piece(i)) = layout.owner.get(body) {
                        if let Some(p) = self.pieces.get_mut(i) {
                            p.touched |= p.asleep;
                        }
                    }
                }
            }
            for i in 0..self.pieces.len() {
                if std::mem::take(&mut self.pieces[i].touched) {
                    self.wake(model, i)?;
                }
            }
        }
        for (p, l) in self.pieces.iter().zip(&layout.pieces) {
            for k in l.dof..l.dof + 6 {
                let f = if p.supported {
                    data.qfrc_bias()[k]
                } else {
                    0.0
                };
                data.qfrc_applied_mut()[k] = f;
            }
        }
        Ok(())
    }

    /// After `mj_step2`: counts stillness and puts the still, unheld pieces
    /// that only touch the environment to sleep.
    pub fn settle(
        &mut self,
        model: &mut Model,
        data: &mut Data,
        layout: &CellLayout,
        held: impl Fn(usize) -> bool,
    ) -> Result<(), MjError> {
        let Some(bit) = self.bit else { return Ok(()) };
        for (i, (p, l)) in self.pieces.iter_mut().zip(&layout.pieces).enumerate() {
            if p.asleep {
                continue;
            }
            let v = &data.qvel()[l.dof..l.dof + 6];
            let norm = |s: &[f64]| s.iter().map(|x| x * x).sum::<f64>().sqrt();
            let still = norm(&v[..3]) < STILL_LINEAR_M_S && norm(&v[3..]) < STILL_ANGULAR_RAD_S;
            if !still || held(i) {
                p.still_steps = 0;
                continue;
            }
            p.still_steps += 1;
            if p.still_steps < self.still_steps_needed {
                continue;
            }
            p.contacts.clear();
            let mut only_environment = true;
            for c in data.contacts() {
                let Some(c) = classify_contact(model, layout, &c) else {
                    continue;
                };
                if c.owner1 != BodyOwner::Piece(i) && c.owner2 != BodyOwner::Piece(i) {
                    continue;
                }
                if c.kind != ContactKind::PieceEnvironment
                    || p.contacts.len() == MAX_RESTING_CONTACTS
                {
                    only_environment = false;
                    break;
                }
                p.contacts.push(c);
            }
            if !only_environment || p.contacts.is_empty() {
                p.contacts.clear();
                p.still_steps = 0;
                continue;
            }
            p.asleep = true;
            data.qvel_mut()[l.dof..l.dof + 6].fill(0.0);
            for &(g, _, _) in &p.geoms {
                model.set_geom_collision_bits(g, bit, bit)?;
            }
        }
        Ok(())
    }

    /// The environment contacts of the sleeping pieces, as when they fell asleep.
    pub fn contacts(&self) -> impl Iterator<Item = &CellContact> {
        self.pieces
            .iter()
            .filter(|p| p.asleep)
            .flat_map(|p| &p.contacts)
    }
}
