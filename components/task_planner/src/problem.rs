//! The planner's input, independent of geometry: arms, pieces, arc costs and
//! reachability, and what a model minimises ([`Metric`], [`Objective`]).
//! Validation is in `validate.rs`.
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

use serde::Serialize;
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
    /// every `Sequence` reports).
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

/// What the MILP minimises.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Σ of every move (the paper's objective).
    #[default]
    Total,
    /// Σ_r max_k (time of arm k in round r): what round-synchronised
    /// simultaneous execution takes (beyond the paper).
    Makespan,
    /// max_k Σ_r (time of arm k in round r): what asynchronous execution
    /// takes without interference, the arms never waiting (beyond the paper).
    Async,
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
