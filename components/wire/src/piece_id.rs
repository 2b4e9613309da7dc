//! Piece ids on the bus: the piece at index `i` (0-based) of a scenario is
//! piece `i + 1` in `TMA_TASK_REQUEST`, `TMA_SEQUENCE`, `CELL_STATE` and the
//! global motion planner's plans — what `tma run` sends, the sim bridge
//! places, the in-process pipeline and the GMP's seeded scenarios number.
//! Ids below 1 name no piece (`-1` is "none" in motion segments and
//! execution steps).

/// The bus id of the scenario's piece at `index` (0-based): `index + 1`.
pub fn bus_piece_id(index: usize) -> i32 {
    index as i32 + 1
}

/// The scenario index of bus piece `id`: `id − 1`; `None` for ids below 1.
pub fn piece_index(id: i32) -> Option<usize> {
    usize::try_from(id).ok()?.checked_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_count_from_one_and_invert() {
        assert_eq!(bus_piece_id(0), 1);
        for i in 0..100 {
            assert_eq!(piece_index(bus_piece_id(i)), Some(i));
        }
        assert_eq!(piece_index(0), None);
        assert_eq!(piece_index(-1), None);
    }
}
