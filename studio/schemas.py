"""The JSON Schemas in static/ and one way of saying what is wrong with a document.

Every format (scene, task, autosave, the MQTT protocol) is checked against its
schema here, and each error becomes one reason a person can act on ("must be at
least 0, got -1") instead of jsonschema's repr of the whole instance. Each file
format still says *where* in its own words (a twin's id, a field path).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

from studio.paths import STATIC_DIR

if TYPE_CHECKING:  # jsonschema (about 0.15 s) is imported at the first validation
    import jsonschema

#: jsonschema validator -> a reason ({value}: the schema's, {got}: the document's).
REASONS: dict[str, str] = {
    "additionalProperties": "unknown field ({message})",
    "minItems": "must have {value} items, got {got}",
    "maxItems": "must have {value} items, got {got}",
    "exclusiveMinimum": "must be more than {value}, got {got}",
    "exclusiveMaximum": "must be less than {value}, got {got}",
    "minimum": "must be at least {value}, got {got}",
    "maximum": "must be at most {value}, got {got}",
    "const": "must be {value_json}, got {got}",
    "enum": "must be one of {value_list}, got {got}",
    "type": "must be of type {value}, got {got}",
    "format": "must be a {value} (ISO 8601), got {got}",
}


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a document: where (the JSON path) and why."""

    path: tuple[str | int, ...]
    reason: str


@cache
def schema(name: str) -> dict[str, Any]:
    """``static/<name>.schema.json``."""
    return json.loads((STATIC_DIR / f"{name}.schema.json").read_text(encoding="utf-8"))


@cache
def validator(name: str, definition: str | None = None) -> jsonschema.Draft202012Validator:
    """A validator for a whole schema, or for one of its ``$defs`` (a message kind)."""
    import jsonschema

    doc = schema(name)
    if definition is not None:
        doc = {"$ref": f"#/$defs/{definition}", "$defs": doc["$defs"]}
    return jsonschema.Draft202012Validator(doc, format_checker=jsonschema.FormatChecker())


def problems(
    check: jsonschema.Draft202012Validator, data: Any, reasons: Mapping[str, str] | None = None
) -> list[Problem]:
    """Every error, in document order, each with one readable reason."""
    errors = sorted(check.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    return [Problem(tuple(e.absolute_path), reason(e, reasons)) for e in errors]


def first_problem(
    check: jsonschema.Draft202012Validator, data: Any, reasons: Mapping[str, str] | None = None
) -> Problem | None:
    """The most relevant error (jsonschema's best match), or None when the document is valid."""
    import jsonschema.exceptions

    err = jsonschema.exceptions.best_match(check.iter_errors(data))
    return None if err is None else Problem(tuple(err.absolute_path), reason(err, reasons))


def reason(err: jsonschema.ValidationError, extra: Mapping[str, str] | None = None) -> str:
    """One reason per error; ``extra`` adds or replaces templates for a format's own shapes."""
    if err.validator == "required":
        missing = err.message.split("'")[1] if "'" in err.message else err.message
        return f"missing required field '{missing}'"
    template = {**REASONS, **(extra or {})}.get(str(err.validator))
    if template is None:
        return err.message[:200]
    value = err.validator_value
    return template.format(
        message=err.message[:200],
        got=json.dumps(err.instance)[:60],
        value=value,
        value_json=json.dumps(value),
        value_list=", ".join(map(str, value)) if isinstance(value, list) else value,
    )


def dotted(path: tuple[str | int, ...]) -> str:
    """``field 'a.b.0'``, or ``top level``."""
    return f"field '{'.'.join(str(p) for p in path)}'" if path else "top level"
