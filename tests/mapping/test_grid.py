import numpy as np
import pytest

from mapping.grid import extract_grid, grid_bounds
from mapping.occupancy import MapError, from_image

from ._maps import example, two_rooms


def test_every_column_and_row_is_between_the_minimum_and_twice_it():
    _, _, sm = example("office")
    g = sm.grid
    widths = np.diff(g.col_bounds) * 0.05
    heights = np.diff(g.row_bounds) * 0.05
    assert widths.min() >= g.x_min - 1e-9 and widths.max() < 2 * g.x_min
    assert heights.min() >= g.y_min - 1e-9 and heights.max() < 2 * g.y_min


def test_hough_finds_the_walls_as_lines():
    g = extract_grid(two_rooms())
    # the outer walls' inner faces (0.15 m, 9.85 m) and the middle wall near x = 5 m
    assert any(abs(x - 5.0) < 0.2 for x in g.vertical_lines)
    assert any(abs(x - 0.15) < 0.2 for x in g.vertical_lines)
    assert any(abs(y - 4.85) < 0.2 for y in g.horizontal_lines)


def test_grid_lines_follow_the_walls():
    g = extract_grid(two_rooms())
    xs = np.array(g.col_bounds) * 0.05
    assert np.abs(xs - 5.0).min() < 0.2


def test_cell_size_has_a_floor():
    g = extract_grid(two_rooms(), min_cell=1.0)
    assert g.x_min >= 1.0 and g.y_min >= 1.0


def test_bounds_split_long_gaps_evenly():
    b = grid_bounds(0, 100, [30.0, 35.0, 90.0], 10)
    assert b[0] == 0 and b[-1] == 100 and 30 in b and 90 in b
    assert all(10 <= d < 20 for d in np.diff(b))


def test_an_all_unknown_map_is_an_error():
    with pytest.raises(MapError, match="no known pixel"):
        extract_grid(from_image(np.full((20, 20), 205, np.uint8)))
