//! A seeded synthetic cell for benchmarks and experiments without geometry
//! libraries: K arm bases on a line, pieces at random points of a shared pick
//! band, one fixed place slot per piece.
//!
//! Layout (metres, table plane): base k at (k·spacing, 0); the end effector's
//! home above its base at (k·spacing, 0.3); picks uniform in
//! x ∈ [−0.2, (K−1)·spacing + 0.2], y ∈ [0.35, 0.75]; place slot i evenly
//! spaced on the same x range at y = −0.45. An arm reaches a point within
//! `reach_m` of its base, so pieces at the ends of the band or slots at the
//! far end are reachable by one arm only; a pick is redrawn until some arm
//! reaches both it and its slot. Distance = Euclidean; time(u→v) =
//! |u−v| / speed + dwell(v), with the dwell (grasp, release) at picks and
//! places, none at home. Times of arcs an arm does not reach are NaN, as a
//! motion planner without an estimate would give.

use crate::problem::{Arc, ArmInput, CostTable, Problem, Reach};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The synthetic cell's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SyntheticCell {
    /// Number of arms K.
    pub arms: usize,
    /// Distance between neighbouring bases, metres.
    pub spacing_m: f64,
    /// Reach radius around a base, metres.
    pub reach_m: f64,
    /// End-effector speed, m/s.
    pub speed_m_s: f64,
    /// Time to grasp or release, seconds.
    pub dwell_s: f64,
}

impl Default for SyntheticCell {
    fn default() -> Self {
        Self {
            arms: 2,
            spacing_m: 1.0,
            reach_m: 0.95,
            speed_m_s: 0.25,
            dwell_s: 1.0,
        }
    }
}

type P2 = (f64, f64);

fn dist(a: P2, b: P2) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

impl SyntheticCell {
    /// The cell with `arms` arms and default dimensions.
    pub fn with_arms(arms: usize) -> Self {
        Self {
            arms,
            ..Self::default()
        }
    }

    /// A random task of `pieces` pieces (ids 1..=p), reproducible from `seed`.
    pub fn generate(&self, pieces: usize, seed: u64) -> Problem {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let span = (self.arms.max(1) - 1) as f64 * self.spacing_m;
        let (x0, x1) = (-0.2, span + 0.2);
        let bases: Vec<P2> = (0..self.arms)
            .map(|k| (k as f64 * self.spacing_m, 0.0))
            .collect();
        let homes: Vec<P2> = bases.iter().map(|b| (b.0, 0.3)).collect();
        let reaches = |k: usize, q: P2| dist(bases[k], q) <= self.reach_m;
        let places: Vec<P2> = (0..pieces)
            .map(|i| {
                (
                    x0 + (x1 - x0) * (i as f64 + 0.5) / pieces.max(1) as f64,
                    -0.45,
                )
            })
            .collect();
        let picks: Vec<P2> = places
            .iter()
            .map(|&d| loop {
                let q = (rng.gen_range(x0..=x1), rng.gen_range(0.35..=0.75));
                if (0..self.arms).any(|k| reaches(k, q) && reaches(k, d)) {
                    break q;
                }
            })
            .collect();
        let arms = (0..self.arms)
            .map(|k| {
                let point = |arc: Arc| -> (P2, P2, f64) {
                    match arc {
                        Arc::HomeToPick(i) => (homes[k], picks[i], self.dwell_s),
                        Arc::PickToPlace(i) => (picks[i], places[i], self.dwell_s),
                        Arc::PlaceToPick(i, j) => (places[i], picks[j], self.dwell_s),
                        Arc::PlaceToHome(i) => (places[i], homes[k], 0.0),
                        Arc::Idle => (homes[k], homes[k], 0.0),
                    }
                };
                let reach = Reach {
                    pick: picks.iter().map(|&q| reaches(k, q)).collect(),
                    place: places.iter().map(|&q| reaches(k, q)).collect(),
                };
                let ok = |arc: Arc| match arc {
                    Arc::HomeToPick(i) | Arc::PlaceToHome(i) | Arc::PickToPlace(i) => {
                        reach.piece(i)
                    }
                    Arc::PlaceToPick(i, j) => reach.piece(i) && reach.piece(j),
                    Arc::Idle => true,
                };
                let time = CostTable::from_fn(pieces, |a| {
                    let (u, v, dwell) = point(a);
                    if ok(a) {
                        dist(u, v) / self.speed_m_s + dwell
                    } else {
                        f64::NAN
                    }
                });
                let distance = CostTable::from_fn(pieces, |a| {
                    let (u, v, _) = point(a);
                    dist(u, v)
                });
                ArmInput {
                    name: format!("arm{k}"),
                    reach,
                    time,
                    distance: Some(distance),
                }
            })
            .collect();
        Problem {
            pieces: (1..=pieces as u32).collect(),
            arms,
        }
    }
}

/// A random task: costs uniform in [0.5, 10) (NaN on unreachable arcs), and
/// per piece either every arm reaches it, exactly one does, or a random
/// subset; pick and place may fail separately on the other arms.
#[cfg(test)]
pub(crate) fn random_problem(rng: &mut ChaCha8Rng, arms: usize, pieces: usize) -> Problem {
    let mut reach: Vec<Reach> = (0..arms).map(|_| Reach::all(pieces)).collect();
    for i in 0..pieces {
        let mode = rng.gen_range(0..10);
        let keeper = rng.gen_range(0..arms);
        for (k, r) in reach.iter_mut().enumerate() {
            let drop = match mode {
                0..=4 => false,
                5..=7 => k != keeper,
                _ => k != keeper && rng.gen_bool(0.5),
            };
            if drop {
                match rng.gen_range(0..3) {
                    0 => r.pick[i] = false,
                    1 => r.place[i] = false,
                    _ => {
                        r.pick[i] = false;
                        r.place[i] = false;
                    }
                }
            }
        }
    }
    let arms = reach
        .into_iter()
        .enumerate()
        .map(|(k, reach)| {
            let usable = |a: Arc| match a {
                Arc::HomeToPick(i) | Arc::PickToPlace(i) | Arc::PlaceToHome(i) => reach.piece(i),
                Arc::PlaceToPick(i, j) => reach.piece(i) && reach.piece(j),
                Arc::Idle => true,
            };
            let time = CostTable::from_fn(pieces, |a| {
                if usable(a) {
                    rng.gen_range(0.5..10.0)
                } else {
                    f64::NAN
                }
            });
            let distance = Some(CostTable::from_fn(pieces, |_| rng.gen_range(0.1..2.0)));
            ArmInput {
                name: format!("arm{k}"),
                reach,
                time,
                distance,
            }
        })
        .collect();
    Problem {
        pieces: (0..pieces as u32).map(|i| 100 + i).collect(),
        arms,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Metric;

    #[test]
    fn generated_tasks_are_valid_reproducible_and_mixed() {
        let cell = SyntheticCell::default();
        let mut one_arm_only = 0;
        for seed in 0..20 {
            let pb = cell.generate(6, seed);
            assert_eq!(pb.validate(Metric::Time, true), Ok(()));
            assert_eq!(pb.validate(Metric::Distance, false), Ok(()));
            // NaN != NaN, so compare the printed form.
            assert_eq!(format!("{pb:?}"), format!("{:?}", cell.generate(6, seed)));
            one_arm_only += (0..6)
                .filter(|&i| pb.arms.iter().filter(|a| a.reach.piece(i)).count() == 1)
                .count();
        }
        assert!(
            one_arm_only > 10,
            "the cell should have one-arm pieces: {one_arm_only}"
        );
        assert_ne!(
            format!("{:?}", cell.generate(6, 1)),
            format!("{:?}", cell.generate(6, 2))
        );
    }
}
