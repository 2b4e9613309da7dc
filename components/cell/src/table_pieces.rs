//! Pieces lying on the table as obstacles: [`TablePiece`] (a piece's id and
//! the frame of its centre) and the boxes the motion planner and the global
//! motion planner check arms and carried pieces against.
//!
//! Which pieces lie on the table during a motion is the global motion
//! planner's knowledge (it follows from the sequence); the motion planner is
//! told per motion (`motion_segment_t.obstacles`).

use crate::cell::Cell;
use crate::environment::{Environment, Obstacle};
use crate::frame::Frame;

/// A piece lying on the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TablePiece {
    /// The piece's id in the task (bus id).
    pub id: i32,
    /// Frame of the piece's centre, world: a box of the cell's piece size.
    pub frame: Frame,
}

/// What a motion keeps clear of besides the table, the fixtures and the arm
/// itself: the pieces lying on the table, and whether the gripper carries one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Pieces on the table (boxes of the cell's piece size).
    pub pieces: Vec<TablePiece>,
    /// Whether the gripper holds a piece (checked against pieces and fixtures,
    /// not the table it is lowered onto).
    pub carrying: bool,
}

impl Scene {
    /// Whether there is nothing beyond the cell's own obstacles.
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty() && !self.carrying
    }

    /// A hashable key of the scene (bit patterns of every number).
    pub fn key(&self) -> Vec<u64> {
        let mut k = vec![u64::from(self.carrying)];
        for t in &self.pieces {
            k.push(t.id as u64);
            k.extend(
                t.frame
                    .r
                    .iter()
                    .chain(t.frame.p.iter())
                    .map(|x| x.to_bits()),
            );
        }
        k
    }
}

/// How much closer than the environment margin an arm may come to a piece
/// lying on the table, m: the open fingers are drawn exactly at the margin
/// from the piece they grasp (`models/iiwa14.urdf`), and the IK's and the
/// descend's sub-millimetre errors at a grasp are not contacts.
pub const GRASP_TOLERANCE_M: f64 = 1e-3;

/// How errors and reports name a piece obstacle.
pub fn piece_obstacle_name(id: i32) -> String {
    format!("piece {id}")
}

impl Cell {
    /// Clearance kept from pieces lying on the table, m: the environment
    /// margin less [`GRASP_TOLERANCE_M`].
    pub fn piece_margin(&self) -> f64 {
        (self.config.environment_margin - GRASP_TOLERANCE_M).max(0.0)
    }

    /// Frame of the centre of a piece lying flat on the table at `(x, y)`, turned by `yaw`.
    pub fn piece_frame(&self, x: f64, y: f64, yaw: f64) -> Frame {
        let z = self.table_top() + 0.5 * self.piece_size().z;
        Frame::from_xyz_rpy([x, y, z], [0.0, 0.0, yaw])
    }

    /// The piece as an obstacle box, named by [`piece_obstacle_name`].
    pub fn piece_obstacle(&self, piece: &TablePiece) -> Obstacle {
        Obstacle::new(
            &piece_obstacle_name(piece.id),
            &piece.frame,
            &(self.piece_size() * 0.5),
        )
    }

    /// The pieces as an environment of boxes.
    pub fn pieces_environment(&self, pieces: &[TablePiece]) -> Environment {
        Environment {
            obstacles: pieces.iter().map(|p| self.piece_obstacle(p)).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;
    use crate::geometry::Capsule;
    use nalgebra::Vector3;

    #[test]
    fn a_piece_box_sits_on_the_table_and_is_measured() {
        let c = cell();
        let p = TablePiece {
            id: 7,
            frame: c.piece_frame(0.1, 0.2, 0.3),
        };
        let env = c.pieces_environment(&[p]);
        let h = c.piece_size().z;
        assert!((p.frame.p.z - (c.table_top() + h / 2.0)).abs() < 1e-12);
        // A vertical capsule 5 cm above the piece's top.
        let above = Capsule {
            a: Vector3::new(0.1, 0.2, c.table_top() + h + 0.06),
            b: Vector3::new(0.1, 0.2, c.table_top() + h + 0.3),
            radius: 0.01,
        };
        let d = env.distance(&[above]);
        assert_eq!(d.as_ref().map(|d| d.obstacle.as_str()), Some("piece 7"));
        let d = d.map_or(-1.0, |d| d.distance);
        assert!((d - 0.05).abs() < 1e-9, "{d}");
    }
}
