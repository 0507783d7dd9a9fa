"""The scenes' JSON layout: the header fields one a line, then one twin a line (easy to diff)."""

import json


def dump(doc: dict) -> str:
    head = {k: v for k, v in doc.items() if k != "twins"}
    lines = ["{"] + [f"  {json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()]
    lines.append('  "twins": [')
    lines.append(",\n".join("    " + json.dumps(t) for t in doc["twins"]))
    lines += ["  ]", "}", ""]
    return "\n".join(lines)
