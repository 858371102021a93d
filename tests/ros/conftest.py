"""Fixtures of the ROS tests: the built office world of the application tests, copied per test."""

from tests.semmap.conftest import built, office  # noqa: F401  (fixtures, shared)


def snapshot(world):
    """Every file of a world folder, by relative path, with its bytes."""
    return {str(p.relative_to(world)): p.read_bytes() for p in sorted(world.rglob("*")) if p.is_file()}
