//! What `CELL_STATE` showed over a run: [`CellStates`] listens on a URL in
//! a background thread and [`Seen`] counts piece sets, held pieces and
//! contacts (the any-task tests' judge of MuJoCo's view).

use std::collections::{BTreeMap, BTreeSet};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;
use tma_bus::Lcm;
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{CellState, Contact};

/// What `CELL_STATE` showed over one run, heard on the run's URL.
#[derive(Default, Debug)]
pub struct Seen {
    /// `CELL_STATE` messages heard.
    pub messages: usize,
    /// Every distinct list of piece ids (sorted) a `CELL_STATE` carried, with
    /// how many messages carried it.
    pub piece_sets: BTreeMap<Vec<i32>, usize>,
    /// Messages whose `num_pieces` disagrees with the length of `pieces`.
    pub bad_counts: usize,
    /// Bus ids MuJoCo showed held by an arm.
    pub held: BTreeSet<i32>,
    /// Bodies in planned gripper–piece contacts.
    pub gripper_bodies: BTreeSet<String>,
    /// Arm–arm and unplanned piece contacts: (kind, body, body) → messages.
    pub bad_contacts: BTreeMap<(i8, String, String), usize>,
}

impl Seen {
    /// Counts one message.
    pub fn take(&mut self, c: &CellState) {
        self.messages += 1;
        if c.num_pieces as usize != c.pieces.len() {
            self.bad_counts += 1;
        }
        let mut ids: Vec<i32> = c.pieces.iter().map(|p| p.id).collect();
        ids.sort_unstable();
        *self.piece_sets.entry(ids).or_default() += 1;
        self.held.extend(
            c.pieces
                .iter()
                .filter(|p| !p.held_by.is_empty())
                .map(|p| p.id),
        );
        for k in &c.contacts {
            match k.kind {
                Contact::KIND_GRIPPER_PIECE => {
                    self.gripper_bodies.insert(k.body_a.clone());
                    self.gripper_bodies.insert(k.body_b.clone());
                }
                Contact::KIND_ARM_ARM | Contact::KIND_ARM_PIECE | Contact::KIND_PIECE_PIECE => {
                    *self
                        .bad_contacts
                        .entry((k.kind, k.body_a.clone(), k.body_b.clone()))
                        .or_default() += 1;
                }
                _ => {}
            }
        }
    }
}

/// Listens to `CELL_STATE` on a URL in a background thread until dropped.
pub struct CellStates {
    seen: Arc<Mutex<Seen>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl CellStates {
    /// Starts listening on `url`.
    pub fn start(url: &str) -> CellStates {
        let mut lcm = Lcm::new(url).unwrap_or_else(|e| panic!("CELL_STATE listener: {e}"));
        let seen: Arc<Mutex<Seen>> = Arc::default();
        let s = seen.clone();
        let sub = lcm
            .subscribe::<CellState>(channels::CELL_STATE, move |r| {
                s.lock().expect("seen lock").take(&r.msg)
            })
            .expect("subscribe CELL_STATE");
        // Every state counts: a contact may show in one message only.
        lcm.set_queue_capacity(sub, 0);
        let stop = Arc::new(AtomicBool::new(false));
        let st = stop.clone();
        let thread = std::thread::spawn(move || {
            while !st.load(Ordering::Relaxed) {
                if lcm.handle_timeout(Duration::from_millis(20)).is_err() {
                    return;
                }
            }
        });
        CellStates {
            seen,
            stop,
            thread: Some(thread),
        }
    }

    /// Stops listening (after the last messages in flight) and returns what was seen.
    pub fn finish(mut self) -> Seen {
        std::thread::sleep(Duration::from_millis(200));
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        std::mem::take(&mut *self.seen.lock().expect("seen lock"))
    }
}

impl Drop for CellStates {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
