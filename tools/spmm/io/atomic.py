"""Atomic outputs: each is written under a temporary name beside its target, then renamed into
place, so that a reader sees the old output or the new one and never a mix, and a failure or a
signal leaves nothing behind.

A target that already exists is swapped with the new one in a single rename (Linux
renameat2(RENAME_EXCHANGE)), and the old one is removed only after the new one is in place;
elsewhere a file is replaced by rename(2), which is atomic for files, and a folder by moving the
old one aside first. Errors of the operating system (a full disk, a read-only folder) become one
SPMMError naming the target. `atomic_outputs()` groups several outputs so that they appear
together or not at all (a model and its report).
"""

import contextlib
import contextvars
import ctypes
import errno
import functools
import os
import secrets
import shutil
import tempfile
from pathlib import Path

from spmm.errors import SPMMError
from spmm.interrupts import deferred_signals

_group = contextvars.ContextVar("spmm_atomic_outputs", default=None)


def write_error(target, error, tmp=None):
    """An SPMMError for an OSError met while writing `target` (its temporary is `tmp`)."""
    reason = error.strerror or str(error)
    name = error.filename
    if name is not None and tmp is not None and not _inside(Path(os.fsdecode(name)), tmp):
        return SPMMError(f"{os.fsdecode(name)}: {reason}")  # not the output: an input failed
    return SPMMError(f"{target}: could not write ({reason})")


def _renamed(error, tmp, target):
    """The error with the temporary's name replaced by the target's (the name users know)."""
    return type(error)(str(error).replace(str(tmp), str(target)))


class _Staged:
    def __init__(self, target, tmp, created):
        self.target, self.tmp, self.created = target, tmp, created


class _Group:
    """Outputs staged under temporary names, renamed into place together by commit()."""

    def __init__(self):
        self.staged = []

    def stage(self, path, folder):
        with deferred_signals():  # a signal here would leave the new temporary unrecorded
            return self._stage(path, folder)

    def _stage(self, path, folder):
        target = _absolute(path)
        created = []
        try:
            created = _make_parents(target.parent)
            prefix, where = f".{target.name}.", target.parent
            if folder:
                tmp = Path(tempfile.mkdtemp(prefix=prefix, suffix=".tmp", dir=where))
                os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700; folders are served
            else:
                # The temporary name ends in the target's suffix, so format-sniffing writers
                # (OpenImageIO) write the right format.
                fd, name = tempfile.mkstemp(prefix=prefix, suffix=f".tmp{target.suffix}", dir=where)
                os.close(fd)
                tmp = Path(name)
                os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are ordinary
        except OSError as e:
            _remove_folders(created)
            raise write_error(path, e) from None
        entry = _Staged(path, tmp, created)
        self.staged.append(entry)
        return entry

    def discard(self, entry=None):
        """Remove the temporaries (of one entry, or all) and the parent folders made for them."""
        with deferred_signals():
            for item in [entry] if entry else list(reversed(self.staged)):
                _remove(item.tmp)
                _remove_folders(item.created)
                self.staged.remove(item)

    def commit(self):
        """Rename every staged output into place; on a failure, undo the renames already done."""
        with deferred_signals():
            done = []
            try:
                for entry in self.staged:
                    done.append((entry, _put_in_place(entry.tmp, _absolute(entry.target))))
            except OSError as e:
                failed = self.staged[len(done)]
                for entry, old in reversed(done):
                    _restore(_absolute(entry.target), old)
                self.discard()
                raise write_error(failed.target, e) from None
            for _, old in done:
                if old is not None:
                    _remove(old)
            self.staged.clear()


@contextlib.contextmanager
def atomic_outputs():
    """Every atomic_file and atomic_directory opened inside the block is committed when the
    block ends without error, all together; on an error or a signal none of them is."""
    outer = _group.get()
    if outer is not None:  # nested: part of the enclosing group
        yield outer
        return
    group = _Group()
    token = _group.set(group)
    try:
        yield group
    except BaseException:
        group.discard()
        raise
    finally:
        _group.reset(token)
    group.commit()


@contextlib.contextmanager
def _atomic_entry(path, folder):
    """Yields a temporary path staged for `path`; on success it takes its place, on error it is
    removed and the error names `path`, not the temporary."""
    with atomic_outputs() as group:
        entry = group.stage(path, folder=folder)
        try:
            yield entry.tmp
        except OSError as e:
            group.discard(entry)
            raise write_error(path, e, entry.tmp) from None
        except SPMMError as e:
            group.discard(entry)
            raise _renamed(e, entry.tmp, path) from None
        except BaseException:
            group.discard(entry)
            raise


def atomic_file(path):
    """Yields a temporary path; on success it replaces `path`, on error it is removed."""
    return _atomic_entry(path, folder=False)


def atomic_directory(path):
    """Yields a temporary folder; on success it takes the place of `path` (replacing an old one)."""
    return _atomic_entry(path, folder=True)


def move_into_place(tmp, target):
    """Rename the finished file or folder `tmp` to `target` in one step (replacing an old one,
    which is removed once the new one is in place; spmm fit-catalogue's materials, issue 18).
    `tmp` must be on the target's file system; a failure leaves the old target as it was."""
    target = _absolute(target)
    with deferred_signals():
        try:
            old = _put_in_place(Path(tmp), target)
        except OSError as e:
            raise write_error(target, e) from None
        if old is not None:
            _remove(old)


def _put_in_place(tmp, target):
    """Rename `tmp` to `target`; returns where the old target now is (None: there was none)."""
    if not os.path.lexists(target):
        os.rename(tmp, target)
        return None
    if _exchange(tmp, target):
        return tmp  # the old output now has the temporary name
    if not tmp.is_dir() and not (target.is_dir() and not target.is_symlink()):
        os.replace(tmp, target)  # atomic for files
        return None
    old = _unique_sibling(target, ".old")
    os.rename(target, old)
    try:
        os.rename(tmp, target)
    except OSError:
        os.rename(old, target)
        raise
    return old


def _restore(target, old):
    """Undo _put_in_place: the old output back at `target`, or no output when there was none."""
    _remove(target)
    if old is not None:
        os.rename(old, target)


_RENAME_EXCHANGE = 2  # linux/fs.h
_AT_FDCWD = -100


def _exchange(a, b):
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    renameat2 = _renameat2()
    if renameat2 is None:
        return False
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False  # the file system cannot exchange: fall back
    raise OSError(code, os.strerror(code), str(b))


@functools.cache
def _renameat2():
    try:
        return ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return None


def _unique_sibling(target, suffix):
    while True:
        candidate = target.with_name(f".{target.name}.{secrets.token_hex(4)}{suffix}")
        if not os.path.lexists(candidate):
            return candidate


def _remove(path):
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def _make_parents(folder):
    """mkdir -p; returns the folders it made, deepest last."""
    missing = []
    while not folder.exists():
        missing.append(folder)
        folder = folder.parent
    for made in reversed(missing):
        with contextlib.suppress(FileExistsError):
            made.mkdir()
    return list(reversed(missing))


def _remove_folders(created):
    for folder in reversed(created):  # deepest first
        with contextlib.suppress(OSError):
            folder.rmdir()


def _absolute(path):
    """The path with a real last name (`.` and `..` resolved), for temporary siblings."""
    target = Path(os.path.abspath(path))
    if not target.name:
        raise SPMMError(f"{path}: cannot write over the root folder")
    return target


def _inside(path, folder):
    path, folder = Path(os.path.abspath(path)), Path(os.path.abspath(folder))
    return path == folder or folder in path.parents


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
