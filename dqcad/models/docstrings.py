"""Help texts of model parameters, read from the numpydoc section of ``build()``'s docstring."""

from __future__ import annotations

import inspect


def doc_help(doc: str | None) -> dict[str, str]:
    """Help text per parameter from a numpydoc ``Parameters`` section of build()'s docstring."""
    if not doc:
        return {}
    lines = inspect.cleandoc(doc).splitlines()
    out: dict[str, str] = {}
    in_section = False
    current: str | None = None
    for i, line in enumerate(lines):
        if (
            line.strip() == "Parameters"
            and i + 1 < len(lines)
            and set(lines[i + 1].strip()) == {"-"}
        ):
            in_section = True
            continue
        if not in_section or set(line.strip()) == {"-"}:
            continue
        if line and not line[0].isspace():
            if i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"}:
                break  # next section
            current = line.split(":")[0].strip()
            for name in current.split(","):
                out.setdefault(name.strip(), "")
        elif current and line.strip():
            for name in current.split(","):
                key = name.strip()
                out[key] = (out[key] + " " + line.strip()).strip()
    return {k: v for k, v in out.items() if v}
