//! The task planner's search space counted and sampled without enumerating:
//! [`sequence_count`] (closed form over the assignments reaching each
//! per-arm count), [`sample_sequences`] (uniform draws), and the space
//! definitions whose counts the experiment reports beside the paper's
//! "24 to 96" sequences per configuration ([`SPACES`]).

use std::collections::HashMap;
use tma_task_planner::{BalanceRule, Problem, Space};

/// The search-space definitions whose feasible-sequence counts the
/// experiment reports, beside the paper's "24 to 96" per configuration.
pub const SPACES: [Definition; 5] = [
    Definition::Rule(BalanceRule::Strict),
    Definition::Rule(BalanceRule::Auto),
    Definition::Rule(BalanceRule::Tightest),
    Definition::AtLeastOnePerArm,
    Definition::Rule(BalanceRule::Off),
];

/// A definition of the task planner's space: one of its balance rules, or
/// every arm at least one piece with no cap (a definition the paper's count
/// might use; not a planner rule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Definition {
    /// A [`BalanceRule`].
    Rule(BalanceRule),
    /// No cap, no arm idle.
    AtLeastOnePerArm,
}

impl Definition {
    /// How `tables.md` names it.
    pub fn describe(self) -> &'static str {
        match self {
            Definition::Rule(BalanceRule::Strict) => {
                "cap ⌈p/K⌉ (strict: none where reach forbids it)"
            }
            Definition::Rule(BalanceRule::Auto) => {
                "cap ⌈p/K⌉, dropped where reach forbids it (auto)"
            }
            Definition::Rule(BalanceRule::Tightest) => "smallest cap reach admits (tightest)",
            Definition::Rule(BalanceRule::Off) => "no cap (off)",
            Definition::AtLeastOnePerArm => "at least one piece per arm, no cap",
        }
    }

    /// Its feasible sequences on `problem` (0 when the rule admits none).
    pub fn count(self, problem: &Problem) -> f64 {
        let rule = match self {
            Definition::Rule(r) => r,
            Definition::AtLeastOnePerArm => BalanceRule::Off,
        };
        let Ok(space) = Space::new(problem, true, rule) else {
            return 0.0;
        };
        let layers = assignment_layers(&space);
        layers.last().map_or(0.0, |last| {
            last.iter()
                .filter(|(c, _)| self != Definition::AtLeastOnePerArm || c.iter().all(|&n| n > 0))
                .map(|(counts, n)| n * orders(counts))
                .sum()
        })
    }
}

/// Feasible sequences of `space` (what the enumeration would visit), in
/// closed form: per final count vector, the assignments reaching it times
/// the orders of each arm's pieces. As `f64`: exact below 2^53.
pub fn sequence_count(space: &Space) -> f64 {
    let layers = assignment_layers(space);
    layers.last().map_or(0.0, |last| {
        last.iter().map(|(counts, n)| n * orders(counts)).sum()
    })
}

/// `∏ n_k!`: the per-arm orders of a count vector.
fn orders(counts: &[usize]) -> f64 {
    counts
        .iter()
        .map(|&n| (1..=n).map(|x| x as f64).product::<f64>())
        .product()
}

/// `layers[i]`: per count vector, the assignments of pieces `0..i` to
/// allowed arms within the cap that reach it.
fn assignment_layers(space: &Space) -> Vec<HashMap<Vec<usize>, f64>> {
    let k = space.num_arms();
    let mut layers = vec![HashMap::from([(vec![0; k], 1.0)])];
    for i in 0..space.num_pieces() {
        let mut next: HashMap<Vec<usize>, f64> = HashMap::new();
        for (counts, n) in &layers[i] {
            for a in (0..k).filter(|&a| space.allowed[a][i]) {
                if space.cap.is_some_and(|c| counts[a] >= c) {
                    continue;
                }
                let mut c = counts.clone();
                c[a] += 1;
                *next.entry(c).or_default() += n;
            }
        }
        layers.push(next);
    }
    layers
}

/// SplitMix64: the sampler's seeded generator (a few lines; the CLI does
/// not link `rand`).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An index drawn with probability proportional to `weights`.
    fn weighted(&mut self, weights: &[f64]) -> usize {
        let mut u = self.unit() * weights.iter().sum::<f64>();
        for (i, w) in weights.iter().enumerate() {
            if u < *w {
                return i;
            }
            u -= w;
        }
        weights.iter().rposition(|w| *w > 0.0).unwrap_or(0)
    }
}

/// `n` feasible sequences (per-arm piece-index orders) drawn uniformly with
/// replacement, without enumerating: a final count vector by its number of
/// sequences, an assignment reaching it uniformly (backwards through
/// [`assignment_layers`]), then each arm's order uniformly. Empty when the
/// space has no sequence.
pub fn sample_sequences(space: &Space, n: usize, seed: u64) -> Vec<Vec<Vec<usize>>> {
    let layers = assignment_layers(space);
    let Some(last) = layers.last() else {
        return Vec::new();
    };
    let finals: Vec<(&Vec<usize>, f64)> = last.iter().map(|(c, m)| (c, m * orders(c))).collect();
    if finals.iter().all(|f| f.1 <= 0.0) {
        return Vec::new();
    }
    let mut finals = finals;
    finals.sort_by(|a, b| a.0.cmp(b.0));
    let mut rng = SplitMix(seed);
    (0..n)
        .map(|_| {
            let weights: Vec<f64> = finals.iter().map(|f| f.1).collect();
            let mut counts = finals[rng.weighted(&weights)].0.clone();
            let mut per_arm = vec![Vec::new(); space.num_arms()];
            for i in (0..space.num_pieces()).rev() {
                let options: Vec<f64> = (0..space.num_arms())
                    .map(|a| {
                        if !space.allowed[a][i] || counts[a] == 0 {
                            return 0.0;
                        }
                        let mut c = counts.clone();
                        c[a] -= 1;
                        layers[i].get(&c).copied().unwrap_or(0.0)
                    })
                    .collect();
                let a = rng.weighted(&options);
                counts[a] -= 1;
                per_arm[a].push(i);
            }
            for o in &mut per_arm {
                // Fisher–Yates.
                for j in (1..o.len()).rev() {
                    let r = (rng.next() % (j as u64 + 1)) as usize;
                    o.swap(j, r);
                }
            }
            per_arm
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_task_planner::enumerate::{count, for_each_sequence, DEFAULT_LIMIT};

    fn space(allowed: Vec<Vec<bool>>, cap: Option<usize>) -> Space {
        Space { allowed, cap }
    }

    #[test]
    fn the_closed_form_count_is_the_enumerations() {
        let mut one_arm = vec![vec![true; 5]; 2];
        one_arm[0][1] = false;
        one_arm[1][3] = false;
        for s in [
            space(vec![vec![true; 4]; 2], Some(2)),
            space(vec![vec![true; 4]; 2], None),
            space(one_arm.clone(), Some(3)),
            space(one_arm, None),
            space(vec![vec![true; 3]; 3], Some(1)),
        ] {
            assert_eq!(
                Ok(sequence_count(&s) as u64),
                count(&s, DEFAULT_LIMIT),
                "{s:?}"
            );
        }
        // 12 pieces, 2 arms, cap 6: C(12,6)·6!·6! = 479 001 600 > the limit.
        let big = space(vec![vec![true; 12]; 2], Some(6));
        assert_eq!(sequence_count(&big), 479_001_600.0);
        assert!(sequence_count(&big) > DEFAULT_LIMIT as f64);
    }

    #[test]
    fn samples_are_feasible_seeded_and_uniform() {
        let mut allowed = vec![vec![true; 4]; 2];
        allowed[1][0] = false;
        let s = space(allowed, Some(3));
        let mut all = Vec::new();
        let _ = for_each_sequence(&s, DEFAULT_LIMIT, |o| all.push(o.to_vec()));
        let n = 200 * all.len();
        let draws = sample_sequences(&s, n, 3);
        assert_eq!(draws, sample_sequences(&s, n, 3));
        assert_ne!(draws, sample_sequences(&s, n, 4));
        let mut seen: HashMap<Vec<Vec<usize>>, usize> = HashMap::new();
        for d in &draws {
            assert!(s.admits(d), "{d:?}");
            *seen.entry(d.clone()).or_default() += 1;
        }
        assert_eq!(seen.len(), all.len(), "every sequence is drawn");
        // 200 expected each: a binomial's 5 σ is about 70.
        for (o, c) in &seen {
            assert!((130..=270).contains(c), "{o:?} drawn {c} times of {n}");
        }
        assert!(sample_sequences(&space(vec![vec![false; 2]; 2], None), 3, 0).is_empty());
    }

    /// Two arms, `p` pieces, arm 1 not reaching the pieces in `left_only`.
    fn two_arms(p: usize, left_only: &[usize]) -> Problem {
        let reach = |arm: usize| {
            let mut r = tma_task_planner::Reach::all(p);
            for &i in left_only.iter().filter(|_| arm == 1) {
                r.pick[i] = false;
            }
            r
        };
        Problem {
            pieces: (0..p as u32).collect(),
            arms: ["left", "right"]
                .iter()
                .enumerate()
                .map(|(k, name)| tma_task_planner::ArmInput {
                    name: (*name).into(),
                    reach: reach(k),
                    time: tma_task_planner::CostTable::from_fn(p, |_| 1.0),
                    distance: None,
                })
                .collect(),
        }
    }

    #[test]
    fn every_space_definition_counts_what_the_enumeration_visits() {
        let n = |pb: &Problem, d: Definition| d.count(pb) as u64;
        // All reachable, 4 pieces: cap 2 gives C(4,2)·2!·2! = 24; no cap
        // Σ C(4,k)·k!·(4−k)! = 120; no arm idle 120 − 2·4! = 72.
        let all = two_arms(4, &[]);
        assert_eq!(n(&all, Definition::Rule(BalanceRule::Strict)), 24);
        assert_eq!(n(&all, Definition::Rule(BalanceRule::Auto)), 24);
        assert_eq!(n(&all, Definition::Rule(BalanceRule::Off)), 120);
        assert_eq!(n(&all, Definition::AtLeastOnePerArm), 72);
        // Three pieces only the left arm reaches: cap 2 is infeasible, so
        // strict has none, auto drops the cap, tightest takes 3.
        let one_sided = two_arms(4, &[0, 1, 2]);
        assert_eq!(n(&one_sided, Definition::Rule(BalanceRule::Strict)), 0);
        for (d, rule) in [
            (Definition::Rule(BalanceRule::Auto), BalanceRule::Auto),
            (
                Definition::Rule(BalanceRule::Tightest),
                BalanceRule::Tightest,
            ),
            (Definition::Rule(BalanceRule::Off), BalanceRule::Off),
        ] {
            let space = Space::new(&one_sided, true, rule).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(Ok(n(&one_sided, d)), count(&space, DEFAULT_LIMIT), "{d:?}");
        }
        // No idle arm: the right arm takes piece 3, the left the rest: 3!.
        assert_eq!(n(&one_sided, Definition::AtLeastOnePerArm), 6);
        let mut idle_free = 0;
        let off = Space::new(&one_sided, true, BalanceRule::Off).unwrap_or_else(|e| panic!("{e}"));
        let _ = for_each_sequence(&off, DEFAULT_LIMIT, |o| {
            idle_free += usize::from(o.iter().all(|a| !a.is_empty()));
        });
        assert_eq!(idle_free, 6);
    }
}
