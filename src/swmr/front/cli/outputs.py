"""What the commands write: output files and directories checked before a run and replaced
only when complete, and the progress bar."""

from __future__ import annotations

import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path

from ...core.errors import ConfigError

__all__ = ["Interrupted", "OutDir", "Progress", "make_dir", "out_file", "replacing", "write_text_output"]


def make_dir(path: Path, what: str) -> bool:
    """Create directory ``path`` with its parents; True if it did not exist. ``what`` names
    it in the error (an existing file in the way, no permission, ...)."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is an existing file, not a directory (give a directory; "
                          "it is created if missing)")
    existed = path.is_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r}: cannot create the directory: {exc.strerror or exc}") from None
    return not existed


def out_file(path: str, option: str) -> Path:
    """An output file, checked before any run: its missing parent directories are created
    (as --out does) and the file must be writable there. Nothing is left behind by the check."""
    out = Path(path)
    if out.is_dir():
        raise ConfigError(f"{option} {path!r} is a directory: give a file name")
    make_dir(out.parent, f"{option} {path!r}: its directory")
    existed = out.exists()
    try:
        with out.open("ab"):  # appends nothing: an existing file is left as it is
            pass
    except OSError as exc:
        raise ConfigError(f"{option} {path!r}: cannot write this file: {exc.strerror or exc}") from None
    if not existed:
        out.unlink(missing_ok=True)
    return out


@contextlib.contextmanager
def replacing(target: Path):
    """Write to a temporary file beside ``target`` (same suffix), renamed onto it only when
    the block succeeds: an interrupted or failed write leaves the old file, or none."""
    tmp = target.with_name(f".{target.stem}.swmr-partial{target.suffix}")
    try:
        yield tmp
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


class Interrupted(Exception):
    """Ctrl-C, with a note on what was left (``main`` prints it and exits 130)."""


class OutDir:
    """The output directory of a run (``--out``), checked before the run.

    While a run writes its files, a marker file ``INCOMPLETE`` says so; it is removed once
    every file is written, so an interrupted or failed run leaves a directory clearly marked
    incomplete. A hidden manifest lists the files the last run wrote there with their SHA-256:
    a new run removes those it does not write again (e.g. the figures of a previous run, with
    ``--no-plots``) if they still have the content swmr wrote, and never any other file (one
    edited since, or listed by a manifest swmr did not write, is kept).
    """

    MARKER = "INCOMPLETE"
    MANIFEST = ".swmr-outputs.json"

    def __init__(self, path: str, option: str = "--out") -> None:
        self.path = Path(path)
        self.option = option
        self.created = make_dir(self.path, option)
        try:
            fd, probe = tempfile.mkstemp(dir=self.path, prefix=".swmr-write-test-")
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            self.discard()
            raise ConfigError(f"{option} {path!r}: cannot write in this directory: {exc.strerror or exc}") from None

    def check(self, names) -> None:
        """Before the run: none of the files to write is a directory or unwritable."""
        for name in names:
            p = self.path / name
            if p.is_dir() or (p.exists() and not os.access(p, os.W_OK)):
                raise ConfigError(f"{self.option} {str(self.path)!r}: cannot write {name} there "
                                  f"({'a directory' if p.is_dir() else 'read-only'} of that name)")

    def discard(self) -> None:
        """Remove the directory if this run created it and left it empty."""
        if self.created:
            with contextlib.suppress(OSError):
                self.path.rmdir()

    @staticmethod
    def _sha256(path: Path) -> str | None:
        import hashlib

        if path.is_symlink() or not path.is_file():
            return None
        digest = hashlib.sha256()
        with path.open("rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()

    def _previous(self) -> dict[str, str]:
        """The files of the last run's manifest -> the SHA-256 swmr wrote them with."""
        try:
            files = json.loads((self.path / self.MANIFEST).read_text(encoding="utf-8"))["files"]
        except (OSError, ValueError, KeyError, TypeError):
            return {}
        if not isinstance(files, dict):
            return {}  # an older manifest without hashes: nothing is known to be swmr's
        # Plain names only: the manifest never reaches outside the directory.
        return {f: h for f, h in files.items() if isinstance(f, str) and isinstance(h, str)
                and f == Path(f).name and f not in ("", ".", "..")}

    def _write_manifest(self, command: str, names) -> None:
        files = {}
        for name in names:
            digest = self._sha256(self.path / name)
            if digest is not None:
                files[name] = digest
        (self.path / self.MANIFEST).write_text(
            json.dumps({"command": f"swmr {command}", "files": files}, indent=2), encoding="utf-8")

    @contextlib.contextmanager
    def writing(self, command: str, names):
        """Mark the directory incomplete, remove the previous run's files not in ``names``,
        run the block that writes ``names``, then remove the mark."""
        names = list(names)
        marker = self.path / self.MARKER
        marker.write_text(
            f"swmr {command} was writing this directory and did not finish (interrupted or "
            f"failed): its files ({', '.join(names)}) may be missing, partial or from an earlier "
            "run. Run the command again to replace them.\n", encoding="utf-8")
        try:
            previous = self._previous()
            for name in set(previous) - set(names):
                stale = self.path / name
                if self._sha256(stale) == previous[name]:  # as swmr wrote it: swmr's to remove
                    stale.unlink()
            # Until this run has written its files, none is listed (an interrupted run's are
            # partial: a later run replaces those it writes and removes none of them).
            self._write_manifest(command, ())
            yield self.path
            self._write_manifest(command, names)
        except KeyboardInterrupt:
            raise Interrupted(f"{self.path}/ is incomplete (see {marker})") from None
        marker.unlink()


class Progress:
    """A tqdm bar on stderr when it is a terminal and not --quiet; silent otherwise."""

    def __init__(self, args, desc: str, unit: str = "step") -> None:
        self.bar = None
        self.enabled = not getattr(args, "quiet", False) and sys.stderr.isatty()
        self.desc = desc
        self.unit = unit

    def __call__(self, k: int, total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            import shutil

            size = shutil.get_terminal_size((80, 24))  # a pty may report 0 x 0: tqdm then
            cols, rows = size.columns or 80, size.lines or 24  # prints nothing, so pass both
            self.bar = tqdm(total=total, desc=self.desc, unit=self.unit, file=sys.stderr,
                            leave=False, ncols=min(cols, 100), nrows=max(rows, 2))
        self.bar.update(k - self.bar.n)
        if k >= total:
            self.close()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def write_text_output(args, text: str) -> None:
    """``-o FILE`` (checked before anything is computed by the caller) or stdout."""
    if args.output:
        with replacing(Path(args.output)) as tmp:
            tmp.write_text(text)
    else:
        sys.stdout.write(text)

