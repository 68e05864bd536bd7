"""Count the code lines of the everyday gallery models against the same parts in build123d.

A code line is any line that is not blank, not a comment and not part of a docstring; imports
count on both sides. Run: python scripts/compare_lines.py
"""

from __future__ import annotations

import ast
import io
import tokenize
from pathlib import Path

GALLERY = Path(__file__).resolve().parents[1] / "gallery"
PAIRS = ["cable_clip", "morph_handle", "duct"]


def code_lines(path: Path) -> int:
    """Lines holding a token other than comments, docstrings and newlines."""
    source = path.read_text()
    docstrings = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Module | ast.FunctionDef | ast.ClassDef) and ast.get_docstring(
            node
        ):
            first = node.body[0]
            docstrings.update(range(first.lineno, first.end_lineno + 1))
    lines = set()
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type not in skip and tok.type != tokenize.ENDMARKER:
            lines.update(n for n in range(tok.start[0], tok.end[0] + 1) if n not in docstrings)
    return len(lines)


def main() -> None:
    print(f"{'model':<14}{'dqcad':>7}{'build123d':>11}")
    for name in PAIRS:
        ours = code_lines(GALLERY / f"{name}.py")
        theirs = code_lines(GALLERY / "compare" / f"{name}_build123d.py")
        print(f"{name:<14}{ours:>7}{theirs:>11}")


if __name__ == "__main__":
    main()
