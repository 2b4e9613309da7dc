//! Scenarios: which pieces lie where and where each goes.
//!
//! * [`Scenario::random`]: the seeded generator — `count` pieces (default 4)
//!   with the ids of the first `count` slots, uniform positions in the pick area
//!   at least `min_separation_m` apart, uniform yaw, each going to its slot, each
//!   handled by at least one arm (a draw no arm can pick is drawn again).
//! * [`Scenario::load`] / [`Scenario::parse`]: JSON files
//!   `{"pieces":[{"id":"red","pick":{"x":0.1,"y":0.05,"yaw":0.3},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}`
//!   in the cell's world frame, metres and radians.
//! * [`Scenario::check`]: ids unique, pieces not overlapping, every piece
//!   picked and placed by at least one arm; errors name the piece and why.

use crate::cell::Cell;
use crate::error::{CellError, Result};
use crate::simple_round::PlanarPose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Pieces in a random configuration unless asked otherwise.
pub const DEFAULT_PIECES: usize = 4;

/// One piece of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioPiece {
    /// Piece id; names its slot in the cell file.
    pub id: String,
    /// Where it lies, world frame.
    pub pick: PlanarPose,
    /// Where it goes, world frame.
    pub place: PlanarPose,
}

/// A configuration of pieces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The pieces, in file order.
    pub pieces: Vec<ScenarioPiece>,
}

/// Which arms can handle each piece (pick and place), from [`Scenario::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct Reachability {
    /// `handles[i][k]`: arm `k` (cell order) reaches both poses of piece `i`.
    pub handles: Vec<Vec<bool>>,
}

impl Scenario {
    /// Reads a scenario JSON file (not yet checked against a cell).
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses scenario JSON; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario> {
        serde_json::from_str(text).map_err(|e| CellError::Syntax {
            file: path.to_path_buf(),
            format: "JSON",
            message: format!("{e} (expected {{\"pieces\":[{{\"id\",\"pick\":{{\"x\",\"y\",\"yaw\"}},\"place\":{{…}}}}]}})"),
        })
    }

    /// Pretty JSON of the scenario.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A seeded random configuration of `count` pieces (see the module docs).
    pub fn random(cell: &Cell, count: usize, seed: u64) -> Result<Scenario> {
        let slots = &cell.config.slots;
        if count > slots.len() {
            return Err(CellError::InvalidScenario {
                file: "<generated>".into(),
                message: format!(
                    "{count} pieces asked for, but the cell has {} slots",
                    slots.len()
                ),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let area = cell.pick_area();
        const ATTEMPTS: usize = 10_000;
        let mut pieces: Vec<ScenarioPiece> = Vec::with_capacity(count);
        let mut attempts = 0;
        while pieces.len() < count {
            attempts += 1;
            if attempts > ATTEMPTS {
                return Err(CellError::GeneratorExhausted {
                    count,
                    attempts: ATTEMPTS,
                });
            }
            let slot = &slots[pieces.len()];
            let pick = PlanarPose {
                x: rng.gen_range(area.x_min..=area.x_max),
                y: rng.gen_range(area.y_min..=area.y_max),
                yaw: rng.gen_range(-PI..PI),
            };
            let far = pieces
                .iter()
                .all(|p| (p.pick.x - pick.x).hypot(p.pick.y - pick.y) >= area.min_separation);
            if !far {
                continue;
            }
            let piece = ScenarioPiece {
                id: slot.id.clone(),
                pick,
                place: PlanarPose {
                    x: slot.x,
                    y: slot.y,
                    yaw: slot.yaw,
                },
            };
            if cell
                .arms
                .iter()
                .any(|arm| cell.piece_reason(arm, &piece).is_none())
            {
                pieces.push(piece);
            }
        }
        Ok(Scenario { pieces })
    }

    /// Checks the scenario against `cell`; `file` names the source in errors.
    pub fn check(&self, cell: &Cell, file: &Path) -> Result<Reachability> {
        let invalid = |message: String| CellError::InvalidScenario {
            file: file.to_path_buf(),
            message,
        };
        if self.pieces.is_empty() {
            return Err(invalid("no pieces".into()));
        }
        let size = cell.piece_size();
        let footprint = size.x.hypot(size.y);
        for (i, p) in self.pieces.iter().enumerate() {
            let values = [
                p.pick.x,
                p.pick.y,
                p.pick.yaw,
                p.place.x,
                p.place.y,
                p.place.yaw,
            ];
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!("piece `{}`: pose is not finite", p.id)));
            }
            for q in &self.pieces[..i] {
                if q.id == p.id {
                    return Err(invalid(format!("piece id `{}` appears twice", p.id)));
                }
                let d = (q.pick.x - p.pick.x).hypot(q.pick.y - p.pick.y);
                if d < footprint {
                    return Err(invalid(format!(
                        "pieces `{}` and `{}` overlap: centres {d:.3} m apart, pieces {footprint:.3} m across",
                        q.id, p.id
                    )));
                }
            }
        }
        let mut handles = Vec::with_capacity(self.pieces.len());
        for p in &self.pieces {
            let reasons: Vec<Option<String>> = cell
                .arms
                .iter()
                .map(|arm| cell.piece_reason(arm, p))
                .collect();
            if reasons.iter().all(Option::is_some) {
                let reason = cell
                    .arms
                    .iter()
                    .zip(&reasons)
                    .map(|(a, r)| format!("{}: {}", a.name, r.as_deref().unwrap_or("")))
                    .collect::<Vec<_>>()
                    .join("; ");
                return Err(CellError::Unreachable {
                    file: file.to_path_buf(),
                    piece: p.id.clone(),
                    reason,
                });
            }
            handles.push(reasons.iter().map(Option::is_none).collect());
        }
        Ok(Reachability { handles })
    }

    /// Loads and checks a scenario file in one go.
    pub fn load_checked(cell: &Cell, path: &Path) -> Result<(Scenario, Reachability)> {
        let s = Self::load(path)?;
        let r = s.check(cell, path)?;
        Ok((s, r))
    }

    /// Name used for generated scenarios in errors.
    pub fn generated_name() -> PathBuf {
        PathBuf::from("<generated>")
    }
}

impl Cell {
    /// Why `arm` cannot handle `piece` (pick or place pose unreachable), or
    /// `None` when it can.
    pub fn piece_reason(&self, arm: &crate::cell::Arm, piece: &ScenarioPiece) -> Option<String> {
        let pick = self.reach_piece(arm, &piece.pick, &arm.home);
        let Ok((at_pick, _)) = pick else {
            return pick
                .err()
                .map(|e| format!("pick ({:.3}, {:.3}) {e}", piece.pick.x, piece.pick.y));
        };
        self.reach_piece(arm, &piece.place, &at_pick.q)
            .err()
            .map(|e| format!("place ({:.3}, {:.3}) {e}", piece.place.x, piece.place.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;

    #[test]
    fn random_configurations_are_seeded_valid_and_spread() {
        let c = cell();
        let a = Scenario::random(c, DEFAULT_PIECES, 11);
        let b = Scenario::random(c, DEFAULT_PIECES, 11);
        let Ok(a) = a else { panic!("{a:?}") };
        assert_eq!(Some(&a), b.as_ref().ok());
        assert_ne!(
            Some(&a),
            Scenario::random(c, DEFAULT_PIECES, 12).ok().as_ref()
        );
        assert_eq!(a.pieces.len(), 4);
        assert!(a.check(c, &Scenario::generated_name()).is_ok());
        for p in &a.pieces {
            assert!(c.pick_area().contains(p.pick.x, p.pick.y));
            let slot = c.slot(&p.id).map(|s| (s.x, s.y));
            assert_eq!(slot, Some((p.place.x, p.place.y)));
        }
    }

    #[test]
    fn one_arm_pieces_occur() {
        let c = cell();
        let mut single = 0;
        let mut total = 0;
        for seed in 0..40 {
            let Ok(s) = Scenario::random(c, DEFAULT_PIECES, seed) else {
                continue;
            };
            let Ok(r) = s.check(c, &Scenario::generated_name()) else {
                continue;
            };
            single += r
                .handles
                .iter()
                .filter(|h| h.iter().filter(|x| **x).count() == 1)
                .count();
            total += r.handles.len();
        }
        assert!(
            single > 0 && single < total,
            "{single} of {total} pieces reachable by one arm only"
        );
    }

    #[test]
    fn json_round_trip_and_issue_example() {
        let text = r#"{"pieces":[{"id":"red","pick":{"x":0.1,"y":0.05,"yaw":0.3},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}"#;
        let s = Scenario::parse(text, Path::new("s.json"));
        let Ok(s) = s else { panic!("{s:?}") };
        assert_eq!(
            Scenario::parse(&s.to_json(), Path::new("t.json")).ok(),
            Some(s.clone())
        );
        assert!(s.check(cell(), Path::new("s.json")).is_ok());
    }

    #[test]
    fn unreachable_piece_is_named_with_reasons() {
        let text = r#"{"pieces":[{"id":"red","pick":{"x":0.0,"y":0.95,"yaw":0.0},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}"#;
        let s = Scenario::parse(text, Path::new("far.json")).map_err(|e| e.to_string());
        let Ok(s) = s else { panic!("{s:?}") };
        let e = s
            .check(cell(), Path::new("far.json"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("far.json")
                && e.contains("`red`")
                && e.contains("left:")
                && e.contains("out of reach"),
            "{e}"
        );
    }

    #[test]
    fn bad_json_and_overlaps_are_errors() {
        let e = Scenario::parse(
            r#"{"pieces":[{"id":"red","pick":{"x":0.1}}]}"#,
            Path::new("b.json"),
        );
        let e = e.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("b.json") && e.contains("missing field"), "{e}");
        let two = r#"{"pieces":[{"id":"red","pick":{"x":0.0,"y":0.0,"yaw":0.0},"place":{"x":-0.1,"y":0.4,"yaw":0.0}},
                               {"id":"green","pick":{"x":0.01,"y":0.0,"yaw":0.0},"place":{"x":0.1,"y":0.4,"yaw":0.0}}]}"#;
        let s = Scenario::parse(two, Path::new("o.json")).ok();
        let e = s.map(|s| {
            s.check(cell(), Path::new("o.json"))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        });
        assert!(e.as_deref().is_some_and(|e| e.contains("overlap")), "{e:?}");
    }
}
