"""gaitopt.inputs: input files are regular files, read without blocking, of bounded size (issue 18)."""

import os

import pytest

from gaitopt.errors import InputError
from gaitopt.inputs import check_regular, read_bytes, read_text


def _refused(path, needle, **kw):
    with pytest.raises(InputError) as err:
        read_bytes(path, "test file", **kw)
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and "test file" in msg, msg
    return msg


def test_special_files_are_refused_before_they_are_opened(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # no writer: open() to read would block for ever
    _refused(fifo, "a FIFO (named pipe), not a regular file")
    link = tmp_path / "link.toml"
    link.symlink_to(fifo)
    _refused(link, "a FIFO")
    _refused(tmp_path, "a directory, not a regular file")
    if os.path.exists("/dev/zero"):
        _refused("/dev/zero", "a character device")  # would never end
    _refused(tmp_path / "absent", "not found")
    _refused(tmp_path / ("x" * 300), "cannot use test file")  # ENAMETOOLONG: one line, not a traceback
    assert check_regular(tmp_path / "absent", missing_ok=True) == tmp_path / "absent"
    with pytest.raises(InputError, match="FIFO"):
        check_regular(fifo, missing_ok=True)


def test_regular_files_are_read_up_to_their_bound(tmp_path):
    f = tmp_path / "f.txt"
    f.write_bytes(b"x" * 1000)
    assert read_bytes(f, max_bytes=1000) == b"x" * 1000
    _refused(f, "1000 bytes, more than the 999", max_bytes=999)
    f.write_bytes("caf\xe9".encode("latin-1"))
    with pytest.raises(InputError, match=r"not a UTF-8 text file \(byte 0xe9 at offset 3\)"):
        read_text(f)
