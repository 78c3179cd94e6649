"""Reading an input file with one-line errors for every reason it cannot be read: missing (or a
dangling link), a folder, a file where a folder is expected on the way, no permission, binary
content, not UTF-8."""

from __future__ import annotations

from pathlib import Path

from .errors import InputError


def read_bytes(path: str | Path, what: str = "file", missing: str = "file not found") -> bytes:
    """The bytes of ``path``; InputError naming it when it cannot be read as a file."""
    path = Path(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise InputError(missing, path=path) from None
    except IsADirectoryError:
        raise InputError(f"is a folder, expected a {what}", path=path) from None
    except NotADirectoryError:
        parent = next((p for p in path.parents if p.is_file()), path.parent)
        raise InputError(f"'{parent}' is a file, not a folder", path=path) from None
    except PermissionError:
        raise InputError("cannot be read (permission denied)", path=path) from None
    except OSError as exc:
        raise InputError(f"cannot be read ({exc.strerror or exc})", path=path) from None


def read_text(path: str | Path, what: str = "text file", missing: str = "file not found") -> str:
    """The UTF-8 text of ``path`` (a byte-order mark dropped); InputError naming the file, and
    the line of the first byte that is not UTF-8."""
    path = Path(path)
    raw = read_bytes(path, what, missing)
    if b"\x00" in raw:
        raise InputError(f"binary content, expected a {what}", path=path)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise InputError(f"not UTF-8 text (byte 0x{raw[exc.start]:02x}), expected a {what}",
                         path=path, line=line) from None
