//! [`Problem::validate`]: the checks a task passes before any model is
//! built: pieces and arms present and unique, every table the right shape,
//! every cost the model uses finite and non-negative. Each failure is a
//! [`PlanError`] naming the arm, table, field and arc.

use crate::error::PlanError;
use crate::problem::{ArmInput, CostTable, Metric, NodeIx, Problem};
use std::collections::HashSet;

impl Problem {
    /// Checks the shape and the values the model will use.
    ///
    /// `metric` is the optimised metric; `use_reach` says whether unreachable
    /// arcs are excluded (then their costs are not checked). Time costs are
    /// always checked on the arcs the arm reaches, because every sequence
    /// reports times. Does not check that every piece is reachable: see
    /// [`Space`](crate::space::Space).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Node, Reach};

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
