"""The task model as XState-compatible JSON state charts (the paper's "JSON object-based state chart").

Two charts, built from one description of the paper's cycle so they cannot disagree:

- :func:`model_chart`: Figure 2, the whole task model: the initial state P_1,
  every arm/gripper state, the Confirm branches of O and D (ACCEPT / REJECT),
  the guided (dashed) edges that bypass them (``meta.guided``), the
  f(i^k \\ p) self-loops (EXTEND) and one dark Drop state per state in which
  the object is held, each recovering by asking for O again.
- :func:`task_chart`: the execution of one taught task: P_1 -> P_pre -> P_g ->
  Closed -> P_post -> P_d -> P_r (final), each state's ``meta`` carrying S_a,
  S_g, S_m and the value and provenance of the parameter that led there; a drop
  while holding leads to Drop, then to confirming the object again.

Events are the paper's parameter names (O, Pre, G, F, Post, D, R). State keys
avoid "." (XState's path separator), so the JSON opens in the usual visualisers
(stately.ai, xstate-viz).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from studio.formats.taskfile import TaughtTask, encode_value
from studio.task.model import CONFIRMED, DROP, ORDER, Arm, Gripper, Param

#: The paper's short names, used as event names.
EVENT: Mapping[Param, str] = {
    Param.O: "O",
    Param.PRE: "Pre",
    Param.G: "G",
    Param.F: "F",
    Param.POST: "Post",
    Param.D: "D",
    Param.R: "R",
}


@dataclass(frozen=True)
class _Node:
    """One state of the cycle: the transition of ``param`` leads into it."""

    key: str
    arm: Arm
    gripper: Gripper
    param: Param | None


#: The paper's cycle: S_1 = (P_1, Open, ∅) ... S_n = (P_r, Open, I).
_CYCLE: tuple[_Node, ...] = (
    _Node("P_1", Arm.P_1, Gripper.OPEN, None),
    _Node("P_o", Arm.P_o, Gripper.OPEN, Param.O),
    _Node("P_pre", Arm.P_pre, Gripper.OPEN, Param.PRE),
    _Node("P_g", Arm.P_g, Gripper.OPEN, Param.G),
    _Node("Closed", Arm.P_g, Gripper.CLOSED, Param.F),
    _Node("P_post", Arm.P_post, Gripper.CLOSED, Param.POST),
    _Node("P_d", Arm.P_d, Gripper.CLOSED, Param.D),
    _Node("P_r", Arm.P_r, Gripper.OPEN, Param.R),
)
_BY_PARAM = {n.param: n for n in _CYCLE}


def model_chart() -> dict[str, Any]:
    """Figure 2 as an XState machine."""
    states: dict[str, Any] = {}
    memory: list[Param] = []
    for node, nxt in zip(_CYCLE, (*_CYCLE[1:], None), strict=True):
        if node.param:
            memory.append(node.param)
        states[node.key] = _state(
            node.arm, node.gripper, memory, _model_edges(node, nxt), initial=node.param is None
        )
        if nxt and nxt.param in CONFIRMED:
            states[_confirm_key(nxt.param)] = _confirm_state(
                nxt, node.gripper, memory, drop=_holding(node)
            )
        if _holding(node):
            states[_drop_key(node.key)] = _drop_state(node.arm, memory)
        if nxt and nxt.param in CONFIRMED and _holding(node):
            states[_drop_key(_confirm_key(nxt.param))] = _drop_state(Arm.P_c, memory)
    return {
        "id": "pick_and_place_task_model",
        "description": "The pick-and-place task model of the paper's Figure 2 (Teach-in Studio).",
        "initial": "P_1",
        "states": states,
    }


def _model_edges(node: _Node, nxt: _Node | None) -> dict[str, Any]:
    if nxt is None:
        return {}
    assert nxt.param is not None
    p = nxt.param
    on: dict[str, Any] = {
        "EXTEND": _edge(node.key, "f(i^k \\ p): the other parameters only join S_m")
    }
    if p in CONFIRMED:
        on[EVENT[p]] = _edge(
            _confirm_key(p), f"f({EVENT[p]} ∪ i^k): approach the candidate C_{EVENT[p].lower()}"
        )
        on[_guided_event(p)] = _edge(nxt.key, f"f({EVENT[p]}) guided: no confirmation", guided=True)
    else:
        on[EVENT[p]] = _edge(nxt.key, _transition_text(p))
    if _holding(node):
        on["DROP"] = _edge(_drop_key(node.key), "the object fell")
    return on


def _confirm_state(
    target: _Node, gripper: Gripper, memory: list[Param], drop: bool
) -> dict[str, Any]:
    p = target.param
    assert p is not None
    key = _confirm_key(p)
    on = {
        "ACCEPT": _edge(target.key, f"C = {EVENT[p]}: S_m ∪ {EVENT[p]} ∪ i^k"),
        "REJECT": _edge(
            key, f"S_m \\ C ∪ i^k: the next candidate, else {EVENT[p]} is requested again"
        ),
        EVENT[p]: _edge(key, "another candidate"),
        _guided_event(p): _edge(target.key, f"f({EVENT[p]}) guided", guided=True),
        "EXTEND": _edge(key, "f(i^k \\ p)"),
    }
    if drop:
        on["DROP"] = _edge(_drop_key(key), "the object fell")
    return _state(Arm.P_c, gripper, memory, on, confirm=str(p))


def _drop_state(arm: Arm | str, memory: Iterable[Param]) -> dict[str, Any]:
    """A dark, bad state: O leaves S_m and must be confirmed again; the rest stays."""
    kept = [p for p in memory if p is not Param.O]
    on = {
        "O": _edge(_confirm_key(Param.O), "f_recover: the object is requested and confirmed again"),
        _guided_event(Param.O): _edge("P_o", "guided onto the object again", guided=True),
    }
    return _state(arm, Gripper.OPEN, kept, on, bad=DROP)


def task_chart(task: TaughtTask) -> dict[str, Any]:
    """The execution of one taught task, values and provenance in each state's ``meta``."""
    taught = [p for p in ORDER if task.taught(p)]
    memory = list(taught)
    walk = [n for n in _CYCLE if n.param is not Param.O]
    states: dict[str, Any] = {}
    for node, nxt in zip(walk, (*walk[1:], None), strict=True):
        if node.param and node.param not in memory:
            memory.append(node.param)
        on: dict[str, Any] = {}
        if nxt is not None:
            assert nxt.param is not None
            on[EVENT[nxt.param]] = _edge(nxt.key, _transition_text(nxt.param))
        if _holding(node):
            on["DROP"] = _edge("Drop", "the object fell")
        states[node.key] = _state(
            node.arm,
            node.gripper,
            memory,
            on,
            initial=node.param is None,
            **_values(task, node.param),
        )
    states.update(_recovery_states(task, taught))
    return {
        "id": f"task_{task.scene_name}_{task.values[Param.O]}",
        "description": f"Execution of the taught task in scene '{task.scene_name}'.",
        "initial": "P_1",
        "states": states,
        "meta": {
            "scene": {"name": task.scene_name, "hash": task.scene_hash},
            "parameters": _parameters(task),
        },
    }


def _recovery_states(task: TaughtTask, taught: list[Param]) -> dict[str, Any]:
    """Drop -> confirm the object again -> P_o -> on with Pre (the rest of the task is kept)."""
    without_o = [p for p in taught if p is not Param.O]
    confirm_on = {
        "ACCEPT": _edge("P_o", "C = O: S_m ∪ O"),
        "REJECT": _edge(
            _confirm_key(Param.O), "S_m \\ C: the next candidate, else O is requested again"
        ),
        "O": _edge(_confirm_key(Param.O), "another candidate"),
    }
    pre = _BY_PARAM[Param.PRE]
    return {
        "Drop": _drop_state("where the object fell", without_o),
        _confirm_key(Param.O): _state(
            Arm.P_c, Gripper.OPEN, without_o, confirm_on, confirm=str(Param.O)
        ),
        "P_o": _state(
            Arm.P_o,
            Gripper.OPEN,
            [Param.O, *without_o],
            {EVENT[Param.PRE]: _edge(pre.key, _transition_text(Param.PRE))},
            **_values(task, Param.O),
        ),
    }


def _values(task: TaughtTask, p: Param | None) -> dict[str, Any]:
    if p is None:
        return {}
    return {
        "parameter": str(p),
        "value": encode_value(p, task.values[p]),
        "provenance": task.provenance[p].to_json(),
    }


def _parameters(task: TaughtTask) -> dict[str, Any]:
    return {str(p): _values(task, p) for p in ORDER}


def _state(
    arm: Arm | str,
    gripper: Gripper,
    memory: Iterable[Param],
    on: dict[str, Any],
    initial: bool = False,
    **meta: Any,
) -> dict[str, Any]:
    """A state whose meta is S = (S_a, S_g, S_m); initial and bad states are dark as in Figure 2."""
    kept = set(memory)
    meta = {
        "S_a": str(arm),
        "S_g": str(gripper),
        "S_m": [EVENT[p] for p in ORDER if p in kept],
        **meta,
    }
    if initial or meta.get("bad"):
        meta["dark"] = True
    state: dict[str, Any] = {"meta": meta}
    if arm is Arm.P_r:
        state["type"] = "final"
    else:
        state["on"] = on
    return state


def _edge(target: str, description: str, guided: bool = False) -> dict[str, Any]:
    edge: dict[str, Any] = {"target": target, "description": description}
    if guided:
        edge["meta"] = {"guided": True, "style": "dashed"}
    return edge


def _transition_text(p: Param) -> str:
    if p is Param.F:
        return "f(F ∪ i^k): S_g = Closed"
    if p is Param.R:
        return "f(R ∪ i^k): S_a = P_r, release, S_g = Open"
    return f"f({EVENT[p]} ∪ i^k): S_a = {_BY_PARAM[p].arm}"


def _holding(node: _Node) -> bool:
    return node.gripper is Gripper.CLOSED


def _confirm_key(p: Param) -> str:
    return f"Confirm_{EVENT[p]}"


def _drop_key(key: str) -> str:
    return f"Drop_at_{key}"


def _guided_event(p: Param) -> str:
    return f"GUIDED_{EVENT[p]}"
