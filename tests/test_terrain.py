import numpy as np
import pytest

from pentapod_kin import terrain


def test_flat_and_incline():
    x, y = np.meshgrid(np.linspace(-1, 1, 5), np.linspace(-2, 2, 3))
    np.testing.assert_array_equal(terrain.flat()(x, y), np.zeros_like(x))
    assert terrain.flat(0.2)(0.0, 0.0) == 0.2
    up_y = terrain.incline(0.10, np.pi / 2)
    np.testing.assert_allclose(up_y(x, y), 0.10 * y, atol=1e-15)
    diag = terrain.incline(0.1, np.pi / 4)
    assert diag(1.0, 1.0) == pytest.approx(0.1 * np.sqrt(2))
    assert terrain.incline(0.1)(np.zeros(4), 0.0).shape == (4,)


def test_heightfield_cells_edges_and_flat_tops():
    heights = np.arange(12.0).reshape(3, 4) / 100
    field = terrain.heightfield(heights, cell=0.1, origin=(1.0, 2.0))
    # the cell (i, j) covers [1 + 0.1 i, 1 + 0.1 (i+1)) x [2 + 0.1 j, ...)
    assert field(1.05, 2.05) == heights[0, 0]
    assert field(1.15, 2.35) == heights[1, 3]
    assert field(1.199, 2.0) == field(1.101, 2.099) == heights[1, 0]
    # outside: the nearest edge cell
    assert field(-5.0, -5.0) == heights[0, 0]
    assert field(9.0, 2.15) == heights[2, 1]
    assert field(np.array([[1.05]]), np.array([2.05, 2.15])).shape == (1, 2)
    assert np.isnan(field(np.nan, 2.0))


def test_random_blocks_are_bounded_and_reproducible():
    a = terrain.random_blocks(max_height=0.02, seed=3)
    b = terrain.random_blocks(max_height=0.02, seed=3)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-2, 2, (2, 1000))
    np.testing.assert_array_equal(a(x, y), b(x, y))
    assert 0 <= a(x, y).min() and a(x, y).max() <= 0.02
    assert (a(x, y) == 0).mean() > 0.3


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: terrain.heightfield(np.zeros(3), 0.1), r"2-D array, got shape \(3,\)"),
        (lambda: terrain.heightfield([[0, np.nan]], 0.1), "finite"),
        (lambda: terrain.heightfield([[0.0]], -0.1), "cell must be positive, got -0.1"),
        (lambda: terrain.heightfield([[0.0]], 0.1, origin=3), r"origin must be a pair"),
        (lambda: terrain.incline(np.inf), "grade must be a finite number, got inf"),
        (lambda: terrain.flat("x"), "height must be a real number, got 'x'"),
    ],
)
def test_bad_terrain_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()
