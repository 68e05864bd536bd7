"""A model's sources: its file and the local modules it imports, to hash and to ship.

A model may import helper modules that sit beside it (``import gears`` with ``gears.py`` or a
``gears/`` package in the model's folder), as :func:`~dqcad.models.load_model` allows. Those
files decide what the model builds, so they are part of the build cache's key, and a worker on
another machine needs them to load the model. :meth:`ModelSources.of` finds them by reading the
``import`` statements of the model and, recursively, of each local module it finds (without
running anything); :meth:`ModelSources.load` writes them into a private folder on the machine
that builds and loads the model from there. The folder, ``dqcad-model-DIGEST-PID`` in the
temporary directory, belongs to one process: :func:`release` removes it (the cluster route
runs it on every worker when a batch ends), so does the process's exit, and the next load on
the machine removes the folders of processes that are gone (killed workers).

Only modules found in the model's own folder are local; everything else (dqcad itself, numpy,
installed packages) must be installed where the model is built.
"""

from __future__ import annotations

import ast
import atexit
import contextlib
import hashlib
import os
import shutil
import sys
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dqcad.errors import ModelError

__all__ = ["ModelSources", "release"]

_SKIP = frozenset({"dqcad"})  # installed wherever a model builds; never shipped
_loaded: dict[str, Any] = {}  # digest -> Model, per process (a worker loads each model once)
_folders: dict[str, Path] = {}  # digest -> its private folder in this process
_lock = threading.Lock()


@dataclass(frozen=True)
class ModelSources:
    """The files a model is made of, by path relative to the model's folder.

    Attributes
    ----------
    model : str
        The model file's name relative to its folder, e.g. ``"bracket.py"``.
    files : tuple of (str, bytes)
        Every file (the model first, then its local modules sorted by path): POSIX relative
        path and content.
    origin : str
        The model's folder where the sources were read (for messages).
    digest : str
        SHA-256 (hex) of the paths and contents: equal digests mean equal sources.
    """

    model: str
    files: tuple[tuple[str, bytes], ...]
    origin: str
    digest: str = field(default="")

    @classmethod
    def of(cls, path: str | os.PathLike[str]) -> ModelSources:
        """Read a model file and the local modules it imports (recursively).

        Parameters
        ----------
        path : str or os.PathLike
            The model script.

        Returns
        -------
        ModelSources

        Raises
        ------
        ModelError
            When the model file cannot be read.
        """
        model = Path(path).resolve()
        folder = model.parent
        try:
            first = model.read_bytes()
        except OSError as exc:
            raise ModelError(f"cannot read model file {path}: {exc.strerror or exc}") from None
        found: dict[str, bytes] = {}
        pending = [first]
        while pending:
            for name in _imported_names(pending.pop()):
                for file in _local_files(folder, name):
                    relative = file.relative_to(folder).as_posix()
                    if relative in found or file == model:
                        continue
                    with contextlib.suppress(OSError):
                        found[relative] = file.read_bytes()
                        pending.append(found[relative])
        files = ((model.name, first), *sorted(found.items()))
        digest = hashlib.sha256()
        for relative, data in files:
            digest.update(f"{relative}\0{len(data)}\0".encode())
            digest.update(data)
        return cls(model.name, files, str(folder), digest.hexdigest())

    @property
    def names(self) -> list[str]:
        """The relative paths of the files, model first."""
        return [name for name, _ in self.files]

    def load(self) -> tuple[Any, Path]:
        """Write the files into a private folder (once per process) and load the model there.

        Returns
        -------
        model : Model
            The loaded model (cached per process by :attr:`digest`).
        folder : pathlib.Path
            The private folder it was loaded from.

        Raises
        ------
        ModelError
            When the model does not load (as :func:`~dqcad.models.load_model`).
        """
        from dqcad.models import load_model

        with _lock:
            if self.digest in _loaded:
                return _loaded[self.digest], _folders[self.digest]
            folder = self._materialise()
            _forget_other_models(folder)
            model = load_model(folder / self.model)
            _loaded[self.digest] = model
            _folders[self.digest] = folder
            return model, folder

    def _materialise(self) -> Path:
        """This process's folder ``dqcad-model-DIGEST-PID`` in the temporary directory."""
        base = Path(tempfile.gettempdir())
        _remove_stale(base)
        folder = base / f"{_PREFIX}{self.digest[:24]}-{os.getpid()}"
        if (folder / self.model).is_file():
            return folder
        scratch = Path(tempfile.mkdtemp(prefix=".dqcad-model-", dir=base))
        try:
            for relative, data in self.files:
                target = scratch / relative
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
            try:
                os.rename(scratch, folder)  # whole folder at once: another process may race us
            except OSError:
                if not (folder / self.model).is_file():
                    raise
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
        return folder


_PREFIX = "dqcad-model-"


def release(digest: str) -> None:
    """Forget the model of ``digest`` loaded in this process and remove its private folder.

    Parameters
    ----------
    digest : str
        :attr:`ModelSources.digest`; a digest not loaded here is ignored.
    """
    with _lock:
        _loaded.pop(digest, None)
        folder = _folders.pop(digest, None)
    if folder is not None:
        _drop_modules(folder)
        shutil.rmtree(folder, ignore_errors=True)


@atexit.register
def _release_all() -> None:
    for digest in list(_folders):
        release(digest)


def _remove_stale(base: Path) -> None:
    """Remove the private folders of processes that no longer run (a killed worker's)."""
    try:
        entries = list(base.glob(f"{_PREFIX}*"))
    except OSError:
        return
    for entry in entries:
        _, _, pid = entry.name[len(_PREFIX) :].partition("-")
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(entry, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # another user's process: not ours to judge
    return True


def _imported_names(source: bytes) -> set[str]:
    """Top-level module names an import statement in ``source`` names (relative ones too)."""
    try:
        tree = ast.parse(source)
    except (SyntaxError, ValueError):
        return set()  # loading reports it; nothing to follow
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names - _SKIP


def _local_files(folder: Path, name: str) -> list[Path]:
    """The files of module ``name`` when it lives in ``folder``: ``name.py`` or a package."""
    module = folder / f"{name}.py"
    if module.is_file():
        return [module]
    package = folder / name
    if (package / "__init__.py").is_file():
        return sorted(p for p in package.rglob("*.py") if "__pycache__" not in p.parts)
    return []


def _forget_other_models(folder: Path) -> None:
    """Drop modules imported from another model's private folder (a helper may share a name)."""
    for other in _folders.values():
        if other != folder:
            _drop_modules(other)


def _drop_modules(folder: Path) -> None:
    """Remove from ``sys.modules`` the modules imported from ``folder``."""
    prefix = str(folder) + os.sep
    for name, module in list(sys.modules.items()):
        if (getattr(module, "__file__", None) or "").startswith(prefix):
            del sys.modules[name]
