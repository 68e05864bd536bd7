"""A script with no build() at all."""

SIZE = 3
