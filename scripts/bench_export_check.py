"""Cost of judging every exported mesh (dqcad.measures.check_exportable) against the write itself.

Run: python scripts/bench_export_check.py
Prints, for STL and 3MF of a sphere at two sizes, the seconds to write the file alone, to judge
the mesh as stored, and their ratio (measured in the same run).
"""

from __future__ import annotations

import io
import time

import dqcad
from dqcad.export import mesh_formats
from dqcad.measures import check_exportable


def best(function, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return min(times)


def main() -> None:
    for segments in (256, 1024):
        vertices, faces = dqcad.sphere(10, segments=segments).triangles()
        for suffix in (".stl", ".3mf"):
            writer = mesh_formats[suffix]
            write = best(lambda w=writer, v=vertices, f=faces: w(v, f, io.BytesIO()))
            judge = best(
                lambda v=vertices, f=faces, s=suffix: check_exportable(v, f, True, f"sphere{s}")
            )
            print(
                f"{suffix} {len(faces):>9,} triangles: write {write:.3f} s, "
                f"judge {judge:.3f} s, judge/write {judge / write:.2f}"
            )


if __name__ == "__main__":
    main()
