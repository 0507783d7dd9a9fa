"""Grounding descriptions in a scene: spatial relations from the person's view, ordinals, roles."""

from __future__ import annotations

from studio.dialogue.language import LanguageModel


def obj(model: LanguageModel, text: str, positions=None) -> str | None:  # noqa: ANN001
    ref = model.understand(text, positions).object
    return ref.best if ref else None


def test_left_and_right_are_the_persons(bench: LanguageModel) -> None:
    # the person stands at +x facing the robot: their left is world -y (the red cube's side)
    assert obj(bench, "the cube on the left") == "red_cube"
    assert obj(bench, "the cube on the right") == "blue_cube"
    assert obj(bench, "the cube left of the ball") == "red_cube"
    assert obj(bench, "the cube to the right of the ball") == "blue_cube"
    assert obj(bench, "the cube on your left") == "blue_cube"  # the robot's left


def test_relations_follow_current_positions(bench: LanguageModel) -> None:
    swapped = {"red_cube": (0.55, 0.18, 0.025), "blue_cube": (0.55, -0.18, 0.025)}
    assert obj(bench, "the cube on the left", swapped) == "blue_cube"
    assert obj(bench, "the cube next to the duck", swapped) == "red_cube"


def test_next_to_and_nearest(bench: LanguageModel, workshop: LanguageModel) -> None:
    assert obj(bench, "the cube next to the duck") == "blue_cube"
    assert obj(bench, "the block near the can") == "red_cube"
    assert obj(workshop, "the nut next to the hammer") == "nut_c"
    assert obj(workshop, "take the nut closest to you") == "nut_c"  # "you" is the robot's base
    assert obj(workshop, "the screwdriver nearest to me") == "big_screwdriver"


def test_ordinals_count_from_the_persons_left(
    bench: LanguageModel, workshop: LanguageModel
) -> None:
    assert obj(bench, "the second cube") == "blue_cube"
    assert obj(workshop, "the first nut") == "nut_a"
    assert obj(workshop, "the second nut") == "nut_b"
    assert obj(workshop, "the last nut") == "nut_c"
    assert obj(workshop, "the second nut from the right") == "nut_b"
    assert obj(workshop, "the first nut from the right") == "nut_c"
    assert obj(workshop, "the hex nut in the middle") == "nut_b"
    assert workshop.understand("the fifth nut").object.candidates == ()


def test_size_ranks_softly(workshop: LanguageModel) -> None:
    ref = workshop.understand("the small screwdriver").object
    assert ref.candidates == ("small_screwdriver", "big_screwdriver") and not ref.ambiguous
    assert obj(workshop, "the long screwdriver") == "big_screwdriver"


def test_roles_follow_twin_kinds(workshop: LanguageModel) -> None:
    assert obj(workshop, "the blue one") == "spray_can"  # the blue parts bin is no object
    u = workshop.understand("put it in the blue one")
    assert u.destination.best == "parts_bin"
    assert workshop.understand("pick up the shelf").object.candidates == ()


def test_colour_that_fits_nothing_is_relaxed_not_dropped(bench: LanguageModel) -> None:
    ref = bench.understand("the purple cube").object
    assert set(ref.candidates) == {"red_cube", "blue_cube"} and ref.ambiguous


def test_a_place_beside_a_landmark_is_on_its_support(bench: LanguageModel) -> None:
    dest = bench.understand("place the cylinder next to the mug").destination
    assert dest.candidates == ("table",) and dest.beside == ("near", "mug")
    u = bench.understand(
        "put the cube next to the duck in the box"
    )  # here the relation picks the cube
    assert u.object.best == "blue_cube" and u.destination.best == "box"


def test_relative_clauses_and_negated_places(bench: LanguageModel) -> None:
    assert obj(bench, "grab the block that is blue") == "blue_cube"
    u = bench.understand("not there, in the tray")
    assert u.intent == "reject" and u.destination.best == "tray"
    assert u.rejected is not None and u.rejected.role == "destination" and u.rejected.deictic


def test_superlatives_and_relations_rank_twins_sharing_a_synonym(kitchen: LanguageModel) -> None:
    # apple and orange are both "fruit"; the robot's base is at the origin
    nearer = {
        "orange": (0.45, 0.05, 0.035)
    }  # orange clearly nearer the robot than the apple (0.65 m)
    for text in (
        "the fruit nearest the robot",
        "the fruit closest to you",
        "the fruit nearest to the robot",
    ):
        assert obj(kitchen, text, nearer) == "orange", text
    for text in ("the fruit farthest from you", "the fruit furthest from the robot"):
        assert obj(kitchen, text, nearer) == "apple", text
    # as the scene stands they are 0.650 m and 0.622 m away: within the 3 cm tie, so ambiguous,
    # but still listed best first by the distance
    near = kitchen.understand("the fruit nearest the robot").object
    assert near.ambiguous and near.candidates == ("orange", "apple")
    far = kitchen.understand("the fruit farthest from you").object
    assert far.ambiguous and far.candidates == ("apple", "orange")
    # "robot" as an address is still a filler
    assert obj(kitchen, "robot, pick up the apple") == "apple"


def test_tied_and_runner_up_candidates_are_ranked_by_the_criterion(bench: LanguageModel) -> None:
    ref = bench.understand("the small one").object
    # the two equal cubes tie (scene order between them), then the rest smallest first, not in scene order
    assert ref.ambiguous and ref.candidates == (
        "red_cube",
        "blue_cube",
        "red_ball",
        "yellow_duck",
        "green_cylinder",
        "mug",
    )
    big = bench.understand("the big one").object
    assert big.candidates[0] == "mug" and big.candidates[-2:] == ("red_cube", "blue_cube")
