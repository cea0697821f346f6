//! A coarse grid of plot positions, so that gating a track and pairing a leftover plot with
//! an input look only at the plots nearby: the scan stays near-linear in tracks + plots
//! (thousands of clutter plots a scan would otherwise be compared with every track).

use super::associate::IndexMap;
use crate::core::geo::EastNorth;

/// Side of a grid cell: a settled gate spans a cell or two, so a track looks at a few cells.
const CELL_M: f64 = 1000.0;

/// The grid cell holding `p`.
pub(super) fn cell_of(p: EastNorth) -> (i64, i64) {
    ((p.east_m / CELL_M).floor() as i64, (p.north_m / CELL_M).floor() as i64)
}

/// Plot indices by grid cell, each cell in index order.
pub(super) struct PlotGrid(IndexMap<(i64, i64), Vec<usize>>);

impl PlotGrid {
    pub(super) fn new(positions: &[EastNorth]) -> PlotGrid {
        let mut cells: IndexMap<(i64, i64), Vec<usize>> = IndexMap::default();
        for (i, p) in positions.iter().enumerate() {
            cells.entry(cell_of(*p)).or_default().push(i);
        }
        PlotGrid(cells)
    }

    /// The plots in the cells from `lowest` to `highest` (inclusive), cell by cell: east
    /// columns outer, north rows inner.
    pub(super) fn plots_in(&self, lowest: (i64, i64), highest: (i64, i64)) -> impl Iterator<Item = usize> + '_ {
        (lowest.0..=highest.0).flat_map(move |east| (lowest.1..=highest.1).flat_map(move |north| self.cell(east, north).iter().copied()))
    }

    fn cell(&self, east: i64, north: i64) -> &[usize] {
        self.0.get(&(east, north)).map(|v| v.as_slice()).unwrap_or(&[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_plots_in_a_block_of_cells_and_only_those() {
        let positions = [
            EastNorth::new(10.0, 10.0),
            EastNorth::new(-10.0, 10.0),
            EastNorth::new(1500.0, 500.0),
            EastNorth::new(5000.0, 5000.0),
            EastNorth::new(20.0, 990.0),
        ];
        let grid = PlotGrid::new(&positions);
        assert_eq!(cell_of(positions[1]), (-1, 0));
        let near: Vec<usize> = grid.plots_in((-1, -1), (1, 1)).collect();
        assert_eq!(near, vec![1, 0, 4, 2]);
        assert_eq!(grid.plots_in((5, 5), (5, 5)).collect::<Vec<_>>(), vec![3]);
        assert_eq!(grid.plots_in((7, 7), (9, 9)).count(), 0);
    }
}
