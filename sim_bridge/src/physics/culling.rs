//! Collision culling: each step's collision pass does only the work whose
//! outcome is not known beforehand, and finds exactly the contacts the full
//! pass finds.
//!
//! Why: in MuJoCo 2.2 the collision pass was ~38 % of a step of the cell
//! (callgrind, one 4-piece plan in process): the table's bounding sphere
//! (radius 1.08 m) holds the whole cell, so every arm and gripper geom went to
//! the exact capsule–box test against the table in every step (~24 calls,
//! ~21 % of the step), and the broadphase (covariance, eigenvectors, two
//! sorts) cost another ~12 % in steps that found nothing.
//!
//! What, before each `mj_step1` ([`Culling::prepare`]), from the positions of
//! the last kinematics pass and a bound on how far every geom can move in
//! one step:
//! * The static geoms (on bodies welded to the world: table, fixtures, the
//!   arms' bases) carry a collision bit of their own (`contype` and
//!   `conaffinity` = that bit, which no other geom uses), and every moving geom
//!   that collides with them has it in its `conaffinity`. A moving geom whose
//!   reach (below) does not meet any static geom loses the bit for this step,
//!   so MuJoCo's pair filter drops its static pairs before the exact test.
//! * When no moving geom meets a static geom and no pair of moving geoms that
//!   MuJoCo would test (other weld bodies, not parent and child, not excluded)
//!   can touch, the step's collision pass is skipped (`mjDSBL_CONTACT` for
//!   that `mj_step1`): it would have found no contact.
//!
//! [`Culling::restore`] puts the bits and flags back right after `mj_step1`,
//! so anything else (a `mj_forward`, the sleeping pieces' own bit) sees the
//! model as it is.
//!
//! Why it is exact: MuJoCo reports a contact only between geoms closer than
//! their margin. Every geom lies within its bounding sphere (`geom_rbound`
//! about `geom_xpos`); between the last kinematics pass and the next one the
//! state moves by one Euler step, `qpos += dt · qvel` with the `qvel` now in
//! `mjData` (a piece that fell asleep after the step had its `qvel` zeroed;
//! it was below the stillness thresholds, a few µm a step, far inside
//! [`SLACK_M`]; a state set from outside comes with its own kinematics pass
//! and moves by nothing), so no point of a geom moves further than
//! `dt · Σ |qvel_d| · lever_d` over the dofs above it, where a rotational dof's
//! lever is a configuration-independent bound on the distance from its anchor
//! to any point of the geom (sum of the body offsets on the way, slide
//! travels, the geom's offset and radius) and a translational dof's is 1. A
//! geom whose sphere so inflated (plus the largest margin and
//! [`SLACK_M`]) does not meet a static geom's exact shape (box, plane, sphere,
//! capsule; any other: its bounding sphere), or another geom's inflated sphere
//! (capsule pairs: the distance of their axes), cannot touch it in the coming
//! pass; the contacts of the pass are the same, in the same order, so the
//! simulation is bit for bit the same (`tests/culling.rs`). Models it cannot
//! reason about (predefined pairs, mocap bodies, contacts disabled, no spare
//! collision bit, static geoms that different moving geoms meet differently)
//! are left alone.

use super::layout::{BodyOwner, CellLayout};
use crate::mujoco::{sys, Data, MjError, Model};

mod geometry;
pub use geometry::segment_distance;
use geometry::{at, axis, dist, dot, segment, static_distance, sub, Shape};

/// Added to every distance test, m: floating-point rounding, nothing physical.
pub const SLACK_M: f64 = 1e-3;

const PLANE: i32 = sys::mjtGeom__mjGEOM_PLANE as i32;
const SPHERE: i32 = sys::mjtGeom__mjGEOM_SPHERE as i32;
const CAPSULE: i32 = sys::mjtGeom__mjGEOM_CAPSULE as i32;
const BOX: i32 = sys::mjtGeom__mjGEOM_BOX as i32;
const DSBL_CONSTRAINT: i32 = sys::mjtDisableBit__mjDSBL_CONSTRAINT as i32;
const DSBL_CONTACT: i32 = sys::mjtDisableBit__mjDSBL_CONTACT as i32;
const DSBL_FILTERPARENT: i32 = sys::mjtDisableBit__mjDSBL_FILTERPARENT as i32;
/// `mjCOL_PAIR`: predefined pairs only.
const COLLISION_PAIRS_ONLY: i32 = 1;
/// `mjtJoint`: free, ball and slide (the rest: hinge).
const FREE: i32 = 0;
const BALL: i32 = 1;
const SLIDE: i32 = 2;

/// A geom on a body with dofs.
struct Mover {
    geom: usize,
    /// The piece it belongs to (left alone while that piece sleeps).
    piece: Option<usize>,
    rbound: f64,
    /// `(radius, half length)` of a capsule.
    capsule: Option<(f64, f64)>,
    /// Its range in [`Culling::levers`]; `None`: a slide without limits on the way.
    levers: Option<(usize, usize)>,
    /// Collides with the static geoms (carries the static bit when near).
    meets_static: bool,
    /// The static geoms (indices) MuJoCo tests it against (body pair not excluded).
    statics: Vec<usize>,
    /// Its group: the subtree under the world it belongs to.
    group: usize,
}

/// Collision culling of one model (see the module doc).
pub struct Culling {
    on: bool,
    /// The static geoms' bit.
    bit: i32,
    /// Static geoms and their shapes.
    statics: Vec<(usize, Shape)>,
    movers: Vec<Mover>,
    /// `(dof, lever)` of every mover, back to back.
    levers: Vec<(usize, f64)>,
    /// Movers (indices) of each group.
    groups: Vec<Vec<usize>>,
    /// Pairs of movers of one group MuJoCo would test.
    within: Vec<(usize, usize)>,
    /// Whether MuJoCo would test movers `i` and `j` (`i * n + j`) of different groups.
    across: Vec<bool>,
    /// The largest contact margin any pair can have, m.
    margin: f64,
    dt: f64,
    /// Per mover: bounding radius grown by its one-step motion (scratch).
    reach: Vec<f64>,
    /// Per mover: its centre as of the last kinematics pass (scratch).
    centre: Vec<[f64; 3]>,
    /// Per group: centre and radius of a sphere holding its movers' reach (scratch).
    spheres: Vec<([f64; 3], f64)>,
    /// Movers whose static bit was cleared for this step.
    culled: Vec<usize>,
    /// The pair found near last (tested first: what was near one step is
    /// usually near the next).
    last_near: Option<(usize, usize)>,
    /// `disableflags` to put back after a skipped pass.
    skipped_flags: Option<i32>,
    steps: u64,
    skipped: u64,
}

impl Culling {
    /// Culling off: [`Culling::prepare`] and [`Culling::restore`] do nothing.
    fn off() -> Self {
        Culling {
            on: false,
            bit: 0,
            statics: Vec::new(),
            movers: Vec::new(),
            levers: Vec::new(),
            groups: Vec::new(),
            within: Vec::new(),
            across: Vec::new(),
            margin: 0.0,
            dt: 0.0,
            reach: Vec::new(),
            centre: Vec::new(),
            spheres: Vec::new(),
            culled: Vec::new(),
            last_near: None,
            skipped_flags: None,
            steps: 0,
            skipped: 0,
        }
    }

    /// Sets up culling for `model` (its static geoms get their own collision
    /// bit, see the module doc); with `enabled` false, or a model it cannot
    /// reason about, the model is left alone and nothing is culled.
    pub fn new(model: &mut Model, layout: &CellLayout, enabled: bool) -> Result<Self, MjError> {
        let flags = model.disableflags();
        if !enabled
            || model.npair() > 0
            || model.nmocap() > 0
            || model.collision_mode() == COLLISION_PAIRS_ONLY
            || flags & (DSBL_CONSTRAINT | DSBL_CONTACT) != 0
        {
            return Ok(Self::off());
        }
        let (ct, ca) = (
            model.geom_contype().to_vec(),
            model.geom_conaffinity().to_vec(),
        );
        let used = ct.iter().chain(&ca).fold(0i32, |a, &b| a | b);
        let Some(bit) = (0..31).map(|k| 1i32 << k).find(|b| used & b == 0) else {
            return Ok(Self::off());
        };
        let (weld, parent) = (model.body_weldid().to_vec(), model.body_parentid().to_vec());
        let body_of = |g: usize| model.geom_bodyid()[g].max(0) as usize;
        let welded = |g: usize| weld[body_of(g)].max(0) as usize;
        let collides = |g: usize| ct[g] != 0 || ca[g] != 0;
        let statics: Vec<usize> = (0..ct.len())
            .filter(|&g| collides(g) && welded(g) == 0)
            .collect();
        let top = |mut b: usize| {
            while b != 0 && parent[b] > 0 {
                b = parent[b] as usize;
            }
            b
        };
        let (mut movers, mut all_levers, mut tops) = (Vec::new(), Vec::new(), Vec::new());
        for g in (0..ct.len()).filter(|&g| collides(g) && welded(g) != 0) {
            let meets = |s: &usize| ct[*s] & ca[g] != 0 || ct[g] & ca[*s] != 0;
            let meets_static = statics.iter().any(meets);
            if meets_static && !statics.iter().all(meets) {
                return Ok(Self::off());
            }
            let piece = match layout.owner.get(body_of(g)) {
                Some(&BodyOwner::Piece(i)) => Some(i),
                _ => None,
            };
            let size = &model.geom_size()[3 * g..3 * g + 3];
            let levers = levers(model, g).map(|l| {
                let start = all_levers.len();
                all_levers.extend(l);
                (start, all_levers.len())
            });
            let t = top(body_of(g));
            let group = tops.iter().position(|&x| x == t).unwrap_or_else(|| {
                tops.push(t);
                tops.len() - 1
            });
            movers.push(Mover {
                statics: (0..statics.len())
                    .filter(|&k| !excluded(model, body_of(g), body_of(statics[k])))
                    .collect(),
                geom: g,
                piece,
                rbound: model.geom_rbound()[g],
                capsule: (model.geom_type()[g] == CAPSULE).then_some((size[0], size[1])),
                levers,
                meets_static,
                group,
            });
        }
        let n = movers.len();
        let mut groups = vec![Vec::new(); tops.len()];
        for (i, m) in movers.iter().enumerate() {
            groups[m.group].push(i);
        }
        let (mut within, mut across) = (Vec::new(), vec![false; n * n]);
        for (i, j) in mover_pairs(model, &movers, flags & DSBL_FILTERPARENT == 0) {
            if movers[i].group == movers[j].group {
                within.push((i, j));
            } else {
                across[i * n + j] = true;
                across[j * n + i] = true;
            }
        }
        let margin = model
            .geom_margin()
            .iter()
            .fold(model.o_margin().max(0.0), |m, &x| m.max(x));
        let statics: Vec<(usize, Shape)> = statics.iter().map(|&s| (s, shape(model, s))).collect();
        for &(s, _) in &statics {
            model.set_geom_collision_bits(s, bit, bit)?;
        }
        for m in movers.iter().filter(|m| m.meets_static) {
            model.set_geom_collision_bits(m.geom, ct[m.geom], ca[m.geom] | bit)?;
        }
        Ok(Culling {
            on: true,
            bit,
            statics,
            reach: vec![0.0; n],
            centre: vec![[0.0; 3]; n],
            spheres: vec![([0.0; 3], 0.0); groups.len()],
            movers,
            levers: all_levers,
            groups,
            within,
            across,
            margin,
            dt: model.timestep(),
            culled: Vec::new(),
            last_near: None,
            skipped_flags: None,
            steps: 0,
            skipped: 0,
        })
    }

    /// Steps prepared, and of those the ones whose collision pass was skipped.
    pub fn counts(&self) -> (u64, u64) {
        (self.steps, self.skipped)
    }

    /// Moving geoms, pairs of them within one subtree under the world, and
    /// pairs across subtrees that MuJoCo would test (0 when off).
    pub fn sizes(&self) -> (usize, usize, usize) {
        let across = self.across.iter().filter(|&&a| a).count() / 2;
        (self.movers.len(), self.within.len(), across)
    }

    /// Before `mj_step1`: clears the static bit of the movers that cannot
    /// reach a static geom and, when nothing can touch at all, disables the
    /// coming collision pass. `asleep(piece)` says which pieces sleep (their
    /// bits belong to [`super::resting`] then).
    pub fn prepare(
        &mut self,
        model: &mut Model,
        data: &Data,
        asleep: impl Fn(usize) -> bool,
    ) -> Result<(), MjError> {
        if !self.on {
            return Ok(());
        }
        self.steps += 1;
        let (xpos, xmat, qvel) = (data.geom_xpos(), data.geom_xmat(), data.qvel());
        for (c, m) in self.centre.iter_mut().zip(&self.movers) {
            *c = at(xpos, m.geom);
        }
        for (r, m) in self.reach.iter_mut().zip(&self.movers) {
            *r = match m.levers {
                Some((a, b)) => {
                    let moved: f64 = self.levers[a..b]
                        .iter()
                        .map(|&(d, lever)| qvel[d].abs() * lever)
                        .sum();
                    m.rbound + self.dt * moved
                }
                None => f64::INFINITY,
            };
        }
        let slack = self.margin + SLACK_M;
        let mut any_near = false;
        let conaffinity = model.geom_conaffinity_mut();
        for (i, m) in self.movers.iter().enumerate() {
            if !m.meets_static || m.piece.is_some_and(&asleep) {
                continue;
            }
            let p = self.centre[i];
            let reach = self.reach[i] + slack;
            let near = !reach.is_finite()
                || m.statics.iter().any(|&k| {
                    let (s, shape) = self.statics[k];
                    static_distance(shape, at(xpos, s), &xmat[9 * s..9 * s + 9], p) <= reach
                });
            if near {
                any_near = true;
            } else if let Some(ca) = conaffinity.get_mut(m.geom) {
                *ca &= !self.bit;
                self.culled.push(i);
            }
        }
        if !any_near && !self.pairs_near(xmat, slack) {
            let flags = model.disableflags();
            model.set_disableflags(flags | DSBL_CONTACT);
            self.skipped_flags = Some(flags);
            self.skipped += 1;
        }
        Ok(())
    }

    /// After `mj_step1`: the bits and flags as they were before [`Culling::prepare`].
    pub fn restore(&mut self, model: &mut Model) -> Result<(), MjError> {
        if let Some(flags) = self.skipped_flags.take() {
            model.set_disableflags(flags);
        }
        let conaffinity = model.geom_conaffinity_mut();
        for i in self.culled.drain(..) {
            if let Some(ca) = conaffinity.get_mut(self.movers[i].geom) {
                *ca |= self.bit;
            }
        }
        Ok(())
    }

    /// Whether movers `i` and `j` may touch in the coming pass.
    fn pair_near(&self, xmat: &[f64], slack: f64, i: usize, j: usize) -> bool {
        let (a, b) = (&self.movers[i], &self.movers[j]);
        let (ra, rb) = (self.reach[i], self.reach[j]);
        let (pa, pb) = (self.centre[i], self.centre[j]);
        let d = sub(pa, pb);
        let r = ra + rb + slack;
        if dot(d, d) > r * r {
            return false;
        }
        match (a.capsule, b.capsule) {
            (Some((r1, h1)), Some((r2, h2))) if r.is_finite() => {
                let (a0, a1) = segment(pa, axis(xmat, a.geom), h1);
                let (b0, b1) = segment(pb, axis(xmat, b.geom), h2);
                // The axes move as far as the spheres grew beyond the rbounds.
                let grow = (ra - a.rbound) + (rb - b.rbound);
                segment_distance(a0, a1, b0, b1) <= r1 + r2 + grow + slack
            }
            _ => true,
        }
    }

    /// Whether some pair of movers may touch in the coming pass: the pairs
    /// within each group, and across groups those whose group spheres meet.
    fn pairs_near(&mut self, xmat: &[f64], slack: f64) -> bool {
        if let Some((i, j)) = self.last_near {
            if self.pair_near(xmat, slack, i, j) {
                return true;
            }
        }
        self.last_near = self.find_near(xmat, slack);
        self.last_near.is_some()
    }

    /// A pair of movers that may touch, if any (see [`Culling::pairs_near`]).
    fn find_near(&mut self, xmat: &[f64], slack: f64) -> Option<(usize, usize)> {
        if let Some(&p) = self
            .within
            .iter()
            .find(|&&(i, j)| self.pair_near(xmat, slack, i, j))
        {
            return Some(p);
        }
        for (g, members) in self.groups.iter().enumerate() {
            let k = members.len().max(1) as f64;
            let mut c = [0.0; 3];
            for &i in members {
                let p = self.centre[i];
                for a in 0..3 {
                    c[a] += p[a] / k;
                }
            }
            let r = members
                .iter()
                .map(|&i| dist(c, self.centre[i]) + self.reach[i])
                .fold(0.0, f64::max);
            self.spheres[g] = (c, r);
        }
        let n = self.movers.len();
        for ga in 0..self.groups.len() {
            for gb in ga + 1..self.groups.len() {
                let ((ca, ra), (cb, rb)) = (self.spheres[ga], self.spheres[gb]);
                if !(dist(ca, cb) <= ra + rb + slack) {
                    continue;
                }
                for &i in &self.groups[ga] {
                    let pi = self.centre[i];
                    if !(dist(pi, cb) <= self.reach[i] + rb + slack) {
                        continue;
                    }
                    for &j in &self.groups[gb] {
                        if self.across[i * n + j] && self.pair_near(xmat, slack, i, j) {
                            return Some((i, j));
                        }
                    }
                }
            }
        }
        None
    }
}

/// The shape of static geom `s`.
fn shape(model: &Model, s: usize) -> Shape {
    let size = &model.geom_size()[3 * s..3 * s + 3];
    match model.geom_type()[s] {
        PLANE => Shape::Plane,
        SPHERE => Shape::Sphere(size[0]),
        CAPSULE => Shape::Capsule(size[0], size[1]),
        BOX => Shape::Box([size[0], size[1], size[2]]),
        _ => Shape::Bound(model.geom_rbound()[s]),
    }
}

fn norm3(v: &[f64]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// How far a body's frame can sit from where its parent puts it, m: its
/// slides' travel and the swing of its origin about off-origin hinge anchors
/// (`None`: a slide without limits).
fn body_play(model: &Model, b: usize) -> Option<f64> {
    let (adr, num) = (model.body_jntadr()[b], model.body_jntnum()[b]);
    let mut play = 0.0;
    for j in (adr.max(0) as usize..).take(num.max(0) as usize) {
        let anchor = norm3(&model.jnt_pos()[3 * j..3 * j + 3]);
        match model.jnt_type()[j] {
            SLIDE => {
                if model.jnt_limited()[j] == 0 {
                    return None;
                }
                let q0 = model.qpos0()[model.jnt_qposadr()[j].max(0) as usize];
                let (lo, hi) = (model.jnt_range()[2 * j], model.jnt_range()[2 * j + 1]);
                // Soft limits let a slide pass its range a little: 10 % and 1 cm more.
                play += 1.1 * (lo - q0).abs().max((hi - q0).abs()) + 0.01;
            }
            FREE => {}
            _ => play += 2.0 * anchor,
        }
    }
    Some(play)
}

/// The `(dof, lever)` of every dof that moves geom `g` (see the module doc);
/// `None` when a slide on the way has no limits.
fn levers(model: &Model, g: usize) -> Option<Vec<(usize, f64)>> {
    let parent = model.body_parentid();
    let mut out = Vec::new();
    // From the geom's body up: `below` bounds the distance from the current
    // body's origin to any point of the geom.
    let mut b = model.geom_bodyid()[g].max(0) as usize;
    let mut below = norm3(&model.geom_pos()[3 * g..3 * g + 3]) + model.geom_rbound()[g];
    while b != 0 {
        let play = body_play(model, b)?;
        let (adr, num) = (model.body_jntadr()[b], model.body_jntnum()[b]);
        for j in (adr.max(0) as usize..).take(num.max(0) as usize) {
            let dof = model.jnt_dofadr()[j].max(0) as usize;
            let lever = norm3(&model.jnt_pos()[3 * j..3 * j + 3]) + play + below;
            match model.jnt_type()[j] {
                FREE => out.extend(
                    [(dof, 1.0), (dof + 1, 1.0), (dof + 2, 1.0)]
                        .into_iter()
                        .chain((3..6).map(|k| (dof + k, lever))),
                ),
                BALL => out.extend((0..3).map(|k| (dof + k, lever))),
                SLIDE => out.push((dof, 1.0)),
                _ => out.push((dof, lever)),
            }
        }
        below += play + norm3(&model.body_pos()[3 * b..3 * b + 3]);
        b = parent[b].max(0) as usize;
    }
    Some(out)
}

/// The pairs of movers MuJoCo's filters let through to the exact test
/// (bits aside, which the sleeping pieces change): other weld bodies, not
/// parent and child (`filterparent`), not excluded.
fn mover_pairs(model: &Model, movers: &[Mover], filterparent: bool) -> Vec<(usize, usize)> {
    let (weld, parent) = (model.body_weldid(), model.body_parentid());
    let body_of = |m: &Mover| model.geom_bodyid()[m.geom].max(0) as usize;
    let mut out = Vec::new();
    for i in 0..movers.len() {
        for j in i + 1..movers.len() {
            let (b1, b2) = (body_of(&movers[i]), body_of(&movers[j]));
            let (w1, w2) = (weld[b1], weld[b2]);
            if w1 == w2 {
                continue;
            }
            let parent_weld = |w: i32| weld[parent[w.max(0) as usize].max(0) as usize];
            if filterparent
                && w1 != 0
                && w2 != 0
                && (w1 == parent_weld(w2) || w2 == parent_weld(w1))
            {
                continue;
            }
            if excluded(model, b1, b2) {
                continue;
            }
            out.push((i, j));
        }
    }
    out
}

/// Whether the body pair is excluded (`<exclude>`, MuJoCo's signature).
fn excluded(model: &Model, b1: usize, b2: usize) -> bool {
    let (lo, hi) = (b1.min(b2) as i32, b1.max(b2) as i32);
    model
        .exclude_signature()
        .contains(&(((lo + 1) << 16) + hi + 1))
}
