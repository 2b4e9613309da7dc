//! The safe-point searches of the hybrid strategy: linear, binary and
//! exponential, over candidate indices `0..n` (index `n − 1` is the latest
//! candidate, i.e. the search runs from the end of the trajectories back to
//! their start), for the largest index at which a predicate `safe` holds.
//!
//! * **Linear**: `n − 1, n − 2, …` until `safe`; the true largest safe index.
//! * **Binary**: evaluates the last and the first candidate, then halves the
//!   interval between a safe `lo` and an unsafe `hi`.
//! * **Exponential**: steps back from the end by 1, 2, 4, … candidates until
//!   one is safe, then binary search in the last bracket.
//!
//! On a **monotone** predicate (safe up to some index, unsafe after it) the
//! three return the same index — tested. Where can they differ? The hybrid's
//! predicate ("both can stop here and then finish one after the other") is
//! not monotone in general: the waiting arm's pose at the candidate can block
//! the other arm's remaining path at one time and not at a later one, so the
//! safe set can be several intervals. Then linear finds the latest safe
//! candidate, exponential a boundary of the first safe interval it brackets
//! from the end (the latest interval whose bracket it lands in), and binary
//! some boundary between a safe and an unsafe candidate — possibly an earlier
//! interval. All three only ever return a candidate whose predicate was
//! evaluated `true`, so any answer is safe; they differ in how much
//! simultaneous motion they keep.

use serde::{Deserialize, Serialize};

/// Which search finds the safe point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SafePointSearch {
    /// One candidate after the other from the end.
    Linear,
    /// Halving (the paper's fastest).
    #[default]
    Binary,
    /// Doubling steps from the end, then halving.
    Exponential,
}

impl SafePointSearch {
    /// Every search.
    pub const ALL: [SafePointSearch; 3] = [
        SafePointSearch::Linear,
        SafePointSearch::Binary,
        SafePointSearch::Exponential,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            SafePointSearch::Linear => "linear",
            SafePointSearch::Binary => "binary",
            SafePointSearch::Exponential => "exponential",
        }
    }
}

impl std::str::FromStr for SafePointSearch {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!("unknown safe-point search `{s}` (expected linear, binary or exponential)")
            })
    }
}

/// The index found and how many predicate evaluations it took.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Found {
    /// The largest safe index the search found.
    pub index: usize,
    /// Predicate evaluations.
    pub evaluations: usize,
}

/// Runs `kind` over candidates `0..n`; `None` when it finds no safe candidate.
pub fn search(
    kind: SafePointSearch,
    n: usize,
    mut safe: impl FnMut(usize) -> bool,
) -> Option<Found> {
    let mut evaluations = 0;
    let mut eval = |i: usize| {
        evaluations += 1;
        safe(i)
    };
    if n == 0 {
        return None;
    }
    let last = n - 1;
    let index = match kind {
        SafePointSearch::Linear => (0..n).rev().find(|&i| eval(i))?,
        SafePointSearch::Binary => {
            if eval(last) {
                last
            } else if !eval(0) {
                return None;
            } else {
                bisect(0, last, &mut eval)
            }
        }
        SafePointSearch::Exponential => {
            if eval(last) {
                last
            } else {
                let (mut hi, mut step) = (last, 1usize);
                loop {
                    let i = last.saturating_sub(step);
                    if eval(i) {
                        break bisect(i, hi, &mut eval);
                    }
                    if i == 0 {
                        return None;
                    }
                    hi = i;
                    step = step.saturating_mul(2);
                }
            }
        }
    };
    Some(Found { index, evaluations })
}

/// With `safe(lo)` and `!safe(hi)`, the boundary `lo'` (safe) with `lo' + 1` unsafe.
fn bisect(mut lo: usize, mut hi: usize, eval: &mut impl FnMut(usize) -> bool) -> usize {
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if eval(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_three_agree_on_every_monotone_predicate() {
        for n in 1..70 {
            for boundary in 0..=n {
                // Safe for i < boundary.
                let got: Vec<_> = SafePointSearch::ALL
                    .iter()
                    .map(|&k| search(k, n, |i| i < boundary).map(|f| f.index))
                    .collect();
                let want = boundary.checked_sub(1);
                assert!(
                    got.iter().all(|g| *g == want),
                    "n {n} boundary {boundary}: {got:?}"
                );
            }
        }
    }

    #[test]
    fn binary_uses_logarithmically_many_evaluations_and_linear_many() {
        let n = 1024;
        let b = search(SafePointSearch::Binary, n, |i| i < 300).map(|f| f.evaluations);
        let l = search(SafePointSearch::Linear, n, |i| i < 300).map(|f| f.evaluations);
        let e = search(SafePointSearch::Exponential, n, |i| i < 1000).map(|f| f.evaluations);
        assert!(b.is_some_and(|b| b <= 12), "{b:?}");
        assert_eq!(l, Some(n - 299));
        assert!(
            e.is_some_and(|e| e <= 12),
            "near the end exponential is quick: {e:?}"
        );
    }

    #[test]
    fn on_a_non_monotone_predicate_each_answer_is_safe_and_linear_is_latest() {
        // Safe on [0, 10) and [60, 70): two intervals.
        let safe = |i: usize| i < 10 || (60..70).contains(&i);
        let got: Vec<_> = SafePointSearch::ALL
            .iter()
            .map(|&k| search(k, 100, safe).map(|f| f.index))
            .collect();
        for g in got.iter().flatten() {
            assert!(safe(*g), "{got:?}");
        }
        assert_eq!(got[0], Some(69));
        assert_eq!(
            got[1],
            Some(9),
            "binary halves into the first interval here"
        );
        assert_eq!(
            got[2],
            Some(69),
            "exponential brackets the later interval from the end"
        );
    }
}
