//! The planner's input, independent of geometry: arms, pieces, arc costs and
//! reachability, and its validation.
//!
//! Per arm k the routing graph has a home node H_k and, per piece i, a pick
//! node P_i and a place node D_i. The arcs the model needs are H→P_i,
//! P_i→D_i (the pick-and-place of piece i), D_i→P_j (i ≠ j), D_i→H and the
//! idle arc H→H (cost 0, never stored). A [`CostTable`] holds one metric of
//! these arcs; each arm carries a time table (seconds, R-BILP) and optionally
//! a distance table (metres, BILP).
//!
//! Costs of arcs that touch a piece the arm does not reach are never used
//! under reachability and may be anything (an MP cannot estimate a motion to
//! a pose it cannot reach, NaN is fine there). Everything the model uses must
//! be finite and non-negative; [`Problem::validate`] says which entry is not.

use crate::error::PlanError;
use serde::Serialize;
use std::collections::HashSet;
use std::fmt;

/// A piece's id, as carried by the task request.
pub type PieceId = u32;

/// A node of an arm's routing graph, named by piece id (for output and errors).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", content = "piece", rename_all = "snake_case")]
pub enum Node {
    /// The arm's home configuration.
    Home,
    /// The pick pose of a piece.
    Pick(PieceId),
    /// The place pose of a piece.
    Place(PieceId),
}

impl fmt::Display for Node {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Home => f.write_str("home"),
            Self::Pick(p) => write!(f, "pick of piece {p}"),
            Self::Place(p) => write!(f, "place of piece {p}"),
        }
    }
}

/// One metric (time in s, or distance in m) of every arc an arm may use.
/// Indices are piece indices (positions in [`Problem::pieces`]), not ids.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CostTable {
    /// `home_to_pick[i]`: H → P_i.
    pub home_to_pick: Vec<f64>,
    /// `pick_to_place[i]`: P_i → D_i, the pick-and-place of piece i.
    pub pick_to_place: Vec<f64>,
    /// `place_to_pick[i][j]`: D_i → P_j; the diagonal is never used.
    pub place_to_pick: Vec<Vec<f64>>,
    /// `place_to_home[i]`: D_i → H.
    pub place_to_home: Vec<f64>,
}

impl CostTable {
    /// A table of `p` pieces with every cost set by `f(from, to)` on piece indices
    /// (`None` is home): convenient for generators and tests.
    pub fn from_fn(p: usize, mut f: impl FnMut(Arc) -> f64) -> Self {
        Self {
            home_to_pick: (0..p).map(|i| f(Arc::HomeToPick(i))).collect(),
            pick_to_place: (0..p).map(|i| f(Arc::PickToPlace(i))).collect(),
            place_to_pick: (0..p)
                .map(|i| {
                    (0..p)
                        .map(|j| {
                            if i == j {
                                0.0
                            } else {
                                f(Arc::PlaceToPick(i, j))
                            }
                        })
                        .collect()
                })
                .collect(),
            place_to_home: (0..p).map(|i| f(Arc::PlaceToHome(i))).collect(),
        }
    }

    /// The cost of one arc (piece indices). The idle arc costs 0.
    pub fn cost(&self, arc: Arc) -> f64 {
        match arc {
            Arc::HomeToPick(i) => self.home_to_pick[i],
            Arc::PickToPlace(i) => self.pick_to_place[i],
            Arc::PlaceToPick(i, j) => self.place_to_pick[i][j],
            Arc::PlaceToHome(i) => self.place_to_home[i],
            Arc::Idle => 0.0,
        }
    }
}

/// An arc of the routing graph, on piece indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arc {
    /// H → P_i.
    HomeToPick(usize),
    /// P_i → D_i.
    PickToPlace(usize),
    /// D_i → P_j.
    PlaceToPick(usize, usize),
    /// D_i → H.
    PlaceToHome(usize),
    /// H → H: the arm does nothing.
    Idle,
}

/// Which poses an arm reaches, per piece index; pick and place separately so
/// that an unreachable piece can be reported with its reason.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reach {
    /// `pick[i]`: the arm reaches the pick pose of piece i.
    pub pick: Vec<bool>,
    /// `place[i]`: the arm reaches the place pose of piece i.
    pub place: Vec<bool>,
}

impl Reach {
    /// Everything reachable, for `p` pieces.
    pub fn all(p: usize) -> Self {
        Self {
            pick: vec![true; p],
            place: vec![true; p],
        }
    }

    /// reach_k(i): both the pick and the place of piece i.
    pub fn piece(&self, i: usize) -> bool {
        self.pick[i] && self.place[i]
    }
}

/// One arm's data, as its motion planner reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmInput {
    /// Unique name (`left`, `right`, ...).
    pub name: String,
    /// Reachability per piece.
    pub reach: Reach,
    /// Estimated motion times in seconds (R-BILP's objective, and the times
    /// every [`crate::Sequence`] reports).
    pub time: CostTable,
    /// End-effector distances in metres (BILP's objective); only BILP needs it.
    pub distance: Option<CostTable>,
}

/// A task: the pieces and the arms with their costs.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Piece ids; the position in this vector is the piece index used by
    /// [`CostTable`] and [`Reach`].
    pub pieces: Vec<PieceId>,
    /// The arms, K ≥ 2.
    pub arms: Vec<ArmInput>,
}

/// Which cost table a model optimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Estimated motion time, seconds.
    Time,
    /// End-effector distance, metres.
    Distance,
}

impl Metric {
    /// The unit of the metric, for reports.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Time => "s",
            Self::Distance => "m",
        }
    }
}

impl Problem {
    /// Number of pieces p.
    pub fn num_pieces(&self) -> usize {
        self.pieces.len()
    }

    /// Number of arms K.
    pub fn num_arms(&self) -> usize {
        self.arms.len()
    }

    /// The node of a piece index, with the piece's id.
    pub(crate) fn node(&self, arc_end: NodeIx) -> Node {
        match arc_end {
            NodeIx::Home => Node::Home,
            NodeIx::Pick(i) => Node::Pick(self.pieces[i]),
            NodeIx::Place(i) => Node::Place(self.pieces[i]),
        }
    }

    /// The cost table of arm `k` for `metric`. Call after [`Problem::validate`]
    /// with `metric`, which guarantees a distance table when it is asked for.
    pub(crate) fn table(&self, k: usize, metric: Metric) -> &CostTable {
        match (metric, &self.arms[k].distance) {
            (Metric::Distance, Some(d)) => d,
            _ => &self.arms[k].time,
        }
    }

    /// Checks the shape and the values the model will use.
    ///
    /// `metric` is the optimised metric; `use_reach` says whether unreachable
    /// arcs are excluded (then their costs are not checked). Time costs are
    /// always checked on the arcs the arm reaches, because every sequence
    /// reports times. Does not check that every piece is reachable: see
    /// [`crate::space::Space`].
    pub fn validate(&self, metric: Metric, use_reach: bool) -> Result<(), PlanError> {
        let p = self.num_pieces();
        if p == 0 {
            return Err(PlanError::EmptyTask);
        }
        if self.arms.len() < 2 {
            return Err(PlanError::TooFewArms {
                count: self.arms.len(),
            });
        }
        let mut ids = HashSet::new();
        for &id in &self.pieces {
            if !ids.insert(id) {
                return Err(PlanError::DuplicatePiece { id });
            }
        }
        let mut names = HashSet::new();
        for arm in &self.arms {
            if !names.insert(arm.name.as_str()) {
                return Err(PlanError::DuplicateArm {
                    name: arm.name.clone(),
                });
            }
        }
        for arm in &self.arms {
            let len = |field: &str, found: usize| -> Result<(), PlanError> {
                if found == p {
                    Ok(())
                } else {
                    Err(PlanError::WrongLength {
                        arm: arm.name.clone(),
                        field: field.to_string(),
                        expected: p,
                        found,
                    })
                }
            };
            len("reach.pick", arm.reach.pick.len())?;
            len("reach.place", arm.reach.place.len())?;
            self.check_shape(arm, "time", &arm.time)?;
            // Times are always reported; they must be complete where they are optimised
            // without reachability, and on the reachable arcs otherwise.
            self.check_values(arm, "time", &arm.time, use_reach || metric != Metric::Time)?;
            if metric == Metric::Distance {
                let d = arm
                    .distance
                    .as_ref()
                    .ok_or_else(|| PlanError::MissingDistance {
                        arm: arm.name.clone(),
                    })?;
                self.check_shape(arm, "distance", d)?;
                self.check_values(arm, "distance", d, use_reach)?;
            }
        }
        Ok(())
    }

    fn check_shape(&self, arm: &ArmInput, table: &str, t: &CostTable) -> Result<(), PlanError> {
        let p = self.num_pieces();
        let fields = [
            ("home_to_pick", t.home_to_pick.len()),
            ("pick_to_place", t.pick_to_place.len()),
            ("place_to_pick", t.place_to_pick.len()),
            ("place_to_home", t.place_to_home.len()),
        ];
        let rows = t
            .place_to_pick
            .iter()
            .enumerate()
            .map(|(i, r)| (i, r.len()));
        for (field, found) in fields {
            if found != p {
                return Err(PlanError::WrongLength {
                    arm: arm.name.clone(),
                    field: format!("{table}.{field}"),
                    expected: p,
                    found,
                });
            }
        }
        for (i, found) in rows {
            if found != p {
                return Err(PlanError::WrongLength {
                    arm: arm.name.clone(),
                    field: format!("{table}.place_to_pick[{i}]"),
                    expected: p,
                    found,
                });
            }
        }
        Ok(())
    }

    /// Checks the values; with `use_reach` only arcs between pieces the arm reaches.
    fn check_values(
        &self,
        arm: &ArmInput,
        table: &'static str,
        t: &CostTable,
        use_reach: bool,
    ) -> Result<(), PlanError> {
        let p = self.num_pieces();
        let usable = |i: usize| !use_reach || arm.reach.piece(i);
        let bad =
            |field: &'static str, from: NodeIx, to: NodeIx, value: f64| -> Result<(), PlanError> {
                if value.is_finite() && value >= 0.0 {
                    Ok(())
                } else {
                    Err(PlanError::BadCost {
                        arm: arm.name.clone(),
                        table,
                        field,
                        from: self.node(from),
                        to: self.node(to),
                        value,
                    })
                }
            };
        for i in (0..p).filter(|&i| usable(i)) {
            bad(
                "home_to_pick",
                NodeIx::Home,
                NodeIx::Pick(i),
                t.home_to_pick[i],
            )?;
            bad(
                "pick_to_place",
                NodeIx::Pick(i),
                NodeIx::Place(i),
                t.pick_to_place[i],
            )?;
            bad(
                "place_to_home",
                NodeIx::Place(i),
                NodeIx::Home,
                t.place_to_home[i],
            )?;
            for j in (0..p).filter(|&j| j != i && usable(j)) {
                bad(
                    "place_to_pick",
                    NodeIx::Place(i),
                    NodeIx::Pick(j),
                    t.place_to_pick[i][j],
                )?;
            }
        }
        Ok(())
    }
}

/// A node on piece indices (internal counterpart of [`Node`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NodeIx {
    /// Home.
    Home,
    /// Pick of piece index i.
    Pick(usize),
    /// Place of piece index i.
    Place(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_arms(p: usize) -> Problem {
        let arm = |name: &str| ArmInput {
            name: name.into(),
            reach: Reach::all(p),
            time: CostTable::from_fn(p, |_| 1.0),
            distance: Some(CostTable::from_fn(p, |_| 0.5)),
        };
        Problem {
            pieces: (0..p as u32).collect(),
            arms: vec![arm("left"), arm("right")],
        }
    }

    #[test]
    fn valid_problem_passes() {
        assert_eq!(two_arms(3).validate(Metric::Distance, false), Ok(()));
    }

    #[test]
    fn empty_task_and_single_arm_are_refused() {
        let mut pb = two_arms(0);
        assert_eq!(pb.validate(Metric::Time, true), Err(PlanError::EmptyTask));
        pb = two_arms(2);
        pb.arms.pop();
        assert_eq!(
            pb.validate(Metric::Time, true),
            Err(PlanError::TooFewArms { count: 1 })
        );
    }

    #[test]
    fn duplicates_are_named() {
        let mut pb = two_arms(3);
        pb.pieces[2] = 0;
        assert_eq!(
            pb.validate(Metric::Time, true),
            Err(PlanError::DuplicatePiece { id: 0 })
        );
        let mut pb = two_arms(3);
        pb.arms[1].name = "left".into();
        assert_eq!(
            pb.validate(Metric::Time, true),
            Err(PlanError::DuplicateArm {
                name: "left".into()
            })
        );
    }

    #[test]
    fn nan_cost_names_arm_field_and_arc() {
        let mut pb = two_arms(3);
        pb.pieces = vec![10, 20, 30];
        pb.arms[1].time.place_to_pick[0][2] = f64::NAN;
        let err = pb.validate(Metric::Time, true).unwrap_err();
        match &err {
            PlanError::BadCost {
                arm,
                table,
                field,
                from,
                to,
                value,
            } => {
                assert_eq!(
                    (arm.as_str(), *table, *field),
                    ("right", "time", "place_to_pick")
                );
                assert_eq!((*from, *to), (Node::Place(10), Node::Pick(30)));
                assert!(value.is_nan());
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(
            err.to_string()
                .contains("place of piece 10 to pick of piece 30"),
            "{err}"
        );
    }

    #[test]
    fn negative_distance_is_refused_only_when_distance_is_used() {
        let mut pb = two_arms(2);
        if let Some(d) = pb.arms[0].distance.as_mut() {
            d.home_to_pick[1] = -1.0;
        }
        assert_eq!(pb.validate(Metric::Time, true), Ok(()));
        assert!(matches!(
            pb.validate(Metric::Distance, false),
            Err(PlanError::BadCost {
                table: "distance",
                ..
            })
        ));
    }

    #[test]
    fn unreachable_arcs_may_be_nan_under_reachability() {
        let mut pb = two_arms(2);
        pb.arms[0].reach.place[1] = false;
        pb.arms[0].time.home_to_pick[1] = f64::NAN;
        pb.arms[0].time.place_to_pick[0][1] = f64::INFINITY;
        assert_eq!(pb.validate(Metric::Time, true), Ok(()));
        assert!(pb.validate(Metric::Time, false).is_err());
    }

    #[test]
    fn wrong_lengths_name_the_field() {
        let mut pb = two_arms(3);
        pb.arms[0].time.place_to_pick[1].pop();
        assert_eq!(
            pb.validate(Metric::Time, true),
            Err(PlanError::WrongLength {
                arm: "left".into(),
                field: "time.place_to_pick[1]".into(),
                expected: 3,
                found: 2
            })
        );
        let mut pb = two_arms(3);
        pb.arms[1].reach.place.push(true);
        assert!(
            matches!(pb.validate(Metric::Time, true), Err(PlanError::WrongLength { field, .. }) if field == "reach.place")
        );
    }

    #[test]
    fn missing_distance_is_refused_for_bilp() {
        let mut pb = two_arms(2);
        pb.arms[1].distance = None;
        assert_eq!(
            pb.validate(Metric::Distance, false),
            Err(PlanError::MissingDistance {
                arm: "right".into()
            })
        );
    }
}
