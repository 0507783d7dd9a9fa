"""Pointing rays with a tolerance cone, and fusing them with words."""

from __future__ import annotations

import math

import pytest

from studio.dialogue.language import LanguageModel, combine
from studio.scene import load_scene
from studio.world.pointing import resolve_ray

EYE = (1.45, 0.0, 0.45)  # the person's position in the work bench


@pytest.fixture(scope="module")
def scene():  # noqa: ANN201
    return load_scene()


def towards(target, origin=EYE):  # noqa: ANN001, ANN201
    return tuple(t - o for t, o in zip(target, origin, strict=True))


def aside(direction, degrees: float):  # noqa: ANN001, ANN201
    """The direction turned sideways (about z) by ``degrees``."""
    a = math.radians(degrees)
    x, y, z = direction
    return (x * math.cos(a) - y * math.sin(a), x * math.sin(a) + y * math.cos(a), z)


def test_a_ray_at_an_object_hits_it(scene) -> None:  # noqa: ANN001
    r = resolve_ray(scene, EYE, towards(scene.twin("red_cube").position))
    assert r.candidates[0][0] == "red_cube" and r.hit[0] == "red_cube"


def test_a_ray_slightly_beside_a_small_object_still_gets_it(scene) -> None:  # noqa: ANN001
    d = aside(towards(scene.twin("red_cube").position), 4.0)
    r = resolve_ray(scene, EYE, d)
    assert r.hit is not None and r.hit[0] != "red_cube"  # the beam itself missed
    assert r.candidates[0][0] == "red_cube"


def test_a_ray_at_the_sky_gives_nothing(scene) -> None:  # noqa: ANN001
    r = resolve_ray(scene, EYE, (0.0, 0.3, 1.0))
    assert r.candidates == () and r.hit is None


def test_a_ray_at_the_table_gives_a_point_on_it(scene) -> None:  # noqa: ANN001
    r = resolve_ray(scene, EYE, towards((0.3, 0.0, 0.0)))
    assert r.hit is not None and r.hit[0] == "table"
    assert r.hit[1] == pytest.approx((0.3, 0.0, 0.0), abs=1e-6)
    assert [c for c, _ in r.candidates] == ["table"]


def test_bad_rays_give_nothing(scene) -> None:  # noqa: ANN001
    for origin, direction in [
        (EYE, (0, 0, 0)),
        (EYE, (math.nan, 0, 0)),
        ((0, 0), (1, 0, 0)),
        (EYE, "abc"),
    ]:
        r = resolve_ray(scene, origin, direction)
        assert r.candidates == () and r.hit is None


def test_positions_move_the_targets(scene) -> None:  # noqa: ANN001
    moved = {"red_cube": (0.4, 0.0, 0.025)}
    r = resolve_ray(scene, EYE, towards((0.4, 0.0, 0.025)), positions=moved)
    assert r.candidates[0][0] == "red_cube"


def test_words_and_pointing_disambiguate_each_other(scene) -> None:  # noqa: ANN001
    model = LanguageModel(scene)
    a, b = scene.twin("red_cube").position, scene.twin("red_ball").position
    between = tuple((p + q) / 2 for p, q in zip(a, b, strict=True))
    pointed = resolve_ray(scene, EYE, towards(between)).candidates
    assert {"red_cube", "red_ball"} <= {c for c, _ in pointed}
    assert combine(model.understand("the cube").object, pointed, model)[0] == "red_cube"
    assert combine(model.understand("the ball").object, pointed, model)[0] == "red_ball"
    # a bare deictic takes the pointing ranking, restricted to what can be grasped
    this = model.understand("pick this").object
    assert combine(this, pointed, model)[:2] in (("red_cube", "red_ball"), ("red_ball", "red_cube"))
    assert "table" not in combine(this, pointed, model)


def test_put_it_there_with_a_ray_at_the_tray(scene) -> None:  # noqa: ANN001
    model = LanguageModel(scene)
    there = model.understand("put it there").destination
    pointed = resolve_ray(scene, EYE, towards(scene.twin("tray").position)).candidates
    assert combine(there, pointed, model)[0] == "tray"
