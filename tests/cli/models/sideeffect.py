"""Importing this model must not call build(): build() writes a marker file."""


def build(marker: str = ""):
    if marker:
        with open(marker, "w") as handle:
            handle.write("built")
    import dqcad

    return dqcad.box(1)
